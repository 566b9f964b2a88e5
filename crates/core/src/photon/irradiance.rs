//! Precomputed irradiance (Christensen 1999, "Faster photon map global illumination"):
//! the irradiance estimate is computed once at a fraction of the global map's photons,
//! and a final-gather ray that reaches a diffuse surface reads the value at the nearest
//! of those points instead of running an n-nearest estimate of its own.
//!
//! Which photons: every [`IRRADIANCE_STRIDE`]-th photon of the global map in heap
//! order (heap indices 0, 4, 8, …), as Christensen uses every fourth. Each level of the
//! left-balanced heap lists its cells from one side of the scene to the other, so
//! taking every fourth index thins every region alike. The points keep their photon's
//! position and stored surface normal and are balanced into a kd-tree of their own
//! (the *irradiance map*), whose records carry, in place of a power, the index of
//! their irradiance in [`IrradianceMap::irradiance`] (kept in full `f32` precision).
//!
//! The lookup: the nearest point within the global map's maximum radius whose normal
//! agrees with the query normal (cosine at least [`NORMAL_COS_MIN`]), read from a
//! uniform grid of the same points ([`PointGrid`], crates/core/src/photon/point_grid.rs), which
//! finds the kd-tree's answer in less time.
//!
//! Departure from Christensen: the irradiance leaves out the direct photons (their
//! first hit), and a gather ray adds the direct light at its end with a shadow ray per
//! light (crates/core/src/render/gather.rs, `gather_ray`). A gather ray that ends close by (a
//! corner, the floor beside a block) otherwise reads the direct light blurred over the
//! estimate's disc, which spills light into shadows: measured on the Cornell box, the
//! front of the short block came out 2.4 times too bright near the floor.
//!
//! Second departure: the estimate divides by the part of its disc that lies on the
//! surface ([`disc_coverage`]), not by the whole π r². Near an edge the disc reaches over
//! it, where no photon of this surface can be (past a free edge, or behind a wall that
//! meets the surface), and the plain estimate reads low by the missing fraction: half at
//! the edge itself. Measured on the Cornell box at 256 × 256 against the path tracer
//! (examples/equal_time.rs), the correction took the image's mean error from −0.5% to
//! within 0.15% per channel, and the relative RMSE from 0.0324 to 0.0317.
//!
//! A photon does not count itself: the estimate at a photon's own position leaves
//! that photon out. Counting it would put one photon at distance 0 in every estimate
//! (a bias of 1/n upwards), and with `gather = 1` the disc would have radius 0 and the
//! irradiance would be infinite.

use super::estimate::{planted_irradiance_estimate, GatherParams, Use, NORMAL_COS_MIN};
use super::kdtree::{NearestHeap, NoSearchRecord, PhotonMap, Reject};
use super::point_grid::{GridPoint, PointGrid};
use super::stored::Photon;
use super::CHUNK;
use crate::geometry::{Geometry, Ray};
use crate::material::Rgb;
use crate::progress::Progress;
use crate::record::PhotonFlags;
use crate::sampling::Frame;
use crate::settings::Planted;
use glam::Vec3;
use rayon::prelude::*;

/// One irradiance value is precomputed for every this many global-map photons
/// (Christensen's fraction, one in four).
pub const IRRADIANCE_STRIDE: usize = 4;

/// The most points a lookup grid may hold in a point's own cell, on average
/// ([`PointGrid::crowding`]), for [`IrradianceMap::lookup`] to read it rather than the
/// kd-tree. The Cornell box's grid holds a few points per cell; a scene whose photons
/// spread far over an unbounded plane (scenes/seed.json, mesh.json) crowds thousands
/// into the cells where the camera looks, and each grid lookup then reads them all.
pub const MAX_GRID_CROWDING: f64 = 64.0;

/// The edge of the lookup grid's cells, in units of [`IrradianceMap::first_radius`]
/// (half the median estimate radius). Measured on the Cornell box's gather-ray ends
/// (examples/irradiance_lookup.rs, ns per lookup): 1× (cells of about 7 mm, the grid's
/// cell limit) 328, 2× 289, 3× 298, 4× 316, 6× 391, against 598 through the kd-tree.
pub const GRID_CELL: f32 = 3.0;

