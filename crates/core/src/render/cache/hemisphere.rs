//! The stratified hemisphere of a cache record's final gather, and what Ward and
//! Heckbert ("Irradiance Gradients", 1992) read from it: the irradiance, the harmonic
//! mean distance to the surfaces seen, and the rotational and translational gradients.
//!
//! The hemisphere above x is cut into M rings in θ and N sectors in φ, with
//! sin² θ uniform across the rings (sin² θ_j− = j/M), so that every cell holds the same
//! share of the cosine-weighted hemisphere and one cosine-distributed ray per cell is a
//! stratified estimate: E = (π / MN) Σ L_jk. Ward and Heckbert take N ≈ π M.

use crate::material::Rgb;
use crate::rng::Sampler;
use crate::sampling::Frame;
use glam::Vec3;
use std::f32::consts::PI;

/// How a gather of G rays is stratified: `m` rings in θ, `n` sectors in φ.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Strata {
    /// M, rings in θ.
    pub m: u32,
    /// N, sectors in φ.
    pub n: u32,
}

impl Strata {
    /// The strata for at most `rays` rays with N ≈ π M (Ward and Heckbert): M is the
    /// nearest whole number to √(G/π) (at least 1) and N = ⌊G/M⌋, so M N ≤ G.
    pub fn for_rays(rays: u32) -> Strata {
        let rays = rays.max(1);
        let m = ((rays as f32 / PI).sqrt().round() as u32).clamp(1, rays);
        Strata { m, n: rays / m }
    }

    /// M N, the rays cast.
    pub fn rays(&self) -> u32 {
        self.m * self.n
    }
}

/// One cell's ray: where it went and what it brought back.
#[derive(Clone, Copy, Debug)]
pub struct Cell {
    /// sin θ of the ray's direction.
    pub sin_theta: f32,
    /// φ of the ray's direction, in the record's tangent frame.
    pub phi: f32,
    /// Radiance brought back.
    pub l: Rgb,
    /// Distance to the first surface hit (infinite for a miss).
    pub dist: f32,
}

/// What a stratified gather says about the irradiance around its point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HemisphereEstimate {
    /// E = (π / MN) Σ L_jk.
    pub e: Rgb,
    /// Harmonic mean distance of the rays that hit a surface, hits / Σ 1/r_jk (Ward
    /// et al. 1988 divide MN by the sum); infinite if every ray missed.
    pub harmonic_distance: f32,
    /// Rotational gradient, one vector per channel: E(n) ≈ E + (n_i × n) · ∇_r.
    pub grad_r: [Vec3; 3],
    /// Translational gradient, one vector per channel: E(x) ≈ E + (x − x_i) · ∇_t.
    pub grad_t: [Vec3; 3],
}

/// Casts `rounds` jittered cosine-distributed rays per cell of `strata` about
/// `frame.n` and asks `radiance(index, dir, s)` for the radiance and first-hit distance
/// along each (drawing any further numbers from the same sampler); ray `index` is
/// round · MN + cell. A cell keeps the mean radiance of its rays, and the direction and
/// distance of its first ray. Cells are returned ring by ring (index j · N + k).
pub fn gather_cells(
    frame: &Frame,
    strata: Strata,
    rounds: u32,
    s: &mut Sampler,
    mut radiance: impl FnMut(u32, Vec3, &mut Sampler) -> (Rgb, f32),
) -> Vec<Cell> {
    let (m, n) = (strata.m, strata.n);
    let rounds = rounds.max(1);
    let mut cells = Vec::with_capacity(strata.rays() as usize);
    for j in 0..m {
        for k in 0..n {
            let mut first: Option<Cell> = None;
            let mut sum = Rgb::ZERO;
            // The rounds of one cell are drawn one after another, so that one round
            // draws exactly what a gather of one round draws.
            for round in 0..rounds {
                let (u1, u2) = s.next_2d();
                let sin2 = ((j as f32 + u1) / m as f32).min(1.0);
                let sin_theta = sin2.sqrt();
                let cos_theta = (1.0 - sin2).max(0.0).sqrt();
                let phi = 2.0 * PI * (k as f32 + u2) / n as f32;
                let local = Vec3::new(sin_theta * phi.cos(), sin_theta * phi.sin(), cos_theta);
                let dir = frame.to_world(local);
                let (l, dist) = radiance(round * m * n + j * n + k, dir, s);
                sum += l;
                first.get_or_insert(Cell {
                    sin_theta,
                    phi,
                    l,
                    dist,
                });
            }
            let mut cell = first.expect("at least one round");
            cell.l = sum / rounds as f32;
            cells.push(cell);
        }
    }
    cells
}

/// Adds `v` times each channel of `d` to the per-channel gradient `g`.
#[inline]
fn add(g: &mut [Vec3; 3], v: Vec3, d: Rgb) {
    g[0] += v * d.x;
    g[1] += v * d.y;
    g[2] += v * d.z;
}

