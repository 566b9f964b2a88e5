//! Materials: Lambertian diffuse, perfect mirror, glass (Fresnel dielectric) and a
//! glossy Phong lobe with Lafortune and Willems's energy-conserving normalisation.
//!
//! Besides evaluating the BSDF, a material gives photon tracing its Russian-roulette
//! probabilities (Jensen, section 5.2): the chance that a photon with power Φ is
//! diffusely reflected is max(ρ_d ⊙ Φ) / max(Φ), the chance it is specularly
//! reflected or transmitted is max(ρ_s ⊙ Φ) / max(Φ), and the rest is absorption.

use crate::geometry::Normals;
use crate::rng::Sampler;
use crate::sampling::Frame;
use glam::Vec3;
use std::f32::consts::{FRAC_1_PI, PI};

/// Glossy lobes with a roughness below this are *sharp*: photons are not stored on
/// them (a density estimate over a disc would blur a lobe this narrow) and every
/// method follows them like a mirror, by sampling the lobe. Roughness 0.2 is a Phong
/// exponent of 48, whose lobe falls to half its peak 9.8° from the mirror direction.
pub const GLOSSY_STORE_MIN_ROUGHNESS: f32 = 0.2;

/// The modified Phong exponent of a glossy `roughness` in (0, 1]: e = 2/r² − 2, the
/// correspondence between a Phong exponent and a Beckmann roughness α = r
/// (Walter et al. 2007, eq. 33 read backwards): r = 1 is e = 0, the widest lobe.
#[inline]
pub fn phong_exponent(roughness: f32) -> f32 {
    (2.0 / (roughness * roughness) - 2.0).max(0.0)
}

/// A linear RGB triple: reflectance, power or radiance.
pub type Rgb = Vec3;

/// How a surface scatters light.
#[derive(Clone, Debug, PartialEq)]
pub enum Material {
    /// Lambertian reflection with albedo ρ; `ambient` is the seed's constant ambient term.
    Diffuse {
        /// Diffuse reflectance ρ per channel, in [0, 1].
        albedo: Rgb,
        /// Radiance added by the seed method at this surface (the seed's ambient term).
        ambient: Rgb,
    },
    /// A perfect mirror.
    Mirror {
        /// Reflectance per channel.
        reflectance: Rgb,
    },
    /// A smooth dielectric: Fresnel reflection plus refraction.
    Glass {
        /// Index of refraction inside (outside is 1).
        ior: f32,
        /// Colour multiplied into light that passes the surface, reflected or refracted.
        tint: Rgb,
    },
    /// A glossy reflector: the modified Phong lobe of Lafortune and Willems (1994),
    /// f_r = ρ (e + 2)/(2π) cos^e α, where α is the angle between ω_i and the mirror
    /// direction of ω_o and e = `phong_exponent(roughness)`. Its directional albedo
    /// is ρ at normal incidence and less elsewhere, so it never creates energy.
    Glossy {
        /// Albedo ρ per channel, in [0, 1]: the reflectance at normal incidence.
        albedo: Rgb,
        /// Roughness r in (0, 1]; small is sharp. See `GLOSSY_STORE_MIN_ROUGHNESS`.
        roughness: f32,
    },
    /// The surface of an area light: emits on its front side, absorbs everything.
    Emitter {
        /// Emitted radiance on the front side.
        radiance: Rgb,
    },
}

/// Largest channel of a colour.
#[inline]
pub fn max_channel(c: Rgb) -> f32 {
    c.max_element()
}

/// What a specular surface does with a ray or photon arriving from `wo`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpecularLobes {
    /// Mirror direction.
    pub reflect: Vec3,
    /// Fresnel reflectance F for reflection (1 for a mirror and under total internal
    /// reflection).
    pub fresnel: f32,
    /// Refracted direction, unless there is none (mirror, total internal reflection).
    pub refract: Option<Vec3>,
    /// Whether the refracted ray leaves the object (the arrival side was the inside).
    pub exiting: bool,
    /// The Phong exponent e of a glossy lobe around `reflect`; `None` for the delta
    /// lobes of mirrors and glass.
    pub glossy: Option<f32>,
    /// Unit shading normal on the arrival side, about which the lobes are built (a
    /// glossy sample below it is lost).
    pub n: Vec3,
    /// Unit geometric normal on the arrival side: a reflected or glossy direction below
    /// it, or a refracted one above it, would leak through the surface and carries
    /// nothing (see [`SpecularLobes::keeps_side`]). Equal to `n` on flat surfaces.
    pub ng: Vec3,
}

