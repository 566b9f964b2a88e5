//! The compact photon record stored in the kd-tree: 20 bytes, as in Jensen's
//! implementation (section 7.2 and appendix B of the book).
//!
//! | bytes | field | encoding |
//! |---|---|---|
//! | 0–11 | position | three `f32` |
//! | 12–15 | power Φ | Ward's RGBE shared exponent: three 8-bit mantissas and one exponent |
//! | 16–17 | incoming direction ω_i | Jensen's θ and φ, one byte each |
//! | 18–19 | surface normal, split axis, flags | 6 + 6 bits octahedral normal, 2 bits axis, 2 bits flags |
//!
//! Jensen's record keeps only the split axis in its last 2 bytes. photonscope also packs
//! the surface normal there (octahedral mapping, Meyer et al. 2010), because the
//! estimate rejects photons whose surface disagrees with the query's, and two flags: the
//! photon arrived straight from the light (direct) or through specular surfaces only
//! (caustic).

use crate::material::Rgb;
use crate::record::PhotonFlags;
use glam::Vec3;
use std::f32::consts::PI;
use std::sync::OnceLock;

/// Split axis value of a node without children.
pub const LEAF: u8 = 3;

const AXIS_SHIFT: u16 = 12;
const DIRECT_BIT: u16 = 1 << 14;
const CAUSTIC_BIT: u16 = 1 << 15;
/// Octahedral coordinates use 63 levels (0..=62) so that 0 is exact.
const OCT_LEVELS: f32 = 62.0;

/// A photon as stored in the map.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Photon {
    /// Position (the hot field of every kd-tree search).
    pub pos: [f32; 3],
    rgbe: [u8; 4],
    theta: u8,
    phi: u8,
    bits: u16,
}

struct Tables {
    cos_theta: [f32; 256],
    sin_theta: [f32; 256],
    cos_phi: [f32; 256],
    sin_phi: [f32; 256],
}

fn tables() -> &'static Tables {
    static T: OnceLock<Tables> = OnceLock::new();
    T.get_or_init(|| {
        let mut t = Tables {
            cos_theta: [0.0; 256],
            sin_theta: [0.0; 256],
            cos_phi: [0.0; 256],
            sin_phi: [0.0; 256],
        };
        for i in 0..256 {
            // Each byte stands for the centre of its bin.
            let theta = (i as f32 + 0.5) * (PI / 256.0);
            let phi = (i as f32 + 0.5) * (2.0 * PI / 256.0) - PI;
            t.cos_theta[i] = theta.cos();
            t.sin_theta[i] = theta.sin();
            t.cos_phi[i] = phi.cos();
            t.sin_phi[i] = phi.sin();
        }
        t
    })
}

/// [`decode_normal`] of every 12-bit code.
fn normal_table() -> &'static [Vec3] {
    static T: OnceLock<Vec<Vec3>> = OnceLock::new();
    T.get_or_init(|| (0..4096u16).map(decode_normal).collect())
}

/// Ward's RGBE encoding, rounding each mantissa to nearest.
pub fn encode_rgbe(c: Rgb) -> [u8; 4] {
    let v = c.max_element();
    if !(v > 1e-32) || !v.is_finite() {
        return [0; 4];
    }
    // v = m · 2^e with m in [0.5, 1).
    let e = ((v.to_bits() >> 23) & 0xff) as i32 - 126;
    let scale = f32::from_bits(((127 + 8 - e) as u32) << 23);
    let q = |x: f32| (x * scale + 0.5).floor().clamp(0.0, 255.0) as u8;
    [q(c.x), q(c.y), q(c.z), (e + 128) as u8]
}

/// Inverse of [`encode_rgbe`].
pub fn decode_rgbe(b: [u8; 4]) -> Rgb {
    if b[3] == 0 {
        return Rgb::ZERO;
    }
    let e = b[3] as i32 - 128 - 8;
    let f = f32::from_bits(((127 + e) as u32) << 23);
    Rgb::new(b[0] as f32 * f, b[1] as f32 * f, b[2] as f32 * f)
}