/// Probes of [`disc_coverage`] per point.
pub const COVERAGE_PROBES: u32 = 32;

/// Probes on the rim of the disc that decide whether it is whole (45° apart).
pub const RIM_PROBES: u32 = 8;

/// Smallest coverage divided by: a point in the corner of three perpendicular
/// surfaces has a quarter of its disc on its own surface.
pub const COVERAGE_MIN: f32 = 0.25;

/// The fraction of the estimate's disc (centre `x`, unit normal `n`, radius `r`) that
/// lies on a surface `x` can see along its tangent plane: where photons could have
/// landed. `COVERAGE_PROBES` points spread evenly over the disc (Vogel's spiral, a
/// fixed pattern, so the result has no noise and does not depend on threads), each lifted
/// r/10 off the tangent plane, count when the lifted centre sees the lifted probe and a
/// ray from the probe down the normal meets, within r/10 + r/2, a surface whose normal
/// agrees with `n`. A probe beyond a free edge (the Cornell box's open front) finds
/// nothing below; one beyond a concave edge (a wall meeting the floor) is hidden behind
/// the wall. The lift is a tenth of r, not less, because surfaces are not quite flat: the
/// Cornell box's walls are quads whose corners do not lie in one plane, and at r/100 the
/// fold between their two triangles hid probes from the centre (measured: the red wall
/// came out 1.8% too bright on average).
pub fn disc_coverage(geometry: &Geometry, x: Vec3, n: Vec3, r: f32) -> f32 {
    if disc_is_whole(geometry, x, n, r) {
        return 1.0;
    }
    disc_fraction(geometry, x, n, r, COVERAGE_PROBES).max(COVERAGE_MIN)
}

/// The fraction of `probes` points spread evenly over the disc (Vogel's spiral) that
/// [`disc_coverage`]'s probe finds on the surface, without its shortcut for a whole rim
/// and without its floor: the measured share of the disc that can hold photons (explain
/// shows it beside the global map's estimate).
pub fn disc_fraction(geometry: &Geometry, x: Vec3, n: Vec3, r: f32, probes: u32) -> f32 {
    let covered = probe(geometry, x, n, r);
    let golden = std::f32::consts::PI * (3.0 - 5f32.sqrt());
    let inside = (0..probes)
        .filter(|&i| {
            let rho = r * ((i as f32 + 0.5) / probes as f32).sqrt();
            covered(rho, i as f32 * golden)
        })
        .count();
    inside as f32 / probes.max(1) as f32
}

/// Whether [`disc_coverage`] takes the disc as whole: its `RIM_PROBES` points on the
/// rim are all covered.
pub fn disc_is_whole(geometry: &Geometry, x: Vec3, n: Vec3, r: f32) -> bool {
    let covered = probe(geometry, x, n, r);
    // Most discs lie wholly on their surface, and an edge that cuts a disc crosses its
    // rim: when RIM_PROBES points on the rim are all covered, the disc is taken as whole.
    let tau = std::f32::consts::TAU;
    (0..RIM_PROBES).all(|i| covered(r, tau * i as f32 / RIM_PROBES as f32))
}

/// The probe of [`disc_coverage`]: whether the point at distance rho and angle phi in
/// the disc's tangent frame is covered.
fn probe(geometry: &Geometry, x: Vec3, n: Vec3, r: f32) -> impl Fn(f32, f32) -> bool + '_ {
    let frame = Frame::from_normal(n);
    let lift = 0.1 * r;
    let from = x + n * lift;
    move |rho: f32, phi: f32| {
        let q = from + frame.to_world(Vec3::new(rho * phi.cos(), rho * phi.sin(), 0.0));
        let along = q - from;
        let dist = along.length();
        if dist > 0.0 && geometry.occluded(&Ray::new(from, along / dist), dist) {
            return false;
        }
        let below = geometry.intersect(&Ray::new(q, -n), lift + 0.5 * r);
        below.is_some_and(|h| h.ng.dot(n).abs() >= NORMAL_COS_MIN)
    }
}

