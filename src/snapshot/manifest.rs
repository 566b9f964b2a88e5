//! DIR/manifest.json: what a snapshot holds and how it was made — the scene file (its
//! name and a hash of its bytes), the flags given, every setting, photonscope's version,
//! and each file with its kind. It is written last, so a folder without one is not a
//! snapshot; `--check` reads it field by field and names the field it cannot use.

use photonscope_core::error::{Error, Result};
use photonscope_core::input::locate::{line_col, locate, parse_path};
use photonscope_core::input::{shown_path, InputFile};
use schemars::JsonSchema;
use serde::Serialize;
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::Path;

/// Version of the snapshot folder's layout; it goes up with every incompatible change.
pub const SNAPSHOT_LAYOUT: u32 = 1;

/// Largest manifest.json read, in bytes.
const MANIFEST_LIMIT: u64 = 16 << 20;

/// manifest.json of a snapshot folder.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SnapshotManifest {
    /// photonscope's JSON schema version (2).
    pub schema_version: u32,
    /// Version of the snapshot folder's layout (1).
    pub snapshot_layout: u32,
    /// The photonscope that recorded it.
    pub photonscope_version: String,
    /// The scene file.
    pub scene: SceneRecord,
    /// The settings' flags given when recording, without `--`, each with its value as
    /// typed: `--check` gives them again (its own flags override them).
    #[schemars(schema_with = "flags_schema")]
    pub flags: BTreeMap<String, String>,
    /// Every setting of the run, by the scene file's sections and keys.
    #[schemars(with = "photonscope_core::settings_table::SettingsEcho")]
    pub settings: Value,
    /// Significant digits of every float in the snapshot's JSON files (6).
    pub float_digits: u32,
    /// The files of the snapshot beside this one, in the order they are compared.
    pub files: Vec<SnapshotFile>,
}

/// The scene file a snapshot was recorded from.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SceneRecord {
    /// Its file name.
    pub file: String,
    /// Its size in bytes.
    pub bytes: u64,
    /// FNV-1a (64-bit) of its bytes, 16 hex digits: a changed scene file changes it.
    pub fnv1a64: String,
}

/// One file of a snapshot.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SnapshotFile {
    /// Its name in the folder.
    pub name: String,
    /// What it is, which says how `--check` compares it.
    pub kind: FileKind,
    /// Its size in bytes.
    pub bytes: u64,
}

/// What a snapshot file is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum FileKind {
    /// A stage's JSON (photons.json, kdtree.json, gather.json, cache.json, sppm.json):
    /// compared field by field within the estimator's noise.
    Stage,
    /// A picture: compared pixel by pixel; a diff picture is drawn when it changed.
    Picture,
    /// The dump's own manifest (dump-manifest.json): the pictures' descriptions, kept to
    /// read them by; not compared (the pictures are).
    PicturesManifest,
}

impl FileKind {
    const ALL: [FileKind; 3] = [
        FileKind::Stage,
        FileKind::Picture,
        FileKind::PicturesManifest,
    ];

    /// Its name in the manifest.
    pub fn name(self) -> &'static str {
        match self {
            FileKind::Stage => "stage",
            FileKind::Picture => "picture",
            FileKind::PicturesManifest => "pictures-manifest",
        }
    }

    /// The kind of a dump file by its name (the dump's manifest.json is renamed
    /// dump-manifest.json in a snapshot).
    pub fn of(name: &str) -> FileKind {
        if name == "dump-manifest.json" {
            FileKind::PicturesManifest
        } else if name.ends_with(".png") {
            FileKind::Picture
        } else {
            FileKind::Stage
        }
    }
}

/// FNV-1a, 64 bits, of `bytes` as 16 hex digits (a change detector, not a guard).
pub fn fnv1a64(bytes: &[u8]) -> String {
    let h = bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    });
    format!("{h:016x}")
}

/// Whether `name` may name a file of a snapshot: a plain file name (no folder, no `..`),
/// so that a hand-edited manifest cannot make `--check` read outside the folder.
pub fn plain_name(name: &str) -> bool {
    !name.is_empty()
        && name != "."
        && name != ".."
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '_'))
}

impl SnapshotManifest {
    /// Its text as the folder holds it (floats rounded as every snapshot file's).
    pub fn text(&self) -> String {
        super::rounding::text(&serde_json::to_value(self).unwrap_or_default())
    }

