//! The photon-map report as text: one measure (the ratio file / photonscope and its z)
//! in the sentences and the tables alike.

use super::diagnose::{count, depth_label};
use super::{PhotonReport, Quantity};
use std::fmt::Write;

fn ratio(q: &Quantity) -> String {
    q.ratio
        .map_or("none in photonscope's".into(), |r| format!("{r:.3}"))
}

fn z(q: &Quantity) -> String {
    q.z.map_or("-".into(), |z| format!("{z:+.2}"))
}

/// A test's verdict in its table's last column.
fn mark(fails: bool) -> &'static str {
    if fails {
        "FAIL"
    } else {
        ""
    }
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
        "test: stored power (total, per surface, per depth) as a ratio file / photonscope with z against both maps' noise; power over each surface's cells and incoming directions by a power-weighted χ²; photon counts shown, not tested; {} at significance {} after Holm's correction",
        count(r.tests as usize, "test", "tests"),
        r.significance
    );
    for m in &r.maps {
        let t = &m.total;
        let _ = writeln!(
            s,
            "{} map ({} photons emitted; {} in the file, {} in photonscope's): total stored power {} W, photonscope {} W, ratio {} (z {})",
            m.map,
            m.emitted,
            m.file_photons,
            m.photonscope_photons,
            t.file,
            t.photonscope,
            ratio(t),
            z(t)
        );
        let _ = writeln!(
            s,
            "  {:<24} {:>10} {:>12} {:>7} {:>7} {:>8} {:>11} {:>7} {:>7}",
            "surface",
            "power W",
            "photonscope",
            "ratio",
            "z",
            "photons",
            "photonscope",
            "p dens",
            "p dir"
        );
        for x in &m.surfaces {
            let failed = x.power.fails || x.density.fails || x.directions.fails;
            let _ = writeln!(
                s,
                "  {:<24} {:>10} {:>12} {:>7} {:>7} {:>8} {:>11} {:>7.3} {:>7.3} {}",
                format!("{} ({})", x.name, x.material),
                x.power.file,
                x.power.photonscope,
                ratio(&x.power),
                z(&x.power),
                x.photons.file,
                x.photons.photonscope,
                x.density.p,
                x.directions.p,
                mark(failed)
            );
        }
        if !m.depths.is_empty() {
            let _ = writeln!(
                s,
                "  {:<24} {:>10} {:>12} {:>7} {:>7} {:>8} {:>11}",
                "depth", "power W", "photonscope", "ratio", "z", "photons", "photonscope"
            );
            for d in &m.depths {
                let _ = writeln!(
                    s,
                    "  {:<24} {:>10} {:>12} {:>7} {:>7} {:>8} {:>11} {}",
                    depth_label(d),
                    d.power.file,
                    d.power.photonscope,
                    ratio(&d.power),
                    z(&d.power),
                    d.photons.file,
                    d.photons.photonscope,
                    mark(d.power.fails)
                );
            }
        }
    }
    let verdict = if r.pass { "PASS" } else { "FAIL" };
    let failed = r.failures.len();
    let _ = writeln!(
        s,
        "{verdict}: {failed} of {} failed",
        count(r.tests as usize, "test", "tests")
    );
    for f in &r.failures {
        let _ = writeln!(s, "  {f}");
    }
    for d in &r.diagnosis {
        let _ = writeln!(s, "diagnosis: {d}");
    }
    for n in &r.notes {
        let _ = writeln!(s, "note: {n}");
    }
    // The table lines end with a space where no test failed; trim them.
    s.lines().map(|l| l.trim_end().to_string() + "\n").collect()
}
