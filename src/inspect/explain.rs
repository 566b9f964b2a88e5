//! `explain`: how one pixel's radiance was computed, step by step, with the real
//! numbers. It calls the renderer's own `render_pixel` with an [`EventLog`] attached
//! and prints what the log holds; nothing is computed twice.

use super::json::{num, obj, rgb, vec3, with_glossy, with_shading_normal};
use super::text::{c3, count_of, ordinal, plural, shading_normal_text, sig, v3, Names};
use crate::material::Rgb;
use crate::photon::{Bound, MapKind};
use crate::record::{CacheWeight, Event, EventLog, GatherRecord};
use crate::render::cache::{replay_record, MAX_ROUNDS, PILOT, ROUND_TARGET};
use crate::render::{linear_to_srgb8, render_pixel, Context, PixelAnomalies, Scratch};
use glam::Vec3;
use serde_json::Value;
use std::f32::consts::PI;
use std::fmt::Write;

/// What `explain` learned about one pixel.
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
    /// The cache's error bound a (0 without a cache).
    pub cache_error: f32,
}

/// Renders pixel (`x`, `y`) with a recorder attached.
pub fn explain_pixel(ctx: &Context, x: u32, y: u32) -> Explained {
    let mut log = EventLog::default();
    let mut scratch = Scratch::default();
    let mut anomalies = PixelAnomalies::default();
    let radiance = render_pixel(ctx, x, y, &mut scratch, &mut anomalies, &mut log);
    let mut samples: Vec<Vec<Event>> = Vec::new();
    let mut sample_radiance = Vec::new();
    for e in log.events {
        if matches!(e, Event::CameraRay { .. }) {
            samples.push(Vec::new());
        }
        if let Event::Sample { radiance, .. } = e {
            sample_radiance.push(radiance);
        }
        if let Some(s) = samples.last_mut() {
            s.push(e);
        }
    }
    let exposure = ctx.settings.render.exposure;
    let srgb8 = (radiance * exposure).to_array().map(linear_to_srgb8);
    let pixel = y * ctx.settings.render.width + x;
    let mut records_made = Vec::new();
    if let Some(cache) = &ctx.cache {
        for (i, r) in cache.records.iter().enumerate() {
            if r.pixel == pixel {
                let mut log = EventLog::default();
                replay_record(ctx, cache, i as u32, &mut log);
                records_made.push(log.events);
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
        cache_error: ctx.cache.as_ref().map_or(0.0, |c| c.error),
    }
}

/// A fraction as a percentage with three significant digits.
fn percent(x: f32) -> String {
    format!("{}%", sig(100.0 * x as f64))
}

/// The cache's records made for this pixel, as text.
fn records_made_text(out: &mut String, e: &Explained, rows: usize) {
    for events in &e.records_made {
        let Some(Event::CacheRecordMade {
            record,
            pass,
            p,
            n,
            strata,
            rounds,
            pilot_rel_sd,
            irradiance,
            harmonic_distance,
            r,
        }) = events.last()
        else {
            continue;
        };
        let _ = writeln!(
            out,
            "irradiance-cache record {record} was made at this pixel's diffuse point {} (normal {}) in placement pass {pass}:",
            v3(*p),
            v3(*n)
        );
        let rays: Vec<_> = events
            .iter()
            .filter_map(|x| match x {
                Event::FinalGatherRay {
                    index,
                    dir,
                    end,
                    radiance,
                    ..
                } => Some((index, dir, end, radiance)),
                _ => None,
            })
            .collect();
        let reached = rays.iter().filter(|r| r.2.is_some()).count();
        let _ = writeln!(
            out,
            "  a pilot of {} rays (which only decides, and is not part of E): one ray's radiance varies by {} of its mean, so the gather takes {rounds} round{} (the fewest for {} / √(rounds · {}) ≤ {:.0}%, at most {})",
            PILOT.rays(),
            percent(*pilot_rel_sd),
            if *rounds == 1 { "" } else { "s" },
            percent(*pilot_rel_sd),
            strata.0 * strata.1,
            100.0 * ROUND_TARGET,
            MAX_ROUNDS
        );
        let _ = writeln!(
            out,
            "  {} gather rays ({} θ rings × {} φ sectors, {} cosine-distributed ray{} per cell), {reached} reached a diffuse surface",
            rays.len(),
            strata.0,
            strata.1,
            rounds,
            if *rounds == 1 { "" } else { "s" }
        );
        for (index, dir, end, radiance) in rays.iter().take(rows) {
            let _ = writeln!(
                out,
                "    ray {index}: direction {}, {}, brings back {}",
                v3(**dir),
                end.map_or("reaches no diffuse surface".to_string(), |p| format!(
                    "ends at {}",
                    v3(p)
                )),
                c3(**radiance)
            );
        }
        if rays.len() > rows {
            let _ = writeln!(
                out,
                "    … {} more rays (--rows N shows more)",
                rays.len() - rows
            );
        }
        let _ = writeln!(
            out,
            "  irradiance E = (π / {}) Σ L = {}; harmonic mean distance {}; R_i = {} after the spacing limits, so the record reaches a R_i = {} on a flat surface (a = {})",
            rays.len(),
            c3(*irradiance),
            sig(*harmonic_distance as f64),
            sig(*r as f64),
            sig((*r * e.cache_error) as f64),
            sig(e.cache_error as f64)
        );
    }
}

/// A cache lookup as text.
fn cache_lookup_text(
    out: &mut String,
    pad: &str,
    used: &[CacheWeight],
    irradiance: Rgb,
    rows: usize,
) {
    if used.is_empty() {
        let _ = writeln!(
            out,
            "{pad}  irradiance cache: no record reaches this point, so it is gathered here, uncached:"
        );
        return;
    }
    let wsum: f32 = used.iter().map(|u| u.weight).sum();
    let _ = writeln!(
        out,
        "{pad}  irradiance cache: {} reach{} this point (Ward's error ε < a); weights w = 1/ε − 1/a:",
        if used.len() == 1 { "1 record".to_string() } else { format!("{} records", used.len()) },
        if used.len() == 1 { "es" } else { "" }
    );
    let mut sorted: Vec<&CacheWeight> = used.iter().collect();
    sorted.sort_by(|a, b| b.weight.total_cmp(&a.weight).then(a.record.cmp(&b.record)));
    for u in sorted.iter().take(rows) {
        let _ = writeln!(
            out,
            "{pad}    record {} at {} (R_i {}): ε = {}, w = {} ({}% of the weight), E_i carried here by its gradients = {}",
            u.record,
            v3(u.p),
            sig(u.r as f64),
            sig(u.error as f64),
            sig(u.weight as f64),
            sig((100.0 * u.weight / wsum) as f64),
            c3(u.irradiance)
        );
    }
    if sorted.len() > rows {
        let _ = writeln!(out, "{pad}    … {} more records", sorted.len() - rows);
    }
    let _ = writeln!(
        out,
        "{pad}    interpolated irradiance Σ w E / Σ w = {}; indirect = ρ/π × E",
        c3(irradiance)
    );
}

/// The indentation of the lines of an eye-path vertex at `depth` specular bounces: each
/// specular branch indents its subtree, so the two branches of a glass surface line up.
fn indent(depth: u32) -> String {
    format!("  {}", "    ".repeat(depth as usize))
}

/// What the text of one explanation is made with.
pub struct ExplainText<'a> {
    /// Rows of each gathered-photon table.
    pub rows: usize,
    /// The first line (the command and the render settings).
    pub header: &'a str,
}

/// The gather step as text: search, rejections, table, formula.
pub fn gather_text(out: &mut String, g: &GatherRecord, names: &Names, pad: &str, rows: usize) {
    gather_search_text(out, g, pad);
    if g.found == 0 {
        let _ = writeln!(out, "{pad}  no photons: the estimate is 0");
        return;
    }
    gather_table_text(out, g, names, pad, rows);
    gather_formula_text(out, g, pad);
}

/// The search: what was asked, where it stopped, what was not used.
fn gather_search_text(out: &mut String, g: &GatherRecord, pad: &str) {
    let what = match g.map {
        MapKind::Global => "global map",
        MapKind::Caustic => "caustic map",
    };
    let _ = writeln!(
        out,
        "{pad}{what}: looking for the n = {} nearest photons within the maximum radius {}",
        g.n_wanted,
        sig(g.max_radius as f64)
    );
    let stop = match g.bound {
        Bound::Count => format!(
            "n reached: r is the distance to the {} photon",
            ordinal(g.found as u64)
        ),
        Bound::Radius => format!(
            "only {} within the maximum radius: r is the maximum radius",
            plural(g.found as u64, "photon")
        ),
    };
    let _ = writeln!(
        out,
        "{pad}  found {}, r = {} ({stop})",
        plural(g.found as u64, "photon"),
        sig(g.r as f64)
    );
    let _ = writeln!(
        out,
        "{pad}  refused within r: {} arriving from behind the surface, {} whose surface normal disagrees, {} of the classes counted elsewhere (direct/caustic)",
        g.rejected_behind, g.rejected_normal, g.rejected_excluded
    );
    if g.bound == Bound::Count {
        let _ = writeln!(
            out,
            "{pad}  beyond r: {} between r and the maximum radius; the search held {} of them for a while and pushed {} out for nearer photons",
            count_of(g.beyond_r, "admissible photon lies", "admissible photons lie"),
            g.evicted,
            if g.evicted == 1 { "it" } else { "them" }
        );
    }
}

/// The table of the photons used, largest contribution first, with the trace command
/// that follows each one.
fn gather_table_text(out: &mut String, g: &GatherRecord, names: &Names, pad: &str, rows: usize) {
    let total = g.estimate.element_sum().max(f32::MIN_POSITIVE);
    let _ = writeln!(
        out,
        "{pad}  (each photon's trace command: `{}` followed by its trace flags)",
        names.trace
    );
    let _ = writeln!(
        out,
        "{pad}  {:>4} {:>8} {:>9} {:>9}  {:<26} {:<26} {:<26} {:>6}  {:<28} {:>6}  trace flags",
        "rank",
        "photon",
        "emission",
        "distance",
        "incoming direction wi",
        "power",
        "f_r",
        "weight",
        "contribution",
        "share"
    );
    for (i, p) in g.photons.iter().take(rows).enumerate() {
        let (stored, emission) = names.photon(g.map, p.index);
        let _ = writeln!(
            out,
            "{pad}  {:>4} {:>8} {:>9} {:>9}  {:<26} {:<26} {:<26} {:>6}  {:<28} {:>5.1}%  {}",
            i + 1,
            stored,
            emission,
            sig(p.dist as f64),
            v3(p.wi),
            c3(p.power),
            c3(p.brdf),
            sig(p.weight as f64),
            c3(p.contribution),
            p.contribution.element_sum() / total * 100.0,
            names.trace_flags(g.map, emission)
        );
    }
    if g.photons.len() > rows {
        let _ = writeln!(
            out,
            "{pad}  ... {} (--rows to show them)",
            count_of(
                (g.photons.len() - rows) as u64,
                "more photon",
                "more photons"
            )
        );
    }
}

/// The estimate's arithmetic, every factor in every step (Jensen, equation 7.6).
fn gather_formula_text(out: &mut String, g: &GatherRecord, pad: &str) {
    let mut symbols = String::new();
    let mut values = String::new();
    if g.estimator_factor != 1.0 {
        symbols.push_str(" × (n−1)/n");
        let _ = write!(values, " × {}", sig(g.estimator_factor as f64));
    }
    if g.filter_norm != 1.0 {
        symbols.push_str(" × filter normalisation");
        let _ = write!(values, " × {}", sig(g.filter_norm as f64));
    }
    let _ = writeln!(
        out,
        "{pad}  L = Σ f_r·Φ_p·w / (π r²){symbols} = {} / (π × {}²){values} = {} / {}{values} = {}",
        c3(g.sum),
        sig(g.r as f64),
        c3(g.sum),
        sig((PI * g.r * g.r) as f64),
        c3(g.estimate)
    );
}

/// The explanation as text for a person.
pub fn to_text(e: &Explained, sample: usize, names: &Names, t: &ExplainText) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "{}", t.header);
    let events = e.samples.get(sample).map(Vec::as_slice).unwrap_or(&[]);
    // The depth of the last hit: the events of a diffuse hit follow it directly.
    let mut depth = 0u32;
    for ev in events {
        if let Event::Hit { depth: d, .. } = ev {
            depth = *d;
        }
        event_text(&mut out, ev, events, depth, names, t.rows);
    }
    if !e.records_made.is_empty() {
        let _ = writeln!(out);
        records_made_text(&mut out, e, t.rows);
    }
    summary_text(&mut out, e, events);
    out
}

