//! The figures' type style: `screen` (the default, sized for a monitor or a page at full
//! size) or `slide` (every text at least [`SLIDE_MIN_PX`] pixels, so that it is still 11
//! pixels high when the picture is shown at half its size on a slide).
//!
//! The style is ambient, like a plotting library's style context: a command sets it
//! around the figures it makes ([`with_style`]), and every [`super::Canvas`] made inside
//! takes it, so no figure builder needs a parameter for it. It is per thread: a pool's
//! workers are started in the style of the thread that made the pool
//! ([`set_thread_style`] in photonscope's pool builder), and code that hands figures to
//! threads of another pool passes [`current`] on and sets it there.

use std::cell::Cell;

/// The smallest text a slide figure has, in picture pixels: 11 pixels at half size.
pub const SLIDE_MIN_PX: f32 = 22.0;

/// How big the figures' type is.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum FigureStyle {
    /// Sizes for reading at full size: ticks and notes 16 px, in-plot labels 13–15 px.
    #[default]
    Screen,
    /// Sizes for a slide: every text at least 22 px, titles 30 px.
    Slide,
}

impl FigureStyle {
    /// Every style, in the order `--help` lists them.
    pub const ALL: [FigureStyle; 2] = [FigureStyle::Screen, FigureStyle::Slide];

    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            FigureStyle::Screen => "screen",
            FigureStyle::Slide => "slide",
        }
    }

    /// One line of help for `--style`.
    pub fn help(self) -> &'static str {
        match self {
            FigureStyle::Screen => "type sized for reading the picture at full size",
            FigureStyle::Slide => {
                "every text at least 22 px: 11 px when the picture is shown at half size"
            }
        }
    }

    /// The style named `name`, if one is.
    pub fn parse(name: &str) -> Option<FigureStyle> {
        FigureStyle::ALL.into_iter().find(|s| s.name() == name)
    }

    /// The size at which text a figure asks for at `px` pixels is set: `px` on screen,
    /// at least `SLIDE_MIN_PX` on a slide.
    pub fn type_px(self, px: f32) -> f32 {
        match self {
            FigureStyle::Screen => px,
            FigureStyle::Slide => px.max(SLIDE_MIN_PX),
        }
    }

    /// A length laid out around text (a margin, a label's offset) that the figure asks
    /// for at `len` pixels: scaled as the type of `px` pixels is scaled.
    pub fn space(self, len: f32, px: f32) -> f32 {
        len * self.type_px(px) / px
    }
}

thread_local! {
    static CURRENT: Cell<FigureStyle> = const { Cell::new(FigureStyle::Screen) };
}

/// The style figures made on this thread take now.
pub fn current() -> FigureStyle {
    CURRENT.with(Cell::get)
}

/// Sets the style of this thread for good: for a pool's worker threads when they
/// start (their work cannot be wrapped in [`with_style`]).
pub fn set_thread_style(style: FigureStyle) {
    CURRENT.with(|c| c.set(style));
}

/// Runs `f` with figures made on this thread in `style`, then restores the style before
/// (also when `f` panics).
pub fn with_style<T>(style: FigureStyle, f: impl FnOnce() -> T) -> T {
    struct Restore(FigureStyle);
    impl Drop for Restore {
        fn drop(&mut self) {
            CURRENT.with(|c| c.set(self.0));
        }
    }
    let _restore = Restore(CURRENT.with(|c| c.replace(style)));
    f()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_slide_sets_every_text_at_least_the_minimum_and_screen_changes_nothing() {
        for px in [8.0, 13.0, 15.0, 22.0, 30.0] {
            assert_eq!(FigureStyle::Screen.type_px(px), px);
            assert_eq!(FigureStyle::Slide.type_px(px), px.max(22.0));
        }
        assert_eq!(FigureStyle::Slide.space(10.0, 11.0), 20.0);
    }

    #[test]
    fn the_style_is_scoped_and_restored() {
        assert_eq!(current(), FigureStyle::Screen);
        let inner = with_style(FigureStyle::Slide, || {
            let nested = with_style(FigureStyle::Screen, current);
            (current(), nested)
        });
        assert_eq!(inner, (FigureStyle::Slide, FigureStyle::Screen));
        assert_eq!(current(), FigureStyle::Screen);
        let caught = std::panic::catch_unwind(|| with_style(FigureStyle::Slide, || panic!()));
        assert!(caught.is_err());
        assert_eq!(current(), FigureStyle::Screen);
    }

    #[test]
    fn names_round_trip() {
        for s in FigureStyle::ALL {
            assert_eq!(FigureStyle::parse(s.name()), Some(s));
        }
        assert_eq!(FigureStyle::parse("poster"), None);
    }
}
