//! The frame around a plot, drawn from its [`FigureDescription`]: the title band, the
//! axes' ticks and the scale bar, the colour bar, the legend and the notes. Text sits on
//! a light margin, never over the data, in the sizes of the figure's [`FigureStyle`].

use super::canvas::{Canvas, Color, WHITE};
use super::describe::{Axes, ColourBar, FigureDescription, Mark};
use super::display::MarkKind;
use super::font::{line_height, text_width};
use super::style::{FigureStyle, SLIDE_MIN_PX};
use super::ticks::label;

/// The margin's background.
pub const PAPER: Color = Color::rgb(250, 250, 248);
/// Text and lines on the margin.
pub const INK: Color = Color::rgb(24, 24, 30);
/// Secondary text (subtitle, notes).
pub const MUTED: Color = Color::rgb(70, 70, 80);
/// The swatch background of legend entries: the plots' dark background.
const SWATCH_BG: Color = Color::rgb(12, 12, 16);

/// Type sizes and spacing, scaled with the plot so that a bigger picture keeps its look.
#[derive(Clone, Copy, Debug)]
pub struct Style {
    /// Title size in pixels.
    pub title: f32,
    /// Subtitle, legend and colour-bar label size.
    pub text: f32,
    /// Tick labels and notes.
    pub small: f32,
    /// Space between blocks.
    pub pad: f32,
}

impl Style {
    /// The style for a plot of `w` × `h` pixels: sizes for a 512-pixel plot, scaled up for
    /// larger ones. On screen ticks and notes are 16 pixels; on a slide
    /// ([`FigureStyle::Slide`]) they are 22, so 11 at half size.
    pub fn for_plot(w: u32, h: u32, style: FigureStyle) -> Style {
        let s = (w.max(h) as f32 / 512.0).clamp(1.0, 2.0);
        let (title, text, small, pad) = match style {
            FigureStyle::Screen => (24.0, 18.0, 16.0, 10.0),
            FigureStyle::Slide => (30.0, 24.0, SLIDE_MIN_PX, 12.0),
        };
        Style {
            title: title * s,
            text: text * s,
            small: small * s,
            pad: pad * s,
        }
    }
}

/// `text` broken into lines at spaces, none wider than `width` at `px` (a longer word stays whole).
pub fn wrap(text: &str, px: f32, width: f32) -> Vec<String> {
    let mut lines = Vec::new();
    for para in text.split('\n') {
        let mut line = String::new();
        for word in para.split(' ') {
            let candidate = if line.is_empty() {
                word.to_string()
            } else {
                format!("{line} {word}")
            };
            if !line.is_empty() && text_width(&candidate, px) > width {
                lines.push(std::mem::take(&mut line));
                line = word.to_string();
            } else {
                line = candidate;
            }
        }
        lines.push(line);
    }
    lines
}

/// Where the parts of a figure go.
struct Layout {
    style: Style,
    width: u32,
    height: u32,
    /// The plot's top-left corner.
    plot: (i32, i32),
    plot_size: (i32, i32),
    title: Vec<String>,
    subtitle: Vec<String>,
    bar_label: Vec<String>,
    right: f32,
    /// Legend rows: entries' indices and their x offsets.
    legend: Vec<Vec<(usize, f32)>>,
    /// Each legend entry's text, in lines: an entry wider than the figure is wrapped and
    /// has its row to itself.
    legend_lines: Vec<Vec<String>>,
    notes: Vec<String>,
    axes_bottom: f32,
}

