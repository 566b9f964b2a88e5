//! The pictures in docs/ and the photonscope command lines that make them. Shared by
//! the generator (`cargo run --release --example docs_pictures`) and the test that
//! checks docs/ against it (tests/docs_pictures.rs), so the two cannot disagree.

use std::path::Path;

/// One command and the files it makes that docs/ keeps.
pub struct Job {
    /// The photonscope arguments; `{dir}` is a scratch folder, `{out}` a file in it.
    pub args: &'static [&'static str],
    /// Commands run first in the same scratch folder (a reference render the job reads).
    pub before: &'static [&'static [&'static str]],
    /// (file made in the scratch folder, path under docs/).
    pub copies: &'static [(&'static str, &'static str)],
    /// Takes more than a few seconds (full-size renders and dumps of 200,000 photons):
    /// checked by an ignored test that .ci/run runs.
    pub slow: bool,
}

/// Every picture of docs/.
pub const JOBS: &[Job] = &[
    // docs/dumps.md's worked example of `photonscope snapshot`: the Cornell box recorded
    // small, its red wall turned blue in the scene file, checked.
    Job {
        args: &[
            "snapshot",
            "{dir}/box.json",
            "--dir",
            "{dir}/snap",
            "--check",
            "--quiet",
        ],
        before: &[
            &[EDIT_SCENE, "scenes/cornell.json", "{dir}/box.json", "", ""],
            &[
                "snapshot",
                "{dir}/box.json",
                "--dir",
                "{dir}/snap",
                "--width",
                "48",
                "--height",
                "48",
                "--photons",
                "4000",
                "--final-gather",
                "0",
                "--quiet",
            ],
            &[
                EDIT_SCENE,
                "scenes/cornell.json",
                "{dir}/box.json",
                "[0.63, 0.065, 0.05]",
                "[0.05, 0.065, 0.63]",
            ],
        ],
        copies: &[
            ("snap/diff/render.png", "snapshot/render-diff.png"),
            ("snap/diff/estimate.png", "snapshot/estimate-diff.png"),
        ],
        slow: false,
    },
    // docs/your-photon-map.md's worked example: another program's map of the Cornell box
    // without the division by the survival probability, dumped beside photonscope's.
    Job {
        args: &[
            "dump",
            "scenes/cornell.json",
            "--photon-map",
            "{dir}/theirs.csv",
            "--compare",
            "--photons",
            "20000",
            "--width",
            "160",
            "--height",
            "120",
            "--spp",
            "4",
            "--quiet",
            "--out",
            "{dir}/dump",
        ],
        before: &[&[OTHER_MAPPER, "no-survival", "{dir}/theirs.csv"]],
        copies: &[
            (
                "dump/photons-depth.png",
                "your-photon-map/photons-depth.png",
            ),
            (
                "dump/compare-cells.png",
                "your-photon-map/compare-cells.png",
            ),
            (
                "dump/compare-estimate-own.png",
                "your-photon-map/compare-estimate-own.png",
            ),
            (
                "dump/compare-estimate-other.png",
                "your-photon-map/compare-estimate-other.png",
            ),
            (
                "dump/compare-estimate-difference.png",
                "your-photon-map/compare-estimate-difference.png",
            ),
        ],
        slow: false,
    },
    // docs/check.md's worked example: the seed as its pseudo-code reads, checked against
    // the seed's method.
    Job {
        args: &[
            "check",
            "scenes/seed.json",
            "{dir}/student.pfm",
            "--method",
            "seed",
            "--width",
            "256",
            "--height",
            "192",
            "--quiet",
            "--out",
            "{dir}/figs",
        ],
        before: &[&[
            "render",
            "scenes/seed.json",
            "--method",
            "seed-as-written",
            "--width",
            "256",
            "--height",
            "192",
            "--seed",
            "42",
            "--quiet",
            "-o",
            "{dir}/student.pfm",
        ]],
        copies: &[
            ("figs/check.png", "check/check.png"),
            ("figs/zscore.png", "check/zscore.png"),
        ],
        slow: true,
    },
    Job {
        args: &["render", "scenes/cornell.json", "-o", "{out}", "--quiet"],
        before: &[],
        copies: &[("out.png", "cornell.png")],
        slow: true,
    },
    Job {
        args: &["render", "scenes/caustic.json", "-o", "{out}", "--quiet"],
        before: &[],
        copies: &[("out.png", "caustic.png")],
        slow: true,
    },
    // Smooth shading from the knot's vertex normals (docs/scene-format.md, mesh): under
    // a second, so the fast test checks it.
    Job {
        args: &["render", "scenes/mesh.json", "-o", "{out}", "--quiet"],
        before: &[],
        copies: &[("out.png", "mesh.png")],
        slow: false,
    },
    // docs/glossy.md: glossy.json by each method, and SPPM's radius maps (the run that
    // measures its error against a path-traced reference).
    Job {
        args: &["render", "scenes/glossy.json", "-o", "{out}", "--quiet"],
        before: &[],
        copies: &[("out.png", "glossy/jensen.png")],
        slow: true,
    },
    Job {
        args: &[
            "render",
            "scenes/glossy.json",
            "--final-gather",
            "0",
            "-o",
            "{out}",
            "--quiet",
        ],
        before: &[],
        copies: &[("out.png", "glossy/jensen-no-final-gather.png")],
        slow: true,
    },
    Job {
        args: &[
            "render",
            "scenes/glossy.json",
            "--method",
            "sppm",
            "--iterations",
            "64",
            "--photons-per-iteration",
            "50000",
            "--sppm-radius",
            "20",
            "-o",
            "{out}",
            "--quiet",
        ],
        before: &[],
        copies: &[("out.png", "glossy/sppm.png")],
        slow: true,
    },
    Job {
        args: &[
            "render",
            "scenes/glossy.json",
            "--method",
            "pathtrace",
            "--spp",
            "256",
            "-o",
            "{out}",
            "--quiet",
        ],
        before: &[],
        copies: &[("out.png", "glossy/pathtrace.png")],
        slow: true,
    },
    Job {
        args: &[
            "dump",
            "scenes/glossy.json",
            "--method",
            "sppm",
            "--iterations",
            "64",
            "--photons-per-iteration",
            "50000",
            "--sppm-radius",
            "20",
            "--width",
            "128",
            "--height",
            "128",
            "--dump-every",
            "16",
            "--reference",
            "{dir}/ref.pfm",
            "--out",
            "{dir}/dump",
            "--quiet",
        ],
        before: &[&[
            "render",
            "scenes/glossy.json",
            "--method",
            "pathtrace",
            "--spp",
            "512",
            "--width",
            "128",
            "--height",
            "128",
            "-o",
            "{dir}/ref.pfm",
            "--quiet",
        ]],
        // The dump's convergence.png is not kept here: its right panel is against
        // seconds, which differ from run to run (docs/glossy.md gives its command).
        copies: &[
            ("dump/radius-0016.png", "glossy/radius-0016.png"),
            ("dump/radius-0064.png", "glossy/radius-0064.png"),
        ],
        slow: true,
    },
    // The README's comparison: the global map read directly, without final gathering.
    Job {
        args: &[
            "render",
            "scenes/cornell.json",
            "-o",
            "{out}",
            "--final-gather",
            "0",
            "--quiet",
        ],
        before: &[],
        copies: &[("out.png", "cornell-no-final-gather.png")],
        slow: true,
    },
    // The irradiance cache's records at the defaults (README, docs/performance.md).
    Job {
        args: &["dump", "scenes/cornell.json", "--out", "{dir}", "--quiet"],
        before: &[],
        copies: &[("cache.png", "cornell-cache.png")],
        slow: true,
    },
    Job {
        args: &[
            "dump",
            "scenes/cornell.json",
            "--final-gather",
            "0",
            "--out",
            "{dir}",
            "--quiet",
        ],
        before: &[],
        copies: &[
            ("photons.png", "stages/cornell-photons.png"),
            ("kdtree.png", "stages/cornell-kdtree.png"),
            ("kdtree-xz.png", "stages/cornell-kdtree-xz.png"),
            ("radius.png", "stages/cornell-radius.png"),
            ("count.png", "stages/cornell-count.png"),
            ("bound.png", "stages/cornell-bound.png"),
            ("estimate.png", "figures/cornell-estimate.png"),
        ],
        slow: true,
    },
    Job {
        args: &[
            "dump",
            "scenes/caustic.json",
            "--final-gather",
            "0",
            "--out",
            "{dir}",
            "--quiet",
        ],
        before: &[],
        copies: &[
            ("photons.png", "stages/caustic-photons.png"),
            ("kdtree-xz.png", "stages/caustic-kdtree-xz.png"),
            ("radius.png", "stages/caustic-radius.png"),
            ("caustic-kdtree.png", "figures/caustic-caustic-kdtree.png"),
            (
                "caustic-kdtree-xz.png",
                "figures/caustic-caustic-kdtree-xz.png",
            ),
            ("caustic-radius.png", "figures/caustic-caustic-radius.png"),
            ("caustic-count.png", "figures/caustic-caustic-count.png"),
            ("caustic-bound.png", "figures/caustic-caustic-bound.png"),
            (
                "caustic-estimate.png",
                "figures/caustic-caustic-estimate.png",
            ),
        ],
        slow: false,
    },
    Job {
        args: &[
            "dump",
            "scenes/caustic.json",
            "--out",
            "{dir}",
            "--stage",
            "photons",
            "--map",
            "caustic",
            "--quiet",
        ],
        before: &[],
        copies: &[("photons.png", "figures/caustic-photons-caustic-map.png")],
        slow: true,
    },
    Job {
        args: &[
            "dump",
            "scenes/cornell.json",
            "--out",
            "{dir}",
            "--stage",
            "kdtree",
            "--steps",
            "--photons",
            "500",
            "--map",
            "global",
            "--quiet",
        ],
        before: &[],
        copies: &[
            (
                "kdtree-steps-level-0.png",
                "figures/cornell-kdtree-steps-level-0.png",
            ),
            (
                "kdtree-steps-level-1.png",
                "figures/cornell-kdtree-steps-level-1.png",
            ),
            (
                "kdtree-steps-level-2.png",
                "figures/cornell-kdtree-steps-level-2.png",
            ),
            (
                "kdtree-steps-level-3.png",
                "figures/cornell-kdtree-steps-level-3.png",
            ),
            (
                "kdtree-steps-sheet.png",
                "figures/cornell-kdtree-steps-sheet.png",
            ),
        ],
        slow: false,
    },
    Job {
        args: &[
            "dump",
            "scenes/caustic.json",
            "--out",
            "{dir}",
            "--stage",
            "kdtree",
            "--steps",
            "--caustic-photons",
            "500",
            "--map",
            "caustic",
            "--quiet",
        ],
        before: &[],
        copies: &[(
            "caustic-kdtree-steps-sheet.png",
            "figures/caustic-caustic-kdtree-steps-sheet.png",
        )],
        slow: false,
    },
    Job {
        args: &[
            "query",
            "scenes/cornell.json",
            "--pixel",
            "100,470",
            "--gather",
            "10",
            "--out",
            "{dir}",
        ],
        before: &[],
        copies: &[("query-xz.png", "stages/cornell-query-xz.png")],
        slow: false,
    },
    Job {
        args: &[
            "query",
            "scenes/caustic.json",
            "--map",
            "caustic",
            "--at",
            "408.269,0,223.675",
            "--normal",
            "0,1,0",
            "--out",
            "{dir}",
        ],
        before: &[],
        copies: &[("query-xz.png", "stages/caustic-query-xz.png")],
        slow: false,
    },
];

