//! One pixel's statistics in progressive photon mapping and the rule that updates
//! them after each photon pass (Hachisuka, Ogaki and Jensen 2008, section 4.2;
//! Hachisuka and Jensen 2009, section 3).
//!
//! A pixel keeps its gather radius R, its accumulated photon count N and its
//! accumulated flux τ. After an iteration that found M new photons with flux Φ inside
//! R, a fraction α of the new photons is kept:
//!
//! ```text
//! N_{i+1} = N_i + α M_i
//! R_{i+1} = R_i √((N_i + α M_i) / (N_i + M_i))
//! τ_{i+1} = (τ_i + Φ_i) R_{i+1}² / R_i²
//! ```
//!
//! so the density N/(π R²) stays the same while R shrinks, and the radiance is
//! L = τ / (π R² N_emitted).

use crate::material::Rgb;
use glam::DVec3;

/// A pixel's progressive statistics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SppmPixel {
    /// Gather radius R_i.
    pub r: f32,
    /// Accumulated photon count N_i (fractional: α M is not a whole number).
    pub n: f64,
    /// Accumulated flux τ_i, already multiplied by each iteration's path weight β and
    /// BRDF (Hachisuka and Jensen 2009 store it per visible point; SPPM's visible point
    /// moves each iteration, so β goes into Φ before it is added).
    pub tau: DVec3,
    /// Sum over iterations of the light that needs no photons (emission seen through
    /// specular surfaces, and direct light when it comes from shadow rays).
    pub direct: DVec3,
}

/// What one iteration brought a pixel.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct IterationGather {
    /// M_i, photons found within R_i.
    pub m: u32,
    /// Φ_i = β Σ f_r Φ_p over those photons, divided by `coverage`.
    pub phi: DVec3,
    /// The fraction of the disc of radius R_i that lies on the visible point's surface
    /// where photons can land (1 away from edges; see `sppm::gather`); 0 when
    /// nothing was gathered.
    pub coverage: f32,
}

impl SppmPixel {
    /// A pixel that starts with radius `r0` and nothing accumulated.
    pub fn new(r0: f32) -> Self {
        SppmPixel {
            r: r0,
            n: 0.0,
            tau: DVec3::ZERO,
            direct: DVec3::ZERO,
        }
    }

    /// Applies the progressive update with `alpha` after an iteration that found `g`.
    /// An iteration that found no photon changes nothing (the ratio would be 0/0).
    pub fn update(&mut self, g: &IterationGather, alpha: f64) {
        if g.m == 0 {
            return;
        }
        let m = g.m as f64;
        let n_new = self.n + alpha * m;
        let ratio = n_new / (self.n + m);
        let r_new = (self.r as f64 * ratio.sqrt()) as f32;
        // R_{i+1}²/R_i² is the ratio itself; using it directly avoids rounding R twice.
        self.tau = (self.tau + g.phi) * ratio;
        self.n = n_new;
        self.r = r_new;
    }

    /// Radiance after `iterations` iterations whose photons carried 1/iterations each
    /// of the emitted power per pass: L = direct/i + τ/(π R² i).
    pub fn radiance(&self, iterations: u32) -> Rgb {
        if iterations == 0 {
            return Rgb::ZERO;
        }
        let k = iterations as f64;
        let r2 = self.r as f64 * self.r as f64;
        let photons = if r2 > 0.0 {
            self.tau / (std::f64::consts::PI * r2 * k)
        } else {
            DVec3::ZERO
        };
        (self.direct / k + photons).as_vec3()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn update_keeps_the_flux_density_while_the_radius_shrinks() {
        // Each pass brings λ photons per unit area, each of flux φ: M_i = λ π R_i²
        // (rounded) and Φ_i = M_i φ. Then τ/R² grows by Φ_i/R_i² per pass, so after k
        // passes τ/(π R² k) = λ φ up to the rounding of M_i (under 1/M_i, here < 0.2%).
        let (lambda, phi, alpha) = (1.0e5f64, 1.0e-3f64, 2.0 / 3.0);
        let mut p = SppmPixel::new(0.5);
        let k = 40;
        for _ in 0..k {
            let m = (lambda * std::f64::consts::PI * (p.r as f64).powi(2)).round() as u32;
            p.update(
                &IterationGather {
                    m,
                    phi: DVec3::splat(m as f64 * phi),
                    coverage: 1.0,
                },
                alpha,
            );
        }
        let l = p.radiance(k).x as f64;
        assert!((l - lambda * phi).abs() < 2e-3 * lambda * phi, "{l}");
        // With M_i ∝ R_i², R_i² falls roughly as i^−(1−α) = i^(−1/3): 40^(−1/6) = 0.54.
        assert!(p.r < 0.5 * 0.7 && p.r > 0.5 * 0.4, "radius {}", p.r);
    }

    #[test]
    fn first_update_follows_the_paper() {
        // From N = 0: N₁ = α M, R₁ = R₀ √α, τ₁ = Φ α.
        let mut p = SppmPixel::new(2.0);
        p.update(
            &IterationGather {
                m: 30,
                phi: DVec3::splat(3.0),
                coverage: 1.0,
            },
            0.5,
        );
        assert!((p.n - 15.0).abs() < 1e-12);
        assert!((p.r as f64 - 2.0 * 0.5f64.sqrt()).abs() < 1e-6);
        assert!((p.tau.x - 1.5).abs() < 1e-12);
        // Nothing found: nothing changes.
        let q = p;
        p.update(&IterationGather::default(), 0.5);
        assert_eq!(p, q);
    }
}
