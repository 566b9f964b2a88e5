//! Another renderer's photon map on disk: CSV, JSON Lines, or photonscope's own
//! photons.json, read strictly into the records photonscope's own maps are made of.
//!
//! CSV: a header line naming the columns, then one photon a line. Required columns
//! `x,y,z` (position), `r,g,b` (power, W), `wx,wy,wz` (the unit incoming direction ω_i,
//! pointing away from the surface towards where the photon came from); optional
//! `nx,ny,nz` (the surface normal on the photon's side, all three or none), `map`
//! (`global` or `caustic`; empty is global) and `depth` (bounces before this hit, a
//! whole number from 0 to 255: 0 = direct light, which the jensen method leaves out of
//! its global estimate; 1 when not given). Other columns are ignored; a column named
//! twice is refused. JSON Lines: one object a line with `p`, `power`, `wi` (arrays of 3
//! numbers), optional `n`, `map` (a string), `depth` (a whole number); `null` is the same
//! as leaving a field out; other keys are ignored; a key given twice is refused. In both,
//! blank lines and lines starting with `#` are skipped, except `# emitted: N` (photons
//! emitted for the global map) or `# emitted: global N, caustic M`, which say how many
//! photons were emitted per map. A UTF-8 byte-order mark is skipped.
//!
//! Every error names the file, the line and the column (`map.csv:13:7: g: ...`), every
//! value echoed is escaped and cut ([`crate::input::shown_value`]). The streamed formats
//! are read a line at a time ([`crate::input::Lines`]) and never hold more than the
//! photons the caller allows ([`PhotonFileReader::read`]); Ctrl-C stops the read, the
//! search for the surfaces under the photons and the kd-tree build ([`maps_from_file`]).

use crate::error::{Error, Result};
use crate::input::locate::{duplicate_key, line_col, locate, Segment};
use crate::input::{column, shown_value, ErrorSource, InputFile};
use crate::photon::{compact, MapKind, PhotonFlags, TracedPhoton};
use crate::scene::Scene;
use glam::Vec3;
use rayon::prelude::*;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// The longest line a streamed photon file may have, in bytes.
pub const MAX_LINE: usize = 64 << 20;

/// The largest photons.json read (it is parsed whole).
pub const MAX_PHOTONS_JSON_BYTES: u64 = 1 << 30;

/// Bytes of memory that parsing photons.json takes per byte of it, at most (its JSON tree).
pub const JSON_TREE_BYTES_PER_BYTE: u64 = 8;

/// The shortest line that can hold a photon (`0,0,0,0,0,0,0,0,1` and its newline): with
/// no photon line in the sample, the file's size over this is the estimate.
pub const MIN_PHOTON_LINE: u64 = 18;

/// Bytes of a streamed file sampled for the estimate of its photon count.
pub const SAMPLE_BYTES: u64 = 1 << 20;

/// Bytes the reader holds per photon: the record and its surface, and room to grow
/// (the lists grow by a quarter at a time).
pub const BYTES_PER_FILE_PHOTON: u64 =
    (std::mem::size_of::<TracedPhoton>() + std::mem::size_of::<Option<u32>>()) as u64 * 5 / 4;

/// A photon file's format.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
pub enum PhotonFormat {
    /// `.csv`.
    #[serde(rename = "csv")]
    Csv,
    /// `.jsonl` or `.ndjson`.
    #[serde(rename = "jsonl")]
    JsonLines,
    /// photonscope's photons.json (`.json`), from `photonscope dump`.
    #[serde(rename = "photons.json")]
    PhotonsJson,
}

impl PhotonFormat {
    /// "csv", "jsonl" or "photons.json".
    pub fn name(self) -> &'static str {
        match self {
            PhotonFormat::Csv => "csv",
            PhotonFormat::JsonLines => "jsonl",
            PhotonFormat::PhotonsJson => "photons.json",
        }
    }

    /// The format of `path`, by its extension.
    pub fn of(path: &Path) -> Result<Self> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase());
        match ext.as_deref() {
            Some("csv") => Ok(PhotonFormat::Csv),
            Some("jsonl") | Some("ndjson") => Ok(PhotonFormat::JsonLines),
            Some("json") => Ok(PhotonFormat::PhotonsJson),
            _ => Err(Error::input(format!(
                "{}: unknown photon file extension; use .csv, .jsonl or photonscope's photons.json",
                crate::input::shown_path(path)
            ))),
        }
    }
}

impl std::fmt::Display for PhotonFormat {
    /// The name, as the JSON and the text write it.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One map's photons as a file gives them.
#[derive(Clone, Debug, Default)]
pub struct FileMap {
    /// The photons, in file order, as photonscope's own passes store them: `id` is the
    /// photon's index in the file, `n` the normal given or the surface's under it.
    pub photons: Vec<TracedPhoton>,
    /// For each photon, the object it lies on (from the scene's geometry), if one is found.
    pub objects: Vec<Option<u32>>,
    /// Photons emitted for this map, when the file says (`# emitted:`, photons.json).
    pub emitted: Option<u64>,
}

/// What a file's photons carry besides position, power and direction.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Carries {
    /// Photons with a normal given (the others get the surface's under them).
    pub normals: u64,
    /// Photons with a depth given (the others are taken as indirect, depth 1).
    pub depth: u64,
    /// Photons with a map named (the others are global).
    pub maps: u64,
}

