//! `photonscope check --photon-map FILE`: another renderer's photon map against
//! photonscope's for the same scene and photon counts, map by map (global and caustic),
//! surface by surface and depth by depth.
//!
//! What a correct map must match is its *power*, wherever it came from: the power stored
//! on each surface, in each cell of a surface (∝ irradiance) and from each band of
//! incoming directions (flux per solid angle), and at each depth of the paths. Counts
//! depend on how a renderer samples (its Russian-roulette policy, its emission pdf), not
//! on whether it is right: they are reported, never tested. Each power is compared with
//! z = (S' − S) / √(Var S' + Var S), photonscope's variance from its per-path sums and the
//! file's from its own photons (src/check/photons/sums.rs); the shapes over cells and
//! directions with a power-weighted two-sample χ² (src/check/photons/shape.rs). Holm's
//! correction runs over every test of every map.

mod diagnose;
pub mod figure;
mod shape;
mod sums;
mod text;

use super::report::r6;
use super::welch::holm;
use photonscope_core::method::build_maps;
use photonscope_core::photon::file::{surface_under, PhotonFile, PhotonFormat};
use photonscope_core::photon::{BuildOptions, MapKind, TracedPhoton};
use photonscope_core::scene::Scene;
use photonscope_core::settings::Settings;
use schemars::JsonSchema;
use serde::Serialize;
use sums::{Bins, Pair};

pub use diagnose::count;
pub use text::to_text;

/// Cells per axis of the density grid over the scene's bounds.
pub const GRID: usize = 8;
/// Bins of cos θ in the direction test (equal widths: equal solid angles).
pub const COS_BINS: usize = 10;
/// Depths compared one by one (0, 1, …, DEPTHS − 2), then one bin for the deeper.
pub const DEPTHS: usize = 9;

/// The photon-map report.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct PhotonReport {
    /// Always "photonscope-check-photons/3".
    pub schema: String,
    /// The scene file.
    pub scene: String,
    /// The photon file.
    pub file: String,
    /// Its format ("csv", "jsonl", "photons.json").
    pub format: PhotonFormat,
    /// photonscope's seed.
    pub seed: u64,
    /// Family-wise significance (Holm's correction runs over the tests of every map).
    pub significance: f64,
    /// Tests run, over every map (the size of Holm's family).
    pub tests: u32,
    /// Whether no test failed.
    pub pass: bool,
    /// Each compared map: the global map, then the caustic map when either side has
    /// caustic photons.
    pub maps: Vec<MapComparison>,
    /// The failed tests, one sentence each (a caustic map's begin "caustic map:").
    pub failures: Vec<String>,
    /// What the failures point to.
    pub diagnosis: Vec<String>,
    /// What was not compared, and why (a caustic map's begin "caustic map:").
    pub notes: Vec<String>,
}

/// One map's comparison: its total stored power, its surfaces and its depths.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct MapComparison {
    /// `global` or `caustic`.
    pub map: MapKind,
    /// Photons emitted for this map, N (`--photons`, `--caustic-photons`; the file's
    /// `# emitted:` must agree).
    pub emitted: u64,
    /// Photons the file holds for this map.
    pub file_photons: u64,
    /// Photons photonscope's map holds.
    pub photonscope_photons: u64,
    /// The file's photons on no surface of the scene (compared in the total and by
    /// depth, not by surface).
    pub file_on_no_surface: u64,
    /// The total stored power on the surfaces photonscope stores photons on.
    pub total: Quantity,
    /// Per surface photonscope stores photons on, most power (photonscope's) first.
    pub surfaces: Vec<SurfacePhotons>,
    /// Stored power by depth (bounces before the hit), when every photon of the file
    /// says its depth; empty otherwise.
    pub depths: Vec<DepthPower>,
    /// Surfaces the file stores photons on and photonscope never does (a light, a
    /// mirror, glass): not compared.
    pub not_compared: Vec<NotCompared>,
}

