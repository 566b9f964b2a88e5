//! One pixel sample and one pixel of the eye pass, for whatever eye path the method's
//! [`Shading`](super::Shading) names: the one place that says what a pixel is. `render`
//! calls [`render_pixel`] for every pixel (through `super::render_rows`) and `explain`
//! for one, with a recorder attached.

use super::{edges, jensen, pathtrace, sppm, Context, Eye, PixelAnomalies, Scratch};
use crate::material::Rgb;
use crate::record::{Event, Recorder};
use crate::rng::{Sampler, Stream};

/// The radiance of sample `sample` of pixel (`x`, `y`) along the context's eye path;
/// under SPPM, the eye path of iteration `sample` and the light it finds without
/// photons (the rest needs every pixel: the method's `pixel_story`).
pub fn render_sample<R: Recorder>(
    ctx: &Context,
    x: u32,
    y: u32,
    sample: u32,
    scratch: &mut Scratch,
    rec: &mut R,
) -> Rgb {
    render_sample_in(ctx, x, y, sample, None, scratch, rec)
}

/// Sample `sample` of pixel (`x`, `y`); with `edge` = Some((n, surfaces)) it is one of
/// the n sub-samples of an edge pixel whose probes met `surfaces` surfaces, placed in
/// its stratum (`edges::stratum`).
fn render_sample_in<R: Recorder>(
    ctx: &Context,
    x: u32,
    y: u32,
    sample: u32,
    edge: Option<(u32, u32)>,
    scratch: &mut Scratch,
    rec: &mut R,
) -> Rgb {
    let r = &ctx.settings.render;
    let path_trace = match ctx.shading.eye {
        // SPPM's eye path has its own random stream and camera ray.
        Eye::SppmVisible => {
            return sppm::trace_visible(ctx.scene, ctx.settings, x, y, sample, rec).0;
        }
        Eye::PathTrace => true,
        Eye::Jensen | Eye::GlobalMapAndAmbient => false,
    };
    let pixel = y as u64 * r.width as u64 + x as u64;
    let mut s = Sampler::new(
        ctx.settings.photons.seed,
        Stream::Pixel,
        pixel,
        sample as u64,
    );
    // One sample goes through the pixel centre; more are jittered over the pixel, and
    // an edge pixel's sub-samples each within its stratum.
    let (jx, jy) = match edge {
        Some((n, _)) => {
            let (u, v) = s.next_2d();
            edges::stratum(sample, n, u, v)
        }
        None if r.spp == 1 => (0.5, 0.5),
        None => s.next_2d(),
    };
    let ray = ctx
        .scene
        .camera
        .ray(x as f32 + jx, y as f32 + jy, r.width, r.height);
    if R::ENABLED {
        rec.record(Event::CameraRay { x, y, sample, ray });
        if let Some((samples, surfaces)) = edge {
            rec.record(Event::EdgeSample {
                sample,
                samples,
                surfaces,
            });
        }
    }
    let l = if path_trace {
        pathtrace::radiance(ctx, &ray, &mut s, rec)
    } else {
        jensen::eye_radiance(ctx, &ray, 0, &mut s, scratch, rec)
    };
    if R::ENABLED {
        rec.record(Event::Sample {
            sample,
            radiance: l,
        });
    }
    l
}

/// The radiance of pixel (`x`, `y`): the mean of its samples, as written to a float
/// image. Samples that are not finite or negative are counted in `anomalies` and count
/// as black. A pixel whose probe rays find a geometric edge takes `edge_samples`
/// stratified sub-samples instead of `spp` samples (`edges`), each reading the
/// irradiance cache rather than gathering, where the shading supersamples edges.
pub fn render_pixel<R: Recorder>(
    ctx: &Context,
    x: u32,
    y: u32,
    scratch: &mut Scratch,
    anomalies: &mut PixelAnomalies,
    rec: &mut R,
) -> Rgb {
    let edge = edges::edge_surfaces(ctx, x, y).map(|s| (ctx.settings.render.edge_samples, s));
    let spp = edge.map_or(ctx.settings.render.spp, |e| e.0);
    scratch.lookup_only = edge.is_some();
    let mut sum = Rgb::ZERO;
    for k in 0..spp {
        let l = render_sample_in(ctx, x, y, k, edge, scratch, rec);
        if l.is_finite() && l.min_element() >= 0.0 {
            sum += l;
        } else {
            anomalies.note(x, y, k);
        }
    }
    scratch.lookup_only = false;
    sum / spp as f32
}
