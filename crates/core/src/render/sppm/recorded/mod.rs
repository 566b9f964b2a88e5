//! SPPM's photon passes recorded on disk while the render runs, so that a pixel's
//! story (explain, query, a click on the page) reads only the photons near the pixel's
//! visible points instead of tracing all of them again ([`story`]).
//!
//! Why on disk and by grid cell: [`super::watch_pixel`] traces every iteration's whole
//! photon pass again and scans every photon (64 passes of 100,000 photons at the
//! defaults: seconds per click). Keeping the passes in memory would cost every
//! iteration's photons (millions, ~56 bytes each) for as long as the server holds the
//! run. A file costs no memory: each iteration's photons are written sorted by the
//! cell of a hashed grid, with a table of where each bucket starts, and a story reads
//! for each iteration only the buckets of the cells within that iteration's radius of
//! its visible point — a few hundred photons through a few dozen positioned reads
//! (the page cache keeps a file that is read again).
//!
//! # The file
//!
//! Plain little-endian, floats as their bits (so every value comes back exactly):
//!
//! ```text
//! header   (48 bytes)  magic "PSSPPMP\0", format u32, iterations u32,
//!                      photons per iteration u64, key u128 (the caller's; 0: none),
//!                      R_0 f32, 0u32
//! block i  (one per iteration, in order)
//!          16 bytes    cell edge f32, buckets B u32, photons M u32, 0u32
//!          M × 60      the photons, bucket by bucket, in emission order within one:
//!                      index u32 (in the iteration's list, as `gather` numbers them),
//!                      id u32, p, Φ, ω_i, n (3 × f32 each), depth u8,
//!                      flags u8 (1 direct, 2 caustic), light u16
//!          (B+1) × 8   per bucket: its first photon u32 and the FNV-1a (32 bits) of
//!                      its photons' bytes u32 (FNV-1a's step over 32-bit
//!                      words); the last entry is (M, 0)
//! index    iterations × 24 bytes: block offset u64, cell f32, B u32, M u32, 0u32
//! footer   (24 bytes)  index offset u64, FNV-1a (64 bits) of header and index u64,
//!                      magic "SPPMEND\0"
//! ```
//!
//! The grid is the render's own ([`super::grid`]: cells as large as the iteration's
//! median radius, buckets hashed by Teschner's primes, one per photon). A file is
//! written to a temporary name and renamed when the last iteration is in, so a reader
//! sees a whole file or none. Opening checks the header, the footer, the index's
//! checksum and every block's place and header; each bucket read is checked against
//! its own checksum. A file that fails any check is refused with a message saying
//! so, and the story is computed afresh ([`story::pixel_steps`]).

pub mod read;
pub mod registry;
pub mod story;
pub mod write;

pub use read::PassFile;
pub use registry::{record_into, recorded, use_recorded, Expect};
pub use story::{pixel_steps, recorded_story};
pub use write::PassWriter;

/// The file's first bytes.
pub const MAGIC: &[u8; 8] = b"PSSPPMP\0";

/// The file's last bytes.
pub const END: &[u8; 8] = b"SPPMEND\0";

/// The layout's version: raised by any change to the layout above.
pub const FORMAT: u32 = 1;

/// Bytes of the header.
pub const HEADER: usize = 48;

/// Bytes of one photon.
pub const PHOTON: usize = 60;

/// Bytes of a block's own header.
pub const BLOCK_HEADER: usize = 16;

/// Bytes of one index entry.
pub const INDEX_ENTRY: usize = 24;

/// Bytes of the footer.
pub const FOOTER: usize = 24;

/// A bucket's checksum: FNV-1a's step taken over little-endian 32-bit words rather
/// than bytes (a photon is 15 words), four times fewer steps than byte by byte: query
/// under SPPM reads and checks one iteration's 6 MB whole. `bytes` is whole words.
pub fn fnv32(h: u32, bytes: &[u8]) -> u32 {
    bytes.chunks_exact(4).fold(h, |h, w| {
        (h ^ u32::from_le_bytes([w[0], w[1], w[2], w[3]])).wrapping_mul(0x0100_0193)
    })
}

/// FNV-1a's 32-bit offset basis.
pub const FNV32: u32 = 0x811c_9dc5;

/// FNV-1a over 64 bits (the header's and index's checksum).
pub fn fnv64(h: u64, bytes: &[u8]) -> u64 {
    bytes.iter().fold(h, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// FNV-1a's 64-bit offset basis.
pub const FNV64: u64 = 0xcbf2_9ce4_8422_2325;

/// The bytes of one block: its header, `m` photons and `b + 1` table entries.
pub fn block_len(b: u32, m: u32) -> u64 {
    BLOCK_HEADER as u64 + m as u64 * PHOTON as u64 + (b as u64 + 1) * 8
}