/// One compared power (W, the channels summed): the file's, photonscope's, their noise
/// and the test.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct Quantity {
    /// The file's value S'.
    pub file: f64,
    /// photonscope's S.
    pub photonscope: f64,
    /// S' / S; `null` where photonscope's is 0.
    pub ratio: Option<f64>,
    /// The standard deviation of the file's value, from its own photons.
    pub sigma_file: f64,
    /// The standard deviation of photonscope's, from its paths.
    pub sigma_photonscope: f64,
    /// (S' − S) / √(σ_file² + σ_photonscope²); `null` where neither has noise.
    pub z: Option<f64>,
    /// Holm-adjusted p-value.
    pub p: f64,
    /// Whether the test failed.
    pub fails: bool,
}

/// Photon counts: reported, never tested (they depend on the sampling).
#[derive(Clone, Copy, Debug, Serialize, JsonSchema)]
pub struct Counts {
    /// The file's.
    pub file: u64,
    /// photonscope's.
    pub photonscope: u64,
}

/// A χ² test of two power-weighted histograms' shapes.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct Chi2 {
    /// The statistic.
    pub chi2: f64,
    /// Degrees of freedom (0: nothing to compare).
    pub df: u32,
    /// Holm-adjusted p-value.
    pub p: f64,
    /// Whether the test failed.
    pub fails: bool,
}

/// One surface's comparison.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct SurfacePhotons {
    /// Object index.
    pub object: u32,
    /// "plane 0", "sphere 3".
    pub name: String,
    /// Material name.
    pub material: String,
    /// Stored power.
    pub power: Quantity,
    /// Stored photons.
    pub photons: Counts,
    /// Power over the surface's cells.
    pub density: Chi2,
    /// Power over the incoming directions' cos θ.
    pub directions: Chi2,
}

/// Stored power at one depth.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct DepthPower {
    /// The depth (bounces before the hit; 0 = direct), or the least of the last bin's.
    pub depth: u32,
    /// Whether this bin holds every depth from `depth` on.
    pub and_deeper: bool,
    /// Stored power.
    pub power: Quantity,
    /// Stored photons.
    pub photons: Counts,
}

/// A surface the file stores photons on and photonscope never does.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct NotCompared {
    /// Object index.
    pub object: u32,
    /// "light 0", "sphere 3".
    pub name: String,
    /// Material name.
    pub material: String,
    /// Why photonscope stores none there.
    pub why: String,
    /// The file's photons there.
    pub file_photons: u64,
    /// Their power.
    pub file_power: f64,
}

/// One side's photons, each with the object it lies on.
#[derive(Clone, Copy)]
struct Side<'a> {
    photons: &'a [TracedPhoton],
    objects: &'a [Option<u32>],
}

/// Why photonscope stores no photon on object `o` ever, if it does not.
fn never_stores(scene: &Scene, o: u32) -> Option<String> {
    let info = scene.objects.get(o as usize)?;
    let m = scene.materials.get(info.material as usize)?;
    if m.stores_photons() {
        return None;
    }
    Some(match m {
        photonscope_core::material::Material::Emitter { .. } => {
            "a light's surface is black to photons: it absorbs what reaches it".to_string()
        }
        _ => "it is specular: photons are stored on diffuse surfaces only".to_string(),
    })
}

fn material_name(scene: &Scene, o: u32) -> String {
    scene
        .objects
        .get(o as usize)
        .and_then(|i| scene.material_names.get(i.material as usize))
        .cloned()
        .unwrap_or_default()
}

fn cell(scene: &Scene, p: glam::Vec3) -> usize {
    let b = scene.geometry.bounds();
    let e = b.extent().max(glam::Vec3::splat(1e-6));
    let t = ((p - b.min) / e * GRID as f32)
        .clamp(glam::Vec3::ZERO, glam::Vec3::splat(GRID as f32 - 1.0));
    (t.x as usize * GRID + t.y as usize) * GRID + t.z as usize
}

fn cos_bin(p: &TracedPhoton) -> usize {
    ((p.wi.dot(p.n).clamp(0.0, 0.9999) * COS_BINS as f32) as usize).min(COS_BINS - 1)
}

