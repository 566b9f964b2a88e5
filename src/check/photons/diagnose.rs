//! The sentences of one map's comparison: its failed tests, what they point to, and what
//! was not compared. Every number in them is the model's (`MapComparison`).

use super::{DepthPower, MapComparison, Quantity, DEPTHS};
use photonscope_core::scene::Scene;

/// One map's sentences.
pub struct Said {
    pub failures: Vec<String>,
    pub diagnosis: Vec<String>,
    pub notes: Vec<String>,
}

/// "ratio 0.912, z −5.3", or what stands for them where a side is empty or noiseless.
fn measure(q: &Quantity) -> String {
    let z = q.z.map_or("no noise on either side".to_string(), |z| {
        format!("z {z:+.1}")
    });
    match q.ratio {
        Some(r) => format!("ratio {r:.3}, {z}"),
        None => z,
    }
}

/// "the file 0.1 W against photonscope's 0.2 W (ratio 0.5, z −3.1)", or the sentence
/// for a side that stores none.
pub fn power_sentence(q: &Quantity) -> String {
    if q.photonscope == 0.0 {
        format!(
            "photonscope stores none; the file {} W ({})",
            q.file,
            measure(q)
        )
    } else if q.file == 0.0 {
        format!(
            "the file stores none; photonscope {} W ({})",
            q.photonscope,
            measure(q)
        )
    } else {
        format!(
            "the file {} W against photonscope's {} W ({})",
            q.file,
            q.photonscope,
            measure(q)
        )
    }
}

/// "depth 3" or "depth ≥ 8".
pub fn depth_label(d: &DepthPower) -> String {
    if d.and_deeper {
        format!("depth ≥ {}", d.depth)
    } else {
        format!("depth {}", d.depth)
    }
}

/// A whole number with its noun, singular or plural.
pub fn count(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

pub fn sentences(scene: &Scene, m: &MapComparison) -> Said {
    let mut failures = Vec::new();
    if m.total.fails {
        failures.push(format!("total stored power: {}", power_sentence(&m.total)));
    }
    for s in &m.surfaces {
        let name = format!("{} ({})", s.name, s.material);
        if s.power.fails {
            failures.push(format!(
                "{name}: stored power: {}",
                power_sentence(&s.power)
            ));
        }
        if s.density.fails {
            failures.push(format!(
                "{name}: power over its cells differs in shape: χ² {:.1} with {} degrees of freedom",
                s.density.chi2, s.density.df
            ));
        }
        if s.directions.fails {
            failures.push(format!(
                "{name}: power by incoming direction (cos θ) differs in shape: χ² {:.1} with {} degrees of freedom",
                s.directions.chi2, s.directions.df
            ));
        }
    }
    for d in m.depths.iter().filter(|d| d.power.fails) {
        failures.push(format!(
            "{}: stored power: {}",
            depth_label(d),
            power_sentence(&d.power)
        ));
    }
    Said {
        failures,
        diagnosis: diagnosis(scene, m),
        notes: notes(m),
    }
}

fn notes(m: &MapComparison) -> Vec<String> {
    let mut out = Vec::new();
    for x in &m.not_compared {
        out.push(format!(
            "photonscope stores none on {} ({}): {}; the file's {} there ({} W) are not compared",
            x.name,
            x.material,
            x.why,
            count(x.file_photons as usize, "photon", "photons"),
            x.file_power
        ));
    }
    if m.file_on_no_surface > 0 {
        out.push(format!(
            "{} of the file {} on no surface of the scene (none is found a short way back along ω_i): they count in the total and by depth, on no surface; positions are in scene units",
            count(m.file_on_no_surface as usize, "photon", "photons"),
            if m.file_on_no_surface == 1 { "lies" } else { "lie" }
        ));
    }
    if m.depths.is_empty() && m.file_photons > 0 {
        out.push(
            "the file does not give every photon's depth: power by depth is not compared (a `depth` column tells a depth limit from a missing survival division)"
                .to_string(),
        );
    }
    out
}

/// "too dark" or "too bright" by the sign of the difference.
fn dark_or_bright(q: &Quantity) -> &'static str {
    if q.file < q.photonscope {
        "too little"
    } else {
        "too much"
    }
}

/// What the pattern of failed tests points to.
fn diagnosis(scene: &Scene, m: &MapComparison) -> Vec<String> {
    let mut out = Vec::new();
    let shapes: Vec<&str> = m
        .surfaces
        .iter()
        .filter(|s| s.density.fails || s.directions.fails)
        .map(|s| s.name.as_str())
        .collect();
    if !shapes.is_empty() {
        let point = scene
            .lights
            .iter()
            .any(|l| matches!(l, photonscope_core::light::Light::Point { .. }));
        let cause = if point {
            "emission directions that are not uniform over the sphere (such as points of the cube [-1,1]³ normalised), or an emission pdf not divided out"
        } else {
            "check the emission and bounce directions and their weights (an emission pdf not divided out)"
        };
        out.push(format!(
            "the power lands elsewhere or from other directions on {} ({}): {cause}",
            count(shapes.len(), "surface", "surfaces"),
            shapes.join(", ")
        ));
    }
    let power_fails = m.total.fails
        || m.surfaces.iter().any(|s| s.power.fails)
        || m.depths.iter().any(|d| d.power.fails);
    if !power_fails {
        return out;
    }
    if !m.depths.is_empty() {
        out.extend(by_depth(m));
    } else {
        out.extend(by_surface(m));
    }
    out
}

