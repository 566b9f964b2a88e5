//! The recorded events of one sample turned into the model's steps: each step's
//! numbers (rounded once) and its sentences, worded here and nowhere else.

use super::model::{Blocker, EventView, GatherRayView, RecordUse, Step};
use crate::gather::GatherView;
use crate::glossy::{glossy, glossy_text};
use crate::text::{count_of, plural, Names};
use crate::values::{c3, t3, v3, Num};
use photonscope_core::record::{CacheWeight, Event, GatherOutcome};

/// Spaces before the lines of an eye-path vertex at `depth` specular bounces: each
/// specular branch indents its subtree, so the two branches of a glass surface line up.
fn indent(depth: u32) -> usize {
    2 + 4 * depth as usize
}

/// A final-gather ray as the model holds it; `names` names the surfaces it met.
pub(super) fn gather_ray(e: &Event, names: &Names) -> Option<GatherRayView> {
    let Event::FinalGatherRay {
        index,
        dir,
        end,
        photon,
        surface,
        through,
        outcome,
        radiance,
    } = e
    else {
        return None;
    };
    let way = super::ray_origins::Way::of(*outcome, *surface, through);
    Some(GatherRayView {
        index: *index,
        direction: v3(*dir),
        reached_diffuse: end.is_some(),
        end: v3(end.unwrap_or_default()),
        photon_heap_index: photon.map_or(-1, |p| p as i64),
        secondary_bounce: *outcome == GatherOutcome::Further,
        outcome: *outcome,
        surface: surface.map_or(-1, |o| o as i64),
        through: way.through_names(names),
        reached: way.words(names),
        radiance: c3(*radiance),
    })
}

/// The steps of one sample's events; `a` is the irradiance cache's error bound (0
/// without a cache).
pub fn steps(events: &[Event], names: &Names, a: f32) -> Vec<Step> {
    // The depth of the last hit: the events of a diffuse hit follow it directly.
    let mut depth = 0u32;
    let mut out = Vec::with_capacity(events.len());
    for (i, ev) in events.iter().enumerate() {
        if let Event::Hit { depth: d, .. } = ev {
            depth = *d;
        }
        let at = Shading {
            events,
            before: &events[..i],
            depth,
            a,
        };
        if let Some(s) = path_step(ev, depth, names, a).or_else(|| shading_step(ev, &at, names)) {
            out.push(s);
        }
    }
    out
}

fn step(data: EventView, indent: usize, text: Vec<String>) -> Step {
    Step { data, indent, text }
}

/// The eye path itself: camera ray, hits, misses, lights, specular branches; `a` is
/// the irradiance cache's error bound (0 without a cache).
fn path_step(ev: &Event, depth: u32, names: &Names, a: f32) -> Option<Step> {
    Some(match ev {
        Event::CameraRay { x, y, sample, ray } => {
            let (o, d) = (v3(ray.o), v3(ray.d));
            let text = vec![
                String::new(),
                format!("sample {sample} of pixel ({x}, {y})"),
                format!("  camera ray: origin {}, direction {}", t3(&o), t3(&d)),
            ];
            step(
                EventView::CameraRay {
                    pixel: [*x, *y],
                    sample: *sample,
                    origin: o,
                    direction: d,
                },
                0,
                text,
            )
        }
        Event::Hit { .. } => return hit_step(ev, names),
        Event::Miss { depth: d } => step(
            EventView::Miss { depth: *d },
            indent(*d),
            vec![format!("the ray leaves the scene (depth {d}): radiance 0")],
        ),
        Event::Emitted { light, radiance } => {
            let l = c3(*radiance);
            let text = vec![format!(
                "  this is light {light}'s surface: it emits {}",
                t3(&l)
            )];
            step(
                EventView::Emitted {
                    light: *light,
                    radiance: l,
                },
                indent(depth),
                text,
            )
        }
        Event::Specular { .. } => return specular_step(ev),
        Event::EdgeSample {
            sample,
            samples,
            surfaces,
        } => step(
            EventView::EdgeSample {
                sample: *sample,
                samples: *samples,
                surfaces: *surfaces,
            },
            0,
            vec![format!(
                "  edge sub-sample {sample} of {samples}: the pixel's centre and corner probe rays met {surfaces} surfaces, so it takes {samples} stratified sub-samples{}",
                // Only the cache's lookups are cheap enough to repeat 16 times a pixel;
                // without a cache every sub-sample is shaded as a pixel is.
                if a > 0.0 {
                    " that read the irradiance cache (no gather of their own)"
                } else {
                    ", each shaded in full as below"
                }
            )],
        ),
        Event::DepthLimit { depth: d } => step(
            EventView::DepthLimit { depth: *d },
            indent(d.saturating_sub(1)),
            vec![format!("  maximum depth {d} reached: radiance 0")],
        ),
        _ => return None,
    })
}

