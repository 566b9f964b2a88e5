//! Stochastic progressive photon mapping (Hachisuka and Jensen 2009): iterations of eye
//! paths and photon passes, with per-pixel radii that shrink. Its image is made by
//! passes over the whole frame, so it renders the frame itself, and a pixel's story is
//! its statistics over the iterations.

use super::{FrameSearch, Method, PixelStory, RenderOptions, Rendered};
use crate::error::Result;
use crate::photon::Use;
use crate::progress::Progress;
use crate::record::NoRecord;
use crate::render::sppm::{self, pixel_steps};
use crate::render::{Context, Eye, Shading};
use crate::scene::Scene;
use crate::settings::{MethodName, Settings};

/// What `Sppm::render` asks the render to keep: only the last iteration's maps
/// (`k % u32::MAX` is never 0 for the iterations a run can have), so that
/// `render::sppm::memory::sppm_bytes` with it counts one snapshot.
pub const KEEP_LAST: u32 = u32::MAX;

/// Stochastic progressive photon mapping.
pub struct Sppm;

impl Method for Sppm {
    fn name(&self) -> MethodName {
        MethodName::registered("sppm")
    }

    fn summary(&self) -> &'static str {
        "stochastic progressive photon mapping (Hachisuka and Jensen 2009): per-pixel radii that shrink over iterations of eye paths and photons"
    }

    fn shading(&self, scene: &Scene) -> Shading {
        Shading {
            eye: Eye::SppmVisible,
            final_gathers: false,
            global_photons: Use::All,
            edge_supersamples: false,
            planted: scene.planted,
        }
    }

    // SPPM traces its own photons, a pass per iteration.
    fn reads_global_map(&self) -> bool {
        false
    }

    fn reads_caustic_map(&self) -> bool {
        false
    }

    fn samples(&self, settings: &Settings) -> (u32, &'static str) {
        (settings.sppm.iterations, "iterations")
    }

    fn render(
        &self,
        ctx: &Context,
        opts: &RenderOptions,
        progress: &dyn Progress,
    ) -> Result<Rendered> {
        let sppm_opts = sppm::SppmOptions {
            snapshot_every: opts.keep_state.then_some(KEEP_LAST),
            budget: opts.budget,
            ..sppm::SppmOptions::default()
        };
        // The passes are recorded when the caller named a file for them (the run
        // cache, the server's session): a pixel's story then reads them.
        let record = sppm::recorded::registry::recording(ctx.scene, ctx.settings);
        let mut run =
            sppm::render_sppm_recording(ctx.scene, ctx.settings, &sppm_opts, record, progress)?;
        let s = &ctx.settings.sppm;
        let summary = run.stats.last().map(|last| {
            format!(
                "sppm: {} iterations of {} photons (alpha {}), {} photons emitted; mean radius {:.4} (from R0 = {:.4}), mean N {:.1}",
                last.iteration,
                s.photons_per_iteration,
                s.alpha,
                last.emitted,
                last.mean_radius,
                run.initial_radius,
                last.mean_n
            )
        });
        Ok(Rendered {
            state: run.snapshots.pop(),
            passes: vec![
                ("  sppm eye paths", run.times[0]),
                ("  sppm photon passes", run.times[1]),
                ("  sppm gathers + updates", run.times[2]),
            ],
            summary: summary.into_iter().collect(),
            frame: run.frame,
        })
    }

    fn renders_whole_frames(&self) -> bool {
        true
    }

    /// The pixel's statistics over every iteration, computed for that pixel alone with
    /// the render's own functions, so its last radiance is the render's value bit for
    /// bit: from the run's recorded passes when it has them (a few photons read per
    /// iteration), else by tracing every pass again ([`pixel_steps`]). Interrupted, the
    /// story is cut short: the commands check the interrupt before they print, so it is
    /// never shown as complete.
    fn pixel_story(&self, ctx: &Context, x: u32, y: u32) -> PixelStory {
        PixelStory::Sppm(pixel_steps(ctx.scene, ctx.settings, x, y, None).unwrap_or_default())
    }

    /// Its last iteration with a visible point at the pixel, with the radius it
    /// gathered within (`None` when no iteration left one).
    fn frame_search(&self, ctx: &Context, x: u32, y: u32) -> Option<FrameSearch> {
        let PixelStory::Sppm(steps) = self.pixel_story(ctx, x, y) else {
            return None;
        };
        let last = steps.iter().rev().find(|s| s.visible)?;
        let iteration = last.iteration - 1;
        let (_, vp) = sppm::trace_visible(ctx.scene, ctx.settings, x, y, iteration, &mut NoRecord);
        vp.map(|vp| FrameSearch {
            vp,
            r: last.r_gather,
            iteration,
        })
    }
}
