//! `trace`: the life of one photon, or a summary of many, from the tracer's own events,
//! turned once into the [`TraceAnswer`] and [`RangeAnswer`] models that every view renders.

pub mod figure;
pub mod model;

pub use model::{LifeEvent, LifeStep, RangeAnswer, TraceAnswer, TraceBatch};

use super::text::{plural, sig, Names};
use super::values::{c3, d3, t3, v3, Num};
use crate::dump::PhotonRecord;
use model::LightAccount;
use photonscope_core::light::Light;
use photonscope_core::photon::{
    trace_photon, Emitters, LightLedger, MapKind, MapStage, PassSource, PhotonAnomalies,
    PhotonPass, TracedPhoton,
};
use photonscope_core::record::{Event, EventLog, NoRecord, PhotonFlags, Recorder, SpecularKind};
use photonscope_core::scene::Scene;
use std::fmt::Write;

/// One photon's trace.
pub struct PhotonLife {
    /// The map it was traced for.
    pub map: MapKind,
    /// Emission index.
    pub id: u32,
    /// Photons emitted in the pass.
    pub emitted: u64,
    /// The tracer's events.
    pub events: Vec<Event>,
    /// What it stored, with the stored index of each (its index in photons.json).
    pub stored: Vec<(usize, TracedPhoton)>,
}

/// How a photon to trace is named: by emission index (the order the pass emitted
/// photons in), by stored index (its index among the map's stored photons, as
/// photons.json, explain and query list them), or by heap index (its kd-tree node).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PhotonRef {
    /// Emission index.
    Emission(u32),
    /// Stored index.
    Stored(u32),
    /// Heap index (kd-tree node).
    Node(u32),
}

/// The emission index of the photon that `r` names in `stage`, with a line saying how
/// a stored or heap index was read (`None` for an emission index), or an error naming
/// the valid range.
pub fn resolve_photon(stage: &MapStage, r: PhotonRef) -> Result<(u32, Option<String>), String> {
    let map = stage.pass.kind.name();
    let stored_at = |i: u32| stage.pass.photons.get(i as usize).map(|p| p.id);
    match r {
        PhotonRef::Emission(id) => {
            if (id as u64) < stage.pass.emitted {
                Ok((id, None))
            } else {
                let why = stage.note.clone().map(|n| format!(" ({n})")).unwrap_or_default();
                Err(format!(
                    "--photon {id}: the {map} map's pass emitted {}{why}",
                    plural(stage.pass.emitted, "photon")
                ))
            }
        }
        PhotonRef::Stored(i) => match stored_at(i) {
            Some(id) => {
                let node = stage.order.iter().position(|&o| o == i);
                let at = node.map_or(String::new(), |k| format!(", kd-tree node {k}"));
                Ok((id, Some(format!("stored photon {i} of the {map} map{at}: emission index {id}"))))
            }
            None => Err(format!(
                "--stored {i}: the {map} map stores {} (indices 0 to {})",
                plural(stage.pass.photons.len() as u64, "photon"),
                stage.pass.photons.len().saturating_sub(1)
            )),
        },
        PhotonRef::Node(k) => match stage.order.get(k as usize).and_then(|&i| stored_at(i).map(|id| (i, id))) {
            Some((i, id)) => Ok((id, Some(format!("kd-tree node {k} of the {map} map holds stored photon {i}: emission index {id}")))),
            None => Err(format!(
                "--node {k}: the {map} map's kd-tree has {} (0 to {})",
                plural(stage.order.len() as u64, "node"),
                stage.order.len().saturating_sub(1)
            )),
        },
    }
}

/// The state for tracing photons of a pass again, exactly as the pass traced them.
struct Retrace<'a> {
    scene: &'a Scene,
    pass: &'a PhotonPass,
    seed: u64,
    emitters: Emitters,
    out: Vec<TracedPhoton>,
    ledger: Vec<LightLedger>,
    anomalies: PhotonAnomalies,
}

