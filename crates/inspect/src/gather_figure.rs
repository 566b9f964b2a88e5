//! gather-*.png, written by `explain --out`: one radiance estimate drawn, the picture of
//! Jensen's equation 7.6. The render is cropped and enlarged around the pixel, the gather
//! disc of radius r is drawn on the surface (its projection, an ellipse), and every
//! photon near the point is marked by what the estimate did with it: used, refused
//! (arriving from behind, from a surface whose normal disagrees, or of a class the
//! estimate leaves to another term) or beyond r. An inset shows the disc in the
//! surface's tangent plane, each used photon an arrow of its incoming direction whose
//! length shows its power; the caption carries the formula with its numbers.
//!
//! The photons are classified with the estimate's own test ([`admit`]) and the record of
//! the photons it used; nothing is estimated again.

use super::dump::settings_json;
use super::explain::Explained;
use super::set_manifest::{version, ExplainCommand, ExplainSet};
use super::text::{ordinal, plural, sig};
use super::values::c3;
use crate::figures::encode_set;
use crate::gather::Formula;
use crate::OrInput;
use glam::Vec3;
use photonscope_core::error::Result;
use photonscope_core::photon::{
    admit, GatherParams, MapKind, NearestHeap, NoSearchRecord, PhotonMap, Reject,
};
use photonscope_core::record::{Bound, Event, GatherRecord};
use photonscope_core::render::{linear_to_srgb8, Context};
use photonscope_figure::{
    okabe_ito, Canvas, Color, Figure, FigureDescription, Mark, MarkKind, BLACK, WHITE,
};
use rayon::prelude::*;
use std::f32::consts::PI;

/// Side of the enlarged crop of the render, in pixels.
const CROP: u32 = 512;
/// Side of the tangent-plane inset, in pixels.
const INSET: u32 = 352;
/// Photons are shown out to this multiple of r.
const SHOW: f32 = 1.5;

/// What the estimate did with one photon near the point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PhotonClass {
    /// One of the n photons summed.
    Used,
    /// Refused by the estimate's test.
    Refused(Reject),
    /// Admissible, but farther than r (not among the n nearest).
    BeyondR,
}

/// Each class's colour and mark (Okabe–Ito colours, distinct marks, so that the classes
/// stay apart for colour-blind readers and in grey print).
pub fn class_style(c: PhotonClass) -> (Color, MarkKind, &'static str) {
    match c {
        PhotonClass::Used => (okabe_ito::YELLOW, MarkKind::Dot, "used"),
        PhotonClass::BeyondR => (okabe_ito::SKY_BLUE, MarkKind::Ring, "admissible, beyond r"),
        PhotonClass::Refused(Reject::Behind) => (
            okabe_ito::VERMILLION,
            MarkKind::Cross,
            "refused: from behind",
        ),
        PhotonClass::Refused(Reject::Normal) => (
            okabe_ito::REDDISH_PURPLE,
            MarkKind::Square,
            "refused: normal disagrees",
        ),
        PhotonClass::Refused(Reject::Excluded) => (
            okabe_ito::BLUISH_GREEN,
            MarkKind::Cross,
            "direct/caustic: counted elsewhere",
        ),
    }
}

/// One photon near the gather point.
#[derive(Clone, Copy, Debug)]
struct Near {
    pos: Vec3,
    wi: Vec3,
    power: f32,
    dist: f32,
    class: PhotonClass,
}

/// A diffuse hit of the eye path with the gathers made there.
struct DiffuseHit<'e> {
    /// Number of specular bounces before it.
    depth: u32,
    /// Each gather, and whether it is the global map's estimate that final gathering
    /// replaces (`JensenGather`: what `--final-gather 0` reads; the pixel does not use it).
    gathers: Vec<(&'e GatherRecord, bool)>,
}

/// The diffuse hits of `events` that searched a non-empty map (or recorded the global
/// map's estimate beside final gathering), in path order.
fn diffuse_hits(events: &[Event]) -> Vec<DiffuseHit<'_>> {
    let mut hits: Vec<DiffuseHit> = Vec::new();
    let mut depth = 0;
    let mut open = false;
    for ev in events {
        match ev {
            Event::Hit { depth: d, .. } => {
                depth = *d;
                open = false;
            }
            Event::Gather(g) | Event::JensenGather(g) if g.map_photons > 0 => {
                let aside = matches!(ev, Event::JensenGather(_));
                if !open {
                    hits.push(DiffuseHit {
                        depth,
                        gathers: Vec::new(),
                    });
                    open = true;
                }
                if let Some(h) = hits.last_mut() {
                    h.gathers.push((g, aside));
                }
            }
            _ => {}
        }
    }
    hits
}