/// One event's lines; `depth` is that of the hit the event belongs to.
fn event_text(
    out: &mut String,
    ev: &Event,
    events: &[Event],
    depth: u32,
    names: &Names,
    rows: usize,
) {
    let pad = indent(depth);
    match ev {
        Event::CameraRay { x, y, sample, ray } => {
            let _ = writeln!(out, "\nsample {sample} of pixel ({x}, {y})");
            let _ = writeln!(
                out,
                "  camera ray: origin {}, direction {}",
                v3(ray.o),
                v3(ray.d)
            );
        }
        Event::Hit {
            depth: d,
            object,
            p,
            n,
            ns,
            t,
            ..
        } => {
            let _ = writeln!(
                out,
                "{pad}hit {d}: {} at {}, normal {}{}, distance {}",
                names.object(*object),
                v3(*p),
                v3(*n),
                shading_normal_text(*ns),
                sig(*t as f64)
            );
        }
        Event::Miss { depth: d } => {
            let _ = writeln!(
                out,
                "{}the ray leaves the scene (depth {d}): radiance 0",
                indent(*d)
            );
        }
        Event::Emitted { light, radiance } => {
            let _ = writeln!(
                out,
                "{pad}  this is light {light}'s surface: it emits {}",
                c3(*radiance)
            );
        }
        Event::Specular {
            depth: d,
            kind,
            fresnel,
            weight,
            ray,
            glossy,
        } => {
            let _ = writeln!(
                out,
                "{}  {} branch of hit {d}: Fresnel F = {}, weight {}, new direction {}",
                indent(*d),
                kind.name(),
                sig(*fresnel as f64),
                c3(*weight),
                v3(ray.d)
            );
            if let Some(g) = glossy {
                let _ = writeln!(out, "{}    {}", indent(*d), g.describe());
            }
        }
        Event::DepthLimit { depth: d } => {
            let _ = writeln!(
                out,
                "{}  maximum depth {d} reached: radiance 0",
                indent(d.saturating_sub(1))
            );
        }
        Event::DirectLight { .. } => direct_text(out, ev, events, names, &pad),
        Event::Gather(g) => gather_text(out, g, names, &format!("{pad}  "), rows),
        _ => shading_text(out, ev, events, &pad, rows),
    }
}

