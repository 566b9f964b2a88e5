//! `photonscope export`: the scene for pbrt-v4 or Mitsuba 3.

use crate::cli::{ExportArgs, ExportTarget};
use crate::export::{Format, Options};
use photonscope_core::error::Result;

/// Runs `photonscope export`.
pub fn export(a: &ExportArgs) -> Result<()> {
    // The scene file is read once, as every command reads it (a byte-order mark
    // skipped), and the objects are taken from that same text.
    let source = photonscope_core::load::read_scene_source(&a.scene)?;
    let (scene, mut settings) = photonscope_core::load::parse_scene(&a.scene, &source)?;
    a.overrides.apply(&mut settings);
    let opts = Options {
        format: match a.to {
            ExportTarget::PbrtV4 => Format::PbrtV4,
            ExportTarget::Mitsuba3 => Format::Mitsuba3,
        },
        spp: a.spp,
        strict: a.strict,
    };
    let lines = crate::export::export(&a.scene, &source, &scene, &settings, &a.out, opts)?;
    for l in lines {
        println!("{l}");
    }
    Ok(())
}
