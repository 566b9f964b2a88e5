//! The one way photonscope makes its thread pool: `--threads` workers, or one per core.

use crate::error::{Error, Result};

/// A pool of `threads` workers (one per core when `None`). Its workers draw figures in
/// the figure style of the thread that made the pool (`crate::figure::style`), so a
/// command's `--style` holds for whatever its pool draws.
pub fn pool(threads: Option<u32>) -> Result<rayon::ThreadPool> {
    let style = crate::figure::style::current();
    let mut b = rayon::ThreadPoolBuilder::new()
        .start_handler(move |_| crate::figure::style::set_thread_style(style));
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
    use crate::figure::{with_style, FigureStyle};

    #[test]
    fn a_pools_workers_draw_in_the_style_of_the_thread_that_made_it() {
        let p = with_style(FigureStyle::Slide, || pool(Some(2))).unwrap();
        // Outside the scope now: the workers keep the style the pool was made in.
        let (a, b) =
            p.install(|| rayon::join(crate::figure::style::current, crate::figure::style::current));
        assert_eq!((a, b), (FigureStyle::Slide, FigureStyle::Slide));
        let screen = pool(Some(2)).unwrap();
        assert_eq!(
            screen.install(crate::figure::style::current),
            FigureStyle::Screen
        );
    }
}