/// A hit's step: where, on what, with which normals.
fn hit_step(ev: &Event, names: &Names) -> Option<Step> {
    let Event::Hit {
        depth: d,
        object,
        material,
        p,
        n,
        ns,
        t,
    } = ev
    else {
        return None;
    };
    let (point, normal, sn) = (v3(*p), v3(*n), ns.map(v3));
    let name = names.object(*object);
    let distance = Num::new(*t);
    let shading = sn.map_or(String::new(), |s| format!(", shading normal {}", t3(&s)));
    let text = vec![format!(
        "hit {d}: {name} at {}, normal {}{shading}, distance {distance}",
        t3(&point),
        t3(&normal)
    )];
    step(
        EventView::Hit {
            depth: *d,
            object: *object,
            object_name: name,
            material: names.material(*material),
            point,
            normal,
            shading_normal: sn,
            distance,
        },
        indent(*d),
        text,
    )
    .into()
}

/// A specular (or glossy) branch's step: Fresnel, weight and the new direction.
fn specular_step(ev: &Event) -> Option<Step> {
    let Event::Specular {
        depth: d,
        kind,
        fresnel,
        weight,
        ray,
        glossy: g,
    } = ev
    else {
        return None;
    };
    let (f, w, o, dir) = (Num::new(*fresnel), c3(*weight), v3(ray.o), v3(ray.d));
    let mut text = vec![format!(
        "  {} branch of hit {d}: Fresnel F = {f}, weight {}, new direction {}",
        kind.name(),
        t3(&w),
        t3(&dir)
    )];
    let gv = g.as_ref().map(glossy);
    if let Some(g) = &gv {
        text.push(format!("    {}", glossy_text(g)));
    }
    step(
        EventView::Specular {
            depth: *d,
            kind: *kind,
            fresnel: f,
            weight: w,
            origin: o,
            direction: dir,
            glossy: gv,
        },
        indent(*d),
        text,
    )
    .into()
}

/// Where a shading event stands: the sample's events, those before it, the depth of
/// its hit and the cache's error bound.
struct Shading<'a> {
    events: &'a [Event],
    before: &'a [Event],
    depth: u32,
    a: f32,
}

