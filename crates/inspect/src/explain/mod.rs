//! `explain`: how one pixel's radiance was computed, step by step, with the real
//! numbers. It calls the renderer's own `render_pixel` with an [`EventLog`] attached,
//! turns the log into the [`ExplainAnswer`] model once (`steps`), and every view
//! renders that model: the text ([`text`]), the JSON (the model serialised), the page.

pub mod jensen;
pub mod model;
mod outcomes;
mod photon_origins;
pub mod ray_origins;
mod records;
mod steps;
pub mod text;

pub use model::{EventView, ExplainAnswer};

use super::dump::settings_json;
use super::text::{plural, sig, Names};
use super::values::{c3, t3};
use photonscope_core::material::Rgb;
use photonscope_core::method::{self, PixelStory};
use photonscope_core::photon::{Bound, MapKind};
use photonscope_core::record::{Event, EventLog, Recorder};
use photonscope_core::render::cache::replay_record;
use photonscope_core::render::render_pixel;
use photonscope_core::render::{linear_to_srgb8, Context, PixelAnomalies, Scratch};

/// What `explain` recorded about one pixel, before it is put into words.
pub struct Explained {
    /// Pixel column.
    pub x: u32,
    /// Pixel row.
    pub y: u32,
    /// Each sample's events, in order.
    pub samples: Vec<Vec<Event>>,
    /// Each sample's radiance.
    pub sample_radiance: Vec<Rgb>,
    /// The pixel's radiance: exactly what `render` writes to a float image.
    pub radiance: Rgb,
    /// The 8-bit sRGB value written to a PNG.
    pub srgb8: [u8; 3],
    /// Exposure applied before encoding.
    pub exposure: f32,
    /// For each irradiance-cache record made at a diffuse point of this pixel's eye
    /// path (during the placement passes, before the eye pass), the events of making it
    /// again: its gather rays, then the record.
    pub records_made: Vec<Vec<Event>>,
    /// For the record with the largest weight in each cache lookup of the kept samples
    /// (made elsewhere), its index, the pixel (column, row) that found its point, and
    /// the events of making it again.
    pub records_used: Vec<(u32, [u32; 2], Vec<Event>)>,
    /// The gather rays the settings ask for per record or per gather (`final_gather`).
    pub rays_asked: u32,
    /// The cache's error bound a (0 without a cache).
    pub cache_error: f32,
    /// What the method adds to the story beyond the eye path (SPPM: the pixel over
    /// its iterations, whose last radiance is the pixel's).
    pub story: PixelStory,
}

/// Renders pixel (`x`, `y`) with a recorder attached, as the method renders it.
pub fn explain_pixel(ctx: &Context, x: u32, y: u32) -> Explained {
    explain_pixel_keeping(ctx, x, y, None)
}

/// [`explain_pixel`] keeping the events of sample `keep` only (all with `None`): the
/// other samples are still rendered (their radiance goes into the pixel and into
/// `sample_radiance`) but their events are dropped as they are made, so memory does
/// not grow with the number of samples beyond the one explained.
pub fn explain_pixel_keeping(ctx: &Context, x: u32, y: u32, keep: Option<usize>) -> Explained {
    let mut log = SampleLog {
        keep,
        samples: Vec::new(),
        sample_radiance: Vec::new(),
    };
    let mut scratch = Scratch::default();
    let mut anomalies = PixelAnomalies::default();
    let eye = render_pixel(ctx, x, y, &mut scratch, &mut anomalies, &mut log);
    let SampleLog {
        samples,
        sample_radiance,
        ..
    } = log;
    let story = method::pixel_story(ctx, x, y);
    let radiance = story.radiance().unwrap_or(eye);
    let exposure = ctx.settings.render.exposure;
    let srgb8 = (radiance * exposure).to_array().map(linear_to_srgb8);
    let width = ctx.settings.render.width;
    let pixel = y * width + x;
    let mut records_made = Vec::new();
    let mut records_used = Vec::new();
    if let Some(cache) = &ctx.cache {
        for (i, r) in cache.records.iter().enumerate() {
            if r.pixel == pixel {
                let mut log = EventLog::default();
                replay_record(ctx, cache, i as u32, &mut log);
                records_made.push(log.events);
            }
        }
        for i in heaviest_records(samples.iter().flatten()) {
            let r = &cache.records[i as usize];
            if r.pixel != pixel {
                let mut log = EventLog::default();
                replay_record(ctx, cache, i, &mut log);
                records_used.push((i, [r.pixel % width, r.pixel / width], log.events));
            }
        }
    }
    Explained {
        x,
        y,
        samples,
        sample_radiance,
        radiance,
        srgb8,
        exposure,
        records_made,
        records_used,
        rays_asked: ctx.settings.photons.final_gather,
        cache_error: ctx.cache.as_ref().map_or(0.0, |c| c.error),
        story,
    }
}

