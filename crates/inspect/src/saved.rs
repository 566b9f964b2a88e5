//! A saved answer read back (`explain|query|trace --from-json FILE`): the `--json`
//! text of a model, checked before any view is rendered from it. A file that is not
//! JSON, that another question (or another schema version) wrote, that carries a field
//! the model does not know, or that answers another scene or pixel than the one asked
//! about is refused with one message naming the file and the field.

use crate::explain::ExplainAnswer;
use crate::query::QueryAnswer;
use crate::trace::{RangeAnswer, TraceAnswer, TraceBatch};
use photonscope_core::error::{Error, Result};
use photonscope_core::input::{shown_path, InputFile};
use serde::de::DeserializeOwned;
use serde_json::Value;
use std::path::Path;

/// The largest saved answer read (an explanation with many cache records is a few
/// megabytes).
const MAX_SAVED_BYTES: u64 = 1 << 30;

/// The questions whose `--json` answers can be read back.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Question {
    /// `photonscope explain --json`.
    Explain,
    /// `photonscope query --json`.
    Query,
    /// `photonscope trace --json`, any of its three answers.
    Trace,
}

impl Question {
    /// The command that saves it.
    pub fn name(self) -> &'static str {
        match self {
            Question::Explain => "explain",
            Question::Query => "query",
            Question::Trace => "trace",
        }
    }
}

/// A saved answer, as read.
#[derive(Clone, Debug)]
pub enum Saved {
    /// How one pixel was computed.
    Explain(Box<ExplainAnswer>),
    /// One search.
    Query(Box<QueryAnswer>),
    /// One photon's life.
    Life(Box<TraceAnswer>),
    /// A range of photons' energy accounting.
    Range(Box<RangeAnswer>),
    /// Several photons' lives (`trace --stored 3,17,40..60`).
    Batch(Box<TraceBatch>),
}

impl Saved {
    /// The question it answers.
    pub fn question(&self) -> Question {
        match self {
            Saved::Explain(_) => Question::Explain,
            Saved::Query(_) => Question::Query,
            Saved::Life(_) | Saved::Range(_) | Saved::Batch(_) => Question::Trace,
        }
    }

    /// The scene file it was made from (its field `scene`).
    pub fn scene(&self) -> &str {
        match self {
            Saved::Explain(a) => &a.scene,
            Saved::Query(a) => &a.scene,
            Saved::Life(a) => &a.scene,
            Saved::Range(a) => &a.scene,
            Saved::Batch(a) => &a.scene,
        }
    }
}

/// The model in `bytes` read as one kind of answer, refusing unknown fields.
fn read_as<T: DeserializeOwned>(
    bytes: &[u8],
    wrap: fn(Box<T>) -> Saved,
) -> serde_json::Result<Saved> {
    serde_json::from_slice::<T>(bytes).map(|a| wrap(Box::new(a)))
}

/// Reads the bytes of a saved answer as one of the models.
type Reader = fn(&[u8]) -> serde_json::Result<Saved>;

/// Each model `question`'s answer can be, the one whose keys `v` has first (its
/// error is the one shown when none reads the file).
fn readers(question: Question, v: &Value) -> Vec<Reader> {
    let explain: Reader = |b| read_as(b, Saved::Explain);
    let query: Reader = |b| read_as(b, Saved::Query);
    let life: Reader = |b| read_as(b, Saved::Life);
    let range: Reader = |b| read_as(b, Saved::Range);
    let batch: Reader = |b| read_as(b, Saved::Batch);
    match question {
        Question::Explain => vec![explain],
        Question::Query => vec![query],
        Question::Trace if v.get("lives").is_some() => vec![batch, life, range],
        Question::Trace if v.get("range").is_some() => vec![range, life, batch],
        Question::Trace => vec![life, range, batch],
    }
}

/// Reads the answer to `question` saved in `file` by `--json`, or says in one
/// sentence why it cannot be read back: not JSON, another schema version, another
/// question's answer, or a field missing, unknown or of the wrong type (named, with
/// its line and column).
pub fn read(file: &Path, question: Question) -> Result<Saved> {
    let shown = shown_path(file);
    let bytes = InputFile::open(file, "saved answer")?.read_all(MAX_SAVED_BYTES, "")?;
    let refuse = |why: String| Error::input(format!("{shown}: {why}"));
    let v: Value =
        serde_json::from_slice(&bytes).map_err(|e| refuse(format!("not valid JSON: {e}")))?;
    let asked = question.name();
    match v.get("schema_version") {
        None => {
            return Err(refuse(format!(
                "field `schema_version` is missing: this is not an answer saved by `photonscope {asked} --json`"
            )))
        }
        Some(n) if n.as_u64() != Some(crate::SCHEMA_VERSION as u64) => {
            return Err(refuse(format!(
                "field `schema_version` is {n}, but this photonscope reads version {} (save the answer again with `photonscope {asked} --json`)",
                crate::SCHEMA_VERSION
            )))
        }
        Some(_) => {}
    }
    let mut first_error = None;
    for r in readers(question, &v) {
        match r(&bytes) {
            Ok(saved) => return Ok(saved),
            Err(e) => {
                first_error.get_or_insert(e);
            }
        }
    }
    // Another question's answer is named as such rather than by its first odd field.
    for other in [Question::Explain, Question::Query, Question::Trace] {
        if other != question && readers(other, &v).iter().any(|r| r(&bytes).is_ok()) {
            return Err(refuse(format!(
                "this is an answer of `photonscope {} --json`, not of `photonscope {asked}`",
                other.name()
            )));
        }
    }
    let e = first_error.map(|e| e.to_string()).unwrap_or_default();
    Err(refuse(format!(
        "not an answer of `photonscope {asked} --json`: {e}"
    )))
}