/// A photon file read: where it came from, what it carries, and its photons map by map.
#[derive(Clone, Debug)]
pub struct PhotonFile {
    /// The file.
    pub path: PathBuf,
    /// Its format.
    pub format: PhotonFormat,
    /// What its photons carry.
    pub carries: Carries,
    /// The global map's photons.
    pub global: FileMap,
    /// The caustic map's photons.
    pub caustic: FileMap,
}

impl PhotonFile {
    /// The photons of `kind`.
    pub fn map(&self, kind: MapKind) -> &FileMap {
        match kind {
            MapKind::Global => &self.global,
            MapKind::Caustic => &self.caustic,
        }
    }

    /// Where its photons came from: the provenance every map built from it keeps.
    pub fn origin(&self) -> MapOrigin {
        let counts = |m: &FileMap| OriginCounts {
            photons: m.photons.len() as u64,
            emitted: m.emitted,
            depths: m.photons.iter().fold([0u64; 4], |mut d, p| {
                d[(p.depth as usize).min(3)] += 1;
                d
            }),
        };
        MapOrigin {
            path: self.path.clone(),
            format: self.format,
            carries: self.carries,
            global: counts(&self.global),
            caustic: counts(&self.caustic),
        }
    }
}

/// A photon map from elsewhere: the one notion of it. Photon maps built from another
/// program's file ([`maps_from_file`]) carry it in [`crate::photon::PhotonMaps::origin`];
/// photonscope's own maps carry none. Every view that shows such a map (text headers,
/// figure subtitles, manifests, the page) renders its provenance from this.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MapOrigin {
    /// The file read.
    pub path: PathBuf,
    /// Its format.
    pub format: PhotonFormat,
    /// What its photons carry besides position, power and direction.
    pub carries: Carries,
    /// The global map's counts.
    pub global: OriginCounts,
    /// The caustic map's counts.
    pub caustic: OriginCounts,
}

impl MapOrigin {
    /// The counts of `kind`.
    pub fn map(&self, kind: MapKind) -> &OriginCounts {
        match kind {
            MapKind::Global => &self.global,
            MapKind::Caustic => &self.caustic,
        }
    }

    /// Photons in the file, both maps.
    pub fn photons(&self) -> u64 {
        self.global.photons + self.caustic.photons
    }

    /// The file as messages show it (escaped, cut).
    pub fn shown(&self) -> String {
        crate::input::shown_path(&self.path)
    }

    /// The file's name (its last component), for titles and subtitles.
    pub fn file_name(&self) -> String {
        let name = self
            .path
            .file_name()
            .unwrap_or_else(|| self.path.as_os_str());
        crate::input::shown_path(Path::new(name))
    }
}

/// One map's counts in a photon file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OriginCounts {
    /// Photons of the map in the file.
    pub photons: u64,
    /// Photons emitted for it, when the file says.
    pub emitted: Option<u64>,
    /// Its photons by depth: 0 (direct), 1, 2, 3 and more.
    pub depths: [u64; 4],
}

/// What a photon file will take before it is read: its size and about how many photons
/// it holds.
#[derive(Clone, Debug, PartialEq)]
pub struct Estimate {
    /// The file's size in bytes.
    pub bytes: u64,
    /// About how many photons it holds.
    pub photons: u64,
    /// Bytes that reading takes besides the photons (photons.json's JSON tree).
    pub parse_bytes: u64,
    /// How the count was estimated, for messages.
    pub how: String,
}

/// A photon file opened, its format known and its photon count estimated, not yet read.
#[derive(Debug)]
pub struct PhotonFileReader {
    file: InputFile,
    format: PhotonFormat,
    estimate: Estimate,
}

impl PhotonFileReader {
    /// Opens the photon file at `path` (a regular file; the extension gives the format)
    /// and estimates its photon count from its first [`SAMPLE_BYTES`].
    pub fn open(path: &Path) -> Result<Self> {
        // A FIFO or a device is refused as such, whatever its name.
        let mut file = InputFile::open(path, "photon map")?;
        let format = PhotonFormat::of(path)?;
        let bytes = file.len();
        let estimate = if format == PhotonFormat::PhotonsJson {
            file.check_limit(MAX_PHOTONS_JSON_BYTES, " (photons.json is parsed whole)")?;
            // A photon of photons.json takes at least about 150 bytes of text.
            Estimate {
                bytes,
                photons: bytes / 150,
                parse_bytes: bytes.saturating_mul(JSON_TREE_BYTES_PER_BYTE),
                how: "about 150 bytes of photons.json a photon".into(),
            }
        } else {
            let head = file.sample(SAMPLE_BYTES)?;
            sample_estimate(&head, bytes, format)
        };
        Ok(PhotonFileReader {
            file,
            format,
            estimate,
        })
    }