/// The record with the largest weight in each cache lookup among `events` (ties to the
/// lower index), each once, in the order first met.
fn heaviest_records<'a>(events: impl IntoIterator<Item = &'a Event>) -> Vec<u32> {
    let mut out: Vec<u32> = Vec::new();
    for e in events {
        if let Event::CacheLookup { used, .. } = e {
            let top = used
                .iter()
                .max_by(|a, b| a.weight.total_cmp(&b.weight).then(b.record.cmp(&a.record)));
            if let Some(t) = top {
                if !out.contains(&t.record) {
                    out.push(t.record);
                }
            }
        }
    }
    out
}

/// Keeps each sample's events (or only those of sample `keep`) and every sample's
/// radiance, as the events arrive.
struct SampleLog {
    keep: Option<usize>,
    samples: Vec<Vec<Event>>,
    sample_radiance: Vec<Rgb>,
}

impl Recorder for SampleLog {
    const ENABLED: bool = true;
    const DETAIL: bool = true;
    fn record(&mut self, e: Event) {
        if matches!(e, Event::CameraRay { .. }) {
            self.samples.push(Vec::new());
        }
        if let Event::Sample { radiance, .. } = e {
            self.sample_radiance.push(radiance);
        }
        let at = self.samples.len().wrapping_sub(1);
        if self.keep.is_none_or(|k| k == at) {
            if let Some(s) = self.samples.last_mut() {
                s.push(e);
            }
        }
    }
}

/// The model of the explanation of `e`'s sample `sample`.
pub fn answer(ctx: &Context, e: &Explained, sample: usize, names: &Names) -> ExplainAnswer {
    let events = e.samples.get(sample).map(Vec::as_slice).unwrap_or(&[]);
    let mut steps = steps::steps(events, names, e.cache_error);
    for s in &mut steps {
        if let EventView::Gather(g) = &mut s.data {
            photon_origins::attach(g, names, ctx.settings.photons.seed);
        }
    }
    let here = [e.x, e.y];
    let made = records::Shown::MadeHere;
    let records = e
        .records_made
        .iter()
        .filter_map(|evs| records::record_made(evs, e.cache_error, here, e.rays_asked, made, names))
        .collect();
    // Only the records of the sample shown.
    let shown = heaviest_records(events);
    let used = e
        .records_used
        .iter()
        .filter(|(i, _, _)| shown.contains(i))
        .filter_map(|(_, px, evs)| {
            let used = records::Shown::Used;
            records::record_made(evs, e.cache_error, *px, e.rays_asked, used, names)
        })
        .collect();
    let sppm = match &e.story {
        PixelStory::Sppm(steps) => Some(super::sppm::SppmPixelView::of(steps)),
        PixelStory::EyePath => None,
    };
    let samples = e.sample_radiance.len();
    let photon_map = ctx
        .maps
        .origin
        .as_ref()
        .map(|o| crate::origin::OtherMap::of(o, ctx.scene, ctx.settings));
    let mut a = ExplainAnswer {
        schema_version: super::SCHEMA_VERSION,
        scene: ctx.scene.path.display().to_string(),
        method: ctx.settings.render.method.name().to_string(),
        pixel: [e.x, e.y],
        sample,
        samples,
        sample_radiance: e.sample_radiance.iter().map(|r| c3(*r)).collect(),
        radiance: e.radiance.to_array().map(|c| c as f64),
        srgb8: e.srgb8,
        exposure: super::values::Num::new(e.exposure),
        settings: settings_json(ctx.settings),
        header: header(ctx, [e.x, e.y], samples, photon_map.as_ref()),
        photon_table_note: names.trace_note(),
        events: steps,
        jensen_gathers: jensen::jensen_gathers(ctx, events, names),
        cache_records_made: records,
        cache_records_used: used,
        sppm,
        photon_map,
        summary: Vec::new(),
    };
    a.summary = summary(&a, e);
    a
}