/// The gather pictures of sample `sample` of an explained pixel: one per map searched at
/// each diffuse hit. `scene_name` names the scene in the subtitles.
pub fn gather_figures(
    ctx: &Context,
    e: &Explained,
    sample: usize,
    scene_name: &str,
) -> Result<Vec<Figure>> {
    let events = e.samples.get(sample).map(Vec::as_slice).unwrap_or(&[]);
    let hits = diffuse_hits(events);
    let mut figures = Vec::new();
    for (k, hit) in hits.iter().enumerate() {
        for &(g, aside) in &hit.gathers {
            let file = if hits.len() == 1 {
                format!("gather-{}.png", g.map.name())
            } else {
                format!("gather-{}-{}.png", k + 1, g.map.name())
            };
            let at = Drawn {
                depth: hit.depth,
                aside,
            };
            figures.push(gather_figure(ctx, e, g, at, &file, scene_name)?);
        }
    }
    Ok(figures)
}

/// The gather pictures of an explained pixel and their manifest.json, as named files
/// (manifest last): what `explain --out` writes.
/// `figures` are the pictures of the pixel (its gathers, and final gathering's).
pub fn gather_files(
    ctx: &Context,
    e: &Explained,
    sample: usize,
    figures: Vec<Figure>,
) -> Result<Vec<(String, Vec<u8>)>> {
    if figures.is_empty() {
        return Err(photonscope_core::Error::input(format!(
            "pixel {},{} reaches no diffuse surface that searched a photon map: there is no gather to draw",
            e.x, e.y
        )));
    }
    let about = ExplainSet {
        photonscope_version: version(),
        command: ExplainCommand::Explain,
        scene: ctx.scene.path.display().to_string(),
        pixel: [e.x, e.y],
        sample,
        radiance: c3(e.radiance),
        settings: settings_json(ctx.settings),
    };
    encode_set(&figures, about)
}

/// The scene file's name, for the subtitles.
pub fn scene_name(ctx: &Context) -> String {
    ctx.scene
        .path
        .file_name()
        .map_or_else(|| "scene".to_string(), |n| n.to_string_lossy().into_owned())
}

/// The photons within SHOW·r of the point, classified.
fn neighbourhood(map: &PhotonMap, g: &GatherRecord, params: &GatherParams) -> Vec<Near> {
    let reach = (SHOW * g.r).max(1e-6);
    let mut heap = NearestHeap::new();
    map.locate(
        g.p,
        map.len(),
        reach * reach,
        |_| None,
        &mut heap,
        &mut NoSearchRecord,
    );
    let mut near: Vec<Near> = heap
        .sorted()
        .iter()
        .map(|nb| {
            let ph = map.get(nb.index);
            let class = if g.photons.iter().any(|u| u.index == nb.index) {
                PhotonClass::Used
            } else if let Some(why) = admit(ph, g.n, params.use_photons) {
                PhotonClass::Refused(why)
            } else {
                PhotonClass::BeyondR
            };
            Near {
                pos: ph.position(),
                wi: ph.wi(),
                power: ph.power().element_sum(),
                dist: nb.d2.sqrt(),
                class,
            }
        })
        .collect();
    // Used photons last, so that they are drawn on top.
    near.sort_by_key(|p| p.class == PhotonClass::Used);
    near
}

/// The tangent frame at the point: t follows the camera's right, b its up, so that the
/// inset is turned like the crop.
pub(super) fn tangent_frame(n: Vec3, right: Vec3, up: Vec3) -> (Vec3, Vec3) {
    let t = (right - n * n.dot(right))
        .try_normalize()
        .unwrap_or_else(|| n.any_orthonormal_vector());
    let mut b = n.cross(t);
    if b.dot(up) < 0.0 {
        b = -b;
    }
    (t, b)
}

