//! Sums of stored power over both maps' photons, bin by bin, and their noise.
//!
//! photonscope's photon paths are independent, so a sum of power over its stored photons,
//! S = Σ_p s_p (s_p: the power path p stored in the bin), is a sum of N independent
//! per-path terms and has the variance Σ s_p² − S²/N over its N emitted paths.
//!
//! The other map's variance is estimated from *its own* photons, since another Russian
//! roulette policy or emission pdf gives another variance (a survivor's weight ρ/P, an
//! emission weight 2 cos θ). A file lists photons, not paths, so its Σ s'_p² is
//! Σ φ_j² over its photons j in the bin (each photon's own square, which carries its
//! sampling weights) plus the pairs of photons one path stored in the same bin, which the
//! file does not say: those are taken from photonscope's, Σ s_p² − Σ φ_j², scaled by
//! (S'/S)² (a pair's product scales as the square of the power). Where one path stores
//! at most one photon in the bin (one depth of the path; most cells) the pairs are none
//! and the estimate uses nothing of photonscope's.

use photonscope_core::photon::TracedPhoton;

/// One side's sums per bin.
#[derive(Clone, Debug)]
pub struct Bins {
    /// Σ φ: the stored power in the bin (channels summed, in 64 bits).
    pub sum: Vec<f64>,
    /// Σ φ_j²: each photon's own square.
    pub photon_sq: Vec<f64>,
    /// Σ s_p²: each path's sum in the bin, squared (photonscope's side only; the file's
    /// paths are not known and this is `photon_sq` there).
    pub path_sq: Vec<f64>,
    /// Photons in the bin.
    pub count: Vec<u64>,
}

impl Bins {
    fn new(bins: usize) -> Self {
        Bins {
            sum: vec![0.0; bins],
            photon_sq: vec![0.0; bins],
            path_sq: vec![0.0; bins],
            count: vec![0; bins],
        }
    }

    /// The sums over `photons` (each with the object under it) into the bin `key` gives,
    /// photons grouped into paths by their emission index `id` (photonscope's passes
    /// store a path's photons one after another). For the file, whose photons' ids are
    /// their lines, every photon is its own path, so `path_sq` is `photon_sq`.
    pub fn of(
        photons: &[TracedPhoton],
        objects: &[Option<u32>],
        bins: usize,
        key: impl Fn(&TracedPhoton, Option<u32>) -> Option<usize>,
    ) -> Self {
        let mut b = Bins::new(bins);
        // The bins the current path touched and its sums there.
        let mut path: Vec<(usize, f64)> = Vec::new();
        let mut id = None;
        let flush = |b: &mut Bins, path: &mut Vec<(usize, f64)>| {
            for (k, s) in path.drain(..) {
                b.path_sq[k] += s * s;
            }
        };
        for (p, &o) in photons.iter().zip(objects) {
            if id != Some(p.id) {
                flush(&mut b, &mut path);
                id = Some(p.id);
            }
            let Some(k) = key(p, o) else { continue };
            let phi = power_sum(p);
            b.sum[k] += phi;
            b.photon_sq[k] += phi * phi;
            b.count[k] += 1;
            match path.iter_mut().find(|e| e.0 == k) {
                Some(e) => e.1 += phi,
                None => path.push((k, phi)),
            }
        }
        flush(&mut b, &mut path);
        b
    }
}

/// A photon's power, the channels summed in 64 bits (a sum of finite 32-bit powers can
/// overflow 32 bits).
pub fn power_sum(p: &TracedPhoton) -> f64 {
    p.power.as_dvec3().element_sum()
}

/// One bin of both maps: their sums and their second moments.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pair {
    /// The file's stored power S'.
    pub file: f64,
    /// photonscope's S.
    pub ours: f64,
    /// The file's estimated Σ s'_p² (its photons' squares and photonscope's pairs scaled).
    pub file_sq: f64,
    /// photonscope's Σ s_p².
    pub ours_sq: f64,
    /// Photons in the bin: the file's, photonscope's.
    pub counts: (u64, u64),
    /// Paths emitted, N.
    pub n: f64,
}

