//! Another renderer's photon map on disk: CSV, JSON Lines, or photonscope's photons.json.
//!
//! CSV: a header line naming the columns, then one photon a line. Required columns
//! `x,y,z` (position), `r,g,b` (power, W), `wx,wy,wz` (the unit incoming direction ω_i,
//! pointing away from the surface towards where the photon came from); optional
//! `nx,ny,nz` (the surface normal on the photon's side), `map` (`global` or `caustic`,
//! default global) and `depth` (bounces before this hit: 0 = direct light, which the
//! jensen method leaves out of its global estimate). JSON Lines: one object a line with
//! `p`, `power`, `wi` (arrays of 3), optional `n`, `map`, `depth`. Lines starting with `#`
//! and blank lines are skipped.

use glam::Vec3;
use photonscope_core::error::{Error, Result};
use photonscope_core::photon::{MapKind, PhotonFlags, TracedPhoton};
use photonscope_core::scene::Scene;
use serde_json::Value;
use std::path::Path;

/// A photon as read from a file.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FilePhoton {
    /// The map it belongs to.
    pub map: MapKind,
    /// The photon, with its normal (given, or the surface's under it).
    pub photon: TracedPhoton,
    /// The object it lies on (from the scene's geometry), if any is found.
    pub object: Option<u32>,
}

/// The photons of a file, and how they were read.
#[derive(Clone, Debug)]
pub struct PhotonFile {
    /// The photons, in file order.
    pub photons: Vec<FilePhoton>,
    /// "csv", "jsonl" or "photons.json".
    pub format: String,
    /// Photons emitted per map, when the file says (photons.json does).
    pub emitted: Option<(u64, u64)>,
}

fn v3(v: &Value) -> Option<Vec3> {
    let a = v.as_array()?;
    if a.len() != 3 {
        return None;
    }
    let f = |x: &Value| x.as_f64().filter(|v| v.is_finite()).map(|v| v as f32);
    Some(Vec3::new(f(&a[0])?, f(&a[1])?, f(&a[2])?))
}

/// One photon's fields before the normal is found.
struct Raw {
    map: MapKind,
    p: Vec3,
    power: Vec3,
    wi: Vec3,
    n: Option<Vec3>,
    depth: u8,
}

fn check_raw(r: Raw, at: &dyn Fn(&str) -> Error) -> Result<Raw> {
    if !(r.power.is_finite() && r.power.min_element() >= 0.0) {
        return Err(at("power: must be finite and not negative"));
    }
    let l = r.wi.length();
    if !(l > 0.5 && l < 2.0) {
        return Err(at("incoming direction: must be a unit vector"));
    }
    Ok(Raw {
        wi: r.wi / l,
        n: r.n.and_then(|n| n.try_normalize()),
        ..r
    })
}

fn map_of(s: Option<&str>, at: &dyn Fn(&str) -> Error) -> Result<MapKind> {
    match s.map(str::trim) {
        None | Some("") | Some("global") => Ok(MapKind::Global),
        Some("caustic") => Ok(MapKind::Caustic),
        Some(o) => Err(at(&format!("map: `{o}` is not global or caustic"))),
    }
}