/// The window of the render around the point, enlarged: (canvas, image x and y of its
/// top-left corner, zoom factor).
pub(super) struct Crop {
    /// The enlarged pixels.
    pub canvas: Canvas,
    /// Image column of its left edge.
    pub x0: f32,
    /// Image row of its top edge.
    pub y0: f32,
    /// Canvas pixels per image pixel.
    pub zoom: f32,
}

/// Renders the pixels around (`cx`, `cy`), `half` on each side, with the renderer's own
/// `render_pixel` (or read from the run's frame: `backdrop`), and enlarges them to CROP pixels (nearest neighbour).
pub(super) fn crop(
    ctx: &Context,
    backdrop: super::backdrop::Backdrop,
    cx: i64,
    cy: i64,
    half: i64,
) -> Result<Crop> {
    let r = &ctx.settings.render;
    let side = 2 * half;
    let zoom = (CROP as i64 / side).max(1);
    let pixels: Vec<[u8; 3]> = (0..side * side)
        .into_par_iter()
        .map(|i| {
            let (x, y) = (cx - half + i % side, cy - half + i / side);
            if x < 0 || y < 0 || x >= r.width as i64 || y >= r.height as i64 {
                return [0, 0, 0];
            }
            let l = backdrop.radiance(ctx, x as u32, y as u32);
            // Dimmed, so that the marks read over it.
            (l * r.exposure * 0.6).to_array().map(linear_to_srgb8)
        })
        .collect();
    let size = (side * zoom) as u32;
    let mut rgb = vec![0u8; (size * size * 3) as usize];
    for (j, px) in rgb.chunks_exact_mut(3).enumerate() {
        let (x, y) = (j as i64 % size as i64 / zoom, j as i64 / size as i64 / zoom);
        px.copy_from_slice(&pixels[(y * side + x) as usize]);
    }
    let mut canvas = Canvas::new(size, size, BLACK)
        .ok_or_else(|| photonscope_core::Error::input("the gather picture has no size"))?;
    canvas.put_rgb8(&rgb, 1.0);
    Ok(Crop {
        canvas,
        x0: (cx - half) as f32,
        y0: (cy - half) as f32,
        zoom: zoom as f32,
    })
}

/// The crop with the disc and the photons drawn over it.
fn render_panel(
    ctx: &Context,
    e: &Explained,
    (g, depth): (&GatherRecord, u32),
    near: &[Near],
    t: Vec3,
    b: Vec3,
) -> Result<Canvas> {
    let cam = &ctx.scene.camera;
    let (w, h) = (ctx.settings.render.width, ctx.settings.render.height);
    let project = |p: Vec3| cam.project(p, w, h).map(|(x, y, _)| (x, y));
    // The crop is centred on the point's projection (on the pixel itself when the point
    // is behind the eye), large enough for the disc.
    let (px, py) = project(g.p).unwrap_or((e.x as f32 + 0.5, e.y as f32 + 0.5));
    let ring = photonscope_figure::disc_outline(g.p, (t, b), g.r, 72);
    let disc_px = ring
        .iter()
        .filter_map(|&q| project(q))
        .map(|(x, y)| ((x - px).powi(2) + (y - py).powi(2)).sqrt())
        .fold(0.0f32, f32::max);
    let half = ((disc_px * SHOW * 1.2).ceil() as i64).clamp(8, 64);
    let mut c = crop(
        ctx,
        super::backdrop::Backdrop::Rendered,
        px.floor() as i64,
        py.floor() as i64,
        half,
    )?;
    let to = |q: Vec3| project(q).map(|(x, y)| ((x - c.x0) * c.zoom, (y - c.y0) * c.zoom));
    let outline: Vec<(f32, f32)> = ring.iter().filter_map(|&q| to(q)).collect();
    c.canvas.polyline(&outline, true, 2.0, WHITE);
    for p in near {
        if let Some((x, y)) = to(p.pos) {
            let (colour, kind, _) = class_style(p.class);
            c.canvas
                .mark(kind, x.round() as i32, y.round() as i32, 3, colour);
        }
    }
    if depth > 0 {
        // The pixel sees the point through specular surfaces, elsewhere in the image.
        return Ok(c.canvas);
    }
    // The pixel explained: its square on the enlarged render.
    let (ex, ey) = ((e.x as f32 - c.x0) * c.zoom, (e.y as f32 - c.y0) * c.zoom);
    let z = c.zoom;
    c.canvas.polyline(
        &[(ex, ey), (ex + z, ey), (ex + z, ey + z), (ex, ey + z)],
        true,
        1.5,
        okabe_ito::ORANGE,
    );
    Ok(c.canvas)
}

