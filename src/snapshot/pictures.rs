//! Pictures compared pixel by pixel. render.png is judged in linear light against the
//! noise of a photon-map estimate; every other picture draws numbers that the stage
//! files hold, so it is judged through them and its change is shown, not judged.

use super::report::Verdict;
use super::rounding::last_digit;
use image::RgbImage;

/// Two pictures' difference.
pub struct PixelDiff {
    /// Pixels compared (of the overlap of the two).
    pub pixels: usize,
    /// Pixels whose colour differs.
    pub changed: usize,
    /// The largest channel difference, in 8-bit levels.
    pub largest: u32,
    /// Per pixel of the overlap, the largest channel difference (row-major, the overlap's width).
    pub levels: Vec<u8>,
    /// The overlap's width and height.
    pub size: (u32, u32),
    /// Per pixel of the overlap, whether it lies beyond the tolerance (render.png only).
    pub beyond: Option<Vec<bool>>,
}

/// The sRGB code `c` in linear light (IEC 61966-2-1).
pub fn linear(c: f64) -> f64 {
    let v = c / 255.0;
    if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

/// How render.png's pixels are judged: σ = max(a, b)/√n in linear light, n the fewest
/// photons a map's estimate found at the pixel, plus half an 8-bit step either side (the
/// PNG's rounding).
pub struct RenderRule {
    /// k of the check.
    pub k: f64,
    /// Per pixel (row-major), n: the photons behind its estimate, at least 1.
    pub n: Vec<f64>,
}

impl RenderRule {
    /// Whether codes `a` and `b` of one channel of pixel `i` lie within the tolerance.
    pub fn within(&self, i: usize, a: u8, b: u8) -> bool {
        let (la, lb) = (linear(a as f64), linear(b as f64));
        let top = a.max(b) as f64;
        let step = linear((top + 0.5).min(255.0)) - linear((top - 0.5).max(0.0));
        let n = self.n.get(i).copied().unwrap_or(1.0).max(1.0);
        let tol = self.k * la.max(lb) / n.sqrt() + step + last_digit(la, lb);
        (la - lb).abs() <= tol
    }

    /// The rule in words.
    pub fn text(&self) -> String {
        "linear light within k·max/√n, n = the fewest photons a map's estimate found at the pixel, plus half an 8-bit step".to_string()
    }
}

/// Compares `old` with `new` over their overlap; with `rule`, also judges each pixel.
pub fn diff(old: &RgbImage, new: &RgbImage, rule: Option<&RenderRule>) -> PixelDiff {
    let (w, h) = (old.width().min(new.width()), old.height().min(new.height()));
    let mut levels = Vec::with_capacity((w * h) as usize);
    let mut beyond = rule.map(|_| Vec::with_capacity((w * h) as usize));
    for y in 0..h {
        for x in 0..w {
            let (a, b) = (old.get_pixel(x, y).0, new.get_pixel(x, y).0);
            let d = (0..3).map(|c| a[c].abs_diff(b[c])).max().unwrap_or(0);
            levels.push(d);
            if let (Some(r), Some(v)) = (rule, beyond.as_mut()) {
                let i = (y * new.width() + x) as usize;
                v.push((0..3).any(|c| !r.within(i, a[c], b[c])));
            }
        }
    }
    let same_size = old.dimensions() == new.dimensions();
    PixelDiff {
        pixels: levels.len(),
        changed: levels.iter().filter(|&&d| d > 0).count() + if same_size { 0 } else { 1 },
        largest: levels.iter().copied().max().unwrap_or(0) as u32,
        levels,
        size: (w, h),
        beyond,
    }
}

impl PixelDiff {
    /// Pixels beyond the tolerance, for a judged picture.
    pub fn beyond_count(&self) -> Option<usize> {
        self.beyond
            .as_ref()
            .map(|b| b.iter().filter(|&&x| x).count())
    }

    /// Its verdict: beyond when a judged pixel is, or the size changed; shown (not
    /// judged) for a picture drawn from the stage files.
    pub fn verdict(&self, same_size: bool) -> Verdict {
        match self.beyond_count() {
            None => Verdict::Unjudged,
            _ if !same_size => Verdict::Beyond,
            Some(0) => Verdict::Within,
            Some(_) => Verdict::Beyond,
        }
    }
}

/// [`diff`] without a rule: the pixels compared, not judged.
pub fn diff_unjudged(old: &RgbImage, new: &RgbImage) -> PixelDiff {
    diff(old, new, None)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn render_pixels_are_judged_against_the_estimates_noise() {
        let r = RenderRule {
            k: 5.0,
            n: vec![100.0; 16],
        };
        // 5 × 1/√100 = 50 % relative in linear light.
        assert!(r.within(0, 200, 180));
        assert!(!r.within(0, 200, 100));
        // Black against one level: the PNG's rounding.
        assert!(r.within(0, 0, 1));
        let a = RgbImage::from_pixel(4, 4, image::Rgb([200, 200, 200]));
        let mut b = a.clone();
        b.put_pixel(1, 2, image::Rgb([200, 90, 200]));
        let d = diff(&a, &b, Some(&r));
        assert_eq!((d.pixels, d.changed, d.largest), (16, 1, 110));
        assert_eq!(d.beyond_count(), Some(1));
        assert_eq!(d.verdict(true), Verdict::Beyond);
    }
}
