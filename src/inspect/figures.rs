//! A set of figures written together: the PNGs and a manifest.json that describes each,
//! in one folder that appears complete or not at all.

use crate::error::Result;
use crate::figure::Figure;
use crate::inspect::json::{obj, to_text};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// A manifest entry for a file of `bytes` bytes named `name`, with its figure's description.
pub fn manifest_entry(name: &str, bytes: usize, figure: Option<Value>) -> Value {
    let mut o = obj([("name", Value::from(name)), ("bytes", Value::from(bytes))]);
    if let Some(f) = figure {
        o["figure"] = f;
    }
    o
}

/// Encodes `figures` and a manifest.json describing them: `about` (an object of what
/// the set shows: scene, pixel, map, settings) with a `files` list appended. The files
/// are returned in memory, manifest last, for the caller to write.
pub fn encode_set(figures: &[Figure], about: Value) -> Result<Vec<(String, Vec<u8>)>> {
    let mut files = Vec::with_capacity(figures.len() + 1);
    let mut entries = Vec::with_capacity(figures.len());
    for f in figures {
        let png = f.png()?;
        entries.push(manifest_entry(
            f.file(),
            png.len(),
            Some(f.description_json()),
        ));
        files.push((f.file().to_string(), png));
    }
    let mut manifest = obj([(
        "schema_version",
        Value::from(crate::inspect::dump::SCHEMA_VERSION),
    )]);
    if let Value::Object(m) = about {
        for (k, v) in m {
            manifest[k.as_str()] = v;
        }
    }
    manifest["files"] = Value::Array(entries);
    files.push(("manifest.json".to_string(), to_text(&manifest).into_bytes()));
    Ok(files)
}

/// Writes `figures` and their manifest.json into `dir` (created if needed): every file
/// under a temporary name first, renamed only when all are written, so a failure leaves
/// no half-written file. Returns the paths written, manifest last.
pub fn write_set(dir: &Path, figures: &[Figure], about: Value) -> Result<Vec<PathBuf>> {
    let files = encode_set(figures, about)?;
    write_files(dir, &files)
}

/// Writes named files into `dir` as [`write_set`] does: through an
/// [`crate::output::OutputDir`], so the folder appears complete or not at all.
pub fn write_files(dir: &Path, files: &[(String, Vec<u8>)]) -> Result<Vec<PathBuf>> {
    let mut out = crate::output::OutputDir::create(dir)?;
    for (name, bytes) in files {
        out.write(name, bytes)?;
    }
    out.commit()?;
    Ok(files.iter().map(|(n, _)| dir.join(n)).collect())
}
