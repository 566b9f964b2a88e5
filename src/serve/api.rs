//! The models of the server's own answers, `/api/info` and `/api/status`: what the page
//! reads about the runs. Serialised as they are; their schemas are in docs/schema/.

use super::session::{Finished, Session};
use photonscope_inspect::query::SearchOrder;
use photonscope_inspect::values::Num;
use schemars::JsonSchema;
use serde::Serialize;

/// The settings a run was made with, as the page's form shows them: each field of the
/// form (a row of the one table of settings) with its value.
pub type RunSettings = serde_json::Map<String, serde_json::Value>;

/// The panel's fields with their values in `st`.
fn run_settings(st: &photonscope_core::settings::Settings) -> RunSettings {
    super::form::fields()
        .map(|spec| (spec.id(), super::form::field_value(spec, st)))
        .collect()
}

/// One stage's time.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct Timing {
    /// The stage.
    pub stage: String,
    /// Seconds.
    pub seconds: Num,
}

/// One finished run.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct RunView {
    /// The run's id.
    pub id: u64,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Overlay pixels per image pixel.
    pub overlay_scale: u32,
    /// Exposure.
    pub exposure: Num,
    /// The command-line flags that reproduce it.
    pub flags: String,
    /// Its settings.
    #[schemars(schema_with = "super::field_schemas::run_settings")]
    pub settings: RunSettings,
    /// Seconds per stage.
    pub timings: Vec<Timing>,
    /// Photons stored in the global map.
    pub global_stored: usize,
    /// Photons stored in the caustic map.
    pub caustic_stored: usize,
}

impl RunView {
    /// The view of a finished run.
    pub(crate) fn of(f: &Finished) -> Self {
        let st = f.run.settings;
        let r = &st.render;
        RunView {
            id: f.id,
            width: f.run.frame.width,
            height: f.run.frame.height,
            overlay_scale: f.view.scale(),
            exposure: Num::new(r.exposure),
            flags: f.flags.to_flags(),
            settings: run_settings(st),
            timings: f
                .timings
                .rows
                .iter()
                .map(|(n, t)| Timing {
                    stage: n.to_string(),
                    seconds: Num::new(t.as_secs_f64()),
                })
                .collect(),
            global_stored: f.run.maps.global.stored,
            caustic_stored: f.run.maps.caustic.stored,
        }
    }
}

/// `/api/info`: the scene, the current and previous runs, and what the page may ask for.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct InfoAnswer {
    /// The scene file.
    pub scene: String,
    /// The newest finished run.
    pub current: Option<RunView>,
    /// The one before it (the A/B comparison).
    pub previous: Option<RunView>,
    /// The settings of the run in progress, if one is: the panel shows them while the
    /// first run is made.
    #[schemars(schema_with = "super::field_schemas::running")]
    pub running: Option<RunSettings>,
    /// The settings the form may change, in its order.
    pub fields: Vec<String>,
    /// Each field's label.
    #[schemars(schema_with = "super::field_schemas::labels")]
    pub labels: std::collections::BTreeMap<String, String>,
    /// The choices of the fields that take one of a few names (method, estimator,
    /// filter), from their enums, and of the search's `order`.
    #[schemars(schema_with = "super::field_schemas::choices")]
    pub choices: std::collections::BTreeMap<String, Vec<String>>,
    /// The overlays, by dump file name.
    pub overlays: Vec<String>,
    /// The deepest kd-tree level the overlays draw.
    pub max_depth: u32,
    /// With `serve --photon-map`: the other program's map, run with the current run's
    /// settings (`run=other`); absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub other: Option<RunView>,
    /// With `serve --photon-map`: whose map it is and what it replaces, as every other
    /// view of it says (the page's title bar shows `title`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub other_map: Option<photonscope_inspect::origin::OtherMap>,
    /// With `serve --image`: the other program's image (`/api/radiance?run=image`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub image: Option<ImageView>,
}

/// The other program's image.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct ImageView {
    /// Its file's name.
    pub name: String,
    /// Its width.
    pub width: u32,
    /// Its height.
    pub height: u32,
}

