//! `photonscope check --photon-map FILE`: another renderer's photon map against
//! photonscope's for the same scene and photon counts, map by map (global and caustic)
//! and surface by surface.
//!
//! Each photon path is independent, so any total over the stored photons (the power on
//! a surface, the count on it) is a sum of N independent per-path terms, and its
//! variance is Σ S_i² − (Σ S_i)²/N over photonscope's N paths: the same per-path sum of
//! squares that the energy books' Russian-roulette noise (`LightLedger::expected_noise`)
//! is built from. The other map is taken to have the same variance (the same photon
//! count), so a difference is tested with z = Δ / (σ √2). The shape of the density over
//! each surface's cells (a grid over the scene) and of the incoming directions' cos θ
//! are compared with two-sample χ² tests. Holm's correction runs over every test.

use super::report::r6;
use super::welch::holm;
use photonscope_core::method::build_maps;
use photonscope_core::photon::file::{surface_under, PhotonFile};
use photonscope_core::photon::{BuildOptions, MapKind, TracedPhoton};
use photonscope_core::scene::Scene;
use photonscope_core::settings::Settings;
use schemars::JsonSchema;
use serde::Serialize;
use statrs::distribution::{ChiSquared, ContinuousCDF};
use std::fmt::Write;

/// Cells per axis of the density grid over the scene's bounds.
pub const GRID: usize = 8;
/// Bins of cos θ in the direction test.
pub const COS_BINS: usize = 10;
/// Cells with fewer photons (both maps together) are pooled into one.
pub const MIN_CELL: u64 = 10;

/// The photon-map report.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct PhotonReport {
    /// Always "photonscope-check-photons/2".
    pub schema: String,
    /// The scene file.
    pub scene: String,
    /// The photon file.
    pub file: String,
    /// Its format ("csv", "jsonl", "photons.json").
    pub format: String,
    /// photonscope's seed.
    pub seed: u64,
    /// Family-wise significance (Holm's correction runs over the tests of every map).
    pub significance: f64,
    /// Whether no test failed.
    pub pass: bool,
    /// Each compared map: the global map, then the caustic map when either side has
    /// caustic photons.
    pub maps: Vec<MapComparison>,
    /// The failed tests, one sentence each (a caustic map's begin "caustic map:").
    pub failures: Vec<String>,
    /// What the failures point to.
    pub diagnosis: Vec<String>,
}

/// One map's comparison: its total stored power and its surfaces.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct MapComparison {
    /// `global` or `caustic`.
    pub map: String,
    /// Photons emitted for this map, photonscope's side (`--photons`,
    /// `--caustic-photons`).
    pub emitted: u64,
    /// Photons the file holds for this map.
    pub file_photons: u64,
    /// The total stored power.
    pub total: Quantity,
    /// Per surface, most photons first.
    pub surfaces: Vec<SurfacePhotons>,
}

/// One compared quantity: the other map's value, photonscope's, its noise and the test.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct Quantity {
    /// The other map's value.
    pub theirs: f64,
    /// photonscope's.
    pub ours: f64,
    /// The standard deviation of one map's value from its paths' noise.
    pub sigma: f64,
    /// (theirs − ours) / (σ √2).
    pub z: f64,
    /// Holm-adjusted p-value.
    pub p: f64,
}

/// A χ² test of two histograms' shapes.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct Chi2 {
    /// The statistic.
    pub chi2: f64,
    /// Degrees of freedom.
    pub df: u32,
    /// Holm-adjusted p-value.
    pub p: f64,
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
    /// Stored power (sum of the channels, W).
    pub power: Quantity,
    /// Stored photons.
    pub count: Quantity,
    /// Density over the surface's cells.
    pub density: Chi2,
    /// The distribution of cos θ of the incoming directions.
    pub directions: Chi2,
}

/// Per-path sums of `f` over each path's stored photons (`None` for no surface).
struct Tally {
    theirs: f64,
    ours: f64,
    sum_sq: f64,
    n: f64,
}

