//! Writing a run's passes ([`super`] describes the file), one iteration at a time as
//! the render makes them.

use super::{fnv32, fnv64, FNV32, FNV64, INDEX_ENTRY, MAGIC, PHOTON};
use crate::photon::TracedPhoton;
use crate::render::sppm::grid::{cell_of, hash};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// What a recorded file says of its run besides the photons.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunHeader {
    /// Iterations.
    pub iterations: u32,
    /// Photons emitted per iteration.
    pub photons_per_iteration: u64,
    /// The caller's key (the run cache's), checked on opening.
    pub key: u128,
    /// The initial radius R_0 the pixels start from.
    pub r0: f32,
}

impl RunHeader {
    /// The header's bytes.
    pub fn bytes(&self) -> [u8; super::HEADER] {
        let mut h = [0u8; super::HEADER];
        h[0..8].copy_from_slice(MAGIC);
        h[8..12].copy_from_slice(&super::FORMAT.to_le_bytes());
        h[12..16].copy_from_slice(&self.iterations.to_le_bytes());
        h[16..24].copy_from_slice(&self.photons_per_iteration.to_le_bytes());
        h[24..40].copy_from_slice(&self.key.to_le_bytes());
        h[40..44].copy_from_slice(&self.r0.to_bits().to_le_bytes());
        h
    }
}

/// A file of passes being written: to a temporary name beside `path`, renamed to
/// `path` by [`PassWriter::finish`]; dropped unfinished, the temporary file is removed.
pub struct PassWriter {
    out: Option<BufWriter<File>>,
    tmp: PathBuf,
    path: PathBuf,
    header: RunHeader,
    /// Bytes written so far.
    at: u64,
    /// Each block's index entry.
    index: Vec<u8>,
}

/// One photon's bytes, `index` its place in the iteration's list.
pub fn encode(index: u32, ph: &TracedPhoton) -> [u8; PHOTON] {
    let mut b = [0u8; PHOTON];
    b[0..4].copy_from_slice(&index.to_le_bytes());
    b[4..8].copy_from_slice(&ph.id.to_le_bytes());
    let floats = [ph.p, ph.power, ph.wi, ph.n];
    for (k, v) in floats.iter().enumerate() {
        for (j, x) in v.to_array().iter().enumerate() {
            let at = 8 + 12 * k + 4 * j;
            b[at..at + 4].copy_from_slice(&x.to_bits().to_le_bytes());
        }
    }
    b[56] = ph.depth;
    b[57] = ph.flags.direct as u8 | (ph.flags.caustic as u8) << 1;
    b[58..60].copy_from_slice(&ph.light.to_le_bytes());
    b
}

impl PassWriter {
    /// Starts the file that [`PassWriter::finish`] puts at `path`.
    pub fn create(path: &Path, header: RunHeader) -> std::io::Result<Self> {
        let name = path
            .file_name()
            .map_or("passes".into(), |n| n.to_string_lossy());
        let tmp = path.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
        let mut out = BufWriter::with_capacity(1 << 20, File::create(&tmp)?);
        let head = header.bytes();
        out.write_all(&head)?;
        Ok(PassWriter {
            out: Some(out),
            tmp,
            path: path.to_path_buf(),
            header,
            at: head.len() as u64,
            index: Vec::new(),
        })
    }

    /// Appends the next iteration's `photons`, bucketed with cells of edge `cell`
    /// (positive), exactly as [`crate::render::sppm::PhotonGrid::build`] buckets them.
    /// Besides the bytes on their way to the file it holds a bucket key and a place per
    /// photon (8 bytes each), while the render's own grid of this iteration (16 bytes a
    /// photon) is already dropped.
    pub fn iteration(&mut self, photons: &[TracedPhoton], cell: f32) -> std::io::Result<()> {
        let out = self
            .out
            .as_mut()
            .ok_or_else(|| std::io::Error::other("finished"))?;
        let b = photons.len().max(1);
        let m = photons.len() as u32;
        let keys: Vec<u32> = photons
            .iter()
            .map(|p| hash(cell_of(p.p, cell), b) as u32)
            .collect();
        let mut start = vec![0u32; b + 1];
        for &k in &keys {
            start[k as usize + 1] += 1;
        }
        for k in 0..b {
            start[k + 1] += start[k];
        }
        let mut fill = start.clone();
        let mut order = vec![0u32; photons.len()];
        for (i, &k) in keys.iter().enumerate() {
            order[fill[k as usize] as usize] = i as u32;
            fill[k as usize] += 1;
        }
        drop(fill);
        let offset = self.at;
        let mut head = [0u8; super::BLOCK_HEADER];
        head[0..4].copy_from_slice(&cell.to_bits().to_le_bytes());
        head[4..8].copy_from_slice(&(b as u32).to_le_bytes());
        head[8..12].copy_from_slice(&m.to_le_bytes());
        out.write_all(&head)?;
        let mut sums = vec![FNV32; b];
        for &i in &order {
            let bytes = encode(i, &photons[i as usize]);
            let k = keys[i as usize] as usize;
            sums[k] = fnv32(sums[k], &bytes);
            out.write_all(&bytes)?;
        }
        for (k, s) in start.iter().enumerate() {
            out.write_all(&s.to_le_bytes())?;
            out.write_all(&sums.get(k).copied().unwrap_or(0).to_le_bytes())?;
        }
        self.at += super::block_len(b as u32, m);
        let mut e = [0u8; INDEX_ENTRY];
        e[0..8].copy_from_slice(&offset.to_le_bytes());
        e[8..20].copy_from_slice(&head[0..12]);
        self.index.extend_from_slice(&e);
        Ok(())
    }

    /// Writes the index and footer and puts the file in its place: only a file with
    /// every iteration in is finished, so a reader never sees part of a run.
    pub fn finish(mut self) -> std::io::Result<PathBuf> {
        let done = self.finish_in_place();
        if done.is_err() {
            let _ = std::fs::remove_file(&self.tmp);
        }
        done
    }

    fn finish_in_place(&mut self) -> std::io::Result<PathBuf> {
        let blocks = self.index.len() / INDEX_ENTRY;
        if blocks != self.header.iterations as usize {
            return Err(std::io::Error::other(format!(
                "{blocks} of {} iterations recorded",
                self.header.iterations
            )));
        }
        let mut out = self
            .out
            .take()
            .ok_or_else(|| std::io::Error::other("finished"))?;
        out.write_all(&self.index)?;
        let sum = fnv64(fnv64(FNV64, &self.header.bytes()), &self.index);
        out.write_all(&self.at.to_le_bytes())?;
        out.write_all(&sum.to_le_bytes())?;
        out.write_all(super::END)?;
        // Not synced: a cache file lost in a crash is recorded again, and one cut
        // short fails the checks on opening.
        drop(out.into_inner().map_err(|e| e.into_error())?);
        std::fs::rename(&self.tmp, &self.path)?;
        Ok(self.path.clone())
    }
}

impl Drop for PassWriter {
    fn drop(&mut self) {
        if self.out.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}