/// The lines of a diffuse hit's sum, final gathering, path-tracer bounces and samples.
fn shading_text(out: &mut String, ev: &Event, events: &[Event], pad: &str, rows: usize) {
    match ev {
        Event::FinalGather { rays, radiance } => {
            let used = events
                .iter()
                .filter(|x| {
                    matches!(
                        x,
                        Event::FinalGatherRay {
                            photon: Some(_),
                            ..
                        }
                    )
                })
                .count();
            let secondary = events
                .iter()
                .filter(|x| {
                    matches!(
                        x,
                        Event::FinalGatherRay {
                            secondary: true,
                            ..
                        }
                    )
                })
                .count();
            let further = if secondary > 0 {
                format!(", {secondary} ended too close to this point's tangent plane for it and were taken one diffuse bounce further (or up to three, where the next ray was short again)")
            } else {
                String::new()
            };
            let _ = writeln!(
                out,
                "{pad}  final gathering: {}, {used} ended on a diffuse surface with a precomputed irradiance{further}: ρ × mean = {}",
                plural(*rays, "ray"),
                c3(*radiance)
            );
        }
        Event::Diffuse {
            direct,
            caustic,
            indirect,
            ambient,
            total,
        } => {
            let _ = writeln!(
                out,
                "{pad}  radiance here = direct {} + caustic {} + indirect {} + ambient {} = {}",
                c3(*direct),
                c3(*caustic),
                c3(*indirect),
                c3(*ambient),
                c3(*total)
            );
        }
        Event::CacheLookup {
            used, irradiance, ..
        } => cache_lookup_text(out, pad, used, *irradiance, rows),
        Event::PathBounce { depth, beta } => {
            let _ = writeln!(out, "{pad}  path bounce {depth}: throughput {}", c3(*beta));
        }
        Event::Sample { sample, radiance } => {
            let _ = writeln!(out, "  sample {sample} radiance: {}", c3(*radiance));
        }
        Event::EdgeSample {
            sample,
            samples,
            surfaces,
        } => {
            let _ = writeln!(out, "  edge sub-sample {} of {samples}: the pixel's centre and corner rays met {surfaces} surfaces", sample + 1);
        }
        _ => {}
    }
}