impl Tally {
    fn quantity(&self) -> (f64, f64, f64, f64) {
        let var = (self.sum_sq - self.ours * self.ours / self.n).max(0.0);
        let sigma = var.sqrt();
        let z = if sigma > 0.0 {
            (self.theirs - self.ours) / (sigma * std::f64::consts::SQRT_2)
        } else if self.theirs == self.ours {
            0.0
        } else {
            1e9 * (self.theirs - self.ours).signum()
        };
        let p = statrs::function::erf::erfc(z.abs() / std::f64::consts::SQRT_2);
        (sigma, z, p, 0.0)
    }
}

fn tally(
    ours: Side,
    theirs: Side,
    n: u64,
    on: Option<u32>,
    f: impl Fn(&TracedPhoton) -> f64,
) -> Tally {
    let pick = |o: Option<u32>| on.is_none() || o == on;
    let t = theirs.iter().filter(|p| pick(p.1)).map(|p| f(p.0)).sum();
    // Group photonscope's photons by path: they are stored in emission order.
    let (mut sum, mut sum_sq, mut cur, mut id) = (0.0, 0.0, 0.0, u32::MAX);
    for (p, o) in ours.iter() {
        if p.id != id {
            sum_sq += cur * cur;
            cur = 0.0;
            id = p.id;
        }
        if pick(o) {
            let v = f(p);
            cur += v;
            sum += v;
        }
    }
    sum_sq += cur * cur;
    Tally {
        theirs: t,
        ours: sum,
        sum_sq,
        n: n.max(1) as f64,
    }
}

/// The two-sample χ² of histograms `a` and `b` (Press et al., Numerical Recipes,
/// `chstwo`, with unequal totals): Σ (√(B/A) a_j − √(A/B) b_j)² / (a_j + b_j) over the
/// bins, small bins pooled, with one degree of freedom fewer than bins.
pub fn chi2_two_sample(a: &[u64], b: &[u64]) -> (f64, u32, f64) {
    let (sa, sb) = (a.iter().sum::<u64>() as f64, b.iter().sum::<u64>() as f64);
    if sa == 0.0 || sb == 0.0 {
        return (0.0, 0, 1.0);
    }
    let mut bins: Vec<(f64, f64)> = Vec::new();
    let mut rest = (0.0, 0.0);
    for (&x, &y) in a.iter().zip(b) {
        if x + y >= MIN_CELL {
            bins.push((x as f64, y as f64));
        } else {
            rest.0 += x as f64;
            rest.1 += y as f64;
        }
    }
    if rest.0 + rest.1 > 0.0 {
        bins.push(rest);
    }
    if bins.len() < 2 {
        return (0.0, 0, 1.0);
    }
    let (ka, kb) = ((sb / sa).sqrt(), (sa / sb).sqrt());
    let chi2: f64 = bins
        .iter()
        .map(|&(x, y)| (ka * x - kb * y).powi(2) / (x + y))
        .sum();
    let df = bins.len() as u32 - 1;
    let p = ChiSquared::new(df as f64).map_or(1.0, |d| d.sf(chi2));
    (chi2, df, p)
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

/// One side's photons, each with the object it lies on.
#[derive(Clone, Copy)]
struct Side<'a> {
    photons: &'a [TracedPhoton],
    objects: &'a [Option<u32>],
}

impl<'a> Side<'a> {
    fn iter(self) -> impl Iterator<Item = (&'a TracedPhoton, Option<u32>)> {
        self.photons.iter().zip(self.objects.iter().copied())
    }
}

/// A photon's power, the channels summed in 64 bits (a sum of finite 32-bit powers can
/// overflow 32 bits).
fn power_sum(p: &TracedPhoton) -> f64 {
    p.power.as_dvec3().element_sum()
}

/// One surface's tallies and histograms, before the correction.
struct Row {
    object: u32,
    power: Tally,
    count: Tally,
    density: (f64, u32, f64),
    directions: (f64, u32, f64),
}

