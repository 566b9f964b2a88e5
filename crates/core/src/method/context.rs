//! The eye pass's context for the settings' method: the render layer's
//! `Context::with_shading` takes the shading explicitly; these constructors take it
//! from the method the settings name, so a caller never picks it.

use super::get;
use crate::photon::PhotonMaps;
use crate::progress::{Progress, Silent};
use crate::render::{Context, IrradianceCache};
use crate::scene::Scene;
use crate::settings::Settings;

impl<'a> Context<'a> {
    /// The context for rendering `scene` with `settings` from `maps`, with its
    /// irradiance cache placed when the settings ask for one.
    pub fn new(scene: &'a Scene, settings: &'a Settings, maps: &'a PhotonMaps) -> Self {
        Self::with_progress(scene, settings, maps, &Silent)
    }

    /// The context without an irradiance cache: for what reads none (`query`, the
    /// stage dumps' second pass). Final gathering, where the settings ask for it, is then
    /// made uncached at each point.
    pub fn without_cache(scene: &'a Scene, settings: &'a Settings, maps: &'a PhotonMaps) -> Self {
        Self::with_cache(scene, settings, maps, None)
    }

    /// The context with `cache` already placed (serve keeps a run's cache and answers
    /// every question from it instead of placing it again).
    pub fn with_cache(
        scene: &'a Scene,
        settings: &'a Settings,
        maps: &'a PhotonMaps,
        cache: Option<&'a IrradianceCache>,
    ) -> Self {
        let shading = get(settings.render.method).shading(scene);
        Context::with_shading(scene, settings, maps, shading, cache)
    }

    /// [`Context::new`], reporting the cache's placement to `progress`.
    pub fn with_progress(
        scene: &'a Scene,
        settings: &'a Settings,
        maps: &'a PhotonMaps,
        progress: &dyn Progress,
    ) -> Self {
        Self::with_cache(scene, settings, maps, None).placing_cache(progress)
    }
}