/// Jensen's θ/φ bytes of a unit direction.
pub fn encode_direction(d: Vec3) -> (u8, u8) {
    let theta = d.z.clamp(-1.0, 1.0).acos() * (256.0 / PI);
    let phi = (d.y.atan2(d.x) + PI) * (256.0 / (2.0 * PI));
    (
        (theta as i32).clamp(0, 255) as u8,
        (phi as i32).clamp(0, 255) as u8,
    )
}

/// Inverse of [`encode_direction`] (the centre of the θ/φ bin).
#[inline]
pub fn decode_direction(theta: u8, phi: u8) -> Vec3 {
    let t = tables();
    let st = t.sin_theta[theta as usize];
    Vec3::new(
        st * t.cos_phi[phi as usize],
        st * t.sin_phi[phi as usize],
        t.cos_theta[theta as usize],
    )
}

/// Octahedral encoding of a unit normal in 6 + 6 bits.
pub fn encode_normal(n: Vec3) -> u16 {
    let l1 = n.x.abs() + n.y.abs() + n.z.abs();
    let (mut u, mut v) = (n.x / l1, n.y / l1);
    if n.z < 0.0 {
        let (au, av) = (u.abs(), v.abs());
        u = (1.0 - av) * u.signum();
        v = (1.0 - au) * v.signum();
    }
    let q =
        |x: f32| (((x + 1.0) * 0.5 * OCT_LEVELS).round() as i32).clamp(0, OCT_LEVELS as i32) as u16;
    q(u) | (q(v) << 6)
}

/// Inverse of [`encode_normal`].
#[inline]
pub fn decode_normal(bits: u16) -> Vec3 {
    let u = (bits & 63) as f32 * (2.0 / OCT_LEVELS) - 1.0;
    let v = ((bits >> 6) & 63) as f32 * (2.0 / OCT_LEVELS) - 1.0;
    let z = 1.0 - u.abs() - v.abs();
    let (x, y) = if z < 0.0 {
        ((1.0 - v.abs()) * u.signum(), (1.0 - u.abs()) * v.signum())
    } else {
        (u, v)
    };
    Vec3::new(x, y, z).normalize()
}

impl Photon {
    /// Packs a photon at `p` with power `power`, incoming direction `wi` (unit, pointing
    /// back towards where the photon came from) and unit surface normal `n`.
    pub fn new(p: Vec3, power: Rgb, wi: Vec3, n: Vec3, flags: PhotonFlags) -> Self {
        let (theta, phi) = encode_direction(wi);
        let mut bits = encode_normal(n) | ((LEAF as u16) << AXIS_SHIFT);
        if flags.direct {
            bits |= DIRECT_BIT;
        }
        if flags.caustic {
            bits |= CAUSTIC_BIT;
        }
        Photon {
            pos: p.to_array(),
            rgbe: encode_rgbe(power),
            theta,
            phi,
            bits,
        }
    }

    /// Position.
    #[inline]
    pub fn position(&self) -> Vec3 {
        Vec3::from_array(self.pos)
    }

    /// Power Φ, decoded from RGBE.
    #[inline]
    pub fn power(&self) -> Rgb {
        decode_rgbe(self.rgbe)
    }

    /// Unit incoming direction ω_i (towards where the photon came from).
    #[inline]
    pub fn wi(&self) -> Vec3 {
        decode_direction(self.theta, self.phi)
    }

    /// Unit normal of the surface the photon was stored on, on the side it arrived from.
    ///
    /// Read from a table of all 4096 decoded codes: every estimate tests the normal of
    /// each candidate photon, and the table saves the square root and division of
    /// `decode_normal` (with bit-identical results).
    #[inline]
    pub fn normal(&self) -> Vec3 {
        normal_table()[(self.bits & 0x0fff) as usize]
    }

    /// The kd-tree split axis of this node (0, 1, 2), or `LEAF`.
    #[inline]
    pub fn axis(&self) -> u8 {
        ((self.bits >> AXIS_SHIFT) & 3) as u8
    }

    /// Everything the record holds except its kd-tree split axis, as five words: equal
    /// keys mean photons that no estimate can tell apart.
    pub fn identity(&self) -> [u32; 5] {
        let b = self.bits & !(3 << AXIS_SHIFT);
        [
            self.pos[0].to_bits(),
            self.pos[1].to_bits(),
            self.pos[2].to_bits(),
            u32::from_le_bytes(self.rgbe),
            (self.theta as u32) | ((self.phi as u32) << 8) | ((b as u32) << 16),
        ]
    }