    /// The estimate made when it was opened.
    pub fn estimate(&self) -> &Estimate {
        &self.estimate
    }

    /// Reads the photons, at most `max_photons` of them (more is an input error at the
    /// line that passes the limit, naming the memory budget), and finds the surface
    /// under each in `scene`.
    pub fn read(self, scene: &Scene, max_photons: u64) -> Result<PhotonFile> {
        let max = max_photons.min(u32::MAX as u64);
        let path = self.file.path().to_path_buf();
        let mut acc = Accumulator::new(max, self.estimate.photons);
        match self.format {
            PhotonFormat::Csv | PhotonFormat::JsonLines => {
                read_lines(self.file, self.format, &mut acc)?
            }
            PhotonFormat::PhotonsJson => read_dump(self.file, &mut acc)?,
        }
        let Accumulator {
            mut global,
            mut caustic,
            carries,
            ..
        } = acc;
        for m in [&mut global, &mut caustic] {
            find_surfaces(scene, m)?;
        }
        Ok(PhotonFile {
            path,
            format: self.format,
            carries,
            global,
            caustic,
        })
    }
}

/// The photon count of a streamed file from the lines in its first bytes `head`: the
/// photon lines seen there, scaled to the file's size.
fn sample_estimate(head: &[u8], bytes: u64, format: PhotonFormat) -> Estimate {
    let whole = head.len() as u64 >= bytes;
    // Only whole lines count; the last line of a partial sample may be cut.
    let upto = if whole {
        head.len()
    } else {
        head.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1)
    };
    let mut lines = 0u64;
    let mut header = format == PhotonFormat::Csv;
    for l in head[..upto].split(|&b| b == b'\n') {
        let t = l.trim_ascii();
        let t = t.strip_prefix(crate::input::BOM).unwrap_or(t);
        if t.is_empty() || t.starts_with(b"#") {
            continue;
        }
        if header {
            header = false;
            continue;
        }
        lines += 1;
    }
    let (photons, how) = if whole {
        (lines, "counted".to_string())
    } else if lines == 0 {
        (
            bytes / MIN_PHOTON_LINE,
            format!(
                "no photon in its first {} bytes; at least {MIN_PHOTON_LINE} bytes a photon",
                upto
            ),
        )
    } else {
        let per = upto as f64 / lines as f64;
        (
            (bytes as f64 / per).ceil() as u64,
            format!("{per:.0} bytes a photon in its first {upto} bytes"),
        )
    };
    Estimate {
        bytes,
        photons,
        parse_bytes: 0,
        how,
    }
}

/// One photon's fields before its surface is found.
struct Raw {
    map: MapKind,
    p: Vec3,
    power: Vec3,
    wi: Vec3,
    /// Zero when the file gives none (a given normal of zero length is refused).
    n: Vec3,
    depth: u8,
}

/// A field of a photon, for placing a message.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Field {
    Power(usize),
    Wi,
    Normal,
}

/// The checks every photon passes whatever its format: power finite and not negative,
/// a unit incoming direction (normalised; lengths within 1 ± 2 % are taken as rounding),
/// a normal of non-zero length (normalised).
fn check_raw(r: Raw) -> std::result::Result<Raw, (Field, String)> {
    for k in 0..3 {
        if r.power[k] < 0.0 {
            return Err((
                Field::Power(k),
                format!("is {}, negative; a photon's power may not be", r.power[k]),
            ));
        }
    }
    let l = r.wi.length();
    if !((l - 1.0).abs() <= 0.02) {
        return Err((
            Field::Wi,
            format!("the incoming direction has length {l}; it must be a unit vector"),
        ));
    }
    let n = if r.n == Vec3::ZERO {
        Vec3::ZERO
    } else {
        r.n.try_normalize()
            .ok_or((Field::Normal, "the normal has zero length".to_string()))?
    };
    Ok(Raw {
        wi: r.wi / l,
        n,
        ..r
    })
}

/// The photons read so far, within the limit, and the maps' power totals.
struct Accumulator {
    max: u64,
    global: FileMap,
    caustic: FileMap,
    carries: Carries,
    /// Per map, the total power per channel in 64 bits.
    totals: [[f64; 3]; 2],
    count: u64,
}

impl Accumulator {
    fn new(max: u64, estimate: u64) -> Self {
        let mut a = Accumulator {
            max,
            global: FileMap::default(),
            caustic: FileMap::default(),
            carries: Carries::default(),
            totals: [[0.0; 3]; 2],
            count: 0,
        };
        // Room for the estimate at once (within the limit); the lists grow from there.
        let first = estimate.min(max).min(1 << 26) as usize;
        let _ = a.global.photons.try_reserve_exact(first);
        let _ = a.global.objects.try_reserve_exact(first);
        a
    }

