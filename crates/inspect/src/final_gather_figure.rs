//! final-gather.png and cache-lookup.png, written by `explain --out` where the pixel's
//! indirect light comes from final gathering. final-gather.png draws one gather's rays
//! (the heaviest record of the pixel's cache lookup, a record made at the pixel, or the
//! uncached gather made at its point) over the render, coloured by how each ray ended,
//! and on the hemisphere seen from above, each ray a mark at its direction coloured by
//! the radiance it brings back. cache-lookup.png draws the records around the pixel's
//! diffuse point: those the lookup used with their radius of validity a R_i and their
//! share of the weights, the others as small marks.
//!
//! Both draw the explain model's numbers (rays, outcomes, records, weights): nothing is
//! gathered or weighed again here.

pub use super::backdrop::Backdrop;
use super::explain::model::{EventView, ExplainAnswer, GatherRayView, RecordUse};
use super::gather_figure::{crop, tangent_frame};
use super::values::Num3;
use crate::OrInput;
use glam::Vec3;
use photonscope_core::error::{Error, Result};
use photonscope_core::render::{linear_to_srgb8, Context};
use photonscope_figure::disc_outline;
use photonscope_figure::{
    okabe_ito, Canvas, Color, ColourBar, Figure, FigureDescription, Mark, MarkKind, Palette, BLACK,
    NEUTRAL, WHITE,
};
use rayon::prelude::*;
use std::f32::consts::PI;

/// The colour of a hemisphere mark whose ray brings nothing.
const NOTHING: Color = NEUTRAL;

/// Side of the render view and of the hemisphere inset, in pixels.
const VIEW: u32 = 512;
/// Side of the hemisphere inset, in pixels.
const DOME: u32 = 400;

/// One gather as the figure draws it: where it was made and its rays.
struct Shown<'a> {
    /// What it is, for the title.
    what: String,
    /// Where it was made, for the subtitle.
    made: String,
    origin: Vec3,
    normal: Vec3,
    rays: Vec<&'a GatherRayView>,
    /// The outcome counts' sentence and the result.
    notes: Vec<String>,
}

/// The gather final-gather.png shows: the first record whose gather explain made again
/// (the heaviest of a lookup, else one made at the pixel), else the first uncached gather.
fn shown(a: &ExplainAnswer) -> Option<Shown<'_>> {
    if let Some(r) = a
        .cache_records_used
        .iter()
        .chain(&a.cache_records_made)
        .next()
    {
        return Some(Shown {
            what: format!("record {}'s {} rays", r.record, r.rays.len()),
            made: format!(
                "the record was made for pixel ({}, {})",
                r.pixel[0], r.pixel[1]
            ),
            origin: v(&r.point),
            normal: v(&r.normal),
            rays: r.rays.iter().collect(),
            notes: vec![r.outcomes.text.clone(), r.result.trim().to_string()],
        });
    }
    let (mut point, mut normal) = (Vec3::ZERO, Vec3::Y);
    let mut rays = Vec::new();
    for s in &a.events {
        match &s.data {
            EventView::Hit {
                point: p,
                normal: n,
                ..
            } => {
                (point, normal) = (v(p), v(n));
                rays.clear();
            }
            EventView::FinalGatherRay(r) => rays.push(r),
            EventView::FinalGather { outcomes, .. } => {
                let last = s
                    .text
                    .last()
                    .map_or(String::new(), |t| t.trim().to_string());
                return Some(Shown {
                    what: format!("{} rays at the pixel's point", rays.len()),
                    made: "no cache record: gathered at this point".to_string(),
                    origin: point,
                    normal,
                    rays,
                    notes: vec![outcomes.text.clone(), last],
                });
            }
            _ => {}
        }
    }
    None
}

fn v(n: &Num3) -> Vec3 {
    Vec3::new(n[0].get() as f32, n[1].get() as f32, n[2].get() as f32)
}