/// The pictures of one gather and one search (explain --out, query --steps --out).
pub const DEBUGGER_JOBS: &[Job] = &[
    Job {
        args: &[
            "explain",
            "scenes/cornell.json",
            "--pixel",
            "100,470",
            "--out",
            "{dir}",
        ],
        before: &[],
        copies: &[
            ("gather-global.png", "figures/cornell-gather-global.png"),
            ("final-gather.png", "figures/cornell-final-gather.png"),
            ("cache-lookup.png", "figures/cornell-cache-lookup.png"),
        ],
        slow: false,
    },
    Job {
        args: &[
            "explain",
            "scenes/caustic.json",
            "--pixel",
            "190,260",
            "--out",
            "{dir}",
        ],
        before: &[],
        copies: &[("gather-caustic.png", "figures/caustic-gather-caustic.png")],
        slow: false,
    },
    Job {
        args: &[
            "query",
            "scenes/cornell.json",
            "--pixel",
            "100,470",
            "--steps",
            "--out",
            "{dir}",
        ],
        before: &[],
        copies: &[
            ("query-xz.png", "figures/cornell-query-xz.png"),
            ("query-step-20.png", "figures/cornell-query-step-20.png"),
            (
                "query-steps-sheet.png",
                "figures/cornell-query-steps-sheet.png",
            ),
        ],
        slow: false,
    },
    Job {
        // The book's order, one step a picture, on a map small enough to read.
        args: &[
            "query",
            "scenes/cornell.json",
            "--photons",
            "300",
            "--caustic-photons",
            "100",
            "--gather",
            "4",
            "--at",
            "278,0,280",
            "--normal",
            "0,1,0",
            "--order",
            "book",
            "--steps",
            "--per-step",
            "--out",
            "{dir}",
        ],
        before: &[],
        copies: &[(
            "query-step-40.png",
            "figures/cornell-query-book-step-40.png",
        )],
        slow: false,
    },
    Job {
        // The same gather with `--style slide`: every text at least 22 px.
        args: &[
            "explain",
            "scenes/cornell.json",
            "--pixel",
            "100,470",
            "--style",
            "slide",
            "--out",
            "{dir}",
        ],
        before: &[],
        copies: &[(
            "gather-global.png",
            "figures/slide-cornell-gather-global.png",
        )],
        slow: false,
    },
    Job {
        args: &[
            "trace",
            "scenes/cornell.json",
            "--photon",
            "12",
            "--out",
            "{dir}",
        ],
        before: &[],
        copies: &[
            ("trace-render.png", "figures/cornell-trace-render.png"),
            ("trace-top.png", "figures/cornell-trace-top.png"),
        ],
        slow: true,
    },
];