/// Both sides' sums of one map, bin by bin, before the tests.
struct MapSums {
    kind: MapKind,
    emitted: u64,
    file_photons: u64,
    ours_photons: u64,
    on_no_surface: u64,
    /// The compared surfaces, most power (photonscope's) first.
    objects: Vec<u32>,
    not_compared: Vec<NotCompared>,
    /// (file, photonscope) per bin: the total (one bin), per surface, per surface's
    /// cell, per surface's cos θ bin, per depth.
    total: (Bins, Bins),
    surfaces: (Bins, Bins),
    cells: (Bins, Bins),
    dirs: (Bins, Bins),
    depths: Option<(Bins, Bins)>,
}

impl MapSums {
    fn new(scene: &Scene, ours: Side, theirs: Side, emitted: u64, file_depths: bool) -> Self {
        let n_obj = scene.objects.len();
        // Per object: compared (photonscope may store there) or not.
        let stores: Vec<bool> = (0..n_obj as u32)
            .map(|o| never_stores(scene, o).is_none())
            .collect();
        let compared = |o: Option<u32>| o.is_none_or(|o| stores.get(o as usize) == Some(&true));
        let all = |side: Side, key: &dyn Fn(&TracedPhoton, Option<u32>) -> Option<usize>, bins| {
            Bins::of(side.photons, side.objects, bins, key)
        };
        // Power per object, to order them and to find the uncompared.
        let obj_key =
            |_: &TracedPhoton, o: Option<u32>| o.map(|o| o as usize).filter(|&o| o < n_obj);
        let (fo, oo) = (all(theirs, &obj_key, n_obj), all(ours, &obj_key, n_obj));
        let mut objects: Vec<u32> = (0..n_obj as u32)
            .filter(|&o| stores[o as usize] && fo.count[o as usize] + oo.count[o as usize] > 0)
            .collect();
        objects.sort_by(|&a, &b| {
            let (a, b) = (a as usize, b as usize);
            oo.sum[b]
                .total_cmp(&oo.sum[a])
                .then(fo.sum[b].total_cmp(&fo.sum[a]))
                .then(a.cmp(&b))
        });
        let not_compared = (0..n_obj as u32)
            .filter(|&o| fo.count[o as usize] > 0)
            .filter_map(|o| {
                never_stores(scene, o).map(|why| NotCompared {
                    object: o,
                    name: super::object_name(scene, o),
                    material: material_name(scene, o),
                    why,
                    file_photons: fo.count[o as usize],
                    file_power: r6(fo.sum[o as usize]),
                })
            })
            .collect();
        let mut row = vec![usize::MAX; n_obj];
        for (k, &o) in objects.iter().enumerate() {
            row[o as usize] = k;
        }
        let row_of = |o: Option<u32>| o.map(|o| row[o as usize]).filter(|&r| r != usize::MAX);
        let rows = objects.len();
        let total_key = |_: &TracedPhoton, o: Option<u32>| compared(o).then_some(0);
        let surface_key = |_: &TracedPhoton, o: Option<u32>| row_of(o);
        let cells = GRID * GRID * GRID;
        let cell_key =
            |p: &TracedPhoton, o: Option<u32>| row_of(o).map(|r| r * cells + cell(scene, p.p));
        let dir_key =
            |p: &TracedPhoton, o: Option<u32>| row_of(o).map(|r| r * COS_BINS + cos_bin(p));
        let depth_key = |p: &TracedPhoton, o: Option<u32>| {
            compared(o).then_some((p.depth as usize).min(DEPTHS - 1))
        };
        let both = |key: &dyn Fn(&TracedPhoton, Option<u32>) -> Option<usize>, bins| {
            (all(theirs, key, bins), all(ours, key, bins))
        };
        MapSums {
            kind: MapKind::Global,
            emitted,
            file_photons: theirs.photons.len() as u64,
            ours_photons: ours.photons.len() as u64,
            on_no_surface: theirs.objects.iter().filter(|o| o.is_none()).count() as u64,
            not_compared,
            total: both(&total_key, 1),
            surfaces: both(&surface_key, rows),
            cells: both(&cell_key, rows * cells),
            dirs: both(&dir_key, rows * COS_BINS),
            depths: file_depths.then(|| both(&depth_key, DEPTHS)),
            objects,
        }
    }

