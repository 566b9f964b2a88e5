//! Reading a run's passes ([`super`] describes the file): the photons near a point in
//! one iteration, or one iteration's photons in full.

use super::{
    block_len, fnv32, fnv64, BLOCK_HEADER, END, FNV32, FNV64, FOOTER, FORMAT, HEADER, INDEX_ENTRY,
    MAGIC, PHOTON,
};
use crate::error::{Error, Result};
use crate::material::Rgb;
use crate::photon::TracedPhoton;
use crate::record::PhotonFlags;
use crate::render::sppm::grid::{cell_of, hash};
use glam::Vec3;
use std::fs::File;
use std::path::{Path, PathBuf};

/// One iteration's block: where it is and its grid.
#[derive(Clone, Copy, Debug)]
struct Block {
    offset: u64,
    cell: f32,
    buckets: u32,
    count: u32,
}

/// An open file of recorded passes, checked on opening; its reads are positioned, so
/// any number of stories read it at once.
#[derive(Debug)]
pub struct PassFile {
    file: File,
    path: PathBuf,
    /// The caller's key it was written with.
    pub key: u128,
    /// Iterations recorded.
    pub iterations: u32,
    /// Photons emitted per iteration.
    pub photons_per_iteration: u64,
    /// The run's initial radius R_0.
    pub r0: f32,
    blocks: Vec<Block>,
}

/// Past this many cells in a search's box, the whole block is read in one go rather
/// than bucket by bucket (a pixel whose radius is many cells wide: a dark pixel
/// still near R_0 while the cells follow the median radius).
const MAX_CELLS: usize = 512;

fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes(b[at..at + 4].try_into().unwrap())
}

fn u64_at(b: &[u8], at: usize) -> u64 {
    u64::from_le_bytes(b[at..at + 8].try_into().unwrap())
}

fn f32_at(b: &[u8], at: usize) -> f32 {
    f32::from_bits(u32_at(b, at))
}

fn vec3_at(b: &[u8], at: usize) -> Vec3 {
    Vec3::new(f32_at(b, at), f32_at(b, at + 4), f32_at(b, at + 8))
}

/// One photon from its bytes, with its index in the iteration's list.
pub fn decode(b: &[u8]) -> (u32, TracedPhoton) {
    let flags = b[57];
    let ph = TracedPhoton {
        id: u32_at(b, 4),
        p: vec3_at(b, 8),
        power: Rgb::from(vec3_at(b, 20)),
        wi: vec3_at(b, 32),
        n: vec3_at(b, 44),
        depth: b[56],
        light: u16::from_le_bytes([b[58], b[59]]),
        flags: PhotonFlags {
            direct: flags & 1 != 0,
            caustic: flags & 2 != 0,
        },
    };
    (u32_at(b, 0), ph)
}

#[cfg(unix)]
fn read_at(f: &File, buf: &mut [u8], at: u64) -> std::io::Result<()> {
    std::os::unix::fs::FileExt::read_exact_at(f, buf, at)
}

#[cfg(windows)]
fn read_at(f: &File, mut buf: &mut [u8], mut at: u64) -> std::io::Result<()> {
    use std::os::windows::fs::FileExt;
    while !buf.is_empty() {
        match f.seek_read(buf, at)? {
            0 => return Err(std::io::ErrorKind::UnexpectedEof.into()),
            n => {
                buf = &mut buf[n..];
                at += n as u64;
            }
        }
    }
    Ok(())
}