/// Direct light from one light: the count of shadow rays, what blocked the others, and
/// each ray when there are few.
fn direct_text(out: &mut String, ev: &Event, events: &[Event], names: &Names, pad: &str) {
    let Event::DirectLight {
        light,
        rays,
        visible,
        pilot,
        radiance,
    } = ev
    else {
        return;
    };
    let shadow: Vec<(&Vec3, &f32, Option<u32>, &Rgb)> = events
        .iter()
        .filter_map(|x| match x {
            Event::ShadowRay {
                light: l,
                point,
                cos,
                blocker,
                contribution,
                ..
            } if l == light => Some((point, cos, *blocker, contribution)),
            _ => None,
        })
        .collect();
    // What blocked the blocked rays, by object, in the order first met.
    let mut blockers: Vec<(Option<u32>, u32)> = Vec::new();
    for s in shadow.iter().filter(|s| s.2.is_some()) {
        match blockers.iter_mut().find(|b| b.0 == s.2) {
            Some(b) => b.1 += 1,
            None => blockers.push((s.2, 1)),
        }
    }
    let blocked: Vec<String> = blockers
        .iter()
        .map(|(o, k)| format!("{k} by {}", names.object(o.unwrap_or(0))))
        .collect();
    if let Some((p, seen)) = pilot {
        let _ = writeln!(
            out,
            "{pad}  pilot towards light {light}: {}, {} the light: {}, so {} (the pilot only chooses the count)",
            plural(*p, "shadow ray"),
            count_of(*seen, "reaches", "reach"),
            if *seen > 0 && seen < p {
                "a penumbra"
            } else {
                "no penumbra"
            },
            plural(*rays, "ray"),
        );
    }
    let _ = writeln!(
        out,
        "{pad}  direct light from light {light}: {}, {} the light{}: {}",
        plural(*rays, "shadow ray"),
        count_of(*visible, "reaches", "reach"),
        if blocked.is_empty() {
            String::new()
        } else {
            format!(", blocked: {}", blocked.join(", "))
        },
        c3(*radiance)
    );
    if *rays > 4 {
        return;
    }
    for (point, cos, blocker, contribution) in shadow {
        let seen = match blocker {
            None => "visible".to_string(),
            Some(o) => format!("blocked by {}", names.object(o)),
        };
        let _ = writeln!(
            out,
            "{pad}    shadow ray to {}: cos θ = {}, {seen}, contributes {}",
            v3(*point),
            sig(*cos as f64),
            c3(*contribution)
        );
    }
}

