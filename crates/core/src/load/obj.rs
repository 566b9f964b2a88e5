//! Wavefront OBJ meshes: positions, vertex normals and faces, flattened to triangles.
//!
//! Only the OBJ file itself is read, and only if it is a regular file under
//! [`MAX_OBJ_BYTES`]: photonscope ignores OBJ materials, so the `mtllib` files an OBJ
//! names are never opened (one naming a FIFO or /dev/zero can do no harm).
//!
//! The reader is photonscope's own, so that every error names the line and column it
//! comes from. It knows `v x y z` (a fourth coordinate w or vertex colours after it are
//! ignored), `vn x y z`, `vt` (counted, so that face indices into it can be checked,
//! and otherwise ignored) and `f` with the four vertex forms `v`, `v/vt`, `v//vn` and
//! `v/vt/vn`. Indices count from 1, or from the end of the list read so far when
//! negative (−1 is the last one; the OBJ specification's relative indices). Faces with
//! more than three corners are split into a fan of triangles. Every other statement
//! (`o`, `g`, `s`, `usemtl`, `mtllib`, points, lines, comments) is skipped. A face whose
//! corners all name a normal is smooth (its triangles carry the normals, see
//! [`crate::geometry::Normals`]); a face without normals is flat.

use crate::error::Error;
use crate::input::{shown_path, InputFile, BOM};
use glam::Vec3;
use std::path::Path;

/// Largest OBJ file read, in bytes (about 20 million triangles in a compact file).
pub const MAX_OBJ_BYTES: u64 = 1 << 30;

/// The triangles of an OBJ file. The vertex normals of the smooth ones are kept aside,
/// so that a flat mesh costs no more memory than its corner positions.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ObjMesh {
    /// Corner positions of every triangle, in the faces' order.
    pub triangles: Vec<[Vec3; 3]>,
    /// For the smooth triangles, in increasing order of their index into `triangles`:
    /// that index and the unit normals of the three corners.
    pub normals: Vec<(u32, [Vec3; 3])>,
}

impl ObjMesh {
    /// Every triangle's corners, with its corners' normals when it is smooth.
    pub fn iter(&self) -> impl Iterator<Item = ([Vec3; 3], Option<[Vec3; 3]>)> + '_ {
        let mut normals = self.normals.iter().peekable();
        self.triangles.iter().enumerate().map(move |(i, p)| {
            let n = normals.next_if(|(k, _)| *k as usize == i).map(|(_, n)| *n);
            (*p, n)
        })
    }
}

/// The triangles of every model in the OBJ file at `path`, or an input error saying why
/// it cannot be read (naming the file, and the line and column of a bad statement);
/// files over `limit` bytes are refused. Ctrl-C stops the read and the parse
/// ([`Error::Interrupted`]).
pub fn load_obj_limited(path: &Path, limit: u64) -> crate::error::Result<ObjMesh> {
    let bytes = InputFile::open(path, "OBJ file")?.read_all(
        limit,
        " (a scene's meshes must fit the memory budget, --max-memory)",
    )?;
    parse_obj(path, &bytes).map_err(|e| {
        if crate::interrupt::requested() {
            Error::Interrupted
        } else {
            Error::input(e)
        }
    })
}

/// A statement's words with the 1-based byte column each starts at.
fn words(line: &[u8]) -> impl Iterator<Item = (usize, &[u8])> {
    let mut i = 0;
    std::iter::from_fn(move || {
        while i < line.len() && line[i].is_ascii_whitespace() {
            i += 1;
        }
        if i >= line.len() {
            return None;
        }
        let start = i;
        while i < line.len() && !line[i].is_ascii_whitespace() {
            i += 1;
        }
        Some((start + 1, &line[start..i]))
    })
}

/// What one face corner names: position, texture and normal indices (0-based, checked).
struct Corner {
    v: usize,
    vn: Option<usize>,
}

/// The reader's state: the lists so far and where it is.
struct Reader<'a> {
    path: &'a Path,
    line: usize,
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    texcoords: usize,
}