/// The surfaces either map has photons on, most photons first.
fn objects_of(ours: Side, theirs: Side) -> Vec<u32> {
    let mut objects: Vec<(u32, usize)> = Vec::new();
    for o in ours.iter().chain(theirs.iter()).filter_map(|p| p.1) {
        match objects.iter_mut().find(|x| x.0 == o) {
            Some(x) => x.1 += 1,
            None => objects.push((o, 1)),
        }
    }
    objects.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    objects.into_iter().map(|o| o.0).collect()
}

fn row(scene: &Scene, ours: Side, theirs: Side, emitted: u64, o: u32) -> Row {
    let hist = |v: Side, bins: usize, f: &dyn Fn(&TracedPhoton) -> usize| {
        let mut h = vec![0u64; bins];
        for (p, _) in v.iter().filter(|p| p.1 == Some(o)) {
            h[f(p)] += 1;
        }
        h
    };
    let cells = GRID * GRID * GRID;
    let cellf = |p: &TracedPhoton| cell(scene, p.p);
    Row {
        object: o,
        power: tally(ours, theirs, emitted, Some(o), power_sum),
        count: tally(ours, theirs, emitted, Some(o), |_| 1.0),
        density: chi2_two_sample(&hist(theirs, cells, &cellf), &hist(ours, cells, &cellf)),
        directions: chi2_two_sample(
            &hist(theirs, COS_BINS, &cos_bin),
            &hist(ours, COS_BINS, &cos_bin),
        ),
    }
}

fn quantity(t: &Tally, p: f64) -> Quantity {
    let (sigma, z, _, _) = t.quantity();
    Quantity {
        theirs: r6(t.theirs),
        ours: r6(t.ours),
        sigma: r6(sigma),
        z: r6(z),
        p: r6(p),
    }
}

/// The surfaces' results, and a sentence for each of their failed tests; `rejected`
/// and `adj` hold four tests per row after the first (the total's).
fn surface_results(
    scene: &Scene,
    rows: &[Row],
    rejected: &[bool],
    adj: &[f64],
) -> (Vec<SurfacePhotons>, Vec<String>) {
    let mut failures = Vec::new();
    let mut out = Vec::new();
    let ratio = |t: &Tally| r6(t.theirs / t.ours.max(1e-30));
    for (k, r) in rows.iter().enumerate() {
        let base = 1 + 4 * k;
        let name = super::object_name(scene, r.object);
        let material = scene
            .objects
            .get(r.object as usize)
            .and_then(|i| scene.material_names.get(i.material as usize))
            .cloned()
            .unwrap_or_default();
        let details = [
            format!(
                "stored power differs: {} W vs {} W, ratio {}, z {:+.1}",
                r6(r.power.theirs),
                r6(r.power.ours),
                ratio(&r.power),
                r.power.quantity().1
            ),
            format!(
                "photon count differs: {} vs {}, z {:+.1}",
                r.count.theirs,
                r.count.ours,
                r.count.quantity().1
            ),
            format!(
                "density over its cells differs: χ² {:.1} with {} degrees of freedom",
                r.density.0, r.density.1
            ),
            format!(
                "incoming directions (cos θ) differ: χ² {:.1} with {} degrees of freedom",
                r.directions.0, r.directions.1
            ),
        ];
        for (j, d) in details.iter().enumerate() {
            if rejected[base + j] {
                failures.push(format!("{name} ({material}): {d}"));
            }
        }
        out.push(SurfacePhotons {
            object: r.object,
            name,
            material,
            power: quantity(&r.power, adj[base]),
            count: quantity(&r.count, adj[base + 1]),
            density: Chi2 {
                chi2: r6(r.density.0),
                df: r.density.1,
                p: r6(adj[base + 2]),
            },
            directions: Chi2 {
                chi2: r6(r.directions.0),
                df: r.directions.1,
                p: r6(adj[base + 3]),
            },
        });
    }
    (out, failures)
}

/// One map's tallies before the correction: the total and each surface's row.
struct MapRows {
    kind: MapKind,
    emitted: u64,
    file_photons: u64,
    total: Tally,
    rows: Vec<Row>,
}

