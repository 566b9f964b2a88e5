//! The camera view that the overlays draw on: the dimmed render, enlarged for small
//! images so that labels stay legible.

use super::Run;
use glam::Vec3;
use photonscope_core::error::{Error, Result};
use photonscope_figure::{Canvas, BLACK};

/// Brightness of the render under an overlay.
const DIM: f32 = 0.35;

/// The render, dimmed and scaled, with the camera projection at that scale.
pub struct View {
    scale: u32,
    width: u32,
    height: u32,
    background: Vec<u8>,
    /// Whether the view is a dimmed render (false for heatmaps' plain background).
    camera: photonscope_core::camera::Camera,
}

impl View {
    /// The view of `run`'s camera.
    pub fn new(run: &Run) -> Self {
        let (w, h) = (run.frame.width, run.frame.height);
        // At least `render::MIN_VIEW_SIDE` pixels on the longer side.
        let scale = photonscope_core::render::view_scale(w, h);
        let src = run.frame.to_srgb8(run.settings.render.exposure);
        let (sw, sh) = (w * scale, h * scale);
        let mut background = Vec::with_capacity((sw * sh * 3) as usize);
        for y in 0..sh {
            for x in 0..sw {
                let i = (((y / scale) * w + x / scale) * 3) as usize;
                background.extend_from_slice(&src[i..i + 3]);
            }
        }
        View {
            scale,
            width: w,
            height: h,
            background,
            camera: run.scene.camera.clone(),
        }
    }

    /// Pixels of the overlay per pixel of the render.
    pub fn scale(&self) -> u32 {
        self.scale
    }

    /// A canvas holding the dimmed render.
    pub fn canvas(&self) -> Result<Canvas> {
        let mut c = self.blank()?;
        c.put_rgb8(&self.background, DIM);
        Ok(c)
    }

    /// A dark canvas of the view's size.
    pub fn blank(&self) -> Result<Canvas> {
        Canvas::new(self.width * self.scale, self.height * self.scale, BLACK).ok_or_else(|| {
            Error::input(format!(
                "an overlay of {}x{} pixels cannot be made",
                self.width * self.scale,
                self.height * self.scale
            ))
        })
    }

    /// Where `p` lands on the overlay, and its distance along the view; `None` behind the eye.
    pub fn project(&self, p: Vec3) -> Option<(f32, f32, f32)> {
        let (x, y, z) = self.camera.project(p, self.width, self.height)?;
        Some((x * self.scale as f32, y * self.scale as f32, z))
    }
}