impl Reader<'_> {
    fn err(&self, col: usize, msg: impl std::fmt::Display) -> String {
        format!(
            "OBJ file {}:{}:{col}: {msg}",
            shown_path(self.path),
            self.line
        )
    }

    /// Three numbers after the keyword at `col`: the x, y, z of a `v` or `vn`.
    fn vec3<'w>(
        &self,
        what: &str,
        col: usize,
        ws: &mut impl Iterator<Item = (usize, &'w [u8])>,
    ) -> Result<Vec3, String> {
        let mut xyz = [0.0f32; 3];
        let mut end = col;
        for (k, x) in xyz.iter_mut().enumerate() {
            let Some((c, w)) = ws.next() else {
                return Err(self.err(end, format!("{what} needs 3 numbers (x y z), found {k}")));
            };
            end = c + w.len();
            let s = std::str::from_utf8(w).unwrap_or("");
            *x = s.parse::<f32>().map_err(|_| {
                self.err(
                    c,
                    format!(
                        "{what} coordinate {} is not a number: {}",
                        ["x", "y", "z"][k],
                        shown(w)
                    ),
                )
            })?;
            if !x.is_finite() {
                return Err(self.err(
                    c,
                    format!(
                        "{what} coordinate {} is not finite in 32 bits: {}",
                        ["x", "y", "z"][k],
                        shown(w)
                    ),
                ));
            }
        }
        Ok(Vec3::from_array(xyz))
    }

    /// The 0-based index that OBJ index text `w` names in a list of `len` items.
    fn index(&self, col: usize, w: &[u8], list: &str, len: usize) -> Result<usize, String> {
        let s = std::str::from_utf8(w).unwrap_or("");
        let i: i64 = s
            .parse()
            .map_err(|_| self.err(col, format!("{list} index is not an integer: {}", shown(w))))?;
        let got = if i > 0 {
            (i as u64 <= len as u64).then(|| i as usize - 1)
        } else if i < 0 {
            // Relative: −1 is the last item defined so far.
            (i.unsigned_abs() <= len as u64).then(|| len - i.unsigned_abs() as usize)
        } else {
            return Err(self.err(col, format!("{list} index 0: OBJ indices count from 1")));
        };
        got.ok_or_else(|| {
            self.err(
                col,
                format!("{list} index {i} is out of range: {len} defined before this line"),
            )
        })
    }

    /// One face corner `v`, `v/vt`, `v//vn` or `v/vt/vn` at column `col`.
    fn corner(&self, col: usize, w: &[u8]) -> Result<Corner, String> {
        let parts: Vec<&[u8]> = w.split(|&b| b == b'/').collect();
        if parts.len() > 3 || parts[0].is_empty() {
            return Err(self.err(
                col,
                format!(
                    "expected a face corner v, v/vt, v//vn or v/vt/vn, found {}",
                    shown(w)
                ),
            ));
        }
        let v = self.index(col, parts[0], "vertex", self.positions.len())?;
        // Columns of the texture and normal parts, for their errors.
        let vt_col = col + parts[0].len() + 1;
        if let Some(t) = parts.get(1).filter(|t| !t.is_empty()) {
            self.index(vt_col, t, "texture coordinate", self.texcoords)?;
        }
        let vn = match parts.get(2) {
            Some(&[]) => return Err(self.err(col, format!("empty normal index in {}", shown(w)))),
            Some(n) => {
                let c = vt_col + parts[1].len() + 1;
                Some(self.index(c, n, "normal", self.normals.len())?)
            }
            None => None,
        };
        Ok(Corner { v, vn })
    }

    /// An `f` statement: its triangles (a fan from the first corner) appended to `out`.
    fn face<'w>(
        &self,
        col: usize,
        ws: impl Iterator<Item = (usize, &'w [u8])>,
        out: &mut ObjMesh,
    ) -> Result<(), String> {
        let mut corners = Vec::new();
        for (c, w) in ws {
            corners.push((c, self.corner(c, w)?));
        }
        if corners.len() < 3 {
            return Err(self.err(
                col,
                format!("a face needs at least 3 corners, found {}", corners.len()),
            ));
        }
        let with_normals = corners.iter().filter(|(_, k)| k.vn.is_some()).count();
        if with_normals != 0 && with_normals != corners.len() {
            let (c, _) = corners.iter().find(|(_, k)| k.vn.is_none()).unwrap();
            return Err(self.err(
                *c,
                "this corner names no normal but others of the face do (use one form for the whole face)",
            ));
        }
        let p = |k: &Corner| self.positions[k.v];
        let n = |k: &Corner| k.vn.map(|i| self.normals[i]);
        let (_, first) = &corners[0];
        for pair in corners[1..].windows(2) {
            let (b, c) = (&pair[0].1, &pair[1].1);
            if let (Some(x), Some(y), Some(z)) = (n(first), n(b), n(c)) {
                out.normals.push((out.triangles.len() as u32, [x, y, z]));
            }
            out.triangles.push([p(first), p(b), p(c)]);
        }
        Ok(())
    }
}

