//! What sent each photon of an estimate to the gather point: the photon is traced again
//! by the tracer's own deterministic code (`trace_one`, as `photonscope trace --stored`
//! does) and its events read: the hit before the one that stored it, and the bounce
//! kinds of its path.

use crate::gather::{GatherView, PhotonSource};
use crate::text::Names;
use crate::trace::trace_one;
use photonscope_core::material::Rgb;
use photonscope_core::photon::MapStage;
use photonscope_core::record::{Decision, Event};

/// Fills `v`'s origins (each photon's sender and path class, and the table), unless the
/// photons are another program's or the traced photons were not kept.
pub fn attach(v: &mut GatherView, names: &Names, seed: u64) {
    if !names.traceable() || v.photons.is_empty() {
        return;
    }
    let stage = names.maps.stage(v.kind());
    let sources: Option<Vec<(PhotonSource, Rgb)>> = v
        .photons
        .iter()
        .map(|p| {
            let c = &p.contribution;
            let term = Rgb::new(c[0].get() as f32, c[1].get() as f32, c[2].get() as f32);
            source(names, stage, p.photon, p.emission, seed).map(|s| (s, term))
        })
        .collect();
    if let Some(s) = sources {
        v.set_origins(s);
    }
}

/// Where stored photon `stored` (emission `emission`) of `stage` came from, or `None`
/// when tracing it again does not store it (the traced photons were not kept).
fn source(
    names: &Names,
    stage: &MapStage,
    stored: u32,
    emission: u32,
    seed: u64,
) -> Option<PhotonSource> {
    let life = trace_one(names.scene, &stage.pass, emission, seed);
    let k = life
        .stored
        .iter()
        .position(|(i, _)| *i == stored as usize)?;
    // The hits so far: each one's object and the kind of bounce taken there.
    let mut hits: Vec<(u32, Option<Decision>)> = Vec::new();
    let mut light = 0usize;
    let mut seen = 0usize;
    for e in &life.events {
        match e {
            Event::PhotonEmitted { light: l, .. } => light = *l,
            Event::PhotonHit { object, .. } => hits.push((*object, None)),
            Event::PhotonRoulette { decision, .. } => {
                if let Some(h) = hits.last_mut() {
                    h.1 = Some(*decision);
                }
            }
            Event::PhotonStored { .. } if seen == k => {
                // The storing hit is the last; the one before it sent the photon here.
                let before = &hits[..hits.len().saturating_sub(1)];
                let bounces: Vec<&str> = before
                    .iter()
                    .map(|h| match h.1 {
                        Some(Decision::Specular) => "S",
                        _ => "D",
                    })
                    .collect();
                let mut path = vec!["L"];
                path.extend(path_class(&bounces));
                path.push("D");
                let (sent_by, object) = match before.last() {
                    Some(&(o, _)) => (names.object(o), o as i64),
                    None => (format!("light {light}"), -1),
                };
                return Some(PhotonSource {
                    sent_by,
                    object,
                    path: path.join(" "),
                });
            }
            Event::PhotonStored { .. } => seen += 1,
            _ => {}
        }
    }
    None
}

/// The bounces between the light and the storing hit in Heckbert's notation, a run of
/// two or more alike written once with `+` (D D D → D+): the classes a student reads
/// (L D D: one bounce; L D+ D: more; L S+ D: a caustic) rather than one row per depth.
/// The photon's own trace gives its exact path.
fn path_class<'a>(bounces: &[&'a str]) -> Vec<&'a str> {
    let mut out: Vec<&'a str> = Vec::new();
    let mut i = 0;
    while i < bounces.len() {
        let run = bounces[i..]
            .iter()
            .take_while(|b| **b == bounces[i])
            .count();
        out.push(match (bounces[i], run) {
            (b, 1) => b,
            ("S", _) => "S+",
            _ => "D+",
        });
        i += run;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::path_class;

    #[test]
    fn runs_of_one_bounce_kind_are_written_once() {
        assert_eq!(path_class(&[]), Vec::<&str>::new());
        assert_eq!(path_class(&["D"]), ["D"]);
        assert_eq!(path_class(&["D", "D", "D"]), ["D+"]);
        assert_eq!(path_class(&["S", "S", "D", "S"]), ["S+", "D", "S"]);
    }
}