impl InfoAnswer {
    /// The answer for `s`.
    pub(crate) fn of(s: &Session) -> Self {
        InfoAnswer {
            scene: s.base.scene.display().to_string(),
            current: s.current().as_deref().map(RunView::of),
            previous: s.previous().as_deref().map(RunView::of),
            running: s
                .job()
                .filter(|j| {
                    j.outcome
                        .lock()
                        .unwrap_or_else(|e| e.into_inner())
                        .is_none()
                })
                .and_then(|j| j.settings.clone())
                .map(|st| run_settings(&st)),
            fields: super::form::fields().map(|spec| spec.id()).collect(),
            labels: super::form::fields()
                .map(|spec| (spec.id(), spec.form_label.unwrap_or(spec.flag).to_string()))
                .collect(),
            choices: super::form::fields()
                .filter_map(|spec| {
                    let names = spec.choices()?;
                    Some((
                        spec.id(),
                        names.into_iter().map(|(n, _)| n.to_string()).collect(),
                    ))
                })
                .chain(std::iter::once((
                    "order".to_string(),
                    SearchOrder::ALL.map(|o| o.name().to_string()).to_vec(),
                )))
                .collect(),
            overlays: super::overlay::VIEW_PICTURES
                .iter()
                .map(|n| n.to_string())
                .collect(),
            max_depth: photonscope_inspect::dump::kdtree_levels_drawn(),
            other: s
                .current()
                .and_then(|f| f.other.clone())
                .as_deref()
                .map(RunView::of),
            other_map: s
                .current()
                .and_then(|f| f.other.as_ref().and_then(|o| o.run.origin.clone())),
            image: s.image.as_ref().map(|(name, f)| ImageView {
                name: name.clone(),
                width: f.width,
                height: f.height,
            }),
        }
    }
}

/// Where a job is: running, or ended well or not.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum JobState {
    /// Still running.
    Running,
    /// Finished: its run is kept.
    Done,
    /// Ended by an error or a newer job (`error` says which).
    Stopped,
}

/// A run in progress, or the last one started.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct JobView {
    /// Its id.
    pub id: u64,
    /// `running`, `done` or `stopped`.
    pub state: JobState,
    /// The stage it is in.
    pub stage: String,
    /// Work done in the stage.
    pub done: u64,
    /// Work in the stage.
    pub total: u64,
    /// Seconds since it started.
    pub seconds: Num,
    /// Why it stopped (empty otherwise).
    pub error: String,
}

/// `/api/status`: the job, and which runs are finished.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct StatusAnswer {
    /// The last job started.
    pub job: Option<JobView>,
    /// The newest finished run's id.
    pub current: Option<u64>,
    /// The previous finished run's id.
    pub previous: Option<u64>,
}

impl StatusAnswer {
    /// The answer for `s`.
    pub(crate) fn of(s: &Session) -> Self {
        let job = s.job().map(|j| {
            let (stage, done, total, secs) = j.status();
            let (state, error) = match &*j.outcome.lock().unwrap_or_else(|e| e.into_inner()) {
                None => (JobState::Running, String::new()),
                Some(Ok(())) => (JobState::Done, String::new()),
                Some(Err(e)) => (JobState::Stopped, e.clone()),
            };
            JobView {
                id: j.id,
                state,
                stage: stage.to_string(),
                done,
                total,
                seconds: Num::new(secs),
                error,
            }
        });
        StatusAnswer {
            job,
            current: s.current().map(|f| f.id),
            previous: s.previous().map(|f| f.id),
        }
    }
}

/// `POST /api/render` refused: each refused field of the form with its message (422).
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct RefusedFields {
    /// Message per field, by the field's name.
    pub errors: std::collections::BTreeMap<String, String>,
}

/// `POST /api/render` accepted: the new run's job (202).
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct Started {
    /// The job's id, as `/api/status` reports it.
    pub job: u64,
}

/// `/api/gather.json` and `/api/path.json`: a marks picture's title and what each of
/// its colours means, the entries in the form of a figure description's legend.
#[derive(Clone, Debug, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LegendAnswer {
    /// What the picture shows.
    pub title: String,
    /// Each kind of mark.
    pub legend: Vec<LegendLine>,
}

/// One kind of mark of a marks picture.
#[derive(Clone, Debug, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LegendLine {
    /// What the marks are.
    pub label: String,
    /// Their colour, `#rrggbb`.
    #[schemars(pattern(r"^#[0-9a-f]{6}([0-9a-f]{2})?$"))]
    pub colour: String,
}

/// `/api/photon-at`: the photon drawn nearest to the point asked about.
#[derive(Clone, Debug, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PhotonAt {
    /// The map it is stored in.
    pub map: photonscope_core::photon::MapKind,
    /// Its emission index (`/api/trace?photon=`).
    pub photon: u32,
}

/// Every refused request's body (status 4xx or 5xx): what was wrong, in one line.
#[derive(Clone, Debug, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ErrorAnswer {
    /// The message.
    pub error: String,
}