/// The text's first lines: the command, the method, the image's size and its samples
/// per pixel (an edge pixel takes more than --spp: then how many its value is the mean
/// of), and what another program's map replaces.
fn header(
    ctx: &Context,
    [x, y]: [u32; 2],
    samples: usize,
    other: Option<&crate::origin::OtherMap>,
) -> Vec<String> {
    let r = &ctx.settings.render;
    let edge = if samples as u64 != r.spp as u64 {
        format!(" (this edge pixel: {samples} sub-samples)")
    } else {
        String::new()
    };
    let mut lines = vec![format!(
        "photonscope explain {} --pixel {x},{y}: method {}, {}x{} pixels, {} per pixel{edge}",
        ctx.scene.path.display(),
        r.method.name(),
        r.width,
        r.height,
        plural(r.spp, "sample")
    )];
    lines.extend(other.map(|m| m.replaces.clone()));
    lines
}

/// The closing sentences: the pixel's radiance, its 8-bit value, and a note when most
/// gathers of the sample stopped at the maximum radius.
fn summary(a: &ExplainAnswer, e: &Explained) -> Vec<String> {
    let mut out = Vec::new();
    let l = c3(e.radiance);
    out.push(match (&a.sppm, a.samples) {
        (Some(s), _) => format!(
            "pixel radiance = L after {} = {}",
            plural(s.iterations.len() as u64, "iteration"),
            t3(&l)
        ),
        (None, n) if n > 1 => format!("pixel radiance = mean of {n} samples = {}", t3(&l)),
        _ => format!("pixel radiance = {}", t3(&l)),
    });
    out.push(format!(
        "8-bit sRGB after exposure {}: ({}, {}, {})",
        a.exposure, a.srgb8[0], a.srgb8[1], a.srgb8[2]
    ));
    for map in [MapKind::Global, MapKind::Caustic] {
        let gathers: Vec<_> = a
            .events
            .iter()
            .filter_map(|s| match &s.data {
                EventView::Gather(g) if g.kind == map && g.map_photons > 0 => Some(g),
                _ => None,
            })
            .collect();
        let at_max = gathers.iter().filter(|g| g.bound == Bound::Radius).count();
        if 2 * at_max > gathers.len() {
            // Every photon of the map lay within the maximum radius: the map itself
            // holds fewer admissible photons than n, and a larger radius cannot help.
            let whole_map = gathers.iter().all(|g| {
                let r = &g.rejected;
                g.found + (r.behind + r.normal + r.excluded) as usize >= g.map_photons
            });
            let r = gathers[0].max_radius.to_string();
            out.push(max_radius_note(map, at_max, gathers.len(), &r, whole_map));
        }
    }
    out
}

/// Most gathers stopped at the maximum radius: say why and what helps.
fn max_radius_note(map: MapKind, at_max: usize, of: usize, r: &str, whole_map: bool) -> String {
    let (radius, photons) = match map {
        MapKind::Global => ("--radius", "--photons"),
        MapKind::Caustic => ("--caustic-radius", "--caustic-photons"),
    };
    let what = plural(of as u64, &format!("{}-map gather", map.name()));
    if whole_map {
        format!("note: {at_max} of this sample's {what} found fewer than n photons in the whole map: the map holds fewer admissible photons than n asks for; raise {photons}")
    } else {
        format!("note: {at_max} of this sample's {what} stopped at the maximum radius {r} with fewer than n photons: such an estimate rests on few photons and is noisy; raise {radius} or {photons}")
    }
}

/// A fraction as a percentage with four significant digits.
fn percent(x: f32) -> String {
    format!("{}%", sig(100.0 * x as f64))
}