/// Each outcome's colour and mark, and its legend words.
pub fn outcome_style(outcome: &str) -> (Color, MarkKind, &'static str) {
    match outcome {
        "diffuse" => (
            okabe_ito::SKY_BLUE,
            MarkKind::Dot,
            "diffuse: read the precomputed irradiance",
        ),
        "further" => (
            okabe_ito::YELLOW,
            MarkKind::Square,
            "too close: taken one bounce further",
        ),
        "escaped" => (okabe_ito::VERMILLION, MarkKind::Ring, "escaped the scene"),
        "light" => (
            WHITE,
            MarkKind::Cross,
            "hit a light (its shadow rays' part)",
        ),
        "glossy" => (
            okabe_ito::REDDISH_PURPLE,
            MarkKind::Dot,
            "rough glossy: global map",
        ),
        "unlit" => (
            okabe_ito::BLUE,
            MarkKind::Square,
            "diffuse, no precomputed irradiance",
        ),
        "below" => (
            NEUTRAL,
            MarkKind::Cross,
            "below the geometric surface: not traced",
        ),
        _ => (
            okabe_ito::BLUISH_GREEN,
            MarkKind::Cross,
            "ended in mirrors and glass",
        ),
    }
}

/// The whole render at a stride of `s` pixels (each rendered pixel shown s × s), dimmed
/// so that marks read over it.
fn whole_view(ctx: &Context, backdrop: Backdrop, s: u32) -> Result<Canvas> {
    let r = &ctx.settings.render;
    let (w, h) = (r.width.div_ceil(s), r.height.div_ceil(s));
    let pixels: Vec<[u8; 3]> = (0..w * h)
        .into_par_iter()
        .map(|i| {
            let (x, y) = ((i % w) * s, (i / w) * s);
            let l = backdrop.radiance(ctx, x.min(r.width - 1), y.min(r.height - 1));
            (l * r.exposure * 0.5).to_array().map(linear_to_srgb8)
        })
        .collect();
    let (cw, ch) = (w * s, h * s);
    let mut rgb = vec![0u8; (cw * ch * 3) as usize];
    for (j, px) in rgb.chunks_exact_mut(3).enumerate() {
        let (x, y) = (j as u32 % cw / s, j as u32 / cw / s);
        px.copy_from_slice(&pixels[(y * w + x) as usize]);
    }
    let mut c =
        Canvas::new(cw, ch, BLACK).ok_or_else(|| Error::input("the render view has no size"))?;
    c.put_rgb8(&rgb, 1.0);
    Ok(c)
}

/// R + G + B of a ray's radiance.
fn brightness(r: &GatherRayView) -> f64 {
    r.radiance.iter().map(|c| c.get()).sum()
}

/// final-gather.png of explained pixel `a`, or `None` when no gather was made for it.
pub fn final_gather_figure(
    ctx: &Context,
    a: &ExplainAnswer,
    scene: &str,
    backdrop: Backdrop,
) -> Result<Option<Figure>> {
    let Some(g) = shown(a) else {
        return Ok(None);
    };
    let r = &ctx.settings.render;
    let s = (r.width.max(r.height)).div_ceil(VIEW).max(1);
    let mut left = whole_view(ctx, backdrop, s)?;
    let cam = &ctx.scene.camera;
    let to = |p: Vec3| {
        cam.project(p, r.width, r.height)
            .map(|(x, y, _)| (x / s as f32, y / s as f32))
    };
    let far = ctx.scene.bounds().max - ctx.scene.bounds().min;
    let reach = far.length();
    let hi = g.rays.iter().map(|r| brightness(r)).fold(0.0, f64::max);
    let bar = ColourBar::new("ray's L, R+G+B", "W/(m² sr)", Palette::Viridis, 0.0, hi);
    // The rays that bring most are drawn last, on top.
    let mut order: Vec<&&GatherRayView> = g.rays.iter().collect();
    order.sort_by(|a, b| {
        brightness(a)
            .total_cmp(&brightness(b))
            .then(a.index.cmp(&b.index))
    });
    for ray in &order {
        let (colour, _, _) = outcome_style(ray.outcome.name());
        let end = if ray.reached_diffuse {
            v(&ray.end)
        } else {
            // Escaped, lost or not traced: a stub along its direction.
            g.origin + v(&ray.direction) * (0.15 * reach)
        };
        let pts: Vec<(f32, f32)> = (0..=12)
            .filter_map(|k| to(g.origin.lerp(end, k as f32 / 12.0)))
            .collect();
        left.polyline(&pts, false, 1.0, colour.alpha(110));
        if ray.reached_diffuse {
            if let Some((x, y)) = to(end) {
                left.mark(
                    MarkKind::Dot,
                    x.round() as i32,
                    y.round() as i32,
                    2,
                    bar.colour(brightness(ray)),
                );
            }
        }
    }
    if let Some((x, y)) = to(g.origin) {
        left.mark(
            MarkKind::Cross,
            x.round() as i32,
            y.round() as i32,
            6,
            okabe_ito::ORANGE,
        );
    }
    let dome = dome_panel(&g, cam, &bar)?;
    let gap = 16;
    let mut plot = Canvas::new(
        left.width() + gap + dome.width(),
        left.height().max(dome.height()),
        BLACK,
    )
    .ok_or_else(|| Error::input("the final-gather picture has no size"))?;
    plot.blit(&left, 0, 0);
    plot.blit(&dome, (left.width() + gap) as i32, 0);
    Ok(Some(
        Figure::new(describe(a, &g, scene, bar), &plot).or_input()?,
    ))
}