/// The irradiance (divided by its disc's coverage) and the estimate radius at each
/// global-map photon of `sources`, from the photons of `tree`.
fn estimates_at(
    global: &PhotonMap,
    sources: &[u32],
    tree: &PhotonMap,
    geometry: Option<&Geometry>,
    params: &GatherParams,
    planted: crate::settings::Planted,
    progress: &dyn Progress,
) -> Vec<(Rgb, f32)> {
    progress.begin("precomputing irradiance", sources.len() as u64);
    let max_r2 = params.max_radius * params.max_radius;
    let estimates: Vec<(Rgb, f32)> = sources
        .par_chunks(CHUNK)
        .map_init(NearestHeap::new, |heap, chunk| {
            if progress.cancelled() {
                // Thrown away by the caller; the lengths stay right.
                return vec![(Rgb::ZERO, 0.0); chunk.len()];
            }
            let v: Vec<(Rgb, f32)> = chunk
                .iter()
                .map(|&i| {
                    let ph = global.get(i);
                    let e = planted_irradiance_estimate(
                        tree,
                        ph.position(),
                        ph.normal(),
                        params,
                        true,
                        planted,
                        heap,
                    );
                    // The estimate's disc: the n-th nearest photon left in the heap,
                    // or the maximum radius when fewer were found.
                    let found = heap.as_slice();
                    let r2 = if found.len() >= params.n {
                        found.iter().map(|nb| nb.d2).fold(0.0, f32::max)
                    } else {
                        max_r2
                    };
                    let r = r2.sqrt();
                    let f = match geometry {
                        Some(g) if r > 0.0 => disc_coverage(g, ph.position(), ph.normal(), r),
                        _ => 1.0,
                    };
                    // Non-finite values cannot arise (the estimate divides by a
                    // positive area only), but a lookup must never return one.
                    let e = e / f;
                    let e = if e.is_finite() { e } else { Rgb::ZERO };
                    (e, r)
                })
                .collect();
            progress.advance(chunk.len() as u64);
            v
        })
        .flatten()
        .collect();
    progress.end();
    estimates
}

/// The points where irradiance was precomputed, balanced for nearest-point lookups.
#[derive(Clone, Debug, Default)]
pub struct IrradianceMap {
    /// The points (position and normal of their photon); each record's tag is the
    /// index of its value in `irradiance`.
    pub map: PhotonMap,
    /// Irradiance E at each point, in the order the points were taken from the global
    /// map (point k is global-map heap node k · `IRRADIANCE_STRIDE`).
    pub irradiance: Vec<Rgb>,
    /// Radius r of each point's estimate: the distance to its n-th photon, or the
    /// maximum radius where fewer were found. Final gathering uses it to tell when a
    /// ray ends too close to an edge for the estimate to be trusted (crates/core/src/render/gather.rs).
    pub radius: Vec<f32>,
    /// Half the median of `radius`; the cells of `grid` are `GRID_CELL` times as large.
    pub first_radius: f32,
    /// The same points in a uniform grid, for [`IrradianceMap::lookup`].
    pub grid: PointGrid,
    /// Whether [`IrradianceMap::lookup`] reads `grid` (its cells hold few points each)
    /// or the kd-tree (the points crowd a few cells: a scene whose photons spread far,
    /// as over an unbounded plane).
    pub grid_lookup: bool,
}

impl IrradianceMap {
    /// Whether no irradiance was precomputed.
    pub fn is_empty(&self) -> bool {
        self.irradiance.is_empty()
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.irradiance.len()
    }

    /// Precomputes the irradiance at every `IRRADIANCE_STRIDE`-th photon of `global`
    /// with the estimate `params` (f_r = 1) over the photons that `params.use_photons`
    /// admits, each photon left out of its own estimate, and divided by the part of its
    /// disc on the surface in `geometry` (`disc_coverage`; without a geometry, by the
    /// whole disc).
    pub fn precompute(
        global: &PhotonMap,
        geometry: Option<&Geometry>,
        params: &GatherParams,
        progress: &dyn Progress,
    ) -> Self {
        Self::precompute_planted(global, geometry, params, Planted::default(), progress)
    }