    /// Reads `dir`/manifest.json, naming the file, line, column and field of anything
    /// that is wrong with it (exit code 2).
    pub fn read(dir: &Path) -> Result<SnapshotManifest> {
        let path = dir.join("manifest.json");
        match std::fs::metadata(dir) {
            Err(_) => {
                return Err(Error::input(format!(
                    "{}: no such snapshot folder (record one with `photonscope snapshot SCENE --dir {}`)",
                    shown_path(dir),
                    shown_path(dir)
                )))
            }
            Ok(m) if !m.is_dir() => {
                return Err(Error::input(format!(
                    "{}: not a snapshot: it is a file, not a folder",
                    shown_path(dir)
                )))
            }
            Ok(_) => {}
        }
        if !path.exists() {
            return Err(Error::input(format!(
                "{}: not a snapshot: the folder has no manifest.json (record one with `photonscope snapshot SCENE --dir {}`)",
                shown_path(dir),
                shown_path(dir)
            )));
        }
        let bytes = InputFile::open(&path, "snapshot manifest")?.read_all(MANIFEST_LIMIT, "")?;
        let source = String::from_utf8(bytes).map_err(|_| {
            Error::input(format!(
                "{}: not a snapshot manifest: not UTF-8 text",
                shown_path(&path)
            ))
        })?;
        let v: Value = serde_json::from_str(&source).map_err(|e| {
            Error::input(format!(
                "{}:{}:{}: not a snapshot manifest: not JSON: {}",
                shown_path(&path),
                e.line(),
                e.column(),
                e.to_string().split(" at line ").next().unwrap_or_default()
            ))
        })?;
        let r = Reader {
            file: shown_path(&path),
            source: &source,
            root: &v,
        };
        let version = r.count("schema_version")?;
        if version != photonscope_inspect::SCHEMA_VERSION as u64 {
            return Err(r.at(
                "schema_version",
                format!(
                    "must be {}, got {version} (a snapshot of another photonscope: record it again)",
                    photonscope_inspect::SCHEMA_VERSION
                ),
            ));
        }
        let layout = r.count("snapshot_layout")?;
        if layout != SNAPSHOT_LAYOUT as u64 {
            return Err(r.at(
                "snapshot_layout",
                format!("must be {SNAPSHOT_LAYOUT}, got {layout} (record the snapshot again)"),
            ));
        }
        let mut flags = BTreeMap::new();
        for (k, v) in r.object("flags")? {
            let p = format!("flags.{k}");
            let text = v
                .as_str()
                .ok_or_else(|| r.at(&p, "must be a string (the value as typed)"))?;
            flags.insert(k.clone(), text.to_string());
        }
        let settings = r.get("settings")?;
        if !settings.is_object() {
            return Err(r.at("settings", "must be an object of the scene file's sections"));
        }
        let n = r.array("files")?.len();
        let mut files = Vec::with_capacity(n);
        for i in 0..n {
            let name = r.string(&format!("files[{i}].name"))?;
            if !plain_name(&name) {
                return Err(r.at(
                    &format!("files[{i}].name"),
                    format!(
                        "must be a plain file name of the folder, got {}",
                        photonscope_core::input::shown_value(&name)
                    ),
                ));
            }
            let kind_text = r.string(&format!("files[{i}].kind"))?;
            let kind = FileKind::ALL
                .into_iter()
                .find(|k| k.name() == kind_text)
                .ok_or_else(|| {
                    r.at(
                        &format!("files[{i}].kind"),
                        format!(
                            "must be one of stage, picture, pictures-manifest, got {}",
                            photonscope_core::input::shown_value(&kind_text)
                        ),
                    )
                })?;
            let bytes = r.count(&format!("files[{i}].bytes"))?;
            files.push(SnapshotFile { name, kind, bytes });
        }
        Ok(SnapshotManifest {
            schema_version: version as u32,
            snapshot_layout: layout as u32,
            photonscope_version: r.string("photonscope_version")?,
            scene: SceneRecord {
                file: r.string("scene.file")?,
                bytes: r.count("scene.bytes")?,
                fnv1a64: r.string("scene.fnv1a64")?,
            },
            flags,
            settings: settings.clone(),
            float_digits: r.count("float_digits")? as u32,
            files,
        })
    }
}

/// Reads the fields of a parsed manifest, naming the file, line, column and field of
/// the first that is missing or of the wrong type.
struct Reader<'a> {
    file: String,
    source: &'a str,
    root: &'a Value,
}

impl<'a> Reader<'a> {
    fn at(&self, path: &str, why: impl std::fmt::Display) -> Error {
        let (line, col) =
            locate(self.source, &parse_path(path)).map_or((1, 1), |o| line_col(self.source, o));
        Error::input(format!("{}:{line}:{col}: {path}: {why}", self.file))
    }

    fn get(&self, path: &str) -> Result<&'a Value> {
        let mut v = self.root;
        for seg in parse_path(path) {
            let next = match seg {
                photonscope_core::input::locate::Segment::Key(k) => v.get(&k),
                photonscope_core::input::locate::Segment::Index(i) => v.get(i),
            };
            v = next.ok_or_else(|| self.at(path, "missing (this is not a snapshot manifest photonscope wrote, or it was edited: record the snapshot again)"))?;
        }
        Ok(v)
    }

    fn string(&self, path: &str) -> Result<String> {
        self.get(path)?
            .as_str()
            .map(str::to_string)
            .ok_or_else(|| self.at(path, "must be a string"))
    }

    fn count(&self, path: &str) -> Result<u64> {
        self.get(path)?
            .as_u64()
            .ok_or_else(|| self.at(path, "must be a whole number, 0 or more"))
    }

    fn object(&self, path: &str) -> Result<&'a serde_json::Map<String, Value>> {
        self.get(path)?
            .as_object()
            .ok_or_else(|| self.at(path, "must be an object"))
    }

    fn array(&self, path: &str) -> Result<&'a Vec<Value>> {
        self.get(path)?
            .as_array()
            .ok_or_else(|| self.at(path, "must be a list"))
    }
}

/// The schema of `flags`: each setting's flag (without `--`) may appear, with its value
/// as typed; no other key.
fn flags_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
    let props: serde_json::Map<String, Value> = photonscope_core::settings_table::SETTINGS
        .iter()
        .map(|s| (s.flag.to_string(), serde_json::json!({"type": "string"})))
        .collect();
    schemars::json_schema!({
        "description": "The settings' flags given, without `--`, each with its value as typed",
        "type": "object",
        "properties": props,
        "additionalProperties": false
    })
}