/// The pixel's radiance, its 8-bit value, and a note when most gathers stopped at the
/// maximum radius (their estimates use fewer photons than n asks for).
fn summary_text(out: &mut String, e: &Explained, events: &[Event]) {
    let n = e.sample_radiance.len();
    let _ = writeln!(out);
    if n > 1 {
        let _ = writeln!(
            out,
            "pixel radiance = mean of {n} samples = {}",
            c3(e.radiance)
        );
    } else {
        let _ = writeln!(out, "pixel radiance = {}", c3(e.radiance));
    }
    let _ = writeln!(
        out,
        "8-bit sRGB after exposure {}: ({}, {}, {})",
        sig(e.exposure as f64),
        e.srgb8[0],
        e.srgb8[1],
        e.srgb8[2]
    );
    for map in [MapKind::Global, MapKind::Caustic] {
        let gathers: Vec<&GatherRecord> = events
            .iter()
            .filter_map(|x| match x {
                Event::Gather(g) if g.map == map && g.map_photons > 0 => Some(&**g),
                _ => None,
            })
            .collect();
        let at_max = gathers.iter().filter(|g| g.bound == Bound::Radius).count();
        if 2 * at_max > gathers.len() {
            let (radius, photons) = match map {
                MapKind::Global => ("--radius", "--photons"),
                MapKind::Caustic => ("--caustic-radius", "--caustic-photons"),
            };
            let _ = writeln!(
                out,
                "note: {at_max} of this sample's {} stopped at the maximum radius {} with fewer than n photons: such an estimate rests on few photons and is noisy; raise {radius} or {photons}",
                plural(gathers.len() as u64, &format!("{}-map gather", map.name())),
                sig(gathers[0].max_radius as f64)
            );
        }
    }
}