/// The hemisphere from above (the projected disc: a ray at θ, φ sits at sin θ from the
/// centre), each ray a mark of its outcome coloured by its radiance.
fn dome_panel(
    g: &Shown,
    cam: &photonscope_core::camera::Camera,
    bar: &ColourBar,
) -> Result<Canvas> {
    let mut c = Canvas::new(DOME, DOME, Color::rgb(20, 20, 26))
        .ok_or_else(|| Error::input("the inset has no size"))?;
    let (t, b) = tangent_frame(g.normal, cam.right, cam.up);
    let mid = DOME as f32 / 2.0;
    let rad = mid - 40.0;
    let horizon: Vec<(f32, f32)> = (0..96)
        .map(|i| {
            let a = i as f32 / 96.0 * 2.0 * PI;
            (mid + rad * a.cos(), mid + rad * a.sin())
        })
        .collect();
    c.polyline(&horizon, true, 2.0, WHITE);
    // Every mark is a dot coloured by the ray's radiance, as the colour bar reads; a ray
    // that brings nothing is a grey cross (the legend says so): the outcome colours are
    // the left panel's lines only.
    for ray in &g.rays {
        let d = v(&ray.direction);
        let (x, y) = (mid + d.dot(t) * rad, mid - d.dot(b) * rad);
        let (kind, colour) = if brightness(ray) <= 0.0 {
            (MarkKind::Cross, NOTHING)
        } else {
            (MarkKind::Dot, bar.colour(brightness(ray)))
        };
        c.mark(kind, x.round() as i32, y.round() as i32, 3, colour);
    }
    c.text("hemisphere from above", 8.0, 4.0, 22.0, WHITE);
    c.text(
        "rim: horizon · centre: normal",
        8.0,
        DOME as f32 - 30.0,
        22.0,
        WHITE,
    );
    Ok(c)
}

fn describe(a: &ExplainAnswer, g: &Shown, scene: &str, bar: ColourBar) -> FigureDescription {
    let mut d = FigureDescription::new(
        "final-gather.png",
        "explain",
        format!("Final gathering: {}", g.what),
        format!(
            "{scene} · explained pixel ({}, {}) · {}",
            a.pixel[0], a.pixel[1], g.made
        ),
    )
    .entry(
        "the gathering point",
        okabe_ito::ORANGE,
        Mark::Marker(MarkKind::Cross),
    );
    for name in [
        "diffuse", "further", "escaped", "light", "glossy", "unlit", "below", "lost",
    ] {
        let n = g.rays.iter().filter(|r| r.outcome.name() == name).count();
        if n > 0 {
            let (colour, _, label) = outcome_style(name);
            d = d.entry(format!("ray line: {label} ({n})"), colour, Mark::Line);
        }
    }
    let none = g.rays.iter().filter(|r| brightness(r) <= 0.0).count();
    if none > 0 {
        d = d.entry(
            format!("hemisphere: a ray that brings nothing ({none})"),
            NOTHING,
            Mark::Marker(MarkKind::Cross),
        );
    }
    d.colour_bar = Some(bar);
    for n in &g.notes {
        d = d.note(n.clone());
    }
    d.note("Left: the render (dimmed), each ray a line from the point coloured by how it ended (the legend's lines), its end a dot coloured by the radiance it brings back (the colour bar); rays that reach no surface are drawn as short stubs. Right: the same rays on the hemisphere, each a dot coloured by the radiance it brings back (the colour bar), or a grey cross when it brings nothing.")
}