/// A word for a message: lossy UTF-8, control characters escaped, at most 40 characters.
fn shown(w: &[u8]) -> String {
    let s: String = String::from_utf8_lossy(w).chars().take(40).collect();
    format!("\"{}\"", s.escape_debug())
}

/// The triangles of OBJ text `bytes`, naming `path` in errors.
pub fn parse_obj(path: &Path, bytes: &[u8]) -> Result<ObjMesh, String> {
    let mut r = Reader {
        path,
        line: 0,
        positions: Vec::new(),
        normals: Vec::new(),
        texcoords: 0,
    };
    let mut tris = ObjMesh::default();
    // A UTF-8 byte-order mark is not part of the first line's first word.
    let bytes = bytes.strip_prefix(BOM).unwrap_or(bytes);
    for line in bytes.split(|&b| b == b'\n') {
        r.line += 1;
        if r.line.is_multiple_of(1 << 16) && crate::interrupt::requested() {
            return Err("interrupted".into());
        }
        let mut ws = words(line);
        let Some((col, key)) = ws.next() else {
            continue;
        };
        match key {
            b"v" => {
                let p = r.vec3("vertex", col, &mut ws)?;
                r.positions.push(p);
            }
            b"vn" => {
                let n = r.vec3("normal", col, &mut ws)?;
                let n = n
                    .try_normalize()
                    .ok_or_else(|| r.err(col, "normal has zero length"))?;
                r.normals.push(n);
            }
            b"vt" => r.texcoords += 1,
            b"f" => r.face(col, ws, &mut tris)?,
            _ => {}
        }
    }
    Ok(tris)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One triangle: corners and, when smooth, their normals.
    #[derive(Debug)]
    struct Tri {
        p: [Vec3; 3],
        n: Option<[Vec3; 3]>,
    }

    fn parse(text: &str) -> Result<Vec<Tri>, String> {
        let m = parse_obj(Path::new("m.obj"), text.as_bytes())?;
        Ok(m.iter().map(|(p, n)| Tri { p, n }).collect())
    }

    const SQUARE: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

    #[test]
    fn a_byte_order_mark_is_skipped() {
        let t = parse("\u{feff}v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
        assert_eq!(t.len(), 1);
        let e = parse("\u{feff}v 0 0 0\nv 1 0 0\nf 1 2 4\n").unwrap_err();
        assert!(e.contains(":3:"), "{e}");
    }

    #[test]
    fn faces_without_normals_are_flat_and_quads_become_fans() {
        let t = parse(&format!(
            "# c\nmtllib x.mtl\no a\n{SQUARE}usemtl m\nf 1 2 3 4\n"
        ))
        .unwrap();
        assert_eq!(t.len(), 2);
        assert_eq!(t[0].p, [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0)]);
        assert_eq!(t[1].p, [Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0), Vec3::Y]);
        assert!(t.iter().all(|t| t.n.is_none()));
        // v/vt is flat too; the w coordinate and windows line ends are accepted.
        let t = parse("v 0 0 0 1\r\nv 1 0 0\r\nv 0 1 0\r\nvt 0 0\r\nf 1/1 2/1 3/1\r\n").unwrap();
        assert_eq!(t.len(), 1);
        assert!(t[0].n.is_none());
    }

    #[test]
    fn both_normal_forms_are_read_and_normalised() {
        let text =
            format!("{SQUARE}vn 0 0 2\nvn 0 1 1\nvt 0 0\nf 1//1 2//2 3//1\nf 1/1/2 3/1/2 4/1/1\n");
        let t = parse(&text).unwrap();
        let up = Vec3::Z;
        let tilt = Vec3::new(0.0, 1.0, 1.0).normalize();
        assert_eq!(t[0].n, Some([up, tilt, up]));
        assert_eq!(t[1].n, Some([tilt, tilt, up]));
    }

    #[test]
    fn negative_indices_count_back_from_what_is_defined_so_far() {
        // After the first three vertices, −1 is vertex 3; the later vertex 4 does not
        // change what the first face meant.
        let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf -3//-1 -2//-1 -1//-1\nv 5 5 5\nvn 1 0 0\nf -4//-2 -3//-1 -1//-1\n";
        let t = parse(text).unwrap();
        assert_eq!(t[0].p, [Vec3::ZERO, Vec3::X, Vec3::Y]);
        assert_eq!(t[0].n, Some([Vec3::Z; 3]));
        assert_eq!(t[1].p, [Vec3::ZERO, Vec3::X, Vec3::splat(5.0)]);
        assert_eq!(t[1].n, Some([Vec3::Z, Vec3::X, Vec3::X]));
    }

    #[test]
    fn bad_indices_name_line_and_column() {
        let cases: &[(&str, &str)] = &[
            (
                "f 1 2 9\n",
                "m.obj:5:7: vertex index 9 is out of range: 4 defined",
            ),
            ("f 1 2 -5\n", "m.obj:5:7: vertex index -5 is out of range"),
            ("f 0 1 2\n", "m.obj:5:3: vertex index 0"),
            (
                "vn 0 0 1\nf 1//1 2//1 3//2\n",
                "m.obj:6:16: normal index 2 is out of range: 1 defined",
            ),
            (
                "f 1//-1 2 3\n",
                "m.obj:5:6: normal index -1 is out of range: 0 defined",
            ),
            (
                "f 1/4 2 3\n",
                "m.obj:5:5: texture coordinate index 4 is out of range",
            ),
            (
                "vn 0 0 1\nf 1//1 2 3//1\n",
                "m.obj:6:8: this corner names no normal",
            ),
            (
                "f 1 2\n",
                "m.obj:5:1: a face needs at least 3 corners, found 2",
            ),
            ("f 1/2/3/4 2 3\n", "m.obj:5:3: expected a face corner"),
            ("f 1// 2 3\n", "m.obj:5:3: empty normal index"),
            (
                "f 1 x 3\n",
                "m.obj:5:5: vertex index is not an integer: \"x\"",
            ),
            ("vn 0 0 0\n", "m.obj:5:1: normal has zero length"),
            (
                "vn 0 nan 1\n",
                "m.obj:5:6: normal coordinate y is not finite",
            ),
            (
                "vn 0 1e39 1\n",
                "m.obj:5:6: normal coordinate y is not finite",
            ),
            (
                "vn 0 1\n",
                "m.obj:5:7: normal needs 3 numbers (x y z), found 2",
            ),
            (
                "v 1 2 inf\n",
                "m.obj:5:7: vertex coordinate z is not finite",
            ),
            (
                "v 1 a 2\n",
                "m.obj:5:5: vertex coordinate y is not a number: \"a\"",
            ),
        ];
        for (tail, want) in cases {
            let e = parse(&format!("{SQUARE}{tail}")).unwrap_err();
            assert!(e.contains(want), "{tail:?}: {e}");
            assert!(e.starts_with("OBJ file m.obj:"), "{e}");
        }
    }

    #[test]
    fn bytes_that_are_not_utf8_are_an_error_or_skipped_never_a_panic() {
        assert!(parse("v 0 0 \u{fffd}\n").is_err());
        let mut b = SQUARE.as_bytes().to_vec();
        b.extend_from_slice(b"# \xff\xfe\nf 1 2 \xff\n");
        let e = parse_obj(Path::new("m.obj"), &b).unwrap_err();
        assert!(
            e.contains("m.obj:6:7: vertex index is not an integer"),
            "{e}"
        );
    }
}