fn layout(d: &FigureDescription, pw: u32, ph: u32, style: FigureStyle) -> Layout {
    let st = Style::for_plot(pw, ph, style);
    let pad = st.pad;
    let left = match &d.axes {
        Some(a) => {
            let tick_w = a
                .vertical
                .ticks
                .iter()
                .map(|&t| text_width(&label(t), st.small))
                .fold(0.0, f32::max);
            pad + text_width(&vertical_name(&a.vertical), st.text) + 8.0 + tick_w + 8.0
        }
        None => pad,
    };
    let right = match &d.colour_bar {
        Some(b) => {
            let tick_w = b
                .ticks
                .iter()
                .map(|&t| text_width(&label(t), st.small))
                .fold(0.0, f32::max);
            (st.text * 1.1 + 12.0 + tick_w + pad).max(st.text * 7.0)
        }
        None => pad,
    };
    let width = (left + pw as f32 + right).ceil();
    let inner = width - 2.0 * pad;
    let title = wrap(&d.title, st.title, inner);
    let subtitle = wrap(&d.subtitle, st.text, inner);
    let bar_label = d
        .colour_bar
        .as_ref()
        .map(|b| wrap(&format!("{} [{}]", b.label, b.unit), st.small, right - pad))
        .unwrap_or_default();
    let lh = |px: f32| line_height(px).ceil();
    let top = pad
        + title.len() as f32 * lh(st.title)
        + subtitle.len() as f32 * lh(st.text)
        + pad
        + bar_label.len() as f32 * lh(st.small);
    let axes_bottom = if d.axes.is_some() {
        6.0 + 2.0 * lh(st.small) + 4.0
    } else {
        0.0
    };
    // Legend: entries flow left to right and wrap; an entry too wide for one line is
    // itself wrapped, on a row of its own.
    let swatch = st.text;
    let legend_lines: Vec<Vec<String>> = d
        .legend
        .iter()
        .map(|e| wrap(&e.label, st.text, inner - swatch - 6.0))
        .collect();
    let mut legend: Vec<Vec<(usize, f32)>> = Vec::new();
    let mut x = 0.0;
    for (i, e) in d.legend.iter().enumerate() {
        let long = legend_lines[i].len() > 1;
        let w = swatch + 6.0 + text_width(&e.label, st.text) + 2.0 * pad;
        if legend.is_empty() || long || (x + w - 2.0 * pad > inner && x > 0.0) {
            legend.push(Vec::new());
            x = 0.0;
        }
        if let Some(r) = legend.last_mut() {
            r.push((i, x));
        }
        x = if long { inner + 2.0 * pad } else { x + w };
    }
    let row_lines = |row: &Vec<(usize, f32)>| {
        row.iter()
            .map(|&(i, _)| legend_lines[i].len())
            .max()
            .unwrap_or(1)
    };
    let legend_height: f32 = legend
        .iter()
        .map(|r| row_lines(r) as f32 * lh(st.text) + 4.0)
        .sum();
    let notes: Vec<String> = d
        .notes
        .iter()
        .flat_map(|n| wrap(n, st.small, inner))
        .collect();
    let bottom = axes_bottom + pad + legend_height + notes.len() as f32 * lh(st.small) + pad;
    Layout {
        style: st,
        width: width as u32,
        height: (top + ph as f32 + bottom).ceil() as u32,
        plot: (left.round() as i32, top.round() as i32),
        plot_size: (pw as i32, ph as i32),
        title,
        subtitle,
        bar_label,
        right,
        legend,
        legend_lines,
        notes,
        axes_bottom,
    }
}

/// The figure: `plot` framed by everything `d` says, and where the plot sits in it
/// (left, top, width, height).
pub fn frame(d: &FigureDescription, plot: &Canvas) -> Option<(Canvas, [u32; 4])> {
    let l = layout(d, plot.width(), plot.height(), plot.style());
    let mut c = Canvas::new(l.width, l.height, PAPER)?;
    let st = l.style;
    let lh = |px: f32| line_height(px).ceil();
    let mut y = st.pad;
    for t in &l.title {
        c.text(t, st.pad, y, st.title, INK);
        y += lh(st.title);
    }
    for t in &l.subtitle {
        c.text(t, st.pad, y, st.text, MUTED);
        y += lh(st.text);
    }
    c.blit(plot, l.plot.0, l.plot.1);
    let (px, py) = l.plot;
    let (pw, ph) = l.plot_size;
    c.polyline(
        &[
            (px as f32 - 0.5, py as f32 - 0.5),
            ((px + pw) as f32 + 0.5, py as f32 - 0.5),
            ((px + pw) as f32 + 0.5, (py + ph) as f32 + 0.5),
            (px as f32 - 0.5, (py + ph) as f32 + 0.5),
        ],
        true,
        1.0,
        INK,
    );
    if let Some(a) = &d.axes {
        axes(&mut c, &l, a);
    }
    if let Some(b) = &d.colour_bar {
        colour_bar(&mut c, &l, b);
    }
    legend(&mut c, &l, d);
    Some((c, [px as u32, py as u32, pw as u32, ph as u32]))
}