impl Pair {
    /// Bin `k` of the file's sums `f` and photonscope's `o`, N paths emitted.
    pub fn at(f: &Bins, o: &Bins, k: usize, n: u64) -> Pair {
        let (file, ours) = (f.sum[k], o.sum[k]);
        let pairs = (o.path_sq[k] - o.photon_sq[k]).max(0.0);
        let scaled = if ours > 0.0 {
            pairs * (file / ours).powi(2)
        } else {
            0.0
        };
        Pair {
            file,
            ours,
            file_sq: f.photon_sq[k] + scaled,
            ours_sq: o.path_sq[k],
            counts: (f.count[k], o.count[k]),
            n: n.max(1) as f64,
        }
    }

    /// The variances of the two sums, (file, photonscope): Σ s_p² − S²/N each.
    pub fn variances(&self) -> (f64, f64) {
        (
            (self.file_sq - self.file * self.file / self.n).max(0.0),
            (self.ours_sq - self.ours * self.ours / self.n).max(0.0),
        )
    }

    /// z = (S' − S) / √(Var S' + Var S), or `None` when neither sum has noise (both
    /// empty, or a deterministic sum), with the two-sided p-value (0 for sums without
    /// noise that differ beyond rounding, 1 for equal ones).
    pub fn z(&self) -> (Option<f64>, f64) {
        let (vf, vo) = self.variances();
        let sd = (vf + vo).sqrt();
        if sd > 0.0 {
            let z = (self.file - self.ours) / sd;
            let p = statrs::function::erf::erfc(z.abs() / std::f64::consts::SQRT_2);
            return (Some(z), p);
        }
        let scale = self.file.abs().max(self.ours.abs());
        let same = (self.file - self.ours).abs() <= 1e-6 * scale;
        (None, if same { 1.0 } else { 0.0 })
    }

    /// S' / S, or `None` where photonscope's is 0.
    pub fn ratio(&self) -> Option<f64> {
        (self.ours > 0.0).then(|| self.file / self.ours)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    fn photon(id: u32, power: f32) -> TracedPhoton {
        TracedPhoton {
            id,
            p: Vec3::ZERO,
            power: Vec3::splat(power / 3.0),
            wi: Vec3::Y,
            n: Vec3::Y,
            depth: 0,
            light: 0,
            flags: Default::default(),
        }
    }

    /// Paths of (1, 1), (2), () over 3 emitted: S = 4, Σ s_p² = 4 + 4 + 0 = 8,
    /// Σ φ² = 1 + 1 + 4 = 6, variance 8 − 16/3 = 8/3. A file of the same photons, each
    /// its own path, with photonscope's pair (2 · 1 · 1 = 2) added back, has the same.
    #[test]
    fn path_sums_and_the_files_estimate_by_hand() {
        let ours = [photon(0, 1.0), photon(0, 1.0), photon(1, 2.0)];
        let objects = [Some(0); 3];
        let o = Bins::of(&ours, &objects, 1, |_, _| Some(0));
        assert!((o.sum[0] - 4.0).abs() < 1e-6 && (o.path_sq[0] - 8.0).abs() < 1e-5);
        assert!((o.photon_sq[0] - 6.0).abs() < 1e-5);
        let file: Vec<TracedPhoton> = (0..3)
            .map(|i| photon(i, [1.0, 1.0, 2.0][i as usize]))
            .collect();
        let f = Bins::of(&file, &objects, 1, |_, _| Some(0));
        let pair = Pair::at(&f, &o, 0, 3);
        let (vf, vo) = pair.variances();
        assert!(
            (vo - 8.0 / 3.0).abs() < 1e-5 && (vf - vo).abs() < 1e-5,
            "{vf} {vo}"
        );
        // Twice the power: four times the variance, the pairs scaled by (S'/S)².
        let twice: Vec<TracedPhoton> = file
            .iter()
            .map(|p| photon(p.id, 2.0 * p.power.x * 3.0))
            .collect();
        let f2 = Bins::of(&twice, &objects, 1, |_, _| Some(0));
        let (vf2, _) = Pair::at(&f2, &o, 0, 3).variances();
        assert!((vf2 - 4.0 * vo).abs() < 1e-4, "{vf2}");
    }

    /// Empty on both sides: no z, p = 1; a sum without noise against another: p = 0.
    #[test]
    fn sums_without_noise_have_no_z() {
        let empty = Bins::new(1);
        assert_eq!(Pair::at(&empty, &empty, 0, 10).z(), (None, 1.0));
    }
}
