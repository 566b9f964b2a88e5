//! Which settings' flags each subcommand takes: the stages of the pipeline it runs
//! (each setting's [`Stage`] is a column of the settings table), grouped under the
//! headings its `--help` shows them under. A subcommand takes no flag of a stage it
//! does not run, so clap refuses it ("unexpected argument") and `--help` lists only
//! what the command reads. Decided from what each command's code reads (src/commands/):
//!
//! - `render`, `dump`, `explain`, `serve`, `snapshot` and `check` run (or, for `check`,
//!   render as the reference) the whole method, and read every stage.
//! - `trace` follows photons of the passes: it reads the photon passes' settings
//!   (counts, seed, the method that picks the maps). With `--out` it also renders the
//!   scene for trace-render.png, as `dump` does, which reads every other stage.
//! - `query` searches the maps (the passes' and the searches' settings). With
//!   `--pixel` it follows the pixel's first camera sample to its diffuse hit, which
//!   reads the image, samples, depth and final-gather settings (whether final
//!   gathering goes through the irradiance cache is said in its header) and, under
//!   `--method sppm`, SPPM's, whose search it shows; it never reads direct light, the
//!   cache's records (it searches without a cache) or the exposure.
//! - `export` writes the image's size and the depth into the other renderer's scene.

use photonscope_core::settings_table::{SettingSpec, Stage};

/// One group of a subcommand's settings' flags: the stages whose flags it holds, and
/// the heading of `--help` they are listed under.
#[derive(Clone, Copy, Debug)]
pub struct Group {
    /// The help's heading over the group's flags.
    pub heading: &'static str,
    /// The stages whose settings' flags the group holds.
    pub stages: &'static [Stage],
}

/// The heading of a command that reads every setting its flags give.
pub const SCENE_HEADING: &str = "Scene settings (each overrides the scene file)";

/// Every stage under the one heading.
const EVERY: &[Group] = &[Group {
    heading: SCENE_HEADING,
    stages: &Stage::ALL,
}];

/// Each subcommand (as clap names it) with its groups, in the order `--help` lists them.
pub const COMMANDS: &[(&str, &[Group])] = &[
    ("render", EVERY),
    ("dump", EVERY),
    ("explain", EVERY),
    (
        "trace",
        &[
            Group {
                heading: "Photon settings (each overrides the scene file)",
                stages: &[Stage::Photons],
            },
            Group {
                heading: "Render settings, read with --out to render trace-render.png (each overrides the scene file)",
                stages: &[
                    Stage::Gather,
                    Stage::Image,
                    Stage::Samples,
                    Stage::Depth,
                    Stage::Direct,
                    Stage::FinalGather,
                    Stage::Cache,
                    Stage::Sppm,
                    Stage::Output,
                ],
            },
        ],
    ),
    (
        "query",
        &[
            Group {
                heading: "Search settings (each overrides the scene file)",
                stages: &[Stage::Photons, Stage::Gather],
            },
            Group {
                heading: "Pixel settings, read with --pixel to find its diffuse hit (each overrides the scene file)",
                stages: &[
                    Stage::Image,
                    Stage::Samples,
                    Stage::Depth,
                    Stage::FinalGather,
                    Stage::Sppm,
                ],
            },
        ],
    ),
    ("serve", EVERY),
    ("check", EVERY),
    (
        "export",
        &[Group {
            heading: SCENE_HEADING,
            stages: &[Stage::Image, Stage::Depth],
        }],
    ),
    ("snapshot", EVERY),
];

/// The groups of the subcommand `command`; every stage under one heading for a name
/// the table does not list (a command built outside [`super::Cli`], as the unit tests
/// build one).
pub fn groups(command: &str) -> &'static [Group] {
    COMMANDS
        .iter()
        .find(|(name, _)| *name == command)
        .map_or(EVERY, |(_, groups)| groups)
}

/// The heading `command` lists `spec`'s flag under, `None` when it does not take it.
pub fn heading(command: &str, spec: &SettingSpec) -> Option<&'static str> {
    groups(command)
        .iter()
        .find(|g| g.stages.contains(&spec.stage))
        .map(|g| g.heading)
}