fn read_csv(text: &str, path: &Path) -> Result<Vec<Raw>> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.starts_with('#'));
    let Some((_, head)) = lines.next() else {
        return Err(Error::input(format!("{}: no header line", path.display())));
    };
    let cols: Vec<String> = head
        .split(',')
        .map(|c| c.trim().to_ascii_lowercase())
        .collect();
    let col = |name: &str| cols.iter().position(|c| c == name);
    let need = ["x", "y", "z", "r", "g", "b", "wx", "wy", "wz"];
    let mut idx = [0usize; 9];
    for (k, n) in need.iter().enumerate() {
        idx[k] = col(n).ok_or_else(|| {
            Error::input(format!(
                "{}:1: the header has no column `{n}` (needed: x,y,z,r,g,b,wx,wy,wz)",
                path.display()
            ))
        })?;
    }
    let normal = match (col("nx"), col("ny"), col("nz")) {
        (Some(a), Some(b), Some(c)) => Some([a, b, c]),
        _ => None,
    };
    let (map_col, depth_col) = (col("map"), col("depth"));
    let mut out = Vec::new();
    for (i, line) in lines {
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        let at = |what: &str| Error::input(format!("{}:{}: {what}", path.display(), i + 1));
        let num = |c: usize| -> Result<f32> {
            let s = f
                .get(c)
                .ok_or_else(|| at(&format!("column {} is missing", cols[c])))?;
            s.parse::<f32>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| at(&format!("{}: `{s}` is not a finite number", cols[c])))
        };
        let v = |a: usize, b: usize, c: usize| -> Result<Vec3> {
            Ok(Vec3::new(num(a)?, num(b)?, num(c)?))
        };
        let n = match normal {
            Some([a, b, c]) => Some(v(a, b, c)?),
            None => None,
        };
        let depth = match depth_col {
            Some(c) => num(c)?.clamp(0.0, 255.0) as u8,
            None => 1,
        };
        let raw = Raw {
            map: map_of(map_col.and_then(|c| f.get(c).copied()), &at)?,
            p: v(idx[0], idx[1], idx[2])?,
            power: v(idx[3], idx[4], idx[5])?,
            wi: v(idx[6], idx[7], idx[8])?,
            n,
            depth,
        };
        out.push(check_raw(raw, &at)?);
    }
    Ok(out)
}

fn read_jsonl(text: &str, path: &Path) -> Result<Vec<Raw>> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if line.trim().is_empty() || line.starts_with('#') {
            continue;
        }
        let at = |what: &str| Error::input(format!("{}:{}: {what}", path.display(), i + 1));
        let v: Value = serde_json::from_str(line).map_err(|e| at(&format!("not JSON: {e}")))?;
        let get = |k: &str| {
            v3(&v[k]).ok_or_else(|| at(&format!("{k}: expected an array of 3 finite numbers")))
        };
        let raw = Raw {
            map: map_of(v["map"].as_str(), &at)?,
            p: get("p")?,
            power: get("power")?,
            wi: get("wi")?,
            n: if v["n"].is_null() {
                None
            } else {
                Some(get("n")?)
            },
            depth: v["depth"].as_u64().map_or(1, |d| d.min(255) as u8),
        };
        out.push(check_raw(raw, &at)?);
    }
    Ok(out)
}

fn read_dump(v: &Value, path: &Path) -> Result<(Vec<Raw>, (u64, u64))> {
    let mut out = Vec::new();
    let mut emitted = (0, 0);
    for (key, kind) in [("global", MapKind::Global), ("caustic", MapKind::Caustic)] {
        let m = &v[key];
        let at = |what: &str| Error::input(format!("{}: {key}.{what}", path.display()));
        if m["every"].as_u64().unwrap_or(1) > 1 {
            return Err(at(&format!(
                "every: lists only every {}-th photon; dump again with --dump-limit of at least {}",
                m["every"], m["stored"]
            )));
        }
        let e = m["emitted"].as_u64().unwrap_or(0);
        if kind == MapKind::Global {
            emitted.0 = e;
        } else {
            emitted.1 = e;
        }
        for (i, p) in m["photons"].as_array().into_iter().flatten().enumerate() {
            let at = |f: &str| Error::input(format!("{}: {key}.photons[{i}].{f}", path.display()));
            let get = |k: &str| {
                v3(&p[k]).ok_or_else(|| at(&format!("{k}: expected an array of 3 finite numbers")))
            };
            let raw = Raw {
                map: kind,
                p: get("position")?,
                power: get("power")?,
                wi: get("wi")?,
                n: Some(get("normal")?),
                depth: p["depth"].as_u64().unwrap_or(1).min(255) as u8,
            };
            out.push(check_raw(raw, &|w: &str| at(w))?);
        }
    }
    Ok((out, emitted))
}

