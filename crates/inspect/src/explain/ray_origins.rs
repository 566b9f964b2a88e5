//! Where one final gather's light came from: its rays grouped by the surface each
//! reached (after the mirrors and glass it passed through, which are named), with each
//! group's share of the gather's Σ L. Escaped rays, rays that hit a light and rays that
//! were not traced are their own rows. The shares of a channel add up to 1.

use crate::gather::percent;
use crate::text::{plural, Names};
use crate::values::{c3, t3, Num3};
use photonscope_core::material::Rgb;
use photonscope_core::record::{Event, GatherOutcome, SpecularPasses};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// How a gather ray ended, as the origins table groups rays.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum End {
    /// On a diffuse or glossy surface (read there, or taken one bounce further).
    Surface,
    /// On a light's surface: brings nothing (the light seen from here is its shadow
    /// rays' part).
    Light,
    /// Ended in mirrors and glass (absorbed, or the maximum depth).
    Lost,
    /// Left the scene.
    Escaped,
    /// Pointed below the geometric surface and was not traced.
    Below,
}

/// The way one gather ray went: what it passed through and where it ended.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(super) struct Way {
    end: End,
    surface: Option<u32>,
    through: Vec<u32>,
}

impl Way {
    /// The way of a recorded ray.
    pub(super) fn of(
        outcome: GatherOutcome,
        surface: Option<u32>,
        through: &SpecularPasses,
    ) -> Self {
        let end = match outcome {
            GatherOutcome::Escaped => End::Escaped,
            GatherOutcome::Light => End::Light,
            GatherOutcome::Below => End::Below,
            GatherOutcome::Lost => End::Lost,
            _ => End::Surface,
        };
        Way {
            end,
            surface: if end == End::Escaped { None } else { surface },
            through: through.objects().to_vec(),
        }
    }

    /// The mirrors and glass passed through, by name, in order.
    pub(super) fn through_names(&self, names: &Names) -> Vec<String> {
        self.through.iter().map(|&o| names.object(o)).collect()
    }

    /// The passes in words, a run through one object said once with its count: "object
    /// 5 (sphere, material glass) ×2".
    fn passes(&self, names: &Names) -> String {
        let mut runs: Vec<(u32, u32)> = Vec::new();
        for &o in &self.through {
            match runs.last_mut() {
                Some((last, n)) if *last == o => *n += 1,
                _ => runs.push((o, 1)),
            }
        }
        runs.iter()
            .map(|&(o, n)| match n {
                1 => names.object(o),
                _ => format!("{} ×{n}", names.object(o)),
            })
            .collect::<Vec<_>>()
            .join(", then ")
    }

    /// Where the ray went, in words.
    pub(super) fn words(&self, names: &Names) -> String {
        let at = self.surface.map_or(String::new(), |o| names.object(o));
        let end = match self.end {
            End::Surface => at,
            End::Light => format!("{at}, which counts as its shadow rays' part"),
            End::Lost => format!("ended in mirrors and glass at {at}"),
            End::Escaped => "escaped the scene".to_string(),
            End::Below => "not traced: it pointed below the geometric surface".to_string(),
        };
        if self.through.is_empty() {
            end
        } else {
            format!("through {}, then {end}", self.passes(names))
        }
    }
}

/// One group of a gather's rays: those that went the same way.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RayOrigin {
    /// Where they went, in words (as a ray's `reached`).
    pub reached: String,
    /// The object they ended on (−1: none, they escaped or were not traced).
    pub object: i64,
    /// The mirrors and glass they passed through, in order (object names).
    pub through: Vec<String>,
    /// Rays in the group.
    pub rays: u32,
    /// Σ L of the group's rays.
    pub sum: Num3,
    /// The group's share of the gather's Σ L per channel (r, g, b): each channel's
    /// shares add up to 1 over the rows (all 0 in a channel the gather brings nothing in).
    pub share: Num3,
    /// The row in words.
    pub text: String,
}

/// A gather's rays by where they went, largest share of Σ L first.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RayOrigins {
    /// Rays in the gather.
    pub rays: u32,
    /// The groups; their rays add up to `rays`.
    pub rows: Vec<RayOrigin>,
    /// The table's heading.
    pub text: String,
}

impl RayOrigins {
    /// The heading and the rows, as lines of text.
    pub fn lines(&self) -> Vec<String> {
        let mut out = vec![self.text.clone()];
        out.extend(self.rows.iter().map(|r| format!("  {}", r.text)));
        out
    }
}

/// The final-gather rays among `events`, grouped by where they went.
pub fn origins<'a>(events: impl IntoIterator<Item = &'a Event>, names: &Names) -> RayOrigins {
    let mut groups: Vec<(Way, u32, Rgb)> = Vec::new();
    let (mut rays, mut total) = (0u32, Rgb::ZERO);
    for e in events {
        let Event::FinalGatherRay {
            surface,
            through,
            outcome,
            radiance,
            ..
        } = e
        else {
            continue;
        };
        let way = Way::of(*outcome, *surface, through);
        match groups.iter_mut().find(|g| g.0 == way) {
            Some(g) => {
                g.1 += 1;
                g.2 += *radiance;
            }
            None => groups.push((way, 1, *radiance)),
        }
        rays += 1;
        total += *radiance;
    }
    // Largest Σ L (channels summed) first; ties in the order of the ways.
    groups.sort_by(|a, b| {
        b.2.element_sum()
            .total_cmp(&a.2.element_sum())
            .then_with(|| a.0.cmp(&b.0))
    });
    let share_of = |l: Rgb| {
        let t = total.to_array();
        let s = l.to_array();
        let k = |c: usize| if t[c] > 0.0 { s[c] / t[c] } else { 0.0 };
        Rgb::new(k(0), k(1), k(2))
    };
    let rows = groups
        .into_iter()
        .map(|(way, n, l)| {
            let (sum, share) = (c3(l), c3(share_of(l)));
            let reached = way.words(names);
            let text = if l == Rgb::ZERO {
                format!("{}: {reached}, bring nothing", plural(n, "ray"))
            } else {
                format!(
                    "{}: {reached}, Σ L = {}, {} of the red, {} of the green, {} of the blue",
                    plural(n, "ray"),
                    t3(&sum),
                    percent(share[0].get()),
                    percent(share[1].get()),
                    percent(share[2].get())
                )
            };
            RayOrigin {
                reached,
                object: way.surface.map_or(-1, |o| o as i64),
                through: way.through_names(names),
                rays: n,
                sum,
                share,
                text,
            }
        })
        .collect();
    RayOrigins {
        rays,
        rows,
        text: format!(
            "where the light came from: the {} by the surface each reached (mirrors and glass on the way named), with their share of Σ L = {}",
            plural(rays, "ray"),
            t3(&c3(total))
        ),
    }
}
