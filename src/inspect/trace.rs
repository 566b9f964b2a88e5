//! `trace`: the life of one photon, or a summary of many, from the tracer's own events.

use super::json::{dvec3, num, obj, rgb, vec3, with_glossy};
use super::text::{c3, plural, sig, v3, Names};
use crate::light::Light;
use crate::photon::{
    trace_photon, Emitters, LightLedger, MapKind, MapStage, PhotonAnomalies, PhotonPass,
    TracedPhoton,
};
use crate::record::{Event, EventLog, NoRecord, PhotonFlags, Recorder, SpecularKind};
use crate::scene::Scene;
use serde_json::Value;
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
        trace_photon(
            self.scene,
            &self.emitters,
            self.pass.kind,
            id,
            self.seed,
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

/// The life of a photon as text.
pub fn life_text(l: &PhotonLife, scene: &Scene, names: &Names) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "photon {} of {} emitted for the {} map",
        l.id,
        l.emitted,
        l.map.name()
    );
    if l.events.is_empty() {
        let _ = writeln!(
            out,
            "  it carries no power: its direction leaves an area light backwards, or no light has photons for this map, so nothing is traced"
        );
    }
    let mut stored = l.stored.iter();
    for e in &l.events {
        match e {
            Event::PhotonEmitted { .. } => emitted_text(&mut out, e, scene),
            Event::PhotonHit {
                bounce,
                object,
                p,
                n,
                ns,
                ..
            } => {
                let _ = writeln!(
                    out,
                    "  bounce {bounce}: hits {} at {}, normal {}{}",
                    names.object(*object),
                    v3(*p),
                    v3(*n),
                    super::text::shading_normal_text(*ns)
                );
            }
            Event::PhotonStored { map, flags, power } => {
                let idx = stored.next().map_or(0, |s| s.0);
                let _ = writeln!(
                    out,
                    "    stored in the {} map as photon {idx} ({}), power {}",
                    map.name(),
                    class_name(flags),
                    c3(*power)
                );
            }
            Event::PhotonRoulette { .. } => roulette_text(&mut out, e),
            Event::PhotonEscaped { bounce } => {
                let _ = writeln!(
                    out,
                    "  after {} it leaves the scene",
                    plural(*bounce, "bounce")
                );
            }
            Event::PhotonEnded { bounce, reason } => {
                let _ = writeln!(out, "  the path ends at bounce {bounce}: {reason}");
            }
            _ => {}
        }
    }
    out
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

/// Where the photon starts: its light, how the light was chosen, origin, direction, power.
fn emitted_text(out: &mut String, e: &Event, scene: &Scene) {
    let Event::PhotonEmitted {
        light,
        light_probability,
        origin,
        dir,
        power,
        ..
    } = e
    else {
        return;
    };
    let kind = match scene.lights[*light] {
        Light::Point { .. } => "point light, uniform over the sphere",
        Light::Area { .. } => "area light, cosine-distributed from a uniform point",
    };
    let _ = writeln!(
        out,
        "  emitted by light {light} ({kind}): each light gets a run of emission indices in proportion to its power; this light has {}% of them",
        sig(*light_probability as f64 * 100.0)
    );
    let _ = writeln!(
        out,
        "  origin {}, direction {}, power {}",
        v3(*origin),
        v3(*dir),
        c3(*power)
    );
}

/// Russian roulette at a hit (Jensen, section 5.2): the number drawn, the thresholds,
/// the lobe for glass, and the power before and after.
fn roulette_text(out: &mut String, e: &Event) {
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
        return;
    };
    let _ = writeln!(
        out,
        "    Russian roulette: ξ = {} against P_diffuse = {} and P_specular = {} (absorb above {}) → {}",
        sig(*xi as f64),
        sig(*p_diffuse as f64),
        sig(*p_specular as f64),
        sig((*p_diffuse + *p_specular) as f64),
        decision.name()
    );
    if let Some((f, u)) = fresnel {
        let _ = writeln!(
            out,
            "    glass: Fresnel F = {}, second number {} → {}",
            sig(*f as f64),
            sig(*u as f64),
            if matches!(lobe, Some(SpecularKind::Reflect)) {
                "reflect"
            } else {
                "refract"
            }
        );
    }
    if let Some(g) = glossy {
        let _ = writeln!(out, "    {}", g.describe());
    }
    let _ = writeln!(
        out,
        "    power {} → {}",
        c3(*power_before),
        c3(*power_after)
    );
}