/// Shading a hit: shadow rays and direct light, the estimates, final gathering, the sum.
fn shading_step(ev: &Event, at: &Shading, names: &Names) -> Option<Step> {
    let (events, pad) = (at.events, indent(at.depth));
    Some(match ev {
        Event::ShadowRay {
            light,
            point,
            cos,
            visible,
            blocker,
            contribution,
        } => step(
            EventView::ShadowRay {
                light: *light,
                point: v3(*point),
                cos: Num::new(*cos),
                visible: *visible,
                blocker: blocker.map_or(-1, |o| o as i64),
                blocker_name: blocker.map_or(String::new(), |o| names.object(o)),
                contribution: c3(*contribution),
            },
            pad,
            // Shown within the light's direct-light step, when there are few.
            Vec::new(),
        ),
        Event::DirectLight { .. } => direct_step(ev, events, names, pad),
        Event::Gather(g) => {
            let v = GatherView::of(g, names);
            step(EventView::Gather(v), pad + 2, Vec::new())
        }
        Event::FinalGatherRay { .. } => step(
            EventView::FinalGatherRay(gather_ray(ev, names)?),
            pad,
            Vec::new(),
        ),
        Event::FinalGather { rays, radiance } => {
            // Its rays are the final-gather rays recorded just before it.
            let k = at
                .before
                .iter()
                .rev()
                .take_while(|e| matches!(e, Event::FinalGatherRay { .. }))
                .count();
            let own = &at.before[at.before.len() - k..];
            final_gather_step(own, *rays, *radiance, pad, names)
        }
        Event::CacheLookup {
            p,
            n,
            used,
            irradiance,
        } => lookup_step(*p, *n, used, *irradiance, at.a, pad),
        Event::Diffuse {
            direct,
            caustic,
            indirect,
            ambient,
            total,
        } => {
            let [d, c, i, a, t] = [direct, caustic, indirect, ambient, total].map(|x| c3(*x));
            let text = vec![format!(
                "  radiance here = direct {} + caustic {} + indirect {} + ambient {} = {}",
                t3(&d),
                t3(&c),
                t3(&i),
                t3(&a),
                t3(&t)
            )];
            step(
                EventView::Diffuse {
                    direct: d,
                    caustic: c,
                    indirect: i,
                    ambient: a,
                    total: t,
                },
                pad,
                text,
            )
        }
        Event::PathBounce { depth: d, beta } => {
            let b = c3(*beta);
            let text = vec![format!("  path bounce {d}: throughput {}", t3(&b))];
            step(EventView::PathBounce { depth: *d, beta: b }, pad, text)
        }
        Event::Sample { sample, radiance } => {
            let l = c3(*radiance);
            let text = vec![format!("  sample {sample} radiance: {}", t3(&l))];
            step(
                EventView::Sample {
                    sample: *sample,
                    radiance: l,
                },
                0,
                text,
            )
        }
        _ => return None,
    })
}

/// Final gathering at a diffuse point (made here, uncached): its rays by outcome, their
/// sum and the result.
fn final_gather_step(
    rays_of: &[Event],
    rays: u32,
    radiance: photonscope_core::material::Rgb,
    pad: usize,
    names: &Names,
) -> Step {
    let outcomes = super::outcomes::outcomes(rays_of);
    let origins = super::ray_origins::origins(rays_of, names);
    let count = |o: GatherOutcome| {
        outcomes
            .outcomes
            .iter()
            .find(|c| c.outcome == o)
            .map_or(0, |c| c.rays)
    };
    let (diffuse, secondary) = (count(GatherOutcome::Diffuse), count(GatherOutcome::Further));
    let l = c3(radiance);
    let mut text = vec![format!(
        "  final gathering here (no cache record): {}, cosine-distributed and stratified over the hemisphere:",
        plural(rays, "ray")
    )];
    text.extend(outcomes.outcomes.iter().map(|o| format!("    {}", o.text)));
    text.push(format!("    {}", outcomes.text));
    text.push(format!(
        "    indirect = ρ Σ L / {rays} (f_r cos θ / pdf = ρ for cosine-distributed rays) = {}",
        t3(&l)
    ));
    text.extend(origins.lines().iter().map(|o| format!("    {o}")));
    step(
        EventView::FinalGather {
            rays,
            diffuse,
            secondary,
            outcomes,
            origins: Box::new(origins),
            radiance: l,
        },
        pad,
        text,
    )
}

