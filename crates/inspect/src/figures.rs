//! A set of figures written together: the PNGs and a manifest.json that describes each,
//! in one folder that appears complete or not at all.

use crate::values::to_text;
use crate::OrInput;
use photonscope_core::error::Result;
use photonscope_figure::{Figure, FigureJson};
use schemars::JsonSchema;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// One file a manifest lists: its name, its size and, for a picture, its description.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ManifestFile {
    /// The file's name in the folder.
    pub name: String,
    /// Its size in bytes.
    pub bytes: u64,
    /// The picture's description (title, legend, colour bar, axes); absent for data.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "FigureJson")]
    pub figure: Option<FigureJson>,
}

impl ManifestFile {
    /// The entry of a file of `bytes` bytes named `name`, with its figure's description.
    pub fn new(name: &str, bytes: usize, figure: Option<FigureJson>) -> Self {
        ManifestFile {
            name: name.to_string(),
            bytes: bytes as u64,
            figure,
        }
    }
}

/// The manifest.json of a set of figures: the schema version, what the set shows
/// (`about`: the command, scene and settings, one type per command) and its files.
#[derive(Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FigureSetManifest<A> {
    /// The dumps' schema version (docs/dumps.md).
    pub schema_version: u32,
    /// What the set shows.
    #[serde(flatten)]
    pub about: A,
    /// The pictures, in the order they were drawn.
    pub files: Vec<ManifestFile>,
}

/// Encodes `figures` and a manifest.json describing them: `about` (what the set
/// shows: scene, pixel, map, settings) with a `files` list appended. The files are
/// returned in memory, manifest last, for the caller to write.
pub fn encode_set<A: Serialize>(figures: &[Figure], about: A) -> Result<Vec<(String, Vec<u8>)>> {
    let mut files = Vec::with_capacity(figures.len() + 1);
    let mut entries = Vec::with_capacity(figures.len());
    for f in figures {
        let png = f.png().or_input()?;
        entries.push(ManifestFile::new(f.file(), png.len(), Some(f.described())));
        files.push((f.file().to_string(), png));
    }
    let manifest = FigureSetManifest {
        schema_version: crate::SCHEMA_VERSION,
        about,
        files: entries,
    };
    files.push(("manifest.json".to_string(), to_text(&manifest).into_bytes()));
    Ok(files)
}

/// Writes `figures` and their manifest.json into `dir` (created if needed): every file
/// under a temporary name first, renamed only when all are written, so a failure leaves
/// no half-written file. Returns the paths written, manifest last.
pub fn write_set<A: Serialize>(dir: &Path, figures: &[Figure], about: A) -> Result<Vec<PathBuf>> {
    let files = encode_set(figures, about)?;
    write_files(dir, &files)
}

/// Writes named files into `dir` as [`write_set`] does: through an
/// [`photonscope_core::output::OutputDir`], so the folder appears complete or not at all.
pub fn write_files(dir: &Path, files: &[(String, Vec<u8>)]) -> Result<Vec<PathBuf>> {
    let mut out = photonscope_core::output::OutputDir::create(dir)?;
    for (name, bytes) in files {
        out.write(name, bytes)?;
    }
    out.commit()?;
    Ok(files.iter().map(|(n, _)| dir.join(n)).collect())
}
