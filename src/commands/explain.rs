//! `photonscope explain`, `trace` and `query`: the step-by-step debugger.

use crate::cli::{ExplainArgs, MapArg, OrderArg, QueryArgs, TraceArgs};
use crate::error::{Error, Result};
use crate::inspect::answers::{
    check_explain, check_trace, explain_json, query_json_in_order, search_in_order, stage,
    trace_json, QueryAt, TraceWhat,
};
use crate::inspect::explain::{explain_pixel, to_text, ExplainText};
use crate::inspect::figure::write_files;
use crate::inspect::gather_figure::gather_files;
use crate::inspect::query::{to_text as query_text, SearchOrder};
use crate::inspect::query_figure::query_files;
use crate::inspect::sppm::{pixel_json, pixel_table};
use crate::inspect::text::{plural, Names};
use crate::inspect::trace::{ledger_text, life_text, resolve_photon, trace_one, trace_range};
use crate::photon::{build_maps, BuildOptions, MapKind, MapStage, PhotonMaps};
use crate::render::sppm::watch_pixel;
use crate::render::Context;
use crate::scene::Scene;
use crate::settings::{Method, Settings};
use crate::Silent;
use glam::Vec3;
use std::fmt::Write;

/// Named files to write.
type Files = Vec<(String, Vec<u8>)>;

/// Both maps with their traced photons, within the memory budget.
fn maps_for_debugging(
    scene: &Scene,
    settings: &Settings,
    budget: crate::budget::Budget,
) -> Result<PhotonMaps> {
    let opts = BuildOptions {
        max_stored: Some(budget.photon_limit(crate::budget::frame_bytes(settings))),
        ..BuildOptions::DEBUG
    };
    let maps = build_maps(scene, settings, opts, &Silent);
    crate::interrupt::check()?;
    budget.check_maps(&maps)?;
    Ok(maps)
}

/// Runs `photonscope explain`.
pub fn explain(a: &ExplainArgs) -> Result<()> {
    let (scene, settings) = a.scene.load()?;
    check_explain(&settings, a.pixel, a.sample)?;
    if let Some(dir) = &a.out {
        crate::output::check_folder_target(dir)?;
    }
    let (text, files) = a.scene.with_threads(|| -> Result<(String, Files)> {
        let maps = match &a.photon_map {
            // Another renderer's photons, in photonscope's kd-trees, in place of its own.
            Some(f) => crate::check::photon_file::maps_from_file(
                &crate::check::photon_file::read_photon_file(f, &scene)?,
            ),
            None => maps_for_debugging(&scene, &settings, a.scene.budget())?,
        };
        let ctx = Context::new(&scene, &settings, &maps);
        let e = explain_pixel(&ctx, a.pixel.0, a.pixel.1);
        let files = match &a.out {
            Some(_) => match gather_files(&ctx, &e, a.sample as usize) {
                Ok(files) => files,
                // With final gathering the eye pass searches no map at a diffuse hit: the
                // picture then shows the global map's estimate that final gathering
                // replaces, computed by the same function with --final-gather 0.
                Err(err) if settings.photons.final_gather > 0 => {
                    let mut direct = settings.clone();
                    direct.photons.final_gather = 0;
                    let ctx = Context::new(&scene, &direct, &maps);
                    let e = explain_pixel(&ctx, a.pixel.0, a.pixel.1);
                    let files = gather_files(&ctx, &e, a.sample as usize).map_err(|_| err)?;
                    if !a.scene.quiet {
                        eprintln!(
                            "photonscope: note: pixel {},{} takes its indirect light from final gathering; \
                             the gather pictures show the global map's estimate at its diffuse hits as \
                             --final-gather 0 computes it",
                            a.pixel.0, a.pixel.1
                        );
                    }
                    files
                }
                Err(err) => return Err(err),
            },
            None => Vec::new(),
        };
        // sppm: the eye path of iteration --sample, then R, N and τ over the iterations.
        let steps = (settings.render.method == Method::Sppm)
            .then(|| watch_pixel(&scene, &settings, a.pixel.0, a.pixel.1));
        if a.json {
            let text = explain_json(&ctx, a.pixel, a.sample)?;
            let text = match &steps {
                Some(st) => {
                    let mut v: serde_json::Value = serde_json::from_str(&text)
                        .map_err(|e| Error::input(format!("explain JSON: {e}")))?;
                    if let serde_json::Value::Object(m) = &mut v {
                        m.insert("sppm_iterations".into(), pixel_json(st));
                    }
                    crate::inspect::json::to_text(&v)
                }
                None => text,
            };
            return Ok((text, files));
        }
        let names = Names::for_run(&scene, &maps, &settings);
        let r = &settings.render;
        let header = format!(
            "photonscope explain {} --pixel {},{}: method {}, {}x{} pixels, {} per pixel",
            scene.path.display(),
            a.pixel.0,
            a.pixel.1,
            r.method.name(),
            r.width,
            r.height,
            plural(r.spp, "sample")
        );
        let t = ExplainText {
            rows: a.rows,
            header: &header,
        };
        let mut text = to_text(&e, a.sample as usize, &names, &t);
        if let Some(st) = &steps {
            text.push_str(&pixel_table(st, 64));
        }
        Ok((text, files))
    })??;
    if let Some(dir) = &a.out {
        write_files(dir, &files)?;
    }
    print!("{text}");
    Ok(())
}

