//! The server's SPPM layers: the R, N and τ heatmaps of the run's last iteration, drawn
//! by the same code and colour scale as `dump --method sppm`'s radius-K.png, n-K.png and
//! tau-K.png, from the per-pixel state the run kept ([`Run::sppm`]).

use super::Run;
use crate::sppm::heatmap::{heatmap_scaled, shared_range, SnapshotMap};
use photonscope_core::error::{Error, Result};
use photonscope_figure::Figure;

/// The heatmap of `map` after the run's last iteration, each render pixel `scale`
/// picture pixels wide. Its colour bar spans the last iteration's values (a dump's
/// spans the iterations it keeps).
pub fn layer_figure(run: &Run, scale: u32, map: SnapshotMap) -> Result<Figure> {
    let s = run.sppm.as_ref().ok_or_else(|| {
        Error::input(format!(
            "the layer {} is drawn for an sppm run only (--method sppm)",
            map.layer()
        ))
    })?;
    let r = &run.settings.render;
    let r0 = photonscope_core::render::sppm::initial_radius(run.scene, run.settings);
    let range = shared_range(std::slice::from_ref(s), map);
    heatmap_scaled(
        s,
        (r.width, r.height),
        map,
        (range, "the range of the last iteration"),
        &run.scene_name(),
        (run.settings, r0),
        scale,
    )
}