    /// Adds a checked photon; `at` places a message at one of its fields. Refuses the
    /// photon past the limit and the one whose map's total power leaves the 32-bit range.
    fn push(
        &mut self,
        r: Raw,
        given: (bool, bool, bool),
        at: &dyn Fn(Option<Field>, String) -> Error,
    ) -> Result<()> {
        if self.count >= self.max {
            return Err(at(
                None,
                format!(
                    "the file holds more than {} photons, more than fit the memory budget (lower the photon count, or raise --max-memory)",
                    self.max
                ),
            ));
        }
        let which = (r.map == MapKind::Caustic) as usize;
        for k in 0..3 {
            self.totals[which][k] += r.power[k] as f64;
            if self.totals[which][k] > f32::MAX as f64 {
                return Err(at(
                    Some(Field::Power(k)),
                    format!(
                        "the {} map's total power reaches {:.3e} W with this photon, more than a 32-bit float holds ({:.3e}): photonscope's estimates sum photon powers in 32 bits",
                        r.map.name(),
                        self.totals[which][k],
                        f32::MAX
                    ),
                ));
            }
        }
        let m = if r.map == MapKind::Caustic {
            &mut self.caustic
        } else {
            &mut self.global
        };
        if m.photons.len() == m.photons.capacity() {
            let room = (m.photons.len() / 4)
                .max(4096)
                .min((self.max - self.count) as usize);
            if m.photons.try_reserve_exact(room).is_err()
                || m.objects.try_reserve_exact(room).is_err()
            {
                return Err(at(
                    None,
                    format!(
                        "no memory for more than {} photons (lower the photon count, or --max-memory)",
                        self.count
                    ),
                ));
            }
        }
        m.photons.push(TracedPhoton {
            id: self.count as u32,
            p: r.p,
            power: r.power,
            wi: r.wi,
            n: r.n,
            depth: r.depth,
            light: 0,
            flags: PhotonFlags {
                direct: r.depth == 0,
                caustic: r.map == MapKind::Caustic,
            },
        });
        m.objects.push(None);
        self.count += 1;
        let c = &mut self.carries;
        c.normals += given.0 as u64;
        c.depth += given.1 as u64;
        c.maps += given.2 as u64;
        Ok(())
    }

    /// Sets the emitted counts a comment gives; a second such comment is refused.
    fn emitted(&mut self, kind: MapKind, n: u64) -> std::result::Result<(), String> {
        let m = if kind == MapKind::Caustic {
            &mut self.caustic
        } else {
            &mut self.global
        };
        if m.emitted.is_some() {
            return Err(format!(
                "the {} map's emitted count is given twice",
                kind.name()
            ));
        }
        m.emitted = Some(n);
        Ok(())
    }
}

/// The counts an `# emitted:` comment gives, or the byte offset of what is wrong in it
/// and why.
type Emitted = std::result::Result<Vec<(MapKind, u64)>, (usize, String)>;

/// `# emitted: N` or `# emitted: global N, caustic M`: the counts, or `None` for
/// another comment.
fn emitted_comment(line: &str) -> Option<Emitted> {
    let body = line.strip_prefix('#')?.trim_start();
    let rest = body.strip_prefix("emitted:")?;
    let mut at = line.len() - rest.len();
    let mut out = Vec::new();
    for part in rest.split(',') {
        let t = part.trim();
        let off = at + (part.len() - part.trim_start().len());
        at += part.len() + 1;
        let (kind, num) = match t.split_once(char::is_whitespace) {
            Some(("global", n)) => (MapKind::Global, n.trim()),
            Some(("caustic", n)) => (MapKind::Caustic, n.trim()),
            _ => (MapKind::Global, t),
        };
        match num.parse::<u64>() {
            Ok(n) if n > 0 => out.push((kind, n)),
            _ => {
                return Some(Err((
                    off,
                    format!(
                        "# emitted: {} is not a photon count; write `# emitted: N` or `# emitted: global N, caustic M`",
                        shown_value(t)
                    ),
                )))
            }
        }
    }
    Some(Ok(out))
}

/// A CSV header's columns: the required ones' indices and the optional ones'.
struct Columns {
    names: Vec<String>,
    need: [usize; 9],
    normal: Option<[usize; 3]>,
    map: Option<usize>,
    depth: Option<usize>,
}

/// Fields of a CSV line: each trimmed, with the byte offset it starts at.
fn fields(line: &str) -> Vec<(usize, &str)> {
    let mut out = Vec::with_capacity(16);
    let mut start = 0;
    for f in line.split(',') {
        let lead = f.len() - f.trim_start().len();
        out.push((start + lead, f.trim()));
        start += f.len() + 1;
    }
    out
}

const NEED: [&str; 9] = ["x", "y", "z", "r", "g", "b", "wx", "wy", "wz"];

