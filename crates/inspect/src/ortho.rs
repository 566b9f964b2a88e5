//! An orthographic plot of a box of the scene, looking along one coordinate axis: the
//! classic kd-tree picture. It maps scene coordinates to plot pixels and says, as
//! [`Axes`], which coordinates the plot's edges stand for.

use glam::Vec3;
use photonscope_core::error::{Error, Result};
use photonscope_core::geometry::Aabb;
use photonscope_core::photon::NodeInfo;
use photonscope_figure::{Axes, Axis, Canvas, Color, MarkKind, BLACK};

/// The unit of the scene's coordinates (scene files carry no unit; the shipped scenes are in millimetres).
pub const SCENE_UNIT: &str = "scene units";

/// The axis names.
pub const AXIS_NAMES: [&str; 3] = ["x", "y", "z"];

/// An orthographic plot of a box, looking along the axis other than `a` and `b`.
pub struct Ortho {
    /// The plot's canvas (framed later by [`photonscope_figure::Figure::new`]).
    pub canvas: Canvas,
    /// The box shown, with a small margin around the box asked for.
    bounds: Aabb,
    a: usize,
    b: usize,
    k: f32,
}

impl Ortho {
    /// A view of `bounds` along axes `a` (to the right) and `b` (upwards), 512 pixels on
    /// its longer side, with 4 % of room around the box.
    pub fn new(bounds: Aabb, a: usize, b: usize) -> Result<Self> {
        Self::with_size(bounds, a, b, 512)
    }

    /// The same with `size` pixels on the longer side.
    pub fn with_size(bounds: Aabb, a: usize, b: usize, size: u32) -> Result<Self> {
        let ext = bounds.extent();
        let room = 0.04 * ext[a].max(ext[b]).max(1e-6);
        let mut padded = bounds;
        for i in [a, b] {
            padded.min[i] -= room;
            padded.max[i] += room;
        }
        let ext = padded.extent();
        let (ea, eb) = (ext[a].max(1e-6), ext[b].max(1e-6));
        let k = size as f32 / ea.max(eb);
        let (w, h) = (
            (ea * k).round().max(1.0) as u32,
            (eb * k).round().max(1.0) as u32,
        );
        let canvas = Canvas::new(w, h, BLACK)
            .ok_or_else(|| Error::input("the orthographic view has no size"))?;
        Ok(Ortho {
            canvas,
            bounds: padded,
            a,
            b,
            k,
        })
    }

    /// The axis to the right and the axis upwards.
    pub fn axis_pair(&self) -> (usize, usize) {
        (self.a, self.b)
    }

    /// Picture coordinates of `p` (image y grows downwards, axis b upwards).
    pub fn to(&self, p: Vec3) -> (f32, f32) {
        let h = self.canvas.height() as f32;
        (
            (p[self.a] - self.bounds.min[self.a]) * self.k,
            h - (p[self.b] - self.bounds.min[self.b]) * self.k,
        )
    }

    /// Length `d` in scene units, in pixels.
    pub fn scale(&self, d: f32) -> f32 {
        d * self.k
    }

    /// The axes for the figure's description: scene coordinates at the plot's edges.
    pub fn axes(&self) -> Axes {
        let (a, b) = (self.a, self.b);
        let w = self.canvas.width() as f32 / self.k;
        let h = self.canvas.height() as f32 / self.k;
        let (x0, y0) = (self.bounds.min[a], self.bounds.min[b]);
        Axes::new(
            Axis::new(AXIS_NAMES[a], x0 as f64, (x0 + w) as f64),
            Axis::new(AXIS_NAMES[b], y0 as f64, (y0 + h) as f64),
            SCENE_UNIT,
        )
    }

    /// Draws a photon as one pixel.
    pub fn photon(&mut self, p: Vec3, c: Color) {
        let (x, y) = self.to(p);
        self.canvas.mark(MarkKind::Pixel, x as i32, y as i32, 0, c);
    }

    /// The outline of box `cell` as seen in this view.
    pub fn cell(&mut self, cell: &Aabb, width: f32, c: Color) {
        let (x0, y0) = self.to(cell.min);
        let (x1, y1) = self.to(cell.max);
        self.canvas
            .polyline(&[(x0, y0), (x1, y0), (x1, y1), (x0, y1)], true, width, c);
    }

    /// Fills box `cell` as seen in this view.
    pub fn fill_cell(&mut self, cell: &Aabb, c: Color) {
        let (x0, y0) = self.to(cell.min);
        let (x1, y1) = self.to(cell.max);
        let (xa, xb) = (x0.min(x1) as i32, x0.max(x1).ceil() as i32);
        let (ya, yb) = (y0.min(y1) as i32, y0.max(y1).ceil() as i32);
        self.canvas
            .rect(xa, ya, (xb - xa).max(1), (yb - ya).max(1), c);
    }

    /// The ends of the splitting line of `n` inside its cell, if its plane is not
    /// parallel to the view.
    pub fn split_line(&self, n: &NodeInfo) -> Option<((f32, f32), (f32, f32))> {
        let ax = n.axis.map(|x| x as usize)?;
        if ax != self.a && ax != self.b {
            return None;
        }
        let other = if ax == self.a { self.b } else { self.a };
        let (mut p0, mut p1) = (Vec3::ZERO, Vec3::ZERO);
        p0[ax] = n.split;
        p1[ax] = n.split;
        p0[other] = n.cell.min[other];
        p1[other] = n.cell.max[other];
        Some((self.to(p0), self.to(p1)))
    }

    /// The splitting line of `n` inside its cell, if its plane is not parallel to the view.
    pub fn split(&mut self, n: &NodeInfo, width: f32, c: Color) {
        if let Some((q0, q1)) = self.split_line(n) {
            self.canvas.polyline(&[q0, q1], false, width, c);
        }
    }
}
