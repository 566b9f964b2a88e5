//! The display list: what a canvas drew, where and in which colour, as text that a
//! snapshot test can diff. Data marks of the same kind, size and colour drawn one after
//! another are kept as one entry with their count and bounding box, so a picture of
//! 30,000 photons is a few lines, and a change of a legend, a tick or a colour is one.

use super::color::Color;
use std::fmt::Write;

/// The shape of a data mark.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MarkKind {
    /// One pixel.
    Pixel,
    /// A filled disc.
    Dot,
    /// A diagonal cross.
    Cross,
    /// A filled square.
    Square,
    /// A circle outline.
    Ring,
}

impl MarkKind {
    /// Every kind (a new kind must be added here and to [`MarkKind::name`]'s match).
    pub const ALL: [MarkKind; 5] = [
        MarkKind::Pixel,
        MarkKind::Dot,
        MarkKind::Cross,
        MarkKind::Square,
        MarkKind::Ring,
    ];

    /// Its name in the display list and in the figure descriptions.
    pub fn name(self) -> &'static str {
        match self {
            MarkKind::Pixel => "pixel",
            MarkKind::Dot => "dot",
            MarkKind::Cross => "cross",
            MarkKind::Square => "square",
            MarkKind::Ring => "ring",
        }
    }
}

/// One drawing primitive.
#[derive(Clone, Debug, PartialEq)]
pub enum Prim {
    /// A filled rectangle.
    Rect {
        /// Left.
        x: i32,
        /// Top.
        y: i32,
        /// Width.
        w: i32,
        /// Height.
        h: i32,
        /// Fill.
        colour: Color,
    },
    /// A stroked polyline.
    Line {
        /// Vertices in pixels.
        points: Vec<(f32, f32)>,
        /// Closed into a polygon.
        closed: bool,
        /// Stroke width.
        width: f32,
        /// Colour.
        colour: Color,
    },
    /// A line of text.
    Text {
        /// Left.
        x: i32,
        /// Top of the line.
        y: i32,
        /// Size in pixels.
        px: f32,
        /// Colour.
        colour: Color,
        /// The text.
        text: String,
    },
    /// A run of data marks.
    Marks {
        /// Shape.
        kind: MarkKind,
        /// Size in pixels.
        r: i32,
        /// Colour.
        colour: Color,
        /// How many.
        count: usize,
        /// Bounding box of their centres: min x, min y, max x, max y.
        bbox: (i32, i32, i32, i32),
    },
    /// An image or heatmap drawn pixel by pixel, recorded as one entry.
    Raster {
        /// Left.
        x: i32,
        /// Top.
        y: i32,
        /// Width.
        w: i32,
        /// Height.
        h: i32,
        /// What it shows.
        what: String,
    },
}

/// The primitives of a drawing, in drawing order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DisplayList {
    /// Primitives.
    pub prims: Vec<Prim>,
}

impl DisplayList {
    /// Appends a primitive.
    pub fn push(&mut self, p: Prim) {
        self.prims.push(p);
    }

    /// Records a mark at (`x`, `y`), merged into the previous entry when it is a run of the
    /// same kind, size and colour.
    pub fn mark(&mut self, kind: MarkKind, r: i32, colour: Color, x: i32, y: i32) {
        if let Some(Prim::Marks {
            kind: k,
            r: rr,
            colour: c,
            count,
            bbox,
        }) = self.prims.last_mut()
        {
            if *k == kind && *rr == r && *c == colour {
                *count += 1;
                *bbox = (bbox.0.min(x), bbox.1.min(y), bbox.2.max(x), bbox.3.max(y));
                return;
            }
        }
        self.prims.push(Prim::Marks {
            kind,
            r,
            colour,
            count: 1,
            bbox: (x, y, x, y),
        });
    }

    /// Appends `other`'s primitives moved by (`dx`, `dy`).
    pub fn append_moved(&mut self, other: &DisplayList, dx: i32, dy: i32) {
        let (fx, fy) = (dx as f32, dy as f32);
        for p in &other.prims {
            let mut p = p.clone();
            match &mut p {
                Prim::Rect { x, y, .. } | Prim::Text { x, y, .. } | Prim::Raster { x, y, .. } => {
                    *x += dx;
                    *y += dy;
                }
                Prim::Line { points, .. } => {
                    for q in points.iter_mut() {
                        q.0 += fx;
                        q.1 += fy;
                    }
                }
                Prim::Marks { bbox, .. } => {
                    *bbox = (bbox.0 + dx, bbox.1 + dy, bbox.2 + dx, bbox.3 + dy);
                }
            }
            self.prims.push(p);
        }
    }

    /// One line per primitive; coordinates in whole pixels (tenths for line vertices).
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        let f = |v: f32| format!("{:.1}", (v * 10.0).round() / 10.0);
        for p in &self.prims {
            let _ = match p {
                Prim::Rect { x, y, w, h, colour } => {
                    writeln!(s, "rect ({x},{y}) {w}x{h} {}", colour.hex())
                }
                Prim::Line {
                    points,
                    closed,
                    width,
                    colour,
                } => {
                    let pts: Vec<String> = if points.len() > 6 {
                        let (lo, hi) = bbox_f(points);
                        vec![format!(
                            "{} points in ({},{})..({},{})",
                            points.len(),
                            f(lo.0),
                            f(lo.1),
                            f(hi.0),
                            f(hi.1)
                        )]
                    } else {
                        points
                            .iter()
                            .map(|q| format!("({},{})", f(q.0), f(q.1)))
                            .collect()
                    };
                    writeln!(
                        s,
                        "{} {} w{} {}",
                        if *closed { "polygon" } else { "line" },
                        pts.join(" "),
                        f(*width),
                        colour.hex()
                    )
                }
                Prim::Text {
                    x,
                    y,
                    px,
                    colour,
                    text,
                } => writeln!(s, "text ({x},{y}) {}px {} {text:?}", f(*px), colour.hex()),
                Prim::Marks {
                    kind,
                    r,
                    colour,
                    count,
                    bbox,
                } => writeln!(
                    s,
                    "{count} x {} r{r} {} in ({},{})..({},{})",
                    kind.name(),
                    colour.hex(),
                    bbox.0,
                    bbox.1,
                    bbox.2,
                    bbox.3
                ),
                Prim::Raster { x, y, w, h, what } => {
                    writeln!(s, "raster ({x},{y}) {w}x{h} {what}")
                }
            };
        }
        s
    }
}

fn bbox_f(points: &[(f32, f32)]) -> ((f32, f32), (f32, f32)) {
    points.iter().fold(
        (
            (f32::INFINITY, f32::INFINITY),
            (f32::NEG_INFINITY, f32::NEG_INFINITY),
        ),
        |(lo, hi), q| {
            (
                (lo.0.min(q.0), lo.1.min(q.1)),
                (hi.0.max(q.0), hi.1.max(q.1)),
            )
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn marks_of_one_kind_merge_and_others_do_not() {
        let mut l = DisplayList::default();
        let c = Color::rgb(1, 2, 3);
        l.mark(MarkKind::Dot, 2, c, 5, 5);
        l.mark(MarkKind::Dot, 2, c, 1, 9);
        l.mark(MarkKind::Cross, 2, c, 0, 0);
        assert_eq!(
            l.to_text(),
            "2 x dot r2 #010203 in (1,5)..(5,9)\n1 x cross r2 #010203 in (0,0)..(0,0)\n"
        );
    }
}