impl MapRows {
    /// The raw p-values in a fixed order: the total power, then per surface its power,
    /// count, density and directions.
    fn raw(&self) -> Vec<f64> {
        let mut raw = vec![self.total.quantity().2];
        for r in &self.rows {
            raw.extend([
                r.power.quantity().2,
                r.count.quantity().2,
                r.density.2,
                r.directions.2,
            ]);
        }
        raw
    }
}

/// The tallies of map `kind`: photonscope's photons of `stage` against the file's.
fn map_rows(
    scene: &Scene,
    stage: &photonscope_core::photon::MapStage,
    file: &PhotonFile,
    kind: MapKind,
) -> MapRows {
    use rayon::prelude::*;
    let emitted = stage.pass.emitted;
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
    let total = tally(ours, theirs, emitted, None, power_sum);
    let rows = objects_of(ours, theirs)
        .into_iter()
        .map(|o| row(scene, ours, theirs, emitted, o))
        .collect();
    MapRows {
        kind,
        emitted,
        file_photons: m.photons.len() as u64,
        total,
        rows,
    }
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
    let mut compared = vec![map_rows(scene, &maps.global, file, MapKind::Global)];
    let caustic = map_rows(scene, &maps.caustic, file, MapKind::Caustic);
    if caustic.file_photons > 0 || !maps.caustic.pass.photons.is_empty() {
        compared.push(caustic);
    }
    let raw: Vec<f64> = compared.iter().flat_map(MapRows::raw).collect();
    let (rejected, adj) = holm(&raw, significance);
    let (mut failures, mut diagnosis, mut out) = (Vec::new(), Vec::new(), Vec::new());
    let mut offset = 0;
    for m in &compared {
        let (rej, adj) = (&rejected[offset..], &adj[offset..]);
        offset += 1 + 4 * m.rows.len();
        let prefix = match m.kind {
            MapKind::Global => String::new(),
            MapKind::Caustic => "caustic map: ".to_string(),
        };
        let total = &m.total;
        let total_ratio = total.theirs / total.ours.max(1e-30);
        if rej[0] {
            failures.push(format!(
                "{prefix}total stored power {} W against photonscope's {} W (z {:+.1}, ratio {})",
                r6(total.theirs),
                r6(total.ours),
                total.quantity().1,
                r6(total_ratio)
            ));
        }
        let (surfaces, more) = surface_results(scene, &m.rows, rej, adj);
        failures.extend(more.into_iter().map(|f| format!("{prefix}{f}")));
        diagnosis.extend(
            diagnose(scene, &surfaces, rej, total_ratio)
                .into_iter()
                .map(|d| format!("{prefix}{d}")),
        );
        out.push(MapComparison {
            map: m.kind.name().to_string(),
            emitted: m.emitted,
            file_photons: m.file_photons,
            total: quantity(total, adj[0]),
            surfaces,
        });
    }
    Ok(PhotonReport {
        schema: "photonscope-check-photons/2".into(),
        scene: scene.path.display().to_string(),
        file: file_name.to_string(),
        format: file.format.name().to_string(),
        seed,
        significance,
        pass: failures.is_empty(),
        maps: out,
        failures,
        diagnosis,
    })
}