/// One direction drawn from a glossy lobe, with what explain and trace show of it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GlossySample {
    /// The Phong exponent e.
    pub exponent: f32,
    /// cos α between the sample and the mirror direction.
    pub cos_alpha: f32,
    /// The sample's density, (e + 1)/(2π) cos^e α per steradian.
    pub pdf: f32,
    /// f_r cos θ / pdf without the albedo: (e + 2)/(e + 1) cos θ, or 0 below the surface.
    pub weight: f32,
}

/// Which specular lobe a ray or photon followed.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum SpecularKind {
    /// Mirror reflection.
    Reflect,
    /// Refraction through a dielectric.
    Refract,
    /// A direction drawn from a glossy lobe.
    Glossy,
}

impl SpecularKind {
    /// Lower-case name for explain, trace and the dumps.
    pub fn name(self) -> &'static str {
        match self {
            SpecularKind::Reflect => "reflect",
            SpecularKind::Refract => "refract",
            SpecularKind::Glossy => "glossy",
        }
    }
}

impl std::fmt::Display for SpecularKind {
    /// The name, as the JSON and the text write it.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl GlossySample {
    /// One line for explain and trace: the lobe, the sample and its pdf.
    pub fn describe(&self) -> String {
        format!(
            "glossy lobe: Phong exponent e = {:.4}, sample at cos α = {:.4} from the mirror direction, pdf (e+1)/(2π) cos^e α = {:.4} /sr, weight (e+2)/(e+1) cos θ = {:.4}",
            self.exponent, self.cos_alpha, self.pdf, self.weight
        )
    }
}

/// One specular lobe chosen at random by [`SpecularLobes::choose`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChosenLobe {
    /// Which lobe.
    pub kind: SpecularKind,
    /// The direction it scatters into.
    pub dir: Vec3,
    /// The uniform number drawn against F, when there were two lobes to choose from.
    pub xi: Option<f32>,
    /// What multiplies the albedo or tint: 1 for the delta lobes (their F or 1 − F
    /// cancels the probability of choosing them), f_r cos θ / (ρ pdf) for a glossy one.
    pub weight: f32,
    /// The glossy lobe's sample, when the lobe is glossy.
    pub glossy: Option<GlossySample>,
}

impl SpecularLobes {
    /// Chooses one lobe: for glass, reflection with probability F and refraction with
    /// probability 1 − F (one number drawn); a mirror, or glass under total internal
    /// reflection, has only the mirror lobe and draws nothing. Photon tracing, eye rays
    /// past the splitting depth, final-gather rays and the path tracer all choose here,
    /// so their random streams and their lobes agree. Dividing the lobe's weight F (or
    /// 1 − F) by its probability leaves 1, so callers weight by the tint times
    /// [`ChosenLobe::weight`], which is 1 here. A glossy lobe draws two numbers and
    /// samples cos α = u₁^(1/(e+1)) about the mirror direction (density
    /// (e + 1)/(2π) cos^e α, Lafortune and Willems 1994); its weight is
    /// f_r cos θ / (ρ pdf) = (e + 2)/(e + 1) cos θ, and 0 for a sample below the surface.
    /// With a shading normal, a direction on the wrong side of the geometric surface has
    /// weight 0 too ([`SpecularLobes::keeps_side`]).
    pub fn choose(&self, s: &mut Sampler) -> ChosenLobe {
        if let Some(e) = self.glossy {
            let (u1, u2) = s.next_2d();
            let cos_alpha = u1.powf(1.0 / (e + 1.0));
            let sin_alpha = (1.0 - cos_alpha * cos_alpha).max(0.0).sqrt();
            let phi = 2.0 * PI * u2;
            let local = Vec3::new(sin_alpha * phi.cos(), sin_alpha * phi.sin(), cos_alpha);
            let dir = Frame::from_normal(self.reflect).to_world(local).normalize();
            let cos_theta = dir.dot(self.n);
            let weight = if cos_theta > 0.0 && self.keeps_side(SpecularKind::Glossy, dir) {
                (e + 2.0) / (e + 1.0) * cos_theta
            } else {
                0.0
            };
            return ChosenLobe {
                kind: SpecularKind::Glossy,
                dir,
                xi: None,
                weight,
                glossy: Some(GlossySample {
                    exponent: e,
                    cos_alpha,
                    pdf: glossy_pdf(e, cos_alpha),
                    weight,
                }),
            };
        }
        match self.refract {
            Some(t) => {
                let xi = s.next_f32();
                let (kind, dir) = if xi < self.fresnel {
                    (SpecularKind::Reflect, self.reflect)
                } else {
                    (SpecularKind::Refract, t)
                };
                ChosenLobe {
                    kind,
                    dir,
                    xi: Some(xi),
                    weight: self.delta_weight(kind, dir),
                    glossy: None,
                }
            }
            None => ChosenLobe {
                kind: SpecularKind::Reflect,
                dir: self.reflect,
                xi: None,
                weight: self.delta_weight(SpecularKind::Reflect, self.reflect),
                glossy: None,
            },
        }
    }

