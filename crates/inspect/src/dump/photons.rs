//! photons.json and photons.png: the stored photons of both maps.

use super::model::{MapPhotons, PhotonsFile};
use super::{DumpOptions, MapChoice, Run, View};
use crate::json::write_model;
use crate::OrInput;
use photonscope_core::error::Result;
use photonscope_core::geometry::Ray;
use photonscope_core::photon::{MapKind, TracedPhoton};
use photonscope_figure::{
    okabe_ito, Canvas, Color, Figure, FigureDescription, Mark, MarkKind, WHITE,
};

/// photons.json, streamed into `w`.
pub fn json(run: &Run, opts: &DumpOptions, w: &mut dyn std::io::Write) -> std::io::Result<()> {
    let g = photonscope_core::photon::GlobalEmitter::new(run.scene, run.maps.global.pass.emitted)
        .photons_per_light();
    let c = photonscope_core::photon::CausticEmitter::new(run.scene, run.maps.caustic.pass.emitted)
        .photons_per_light();
    let c = if run.maps.caustic.pass.emitted == 0 {
        vec![0; c.len()]
    } else {
        c
    };
    let file = PhotonsFile {
        schema_version: super::SCHEMA_VERSION,
        float_digits: crate::json::SIGNIFICANT_DIGITS,
        global: MapPhotons::of(&run.maps.global, g, opts.dump_limit),
        caustic: MapPhotons::of(&run.maps.caustic, c, opts.dump_limit),
    };
    write_model(w, &file)
}

/// Whether the camera sees the point `p` (nothing in front of it on the eye ray).
pub fn visible(run: &Run, p: glam::Vec3) -> bool {
    let eye = run.scene.camera.eye;
    let to = p - eye;
    let dist = to.length();
    if !(dist > 0.0) {
        return false;
    }
    let ray = Ray::new(eye, to / dist);
    match run.scene.geometry.intersect(&ray, dist * (1.0 + 1e-3)) {
        Some(h) => h.t >= dist * (1.0 - 1e-3),
        None => true,
    }
}

/// A class of photon drawn in its own colour and mark.
struct Class {
    label: &'static str,
    colour: Color,
    kind: MarkKind,
    map: MapKind,
    test: fn(&TracedPhoton) -> bool,
}

/// The classes, in drawing order (the rarer caustic photons last, on top).
const CLASSES: [Class; 4] = [
    Class {
        label: "indirect (global map)",
        colour: okabe_ito::ORANGE,
        kind: MarkKind::Dot,
        map: MapKind::Global,
        test: |p| !p.flags.direct && !p.flags.caustic,
    },
    Class {
        label: "direct (global map)",
        colour: okabe_ito::SKY_BLUE,
        kind: MarkKind::Dot,
        map: MapKind::Global,
        test: |p| p.flags.direct,
    },
    Class {
        label: "caustic path L S+ D (global map)",
        colour: okabe_ito::REDDISH_PURPLE,
        kind: MarkKind::Dot,
        map: MapKind::Global,
        test: |p| p.flags.caustic,
    },
    Class {
        label: "caustic map",
        // White, far from the indirect photons' orange (yellow was too near it).
        colour: WHITE,
        kind: MarkKind::Cross,
        map: MapKind::Caustic,
        test: |_| true,
    },
];

/// Up to this many visible photons, each is drawn as its mark; beyond, the picture
/// shades pixels by density instead, which keeps a dense caustic focus readable.
pub const MARK_LIMIT: usize = 5_000;