/// The tangent-plane inset: the disc from above, photons at their place in the plane,
/// the used ones as arrows of their incoming direction with length ∝ power.
fn tangent_panel(g: &GatherRecord, near: &[Near], t: Vec3, b: Vec3) -> Result<Canvas> {
    let mut c = Canvas::new(INSET, INSET, Color::rgb(20, 20, 26))
        .ok_or_else(|| photonscope_core::Error::input("the inset has no size"))?;
    let s = INSET as f32 / (2.0 * SHOW * g.r.max(1e-6)) * 0.95;
    let mid = INSET as f32 / 2.0;
    let at = |q: Vec3| {
        let d = q - g.p;
        (mid + d.dot(t) * s, mid - d.dot(b) * s)
    };
    let circle: Vec<(f32, f32)> = (0..72)
        .map(|i| {
            let a = i as f32 / 72.0 * 2.0 * PI;
            (mid + g.r * s * a.cos(), mid + g.r * s * a.sin())
        })
        .collect();
    c.polyline(&circle, true, 2.0, WHITE);
    let max_power = near
        .iter()
        .filter(|p| p.class == PhotonClass::Used)
        .map(|p| p.power)
        .fold(0.0f32, f32::max)
        .max(f32::MIN_POSITIVE);
    let arrow_max = 0.3 * g.r * s;
    for p in near {
        let (x, y) = at(p.pos);
        let (colour, kind, _) = class_style(p.class);
        if p.class != PhotonClass::Used {
            c.mark(kind, x.round() as i32, y.round() as i32, 3, colour);
            continue;
        }
        // The incoming direction seen from above: the photon came from the side wi
        // points to, so the arrow runs from there to where it landed.
        let (u, v) = (p.wi.dot(t), p.wi.dot(b));
        let len = (u * u + v * v).sqrt();
        if len < 0.05 {
            c.mark(MarkKind::Dot, x.round() as i32, y.round() as i32, 2, colour);
            continue;
        }
        let l = arrow_max * p.power / max_power;
        let (dx, dy) = (u / len, -v / len);
        let tail = (x + dx * l, y + dy * l);
        let head = 0.35 * l.max(6.0);
        let (hx, hy) = (dx * head, dy * head);
        c.polyline(&[tail, (x, y)], false, 1.5, colour);
        c.polyline(
            &[
                (x + hx * 0.87 - hy * 0.5, y + hy * 0.87 + hx * 0.5),
                (x, y),
                (x + hx * 0.87 + hy * 0.5, y + hy * 0.87 - hx * 0.5),
            ],
            false,
            1.5,
            colour,
        );
    }
    c.text("tangent plane, seen from above", 8.0, 6.0, 15.0, WHITE);
    let lh = photonscope_figure::font::line_height(c.type_px(15.0));
    c.text(
        &format!("disc r = {}", sig(g.r as f64)),
        8.0,
        INSET as f32 - lh.max(18.0) - 6.0,
        15.0,
        WHITE,
    );
    Ok(c)
}

/// Where a drawn gather stands in the eye path.
#[derive(Clone, Copy)]
struct Drawn {
    /// Specular bounces before its hit.
    depth: u32,
    /// Whether it is the global map's estimate beside final gathering, which the pixel
    /// does not use.
    aside: bool,
}