fn kind(m: MapArg) -> MapKind {
    match m {
        MapArg::Global => MapKind::Global,
        MapArg::Caustic => MapKind::Caustic,
    }
}

/// Runs `photonscope trace`.
pub fn trace(a: &TraceArgs) -> Result<()> {
    let (scene, settings) = a.scene.load()?;
    let k = kind(a.map.unwrap_or(MapArg::Global));
    let what = match (a.range, a.stored, a.node) {
        (Some((lo, hi)), _, _) => TraceWhat::Range(lo, hi),
        (None, Some(i), _) => TraceWhat::Stored(i),
        (None, None, Some(i)) => TraceWhat::Node(i),
        _ => TraceWhat::Photon(a.photon.unwrap_or(0)),
    };
    let text = a.scene.with_threads(|| -> Result<String> {
        let maps = maps_for_debugging(&scene, &settings, a.scene.budget())?;
        if a.json {
            let ctx = Context::new(&scene, &settings, &maps);
            return trace_json(&ctx, k, what);
        }
        check_trace(&maps, k, what)?;
        let st = stage(&maps, k);
        if let TraceWhat::Range(lo, hi) = what {
            return Ok(trace_range_text(&scene, &settings, st, (lo, hi)));
        }
        let r = what
            .photon_ref()
            .ok_or_else(|| Error::input("no photon named"))?;
        let (id, how) = resolve_photon(st, r).map_err(Error::input)?;
        let life = trace_one(&scene, &st.pass, id, settings.photons.seed);
        let mut out = String::new();
        if let Some(how) = how {
            let _ = writeln!(out, "{how}");
        }
        if a.map.is_none() && !maps.caustic.map.is_empty() {
            let _ = writeln!(
                out,
                "(the global map's pass: --map caustic traces the caustic map's photon instead)"
            );
        }
        let names = Names::for_run(&scene, &maps, &settings);
        out.push_str(&life_text(&life, &scene, &names));
        Ok(out)
    })??;
    print!("{text}");
    Ok(())
}

/// `trace --range A..B`: the energy accounting of a run of photons.
fn trace_range_text(
    scene: &Scene,
    settings: &Settings,
    st: &MapStage,
    (lo, hi): (u32, u32),
) -> String {
    let k = st.pass.kind;
    let r = trace_range(scene, &st.pass, lo, hi, settings.photons.seed);
    let mut out = format!(
        "photons {lo}..{hi} of the {} pass ({}): {} stored\n",
        k.name(),
        plural(hi - lo, "photon"),
        r.stored
    );
    if k == MapKind::Caustic {
        out.push_str(
            "  (energy accounting covers the global pass, whose photons leave in every direction)\n",
        );
    }
    for (i, l) in r.ledger.iter().enumerate() {
        ledger_text(&mut out, i, l);
    }
    out
}

/// Where `query` searches, from its flags.
fn query_at(a: &QueryArgs) -> Result<QueryAt> {
    Ok(match a.pixel {
        Some((x, y)) => QueryAt::Pixel(x, y),
        None => {
            let p = Vec3::from_array(a.at.unwrap_or_default());
            let n = match a.normal {
                Some(n) => Some(
                    Vec3::from_array(n)
                        .try_normalize()
                        .ok_or_else(|| Error::input("--normal must not have zero length"))?,
                ),
                None => None,
            };
            QueryAt::Point(p, n)
        }
    })
}

/// Runs `photonscope query`.
pub fn query(a: &QueryArgs) -> Result<()> {
    let (scene, settings) = a.scene.load()?;
    if let Some(p) = a.pixel {
        crate::inspect::answers::check_pixel(&settings, p)?;
    }
    if let Some(dir) = &a.out {
        crate::output::check_folder_target(dir)?;
    }
    let k = kind(a.map);
    let at = query_at(a)?;
    let order = match a.order {
        OrderArg::Renderer => SearchOrder::Renderer,
        OrderArg::Book => SearchOrder::Book,
    };
    let (text, files) = a.scene.with_threads(|| -> Result<(String, Files)> {
        let maps = maps_for_debugging(&scene, &settings, a.scene.budget())?;
        let ctx = Context::new(&scene, &settings, &maps);
        let st = stage(&maps, k);
        let q = search_in_order(&ctx, k, at, order)?;
        let files = if a.out.is_some() {
            query_files(&q, st, &scene.path, &settings, a.steps)?
        } else {
            Vec::new()
        };
        if a.json {
            return Ok((query_json_in_order(&ctx, k, at, order)?, files));
        }
        let names = Names::for_run(&scene, &maps, &settings);
        let mut text = query_text(&q, st, &names);
        if st.map.is_empty() {
            let _ = writeln!(
                text,
                "the {} map is empty{}",
                k.name(),
                st.note
                    .clone()
                    .map(|n| format!(": {n}"))
                    .unwrap_or_default()
            );
        }
        Ok((text, files))
    })??;
    if let Some(dir) = &a.out {
        write_files(dir, &files)?;
    }
    print!("{text}");
    Ok(())
}