/// Every job: [`JOBS`] and [`DEBUGGER_JOBS`].
pub fn all() -> impl Iterator<Item = &'static Job> {
    JOBS.iter().chain(DEBUGGER_JOBS)
}

/// A `before` step that is not photonscope's: `[OTHER_MAPPER, "no-survival",
/// "{dir}/theirs.csv"]` writes the Cornell box's photon map as the independent photon
/// tracer of tests/other_mapper/ makes it, with the planted mistake named (docs/your-photon-map.md).
pub const OTHER_MAPPER: &str = "other-mapper";

/// A `before` step that is not photonscope's: `[EDIT_SCENE, "scenes/cornell.json",
/// "{dir}/box.json", FROM, TO]` writes the scene with the text FROM replaced by TO
/// (which must occur; an empty FROM copies it as it is).
pub const EDIT_SCENE: &str = "edit-scene";

/// Writes an edited copy of a scene file (`what`: source, target, from, to).
fn edit_scene(repo: &Path, what: &[&str], dir: &str) -> Result<(), String> {
    let [from_file, to_file, from, to] = what else {
        return Err(format!("{EDIT_SCENE}: expected a scene, a file, and a text to replace with another, got {what:?}"));
    };
    let text =
        std::fs::read_to_string(repo.join(from_file)).map_err(|e| format!("{from_file}: {e}"))?;
    if !from.is_empty() && !text.contains(from) {
        return Err(format!("{EDIT_SCENE}: {from_file} holds no {from:?}"));
    }
    let text = if from.is_empty() {
        text
    } else {
        text.replace(from, to)
    };
    let file = to_file.replace("{dir}", dir);
    std::fs::write(&file, text).map_err(|e| format!("{file}: {e}"))
}