impl<'a> Retrace<'a> {
    fn new(scene: &'a Scene, pass: &'a PhotonPass, seed: u64) -> Self {
        Retrace {
            scene,
            pass,
            seed,
            emitters: Emitters::new(scene, pass.kind, pass.emitted),
            out: Vec::new(),
            ledger: vec![LightLedger::default(); scene.lights.len()],
            anomalies: PhotonAnomalies::default(),
        }
    }

    fn photon<R: Recorder>(&mut self, id: u32, rec: &mut R) {
        let src = PassSource {
            scene: self.scene,
            emitters: &self.emitters,
            kind: self.pass.kind,
            seed: self.seed,
        };
        trace_photon(
            &src,
            id,
            &mut self.out,
            &mut self.ledger,
            &mut self.anomalies,
            rec,
        );
    }
}

/// Traces photon `id` of `pass` again with a recorder; `pass` gives the stored indices.
pub fn trace_one(scene: &Scene, pass: &PhotonPass, id: u32, seed: u64) -> PhotonLife {
    let mut log = EventLog::default();
    let mut r = Retrace::new(scene, pass, seed);
    r.photon(id, &mut log);
    let out = r.out;
    let first = pass.photons.partition_point(|p| p.id < id);
    let stored = out
        .into_iter()
        .enumerate()
        .map(|(k, p)| (first + k, p))
        .collect();
    PhotonLife {
        map: pass.kind,
        id,
        emitted: pass.emitted,
        events: log.events,
        stored,
    }
}

/// The model of a photon's life; `how` says how a stored or node index was read.
pub fn life_answer(
    l: &PhotonLife,
    scene: &Scene,
    names: &Names,
    how: Option<String>,
) -> TraceAnswer {
    let mut header: Vec<String> = how.into_iter().collect();
    header.push(format!(
        "photon {} of {} emitted for the {} map",
        l.id,
        l.emitted,
        l.map.name()
    ));
    if l.events.is_empty() {
        header.push("  it carries no power: its direction leaves an area light backwards, or no light has photons for this map, so nothing is traced".to_string());
    }
    let mut stored = l.stored.iter();
    let events = l
        .events
        .iter()
        .filter_map(|e| life_step(e, scene, names, &mut stored))
        .collect();
    TraceAnswer {
        schema_version: crate::SCHEMA_VERSION,
        scene: scene.path.display().to_string(),
        map: l.map,
        emission: l.id,
        emitted: l.emitted,
        caustic_map_photons: names.maps.caustic.map.len(),
        header,
        events,
        stored: l
            .stored
            .iter()
            .map(|(i, p)| PhotonRecord::of(*i, p))
            .collect(),
    }
}

/// The life as text: the model's sentences in order.
pub fn life_text(a: &TraceAnswer) -> String {
    let mut out = String::new();
    for l in a.header.iter().chain(a.events.iter().flat_map(|e| &e.text)) {
        let _ = writeln!(out, "{l}");
    }
    out
}