/// cache-lookup.png: the records around the pixel's first cache lookup, or `None` when
/// no lookup used a record.
pub fn cache_lookup_figure(
    ctx: &Context,
    a: &ExplainAnswer,
    scene: &str,
    backdrop: Backdrop,
) -> Result<Option<Figure>> {
    let Some(cache) = &ctx.cache else {
        return Ok(None);
    };
    let lookup = a.events.iter().find_map(|s| match &s.data {
        EventView::CacheLookup {
            point,
            records,
            irradiance,
            ..
        } if !records.is_empty() => Some((v(point), records, irradiance)),
        _ => None,
    });
    let Some((x, records, irradiance)) = lookup else {
        return Ok(None);
    };
    let r = &ctx.settings.render;
    let cam = &ctx.scene.camera;
    let project = |p: Vec3| cam.project(p, r.width, r.height).map(|(x, y, _)| (x, y));
    let (px, py) = project(x).unwrap_or((a.pixel[0] as f32 + 0.5, a.pixel[1] as f32 + 0.5));
    let ring = |u: &RecordUse| {
        let n = cache.records[u.record as usize].n;
        let (t, b) = tangent_frame(n, cam.right, cam.up);
        disc_outline(
            v(&u.record_point),
            (t, b),
            u.radius_of_validity.get() as f32,
            72,
        )
    };
    let extent = records
        .iter()
        .flat_map(ring)
        .filter_map(project)
        .map(|(x, y)| (x - px).abs().max((y - py).abs()))
        .fold(8.0f32, f32::max);
    let half = ((extent * 1.15).ceil() as i64).clamp(8, 128);
    // Kept inside the image where it can be, so that no half of it is black.
    let keep = |p: f32, size: u32| {
        let (lo, hi) = (half, size as i64 - half);
        (p.floor() as i64).clamp(lo.min(hi), hi.max(lo))
    };
    let mut c = crop(ctx, backdrop, keep(px, r.width), keep(py, r.height), half)?;
    let (x0, y0, z) = (c.x0, c.y0, c.zoom);
    let to = |q: Vec3| project(q).map(|(x, y)| ((x - x0) * z, (y - y0) * z));
    let (cw, ch) = (c.canvas.width() as f32, c.canvas.height() as f32);
    let inside = |(x, y): (f32, f32)| x >= 0.0 && y >= 0.0 && x < cw && y < ch;
    let others = mark_others(&mut c.canvas, cache, records, x, &to, &inside);
    for (k, u) in records.iter().enumerate() {
        let colour = okabe_ito::YELLOW;
        let outline: Vec<(f32, f32)> = ring(u).into_iter().filter_map(&to).collect();
        c.canvas.polyline(
            &outline,
            true,
            if k == 0 { 2.5 } else { 1.5 },
            colour.alpha(200),
        );
        if let Some((qx, qy)) = to(v(&u.record_point)) {
            c.canvas.mark(
                MarkKind::Dot,
                qx.round() as i32,
                qy.round() as i32,
                5,
                colour,
            );
            c.canvas.label(
                &format!("{}", k + 1),
                qx.round() as i32 + 6,
                qy.round() as i32 - 22,
                1,
                WHITE,
            );
        }
    }
    if let Some((qx, qy)) = to(x) {
        c.canvas.mark(
            MarkKind::Cross,
            qx.round() as i32,
            qy.round() as i32,
            7,
            okabe_ito::ORANGE,
        );
    }
    let counts = (cache.records.len(), others, cache.error);
    let d = lookup_describe(a, records, irradiance, counts, scene);
    Ok(Some(Figure::new(d, &c.canvas).or_input()?))
}