/// What the failed tests point to, by the pattern of what failed.
fn diagnose(
    scene: &Scene,
    s: &[SurfacePhotons],
    rejected: &[bool],
    total_ratio: f64,
) -> Vec<String> {
    let mut out = Vec::new();
    let fails = |j: usize| (0..s.len()).filter(|k| rejected[1 + 4 * k + j]).count();
    let (power, count, dens, dirs) = (fails(0), fails(1), fails(2), fails(3));
    let point = scene
        .lights
        .iter()
        .any(|l| matches!(l, photonscope_core::light::Light::Point { .. }));
    if dens + dirs > 0 && point {
        out.push(format!(
            "the photons land with another density ({dens} surfaces) or arrive from other directions ({dirs}): emission directions that are not uniform over the sphere, such as points of the cube [-1,1]³ normalised"
        ));
    } else if dens + dirs > 0 {
        out.push(format!(
            "the photons land with another density ({dens} surfaces) or arrive from other directions ({dirs}): check the emission and bounce directions"
        ));
    }
    let too_dark = s.iter().filter(|x| x.power.z < 0.0).count();
    if power > 0 && count == 0 && dens + dirs == 0 && too_dark * 2 > s.len() {
        out.push(format!(
            "the photons land where photonscope's do, but carry too little power (total ratio {}): survivors of Russian roulette not divided by their survival probability",
            r6(total_ratio)
        ));
    } else if power > 0 && count == 0 && dens + dirs == 0 {
        out.push(format!(
            "the photons land where photonscope's do but with other power (total ratio {}): check the power scaling (1/n_e at emission, ρ/P after roulette)",
            r6(total_ratio)
        ));
    }
    if count > 0 && dens + dirs == 0 {
        out.push(format!(
            "{count} surfaces hold another number of photons: check the photon count (--photons), the Russian-roulette probabilities and where photons are stored"
        ));
    }
    out
}

/// The report as text.
pub fn to_text(r: &PhotonReport) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "check the photon map {} ({}) against photonscope's maps of {} (seed {})",
        r.file.escape_debug(),
        r.format,
        r.scene.escape_debug(),
        r.seed
    );
    let _ = writeln!(
        s,
        "test: z-tests of power and counts against the per-path noise (the energy books' Russian-roulette noise), two-sample χ² of density and directions; significance {} after Holm's correction over every map's tests",
        r.significance
    );
    for m in &r.maps {
        let t = &m.total;
        let _ = writeln!(
            s,
            "{} map ({} photons emitted; {} in the file): total stored power {} W, photonscope {} W ± {} (z {:+.2})",
            m.map, m.emitted, m.file_photons, t.theirs, t.ours, t.sigma, t.z
        );
        let _ = writeln!(
            s,
            "{:<22} {:>10} {:>10} {:>7} {:>8} {:>8} {:>7} {:>7}",
            "surface", "power", "ours", "z", "count", "ours", "p dens", "p dir"
        );
        for x in &m.surfaces {
            let _ = writeln!(
                s,
                "{:<22} {:>10} {:>10} {:>+7.2} {:>8} {:>8} {:>7.3} {:>7.3}",
                format!("{} ({})", x.name, x.material),
                x.power.theirs,
                x.power.ours,
                x.power.z,
                x.count.theirs,
                x.count.ours,
                x.density.p,
                x.directions.p
            );
        }
    }
    let _ = writeln!(
        s,
        "{}: {} tests failed",
        if r.pass { "PASS" } else { "FAIL" },
        r.failures.len()
    );
    for f in &r.failures {
        let _ = writeln!(s, "  {f}");
    }
    for d in &r.diagnosis {
        let _ = writeln!(s, "diagnosis: {d}");
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// χ² of (10, 20, 30) against (20, 20, 20) by hand: totals equal, so the statistic
    /// is Σ (a − b)²/(a + b) = 100/30 + 0 + 100/50 = 5.3333, 2 degrees of freedom,
    /// p = e^(−χ²/2) = 0.069483.
    #[test]
    fn chi2_matches_a_hand_computation() {
        let (c, df, p) = chi2_two_sample(&[10, 20, 30], &[20, 20, 20]);
        assert!((c - 16.0 / 3.0).abs() < 1e-9, "{c}");
        assert_eq!(df, 2);
        assert!((p - (-c / 2.0).exp()).abs() < 1e-9, "{p}");
    }

    /// Unequal totals: the same shape twice as often is no difference at all.
    #[test]
    fn chi2_compares_shapes_not_totals() {
        let (c, _, p) = chi2_two_sample(&[10, 20, 30], &[20, 40, 60]);
        assert!(c.abs() < 1e-9 && (p - 1.0).abs() < 1e-9);
    }
}