/// The density image: for each pixel, the photons of each class within one pixel (3 × 3).
fn density_shading(c: &mut Canvas, classes: &[(&Class, Vec<(i32, i32)>)]) -> u32 {
    let (w, h) = (c.width() as i32, c.height() as i32);
    let mut count = vec![vec![0u32; (w * h) as usize]; classes.len()];
    for (k, (_, pts)) in classes.iter().enumerate() {
        for &(x, y) in pts {
            for yy in (y - 1).max(0)..=(y + 1).min(h - 1) {
                for xx in (x - 1).max(0)..=(x + 1).min(w - 1) {
                    count[k][(yy * w + xx) as usize] += 1;
                }
            }
        }
    }
    let total = |i: usize| count.iter().map(|c| c[i]).sum::<u32>();
    let max = (0..(w * h) as usize).map(total).max().unwrap_or(0);
    let span = (1.0 + max as f32).ln().max(1e-6);
    c.raster(
        &format!("photon density: colour of the rarest class present, brightness log(count), at most {max}"),
        (0, 0, w, h),
        |c| {
            for (i, n) in (0..(w * h) as usize).map(|i| (i, total(i))) {
                if n == 0 {
                    continue;
                }
                // The caustic map where its photons outnumber the global map's here (a
                // focus): it is the map a caustic is read from, and the global map's
                // caustic-path photons there are the same light (before, the rarer
                // global class painted the focus in its own colour). Elsewhere the
                // rarest class of the global map with a photon here (fewest in the
                // whole view), so that a minority class is not hidden under a common
                // one; the caustic map where the global map has none.
                let caustic = |k: usize| classes[k].0.map == MapKind::Caustic;
                let (mut in_caustic, mut in_global) = (0, 0);
                for (k, c) in count.iter().enumerate() {
                    if caustic(k) {
                        in_caustic += c[i];
                    } else {
                        in_global += c[i];
                    }
                }
                let focus = in_caustic > in_global;
                let k = (0..classes.len())
                    .filter(|&k| count[k][i] > 0)
                    .min_by_key(|&k| (caustic(k) != focus, classes[k].1.len(), std::cmp::Reverse(k)))
                    .unwrap_or(0);
                // Brightness from 0.3 for one photon to 1 at the densest pixel, on a log
                // scale, so that a focus a hundred times denser than its rim keeps its shape.
                let b = 0.3 + 0.7 * (1.0 + n as f32).ln() / span;
                let col = classes[k].0.colour;
                let s = |v: u8| (v as f32 * b).round() as u8;
                c.blend(i as i32 % w, i as i32 / w, Color::rgb(s(col.0), s(col.1), s(col.2)).alpha(235));
            }
        },
    );
    max
}

/// photons.png: the stored photons of the maps asked for, projected onto the camera view
/// over the dimmed render; one Okabe–Ito colour per class, dots for the global map and
/// crosses for the caustic map, or a density shading when there are many.
pub fn photons_figure(run: &Run, view: &View, opts: &DumpOptions) -> Result<Figure> {
    let d = FigureDescription::new(
        "photons.png",
        "photons",
        "Stored photons seen from the camera",
        format!("{} · {}", run.scene_name(), map_counts(run, opts.maps)),
    )
    .map(opts.maps.name());
    classes_figure(run, view, opts, d, &CLASSES)
}

/// The classes of photons-depth.png: the global map's photons by depth.
const DEPTHS: [Class; 4] = [
    Class {
        label: "depth 0: direct light",
        colour: okabe_ito::SKY_BLUE,
        kind: MarkKind::Dot,
        map: MapKind::Global,
        test: |p| p.depth == 0,
    },
    Class {
        label: "depth 1: one bounce",
        colour: okabe_ito::ORANGE,
        kind: MarkKind::Dot,
        map: MapKind::Global,
        test: |p| p.depth == 1,
    },
    Class {
        label: "depth 2",
        colour: okabe_ito::BLUISH_GREEN,
        kind: MarkKind::Dot,
        map: MapKind::Global,
        test: |p| p.depth == 2,
    },
    Class {
        label: "depth 3 and more",
        colour: okabe_ito::REDDISH_PURPLE,
        kind: MarkKind::Dot,
        map: MapKind::Global,
        test: |p| p.depth >= 3,
    },
];

/// photons-depth.png: another program's global-map photons by depth (the bounces
/// before each hit), when its file gives every photon's depth; `None` otherwise
/// (photonscope's own dumps draw the classes of photons.png).
pub fn photons_depth_figure(run: &Run, view: &View, opts: &DumpOptions) -> Option<Result<Figure>> {
    if !draws_depth(run, opts) {
        return None;
    }
    let o = run.origin.as_ref()?;
    let d = FigureDescription::new(
        "photons-depth.png",
        "photons",
        "Stored photons seen from the camera, by depth",
        format!(
            "{} · {}",
            run.scene_name(),
            map_counts(run, super::MapChoice::Global)
        ),
    )
    .map("global")
    .note(format!(
        "Depth as {} gives it: the bounces before the photon's hit (0 = direct light).",
        o.name
    ));
    Some(classes_figure(run, view, opts, d, &DEPTHS))
}