    /// The record with its four power bytes replaced by `tag`: the irradiance map's
    /// points carry the index of their precomputed irradiance there instead of a power.
    pub fn with_tag(mut self, tag: u32) -> Self {
        self.rgbe = tag.to_le_bytes();
        self
    }

    /// The four power bytes read as a number (see [`Photon::with_tag`]).
    #[inline]
    pub fn tag(&self) -> u32 {
        u32::from_le_bytes(self.rgbe)
    }

    /// Sets the kd-tree split axis.
    #[inline]
    pub fn set_axis(&mut self, axis: u8) {
        self.bits = (self.bits & !(3 << AXIS_SHIFT)) | ((axis as u16 & 3) << AXIS_SHIFT);
    }

    /// The photon's flags.
    #[inline]
    pub fn flags(&self) -> PhotonFlags {
        PhotonFlags {
            direct: self.bits & DIRECT_BIT != 0,
            caustic: self.bits & CAUSTIC_BIT != 0,
        }
    }
}

/// The 20-byte record as it is, field by field (the run cache keeps maps so).
impl crate::persist::Persist for Photon {
    fn put(&self, w: &mut crate::persist::Writer) {
        let Photon {
            pos,
            rgbe,
            theta,
            phi,
            bits,
        } = self;
        pos.put(w);
        w.bytes(rgbe);
        w.bytes(&[*theta, *phi]);
        bits.put(w);
    }
    fn take(r: &mut crate::persist::Reader) -> Option<Self> {
        let pos = <[f32; 3]>::take(r)?;
        let rgbe = r.array()?;
        let [theta, phi] = r.array()?;
        let bits = u16::take(r)?;
        Some(Photon {
            pos,
            rgbe,
            theta,
            phi,
            bits,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn record_is_twenty_bytes() {
        assert_eq!(std::mem::size_of::<Photon>(), 20);
    }

    #[test]
    fn rgbe_round_trip_is_close() {
        for c in [
            Rgb::new(0.63, 0.065, 0.05),
            Rgb::new(1e-6, 3e-6, 2e-6),
            Rgb::new(1234.0, 0.0, 17.0),
        ] {
            let d = decode_rgbe(encode_rgbe(c));
            let m = c.max_element();
            assert!(
                (d - c).abs().max_element() <= m / 256.0 + 1e-12,
                "{c} -> {d}"
            );
        }
        assert_eq!(decode_rgbe(encode_rgbe(Rgb::ZERO)), Rgb::ZERO);
    }

    #[test]
    fn direction_and_normal_round_trip() {
        let dirs = [
            Vec3::Z,
            Vec3::NEG_Z,
            Vec3::X,
            Vec3::new(0.3, -0.5, 0.81).normalize(),
            Vec3::new(-0.7, -0.1, -0.7).normalize(),
        ];
        for d in dirs {
            let (t, p) = encode_direction(d);
            assert!(decode_direction(t, p).dot(d) > 0.9995, "{d}");
            assert!(decode_normal(encode_normal(d)).dot(d) > 0.998, "{d}");
        }
        // Axis-aligned normals, the common case on walls, are exact.
        for d in [
            Vec3::X,
            Vec3::NEG_X,
            Vec3::Y,
            Vec3::NEG_Y,
            Vec3::Z,
            Vec3::NEG_Z,
        ] {
            assert!((decode_normal(encode_normal(d)) - d).length() < 1e-6, "{d}");
        }
    }

    #[test]
    fn axis_and_flags_share_bits_with_the_normal() {
        let mut p = Photon::new(
            Vec3::ONE,
            Rgb::ONE,
            Vec3::Y,
            Vec3::NEG_X,
            PhotonFlags {
                direct: true,
                caustic: false,
            },
        );
        p.set_axis(2);
        assert_eq!(p.axis(), 2);
        for code in [0u16, 1, 63, 64, 2000, 4095] {
            assert_eq!(normal_table()[code as usize], decode_normal(code));
        }
        assert!(p.flags().direct && !p.flags().caustic);
        assert!((p.normal() - Vec3::NEG_X).length() < 1e-6);
    }
}
