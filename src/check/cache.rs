//! photonscope's reference renders computed once: a folder of frames, one file per
//! render, keyed by everything that makes the frame.
//!
//! The key of a frame is a 128-bit FNV-1a hash of the cache's format version,
//! photonscope's version, the scene's content as loaded (its camera, lights,
//! materials, geometry with the meshes it read, and any planted mistake; not its path),
//! every setting (with the seed replaced by the render's) and the seed. Any change to
//! one of them is another key, so an entry is never reused for a render it is not.
//!
//! An entry is written to a temporary file in the cache folder and renamed into place,
//! so a reader sees a whole entry or none, and two runs that render the same frame at
//! once both succeed (the last rename wins; the two files are the same bytes). Each
//! entry carries its key, its size and a checksum of everything before it; an entry
//! that does not read back whole and right (truncated, corrupted, another format) is
//! rendered again and replaced, never trusted. A frame read from the cache is the
//! frame that was rendered, bit for bit, so a report from cached frames is the report
//! from fresh ones.

use photonscope_core::error::{Error, Result};
use photonscope_core::material::Rgb;
use photonscope_core::render::Frame;
use photonscope_core::scene::Scene;
use photonscope_core::settings::Settings;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU32, Ordering};

/// The entries' format: a change to the layout below or to what the key hashes
/// raises it, so that no entry of an older layout is read.
pub const FORMAT: u32 = 1;

/// An entry's first bytes.
pub const MAGIC: &[u8; 8] = b"PSCACHE\0";

/// Bytes of an entry before its pixels: magic, format, key, width, height.
const HEADER: usize = 8 + 4 + 16 + 4 + 4;

/// Bytes of the checksum after the pixels.
const CHECKSUM: usize = 16;

/// The cache folder's name beside a check's `--out` folder.
pub const DEFAULT_NAME: &str = ".photonscope-cache";

/// FNV-1a over 128 bits: a stable hash (the same on every machine and build), for
/// the keys and the entries' checksums.
#[derive(Clone, Copy, Debug)]
pub struct Fnv128(u128);

impl Fnv128 {
    const OFFSET: u128 = 0x6c62272e07bb014262b821756295c58d;
    const PRIME: u128 = 0x0000000001000000000000000000013B;

    /// The empty hash.
    pub fn new() -> Self {
        Fnv128(Self::OFFSET)
    }

    /// Adds `bytes`.
    pub fn bytes(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= b as u128;
            self.0 = self.0.wrapping_mul(Self::PRIME);
        }
    }

    /// The hash.
    pub fn finish(self) -> u128 {
        self.0
    }
}

impl Default for Fnv128 {
    fn default() -> Self {
        Self::new()
    }
}

impl std::fmt::Write for Fnv128 {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        self.bytes(s.as_bytes());
        Ok(())
    }
}

/// The hash of the scene's content as the renders read it: everything but its path,
/// streamed through its `Debug` form (exact for every float, in a fixed order).
pub fn scene_hash(scene: &Scene) -> u128 {
    use std::fmt::Write as _;
    let mut h = Fnv128::new();
    let _ = write!(
        h,
        "{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}",
        scene.camera,
        scene.lights,
        scene.materials,
        scene.material_names,
        scene.objects,
        scene.file_objects,
        scene.geometry,
        scene.specular_targets,
        scene.planted
    );
    h.finish()
}

/// The running program's build: its executable's size and modification time. A
/// rebuilt photonscope of the same version (a developer's, a patched install) renders
/// with other code, so it keys its frames apart; without the executable's metadata the
/// version alone keys them.
fn build() -> &'static str {
    static BUILD: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    BUILD.get_or_init(|| {
        let meta = std::env::current_exe().and_then(std::fs::metadata);
        match meta {
            Ok(m) => {
                let t = m
                    .modified()
                    .ok()
                    .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
                    .map_or(0, |d| d.as_nanos());
                format!("{} bytes, {t}", m.len())
            }
            Err(_) => "unknown build".to_string(),
        }
    })
}

/// A folder of rendered frames, with the count of frames read from it and rendered.
pub struct FrameCache {
    dir: PathBuf,
    /// Frames read from the cache.
    pub read: AtomicU32,
    /// Frames rendered (missing, or found damaged and replaced).
    pub rendered: AtomicU32,
    /// Entries found damaged (and rendered again).
    pub damaged: AtomicU32,
}