/// Irradiance, harmonic mean distance and gradients from the cells of one gather.
pub fn estimate(frame: &Frame, strata: Strata, cells: &[Cell]) -> HemisphereEstimate {
    let (m, n) = (strata.m as usize, strata.n as usize);
    let w = PI / (m * n) as f32;
    let at = |j: usize, k: usize| &cells[j * n + k];
    // Tangent-plane direction at angle φ, and the one perpendicular to it.
    let u = |phi: f32| frame.s * phi.cos() + frame.t * phi.sin();
    let v = |phi: f32| -frame.s * phi.sin() + frame.t * phi.cos();
    let mut e = Rgb::ZERO;
    let mut inv_r = 0.0f32;
    let mut hits = 0u32;
    let mut grad_r = [Vec3::ZERO; 3];
    for c in cells {
        e += c.l;
        if c.dist.is_finite() && c.dist > 0.0 {
            inv_r += 1.0 / c.dist;
            hits += 1;
        }
        // Rotational gradient (Ward and Heckbert, section 3.1). Tilting the normal by a
        // small rotation ω changes a cell's cosine by ω · (n × ω_jk) = ω · v(φ) sin θ,
        // and its solid angle is (π/MN) / cos θ, so the cell adds (π/MN) L tan θ v(φ).
        // Ward and Heckbert's −tan θ is the same gradient for the opposite order of the
        // cross product; photonscope writes E(n) ≈ E_i + (n_i × n) · ∇_r.
        let cos_theta = (1.0 - c.sin_theta * c.sin_theta).max(1e-6).sqrt();
        add(&mut grad_r, v(c.phi) * (w * c.sin_theta / cos_theta), c.l);
    }
    e *= w;
    // Departure from Ward et al.: the mean is over the rays that hit something. Counted
    // as infinitely far, rays that leave the scene (through the Cornell box's open
    // front) would stretch R_i near the opening, where the irradiance changes fastest.
    let harmonic_distance = if inv_r > 0.0 {
        hits as f32 / inv_r
    } else {
        f32::INFINITY
    };
    let near = |a: f32, b: f32| {
        let r = a.min(b);
        if r.is_finite() && r > 0.0 {
            1.0 / r
        } else {
            0.0
        }
    };
    // Translational gradient (Ward and Heckbert, section 3.2): moving x moves the walls
    // between cells as seen from x, and each wall trades the radiance of one cell for
    // its neighbour's over the swept part of the projected (cosine-weighted) disc; the
    // nearer of the two cells' surfaces decides how fast the wall moves.
    let mut grad_t = [Vec3::ZERO; 3];
    let dphi = 2.0 * PI / n as f32;
    for k in 0..n {
        // Walls between rings j − 1 and j at sin² θ = j/M, in the direction of sector
        // k's centre: a move δ along u(φ_k) shifts the ring's disc radius sin θ by
        // δ cos² θ / r, sweeping sin θ cos² θ Δφ δ / r of the disc (Ward and Heckbert's
        // first term, as in their paper).
        let phi_k = (k as f32 + 0.5) * dphi;
        for j in 1..m {
            let s2 = j as f32 / m as f32;
            let coef = dphi * s2.sqrt() * (1.0 - s2) * near(at(j - 1, k).dist, at(j, k).dist);
            add(&mut grad_t, u(phi_k) * coef, at(j, k).l - at(j - 1, k).l);
        }
        // Walls between sectors k − 1 and k at φ = k Δφ: a move δ along v(φ) shifts the
        // wall by δ / (r sin θ) in φ, sweeping (sin θ_j+ − sin θ_j−) δ / r of the disc
        // in ring j. Departure from Ward and Heckbert, whose factor is
        // (cos θ_j− − cos θ_j+) / sin θ_j: this is the swept area of the wall computed
        // exactly for these rings.
        if n > 1 {
            let km = (k + n - 1) % n;
            let phi_wall = k as f32 * dphi;
            for j in 0..m {
                let lo = (j as f32 / m as f32).sqrt();
                let hi = ((j + 1) as f32 / m as f32).sqrt();
                let coef = (hi - lo) * near(at(j, k).dist, at(j, km).dist);
                add(&mut grad_t, v(phi_wall) * coef, at(j, k).l - at(j, km).l);
            }
        }
    }
    HemisphereEstimate {
        e,
        harmonic_distance,
        grad_r,
        grad_t,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Stream;

    fn frame() -> Frame {
        Frame::from_normal(Vec3::Z)
    }

    /// A sky of radiance L(ω) = 1 + ω_x seen from the origin: E(n = z) = π, and tilting
    /// the normal towards +x by δ adds ∫ ω_x (ω · Δn) dω = (2π/3) δ. The estimate of
    /// ∇_r is unbiased but its tan θ weights make it noisy near the horizon, so the
    /// tolerance is measured: 16 independent gathers, their mean within 4 standard
    /// errors of the answer, and the standard error small enough (under 3% of the
    /// answer) that a wrong sign or factor cannot pass.
    #[test]
    fn rotational_gradient_matches_a_linear_sky() {
        let strata = Strata::for_rays(1024);
        let exact = 2.0 * PI / 3.0;
        let k = 16;
        let (mut ys, mut xs, mut es) = (Vec::new(), Vec::new(), Vec::new());
        for seed in 0..k {
            let mut s = Sampler::new(seed, Stream::Cache, 0, 0);
            let cells = gather_cells(&frame(), strata, 1, &mut s, |_, d, _| {
                (Rgb::splat(1.0 + d.x), f32::INFINITY)
            });
            let est = estimate(&frame(), strata, &cells);
            ys.push(est.grad_r[0].y as f64);
            xs.push(est.grad_r[0].x as f64);
            es.push(est.e.x as f64);
            assert!(est.harmonic_distance.is_infinite());
        }
        let stats = |v: &[f64]| {
            let m = v.iter().sum::<f64>() / v.len() as f64;
            let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64;
            (m, (var / v.len() as f64).sqrt())
        };
        let exact = exact as f64;
        for (name, v, want) in [
            ("∇_r.y", &ys, exact),
            ("∇_r.x", &xs, 0.0),
            ("E", &es, PI as f64),
        ] {
            let (m, se) = stats(v);
            assert!(se < 0.03 * exact, "{name}: standard error {se}");
            assert!(
                (m - want).abs() < 4.0 * se + 1e-6,
                "{name}: {m} ± {se} vs {want}"
            );
        }
    }

    /// A half-bright ceiling: a plane at height h, radiance 1 where y > 0 and 0 where
    /// y < 0. Seen from (0, y0, 0) the bright part of the projected disc is
    /// y_disc > −y0 cos θ / h, so at y0 = 0 the disc gains ∫ √(1 − x²) dx / h = π / (2h)
    /// of bright area per unit of y0: dE/dy = π / (2h).
    #[test]
    fn translational_gradient_matches_an_edge_overhead() {
        let h = 2.0;
        let strata = Strata::for_rays(16_384);
        let mut s = Sampler::new(3, Stream::Cache, 0, 0);
        let cells = gather_cells(&frame(), strata, 1, &mut s, |_, d, _| {
            let t = h / d.z.max(1e-6);
            let y = d.y * t;
            (Rgb::splat(if y > 0.0 { 1.0 } else { 0.0 }), t)
        });
        let est = estimate(&frame(), strata, &cells);
        let exact = PI / (2.0 * h);
        let g = est.grad_t[0];
        assert!((g.y - exact).abs() < 0.1 * exact, "{g} vs {exact}");
        assert!(g.x.abs() < 0.1 * exact, "{g}");
    }

    /// A cell of several rounds keeps the mean of its rays, and its first round draws
    /// what a gather of one round draws.
    #[test]
    fn rounds_average_the_rays_of_a_cell() {
        let strata = Strata::for_rays(64);
        let sky = |_, d: Vec3, _: &mut Sampler| (Rgb::splat(d.z), 1.0);
        let one = gather_cells(
            &frame(),
            strata,
            1,
            &mut Sampler::new(5, Stream::Cache, 0, 0),
            sky,
        );
        let mut seen: Vec<(u32, f32)> = Vec::new();
        let four = gather_cells(
            &frame(),
            strata,
            4,
            &mut Sampler::new(5, Stream::Cache, 0, 0),
            |i, d, _| {
                seen.push((i, d.z));
                (Rgb::splat(d.z), 1.0)
            },
        );
        assert_eq!(seen.len(), 4 * strata.rays() as usize);
        assert_eq!(
            (one[0].sin_theta, one[0].phi),
            (four[0].sin_theta, four[0].phi)
        );
        let cell0: Vec<f32> = seen.iter().take(4).map(|s| s.1).collect();
        assert_eq!(
            seen.iter().take(4).map(|s| s.0).collect::<Vec<_>>(),
            (0..4).map(|r| r * strata.rays()).collect::<Vec<_>>()
        );
        let mean = cell0.iter().sum::<f32>() / 4.0;
        assert!(
            (four[0].l.x - mean).abs() < 1e-6,
            "{} vs {mean}",
            four[0].l.x
        );
        // For L = cos θ, E = ∫ L cos θ dω = 2π/3.
        let e = estimate(&frame(), strata, &four).e.x;
        assert!((e - 2.0 * PI / 3.0).abs() < 0.1, "{e}");
    }

    #[test]
    fn strata_follow_ward_and_heckbert() {
        assert_eq!(Strata::for_rays(1), Strata { m: 1, n: 1 });
        let s = Strata::for_rays(512);
        assert_eq!((s.m, s.n), (13, 39));
        assert!(s.rays() <= 512);
    }
}