    /// Whether `dir`, scattered by lobe `kind`, leaves on the side of the geometric
    /// surface that the lobe scatters to: the arrival side for reflection and glossy
    /// lobes, the far side for refraction. Built about a shading normal, a lobe can
    /// point through the geometric surface; following such a direction would carry
    /// light through a closed mesh (a light leak), so it carries nothing instead, as
    /// Veach (1997, section 5.3) and pbrt-v4 (section 10.1.1) do. On flat surfaces the
    /// lobes never point the wrong way and this is always true.
    #[inline]
    pub fn keeps_side(&self, kind: SpecularKind, dir: Vec3) -> bool {
        if self.n == self.ng {
            return true;
        }
        let d = dir.dot(self.ng);
        match kind {
            SpecularKind::Refract => d < 0.0,
            _ => d > 0.0,
        }
    }

    /// The weight of a delta lobe (mirror or glass): 1, or 0 where it leaks.
    #[inline]
    pub fn delta_weight(&self, kind: SpecularKind, dir: Vec3) -> f32 {
        if self.keeps_side(kind, dir) {
            1.0
        } else {
            0.0
        }
    }
}

/// Density (e + 1)/(2π) cos^e α of the glossy lobe's sampling.
#[inline]
pub fn glossy_pdf(e: f32, cos_alpha: f32) -> f32 {
    (e + 1.0) / (2.0 * PI) * cos_alpha.max(0.0).powf(e)
}

impl Material {
    /// Whether the material scatters only into discrete directions, or into a glossy
    /// lobe too sharp to store photons on (`GLOSSY_STORE_MIN_ROUGHNESS`): the
    /// surfaces every method follows by sampling a lobe, and caustic photons aim at.
    pub fn is_specular(&self) -> bool {
        match self {
            Material::Mirror { .. } | Material::Glass { .. } => true,
            Material::Glossy { roughness, .. } => *roughness < GLOSSY_STORE_MIN_ROUGHNESS,
            _ => false,
        }
    }

    /// Whether the material is Lambertian.
    pub fn is_diffuse(&self) -> bool {
        matches!(self, Material::Diffuse { .. })
    }

    /// Whether photons are stored here and radiance is estimated from them: diffuse
    /// surfaces and glossy ones at least `GLOSSY_STORE_MIN_ROUGHNESS` rough.
    pub fn stores_photons(&self) -> bool {
        match self {
            Material::Diffuse { .. } => true,
            Material::Glossy { roughness, .. } => *roughness >= GLOSSY_STORE_MIN_ROUGHNESS,
            _ => false,
        }
    }

    /// Diffuse reflectance ρ_d (zero for the other kinds).
    pub fn diffuse_albedo(&self) -> Rgb {
        match self {
            Material::Diffuse { albedo, .. } => *albedo,
            _ => Rgb::ZERO,
        }
    }

    /// Specular reflectance ρ_s: what fraction of energy survives specular scattering
    /// (the mirror's reflectance, the glass tint, the glossy albedo; zero for the other
    /// kinds). Russian roulette gives glossy scattering the probability this sets.
    pub fn specular_albedo(&self) -> Rgb {
        match self {
            Material::Mirror { reflectance } => *reflectance,
            Material::Glass { tint, .. } => *tint,
            Material::Glossy { albedo, .. } => *albedo,
            _ => Rgb::ZERO,
        }
    }

    /// The BRDF for light arriving from `wi` and leaving to `wo` at unit normal `n`
    /// (all three on the viewer's side): ρ/π for Lambertian surfaces whatever the
    /// directions; for a glossy one ρ (e + 2)/(2π) cos^e α, with cos α = ω_i · r and r
    /// the mirror direction of ω_o, and 0 when either direction is below the surface.
    #[inline]
    pub fn brdf(&self, wi: Vec3, wo: Vec3, n: Vec3) -> Rgb {
        match self {
            Material::Glossy { albedo, roughness } => {
                if wi.dot(n) <= 0.0 || wo.dot(n) <= 0.0 {
                    return Rgb::ZERO;
                }
                let e = phong_exponent(*roughness);
                let cos_alpha = wi.dot(reflect(wo, n));
                if cos_alpha <= 0.0 {
                    return Rgb::ZERO;
                }
                *albedo * ((e + 2.0) / (2.0 * PI) * cos_alpha.powf(e))
            }
            _ => self.diffuse_albedo() * FRAC_1_PI,
        }
    }

