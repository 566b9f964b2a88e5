//! photonscope's reference renders computed once: check's frames, one entry per render
//! in the run cache's store (`crate::run_cache::store`), keyed by everything that makes
//! the frame.
//!
//! The key of a frame hashes what every run's key hashes (photonscope's version, its
//! pipeline's source, the entries' format, the scene's content as loaded and every
//! setting: `crate::run_cache::hash`), with the seed replaced by the render's. The
//! store writes an entry whole or not at all, and an entry that does not read back
//! whole and right is rendered again and replaced, never trusted. A frame read from the
//! cache is the frame that was rendered, bit for bit, so a report from cached frames is
//! the report from fresh ones.

use crate::run_cache::store::{Lookup, Store};
use photonscope_core::error::Result;
use photonscope_core::persist::{from_bytes, to_bytes};
use photonscope_core::render::Frame;
use photonscope_core::settings::Settings;
use std::path::Path;
use std::sync::atomic::{AtomicU32, Ordering};

/// The cache folder's name beside a check's `--out` folder.
pub const DEFAULT_NAME: &str = ".photonscope-cache";

/// The entries' kind (their files' extension).
const KIND: &str = "frame";

/// A folder of rendered frames, with the count of frames read from it and rendered.
pub struct FrameCache {
    store: Store,
    /// Frames read from the cache.
    pub read: AtomicU32,
    /// Frames rendered (missing, or found damaged and replaced).
    pub rendered: AtomicU32,
    /// Entries found damaged (and rendered again).
    pub damaged: AtomicU32,
}

impl FrameCache {
    /// The cache in folder `dir`, created if missing, within the run cache's size limit
    /// (`$PHOTONSCOPE_CACHE_LIMIT`, else 2 GiB).
    pub fn open(dir: &Path) -> Result<FrameCache> {
        let limit = crate::run_cache::limit(None)?;
        Ok(FrameCache {
            store: Store::open(dir, limit)?,
            read: AtomicU32::new(0),
            rendered: AtomicU32::new(0),
            damaged: AtomicU32::new(0),
        })
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        self.store.dir()
    }

    /// The key of the frame of `scene` (content hash `scene_hash`) at `settings` with
    /// its seed replaced by `seed`.
    pub fn key(scene_hash: u128, settings: &Settings, seed: u64) -> u128 {
        let mut s = settings.clone();
        s.photons.seed = seed;
        crate::run_cache::hash::key(scene_hash, &s, &format!("check frame, seed {seed}"))
    }

    /// The frame stored under `key` of `width` × `height` pixels, when a whole and
    /// right entry holds it.
    pub fn get(&self, key: u128, width: u32, height: u32) -> Option<Frame> {
        let damaged = || {
            self.damaged.fetch_add(1, Ordering::Relaxed);
            None
        };
        match self.store.get(KIND, key) {
            Lookup::Miss => None,
            Lookup::Damaged => damaged(),
            Lookup::Hit(body) => match from_bytes::<Frame>(&body) {
                Some(f) if f.width == width && f.height == height => {
                    self.read.fetch_add(1, Ordering::Relaxed);
                    Some(f)
                }
                _ => damaged(),
            },
        }
    }

    /// Stores `frame` under `key`.
    pub fn put(&self, key: u128, frame: &Frame) -> Result<()> {
        self.store.put(KIND, key, &to_bytes(frame))
    }

    /// The frame under `key`, or `render`'s, which is then stored (counted as rendered).
    pub fn get_or_render(
        &self,
        key: u128,
        width: u32,
        height: u32,
        render: impl FnOnce() -> Result<Frame>,
    ) -> Result<Frame> {
        if let Some(f) = self.get(key, width, height) {
            return Ok(f);
        }
        let f = render()?;
        self.rendered.fetch_add(1, Ordering::Relaxed);
        self.put(key, &f)?;
        Ok(f)
    }
}