/// The vertical axis's name as drawn, with its arrow (the layout leaves room for it).
fn vertical_name(v: &super::describe::Axis) -> String {
    format!("{} ↑", v.name)
}

fn axes(c: &mut Canvas, l: &Layout, a: &Axes) {
    let st = l.style;
    let (px, py) = (l.plot.0 as f32, l.plot.1 as f32);
    let (pw, ph) = (l.plot_size.0 as f32, l.plot_size.1 as f32);
    // The view may fill only the left part of the plot (a panel beside it).
    let pw = a.width_px.map_or(pw, |w| (w as f32).min(pw));
    let h = &a.horizontal;
    let hx = |v: f64| px + ((v - h.min) / (h.max - h.min).max(1e-30)) as f32 * pw;
    for &t in &h.ticks {
        let x = hx(t);
        c.polyline(&[(x, py + ph), (x, py + ph + 6.0)], false, 1.0, INK);
        let s = label(t);
        c.text(
            &s,
            x - text_width(&s, st.small) / 2.0,
            py + ph + 7.0,
            st.small,
            INK,
        );
    }
    let name = format!("{} [{}] →", h.name, a.unit);
    let yname = py + ph + 7.0 + line_height(st.small).ceil();
    c.text(
        &name,
        px + pw / 2.0 - text_width(&name, st.small) / 2.0,
        yname,
        st.small,
        INK,
    );
    let v = &a.vertical;
    let vy = |t: f64| py + ph - ((t - v.min) / (v.max - v.min).max(1e-30)) as f32 * ph;
    for &t in &v.ticks {
        let y = vy(t);
        c.polyline(&[(px - 6.0, y), (px, y)], false, 1.0, INK);
        let s = label(t);
        c.text(
            &s,
            px - 8.0 - text_width(&s, st.small),
            y - line_height(st.small) / 2.0,
            st.small,
            INK,
        );
    }
    let vname = vertical_name(v);
    c.text(
        &vname,
        st.pad,
        py + ph / 2.0 - line_height(st.text) / 2.0,
        st.text,
        INK,
    );
    // The scale bar, bottom-left inside the plot, on a dark box.
    let len = (a.scale_bar / (h.max - h.min).max(1e-30)) as f32 * pw;
    let text = format!("{} {}", label(a.scale_bar), a.unit);
    let tw = text_width(&text, st.small);
    let bw = len.max(tw) + 12.0;
    let bh = line_height(st.small) + 14.0;
    let (bx, by) = (px + 8.0, py + ph - 8.0 - bh);
    c.rect(
        bx as i32,
        by as i32,
        bw.ceil() as i32,
        bh.ceil() as i32,
        Color(0, 0, 0, 190),
    );
    c.text(&text, bx + 6.0, by + 2.0, st.small, WHITE);
    let yb = by + bh - 6.0;
    c.polyline(&[(bx + 6.0, yb), (bx + 6.0 + len, yb)], false, 3.0, WHITE);
    for x in [bx + 6.0, bx + 6.0 + len] {
        c.polyline(&[(x, yb - 4.0), (x, yb + 3.0)], false, 1.5, WHITE);
    }
}