    fn pair(b: &(Bins, Bins), k: usize, n: u64) -> Pair {
        Pair::at(&b.0, &b.1, k, n)
    }

    /// The raw p-values in a fixed order: the total, then per surface its power, density
    /// and directions, then per depth its power.
    fn raw(&self) -> Vec<f64> {
        let n = self.emitted;
        let mut raw = vec![Self::pair(&self.total, 0, n).z().1];
        for k in 0..self.objects.len() {
            raw.push(Self::pair(&self.surfaces, k, n).z().1);
            raw.push(self.density(k).2);
            raw.push(self.directions(k).2);
        }
        if let Some(d) = &self.depths {
            raw.extend((0..DEPTHS).map(|k| Self::pair(d, k, n).z().1));
        }
        raw
    }

    fn density(&self, k: usize) -> (f64, u32, f64) {
        let c = GRID * GRID * GRID;
        shape::chi2_weighted(
            &self.cells.0,
            &self.cells.1,
            k * c..(k + 1) * c,
            self.emitted,
        )
    }

    fn directions(&self, k: usize) -> (f64, u32, f64) {
        shape::chi2_weighted(
            &self.dirs.0,
            &self.dirs.1,
            k * COS_BINS..(k + 1) * COS_BINS,
            self.emitted,
        )
    }
}

fn quantity(pair: &Pair, p: f64, fails: bool) -> Quantity {
    let (vf, vo) = pair.variances();
    Quantity {
        file: r6(pair.file),
        photonscope: r6(pair.ours),
        ratio: pair.ratio().map(r6),
        sigma_file: r6(vf.sqrt()),
        sigma_photonscope: r6(vo.sqrt()),
        z: pair.z().0.map(r6),
        p: r6(p),
        fails,
    }
}

fn chi2((chi2, df, _): (f64, u32, f64), p: f64, fails: bool) -> Chi2 {
    Chi2 {
        chi2: r6(chi2),
        df,
        p: r6(p),
        fails,
    }
}

/// The comparison of one map from its sums and its share of Holm's correction.
fn map_comparison(scene: &Scene, m: &MapSums, rejected: &[bool], adj: &[f64]) -> MapComparison {
    let n = m.emitted;
    let mut t = 0;
    let mut next = || {
        t += 1;
        (adj[t - 1], rejected[t - 1])
    };
    let (p, f) = next();
    let total = quantity(&MapSums::pair(&m.total, 0, n), p, f);
    let mut surfaces = Vec::new();
    for (k, &o) in m.objects.iter().enumerate() {
        let pair = MapSums::pair(&m.surfaces, k, n);
        let (pp, fp) = next();
        let (pd, fd) = next();
        let (pr, fr) = next();
        surfaces.push(SurfacePhotons {
            object: o,
            name: super::object_name(scene, o),
            material: material_name(scene, o),
            power: quantity(&pair, pp, fp),
            photons: Counts {
                file: pair.counts.0,
                photonscope: pair.counts.1,
            },
            density: chi2(m.density(k), pd, fd),
            directions: chi2(m.directions(k), pr, fr),
        });
    }
    let mut depths = Vec::new();
    if let Some(d) = &m.depths {
        for k in 0..DEPTHS {
            let pair = MapSums::pair(d, k, n);
            let (p, f) = next();
            depths.push(DepthPower {
                depth: k as u32,
                and_deeper: k == DEPTHS - 1,
                power: quantity(&pair, p, f),
                photons: Counts {
                    file: pair.counts.0,
                    photonscope: pair.counts.1,
                },
            });
        }
    }
    MapComparison {
        map: m.kind,
        emitted: m.emitted,
        file_photons: m.file_photons,
        photonscope_photons: m.ours_photons,
        file_on_no_surface: m.on_no_surface,
        total,
        surfaces,
        depths,
        not_compared: m.not_compared.clone(),
    }
}