/// An irradiance-cache lookup: the records used, largest weight first, and the result.
fn lookup_step(
    p: glam::Vec3,
    n: glam::Vec3,
    used: &[CacheWeight],
    irradiance: photonscope_core::material::Rgb,
    a: f32,
    pad: usize,
) -> Step {
    let wsum: f32 = used.iter().map(|u| u.weight).sum();
    let mut sorted: Vec<&CacheWeight> = used.iter().collect();
    sorted.sort_by(|a, b| b.weight.total_cmp(&a.weight).then(a.record.cmp(&b.record)));
    let records: Vec<RecordUse> = sorted
        .iter()
        .map(|u| {
            let (rp, r, e, w) = (v3(u.p), Num::new(u.r), Num::new(u.error), Num::new(u.weight));
            let share = Num::new(100.0 * u.weight / wsum);
            let (dist, reach) = (Num::new(p.distance(u.p)), Num::new(a * u.r));
            let [ei, rot, trans, irr] = [u.e, u.rotational, u.translational, u.irradiance].map(c3);
            let text = format!(
                "    record {} at {}: |x − x_i| = {dist} of its radius of validity a R_i = {reach} (R_i {r}); ε = {e}, w = {w} ({share}% of the weight); E_i {} + rotational (n_i × n)·∇_r {} + translational (x − x_i)·∇_t {} = {}",
                u.record,
                t3(&rp),
                t3(&ei),
                t3(&rot),
                t3(&trans),
                t3(&irr)
            );
            RecordUse {
                record: u.record,
                record_point: rp,
                record_r: r,
                error: e,
                weight: w,
                share,
                distance: dist,
                radius_of_validity: reach,
                record_irradiance: ei,
                rotational: rot,
                translational: trans,
                irradiance: irr,
                text,
            }
        })
        .collect();
    let e = c3(irradiance);
    let text = if records.is_empty() {
        vec![
            "  irradiance cache: no record reaches this point, so it is gathered here, uncached:"
                .to_string(),
        ]
    } else {
        vec![format!(
            "  irradiance cache: {} this point (Ward's error ε = |x − x_i| / R_i + √(1 − n · n_i) < a = {}); weights w = 1/ε − 1/a:",
            count_of(records.len() as u64, "record reaches", "records reach"),
            Num::new(a)
        )]
    };
    step(
        EventView::CacheLookup {
            point: v3(p),
            normal: v3(n),
            records,
            weight_sum: Num::new(wsum),
            irradiance: e,
        },
        pad,
        text,
    )
}

/// Direct light from one light: the pilot, the count of shadow rays, what blocked the
/// others, and each ray when there are few.
fn direct_step(ev: &Event, events: &[Event], names: &Names, pad: usize) -> Step {
    let Event::DirectLight {
        light,
        rays,
        visible,
        pilot,
        radiance,
    } = ev
    else {
        unreachable!("direct_step takes a DirectLight event")
    };
    let shadow: Vec<_> = events
        .iter()
        .filter_map(|x| match x {
            Event::ShadowRay {
                light: l,
                point,
                cos,
                blocker,
                contribution,
                ..
            } if l == light => Some((v3(*point), Num::new(*cos), *blocker, c3(*contribution))),
            _ => None,
        })
        .collect();
    // What blocked the blocked rays, by object, in the order first met.
    let mut blocked: Vec<Blocker> = Vec::new();
    for o in shadow.iter().filter_map(|s| s.2) {
        match blocked.iter_mut().find(|b| b.object == o) {
            Some(b) => b.rays += 1,
            None => blocked.push(Blocker {
                object: o,
                name: names.object(o),
                rays: 1,
            }),
        }
    }
    let l = c3(*radiance);
    let mut text = Vec::new();
    if let Some((p, seen)) = pilot {
        text.push(format!(
            "  pilot towards light {light}: {}, {} the light: {}, so {} (the pilot only chooses the count)",
            plural(*p, "shadow ray"),
            count_of(*seen, "reaches", "reach"),
            if *seen > 0 && seen < p { "a penumbra" } else { "no penumbra" },
            plural(*rays, "ray"),
        ));
    }
    let blocked_text: Vec<String> = blocked
        .iter()
        .map(|b| format!("{} by {}", b.rays, b.name))
        .collect();
    text.push(format!(
        "  direct light from light {light}: {}, {} the light{}: {}",
        plural(*rays, "shadow ray"),
        count_of(*visible, "reaches", "reach"),
        if blocked_text.is_empty() {
            String::new()
        } else {
            format!(", blocked: {}", blocked_text.join(", "))
        },
        t3(&l)
    ));
    if *rays <= 4 {
        for (point, cos, blocker, contribution) in &shadow {
            let seen = match blocker {
                None => "visible".to_string(),
                Some(o) => format!("blocked by {}", names.object(*o)),
            };
            text.push(format!(
                "    shadow ray to {}: cos θ = {cos}, {seen}, contributes {}",
                t3(point),
                t3(contribution)
            ));
        }
    }
    step(
        EventView::DirectLight {
            light: *light,
            rays: *rays,
            visible: *visible,
            pilot_rays: pilot.map_or(0, |p| p.0),
            pilot_visible: pilot.map_or(0, |p| p.1),
            blocked,
            radiance: l,
        },
        pad,
        text,
    )
}