impl PassFile {
    /// Opens and checks the file at `path`: an error names the file and what is wrong.
    pub fn open(path: &Path) -> Result<PassFile> {
        let shown = crate::input::shown_path(path).to_string();
        let bad =
            |why: &str| Error::input(format!("{shown}: not a whole SPPM pass record ({why})"));
        let file = File::open(path).map_err(|e| bad(&e.to_string()))?;
        let len = file.metadata().map_err(|e| bad(&e.to_string()))?.len();
        if len < (HEADER + FOOTER) as u64 {
            return Err(bad("too short"));
        }
        let mut head = [0u8; HEADER];
        read_at(&file, &mut head, 0).map_err(|e| bad(&e.to_string()))?;
        if &head[0..8] != MAGIC || u32_at(&head, 8) != FORMAT {
            return Err(bad("another format"));
        }
        let mut foot = [0u8; FOOTER];
        read_at(&file, &mut foot, len - FOOTER as u64).map_err(|e| bad(&e.to_string()))?;
        if &foot[16..24] != END {
            return Err(bad("cut short"));
        }
        let iterations = u32_at(&head, 12);
        let index_at = u64_at(&foot, 0);
        let index_len = iterations as u64 * INDEX_ENTRY as u64;
        if index_at.checked_add(index_len) != Some(len - FOOTER as u64) {
            return Err(bad("its index is out of place"));
        }
        let mut index = vec![0u8; index_len as usize];
        read_at(&file, &mut index, index_at).map_err(|e| bad(&e.to_string()))?;
        if fnv64(fnv64(FNV64, &head), &index) != u64_at(&foot, 8) {
            return Err(bad("its header or index is damaged"));
        }
        let mut blocks = Vec::with_capacity(iterations as usize);
        let mut at = HEADER as u64;
        for e in index.chunks_exact(INDEX_ENTRY) {
            let b = Block {
                offset: u64_at(e, 0),
                cell: f32_at(e, 8),
                buckets: u32_at(e, 12),
                count: u32_at(e, 16),
            };
            if b.offset != at || b.buckets == 0 || !(b.cell > 0.0) {
                return Err(bad("a block is out of place"));
            }
            let mut bh = [0u8; BLOCK_HEADER];
            read_at(&file, &mut bh, b.offset).map_err(|e| bad(&e.to_string()))?;
            if bh[0..12] != e[8..20] {
                return Err(bad("a block's header is damaged"));
            }
            at += block_len(b.buckets, b.count);
            blocks.push(b);
        }
        if at != index_at {
            return Err(bad("its blocks do not fill it"));
        }
        Ok(PassFile {
            file,
            path: path.to_path_buf(),
            key: u128::from_le_bytes(head[24..40].try_into().unwrap()),
            iterations,
            photons_per_iteration: u64_at(&head, 16),
            r0: f32_at(&head, 40),
            blocks,
        })
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn damaged(&self, why: impl std::fmt::Display) -> Error {
        let shown = crate::input::shown_path(&self.path).to_string();
        Error::input(format!("{shown}: the SPPM pass record is damaged ({why})"))
    }

    fn block(&self, i: u32) -> Result<Block> {
        self.blocks
            .get(i as usize)
            .copied()
            .ok_or_else(|| self.damaged(format!("no iteration {}", i + 1)))
    }

    fn read(&self, buf: &mut [u8], at: u64) -> Result<()> {
        read_at(&self.file, buf, at).map_err(|e| self.damaged(e))
    }

    /// Photons iteration `i` stored.
    pub fn count(&self, i: u32) -> Result<u32> {
        Ok(self.block(i)?.count)
    }

    /// The photons of bucket table entries `lo..hi` (the photons between them), each
    /// bucket checked against its sum; with their indices.
    fn buckets(
        &self,
        b: &Block,
        table: &[u8],
        first: u32,
        out: &mut Vec<(u32, TracedPhoton)>,
    ) -> Result<()> {
        let entries = table.len() / 8;
        let (start, end) = (u32_at(table, 0), u32_at(table, (entries - 1) * 8));
        if start > end || end > b.count {
            return Err(self.damaged("a bucket table is out of order"));
        }
        let mut bytes = vec![0u8; (end - start) as usize * PHOTON];
        let at = b.offset + BLOCK_HEADER as u64 + start as u64 * PHOTON as u64;
        self.read(&mut bytes, at)?;
        for k in 0..entries - 1 {
            let (s, e) = (u32_at(table, k * 8), u32_at(table, k * 8 + 8));
            if s > e || e > end {
                return Err(self.damaged("a bucket table is out of order"));
            }
            let run = &bytes[(s - start) as usize * PHOTON..(e - start) as usize * PHOTON];
            if fnv32(FNV32, run) != u32_at(table, k * 8 + 4) {
                return Err(self.damaged(format!(
                    "bucket {} does not match its checksum",
                    first as usize + k
                )));
            }
            for ph in run.chunks_exact(PHOTON) {
                let (index, ph) = decode(ph);
                if index >= b.count {
                    return Err(self.damaged("a photon's index is out of range"));
                }
                out.push((index, ph));
            }
        }
        Ok(())
    }

    fn table_at(&self, b: &Block) -> u64 {
        b.offset + BLOCK_HEADER as u64 + b.count as u64 * PHOTON as u64
    }

    /// The photons of iteration `i` that lie closer than `r` to `x`, in the order of
    /// their indices (the iteration's list's, emission order), as `(index, photon)`.
    /// The distance test is the render's grid's (`d² < r²` in f32), so these are
    /// exactly the photons that the render's `gather` tests there.
    pub fn near(&self, i: u32, x: Vec3, r: f32) -> Result<Vec<(u32, TracedPhoton)>> {
        let b = self.block(i)?;
        let r2 = r * r;
        let lo = cell_of(x - Vec3::splat(r), b.cell);
        let hi = cell_of(x + Vec3::splat(r), b.cell);
        let side = |k: usize| (hi[k] as i64 - lo[k] as i64 + 1).max(0) as usize;
        let cells = side(0).saturating_mul(side(1)).saturating_mul(side(2));
        let mut found = Vec::new();
        if cells > MAX_CELLS.min(b.buckets as usize) {
            let mut table = vec![0u8; (b.buckets as usize + 1) * 8];
            self.read(&mut table, self.table_at(&b))?;
            self.buckets(&b, &table, 0, &mut found)?;
        } else {
            let mut seen: Vec<usize> = Vec::with_capacity(cells);
            for cz in lo[2]..=hi[2] {
                for cy in lo[1]..=hi[1] {
                    for cx in lo[0]..=hi[0] {
                        seen.push(hash([cx, cy, cz], b.buckets as usize));
                    }
                }
            }
            seen.sort_unstable();
            seen.dedup();
            let mut entry = [0u8; 16];
            for k in seen {
                self.read(&mut entry, self.table_at(&b) + 8 * k as u64)?;
                self.buckets(&b, &entry, k as u32, &mut found)?;
            }
        }
        found.retain(|(_, ph)| ph.p.distance_squared(x) < r2);
        found.sort_unstable_by_key(|f| f.0);
        if found.windows(2).any(|w| w[0].0 == w[1].0) {
            return Err(self.damaged("a photon is recorded twice"));
        }
        Ok(found)
    }

    /// Iteration `i`'s photons in full, in the iteration's list's order (what
    /// `iteration_photons` returns), every bucket checked.
    pub fn iteration(&self, i: u32) -> Result<Vec<TracedPhoton>> {
        let b = self.block(i)?;
        let mut table = vec![0u8; (b.buckets as usize + 1) * 8];
        self.read(&mut table, self.table_at(&b))?;
        let mut found = Vec::with_capacity(b.count as usize);
        self.buckets(&b, &table, 0, &mut found)?;
        found.sort_unstable_by_key(|f| f.0);
        let whole = found.len() == b.count as usize
            && found.iter().enumerate().all(|(k, f)| f.0 == k as u32);
        if !whole {
            return Err(self.damaged("an iteration's photons do not number 0 to M − 1"));
        }
        Ok(found.into_iter().map(|f| f.1).collect())
    }
}