/// A gather record as JSON.
pub fn gather_json(g: &GatherRecord, names: &Names) -> Value {
    let photons: Vec<Value> = g
        .photons
        .iter()
        .map(|p| {
            let (stored, emission) = names.photon(g.map, p.index);
            obj([
                ("photon", Value::from(stored)),
                ("emission", Value::from(emission)),
                ("heap_index", Value::from(p.index)),
                ("distance", num(p.dist as f64)),
                ("wi", vec3(p.wi)),
                ("power", rgb(p.power)),
                ("brdf", rgb(p.brdf)),
                ("weight", num(p.weight as f64)),
                ("contribution", rgb(p.contribution)),
                ("trace", Value::from(names.trace_command(g.map, emission))),
            ])
        })
        .collect();
    obj([
        ("map", Value::from(g.map.name())),
        ("map_photons", Value::from(g.map_photons)),
        ("point", vec3(g.p)),
        ("normal", vec3(g.n)),
        ("n", Value::from(g.n_wanted)),
        ("max_radius", num(g.max_radius as f64)),
        ("r", num(g.r as f64)),
        ("found", Value::from(g.found)),
        ("bound", Value::from(g.bound.name())),
        (
            "rejected",
            obj([
                ("behind", Value::from(g.rejected_behind)),
                ("normal", Value::from(g.rejected_normal)),
                ("excluded", Value::from(g.rejected_excluded)),
            ]),
        ),
        ("evicted", Value::from(g.evicted)),
        ("beyond_r", Value::from(g.beyond_r)),
        ("estimator_factor", num(g.estimator_factor as f64)),
        ("filter_norm", num(g.filter_norm as f64)),
        ("sum", rgb(g.sum)),
        ("estimate", rgb(g.estimate)),
        ("photons", Value::Array(photons)),
    ])
}

/// One event as JSON (`"event"` names its kind).
pub fn event_json(e: &Event, names: &Names) -> Value {
    if let Event::Gather(g) = e {
        let mut v = gather_json(g, names);
        v["event"] = Value::from("gather");
        return v;
    }
    path_event_json(e, names)
        .or_else(|| shading_event_json(e, names))
        .or_else(|| cache_event_json(e))
        .unwrap_or_else(|| obj([("event", Value::from(e.kind()))]))
}