/// Runs the independent photon tracer: `what` is the mistake planted and the file.
fn other_map(repo: &Path, what: &[&str], dir: &str) -> Result<(), String> {
    use crate::other_mapper as om;
    let [mistake, file] = what else {
        return Err(format!(
            "{OTHER_MAPPER}: expected a mistake and a file, got {what:?}"
        ));
    };
    let options = om::PhotonOptions {
        emitted: 20_000,
        seed: 7,
        roulette: om::Roulette::Luminance,
        emission: om::Emission::Uniform,
        max_depth: u32::MAX,
        divide_by_survival: *mistake != "no-survival",
        power_scale: 1.0,
    };
    let scene = om::load(&repo.join("scenes/cornell.json"));
    let photons = om::trace_photons(&scene, &options);
    let file = file.replace("{dir}", dir);
    std::fs::write(&file, om::photons_csv(&photons, options.emitted))
        .map_err(|e| format!("{file}: {e}"))
}

/// Runs `job` from the repository root `repo` with its scratch files in `scratch`, and
/// copies what docs/ keeps to `docs` (created as needed).
pub fn run(job: &Job, repo: &Path, scratch: &Path, docs: &Path) -> Result<(), String> {
    let _ = std::fs::remove_dir_all(scratch);
    std::fs::create_dir_all(scratch).map_err(|e| e.to_string())?;
    let dir = scratch.to_string_lossy().to_string();
    let out = scratch.join("out.png").to_string_lossy().to_string();
    for command in job.before.iter().chain([&job.args]) {
        if command.first() == Some(&OTHER_MAPPER) {
            other_map(repo, &command[1..], &dir)?;
            continue;
        }
        if command.first() == Some(&EDIT_SCENE) {
            edit_scene(repo, &command[1..], &dir)?;
            continue;
        }
        let mut args = vec!["photonscope".to_string()];
        for a in command.iter() {
            let a = a.replace("{dir}", &dir).replace("{out}", &out);
            // Scene paths are relative to the repository.
            args.push(if a.starts_with("scenes/") {
                repo.join(&a).to_string_lossy().to_string()
            } else {
                a
            });
        }
        // Query prints its explanation; the pictures are what matters here. A failed
        // check (docs/check.md's worked example) still writes its figures.
        match photonscope::run_cli(&args) {
            Ok(()) | Err(photonscope::Error::CheckFailed(_)) => {}
            Err(e) => return Err(format!("{args:?}: {e}")),
        }
    }
    for (from, to) in job.copies {
        let to = docs.join(to);
        if let Some(parent) = to.parent() {
            std::fs::create_dir_all(parent).map_err(|e| e.to_string())?;
        }
        std::fs::copy(scratch.join(from), &to).map_err(|e| format!("{from}: {e}"))?;
    }
    Ok(())
}