/// One tracer event as a step of the model, with its sentences.
fn life_step<'a>(
    e: &Event,
    scene: &Scene,
    names: &Names,
    stored: &mut impl Iterator<Item = &'a (usize, TracedPhoton)>,
) -> Option<LifeStep> {
    let (data, text) = match e {
        Event::PhotonEmitted {
            id,
            light,
            light_probability,
            origin,
            dir,
            power,
        } => {
            let kind = match scene.lights[*light] {
                Light::Point { .. } => "point light, uniform over the sphere",
                Light::Area { .. } => "area light, cosine-distributed from a uniform point",
            };
            let (o, d, p) = (v3(*origin), v3(*dir), c3(*power));
            let share = Num::new(*light_probability * 100.0);
            let text = vec![
                format!("  emitted by light {light} ({kind}): each light gets a run of emission indices in proportion to its power; this light has {share}% of them"),
                format!("  origin {}, direction {}, power {}", t3(&o), t3(&d), t3(&p)),
            ];
            let data = LifeEvent::Emitted {
                id: *id,
                light: *light,
                light_probability: Num::new(*light_probability),
                origin: o,
                direction: d,
                power: p,
            };
            (data, text)
        }
        Event::PhotonHit {
            bounce,
            object,
            material,
            p,
            n,
            ns,
        } => {
            let (point, normal, sn) = (v3(*p), v3(*n), ns.map(v3));
            let name = names.object(*object);
            let shading = sn.map_or(String::new(), |s| format!(", shading normal {}", t3(&s)));
            let text = vec![format!(
                "  bounce {bounce}: hits {name} at {}, normal {}{shading}",
                t3(&point),
                t3(&normal)
            )];
            let data = LifeEvent::Hit {
                bounce: *bounce,
                object: *object,
                object_name: name,
                material: names.material(*material),
                point,
                normal,
                shading_normal: sn,
            };
            (data, text)
        }
        Event::PhotonStored { map, flags, power } => {
            let idx = stored.next().map_or(0, |s| s.0);
            let p = c3(*power);
            let text = vec![format!(
                "    stored in the {} map as photon {idx} ({}), power {}",
                map.name(),
                class_name(flags),
                t3(&p)
            )];
            let data = LifeEvent::Stored {
                map: *map,
                stored_index: idx,
                direct: flags.direct,
                caustic: flags.caustic,
                power: p,
            };
            (data, text)
        }
        Event::PhotonRoulette { .. } => roulette_step(e)?,
        Event::PhotonEscaped { bounce } => (
            LifeEvent::Escaped { bounce: *bounce },
            vec![format!(
                "  after {} it leaves the scene",
                plural(*bounce, "bounce")
            )],
        ),
        Event::PhotonEnded { bounce, reason } => (
            LifeEvent::Ended {
                bounce: *bounce,
                reason: reason.to_string(),
            },
            vec![format!("  the path ends at bounce {bounce}: {reason}")],
        ),
        _ => return None,
    };
    Some(LifeStep { data, text })
}

/// "direct", "caustic", "direct, caustic" or "indirect".
fn class_name(flags: &PhotonFlags) -> String {
    let mut f = Vec::new();
    if flags.direct {
        f.push("direct");
    }
    if flags.caustic {
        f.push("caustic");
    }
    if f.is_empty() {
        "indirect".to_string()
    } else {
        f.join(", ")
    }
}

/// Russian roulette at a hit (Jensen, section 5.2): the number drawn, the thresholds,
/// the lobe for glass, and the power before and after.
fn roulette_step(e: &Event) -> Option<(LifeEvent, Vec<String>)> {
    let Event::PhotonRoulette {
        xi,
        p_diffuse,
        p_specular,
        decision,
        power_before,
        power_after,
        fresnel,
        lobe,
        glossy,
    } = e
    else {
        return None;
    };
    let (xi, pd, ps) = (Num::new(*xi), Num::new(*p_diffuse), Num::new(*p_specular));
    let (before, after) = (c3(*power_before), c3(*power_after));
    let g = glossy.as_ref().map(crate::glossy::glossy);
    let mut text = vec![format!(
        "    Russian roulette: ξ = {xi} against P_diffuse = {pd} and P_specular = {ps} (absorb above {}) → {}",
        Num::new(pd.get() + ps.get()),
        decision.name()
    )];
    if let Some((f, u)) = fresnel {
        text.push(format!(
            "    glass: Fresnel F = {}, second number {} → {}",
            Num::new(*f),
            Num::new(*u),
            if matches!(lobe, Some(SpecularKind::Reflect)) {
                "reflect"
            } else {
                "refract"
            }
        ));
    }
    if let Some(g) = &g {
        text.push(format!("    {}", crate::glossy::glossy_text(g)));
    }
    text.push(format!("    power {} → {}", t3(&before), t3(&after)));
    let data = LifeEvent::Roulette {
        xi,
        p_diffuse: pd,
        p_specular: ps,
        decision: *decision,
        fresnel: Num::new(fresnel.map_or(0.0, |f| f.0)),
        fresnel_xi: Num::new(fresnel.map_or(0.0, |f| f.1)),
        lobe: crate::or_none::OrNone(*lobe),
        power_before: before,
        power_after: after,
        glossy: g,
    };
    Some((data, text))
}

/// A summary of photons `a..b` of a pass: the fates and the energy balance.
pub struct RangeSummary {
    /// First and one-past-last emission index.
    pub range: (u32, u32),
    /// Photons stored.
    pub stored: usize,
    /// The energy ledger per light.
    pub ledger: Vec<LightLedger>,
}