/// The other records in view, near enough to matter (within twice the largest radius
/// of validity of the records used): small grey marks. Returns how many were drawn.
fn mark_others(
    canvas: &mut Canvas,
    cache: &photonscope_core::render::IrradianceCache,
    records: &[RecordUse],
    x: Vec3,
    to: &dyn Fn(Vec3) -> Option<(f32, f32)>,
    inside: &dyn Fn((f32, f32)) -> bool,
) -> usize {
    let near = 2.0
        * records
            .iter()
            .map(|u| u.radius_of_validity.get() as f32)
            .fold(0.0, f32::max);
    let mut others = 0;
    for (i, rec) in cache.records.iter().enumerate() {
        if records.iter().any(|u| u.record as usize == i) {
            continue;
        }
        if let Some(q) = to(rec.p).filter(|q| inside(*q)) {
            if (rec.p - x).length() < near {
                canvas.mark(
                    MarkKind::Dot,
                    q.0.round() as i32,
                    q.1.round() as i32,
                    2,
                    NEUTRAL,
                );
                others += 1;
            }
        }
    }
    others
}

/// final-gather.png (or, with `lookup`, cache-lookup.png) of pixel `pixel`'s sample 0,
/// or `None` when the pixel has no such picture: the page's view of them, drawn over
/// `backdrop` (the server's run frame).
pub fn pixel_figure(
    ctx: &Context,
    pixel: (u32, u32),
    lookup: bool,
    backdrop: Backdrop,
) -> Result<Option<Figure>> {
    let a = super::answers::explain_answer(ctx, pixel, 0)?;
    let name = super::gather_figure::scene_name(ctx);
    let figure = if lookup {
        cache_lookup_figure(ctx, &a, &name, backdrop)?
    } else {
        final_gather_figure(ctx, &a, &name, backdrop)?
    };
    Ok(figure)
}

/// cache-lookup.png's words: the legend, each record used with its numbers, and the
/// interpolation; `counts` are the cache's records, those drawn nearby and its a.
fn lookup_describe(
    a: &ExplainAnswer,
    records: &[RecordUse],
    irradiance: &Num3,
    (total, others, error): (usize, usize, f32),
    scene: &str,
) -> FigureDescription {
    let mut d = FigureDescription::new(
        "cache-lookup.png",
        "explain",
        format!(
            "Irradiance-cache lookup at pixel ({}, {})",
            a.pixel[0], a.pixel[1]
        ),
        format!(
            "{scene} · {} used of {} records · a = {}",
            records.len(),
            total,
            crate::text::sig(error as f64)
        ),
    )
    .entry(
        "the pixel's diffuse point x",
        okabe_ito::ORANGE,
        Mark::Marker(MarkKind::Cross),
    )
    .entry(
        format!(
            "record used ({}), numbered by weight as listed below",
            records.len()
        ),
        okabe_ito::YELLOW,
        Mark::Marker(MarkKind::Dot),
    )
    .entry(
        "its radius of validity a R_i (thickest: largest weight)",
        okabe_ito::YELLOW,
        Mark::Line,
    )
    .entry(
        format!("other records nearby ({others})"),
        NEUTRAL,
        Mark::Marker(MarkKind::Dot),
    );
    for (k, u) in records.iter().enumerate() {
        d = d.note(format!(
            "{}: record {} · a R_i = {} · ε = {} · w = {} ({}% of Σ w)",
            k + 1,
            u.record,
            u.radius_of_validity,
            u.error,
            u.weight,
            u.share
        ));
    }
    d = d.note(format!(
        "Interpolated irradiance Σ w E / Σ w = ({}, {}, {}), with w = 1/ε − 1/a and ε = |x − x_i| / R_i + √(1 − n · n_i).",
        irradiance[0], irradiance[1], irradiance[2]
    ));
    d
}
