//! The flags every command that renders shares: the scene file, the settings' flags
//! (from the one table: those of the stages the command runs, src/cli/
//! command_settings.rs) and the run's own (threads, quiet, memory).

use super::Overrides;
use clap::Args;
use photonscope_core::error::Result;
use photonscope_core::load::load_scene_with;
use photonscope_core::scene::Scene;
use photonscope_core::settings::Settings;
use photonscope_core::settings_table::SettingValue;
use std::path::PathBuf;

/// The scene file and the flags that override its settings (those the command
/// reads). Each flag's default is the scene file's value, or, when the scene file does
/// not give one, the default documented in docs/scene-format.md (`--help` shows both).
#[derive(Debug, Args, Clone, Default)]
pub struct SceneArgs {
    /// Scene file (JSON, see docs/scene-format.md).
    #[arg(value_name = "SCENE")]
    pub scene: PathBuf,
    /// The settings' flags that were given.
    #[command(flatten)]
    pub overrides: Overrides,
    /// Worker threads [default: one per core]; results are identical for any number.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
    /// No progress bars and no summary.
    #[arg(short, long)]
    pub quiet: bool,
    /// Most memory the run may use, in bytes or with K, M, G (e.g. 2G); a run that
    /// needs more stops with exit code 2 before allocating it [default: the memory
    /// available, from /proc/meminfo].
    #[arg(long, value_name = "SIZE", value_parser = photonscope_core::budget::parse_size)]
    pub max_memory: Option<u64>,
}

impl SceneArgs {
    /// Loads the scene and applies the overrides.
    pub fn load(&self) -> Result<(Scene, Settings)> {
        let (scene, file_settings) = load_scene_with(&self.scene, self.budget().obj_limit())?;
        let settings = self.settings_over(&file_settings)?;
        Ok((scene, settings))
    }

    /// The settings these flags give on top of a scene file's `file` settings, checked:
    /// the one validation every command and the browser debugger's runs go through
    /// (each flag's own range is the table's; this checks what only the flags and the
    /// file together decide, such as the cache's pair of spacings).
    pub fn settings_over(&self, file: &Settings) -> Result<Settings> {
        let mut settings = file.clone();
        self.overrides.apply(&mut settings);
        let c = &settings.photons.cache;
        if c.min_spacing > c.max_spacing {
            let shown = |flag: &str, v: f32| match self.overrides.get(flag) {
                Some(SettingValue::Real(f)) => format!("{f} (--{flag})"),
                _ => format!("{v} (the scene's photons.{})", flag.replace('-', "_")),
            };
            return Err(photonscope_core::Error::input(format!(
                "the cache's smallest spacing {} is larger than its largest {}: the smallest must not exceed the largest (--cache-min-spacing, --cache-max-spacing)",
                shown("cache-min-spacing", c.min_spacing),
                shown("cache-max-spacing", c.max_spacing)
            )));
        }
        Ok(settings)
    }

    /// The memory budget (`--max-memory`, or what the system has available).
    pub fn budget(&self) -> photonscope_core::budget::Budget {
        photonscope_core::budget::Budget::new(self.max_memory)
    }

    /// The settings' flags as they would be typed, to print commands that replay a
    /// computation.
    pub fn to_flags(&self) -> String {
        self.overrides.to_flags()
    }

    /// Runs `f` on a thread pool of `--threads` workers (all cores by default).
    pub fn with_threads<T: Send>(&self, f: impl FnOnce() -> T + Send) -> Result<T> {
        Ok(photonscope_inspect::pool::pool(self.threads)?.install(f))
    }
}
