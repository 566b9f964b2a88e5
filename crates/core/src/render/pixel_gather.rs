//! A recorder that keeps, for one pixel, the gather steps at the diffuse surface that
//! matters most to it: the stage dumps' per-pixel record.

use crate::material::Rgb;
use crate::photon::{Bound, MapKind};
use crate::record::{Event, GatherRecord, Recorder};
use glam::Vec3;

/// One map's gather at a pixel's diffuse hit, without the photon table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GatherSummary {
    /// Gather radius r.
    pub r: f32,
    /// Photons found.
    pub found: usize,
    /// The limit that ended the search.
    pub bound: Bound,
    /// The radiance estimate.
    pub estimate: Rgb,
}

impl GatherSummary {
    fn of(g: &GatherRecord) -> Self {
        GatherSummary {
            r: g.r,
            found: g.found,
            bound: g.bound,
            estimate: g.estimate,
        }
    }
}

/// The diffuse hit of a pixel's first camera sample with the largest path weight
/// (after mirrors and glass the path may reach several; the one with the largest
/// product of lobe weights is the one the pixel mostly shows).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PixelGather {
    /// Product of the specular lobe weights (largest channel) on the way here.
    pub weight: f32,
    /// Point.
    pub p: Vec3,
    /// Normal.
    pub n: Vec3,
    /// Global-map gather, if one was made here.
    pub global: Option<GatherSummary>,
    /// Caustic-map gather, if one was made here.
    pub caustic: Option<GatherSummary>,
    /// Radiance leaving the point towards the eye.
    pub radiance: Rgb,
}

/// Records `PixelGather` for the first sample of a pixel.
#[derive(Clone, Debug, Default)]
pub struct PixelGatherRecorder {
    weights: Vec<f32>,
    current: Option<PixelGather>,
    /// The result.
    pub best: Option<PixelGather>,
    done: bool,
}

impl Recorder for PixelGatherRecorder {
    const ENABLED: bool = true;
    const DETAIL: bool = false;

    fn record(&mut self, event: Event) {
        if self.done {
            return;
        }
        match event {
            Event::CameraRay { .. } => {
                self.weights.clear();
                self.weights.push(1.0);
            }
            Event::Hit {
                depth, p, n, ns, ..
            } => {
                let w = self.weights.get(depth as usize).copied().unwrap_or(0.0);
                self.current = Some(PixelGather {
                    weight: w,
                    p,
                    // The normal the estimate filtered photons by.
                    n: ns.unwrap_or(n),
                    ..PixelGather::default()
                });
            }
            Event::Specular { depth, weight, .. } => {
                let d = depth as usize;
                let w = self.weights.get(d).copied().unwrap_or(0.0) * weight.max_element();
                self.weights.resize(d + 2, 0.0);
                self.weights[d + 1] = w;
            }
            // An empty map was not searched: the pixel has no gather from it.
            Event::Gather(g) if g.map_photons > 0 => {
                if let Some(c) = self.current.as_mut() {
                    match g.map {
                        MapKind::Global => c.global = Some(GatherSummary::of(&g)),
                        MapKind::Caustic => c.caustic = Some(GatherSummary::of(&g)),
                    }
                }
            }
            Event::Diffuse { total, .. } => {
                if let Some(mut c) = self.current.take() {
                    c.radiance = total;
                    if self.best.as_ref().is_none_or(|b| c.weight > b.weight) {
                        self.best = Some(c);
                    }
                }
            }
            Event::Sample { .. } => self.done = true,
            _ => {}
        }
    }
}
