//! The settings of a scene file: the photon passes, the irradiance cache and the
//! render.

use super::*;

impl Ctx<'_> {
    pub(super) fn photons(&self, v: Option<&Value>, diag: f32) -> Result<PhotonSettings> {
        let empty = Map::new();
        let p = "photons";
        let m = match v {
            Some(v) => self.object(
                v,
                p,
                "the photon settings",
                &[
                    "global",
                    "caustic",
                    "gather",
                    "caustic_gather",
                    "max_radius",
                    "caustic_max_radius",
                    "final_gather",
                    "seed",
                    "estimator",
                    "filter",
                    "irradiance_cache",
                    "cache_error",
                    "cache_min_spacing",
                    "cache_max_spacing",
                ],
            )?,
            None => &empty,
        };
        let cache = self.cache(m, p, diag)?;
        let count = |v: &Value, p: &str| self.uint(v, p, 0, 100_000_000);
        let n = |v: &Value, p: &str| self.uint(v, p, 1, 100_000).map(|x| x as usize);
        Ok(PhotonSettings {
            global: self.opt(m, p, "global", DEFAULT_GLOBAL_PHOTONS, count)?,
            caustic: self.opt(m, p, "caustic", DEFAULT_CAUSTIC_PHOTONS, count)?,
            gather: self.opt(m, p, "gather", 100, n)?,
            caustic_gather: self.opt(m, p, "caustic_gather", 50, n)?,
            max_radius: self.opt(
                m,
                p,
                "max_radius",
                DEFAULT_RADIUS_FRACTION * diag,
                |v, p| self.positive(v, p),
            )?,
            caustic_max_radius: self.opt(
                m,
                p,
                "caustic_max_radius",
                DEFAULT_CAUSTIC_RADIUS_FRACTION * diag,
                |v, p| self.positive(v, p),
            )?,
            final_gather: self.opt(m, p, "final_gather", 0, |v, p| self.uint(v, p, 0, 4096))?
                as u32,
            seed: self.opt(m, p, "seed", 1, |v, p| self.uint(v, p, 0, u64::MAX))?,
            estimator: self.opt(m, p, "estimator", Estimator::Jensen, |v, p| {
                let s = self.string(v, p)?;
                Estimator::parse(s).ok_or_else(|| {
                    self.err(
                        p,
                        format!(
                            "unknown estimator {}; expected jensen or unbiased",
                            quoted(s)
                        ),
                    )
                })
            })?,
            filter: self.opt(m, p, "filter", Filter::Box, |v, p| {
                let s = self.string(v, p)?;
                Filter::parse(s).ok_or_else(|| {
                    self.err(
                        p,
                        format!(
                            "unknown filter {}; expected none, cone or gaussian",
                            quoted(s)
                        ),
                    )
                })
            })?,
            cache,
        })
    }

    /// The irradiance-cache keys of the "photons" section.
    pub(super) fn cache(
        &self,
        m: &Map<String, Value>,
        p: &str,
        diag: f32,
    ) -> Result<CacheSettings> {
        let enabled = self.opt(m, p, "irradiance_cache", true, |v, p| {
            v.as_bool()
                .ok_or_else(|| self.err(p, format!("expected true or false, found {}", kind_of(v))))
        })?;
        let error = self.opt(m, p, "cache_error", DEFAULT_CACHE_ERROR, |v, p| {
            let a = self.positive(v, p)?;
            if a > 1.0 {
                return Err(self.err(p, format!("must be at most 1, got {}", self.written(p))));
            }
            Ok(a)
        })?;
        let spacing = |key: &str, fraction: f32| {
            self.opt(m, p, key, fraction * diag, |v, p| self.positive(v, p))
        };
        let min_spacing = spacing("cache_min_spacing", DEFAULT_CACHE_MIN_SPACING_FRACTION)?;
        let max_spacing = spacing("cache_max_spacing", DEFAULT_CACHE_MAX_SPACING_FRACTION)?;
        if min_spacing > max_spacing {
            // The values as written, or the defaults as computed where a key is absent.
            let shown = |key: &str, v: f32| {
                if m.contains_key(key) {
                    self.written(&join(p, key))
                } else {
                    format!("{v} (its default)")
                }
            };
            return Err(self.err(
                &join(p, "cache_min_spacing"),
                format!(
                    "{} is larger than cache_max_spacing {}",
                    shown("cache_min_spacing", min_spacing),
                    shown("cache_max_spacing", max_spacing)
                ),
            ));
        }
        Ok(CacheSettings {
            enabled,
            error,
            min_spacing,
            max_spacing,
        })
    }

    pub(super) fn render(
        &self,
        v: Option<&Value>,
        width: u32,
        height: u32,
        spp: u32,
    ) -> Result<RenderSettings> {
        let empty = Map::new();
        let p = "render";
        let m = match v {
            Some(v) => self.object(
                v,
                p,
                "the render settings",
                &[
                    "method",
                    "exposure",
                    "max_depth",
                    "shadow_rays",
                    "penumbra_rays",
                    "edge_samples",
                ],
            )?,
            None => &empty,
        };
        Ok(RenderSettings {
            method: self.opt(m, p, "method", Method::Jensen, |v, p| {
                let s = self.string(v, p)?;
                Method::parse(s).ok_or_else(|| {
                    self.err(
                        p,
                        format!(
                            "unknown method {}; expected jensen, seed, seed-as-written, pathtrace or sppm",
                            quoted(s)
                        ),
                    )
                })
            })?,
            exposure: self.opt(m, p, "exposure", 1.0, |v, p| self.positive(v, p))?,
            max_depth: self.opt(m, p, "max_depth", 16, |v, p| self.uint(v, p, 1, 1000))? as u32,
            shadow_rays: self.opt(m, p, "shadow_rays", 16, |v, p| self.uint(v, p, 1, 4096))? as u32,
            penumbra_rays: self.opt(m, p, "penumbra_rays", 64, |v, p| self.uint(v, p, 0, 4096))?
                as u32,
            edge_samples: self.opt(m, p, "edge_samples", 16, |v, p| self.uint(v, p, 0, 4096))?
                as u32,
            width,
            height,
            spp,
        })
    }
}