/// Whether the dump draws photons-depth.png: another program's map whose file gives
/// every photon's depth, with the global map shown.
pub fn draws_depth(run: &Run, opts: &DumpOptions) -> bool {
    run.origin.as_ref().is_some_and(|o| o.has_depth) && opts.maps.has(MapKind::Global)
}

/// The photons of `classes` over the view, described by `d`.
fn classes_figure(
    run: &Run,
    view: &View,
    opts: &DumpOptions,
    d: FigureDescription,
    classes_drawn: &[Class],
) -> Result<Figure> {
    let mut c = view.canvas()?;
    let (w, h) = (c.width() as f32, c.height() as f32);
    let mark_r = 2;
    let mut d = d;
    let mut hidden = 0;
    let mut classes: Vec<(&Class, Vec<(i32, i32)>)> = Vec::new();
    for class in classes_drawn.iter().filter(|k| opts.maps.has(k.map)) {
        let mut pts = Vec::new();
        for p in run
            .stage(class.map)
            .pass
            .photons
            .iter()
            .filter(|p| (class.test)(p))
        {
            let Some((x, y, _)) = view.project(p.p) else {
                continue;
            };
            if !(x >= 0.0 && y >= 0.0 && x < w && y < h) {
                continue;
            }
            if visible(run, p.p) {
                pts.push((x as i32, y as i32));
            } else if opts.show_hidden {
                c.mark(
                    class.kind,
                    x as i32,
                    y as i32,
                    mark_r,
                    class.colour.alpha(60),
                );
            } else {
                hidden += 1;
            }
        }
        if !pts.is_empty() {
            d = d.entry(
                format!("{} · {}", class.label, thousands(pts.len() as u64)),
                class.colour,
                Mark::Marker(class.kind),
            );
            classes.push((class, pts));
        }
    }
    let shown: usize = classes.iter().map(|(_, p)| p.len()).sum();
    if shown > MARK_LIMIT {
        let max = density_shading(&mut c, &classes);
        let both = classes.iter().any(|(k, _)| k.map == MapKind::Caustic)
            && classes.iter().any(|(k, _)| k.map == MapKind::Global);
        let rule = if both {
            "the caustic map's colour where its photons within one pixel outnumber the global map's (a focus: the map a caustic is read from), elsewhere the colour of the rarest global-map class there (so that minority classes stay visible)"
        } else {
            "the colour of the rarest class with a photon within one pixel (so that minority classes stay visible)"
        };
        d = d.note(format!(
            "{} photons are too many to mark one by one: each pixel takes {rule}, brighter where more land (log scale, brightest: {max} photons in 3×3 pixels).",
            thousands(shown as u64)
        ));
    } else {
        for (class, pts) in &classes {
            for &(x, y) in pts {
                c.mark(class.kind, x, y, mark_r, class.colour.alpha(220));
            }
        }
    }
    if hidden > 0 {
        d = d.note(format!(
            "{} photons hidden from the camera are not drawn (--show-hidden draws them faintly).",
            thousands(hidden)
        ));
    }
    Figure::new(d, &c).or_input()
}

/// "global map: 9,812 stored of 10,000 emitted · caustic map: …" for the maps shown.
pub fn map_counts(run: &Run, maps: MapChoice) -> String {
    let mut parts = Vec::new();
    for m in [MapKind::Global, MapKind::Caustic] {
        if maps.has(m) {
            let st = run.stage(m);
            parts.push(if st.stored == 0 {
                format!("{} map: empty", m.name())
            } else {
                format!(
                    "{} map: {} photons stored of {} emitted",
                    m.name(),
                    thousands(st.stored as u64),
                    thousands(st.pass.emitted)
                )
            });
        }
    }
    parts.join(" · ")
}

/// `n` with thin groups of three digits: 12,345.
pub fn thousands(n: u64) -> String {
    let s = n.to_string();
    let mut out = String::new();
    for (i, ch) in s.chars().enumerate() {
        if i > 0 && (s.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(ch);
    }
    out
}