/// The events of the eye path itself: camera ray, hits, misses, specular bounces.
fn path_event_json(e: &Event, names: &Names) -> Option<Value> {
    Some(match e {
        Event::CameraRay { x, y, sample, ray } => obj([
            ("event", Value::from("camera_ray")),
            ("pixel", Value::from(vec![*x, *y])),
            ("sample", Value::from(*sample)),
            ("origin", vec3(ray.o)),
            ("direction", vec3(ray.d)),
        ]),
        Event::Hit {
            depth,
            object,
            material,
            p,
            n,
            ns,
            t,
        } => with_shading_normal(
            obj([
                ("event", Value::from("hit")),
                ("depth", Value::from(*depth)),
                ("object", Value::from(*object)),
                ("object_name", Value::from(names.object(*object))),
                ("material", Value::from(names.material(*material))),
                ("point", vec3(*p)),
                ("normal", vec3(*n)),
                ("distance", num(*t as f64)),
            ]),
            *ns,
        ),
        Event::Miss { depth } => obj([
            ("event", Value::from("miss")),
            ("depth", Value::from(*depth)),
        ]),
        Event::Emitted { light, radiance } => obj([
            ("event", Value::from("emitted")),
            ("light", Value::from(*light)),
            ("radiance", rgb(*radiance)),
        ]),
        Event::Specular {
            depth,
            kind,
            fresnel,
            weight,
            ray,
            glossy,
        } => with_glossy(
            obj([
                ("event", Value::from("specular")),
                ("depth", Value::from(*depth)),
                ("kind", Value::from(kind.name())),
                ("fresnel", num(*fresnel as f64)),
                ("weight", rgb(*weight)),
                ("origin", vec3(ray.o)),
                ("direction", vec3(ray.d)),
            ]),
            *glossy,
        ),
        Event::DepthLimit { depth } => obj([
            ("event", Value::from("depth_limit")),
            ("depth", Value::from(*depth)),
        ]),
        _ => return None,
    })
}

/// The events of shading a hit: shadow rays, direct light, final gathering, the sum.
fn shading_event_json(e: &Event, names: &Names) -> Option<Value> {
    Some(match e {
        Event::ShadowRay {
            light,
            point,
            cos,
            visible,
            blocker,
            contribution,
        } => obj([
            ("event", Value::from("shadow_ray")),
            ("light", Value::from(*light)),
            ("point", vec3(*point)),
            ("cos", num(*cos as f64)),
            ("visible", Value::from(*visible)),
            ("blocker", Value::from(blocker.map_or(-1, |o| o as i64))),
            (
                "blocker_name",
                Value::from(blocker.map_or(String::new(), |o| names.object(o))),
            ),
            ("contribution", rgb(*contribution)),
        ]),
        Event::DirectLight {
            light,
            rays,
            visible,
            pilot,
            radiance,
        } => obj([
            ("event", Value::from("direct_light")),
            ("light", Value::from(*light)),
            ("rays", Value::from(*rays)),
            ("visible", Value::from(*visible)),
            ("pilot_rays", Value::from(pilot.map_or(0, |p| p.0))),
            ("pilot_visible", Value::from(pilot.map_or(0, |p| p.1))),
            ("radiance", rgb(*radiance)),
        ]),
        Event::FinalGatherRay {
            index,
            dir,
            end,
            photon,
            secondary,
            radiance,
        } => obj([
            ("event", Value::from("final_gather_ray")),
            ("index", Value::from(*index)),
            ("direction", vec3(*dir)),
            ("reached_diffuse", Value::from(end.is_some())),
            ("end", vec3(end.unwrap_or_default())),
            (
                "photon_heap_index",
                Value::from(photon.map_or(-1, |p| p as i64)),
            ),
            ("secondary_bounce", Value::from(*secondary)),
            ("radiance", rgb(*radiance)),
        ]),
        Event::FinalGather { rays, radiance } => obj([
            ("event", Value::from("final_gather")),
            ("rays", Value::from(*rays)),
            ("radiance", rgb(*radiance)),
        ]),
        Event::Diffuse {
            direct,
            caustic,
            indirect,
            ambient,
            total,
        } => obj([
            ("event", Value::from("diffuse")),
            ("direct", rgb(*direct)),
            ("caustic", rgb(*caustic)),
            ("indirect", rgb(*indirect)),
            ("ambient", rgb(*ambient)),
            ("total", rgb(*total)),
        ]),
        Event::PathBounce { depth, beta } => obj([
            ("event", Value::from("path_bounce")),
            ("depth", Value::from(*depth)),
            ("beta", rgb(*beta)),
        ]),
        Event::Sample { sample, radiance } => obj([
            ("event", Value::from("sample")),
            ("sample", Value::from(*sample)),
            ("radiance", rgb(*radiance)),
        ]),
        _ => return None,
    })
}