    /// [`IrradianceMap::precompute`] with the estimate's planted mistakes of `planted`
    /// (2π r², k_d (N·L): [`planted_irradiance_estimate`]), as a photon mapper with
    /// those mistakes precomputes it.
    pub fn precompute_planted(
        global: &PhotonMap,
        geometry: Option<&Geometry>,
        params: &GatherParams,
        planted: Planted,
        progress: &dyn Progress,
    ) -> Self {
        let sources: Vec<u32> = (0..global.len() as u32)
            .step_by(IRRADIANCE_STRIDE)
            .collect();
        // The estimate's photons: all but the direct ones (see the module documentation),
        // balanced into a tree of their own so that the search does not wade through
        // the direct photons it would refuse.
        let use_photons = params.use_photons;
        let kept: Vec<Photon> = global
            .photons()
            .iter()
            .filter(|ph| {
                let f = ph.flags();
                match use_photons {
                    Use::All => true,
                    Use::IndirectOnly => !(f.direct || f.caustic),
                    Use::AllButDirect => !f.direct,
                    Use::AllButCaustic => !f.caustic,
                }
            })
            .copied()
            .collect();
        let tree = PhotonMap::build_until(kept, &|| progress.cancelled());
        let params = &GatherParams {
            use_photons: Use::All,
            ..*params
        };
        let estimates = estimates_at(global, &sources, &tree, geometry, params, planted, progress);
        let (irradiance, radius): (Vec<Rgb>, Vec<f32>) = estimates.into_iter().unzip();
        let first_radius = {
            let mut r = radius.clone();
            r.sort_by(f32::total_cmp);
            r.get(r.len() / 2).map_or(0.0, |m| 0.5 * m)
        };
        // The point's incoming direction is its normal, so the estimate's "behind" test
        // passes exactly when the normals face the same way.
        let records: Vec<Photon> = sources
            .iter()
            .enumerate()
            .map(|(k, &i)| {
                let ph = global.get(i);
                Photon::new(
                    ph.position(),
                    Rgb::ZERO,
                    ph.normal(),
                    ph.normal(),
                    PhotonFlags::default(),
                )
                .with_tag(k as u32)
            })
            .collect();
        let map = PhotonMap::build(records);
        let grid = PointGrid::build(&grid_points(&map), GRID_CELL * first_radius);
        IrradianceMap {
            grid_lookup: grid.crowding() <= MAX_GRID_CROWDING,
            grid,
            map,
            irradiance,
            radius,
            first_radius,
        }
    }

    /// The point nearest to `x` within `max_radius` whose normal agrees with unit
    /// normal `n`: its index in [`IrradianceMap::irradiance`] and its position.
    ///
    /// Read from `grid` (crates/core/src/photon/point_grid.rs), nearest cells first.
    /// The answer is the kd-tree's ([`IrradianceMap::lookup_in_tree`]), the nearest such
    /// point; the grid finds it in half the time (measured on the Cornell box: 298 ns
    /// against 598 ns per lookup, and the README's 512 × 512 render in 4.8–5.1 CPU-s
    /// instead of 6.1–6.9; docs/performance.md).
    ///
    /// Where the grid's cells are crowded (more than `MAX_GRID_CROWDING` points in a
    /// point's cell on average) the kd-tree answers instead, with `heap`: the same point.
    #[inline]
    pub fn lookup(
        &self,
        x: Vec3,
        n: Vec3,
        max_radius: f32,
        heap: &mut NearestHeap,
    ) -> Option<(u32, Vec3)> {
        if self.grid_lookup {
            self.grid
                .nearest(x, n, max_radius * max_radius, NORMAL_COS_MIN)
        } else {
            self.lookup_in_tree(x, n, max_radius, heap)
        }
    }

    /// The irradiance points as the uniform grid takes them, for building a grid of
    /// another cell size (examples/irradiance_lookup.rs compares cell sizes).
    pub fn grid_points(&self) -> Vec<GridPoint> {
        grid_points(&self.map)
    }