/// Traces photons `a..b` of `pass` again and sums where their power went.
pub fn trace_range(scene: &Scene, pass: &PhotonPass, a: u32, b: u32, seed: u64) -> RangeSummary {
    let mut r = Retrace::new(scene, pass, seed);
    for id in a..b {
        r.photon(id, &mut NoRecord);
    }
    RangeSummary {
        range: (a, b),
        stored: r.out.len(),
        ledger: r.ledger,
    }
}

/// The model of a range summary of map `map`'s pass in `scene`: per light, where the
/// power went, in numbers and sentences.
pub fn range_answer(r: &RangeSummary, scene: &Scene, map: MapKind) -> RangeAnswer {
    let lights = r
        .ledger
        .iter()
        .enumerate()
        .map(|(k, l)| {
            let mut a = LightAccount {
                light: k,
                photons: l.photons,
                emitted: d3(l.emitted),
                absorbed_per_bounce: l.absorbed.iter().map(|a| d3(*a)).collect(),
                roulette_deaths_per_bounce: l.roulette_deaths.clone(),
                escaped: d3(l.escaped),
                escaped_photons: l.escaped_count,
                cut: d3(l.truncated),
                imbalance: d3(l.imbalance()),
                expected_noise: Num::new(l.expected_noise()),
                text: Vec::new(),
            };
            a.text = ledger_text(k, l);
            a
        })
        .collect();
    RangeAnswer {
        schema_version: crate::SCHEMA_VERSION,
        scene: scene.path.display().to_string(),
        map: map.name().to_string(),
        range: [r.range.0, r.range.1],
        stored: r.stored,
        lights,
    }
}

/// `trace --range A..B` as text, from its model alone: the energy accounting of a run of
/// photons.
pub fn range_text(r: &RangeAnswer) -> String {
    let [lo, hi] = r.range;
    let mut out = format!(
        "photons {lo}..{hi} of the {} pass ({}): {} stored\n",
        r.map,
        plural(hi - lo, "photon"),
        r.stored
    );
    if r.map == MapKind::Caustic.name() {
        out.push_str(
            "  (energy accounting covers the global pass, whose photons leave in every direction)\n",
        );
    }
    for l in r.lights.iter().flat_map(|l| &l.text) {
        out.push_str(l);
        out.push('\n');
    }
    out
}

/// Energy accounting of one light's photons, in sentences (none for a light without
/// photons in the range).
fn ledger_text(k: usize, l: &LightLedger) -> Vec<String> {
    let mut out = Vec::new();
    let e = l.emitted.element_sum();
    if l.photons == 0 || e <= 0.0 {
        return out;
    }
    let pct = |x: f64| sig(x / e * 100.0);
    out.push(format!(
        "  light {k}: {}, emitted {} W",
        plural(l.photons, "photon"),
        t3(&d3(l.emitted))
    ));
    for (b, a) in l.absorbed.iter().enumerate() {
        let deaths = l.roulette_deaths.get(b).copied().unwrap_or(0);
        out.push(format!(
            "    bounce {b:>2}: absorbed {:>10} ({:>6}% of emitted), {deaths} {} ended by Russian roulette",
            sig(a.element_sum()),
            pct(a.element_sum()),
            if deaths == 1 { "photon" } else { "photons" }
        ));
    }
    out.push(format!(
        "    escaped: {} ({}%), {}",
        sig(l.escaped.element_sum()),
        pct(l.escaped.element_sum()),
        plural(l.escaped_count, "photon")
    ));
    if l.truncated.element_sum() > 0.0 {
        out.push(format!(
            "    cut at the bounce limit: {} ({}%)",
            sig(l.truncated.element_sum()),
            pct(l.truncated.element_sum())
        ));
    }
    let d = l.imbalance().element_sum();
    out.push(format!(
        "    emitted − absorbed − escaped − cut = {} ({}% of emitted); Russian roulette's noise predicts about ±{}%, shrinking as 1/√N",
        sig(d),
        pct(d),
        pct(l.expected_noise())
    ));
    out
}
