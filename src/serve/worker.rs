//! The one thread that runs the pipeline for the browser debugger.
//!
//! Runs asked for over HTTP are not given a thread each: a request puts its run into a
//! single slot and returns at once. The worker takes the slot's run when it is free;
//! a run put into the slot while another waits there replaces it (latest wins: the
//! replaced one is told so through `on_replaced` and never starts). The caller cancels
//! the run in progress itself (through its job's flag, which every stage of the
//! pipeline reads), so a new request gets the worker within about a second whatever
//! the old run was doing. However many requests arrive, the server holds one worker
//! thread and at most one waiting run.

use std::sync::{Arc, Condvar, Mutex};

/// The slot and whether the worker should end.
struct Slot<T> {
    waiting: Option<T>,
    closed: bool,
}

/// A single worker thread with a one-run queue where the latest request wins.
pub struct Worker<T> {
    slot: Mutex<Slot<T>>,
    ready: Condvar,
}

impl<T: Send + 'static> Worker<T> {
    /// Starts the worker thread, which calls `run` on each run it takes, one at a time.
    /// A panic inside `run` ends that run only (`run` is expected to report it); the
    /// worker goes on with the next.
    pub fn spawn(run: impl Fn(T) + Send + 'static) -> std::io::Result<Arc<Self>> {
        let w = Arc::new(Worker {
            slot: Mutex::new(Slot {
                waiting: None,
                closed: false,
            }),
            ready: Condvar::new(),
        });
        let me = w.clone();
        std::thread::Builder::new()
            .name("photonscope-run".into())
            .spawn(move || {
                while let Some(t) = me.next() {
                    run(t);
                }
            })?;
        Ok(w)
    }

    /// Waits for the next run; `None` once the worker is closed.
    fn next(&self) -> Option<T> {
        let mut s = self.slot.lock().unwrap_or_else(|e| e.into_inner());
        loop {
            if s.closed {
                return None;
            }
            if let Some(t) = s.waiting.take() {
                return Some(t);
            }
            s = self.ready.wait(s).unwrap_or_else(|e| e.into_inner());
        }
    }

    /// Puts `t` into the slot for the worker, returning the run it replaced there (which
    /// will never start).
    pub fn submit(&self, t: T) -> Option<T> {
        let mut s = self.slot.lock().unwrap_or_else(|e| e.into_inner());
        let old = s.waiting.replace(t);
        self.ready.notify_one();
        old
    }

    /// Ends the worker after the run in progress; a waiting run is returned, never run.
    pub fn close(&self) -> Option<T> {
        let mut s = self.slot.lock().unwrap_or_else(|e| e.into_inner());
        s.closed = true;
        self.ready.notify_all();
        s.waiting.take()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicU64, Ordering};
    use std::time::{Duration, Instant};

    #[test]
    fn the_latest_request_wins_and_one_thread_runs_them() {
        let ran = Arc::new(Mutex::new(Vec::new()));
        let busy = Arc::new(AtomicU64::new(0));
        let (r, b) = (ran.clone(), busy.clone());
        let w = Worker::spawn(move |i: u64| {
            b.fetch_add(1, Ordering::SeqCst);
            std::thread::sleep(Duration::from_millis(50));
            r.lock().unwrap().push(i);
            b.fetch_sub(1, Ordering::SeqCst);
        })
        .unwrap();
        assert_eq!(w.submit(0), None);
        // Wait until the worker has taken run 0.
        let t = Instant::now();
        while busy.load(Ordering::SeqCst) == 0 && t.elapsed() < Duration::from_secs(10) {
            std::thread::yield_now();
        }
        let mut replaced = Vec::new();
        for i in 1..=100 {
            replaced.extend(w.submit(i));
        }
        assert_eq!(replaced, (1..100).collect::<Vec<_>>());
        let t = Instant::now();
        while ran.lock().unwrap().len() < 2 && t.elapsed() < Duration::from_secs(10) {
            std::thread::sleep(Duration::from_millis(5));
        }
        assert_eq!(*ran.lock().unwrap(), vec![0, 100]);
        assert_eq!(w.close(), None);
    }
}
