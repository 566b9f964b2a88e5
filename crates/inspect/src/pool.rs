//! The one way photonscope makes its thread pool: `--threads` workers, or one per core.

use photonscope_core::error::{Error, Result};

/// A pool of `threads` workers (one per core when `None`). Its workers draw figures in
/// the figure style of the thread that made the pool (`photonscope_figure::style`), so a
/// command's `--style` holds for whatever its pool draws.
pub fn pool(threads: Option<u32>) -> Result<rayon::ThreadPool> {
    let style = photonscope_figure::style::current();
    let mut b = rayon::ThreadPoolBuilder::new()
        .start_handler(move |_| photonscope_figure::style::set_thread_style(style));
    if let Some(t) = threads {
        b = b.num_threads(t as usize);
    }
    b.build().map_err(|e| {
        Error::input(format!(
            "cannot start {} threads: {e}",
            threads.unwrap_or(0)
        ))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use photonscope_figure::{with_style, FigureStyle};

    #[test]
    fn a_pools_workers_draw_in_the_style_of_the_thread_that_made_it() {
        let p = with_style(FigureStyle::Slide, || pool(Some(2))).unwrap();
        // Outside the scope now: the workers keep the style the pool was made in.
        let (a, b) = p.install(|| {
            rayon::join(
                photonscope_figure::style::current,
                photonscope_figure::style::current,
            )
        });
        assert_eq!((a, b), (FigureStyle::Slide, FigureStyle::Slide));
        let screen = pool(Some(2)).unwrap();
        assert_eq!(
            screen.install(photonscope_figure::style::current),
            FigureStyle::Screen
        );
    }
}
