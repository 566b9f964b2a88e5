//! `photonscope export`: the scene for pbrt-v4 or Mitsuba 3.

use crate::cli::ExportArgs;
use photonscope_core::error::Result;

/// Runs `photonscope export`.
pub fn export(a: &ExportArgs) -> Result<()> {
    let (scene, settings) = photonscope_core::load::load_scene(&a.scene)?;
    let lines = crate::export::export(&a.scene, &scene, &settings, a.to, &a.out, a.spp, a.strict)?;
    for l in lines {
        println!("{l}");
    }
    println!("wrote {}", a.out.display());
    Ok(())
}