/// The life of a photon as JSON.
pub fn life_json(l: &PhotonLife, names: &Names) -> Value {
    let mut stored = l.stored.iter();
    let events: Vec<Value> = l
        .events
        .iter()
        .map(|e| match e {
            Event::PhotonEmitted {
                id,
                light,
                light_probability,
                origin,
                dir,
                power,
            } => obj([
                ("event", Value::from("emitted")),
                ("id", Value::from(*id)),
                ("light", Value::from(*light)),
                ("light_probability", num(*light_probability as f64)),
                ("origin", vec3(*origin)),
                ("direction", vec3(*dir)),
                ("power", rgb(*power)),
            ]),
            Event::PhotonHit {
                bounce,
                object,
                material,
                p,
                n,
                ns,
            } => super::json::with_shading_normal(
                obj([
                    ("event", Value::from("hit")),
                    ("bounce", Value::from(*bounce)),
                    ("object", Value::from(*object)),
                    ("object_name", Value::from(names.object(*object))),
                    ("material", Value::from(names.material(*material))),
                    ("point", vec3(*p)),
                    ("normal", vec3(*n)),
                ]),
                *ns,
            ),
            Event::PhotonStored { map, flags, power } => obj([
                ("event", Value::from("stored")),
                ("map", Value::from(map.name())),
                (
                    "stored_index",
                    Value::from(stored.next().map_or(0, |s| s.0)),
                ),
                ("direct", Value::from(flags.direct)),
                ("caustic", Value::from(flags.caustic)),
                ("power", rgb(*power)),
            ]),
            Event::PhotonRoulette {
                xi,
                p_diffuse,
                p_specular,
                decision,
                power_before,
                power_after,
                fresnel,
                lobe,
                glossy,
            } => with_glossy(
                obj([
                    ("event", Value::from("roulette")),
                    ("xi", num(*xi as f64)),
                    ("p_diffuse", num(*p_diffuse as f64)),
                    ("p_specular", num(*p_specular as f64)),
                    ("decision", Value::from(decision.name())),
                    ("fresnel", num(fresnel.map_or(0.0, |f| f.0) as f64)),
                    ("fresnel_xi", num(fresnel.map_or(0.0, |f| f.1) as f64)),
                    ("lobe", Value::from(lobe.map_or("none", |k| k.name()))),
                    ("power_before", rgb(*power_before)),
                    ("power_after", rgb(*power_after)),
                ]),
                *glossy,
            ),
            Event::PhotonEscaped { bounce } => obj([
                ("event", Value::from("escaped")),
                ("bounce", Value::from(*bounce)),
            ]),
            Event::PhotonEnded { bounce, reason } => obj([
                ("event", Value::from("ended")),
                ("bounce", Value::from(*bounce)),
                ("reason", Value::from(*reason)),
            ]),
            other => obj([("event", Value::from(other.kind()))]),
        })
        .collect();
    let stored: Vec<Value> = l
        .stored
        .iter()
        .map(|(i, p)| super::dump::photon_json(*i, p))
        .collect();
    obj([
        ("schema_version", Value::from(super::dump::SCHEMA_VERSION)),
        ("map", Value::from(l.map.name())),
        ("emission", Value::from(l.id)),
        ("emitted", Value::from(l.emitted)),
        ("events", Value::Array(events)),
        ("stored", Value::Array(stored)),
    ])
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

/// Energy accounting of one light's photons, as lines of text.
pub fn ledger_text(out: &mut String, k: usize, l: &LightLedger) {
    let e = l.emitted.element_sum();
    if l.photons == 0 || e <= 0.0 {
        return;
    }
    let pct = |x: f64| sig(x / e * 100.0);
    let _ = writeln!(
        out,
        "  light {k}: {}, emitted {} W",
        plural(l.photons, "photon"),
        super::text::c3(l.emitted.as_vec3())
    );
    for (b, a) in l.absorbed.iter().enumerate() {
        let deaths = l.roulette_deaths.get(b).copied().unwrap_or(0);
        let _ = writeln!(
            out,
            "    bounce {b:>2}: absorbed {:>10} ({:>6}% of emitted), {deaths} {} ended by Russian roulette",
            sig(a.element_sum()),
            pct(a.element_sum()),
            if deaths == 1 { "photon" } else { "photons" }
        );
    }
    let _ = writeln!(
        out,
        "    escaped: {} ({}%), {}",
        sig(l.escaped.element_sum()),
        pct(l.escaped.element_sum()),
        plural(l.escaped_count, "photon")
    );
    if l.truncated.element_sum() > 0.0 {
        let _ = writeln!(
            out,
            "    cut at the bounce limit: {} ({}%)",
            sig(l.truncated.element_sum()),
            pct(l.truncated.element_sum())
        );
    }
    let d = l.imbalance().element_sum();
    let _ = writeln!(
        out,
        "    emitted − absorbed − escaped − cut = {} ({}% of emitted); Russian roulette's noise predicts about ±{}%, shrinking as 1/√N",
        sig(d),
        pct(d),
        pct(l.expected_noise())
    );
}

/// A range summary as JSON.
pub fn range_json(r: &RangeSummary) -> Value {
    let lights: Vec<Value> = r
        .ledger
        .iter()
        .enumerate()
        .map(|(k, l)| {
            obj([
                ("light", Value::from(k)),
                ("photons", Value::from(l.photons)),
                ("emitted", dvec3(l.emitted)),
                (
                    "absorbed_per_bounce",
                    Value::Array(l.absorbed.iter().map(|a| dvec3(*a)).collect()),
                ),
                (
                    "roulette_deaths_per_bounce",
                    Value::from(l.roulette_deaths.clone()),
                ),
                ("escaped", dvec3(l.escaped)),
                ("escaped_photons", Value::from(l.escaped_count)),
                ("cut", dvec3(l.truncated)),
                ("imbalance", dvec3(l.imbalance())),
                ("expected_noise", num(l.expected_noise())),
            ])
        })
        .collect();
    obj([
        ("schema_version", Value::from(super::dump::SCHEMA_VERSION)),
        ("range", Value::from(vec![r.range.0, r.range.1])),
        ("stored", Value::from(r.stored)),
        ("lights", Value::Array(lights)),
    ])
}
