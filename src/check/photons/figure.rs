//! photons.png (and photons-caustic.png), `check --photon-map --out DIR`: each map's stored
//! power, surface by surface and depth by depth, as the file's over photonscope's, with
//! the noise bound of the difference. Every number drawn is the report's.

use super::diagnose::depth_label;
use super::{MapComparison, PhotonReport, Quantity};
use photonscope_core::error::Result;
use photonscope_core::photon::MapKind;
use photonscope_figure::ticks::{label, ticks, Scale};
use photonscope_figure::{
    font, okabe_ito, Canvas, Figure, FigureDescription, Mark, BLACK, GREY, NEUTRAL, WHITE,
};
use photonscope_inspect::OrInput;

/// The band drawn about 1: this many standard deviations of the difference.
pub const BOUND_SIGMAS: f64 = 2.0;

/// One row: its label and its power.
struct Row<'a> {
    label: String,
    power: &'a Quantity,
}

/// The half-width of the noise bound about 1 in ratio units: 2 σ of the difference over
/// photonscope's value.
fn bound(q: &Quantity) -> Option<f64> {
    (q.photonscope > 0.0).then(|| {
        BOUND_SIGMAS * (q.sigma_file.powi(2) + q.sigma_photonscope.powi(2)).sqrt() / q.photonscope
    })
}

/// The file name of map `m`'s figure.
pub fn file_name(m: &MapComparison) -> String {
    if m.map == MapKind::Global {
        "photons.png".into()
    } else {
        format!("photons-{}.png", m.map)
    }
}

