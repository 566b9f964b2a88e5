//! The one hash of the run cache and check's frames: FNV-1a over 128 bits, for the
//! entries' keys and checksums, and the keys themselves.
//!
//! A run's key hashes photonscope's version, a hash of the pipeline's source
//! (crates/core/src, baked in by crates/core/build.rs), the entries' format, the
//! scene's content as loaded (not its path) and every setting. The thread count is not
//! part of it: the outputs are the same for any.

use photonscope_core::scene::Scene;
use photonscope_core::settings::Settings;

/// FNV-1a over 128 bits: a stable hash (the same on every machine and build).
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

/// The hash of `bytes`.
pub fn fnv128(bytes: &[u8]) -> u128 {
    let mut h = Fnv128::new();
    h.bytes(bytes);
    h.finish()
}

/// The hash of the scene's content as the passes read it: everything but its path,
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

/// The key of what `what` names (an entry's kind and whatever else tells it apart) of
/// `scene` (its [`scene_hash`]) at `settings`.
pub fn key(scene_hash: u128, settings: &Settings, what: &str) -> u128 {
    use std::fmt::Write as _;
    let mut h = Fnv128::new();
    let _ = write!(
        h,
        "photonscope {} source {} entries {}|{scene_hash:032x}|{settings:?}|{what}",
        env!("CARGO_PKG_VERSION"),
        photonscope_core::persist::SOURCE_HASH,
        super::store::FORMAT,
    );
    h.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// FNV-1a 128's published value for "a" (the test vector of the reference code).
    #[test]
    fn the_hash_is_fnv1a_128() {
        assert_eq!(fnv128(b"a"), 0xd228cb696f1a8caf78912b704e4a8964);
        assert_eq!(Fnv128::new().finish(), Fnv128::OFFSET);
    }
}
