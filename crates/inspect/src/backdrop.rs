//! The render a figure draws its marks over. `explain --out` has no frame (it renders
//! the pixels it is asked about), so its pictures render each pixel they show again;
//! the server keeps its run's frame, which holds those very values (the frame is
//! `render_pixel` of every pixel), so its pictures read them instead of rendering the
//! whole image again for every click.

use photonscope_core::material::Rgb;
use photonscope_core::record::NoRecord;
use photonscope_core::render::{render_pixel, Context, Frame, PixelAnomalies, Scratch};

/// Where a figure's underlying render comes from.
#[derive(Clone, Copy)]
pub enum Backdrop<'a> {
    /// Each pixel rendered again with the context.
    Rendered,
    /// The run's frame, rendered with the same context.
    Frame(&'a Frame),
}

impl Backdrop<'_> {
    /// Pixel (`x`, `y`)'s radiance.
    pub fn radiance(&self, ctx: &Context, x: u32, y: u32) -> Rgb {
        match self {
            Backdrop::Frame(f) if x < f.width && y < f.height => {
                f.pixels[(y * f.width + x) as usize]
            }
            _ => render_pixel(
                ctx,
                x,
                y,
                &mut Scratch::default(),
                &mut PixelAnomalies::default(),
                &mut NoRecord,
            ),
        }
    }
}
