//! The JSON Schema of every debugger answer and of the server's API, generated from
//! its model type (schemars).
//! docs/schema/ holds them, written by `photonscope schema --out docs/schema`; a test
//! fails when the committed files and the types differ. Each is closed on the way out
//! ([`close`]): no object schema admits a key its type does not write.

mod close;

use crate::check::photons::PhotonReport;
use crate::check::report::{CheckReport, SanityReport};
use crate::serve::api::{
    ErrorAnswer, InfoAnswer, LegendAnswer, PhotonAt, RefusedFields, Started, StatusAnswer,
};
use crate::snapshot::manifest::SnapshotManifest;
use crate::snapshot::report::SnapshotReport;
use photonscope_figure::FigureJson;
use photonscope_inspect::dump::model::{
    CacheFile, DumpManifest, GatherFile, KdtreeFile, PhotonsFile,
};
use photonscope_inspect::explain::ExplainAnswer;
use photonscope_inspect::query::QueryAnswer;
use photonscope_inspect::set_manifest::{
    CheckManifest, ExplainManifest, QueryManifest, TraceManifest,
};
use photonscope_inspect::sppm::model::{SppmFile, SppmManifest, SppmSnapshotFile};
use photonscope_inspect::trace::{RangeAnswer, TraceAnswer, TraceBatch};
use schemars::generate::SchemaSettings;
use schemars::JsonSchema;

/// One schema: its file name and its text.
pub struct SchemaFile {
    /// File name under docs/schema/.
    pub file: &'static str,
    /// The answer it describes.
    pub describes: &'static str,
    /// The schema as JSON text (draft 2020-12).
    pub text: String,
}

/// The schema of `T` as JSON text (draft 2020-12), as docs/schema/ holds it: closed,
/// its sets of names `enum`s.
pub fn schema_of<T: JsonSchema>() -> String {
    let mut g = SchemaSettings::draft2020_12().into_generator();
    let s = g.root_schema_for::<T>();
    // Back into a schema, so that its keywords print in schemars' order.
    let closed = close::closed(s.clone().to_value());
    let s = schemars::Schema::try_from(closed).unwrap_or(s);
    let mut text = serde_json::to_string_pretty(&s).unwrap_or_default();
    text.push('\n');
    text
}

/// A row of [`SCHEMAS`]: file name, what it describes, the function making its text.
type SchemaRow = (&'static str, &'static str, fn() -> String);

/// Every schema, in a fixed order: its file name under docs/schema/, what it
/// describes and the function that makes its text.
const SCHEMAS: [SchemaRow; 30] = [
    ("explain.schema.json", "explain --json and /api/explain", schema_of::<ExplainAnswer>),
    ("query.schema.json", "query --json and /api/query", schema_of::<QueryAnswer>),
    ("trace.schema.json", "trace --json and /api/trace", schema_of::<TraceAnswer>),
    ("trace-range.schema.json", "trace --range A..B --json", schema_of::<RangeAnswer>),
    ("trace-batch.schema.json", "trace --stored 3,17,40..60 --json", schema_of::<TraceBatch>),
    ("check.schema.json", "check --json", schema_of::<CheckReport>),
    (
        "check-sanity.schema.json",
        "check --json when a sanity check ends it before the test",
        schema_of::<SanityReport>,
    ),
    (
        "check-photons.schema.json",
        "check --photon-map FILE --json",
        schema_of::<PhotonReport>,
    ),
    ("dump-photons.schema.json", "dump's photons.json", schema_of::<PhotonsFile<'static>>),
    ("dump-kdtree.schema.json", "dump's kdtree.json", schema_of::<KdtreeFile<'static>>),
    ("dump-gather.schema.json", "dump's gather.json", schema_of::<GatherFile<'static>>),
    (
        "dump-cache.schema.json",
        "dump's cache.json (with final gathering through the irradiance cache)",
        schema_of::<CacheFile>,
    ),
    ("dump-sppm.schema.json", "dump --method sppm's sppm.json", schema_of::<SppmFile>),
    (
        "dump-sppm-iter.schema.json",
        "dump --method sppm's sppm-iter-K.json",
        schema_of::<SppmSnapshotFile>,
    ),
    ("dump-manifest.schema.json", "dump's manifest.json", schema_of::<DumpManifest>),
    (
        "dump-sppm-manifest.schema.json",
        "dump --method sppm's manifest.json",
        schema_of::<SppmManifest>,
    ),
    (
        "figure.schema.json",
        "a figure's description: manifest.json's files[].figure, /api/overlay.json and /api/step.json",
        schema_of::<FigureJson>,
    ),
    ("explain-manifest.schema.json", "explain --out's manifest.json", schema_of::<ExplainManifest>),
    ("trace-manifest.schema.json", "trace --out's manifest.json", schema_of::<TraceManifest>),
    ("query-manifest.schema.json", "query --out's manifest.json", schema_of::<QueryManifest>),
    ("check-manifest.schema.json", "check --out's manifest.json", schema_of::<CheckManifest>),
    ("api-info.schema.json", "/api/info", schema_of::<InfoAnswer>),
    ("api-status.schema.json", "/api/status", schema_of::<StatusAnswer>),
    ("api-render-started.schema.json", "POST /api/render, accepted (202)", schema_of::<Started>),
    (
        "api-render-refused.schema.json",
        "POST /api/render, refused fields (422)",
        schema_of::<RefusedFields>,
    ),
    ("api-legend.schema.json", "/api/gather.json and /api/path.json", schema_of::<LegendAnswer>),
    ("api-photon-at.schema.json", "/api/photon-at", schema_of::<PhotonAt>),
    ("api-error.schema.json", "every refused /api request (4xx, 5xx)", schema_of::<ErrorAnswer>),
    (
        "snapshot-manifest.schema.json",
        "a snapshot folder's manifest.json (photonscope snapshot)",
        schema_of::<SnapshotManifest>,
    ),
    (
        "snapshot-report.schema.json",
        "photonscope snapshot --check --json",
        schema_of::<SnapshotReport>,
    ),
];

/// Every schema, in a fixed order.
pub fn schemas() -> Vec<SchemaFile> {
    SCHEMAS
        .iter()
        .map(|&(file, describes, text)| SchemaFile {
            file,
            describes,
            text: text(),
        })
        .collect()
}
