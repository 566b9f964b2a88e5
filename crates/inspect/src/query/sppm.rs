//! `query --pixel` under SPPM: the search SPPM itself makes — the photons of the
//! pixel's last iteration within its radius R_i around that iteration's visible point,
//! found through the hash grid SPPM gathers with — recorded photon by photon.

use super::model::{Counts, FoundPhoton, QueryAnswer, StepData, StepView};
use super::outcome::TestOutcome;
use super::search::SearchOrder;
use super::uses_name;
use crate::text::plural;
use crate::values::{c3, t3, v3, Num, Num3};
use photonscope_core::method::FrameSearch;
use photonscope_core::photon::{Bound, MapKind, TracedPhoton};
use photonscope_core::photon::{Use, NORMAL_COS_MIN};
use photonscope_core::render::sppm::{
    gather_observed, iteration_photons, PhotonGrid, Refusal, WholeDisc,
};
use photonscope_core::render::Context;

/// The model of SPPM's own search at a pixel's last visible point.
pub fn sppm_answer(ctx: &Context, fs: &FrameSearch) -> QueryAnswer {
    let photons = iteration_photons(ctx.scene, ctx.settings, fs.iteration);
    let grid = PhotonGrid::build(&photons, fs.r.max(f32::MIN_POSITIVE));
    let mut steps = Vec::new();
    let mut used: Vec<(u32, f32)> = Vec::new();
    let g = gather_observed(
        ctx.scene,
        &fs.vp,
        fs.r,
        Some(&grid),
        &photons,
        &mut WholeDisc::default(),
        &mut |i, d2, v| steps.push(consider_step(fs, &mut used, i, d2, v)),
    );
    used.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
    let found = found_photons(&used, &photons);
    let mut counts: Counts = super::counts(&steps, photons.len());
    counts.never_looked_at = photons.len().saturating_sub(counts.tested);
    let r = Num::new(fs.r);
    let phi = c3(g.phi.as_vec3());
    let header = header_lines(ctx, fs, photons.len());
    let result = result_lines(&counts, g.m, phi, photons.len());
    QueryAnswer {
        schema_version: crate::SCHEMA_VERSION,
        scene: ctx.scene.path.display().to_string(),
        pixel: None,
        method: ctx.settings.render.method.name().to_string(),
        map: MapKind::Global,
        order: SearchOrder::SppmGrid,
        point: v3(fs.vp.p),
        has_normal: true,
        normal: v3(fs.vp.n),
        n: g.m as usize,
        max_radius: r,
        uses: uses_name(Use::All).to_string(),
        r,
        found: g.m as usize,
        bound: Bound::Radius,
        evicted: 0,
        counts,
        header,
        steps,
        result,
        photons: found,
        photon_map: None,
    }
}

/// One photon SPPM's gather tested: the step's sentence and data; a used photon joins
/// `used` with its d².
fn consider_step(
    fs: &FrameSearch,
    used: &mut Vec<(u32, f32)>,
    i: u32,
    d2: f32,
    v: Result<(), Refusal>,
) -> StepView {
    let (outcome, what) = match v {
        Ok(()) => {
            used.push((i, d2));
            (
                TestOutcome::Inserted,
                format!("within R_i: used ({} so far)", used.len()),
            )
        }
        Err(Refusal::Outside) => (TestOutcome::Outside, "not within R_i".to_string()),
        Err(Refusal::Behind) => (TestOutcome::RejectedBehind, "refused (behind)".to_string()),
        Err(Refusal::Normal) => (TestOutcome::RejectedNormal, "refused (normal)".to_string()),
    };
    let d2 = Num::new(d2);
    StepView {
        text: format!(
            "  photon {i} of iteration {}: d² = {d2} → {what}",
            fs.iteration + 1
        ),
        data: StepData::Consider {
            node: i,
            d2,
            outcome,
            evicted: -1,
            r2: Num::new(fs.r * fs.r),
        },
        indent: 0,
    }
}

/// The used photons, nearest first (ties by index), as the answer lists them.
fn found_photons(used: &[(u32, f32)], photons: &[TracedPhoton]) -> Vec<FoundPhoton> {
    used.iter()
        .map(|&(i, d2)| {
            let ph = &photons[i as usize];
            FoundPhoton {
                node: i,
                photon: i,
                emission: ph.id,
                distance: Num::new(d2.sqrt()),
                position: v3(ph.p),
                // trace follows the photon maps' passes, not an SPPM iteration's.
                trace: String::new(),
            }
        })
        .collect()
}

/// The listing's first lines: what is searched and in which order.
fn header_lines(ctx: &Context, fs: &FrameSearch, photons: usize) -> Vec<String> {
    let r = Num::new(fs.r);
    vec![
        format!(
            "sppm: the search SPPM makes for this pixel in its last iteration with a visible point (iteration {} of {}): the photons of that iteration's pass ({}) within the pixel's radius R_i = {r} of its visible point {}, normal {}",
            fs.iteration + 1,
            ctx.settings.sppm.iterations,
            plural(photons as u64, "photon"),
            t3(&v3(fs.vp.p)),
            t3(&v3(fs.vp.n))
        ),
        format!(
            "order: the cells of SPPM's hash grid (cell size {r}) that the disc of radius R_i overlaps; every photon in them is tested: d² < R_i², arriving from the surface's side, on a surface whose normal is within cos {} of this one",
            Num::new(NORMAL_COS_MIN)
        ),
    ]
}

/// The listing's last lines: the counts and the gather's M_i and Φ_i.
fn result_lines(
    counts: &Counts,
    m: impl std::fmt::Display,
    phi: Num3,
    photons: usize,
) -> Vec<String> {
    vec![
        String::new(),
        format!(
            "{} tested ({} farther than R_i, {} refused), {} used, {} of {} never looked at",
            counts.tested,
            counts.outside,
            counts.refused,
            counts.inserted,
            counts.never_looked_at,
            photons
        ),
        format!(
            "result: M_i = {}, Φ_i = {} (M_i is the one in explain's history of the pixel)",
            m,
            t3(&phi)
        ),
    ]
}