fn csv_header(src: &ErrorSource, n: usize, line: &str) -> Result<Columns> {
    let f = fields(line);
    let names: Vec<String> = f.iter().map(|(_, c)| c.to_ascii_lowercase()).collect();
    for (j, name) in names.iter().enumerate() {
        if let Some(first) = names[..j].iter().position(|c| c == name) {
            return Err(src.at(
                n,
                column(line, f[j].0),
                format!(
                    "the header names column {} twice (fields {} and {}); each column may appear once",
                    shown_value(name),
                    first + 1,
                    j + 1
                ),
            ));
        }
    }
    let col = |name: &str| names.iter().position(|c| c == name);
    let mut need = [0usize; 9];
    for (k, name) in NEED.iter().enumerate() {
        need[k] = col(name).ok_or_else(|| {
            src.at(
                n,
                1,
                format!("the header has no column `{name}` (needed: x,y,z,r,g,b,wx,wy,wz)"),
            )
        })?;
    }
    let normal = match (col("nx"), col("ny"), col("nz")) {
        (Some(a), Some(b), Some(c)) => Some([a, b, c]),
        (None, None, None) => None,
        _ => {
            return Err(src.at(
                n,
                1,
                "the header names some of nx,ny,nz but not all three; give the normal whole or not at all",
            ))
        }
    };
    Ok(Columns {
        normal,
        map: col("map"),
        depth: col("depth"),
        need,
        names,
    })
}

/// A map's name as a CSV field or a JSON string gives it.
fn map_named(s: &str) -> std::result::Result<MapKind, String> {
    match s {
        "" | "global" => Ok(MapKind::Global),
        "caustic" => Ok(MapKind::Caustic),
        o => Err(format!("{} is not global or caustic", shown_value(o))),
    }
}

/// A depth as a number: a whole number from 0 to 255.
fn depth_of(v: f64, written: &str) -> std::result::Result<u8, String> {
    if v.is_finite() && v.fract() == 0.0 && (0.0..=255.0).contains(&v) {
        Ok(v as u8)
    } else {
        Err(format!(
            "{} is not a whole number from 0 to 255 (the bounces before this hit; 0 is direct light)",
            shown_value(written)
        ))
    }
}

fn csv_photon(
    src: &ErrorSource,
    n: usize,
    line: &str,
    c: &Columns,
    acc: &mut Accumulator,
) -> Result<()> {
    let f = fields(line);
    if f.len() != c.names.len() {
        let col = if f.len() > c.names.len() {
            column(line, f[c.names.len()].0)
        } else {
            column(line, line.len())
        };
        return Err(src.at(
            n,
            col,
            format!(
                "the line has {} fields but the header names {} columns",
                f.len(),
                c.names.len()
            ),
        ));
    }
    let at =
        |j: usize, why: String| src.at(n, column(line, f[j].0), format!("{}: {why}", c.names[j]));
    let num = |j: usize| -> Result<f32> {
        let s = f[j].1;
        match s.parse::<f32>() {
            Ok(v) if v.is_finite() => Ok(v),
            Ok(_) if s.parse::<f64>().is_ok_and(f64::is_finite) => Err(at(
                j,
                format!("{} is not finite in 32 bits", shown_value(s)),
            )),
            _ => Err(at(j, format!("{} is not a finite number", shown_value(s)))),
        }
    };
    let v3 = |[a, b, cc]: [usize; 3]| -> Result<Vec3> { Ok(Vec3::new(num(a)?, num(b)?, num(cc)?)) };
    let p = v3([c.need[0], c.need[1], c.need[2]])?;
    let power = v3([c.need[3], c.need[4], c.need[5]])?;
    let wi = v3([c.need[6], c.need[7], c.need[8]])?;
    let nv = match c.normal {
        Some(idx) => v3(idx)?,
        None => Vec3::ZERO,
    };
    let map = match c.map {
        Some(j) => map_named(f[j].1).map_err(|e| at(j, e))?,
        None => MapKind::Global,
    };
    let depth = match c.depth {
        Some(j) => {
            let s = f[j].1;
            depth_of(s.parse::<f64>().unwrap_or(f64::NAN), s).map_err(|e| at(j, e))?
        }
        None => 1,
    };
    let place = |fld: Option<Field>, why: String| match fld {
        Some(Field::Power(k)) => at(c.need[3 + k], why),
        Some(Field::Wi) => at(c.need[6], why),
        Some(Field::Normal) => at(c.normal.map_or(0, |i| i[0]), why),
        None => src.at(n, 1, why),
    };
    let raw = check_raw(Raw {
        map,
        p,
        power,
        wi,
        n: nv,
        depth,
    })
    .map_err(|(fld, why)| place(Some(fld), why))?;
    let given = (
        c.normal.is_some(),
        c.depth.is_some(),
        c.map.is_some_and(|j| !f[j].1.is_empty()),
    );
    acc.push(raw, given, &place)
}

/// A JSON value described for a message: "the number 5", "the string `x`", "a list of 2".
fn described(v: &Value) -> String {
    match v {
        Value::Null => "null".into(),
        Value::Bool(b) => format!("{b}"),
        Value::Number(n) => format!("the number {}", shown_value(&n.to_string())),
        Value::String(s) => format!("the string {}", shown_value(s)),
        Value::Array(a) => format!("a list of {} values", a.len()),
        Value::Object(_) => "an object".into(),
    }
}

/// A JSON text whose fields are placed by line and column: one line of a JSON Lines
/// file (`line` is its number), or a whole photons.json.
struct JsonText<'a> {
    src: &'a ErrorSource,
    text: &'a str,
    line: Option<usize>,
}