/// The sums of map `kind`: photonscope's photons of `stage` against the file's.
fn map_sums(
    scene: &Scene,
    stage: &photonscope_core::photon::MapStage,
    file: &PhotonFile,
    kind: MapKind,
) -> MapSums {
    use rayon::prelude::*;
    let objects: Vec<Option<u32>> = stage
        .pass
        .photons
        .par_iter()
        .map(|p| surface_under(scene, p.p, p.wi).map(|u| u.0))
        .collect();
    let ours = Side {
        photons: &stage.pass.photons,
        objects: &objects,
    };
    let m = file.map(kind);
    let theirs = Side {
        photons: &m.photons,
        objects: &m.objects,
    };
    // Depths are compared when every photon of the file's map says its depth.
    let depths = !m.photons.is_empty()
        && file.carries.depth as usize >= file.global.photons.len() + file.caustic.photons.len();
    let mut sums = MapSums::new(scene, ours, theirs, stage.pass.emitted, depths);
    sums.kind = kind;
    sums
}

/// Compares each map of `file` with photonscope's at `settings` (seed `seed`): the
/// global map always, the caustic map when photonscope or the file has caustic photons.
/// photonscope's maps are built within a budget, of which the caller keeps `held`
/// bytes (the file's photons): the budget's message when they would not fit (exit code 2),
/// and [`photonscope_core::Error::Interrupted`] at Ctrl-C or SIGTERM.
pub fn compare(
    scene: &Scene,
    settings: &Settings,
    file: &PhotonFile,
    file_name: &str,
    seed: u64,
    significance: f64,
    (budget, held): (photonscope_core::budget::Budget, u64),
) -> photonscope_core::error::Result<PhotonReport> {
    let mut s = settings.clone();
    s.photons.seed = seed;
    // Both maps, with their traced photons (DEBUG builds the caustic map whatever the
    // method reads), stopped at the budget's limit once `held` bytes are set aside.
    let opts = BuildOptions {
        max_stored: Some(budget.photon_limit_kept(held)),
        ..BuildOptions::DEBUG
    };
    let maps = build_maps(scene, &s, opts, &photonscope_core::progress::Silent);
    photonscope_core::interrupt::check()?;
    budget.check_maps(&maps)?;
    let mut compared = vec![map_sums(scene, &maps.global, file, MapKind::Global)];
    let caustic = map_sums(scene, &maps.caustic, file, MapKind::Caustic);
    if caustic.file_photons > 0 || !maps.caustic.pass.photons.is_empty() {
        compared.push(caustic);
    }
    photonscope_core::interrupt::check()?;
    let raws: Vec<Vec<f64>> = compared.iter().map(MapSums::raw).collect();
    let all: Vec<f64> = raws.iter().flatten().copied().collect();
    let (rejected, adj) = holm(&all, significance);
    let (mut failures, mut diagnosis, mut notes, mut out) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut offset = 0;
    for (m, raw) in compared.iter().zip(&raws) {
        let range = offset..offset + raw.len();
        offset += raw.len();
        let c = map_comparison(scene, m, &rejected[range.clone()], &adj[range]);
        let prefix = match m.kind {
            MapKind::Global => String::new(),
            MapKind::Caustic => "caustic map: ".to_string(),
        };
        let said = diagnose::sentences(scene, &c);
        failures.extend(said.failures.into_iter().map(|f| format!("{prefix}{f}")));
        diagnosis.extend(said.diagnosis.into_iter().map(|d| format!("{prefix}{d}")));
        notes.extend(said.notes.into_iter().map(|d| format!("{prefix}{d}")));
        out.push(c);
    }
    Ok(PhotonReport {
        schema: "photonscope-check-photons/3".into(),
        scene: scene.path.display().to_string(),
        file: file_name.to_string(),
        format: file.format,
        seed,
        significance,
        tests: all.len() as u32,
        pass: failures.is_empty(),
        maps: out,
        failures,
        diagnosis,
        notes,
    })
}