/// Checks that `saved` was made from the scene file `scene` (the same path as given,
/// or the same file).
pub fn check_scene(file: &Path, saved: &Saved, scene: &Path) -> Result<()> {
    let made = Path::new(saved.scene());
    let same = made == scene
        || matches!(
            (made.canonicalize(), scene.canonicalize()),
            (Ok(a), Ok(b)) if a == b
        );
    if same {
        return Ok(());
    }
    Err(Error::input(format!(
        "{}: field `scene` is {}: the answer was made from another scene than {}",
        shown_path(file),
        shown_path(made),
        shown_path(scene)
    )))
}

/// Checks a field of a saved answer against the value asked on the command line
/// (`flag`), when one was given: `saved` and `asked` as the message shows them.
pub fn check_field(
    file: &Path,
    field: &str,
    saved: &str,
    flag: &str,
    asked: Option<String>,
) -> Result<()> {
    match asked {
        Some(a) if a != saved => Err(Error::input(format!(
            "{}: field `{field}` is {saved}: the answer is not of {flag} {a}",
            shown_path(file)
        ))),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::answers::{
        explain_answer, query_answer, trace_answer, trace_batch, QueryAt, TraceReply, TraceWhat,
    };
    use crate::query::SearchOrder;
    use crate::values::to_text;
    use photonscope_core::photon::{BuildOptions, MapKind};
    use photonscope_core::progress::Silent;
    use photonscope_core::render::Context;

    /// The first photon of a gather's table anywhere in `v` (it has a `heap_index`).
    fn first_used_photon(v: &mut Value) -> Option<&mut Value> {
        if v.get("heap_index").is_some() {
            return Some(v);
        }
        match v {
            Value::Object(m) => m.values_mut().find_map(first_used_photon),
            Value::Array(a) => a.iter_mut().find_map(first_used_photon),
            _ => None,
        }
    }

    /// Writes `text` to a fresh file of the test's own folder.
    fn saved_file(name: &str, text: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("photonscope-saved-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join(name);
        std::fs::write(&f, text).unwrap();
        f
    }

    /// Every answer of a small Cornell run, written as `--json` writes it, read back
    /// as its own question and written again: the same bytes, and a stray field deep
    /// inside (a photon of a gather's table) refused by name.
    #[test]
    fn every_answer_reads_back_to_the_same_bytes() {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/cornell.json");
        let (scene, mut settings) = photonscope_core::load::load_scene(&path).unwrap();
        settings.render.width = 64;
        settings.render.height = 48;
        settings.photons.global = 4000;
        settings.photons.caustic = 400;
        settings.photons.final_gather = 0;
        let maps =
            photonscope_core::method::build_maps(&scene, &settings, BuildOptions::DEBUG, &Silent);
        let ctx = Context::new(&scene, &settings, &maps);
        let explain = to_text(&explain_answer(&ctx, (32, 40), 0).unwrap());
        let (q, _) = query_answer(
            &ctx,
            MapKind::Global,
            QueryAt::Pixel(32, 40),
            SearchOrder::Renderer,
        )
        .unwrap();
        let query = to_text(&q);
        let life = match trace_answer(
            &scene,
            &settings,
            &maps,
            MapKind::Global,
            TraceWhat::Photon(3),
        )
        .unwrap()
        {
            TraceReply::Life(l) => to_text(&l),
            TraceReply::Range(_) => unreachable!(),
        };
        let range = match trace_answer(
            &scene,
            &settings,
            &maps,
            MapKind::Global,
            TraceWhat::Range(0, 40),
        )
        .unwrap()
        {
            TraceReply::Range(r) => to_text(&r),
            TraceReply::Life(_) => unreachable!(),
        };
        let batch =
            to_text(&trace_batch(&scene, &settings, &maps, MapKind::Global, &[3, 5]).unwrap());
        let again = |saved: Saved| match saved {
            Saved::Explain(a) => to_text(&a),
            Saved::Query(a) => to_text(&a),
            Saved::Life(a) => to_text(&a),
            Saved::Range(a) => to_text(&a),
            Saved::Batch(a) => to_text(&a),
        };
        for (name, text, question) in [
            ("explain", &explain, Question::Explain),
            ("query", &query, Question::Query),
            ("life", &life, Question::Trace),
            ("range", &range, Question::Trace),
            ("batch", &batch, Question::Trace),
        ] {
            let f = saved_file(&format!("{name}.json"), text);
            let back = read(&f, question).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(back.question(), question);
            let back = again(back);
            if &back != text {
                std::fs::write(f.with_extension("again"), &back).unwrap();
            }
            assert!(&back == text, "{name}: read back, it writes other bytes");
        }
        let mut v: Value = serde_json::from_str(&explain).unwrap();
        let photon = first_used_photon(&mut v).expect("a gather with photons");
        photon["stray"] = Value::from(1);
        let f = saved_file("stray.json", &v.to_string());
        let e = read(&f, Question::Explain).unwrap_err().to_string();
        assert!(e.contains("unknown field `stray`"), "{e}");
        let _ = std::fs::remove_dir_all(f.parent().unwrap());
    }
}