impl JsonText<'_> {
    fn at_offset(&self, off: usize, why: String) -> Error {
        let (l, c) = match self.line {
            Some(l) => (l, column(self.text, off)),
            None => line_col(self.text, off),
        };
        self.src.at(l, c, why)
    }

    fn at(&self, path: &[Segment], name: &str, why: String) -> Error {
        let off = locate(self.text, path).unwrap_or(0);
        self.at_offset(off, format!("{name}: {why}"))
    }

    fn parse(&self) -> Result<Value> {
        let v: Value = serde_json::from_str(self.text).map_err(|e| {
            let msg = e.to_string();
            let msg = msg
                .rsplit_once(" at line ")
                .map_or(msg.as_str(), |(m, _)| m)
                .to_string();
            let (l, c) = match self.line {
                Some(l) => {
                    let off = self
                        .text
                        .lines()
                        .take(e.line().saturating_sub(1))
                        .map(|x| x.len() + 1)
                        .sum::<usize>()
                        + e.column().saturating_sub(1);
                    (l, column(self.text, off))
                }
                None => (e.line().max(1), e.column().max(1)),
            };
            self.src.at(l, c, format!("not JSON: {msg}"))
        })?;
        if let Some((off, path)) = duplicate_key(self.text) {
            return Err(self.at_offset(
                off,
                format!(
                    "the key {} repeats a key of the same object; each key may appear once",
                    shown_value(&path)
                ),
            ));
        }
        Ok(v)
    }

    /// The array of 3 numbers at `path` (each finite in 32 bits).
    fn vec3(&self, v: &Value, path: &[Segment], name: &str) -> Result<Vec3> {
        let bad = |why: String| self.at(path, name, why);
        let a = v.as_array().filter(|a| a.len() == 3).ok_or_else(|| {
            bad(format!(
                "expected a list of 3 numbers, got {}",
                described(v)
            ))
        })?;
        let mut out = [0.0f32; 3];
        for (k, x) in a.iter().enumerate() {
            let mut p = path.to_vec();
            p.push(Segment::Index(k));
            let f = x.as_f64().ok_or_else(|| {
                self.at(
                    &p,
                    &format!("{name}[{k}]"),
                    format!("expected a number, got {}", described(x)),
                )
            })?;
            let f32v = f as f32;
            if !f32v.is_finite() {
                return Err(self.at(
                    &p,
                    &format!("{name}[{k}]"),
                    format!("{} is not finite in 32 bits", shown_value(&x.to_string())),
                ));
            }
            out[k] = f32v;
        }
        Ok(Vec3::from_array(out))
    }

    /// One photon object with the keys `keys` (position, power, direction, normal);
    /// `base` is its path in the text. `map` is the map when the format fixes it.
    fn photon(
        &self,
        v: &Value,
        base: &[Segment],
        keys: [&str; 4],
        map: Option<MapKind>,
        acc: &mut Accumulator,
    ) -> Result<()> {
        let o = v.as_object().ok_or_else(|| {
            self.at(
                base,
                "photon",
                format!("expected an object, got {}", described(v)),
            )
        })?;
        let path = |k: &str| {
            let mut p = base.to_vec();
            p.push(Segment::Key(k.to_string()));
            p
        };
        let name = |k: &str| {
            if base.is_empty() {
                k.to_string()
            } else {
                format!("{}.{k}", path_name(base))
            }
        };
        let field = |k: &str| o.get(k).filter(|v| !v.is_null());
        let need = |k: &str| -> Result<Vec3> {
            match field(k) {
                Some(v) => self.vec3(v, &path(k), &name(k)),
                None => Err(self.at(base, &name(k), "missing; every photon needs it".into())),
            }
        };
        let p = need(keys[0])?;
        let power = need(keys[1])?;
        let wi = need(keys[2])?;
        let n = match field(keys[3]) {
            Some(v) => self.vec3(v, &path(keys[3]), &name(keys[3]))?,
            None => Vec3::ZERO,
        };
        let kind = match (map, field("map")) {
            (Some(m), _) => m,
            (None, None) => MapKind::Global,
            (None, Some(Value::String(s))) => {
                map_named(s).map_err(|e| self.at(&path("map"), &name("map"), e))?
            }
            (None, Some(v)) => {
                return Err(self.at(
                    &path("map"),
                    &name("map"),
                    format!(
                        "expected the string \"global\" or \"caustic\", got {}",
                        described(v)
                    ),
                ))
            }
        };
        let depth = match field("depth") {
            None => 1,
            Some(Value::Number(d)) => depth_of(d.as_f64().unwrap_or(f64::NAN), &d.to_string())
                .map_err(|e| self.at(&path("depth"), &name("depth"), e))?,
            Some(v) => {
                return Err(self.at(
                    &path("depth"),
                    &name("depth"),
                    format!(
                        "expected a whole number from 0 to 255, got {}",
                        described(v)
                    ),
                ))
            }
        };
        let place = |fld: Option<Field>, why: String| match fld {
            Some(Field::Power(k)) => {
                let mut p = path(keys[1]);
                p.push(Segment::Index(k));
                self.at(&p, &format!("{}[{k}]", name(keys[1])), why)
            }
            Some(Field::Wi) => self.at(&path(keys[2]), &name(keys[2]), why),
            Some(Field::Normal) => self.at(&path(keys[3]), &name(keys[3]), why),
            None => self.at_offset(locate(self.text, base).unwrap_or(0), why),
        };
        let raw = check_raw(Raw {
            map: kind,
            p,
            power,
            wi,
            n,
            depth,
        })
        .map_err(|(fld, why)| place(Some(fld), why))?;
        let given = (
            field(keys[3]).is_some(),
            field("depth").is_some(),
            map.is_some() || field("map").is_some(),
        );
        acc.push(raw, given, &place)
    }
}