/// One gather's figure.
fn gather_figure(
    ctx: &Context,
    e: &Explained,
    g: &GatherRecord,
    at: Drawn,
    file: &str,
    scene_name: &str,
) -> Result<Figure> {
    let depth = at.depth;
    let (stage, params) = match g.map {
        MapKind::Global => (&ctx.maps.global, &ctx.global),
        MapKind::Caustic => (&ctx.maps.caustic, &ctx.caustic),
    };
    let near = neighbourhood(&stage.map, g, params);
    let cam = &ctx.scene.camera;
    let (t, b) = tangent_frame(g.n, cam.right, cam.up);
    let left = render_panel(ctx, e, (g, depth), &near, t, b)?;
    let inset = tangent_panel(g, &near, t, b)?;
    let gap = 16;
    // The arithmetic under the inset: lines 22 px apart for 16-px text, further apart
    // as the style enlarges it; the plot is as high as the lines need.
    let lines = arithmetic(g);
    let style = photonscope_figure::style::current();
    let step = style.space(22.0, 16.0);
    let below = (12.0 + step * lines.len() as f32).ceil() as u32;
    let mut plot = Canvas::new(
        left.width() + gap + inset.width(),
        left.height().max(inset.height() + below),
        BLACK,
    )
    .ok_or_else(|| photonscope_core::Error::input("the gather picture has no size"))?;
    plot.blit(&left, 0, 0);
    let x = (left.width() + gap) as f32;
    plot.blit(&inset, x as i32, 0);
    for (i, line) in lines.iter().enumerate() {
        plot.text(
            line,
            x + 8.0,
            inset.height() as f32 + 12.0 + step * i as f32,
            16.0,
            WHITE,
        );
    }
    Figure::new(describe(e, g, at, file, scene_name, &near), &plot).or_input()
}

/// The figure's words: title, subtitle, legend with counts, the formula with its numbers.
fn describe(
    e: &Explained,
    g: &GatherRecord,
    at: Drawn,
    file: &str,
    scene_name: &str,
    near: &[Near],
) -> FigureDescription {
    let depth = at.depth;
    let map = g.map.name();
    let what = if at.aside {
        "the global map read directly, what --final-gather 0 reads".to_string()
    } else {
        format!("{map} map")
    };
    let via = if depth == 0 {
        String::new()
    } else {
        format!(", reached after {}", plural(depth, "specular bounce"))
    };
    let stop = match g.bound {
        Bound::Count => format!(
            "r = {}: the {} photon",
            sig(g.r as f64),
            ordinal(g.found as u64)
        ),
        Bound::Radius => format!(
            "r = maximum radius {}: only {} within it",
            sig(g.r as f64),
            plural(g.found as u64, "photon")
        ),
    };
    let mut d = FigureDescription::new(
        file,
        "gather",
        format!("One gather: {what}, pixel ({}, {}){via}", e.x, e.y),
        format!(
            "{scene_name} · {map} map of {} · n = {} nearest within {} · {stop}",
            plural(g.map_photons as u64, "photon"),
            g.n_wanted,
            sig(g.max_radius as f64)
        ),
    )
    .map(map)
    .entry("gather disc, radius r", WHITE, Mark::Line);
    if depth == 0 {
        d = d.entry("the pixel explained", okabe_ito::ORANGE, Mark::Line);
    }
    let classes = [
        PhotonClass::Used,
        PhotonClass::Refused(Reject::Behind),
        PhotonClass::Refused(Reject::Normal),
        PhotonClass::Refused(Reject::Excluded),
        PhotonClass::BeyondR,
    ];
    for class in classes {
        let within = near
            .iter()
            .filter(|p| p.class == class && p.dist <= g.r)
            .count();
        let all = near.iter().filter(|p| p.class == class).count();
        let (colour, kind, label) = class_style(class);
        if all == 0 && class != PhotonClass::Used {
            continue;
        }
        let counts = match class {
            PhotonClass::BeyondR | PhotonClass::Used => format!("{all}"),
            _ => format!("{within} within r, {all} shown"),
        };
        d = d.entry(format!("{label} ({counts})"), colour, Mark::Marker(kind));
    }
    if at.aside {
        d = d.note("This pixel's indirect light comes from final gathering (final-gather.png); this is the global map's own estimate at the same point, which the pixel does not use. explain's text and JSON give both values, their ratio and the share of this disc that lies on the surface.");
    }
    if depth > 0 {
        d = d.note("The pixel sees this point through mirrors or glass; the crop shows the point where it lies, as the camera would see it straight on.");
    }
    d.note(formula(g))
        .note(format!(
            "Left: the render around the pixel, enlarged, with the photons out to {SHOW} r. Right: the disc from above; each used photon is an arrow of its incoming direction, length ∝ its power (a dot: it arrived along the normal)."
        ))
}

/// The estimate's arithmetic, one step a line, for the space under the inset.
fn arithmetic(g: &GatherRecord) -> Vec<String> {
    Formula::of(g).lines
}

/// Jensen's equation 7.6 with this estimate's numbers, every factor included: the
/// gather model's formula.
pub fn formula(g: &GatherRecord) -> String {
    Formula::of(g).text
}