/// The object under a photon and its surface normal on the photon's side: a short ray
/// from just off the photon, along −ω_i, back to the surface.
pub fn surface_under(scene: &Scene, p: Vec3, wi: Vec3) -> Option<(u32, Vec3)> {
    let eps = 1e-3 * scene.bounds().extent().length().max(1e-3);
    let ray = photonscope_core::geometry::Ray::new(p + wi * eps, -wi);
    let hit = scene.geometry.intersect(&ray, 2.0 * eps)?;
    let n = hit.normals(wi).ns;
    Some((hit.tag.object, n))
}

/// Reads a photon file (the extension picks the format: .csv, .jsonl, or .json for
/// photonscope's photons.json) and finds each photon's surface in `scene`.
pub fn read_photon_file(path: &Path, scene: &Scene) -> Result<PhotonFile> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "read", e))?;
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase());
    let (raws, format, emitted) = match ext.as_deref() {
        Some("csv") => (read_csv(&text, path)?, "csv", None),
        Some("jsonl") | Some("ndjson") => (read_jsonl(&text, path)?, "jsonl", None),
        Some("json") => {
            let v: Value = serde_json::from_str(&text)
                .map_err(|e| Error::input(format!("{}: not JSON: {e}", path.display())))?;
            let (r, e) = read_dump(&v, path)?;
            (r, "photons.json", Some(e))
        }
        _ => {
            return Err(Error::input(format!(
                "{}: unknown photon file extension; use .csv, .jsonl or photonscope's photons.json",
                path.display()
            )))
        }
    };
    let photons = raws
        .into_iter()
        .enumerate()
        .map(|(i, r)| {
            let under = surface_under(scene, r.p, r.wi);
            let n = r.n.or(under.map(|u| u.1)).unwrap_or(r.wi);
            FilePhoton {
                map: r.map,
                object: under.map(|u| u.0),
                photon: TracedPhoton {
                    id: i as u32,
                    p: r.p,
                    power: r.power,
                    wi: r.wi,
                    n,
                    depth: r.depth,
                    light: 0,
                    flags: PhotonFlags {
                        direct: r.depth == 0,
                        caustic: r.map == MapKind::Caustic,
                    },
                },
            }
        })
        .collect();
    Ok(PhotonFile {
        photons,
        format: format.to_string(),
        emitted,
    })
}

/// photonscope's photon maps built from a file's photons (explain reads these in place
/// of its own): each map balanced by photonscope's kd-tree, with the photons kept.
pub fn maps_from_file(file: &PhotonFile) -> photonscope_core::photon::PhotonMaps {
    use photonscope_core::photon::{compact, MapStage, PhotonMap, PhotonPass};
    let stage = |kind: MapKind, emitted: u64| {
        let photons: Vec<TracedPhoton> = file
            .photons
            .iter()
            .filter(|p| p.map == kind)
            .map(|p| p.photon)
            .collect();
        let (map, order) = PhotonMap::build_with_order(photons.iter().map(compact).collect());
        let stored_power = photons.iter().map(|p| p.power.as_dvec3()).sum();
        MapStage {
            stored: photons.len(),
            stored_power,
            map,
            order,
            note: photons
                .is_empty()
                .then(|| "the photon file holds no photon of this map".to_string()),
            pass: PhotonPass {
                kind,
                emitted,
                photons,
                ..PhotonPass::default()
            },
            ..MapStage::default()
        }
    };
    let (eg, ec) = file.emitted.unwrap_or((0, 0));
    photonscope_core::photon::PhotonMaps {
        global: stage(MapKind::Global, eg),
        caustic: stage(MapKind::Caustic, ec),
        ..Default::default()
    }
}