/// The figure of map `m` of report `r`.
pub fn power_figure(r: &PhotonReport, m: &MapComparison) -> Result<Figure> {
    let mut sections: Vec<(&str, Vec<Row>)> = vec![(
        "by surface",
        std::iter::once(Row {
            label: "total".into(),
            power: &m.total,
        })
        .chain(m.surfaces.iter().map(|s| Row {
            label: format!("{} ({})", s.name, s.material),
            power: &s.power,
        }))
        .collect(),
    )];
    if !m.depths.is_empty() {
        sections.push((
            "by depth (bounces before the hit)",
            m.depths
                .iter()
                .map(|d| Row {
                    label: depth_label(d),
                    power: &d.power,
                })
                .collect(),
        ));
    }
    let rows = || sections.iter().flat_map(|s| s.1.iter());
    // The ratio axis: every ratio and bound, and at least 0.9 to 1.1.
    let (mut lo, mut hi) = (0.9f64, 1.1f64);
    for row in rows() {
        if let (Some(r), Some(b)) = (row.power.ratio, bound(row.power)) {
            lo = lo.min(r).min(1.0 - b);
            hi = hi.max(r).max(1.0 + b);
        }
    }
    let (lo, hi) = (
        (lo - 0.05 * (hi - lo)).max(0.0),
        (hi + 0.05 * (hi - lo)).min(4.0),
    );
    let lo = if lo < 0.05 { 0.0 } else { lo };
    let probe = Canvas::new(1, 1, BLACK).expect("a 1×1 canvas");
    let px = probe.type_px(16.0);
    let row_h = (font::line_height(px) * 1.9).ceil() as u32;
    let left = rows()
        .map(|r| font::text_width(&r.label, px))
        .fold(0.0f32, f32::max)
        .ceil() as u32
        + 24;
    let right_text = |q: &Quantity| match (q.ratio, q.z) {
        (Some(r), Some(z)) => format!("{r:.3} (z {z:+.1})"),
        (Some(r), None) => format!("{r:.3}"),
        (None, _) => "photonscope stores none".into(),
    };
    let right = rows()
        .map(|r| font::text_width(&right_text(r.power), px))
        .fold(font::text_width("ratio (z)", px), f32::max)
        .ceil() as u32
        + 24;
    let plot_w = 560u32;
    let n_rows: u32 = sections.iter().map(|s| s.1.len() as u32 + 1).sum();
    let axis_h = row_h * 2;
    let (w, h) = (left + plot_w + right, n_rows * row_h + axis_h);
    let mut c = Canvas::new(w, h, BLACK)
        .ok_or_else(|| photonscope_core::Error::input("the figure is too large to draw"))?;
    let x_of = |v: f64| left as f32 + plot_w as f32 * ((v - lo) / (hi - lo)) as f32;
    let grid = ticks(lo, hi, Scale::Linear);
    // The inner ticks, and 0 when the axis starts there (a map with none at some depth).
    let mut shown = grid[1..grid.len().saturating_sub(1)].to_vec();
    if lo == 0.0 {
        shown.insert(0, 0.0);
    }
    for &t in &shown {
        let x = x_of(t);
        c.polyline(
            &[(x, 0.0), (x, (h - axis_h) as f32)],
            false,
            1.0,
            GREY.alpha(90),
        );
        let s = label(t);
        let tw = font::text_width(&s, px);
        c.text(&s, x - tw / 2.0, (h - axis_h) as f32 + 4.0, 16.0, WHITE);
    }
    let axis = "the file's stored power / photonscope's";
    let aw = font::text_width(axis, px);
    c.text(
        axis,
        left as f32 + (plot_w as f32 - aw) / 2.0,
        (h - axis_h) as f32 + row_h as f32,
        16.0,
        WHITE,
    );
    // photonscope's value: the line at 1.
    let x1 = x_of(1.0);
    let mut y = 0u32;
    for (title, section) in &sections {
        c.text(title, 8.0, y as f32 + row_h as f32 * 0.25, 16.0, NEUTRAL);
        if y == 0 {
            c.text(
                "ratio (z)",
                (left + plot_w + 12) as f32,
                row_h as f32 * 0.25,
                16.0,
                NEUTRAL,
            );
        }
        y += row_h;
        for row in section {
            let q = row.power;
            let mid = y as f32 + row_h as f32 / 2.0;
            c.text(
                &row.label,
                12.0,
                y as f32 + row_h as f32 * 0.25,
                16.0,
                WHITE,
            );
            if let Some(b) = bound(q) {
                let (a, e) = (x_of((1.0 - b).max(lo)), x_of((1.0 + b).min(hi)));
                let bh = row_h as f32 * 0.5;
                c.rect(
                    a as i32,
                    (mid - bh / 2.0) as i32,
                    (e - a).max(1.0) as i32,
                    bh as i32,
                    NEUTRAL.alpha(120),
                );
            }
            c.polyline(
                &[(x1, y as f32), (x1, (y + row_h) as f32)],
                false,
                2.0,
                WHITE,
            );
            if let Some(r) = q.ratio {
                let col = if !q.fails {
                    okabe_ito::BLUISH_GREEN
                } else if r < 1.0 {
                    okabe_ito::SKY_BLUE
                } else {
                    okabe_ito::VERMILLION
                };
                let x = x_of(r.clamp(lo, hi));
                c.dot(x as i32, mid as i32, (row_h as f32 * 0.22) as i32, col);
            }
            c.text(
                &right_text(q),
                (left + plot_w + 12) as f32,
                y as f32 + row_h as f32 * 0.25,
                16.0,
                if q.fails { okabe_ito::YELLOW } else { WHITE },
            );
            y += row_h;
        }
    }
    let verdict = if r.pass { "PASS" } else { "FAIL" };
    let failing = m.total.fails as usize
        + m.surfaces.iter().filter(|s| s.power.fails).count()
        + m.depths.iter().filter(|d| d.power.fails).count();
    let scene = std::path::Path::new(&r.scene)
        .file_name()
        .map_or(r.scene.clone(), |f| f.to_string_lossy().to_string());
    let file = std::path::Path::new(&r.file)
        .file_name()
        .map_or(r.file.clone(), |f| f.to_string_lossy().to_string());
    let mut d = FigureDescription::new(
        &file_name(m),
        "check",
        format!(
            "{verdict}: stored power of {file} over photonscope's, {} map ({} of {} powers differ)",
            m.map,
            failing,
            rows().count()
        ),
        format!(
            "{scene} · {} photons emitted · {} in the file, {} in photonscope's · α = {} (Holm, {} tests)",
            m.emitted, m.file_photons, m.photonscope_photons, r.significance, r.tests
        ),
    )
    .map(m.map.name())
    .entry("photonscope (ratio 1)", WHITE, Mark::Line)
    .entry(
        format!("photonscope ± {BOUND_SIGMAS}σ of the difference: the noise of both maps"),
        NEUTRAL,
        Mark::Area,
    )
    .entry("the file, within the noise", okabe_ito::BLUISH_GREEN, Mark::Marker(photonscope_figure::MarkKind::Dot))
    .entry("the file, significantly too little power", okabe_ito::SKY_BLUE, Mark::Marker(photonscope_figure::MarkKind::Dot))
    .entry("the file, significantly too much power", okabe_ito::VERMILLION, Mark::Marker(photonscope_figure::MarkKind::Dot))
    .note(format!(
        "Power W, the channels summed. σ: photonscope's from its per-path sums, the file's from its own photons' powers. A power fails where |z| is significant at α = {} after Holm's correction (yellow numbers); a dot outside the band is |z| > {BOUND_SIGMAS}, which alone is not a failure.",
        r.significance
    ));
    let caustic = m.map == MapKind::Caustic;
    for dg in r
        .diagnosis
        .iter()
        .filter(|d| d.starts_with("caustic map: ") == caustic)
    {
        d = d.note(format!("Diagnosis: {dg}"));
    }
    Figure::new(d, &c).or_input()
}