/// The diagnosis of a power deficit or excess from the power at each depth.
fn by_depth(m: &MapComparison) -> Vec<String> {
    let d = &m.depths;
    let total_ours: f64 = d.iter().map(|x| x.power.photonscope).sum();
    let ratios: Vec<String> = d
        .iter()
        .filter(|x| x.power.photonscope > 0.0)
        .map(|x| format!("{:.3} at {}", x.power.ratio.unwrap_or(0.0), depth_label(x)))
        .collect();
    let ratios = ratios.join(", ");
    // The first depth from which the file stores nothing where photonscope stores some.
    let empty_from = (0..DEPTHS)
        .find(|&k| d[k..].iter().all(|x| x.photons.file == 0) && d[k].power.photonscope > 0.0);
    let failing: Vec<usize> = (0..DEPTHS).filter(|&k| d[k].power.fails).collect();
    let direct_ok = !d[0].power.fails;
    if let Some(k) = empty_from.filter(|&k| k > 0 && failing.iter().any(|&f| f >= k)) {
        let share: f64 =
            d[k..].iter().map(|x| x.power.photonscope).sum::<f64>() / total_ours.max(1e-300);
        return vec![format!(
            "too little power at depth ≥ {k}: the file stores no photon after {} bounces, where photonscope stores {:.1}% of its power (total ratio {:.3}): a depth limit? photonscope ends paths by Russian roulette alone, which is unbiased",
            k - 1,
            100.0 * share,
            m.total.ratio.unwrap_or(0.0)
        )];
    }
    let deeper_dark = failing
        .iter()
        .all(|&k| d[k].power.file < d[k].power.photonscope);
    // The ratios at depths 1, 2, 3, ... fall: survivors lose a factor P per bounce.
    let falling = {
        let r: Vec<f64> = d[1..DEPTHS - 1]
            .iter()
            .filter(|x| x.photons.photonscope >= 100)
            .filter_map(|x| x.power.ratio)
            .collect();
        r.len() >= 2 && r.windows(2).all(|w| w[1] < w[0]) && r[0] < 1.0
    };
    if direct_ok && deeper_dark && falling {
        return vec![format!(
            "survivors too dark by ρ/P: no survival division? The direct photons agree and the ratio falls with each bounce ({ratios}), as the product of the survival probabilities P does: a survivor of Russian roulette carries Φ ρ / P"
        )];
    }
    if !direct_ok {
        let r0 = d[0].power.ratio.unwrap_or(0.0);
        // The same factor at every depth: a scale on every photon's power.
        if one_factor(d.iter().map(|x| &x.power), m.total.ratio.unwrap_or(0.0)) {
            return vec![format!(
                "{} power at every depth by the same factor ({ratios}): every photon's power is scaled; check the emitted power per photon, Φ_light / N with N the photons emitted (--photons {}), and the light's power",
                capital(dark_or_bright(&d[0].power)),
                m.emitted
            )];
        }
        return vec![format!(
            "the direct photons (depth 0) carry {} power (ratio {r0:.3}; by depth: {ratios}): check the emission: the power Φ_light / N and the emission pdf's weight",
            dark_or_bright(&d[0].power)
        )];
    }
    let first = failing.first().map_or(0, |&k| k);
    vec![format!(
        "{} power at {}, the direct photons agree ({ratios}): check the power after a bounce, Φ ρ / P for a survivor of Russian roulette",
        capital(dark_or_bright(&d[first].power)),
        depth_label(&d[first])
    )]
}

/// The diagnosis of a power deficit or excess without depths: surface by surface.
fn by_surface(m: &MapComparison) -> Vec<String> {
    let fails: Vec<String> = m
        .surfaces
        .iter()
        .filter(|s| s.power.fails)
        .map(|s| {
            format!(
                "{} {}",
                s.name,
                s.power
                    .ratio
                    .map_or("(none on photonscope's side)".into(), |r| format!(
                        "ratio {r:.3}"
                    ))
            )
        })
        .collect();
    let what = dark_or_bright(&m.total);
    let rt = m.total.ratio.unwrap_or(0.0);
    if one_factor(m.surfaces.iter().map(|s| &s.power), rt) {
        vec![format!(
            "{} power on every surface by one factor (total ratio {rt:.3}): every photon's power is scaled; check the emitted power per photon, Φ_light / N with N the photons emitted (--photons {}), the light's power, and Φ ρ / P after Russian roulette (a `depth` column in the file would tell these apart)",
            capital(what),
            m.emitted
        )]
    } else {
        vec![format!(
            "{what} power, by another factor on each surface (total ratio {rt:.3}; {}): light that arrives after more bounces is short, such as survivors of Russian roulette not divided by their survival probability (a `depth` column in the file would say at which depth)",
            if fails.is_empty() { "no surface alone fails".to_string() } else { fails.join(", ") }
        )]
    }
}

/// Whether the powers `q` are the file's = r × photonscope's for one factor r (the total's
/// ratio), within their noise: χ² of S' − r S over √(σ_file² + r² σ_photonscope²), with one
/// degree of freedom fewer than powers, not significant at 1%.
fn one_factor<'a>(q: impl Iterator<Item = &'a Quantity>, r: f64) -> bool {
    let (mut chi2, mut df) = (0.0, 0u32);
    for q in q.filter(|q| q.photonscope > 0.0) {
        let var = q.sigma_file.powi(2) + (r * q.sigma_photonscope).powi(2);
        if var > 0.0 {
            chi2 += (q.file - r * q.photonscope).powi(2) / var;
            df += 1;
        }
    }
    df < 2
        || statrs::distribution::ChiSquared::new((df - 1) as f64).map_or(true, |c| {
            statrs::distribution::ContinuousCDF::sf(&c, chi2) > 0.01
        })
}

fn capital(s: &str) -> String {
    let mut c = s.chars();
    c.next().map_or(String::new(), |f| {
        f.to_uppercase().collect::<String>() + c.as_str()
    })
}