fn colour_bar(c: &mut Canvas, l: &Layout, b: &ColourBar) {
    let st = l.style;
    let lh = |px: f32| line_height(px).ceil();
    let x0 = l.plot.0 + l.plot_size.0 + st.pad as i32;
    let mut y = l.plot.1 as f32 - l.bar_label.len() as f32 * lh(st.small) - 4.0;
    for t in &l.bar_label {
        c.text(t, x0 as f32, y, st.small, INK);
        y += lh(st.small);
    }
    let bw = (st.text * 1.1) as i32;
    let (top, bottom) = (l.plot.1 + 8, l.plot.1 + l.plot_size.1 - 8);
    let span = (bottom - top - 1).max(1);
    c.raster(
        &format!("colour bar, {} {}", b.palette.name(), b.scale.name()),
        (x0, top, bw, bottom - top),
        |c| {
            for yy in top..bottom {
                let t = (bottom - 1 - yy) as f32 / span as f32;
                c.rect(x0, yy, bw, 1, b.palette.at(t));
            }
        },
    );
    c.polyline(
        &[
            (x0 as f32 - 0.5, top as f32 - 0.5),
            ((x0 + bw) as f32 + 0.5, top as f32 - 0.5),
            ((x0 + bw) as f32 + 0.5, bottom as f32 + 0.5),
            (x0 as f32 - 0.5, bottom as f32 + 0.5),
        ],
        true,
        1.0,
        INK,
    );
    let at = |t: f64| bottom as f32 - 0.5 - b.scale.t(t, b.min, b.max) * span as f32;
    let xr = (x0 + bw) as f32;
    // Labels: the bar's two ends always, then each tick whose label would not touch one
    // already kept (its mark stays). A range's end can sit just past a round tick (100
    // beside a top of 109), and two labels a few pixels apart read as one number.
    let gap = line_height(st.small);
    let n = b.ticks.len();
    let order = (0..n)
        .filter(|&i| i == 0 || i + 1 == n)
        .chain(1..n.saturating_sub(1));
    let mut kept = vec![false; n];
    let mut placed: Vec<f32> = Vec::new();
    for i in order {
        let yy = at(b.ticks[i]);
        if placed.iter().all(|&d| (d - yy).abs() >= gap) {
            kept[i] = true;
            placed.push(yy);
        }
    }
    // Mark and label tick by tick, bottom to top, as before: a display list changes
    // only where a label is left out.
    for (&t, &keep) in b.ticks.iter().zip(&kept) {
        let yy = at(t);
        c.polyline(&[(xr, yy), (xr + 5.0, yy)], false, 1.0, INK);
        if keep {
            c.text(&label(t), xr + 8.0, yy - gap / 2.0, st.small, INK);
        }
    }
}

fn legend(c: &mut Canvas, l: &Layout, d: &FigureDescription) {
    let st = l.style;
    let lh = |px: f32| line_height(px).ceil();
    let mut y = (l.plot.1 + l.plot_size.1) as f32 + l.axes_bottom + st.pad;
    let sw = st.text.round() as i32;
    for row in &l.legend {
        let mut lines = 1;
        for &(i, dx) in row {
            let e = &d.legend[i];
            let x = (st.pad + dx).round() as i32;
            let yi = (y + (lh(st.text) - sw as f32) / 2.0).round() as i32;
            swatch(c, x, yi, sw, e.colour, e.mark);
            for (k, line) in l.legend_lines[i].iter().enumerate() {
                c.text(
                    line,
                    (x + sw + 6) as f32,
                    y + k as f32 * lh(st.text),
                    st.text,
                    INK,
                );
            }
            lines = lines.max(l.legend_lines[i].len());
        }
        y += lines as f32 * lh(st.text) + 4.0;
    }
    for n in &l.notes {
        c.text(n, st.pad, y, st.small, MUTED);
        y += lh(st.small);
    }
    let _ = l.right;
}

/// A legend swatch: the mark as the plot draws it, on the plot's dark background.
fn swatch(c: &mut Canvas, x: i32, y: i32, s: i32, colour: Color, mark: Mark) {
    match mark {
        Mark::Area => c.rect(x, y, s, s, colour),
        Mark::Line => {
            c.rect(x, y, s, s, SWATCH_BG);
            let m = y as f32 + s as f32 / 2.0;
            c.polyline(
                &[(x as f32 + 1.0, m), ((x + s) as f32 - 1.0, m)],
                false,
                3.0,
                colour,
            );
        }
        Mark::Marker(k) => {
            c.rect(x, y, s, s, SWATCH_BG);
            let r = match k {
                MarkKind::Pixel => 1,
                _ => (s / 3).max(2),
            };
            let kind = if k == MarkKind::Pixel {
                MarkKind::Square
            } else {
                k
            };
            c.mark(kind, x + s / 2, y + s / 2, r, colour);
        }
    }
}