/// A field path as messages write it: `global.photons[3]`.
fn path_name(path: &[Segment]) -> String {
    let mut s = String::new();
    for seg in path {
        match seg {
            Segment::Key(k) if s.is_empty() => s.push_str(k),
            Segment::Key(k) => {
                s.push('.');
                s.push_str(k);
            }
            Segment::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

/// Reads a CSV or JSON Lines file a line at a time.
fn read_lines(file: InputFile, format: PhotonFormat, acc: &mut Accumulator) -> Result<()> {
    let mut lines = file.lines(MAX_LINE);
    let src = lines.source().clone();
    let mut header: Option<Columns> = None;
    while let Some((n, line)) = lines.next_line()? {
        if line.trim().is_empty() {
            continue;
        }
        if line.starts_with('#') {
            if let Some(e) = emitted_comment(line) {
                let counts = e.map_err(|(off, why)| src.at(n, column(line, off), why))?;
                for (kind, k) in counts {
                    acc.emitted(kind, k).map_err(|why| src.at(n, 1, why))?;
                }
            }
            continue;
        }
        match format {
            PhotonFormat::Csv => match &header {
                None => header = Some(csv_header(&src, n, line)?),
                Some(c) => csv_photon(&src, n, line, c, acc)?,
            },
            _ => {
                let j = JsonText {
                    src: &src,
                    text: line,
                    line: Some(n),
                };
                let v = j.parse()?;
                j.photon(&v, &[], ["p", "power", "wi", "n"], None, acc)?;
            }
        }
    }
    if format == PhotonFormat::Csv && header.is_none() {
        return Err(src.at(1, 1, "no header line (x,y,z,r,g,b,wx,wy,wz, ...)"));
    }
    Ok(())
}

/// Reads photonscope's photons.json (from `photonscope dump`), which must list every
/// photon of each map.
fn read_dump(file: InputFile, acc: &mut Accumulator) -> Result<()> {
    let src = ErrorSource::of(&file);
    let bytes = file.read_all(MAX_PHOTONS_JSON_BYTES, " (photons.json is parsed whole)")?;
    let bytes = bytes.strip_prefix(crate::input::BOM).unwrap_or(&bytes);
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let ok = e.valid_up_to();
        let (l, c) = line_col(&String::from_utf8_lossy(&bytes[..ok]), ok);
        src.at(l, c, format!("byte 0x{:02x} is not UTF-8", bytes[ok]))
    })?;
    let j = JsonText {
        src: &src,
        text,
        line: None,
    };
    let v = j.parse()?;
    for (key, kind) in [("global", MapKind::Global), ("caustic", MapKind::Caustic)] {
        let Some(m) = v.get(key).filter(|m| !m.is_null()) else {
            continue;
        };
        let base = [Segment::Key(key.to_string())];
        let at = |k: &str, why: String| {
            let p = [Segment::Key(key.to_string()), Segment::Key(k.to_string())];
            j.at(&p, &format!("{key}.{k}"), why)
        };
        if !m.is_object() {
            return Err(j.at(
                &base,
                key,
                format!("expected an object, got {}", described(m)),
            ));
        }
        let count = |k: &str| -> Result<Option<u64>> {
            match m.get(k) {
                None | Some(Value::Null) => Ok(None),
                Some(v) => v
                    .as_u64()
                    .map(Some)
                    .ok_or_else(|| at(k, format!("expected a whole number, got {}", described(v)))),
            }
        };
        if let Some(every) = count("every")?.filter(|&e| e > 1) {
            return Err(at(
                "every",
                format!(
                    "lists only every {every}-th photon; dump again with --dump-limit of at least {}",
                    count("stored")?.unwrap_or(0)
                ),
            ));
        }
        if let Some(e) = count("emitted")?.filter(|&e| e > 0) {
            acc.emitted(kind, e).map_err(|why| at("emitted", why))?;
        }
        let list = match m.get("photons") {
            None | Some(Value::Null) => continue,
            Some(Value::Array(a)) => a,
            Some(o) => {
                return Err(at(
                    "photons",
                    format!("expected a list of photons, got {}", described(o)),
                ))
            }
        };
        for (i, p) in list.iter().enumerate() {
            if i.is_multiple_of(4096) {
                crate::interrupt::check()?;
            }
            let base = [
                Segment::Key(key.to_string()),
                Segment::Key("photons".into()),
                Segment::Index(i),
            ];
            j.photon(
                p,
                &base,
                ["position", "power", "wi", "normal"],
                Some(kind),
                acc,
            )?;
        }
    }
    Ok(())
}

/// The object under a photon and its surface normal on the photon's side: a short ray
/// from just off the photon, along −ω_i, back to the surface.
pub fn surface_under(scene: &Scene, p: Vec3, wi: Vec3) -> Option<(u32, Vec3)> {
    let eps = 1e-3 * scene.bounds().extent().length().max(1e-3);
    let ray = crate::geometry::Ray::new(p + wi * eps, -wi);
    let hit = scene.geometry.intersect(&ray, 2.0 * eps)?;
    let n = hit.normals(wi).ns;
    Some((hit.tag.object, n))
}

/// Finds the object under each photon of `m`, and the normal of those without one (the
/// surface's, or −… the incoming direction where no surface is found), in parallel,
/// stopping at Ctrl-C.
fn find_surfaces(scene: &Scene, m: &mut FileMap) -> Result<()> {
    m.photons
        .par_chunks_mut(4096)
        .zip(m.objects.par_chunks_mut(4096))
        .try_for_each(|(ps, os)| {
            crate::interrupt::check()?;
            for (p, o) in ps.iter_mut().zip(os) {
                let under = surface_under(scene, p.p, p.wi);
                *o = under.map(|u| u.0);
                if p.n == Vec3::ZERO {
                    p.n = under.map_or(p.wi, |u| u.1);
                }
            }
            Ok(())
        })
}

/// photonscope's photon maps built from a file's photons (dump, explain, query and the
/// page read these in place of its own): each map balanced by photonscope's kd-tree,
/// with the photons kept and the file's provenance in `origin`.
/// Ctrl-C stops the build ([`Error::Interrupted`]).
pub fn maps_from_file(file: PhotonFile) -> Result<crate::photon::PhotonMaps> {
    use crate::photon::{MapStage, PhotonMap, PhotonPass};
    let stop = crate::interrupt::requested;
    let stage = |kind: MapKind, m: FileMap| -> Result<MapStage> {
        let FileMap {
            photons, emitted, ..
        } = m;
        crate::interrupt::check()?;
        let records = photons.par_iter().map(compact).collect();
        let (map, order) = PhotonMap::build_with_order_until(records, &stop);
        crate::interrupt::check()?;
        let stored_power = photons.iter().map(|p| p.power.as_dvec3()).sum();
        Ok(MapStage {
            stored: photons.len(),
            stored_power,
            map,
            order,
            note: photons
                .is_empty()
                .then(|| "the photon file holds no photon of this map".to_string()),
            pass: PhotonPass {
                kind,
                emitted: emitted.unwrap_or(0),
                photons,
                ..PhotonPass::default()
            },
            ..MapStage::default()
        })
    };
    let origin = file.origin();
    let PhotonFile {
        global, caustic, ..
    } = file;
    crate::interrupt::pause_at("balance");
    Ok(crate::photon::PhotonMaps {
        global: stage(MapKind::Global, global)?,
        caustic: stage(MapKind::Caustic, caustic)?,
        origin: Some(origin),
        ..Default::default()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_emitted_comment_gives_counts_per_map() {
        assert_eq!(
            emitted_comment("# emitted: 5000").unwrap().unwrap(),
            [(MapKind::Global, 5000)]
        );
        assert_eq!(
            emitted_comment("#emitted: global 10, caustic 20")
                .unwrap()
                .unwrap(),
            [(MapKind::Global, 10), (MapKind::Caustic, 20)]
        );
        assert!(emitted_comment("# any other comment").is_none());
        let (off, e) = emitted_comment("# emitted: many").unwrap().unwrap_err();
        assert_eq!(off, 11);
        assert!(e.contains("`many` is not a photon count"), "{e}");
    }

    #[test]
    fn a_sample_estimates_the_photon_count() {
        let line = "0.5,0.5,0.5,1,1,1,0,1,0\n";
        let mut head = String::from("# a comment\nx,y,z,r,g,b,wx,wy,wz\n");
        head.push_str(&line.repeat(100));
        let e = sample_estimate(head.as_bytes(), head.len() as u64, PhotonFormat::Csv);
        assert_eq!(e.photons, 100);
        // The same lines, a hundred times as many of them.
        let e = sample_estimate(head.as_bytes(), 100 * head.len() as u64, PhotonFormat::Csv);
        let want = 100 * head.len() as u64 / line.len() as u64;
        assert!(
            e.photons.abs_diff(want) * 20 < want,
            "{} against {want}",
            e.photons
        );
    }

    #[test]
    fn depth_is_a_whole_number_in_range() {
        assert_eq!(depth_of(3.0, "3"), Ok(3));
        for (v, w) in [(-3.0, "-3"), (1.5, "1.5"), (1e9, "1e9"), (f64::NAN, "x")] {
            let e = depth_of(v, w).unwrap_err();
            assert!(e.contains("not a whole number from 0 to 255"), "{e}");
        }
    }
}