/// The irradiance cache's events: a lookup with its records and weights, a record made.
fn cache_event_json(e: &Event) -> Option<Value> {
    Some(match e {
        Event::CacheLookup {
            p,
            n,
            used,
            irradiance,
        } => obj([
            ("event", Value::from("cache_lookup")),
            ("point", vec3(*p)),
            ("normal", vec3(*n)),
            (
                "records",
                Value::Array(
                    used.iter()
                        .map(|u| {
                            obj([
                                ("record", Value::from(u.record)),
                                ("record_point", vec3(u.p)),
                                ("record_r", num(u.r as f64)),
                                ("error", num(u.error as f64)),
                                ("weight", num(u.weight as f64)),
                                ("irradiance", rgb(u.irradiance)),
                            ])
                        })
                        .collect(),
                ),
            ),
            ("irradiance", rgb(*irradiance)),
        ]),
        Event::CacheRecordMade {
            record,
            pass,
            p,
            n,
            strata,
            rounds,
            pilot_rel_sd,
            irradiance,
            harmonic_distance,
            r,
        } => obj([
            ("event", Value::from("cache_record_made")),
            ("record", Value::from(*record)),
            ("pass", Value::from(*pass)),
            ("point", vec3(*p)),
            ("normal", vec3(*n)),
            ("strata", Value::from(vec![strata.0, strata.1])),
            ("rounds", Value::from(*rounds)),
            ("pilot_relative_sd", num(*pilot_rel_sd as f64)),
            ("irradiance", rgb(*irradiance)),
            // Infinite when every ray missed: written as null, never as a non-number.
            (
                "harmonic_distance",
                if harmonic_distance.is_finite() {
                    num(*harmonic_distance as f64)
                } else {
                    Value::Null
                },
            ),
            ("r", num(*r as f64)),
        ]),
        _ => return None,
    })
}

/// The explanation as JSON: `radiance` at the top level is the pixel's final linear
/// radiance, unrounded, equal to the float image's pixel.
pub fn to_json(e: &Explained, sample: usize, names: &Names, settings: Value) -> Value {
    let events: Vec<Value> = e.samples.get(sample).map_or(Vec::new(), |s| {
        s.iter().map(|ev| event_json(ev, names)).collect()
    });
    obj([
        ("schema_version", Value::from(super::dump::SCHEMA_VERSION)),
        ("pixel", Value::from(vec![e.x, e.y])),
        ("sample", Value::from(sample)),
        ("samples", Value::from(e.sample_radiance.len())),
        (
            "sample_radiance",
            Value::Array(e.sample_radiance.iter().map(|r| rgb(*r)).collect()),
        ),
        (
            "radiance",
            Value::Array(
                e.radiance
                    .to_array()
                    .iter()
                    .map(|&c| Value::from(c as f64))
                    .collect(),
            ),
        ),
        ("srgb8", Value::from(e.srgb8.to_vec())),
        ("exposure", num(e.exposure as f64)),
        ("settings", settings),
        ("events", Value::Array(events)),
        (
            "cache_records_made",
            Value::Array(
                e.records_made
                    .iter()
                    .map(|evs| Value::Array(evs.iter().map(|ev| event_json(ev, names)).collect()))
                    .collect(),
            ),
        ),
    ])
}
