//! The run cache's folder: one file per entry, named by its key and kind
//! (`<key>.maps`, `.cache`, `.render`, `.frame`), written whole or not at all; and
//! SPPM's recorded passes (`<key>.sppm`), a file of the core's own format that is read
//! in place rather than whole (`photonscope_core::render::sppm::recorded`), counted
//! in the same size limit.
//!
//! An entry is written to a temporary file in the folder and renamed into place, so a
//! reader sees a whole entry or none, and two runs that write the same key at once both
//! succeed (the last rename wins; both files hold the same bytes). Each entry carries
//! its format, key and length and a checksum of everything before it; an entry that
//! does not read back whole and right (truncated, corrupted, another format or key) is
//! reported as damaged, and the caller computes it again and replaces it: it is never
//! trusted. After each write the least recently used entries (by modification time,
//! which a read renews) are removed until the folder is within its size limit.

use super::hash::{fnv128, Fnv128};
use photonscope_core::error::{Error, Result};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU32, Ordering};

/// A body that writes itself, in order, to the sink it is given.
pub type Body<'b> = &'b mut dyn FnMut(&mut dyn FnMut(&[u8]));

/// The entries' format: raised by a change to the layout below, to what a key hashes,
/// or to what an entry's body holds, so that no entry of an older layout is read.
pub const FORMAT: u32 = 2;

/// An entry's first bytes.
pub const MAGIC: &[u8; 8] = b"PSCACHE\0";

/// Bytes before an entry's body: magic, format, key, body length.
const HEADER: usize = 8 + 4 + 16 + 8;

/// Bytes of the checksum after the body.
const CHECKSUM: usize = 16;

/// The kinds of entry (the files' extensions), for the size limit's accounting.
pub const KINDS: [&str; 5] = ["maps", "cache", "render", "frame", "sppm"];

/// The size limit when none is given: 2 GiB.
pub const DEFAULT_LIMIT: u64 = 2 << 30;

/// What a lookup found.
pub enum Lookup {
    /// A whole and right entry: its body.
    Hit(Vec<u8>),
    /// No entry.
    Miss,
    /// An entry that does not read back whole and right.
    Damaged,
}

/// A cache folder with its size limit.
pub struct Store {
    dir: PathBuf,
    limit: u64,
    /// Entries found damaged (then computed again).
    pub damaged: AtomicU32,
}