    /// Jensen's Russian-roulette probabilities (P_d, P_s) for a photon of power `power`.
    pub fn roulette(&self, power: Rgb) -> (f32, f32) {
        let m = max_channel(power);
        if m <= 0.0 {
            return (0.0, 0.0);
        }
        let pd = max_channel(self.diffuse_albedo() * power) / m;
        let ps = max_channel(self.specular_albedo() * power) / m;
        (pd.min(1.0), ps.min(1.0 - pd.min(1.0)))
    }

    /// The sampled lobes (mirror, glass, glossy) for an arrival from `wo` (pointing away
    /// from the surface) at a point with normals `normals` turned to `wo`'s side
    /// (`crate::geometry::SurfaceHit::normals`; a plain unit normal is a flat surface).
    /// The lobes are built about the shading normal. `front` says whether `wo` lies on
    /// the side the primitive's geometric normal points to (outside, for a closed glass
    /// object with outward normals): it decides entering or leaving glass.
    pub fn specular(
        &self,
        wo: Vec3,
        normals: impl Into<Normals>,
        front: bool,
    ) -> Option<SpecularLobes> {
        let Normals { ng, ns: n } = normals.into();
        let reflect = reflect(wo, n);
        match self {
            Material::Mirror { .. } => Some(SpecularLobes {
                reflect,
                fresnel: 1.0,
                refract: None,
                exiting: false,
                glossy: None,
                n,
                ng,
            }),
            Material::Glossy { roughness, .. } => Some(SpecularLobes {
                reflect,
                fresnel: 1.0,
                refract: None,
                exiting: false,
                glossy: Some(phong_exponent(*roughness)),
                n,
                ng,
            }),
            Material::Glass { ior, .. } => {
                let eta = if front { 1.0 / ior } else { *ior };
                let cos_i = wo.dot(n).clamp(0.0, 1.0);
                let (fresnel, refract) = match refract(wo, n, eta) {
                    Some(t) => (fresnel_dielectric(cos_i, eta), Some(t)),
                    None => (1.0, None),
                };
                Some(SpecularLobes {
                    reflect,
                    fresnel,
                    refract,
                    exiting: !front,
                    glossy: None,
                    n,
                    ng,
                })
            }
            _ => None,
        }
    }
}

/// `wo` mirrored about unit normal `n` (both pointing away from the surface).
#[inline]
pub fn reflect(wo: Vec3, n: Vec3) -> Vec3 {
    2.0 * wo.dot(n) * n - wo
}

/// Refraction of `wo` (pointing away from the surface, on the side of unit normal `n`)
/// with relative index `eta` = η_incident / η_transmitted; `None` under total internal
/// reflection. The result points into the far side.
#[inline]
pub fn refract(wo: Vec3, n: Vec3, eta: f32) -> Option<Vec3> {
    let cos_i = wo.dot(n);
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i).max(0.0);
    if sin2_t >= 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Some((-wo * eta + n * (eta * cos_i - cos_t)).normalize())
}

