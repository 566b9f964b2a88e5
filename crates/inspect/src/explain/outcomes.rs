//! One gather's rays counted by how they ended (the counts add up to the rays), with
//! the radiance each kind of ray brings back: the model's numbers and their words.

use super::model::{GatherOutcomes, OutcomeCount};
use crate::values::{c3, t3};
use photonscope_core::material::Rgb;
use photonscope_core::record::{Event, GatherOutcome};

/// The outcomes of the final-gather rays among `events` (other events are skipped).
pub fn outcomes<'a>(events: impl IntoIterator<Item = &'a Event>) -> GatherOutcomes {
    let mut counts = [(0u32, Rgb::ZERO); GatherOutcome::ALL.len()];
    let (mut rays, mut sum) = (0u32, Rgb::ZERO);
    for e in events {
        if let Event::FinalGatherRay {
            outcome, radiance, ..
        } = e
        {
            let at = GatherOutcome::ALL
                .iter()
                .position(|o| o == outcome)
                .expect("ALL lists every outcome");
            counts[at].0 += 1;
            counts[at].1 += *radiance;
            rays += 1;
            sum += *radiance;
        }
    }
    let outcomes: Vec<OutcomeCount> = GatherOutcome::ALL
        .iter()
        .zip(counts)
        .filter(|(_, (n, _))| *n > 0)
        .map(|(o, (n, l))| {
            let s = c3(l);
            let text = match (o, l == Rgb::ZERO) {
                (_, true) => format!("{n} {}", o.phrase()),
                _ => format!("{n} {}: Σ L = {}", o.phrase(), t3(&s)),
            };
            OutcomeCount {
                outcome: *o,
                rays: n,
                sum: s,
                text,
            }
        })
        .collect();
    let terms: Vec<String> = outcomes.iter().map(|o| o.rays.to_string()).collect();
    let total = c3(sum);
    let text = format!(
        "{} = {rays} rays; Σ L over all of them = {}",
        terms.join(" + "),
        t3(&total)
    );
    GatherOutcomes {
        rays,
        outcomes,
        sum: total,
        text,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    fn ray(index: u32, outcome: GatherOutcome, l: f32) -> Event {
        Event::FinalGatherRay {
            index,
            dir: Vec3::Y,
            end: None,
            photon: None,
            surface: None,
            through: Default::default(),
            outcome,
            radiance: Rgb::splat(l),
        }
    }

    #[test]
    fn counts_add_up_and_sums_split_by_outcome() {
        let evs = [
            ray(0, GatherOutcome::Diffuse, 1.0),
            ray(1, GatherOutcome::Escaped, 0.0),
            Event::Miss { depth: 0 },
            ray(2, GatherOutcome::Diffuse, 2.0),
            ray(3, GatherOutcome::Further, 0.5),
        ];
        let o = outcomes(&evs);
        assert_eq!(o.rays, 4);
        let names: Vec<_> = o
            .outcomes
            .iter()
            .map(|c| (c.outcome.name(), c.rays))
            .collect();
        assert_eq!(names, [("diffuse", 2), ("further", 1), ("escaped", 1)]);
        assert_eq!(o.outcomes[0].sum[0].get(), 3.0);
        assert_eq!(o.sum[1].get(), 3.5);
        assert!(o.text.starts_with("2 + 1 + 1 = 4 rays"), "{}", o.text);
        assert_eq!(
            o.outcomes[2].text,
            format!("1 {}", GatherOutcome::Escaped.phrase())
        );
    }
}