    /// [`IrradianceMap::lookup`] through the kd-tree `map` instead of the grid (the same
    /// answer; kept to check the grid against, and the lookup the renderer made before
    /// the grid).
    ///
    /// The search first looks within [`IrradianceMap::first_radius`] (where a point
    /// nearly always lies: there are about n / 4 points within a point's own estimate
    /// radius), and within `max_radius` only if it finds none there. A point found
    /// within the smaller radius is also the nearest within the larger, so the answer is
    /// the same either way; the small first radius spares the search the far cells it
    /// would otherwise defer on its way down.
    pub fn lookup_in_tree(
        &self,
        x: Vec3,
        n: Vec3,
        max_radius: f32,
        heap: &mut NearestHeap,
    ) -> Option<(u32, Vec3)> {
        let accept = |ph: &Photon| (ph.normal().dot(n) < NORMAL_COS_MIN).then_some(Reject::Normal);
        let first = self.first_radius.min(max_radius);
        let mut locate = |r: f32| {
            self.map
                .locate(x, 1, r * r, accept, &mut *heap, &mut NoSearchRecord)
                .count
        };
        let mut count = locate(first);
        if count == 0 && first < max_radius {
            count = locate(max_radius);
        }
        (count > 0).then(|| {
            let ph = self.map.get(heap.as_slice()[0].index);
            (ph.tag(), ph.position())
        })
    }

    /// The radius of point `k`'s estimate.
    #[inline]
    pub fn radius(&self, k: u32) -> f32 {
        self.radius[k as usize]
    }

    /// The irradiance at point `k` (an index returned by [`IrradianceMap::lookup`]).
    #[inline]
    pub fn value(&self, k: u32) -> Rgb {
        self.irradiance[k as usize]
    }
}

/// The points of `map` (the irradiance points in kd-tree order) as the uniform grid
/// takes them: position, normal and the point's index as its tag.
fn grid_points(map: &PhotonMap) -> Vec<GridPoint> {
    map.photons()
        .iter()
        .map(|ph| GridPoint {
            position: ph.position(),
            normal: ph.normal(),
            tag: ph.tag(),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::{Estimator, Filter};

    fn grid_map(side: u32, power: f32) -> PhotonMap {
        let mut v = Vec::new();
        for i in 0..side {
            for j in 0..side {
                v.push(Photon::new(
                    Vec3::new(i as f32, j as f32, 0.0),
                    Rgb::splat(power),
                    Vec3::Z,
                    Vec3::Z,
                    PhotonFlags::default(),
                ));
            }
        }
        PhotonMap::build(v)
    }

    fn params(n: usize) -> GatherParams {
        GatherParams {
            n,
            max_radius: 10.0,
            estimator: Estimator::Jensen,
            filter: Filter::Box,
            use_photons: Use::All,
        }
    }

    #[test]
    fn gather_one_is_finite_and_a_photon_is_not_its_own_neighbour() {
        // On a unit grid the nearest other photon is at distance 1: E = Φ / (π · 1²).
        let map = grid_map(20, 2.0);
        let irr = IrradianceMap::precompute(&map, None, &params(1), &crate::progress::Silent);
        assert_eq!(irr.len(), map.len().div_ceil(IRRADIANCE_STRIDE));
        for e in &irr.irradiance {
            assert!(e.is_finite());
            assert!((e.x - 2.0 / std::f32::consts::PI).abs() < 1e-5, "{e}");
        }
    }

    #[test]
    fn lookup_finds_the_nearest_point_and_refuses_other_normals() {
        let map = grid_map(10, 1.0);
        let irr = IrradianceMap::precompute(&map, None, &params(4), &crate::progress::Silent);
        let mut heap = NearestHeap::new();
        let x = Vec3::new(4.2, 5.1, 0.0);
        let (k, p) = irr.lookup(x, Vec3::Z, 3.0, &mut heap).unwrap();
        assert_eq!(irr.lookup_in_tree(x, Vec3::Z, 3.0, &mut heap), Some((k, p)));
        let best = irr
            .map
            .photons()
            .iter()
            .map(|ph| ph.position().distance(x))
            .fold(f32::INFINITY, f32::min);
        assert!((p.distance(x) - best).abs() < 1e-6);
        assert!((k as usize) < irr.len());
        assert!(irr.lookup(x, Vec3::X, 3.0, &mut heap).is_none());
        assert!(irr.lookup_in_tree(x, Vec3::X, 3.0, &mut heap).is_none());
    }
}