impl Store {
    /// The cache in folder `dir` (created if missing), keeping at most `limit` bytes.
    pub fn open(dir: &Path, limit: u64) -> Result<Store> {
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
        Ok(Store {
            dir: dir.to_path_buf(),
            limit,
            damaged: AtomicU32::new(0),
        })
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The file of entry `key` of `kind`.
    pub fn path(&self, kind: &str, key: u128) -> PathBuf {
        self.dir.join(format!("{key:032x}.{kind}"))
    }

    /// The body of entry `key` of `kind`. A hit renews the entry's modification time,
    /// so the size limit removes the least recently used entries first.
    pub fn get(&self, kind: &str, key: u128) -> Lookup {
        let path = self.path(kind, key);
        let Ok(meta) = std::fs::symlink_metadata(&path) else {
            return Lookup::Miss;
        };
        let damaged = || {
            self.damaged.fetch_add(1, Ordering::Relaxed);
            Lookup::Damaged
        };
        if !meta.is_file() || meta.len() < (HEADER + CHECKSUM) as u64 {
            return damaged();
        }
        let Ok(bytes) = std::fs::read(&path) else {
            return damaged();
        };
        match decode(bytes, key) {
            Some(body) => {
                // Best effort: a read-only folder still answers.
                if let Ok(f) = std::fs::File::options().append(true).open(&path) {
                    let _ = f.set_modified(std::time::SystemTime::now());
                }
                Lookup::Hit(body)
            }
            None => damaged(),
        }
    }

    /// Stores `body` as entry `key` of `kind` (an entry larger than the whole limit is
    /// not kept), then removes the least recently used entries beyond the limit.
    pub fn put(&self, kind: &str, key: u128, body: &[u8]) -> Result<()> {
        self.put_with(kind, key, body.len() as u64, &mut |sink| sink(body))
    }

    /// [`Store::put`] of a body of `len` bytes that `body` hands to the sink it is given,
    /// in order: written to the entry's file as it comes, its checksum taken on the way,
    /// so that a large run is kept without a second copy of it in memory.
    pub fn put_with(&self, kind: &str, key: u128, len: u64, body: Body<'_>) -> Result<()> {
        if HEADER as u64 + len + CHECKSUM as u64 > self.limit {
            return Ok(());
        }
        let tmp = tempfile::Builder::new()
            .prefix(".tmp-")
            .tempfile_in(&self.dir)
            .map_err(|e| Error::io(&self.dir, "create a file in the cache folder", e))?;
        let mut out = std::io::BufWriter::new(tmp);
        let mut sum = Fnv128::new();
        let mut failed: Option<std::io::Error> = None;
        let mut emit = |b: &[u8]| {
            sum.bytes(b);
            if failed.is_none() {
                if let Err(e) = out.write_all(b) {
                    failed = Some(e);
                }
            }
        };
        let mut header = Vec::with_capacity(HEADER);
        header.extend_from_slice(MAGIC);
        header.extend_from_slice(&FORMAT.to_le_bytes());
        header.extend_from_slice(&key.to_le_bytes());
        header.extend_from_slice(&len.to_le_bytes());
        emit(&header);
        body(&mut emit);
        let sum = sum.finish();
        // Not synced to disk: an entry that a crash leaves torn fails its checksum and
        // is computed again, so the wait for the disk buys nothing.
        let written = match failed {
            Some(e) => Err(e),
            None => out
                .write_all(&sum.to_le_bytes())
                .and_then(|_| out.into_inner().map_err(|e| e.into_error())),
        };
        let tmp = written.map_err(|e| Error::io(&self.dir, "write the cache entry", e))?;
        let path = self.path(kind, key);
        tmp.persist(&path)
            .map_err(|e| Error::io(&path, "rename the cache entry into place", e.error))?;
        self.evict();
        Ok(())
    }

    /// The size limit.
    pub fn limit(&self) -> u64 {
        self.limit
    }

    /// Removes the least recently used entries until the folder's entries fit the limit
    /// (after each write, and once a render has recorded its SPPM passes).
    pub fn evict(&self) {
        let Ok(rd) = std::fs::read_dir(&self.dir) else {
            return;
        };
        let mut entries: Vec<(std::time::SystemTime, u64, PathBuf)> = rd
            .flatten()
            .filter_map(|e| {
                let p = e.path();
                let ext = p.extension()?.to_str()?;
                if !KINDS.contains(&ext) {
                    return None;
                }
                let m = e.metadata().ok()?;
                Some((m.modified().ok()?, m.len(), p))
            })
            .collect();
        let mut total: u64 = entries.iter().map(|e| e.1).sum();
        if total <= self.limit {
            return;
        }
        entries.sort();
        for (_, len, p) in entries {
            if total <= self.limit {
                break;
            }
            // Another run may have removed or replaced it already: either is fine.
            if std::fs::remove_file(&p).is_ok() {
                total -= len;
            }
        }
    }
}

/// An entry's bytes: magic, format, key, body length (little-endian), the body, and the
/// checksum of all that.
pub fn encode(key: u128, body: &[u8]) -> Vec<u8> {
    let mut b = Vec::with_capacity(HEADER + body.len() + CHECKSUM);
    b.extend_from_slice(MAGIC);
    b.extend_from_slice(&FORMAT.to_le_bytes());
    b.extend_from_slice(&key.to_le_bytes());
    b.extend_from_slice(&(body.len() as u64).to_le_bytes());
    b.extend_from_slice(body);
    let sum = fnv128(&b);
    b.extend_from_slice(&sum.to_le_bytes());
    b
}

/// The body of an entry's `bytes`, when they are whole, right and the entry of `key`.
pub fn decode(mut bytes: Vec<u8>, key: u128) -> Option<Vec<u8>> {
    if bytes.len() < HEADER + CHECKSUM {
        return None;
    }
    let (head, _) = bytes.split_at(HEADER);
    let format = u32::from_le_bytes(head[8..12].try_into().ok()?);
    let stored_key = u128::from_le_bytes(head[12..28].try_into().ok()?);
    let len = u64::from_le_bytes(head[28..36].try_into().ok()?);
    if &head[..8] != MAGIC
        || format != FORMAT
        || stored_key != key
        || len != (bytes.len() - HEADER - CHECKSUM) as u64
    {
        return None;
    }
    let (all, sum) = bytes.split_at(bytes.len() - CHECKSUM);
    if fnv128(all).to_le_bytes() != sum {
        return None;
    }
    bytes.truncate(bytes.len() - CHECKSUM);
    bytes.drain(..HEADER);
    Some(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An entry reads back exactly; any flipped byte, a truncation or another key is
    /// refused.
    #[test]
    fn entries_read_back_exactly_and_damage_is_refused() {
        let body: Vec<u8> = (0..40u8).collect();
        let b = encode(7, &body);
        assert_eq!(decode(b.clone(), 7).unwrap(), body);
        for i in 0..b.len() {
            let mut c = b.clone();
            c[i] ^= 0x10;
            assert!(decode(c, 7).is_none(), "byte {i} flipped was read");
        }
        assert!(decode(b[..b.len() - 1].to_vec(), 7).is_none());
        assert!(decode(b, 8).is_none());
    }

    fn set_age(store: &Store, kind: &str, key: u128, seconds_ago: u64) {
        let t = std::time::SystemTime::now() - std::time::Duration::from_secs(seconds_ago);
        let f = std::fs::File::options()
            .append(true)
            .open(store.path(kind, key))
            .unwrap();
        f.set_modified(t).unwrap();
    }

    /// Beyond the limit the least recently used entries go first, a read counting as a
    /// use; an entry larger than the whole limit is not kept; other files stay.
    #[test]
    fn the_least_recently_used_entries_are_removed_beyond_the_limit() {
        let dir = tempfile::tempdir().unwrap();
        let body = vec![7u8; 100];
        let entry = (HEADER + body.len() + CHECKSUM) as u64;
        let store = Store::open(dir.path(), 2 * entry + entry / 2).unwrap();
        std::fs::write(dir.path().join("notes.txt"), "mine").unwrap();
        store.put("maps", 1, &body).unwrap();
        store.put("cache", 2, &body).unwrap();
        set_age(&store, "maps", 1, 30);
        set_age(&store, "cache", 2, 20);
        // Entry 1 is the older, but reading it makes entry 2 the least recently used.
        assert!(matches!(store.get("maps", 1), Lookup::Hit(b) if b == body));
        store.put("render", 3, &body).unwrap();
        assert!(matches!(store.get("cache", 2), Lookup::Miss));
        assert!(matches!(store.get("maps", 1), Lookup::Hit(_)));
        assert!(matches!(store.get("render", 3), Lookup::Hit(_)));
        assert!(dir.path().join("notes.txt").exists());
        store.put("frame", 4, &vec![0u8; 3 * body.len()]).unwrap();
        assert!(matches!(store.get("frame", 4), Lookup::Miss));
        assert!(matches!(store.get("maps", 1), Lookup::Hit(_)));
    }

    /// Two threads writing the same key at once both succeed, and the entry reads back.
    #[test]
    fn two_writers_of_one_key_both_succeed() {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::open(dir.path(), DEFAULT_LIMIT).unwrap();
        let body: Vec<u8> = (0..200_000u32).map(|i| (i % 251) as u8).collect();
        std::thread::scope(|s| {
            let a = s.spawn(|| (0..20).try_for_each(|_| store.put("maps", 9, &body)));
            let b = s.spawn(|| (0..20).try_for_each(|_| store.put("maps", 9, &body)));
            a.join().unwrap().unwrap();
            b.join().unwrap().unwrap();
        });
        assert!(matches!(store.get("maps", 9), Lookup::Hit(b) if b == body));
    }
}