/// Unpolarised Fresnel reflectance of a dielectric interface for incident cosine
/// `cos_i` and relative index `eta` = η_i / η_t (exact formula, not Schlick's).
pub fn fresnel_dielectric(cos_i: f32, eta: f32) -> f32 {
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i).max(0.0);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let r_par = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    let r_perp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    0.5 * (r_par * r_par + r_perp * r_perp)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fresnel_at_normal_incidence() {
        // ((n - 1) / (n + 1))^2 for glass of index 1.5 is 0.04, from either side.
        assert!((fresnel_dielectric(1.0, 1.0 / 1.5) - 0.04).abs() < 1e-6);
        assert!((fresnel_dielectric(1.0, 1.5) - 0.04).abs() < 1e-6);
        // Past the critical angle inside glass everything reflects.
        assert_eq!(fresnel_dielectric(0.5, 1.5), 1.0);
    }

    #[test]
    fn refraction_obeys_snell() {
        let n = Vec3::Z;
        let wo = Vec3::new(0.6, 0.0, 0.8);
        let t = refract(wo, n, 1.0 / 1.5).unwrap();
        let sin_i = 0.6;
        let sin_t = (1.0 - t.z * t.z).sqrt();
        assert!((sin_i - 1.5 * sin_t).abs() < 1e-5);
        assert!(t.z < 0.0 && t.x < 0.0);
    }

    #[test]
    fn roulette_follows_jensen() {
        let m = Material::Diffuse {
            albedo: Rgb::new(0.63, 0.065, 0.05),
            ambient: Rgb::ZERO,
        };
        let (pd, ps) = m.roulette(Rgb::ONE);
        assert!((pd - 0.63).abs() < 1e-6 && ps == 0.0);
        let (pd, _) = m.roulette(Rgb::new(0.0, 1.0, 0.0));
        assert!((pd - 0.065).abs() < 1e-6);
    }

    /// ∫ f_r(ω_i, ω_o) cos θ_i dω_i over the hemisphere by the midpoint rule in (θ, φ).
    fn albedo_by_quadrature(m: &Material, wo: Vec3, steps: usize) -> f64 {
        let n = Vec3::Z;
        let (dt, dp) = (
            std::f64::consts::FRAC_PI_2 / steps as f64,
            2.0 * std::f64::consts::PI / (2 * steps) as f64,
        );
        let mut acc = 0.0;
        for i in 0..steps {
            let t = (i as f64 + 0.5) * dt;
            for j in 0..2 * steps {
                let p = (j as f64 + 0.5) * dp;
                let wi = Vec3::new(
                    (t.sin() * p.cos()) as f32,
                    (t.sin() * p.sin()) as f32,
                    t.cos() as f32,
                );
                acc += m.brdf(wi, wo, n).x as f64 * t.cos() * t.sin() * dt * dp;
            }
        }
        acc
    }

    #[test]
    fn glossy_white_furnace() {
        // The directional albedo of the normalised Phong lobe is ρ at normal incidence
        // and below ρ elsewhere (Lafortune and Willems 1994). Quadrature with 600 × 1200
        // cells resolves even the e = 48 lobe (half-width 0.17 rad, 60 cells) to better
        // than 0.2%; the Monte Carlo estimate from the lobe's own samples must agree with
        // it within 4 of its standard errors (measured from the samples), which checks
        // the sampling and its pdf together.
        for roughness in [1.0f32, 0.5, 0.3, GLOSSY_STORE_MIN_ROUGHNESS] {
            let rho = 1.0;
            let m = Material::Glossy {
                albedo: Rgb::splat(rho),
                roughness,
            };
            let e = phong_exponent(roughness);
            for theta in [0.0f32, 0.3, 0.7, 1.1, 1.45] {
                let wo = Vec3::new(theta.sin(), 0.0, theta.cos());
                let quad = albedo_by_quadrature(&m, wo, 600);
                assert!(
                    quad <= 1.0 + 2e-3,
                    "r {roughness} θ {theta}: albedo {quad} > 1"
                );
                if theta == 0.0 {
                    assert!(
                        (quad - 1.0).abs() < 2e-3,
                        "r {roughness}: normal albedo {quad}"
                    );
                }
                let lobes = m.specular(wo, Vec3::Z, true).unwrap();
                let mut s = Sampler::new(
                    5,
                    crate::rng::Stream::Pixel,
                    theta.to_bits() as u64,
                    e as u64,
                );
                let k = 200_000;
                let (mut s1, mut s2) = (0.0f64, 0.0f64);
                for _ in 0..k {
                    let c = lobes.choose(&mut s);
                    let w = c.weight as f64 * rho as f64;
                    s1 += w;
                    s2 += w * w;
                    let g = c.glossy.unwrap();
                    assert!(
                        (g.pdf - glossy_pdf(e, c.dir.dot(lobes.reflect))).abs()
                            <= 1e-3 * g.pdf.max(1.0)
                    );
                }
                let mean = s1 / k as f64;
                let se = ((s2 / k as f64 - mean * mean).max(0.0) / k as f64).sqrt();
                assert!(
                    (mean - quad).abs() < 4.0 * se + 2e-3,
                    "r {roughness} θ {theta}: sampled albedo {mean} ± {se} vs quadrature {quad}"
                );
            }
        }
    }

    #[test]
    fn glossy_pdf_integrates_to_one() {
        // ∫ (e + 1)/(2π) cos^e α dω over the hemisphere around the mirror direction.
        for e in [0.0f32, 6.0, 48.0, 400.0] {
            let steps = 20_000;
            let mut acc = 0.0f64;
            for i in 0..steps {
                let a = (i as f64 + 0.5) / steps as f64 * std::f64::consts::FRAC_PI_2;
                acc += glossy_pdf(e, a.cos() as f32) as f64
                    * a.sin()
                    * 2.0
                    * std::f64::consts::PI
                    * std::f64::consts::FRAC_PI_2
                    / steps as f64;
            }
            assert!((acc - 1.0).abs() < 1e-3, "e {e}: {acc}");
        }
    }
}