impl FrameCache {
    /// The cache in folder `dir`, created if missing.
    pub fn open(dir: &Path) -> Result<FrameCache> {
        let shown = photonscope_core::input::shown_path(dir);
        if std::fs::symlink_metadata(dir).is_ok_and(|m| !m.is_dir()) {
            return Err(Error::input(format!(
                "{shown}: the cache must be a folder, and this is not one; give --cache a folder (or --no-cache)"
            )));
        }
        std::fs::create_dir_all(dir).map_err(|e| {
            Error::input(format!(
                "{shown}: cannot create the cache folder ({e}); give --cache another folder (or --no-cache)"
            ))
        })?;
        Ok(FrameCache {
            dir: dir.to_path_buf(),
            read: AtomicU32::new(0),
            rendered: AtomicU32::new(0),
            damaged: AtomicU32::new(0),
        })
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The key of the frame of `scene` (content hash `scene_hash`) at `settings` with
    /// its seed replaced by `seed`.
    pub fn key(scene_hash: u128, settings: &Settings, seed: u64) -> u128 {
        use std::fmt::Write as _;
        let mut s = settings.clone();
        s.photons.seed = seed;
        let mut h = Fnv128::new();
        let _ = write!(
            h,
            "photonscope {} ({}) cache {FORMAT}|{scene_hash:032x}|{s:?}|{seed}",
            env!("CARGO_PKG_VERSION"),
            build()
        );
        h.finish()
    }

    fn path(&self, key: u128) -> PathBuf {
        self.dir.join(format!("{key:032x}.frame"))
    }

    /// The frame stored under `key` of `width` × `height` pixels, when a whole and
    /// right entry holds it.
    pub fn get(&self, key: u128, width: u32, height: u32) -> Option<Frame> {
        let path = self.path(key);
        let expected = HEADER + width as usize * height as usize * 12 + CHECKSUM;
        let meta = std::fs::symlink_metadata(&path).ok()?;
        if !meta.is_file() {
            return None;
        }
        let damaged = || {
            self.damaged.fetch_add(1, Ordering::Relaxed);
            None
        };
        if meta.len() != expected as u64 {
            return damaged();
        }
        let Ok(bytes) = std::fs::read(&path) else {
            return damaged();
        };
        match decode(&bytes, key, width, height) {
            Some(f) => {
                self.read.fetch_add(1, Ordering::Relaxed);
                Some(f)
            }
            None => damaged(),
        }
    }

    /// Stores `frame` under `key`: written to a temporary file in the folder and renamed
    /// into place.
    pub fn put(&self, key: u128, frame: &Frame) -> Result<()> {
        let bytes = encode(key, frame);
        let mut tmp = tempfile::NamedTempFile::new_in(&self.dir)
            .map_err(|e| Error::io(&self.dir, "create a file in the cache folder", e))?;
        tmp.write_all(&bytes)
            .and_then(|_| tmp.as_file().sync_all())
            .map_err(|e| Error::io(tmp.path(), "write the cache entry", e))?;
        let path = self.path(key);
        tmp.persist(&path)
            .map_err(|e| Error::io(&path, "rename the cache entry into place", e.error))?;
        Ok(())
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

/// An entry's bytes: magic, format, key, width, height (little-endian), the pixels'
/// channels as little-endian f32, and the checksum of all that.
fn encode(key: u128, frame: &Frame) -> Vec<u8> {
    let mut b = Vec::with_capacity(HEADER + frame.pixels.len() * 12 + CHECKSUM);
    b.extend_from_slice(MAGIC);
    b.extend_from_slice(&FORMAT.to_le_bytes());
    b.extend_from_slice(&key.to_le_bytes());
    b.extend_from_slice(&frame.width.to_le_bytes());
    b.extend_from_slice(&frame.height.to_le_bytes());
    for p in &frame.pixels {
        for c in [p.x, p.y, p.z] {
            b.extend_from_slice(&c.to_le_bytes());
        }
    }
    let mut h = Fnv128::new();
    h.bytes(&b);
    b.extend_from_slice(&h.finish().to_le_bytes());
    b
}

/// The frame of an entry's `bytes`, when they are whole, right and the entry of `key`.
fn decode(bytes: &[u8], key: u128, width: u32, height: u32) -> Option<Frame> {
    let n = width as usize * height as usize;
    if bytes.len() != HEADER + n * 12 + CHECKSUM {
        return None;
    }
    let (body, sum) = bytes.split_at(bytes.len() - CHECKSUM);
    let mut h = Fnv128::new();
    h.bytes(body);
    if h.finish().to_le_bytes() != sum {
        return None;
    }
    let u32_at = |i: usize| u32::from_le_bytes(body[i..i + 4].try_into().expect("4 bytes"));
    let stored_key = u128::from_le_bytes(body[12..28].try_into().expect("16 bytes"));
    if &body[..8] != MAGIC
        || u32_at(8) != FORMAT
        || stored_key != key
        || u32_at(28) != width
        || u32_at(32) != height
    {
        return None;
    }
    let mut f = Frame::new(width, height);
    let f32_at = |i: usize| f32::from_le_bytes(body[i..i + 4].try_into().expect("4 bytes"));
    for (k, p) in f.pixels.iter_mut().enumerate() {
        let at = HEADER + 12 * k;
        *p = Rgb::new(f32_at(at), f32_at(at + 4), f32_at(at + 8));
    }
    Some(f)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// FNV-1a 128's published value for "a" (the test vector of the reference code).
    #[test]
    fn the_hash_is_fnv1a_128() {
        let mut h = Fnv128::new();
        h.bytes(b"a");
        assert_eq!(h.finish(), 0xd228cb696f1a8caf78912b704e4a8964);
        assert_eq!(Fnv128::new().finish(), Fnv128::OFFSET);
    }

    /// An entry reads back bit for bit; any flipped byte, a truncation, or another key
    /// or size is refused.
    #[test]
    fn entries_read_back_exactly_and_damage_is_refused() {
        let mut f = Frame::new(3, 2);
        for (i, p) in f.pixels.iter_mut().enumerate() {
            *p = Rgb::new(i as f32 * 0.1, -0.0, f32::MIN_POSITIVE * i as f32);
        }
        let b = encode(7, &f);
        let back = decode(&b, 7, 3, 2).unwrap();
        let bits = |f: &Frame| -> Vec<u32> {
            f.pixels
                .iter()
                .flat_map(|p| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()])
                .collect()
        };
        assert_eq!(bits(&back), bits(&f));
        for i in 0..b.len() {
            let mut c = b.clone();
            c[i] ^= 0x10;
            assert!(decode(&c, 7, 3, 2).is_none(), "byte {i} flipped was read");
        }
        assert!(decode(&b[..b.len() - 1], 7, 3, 2).is_none());
        assert!(decode(&b, 8, 3, 2).is_none());
        assert!(decode(&b, 7, 2, 3).is_none());
    }
}
