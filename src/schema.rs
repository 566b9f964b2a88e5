//! The JSON Schema of every debugger answer and of the server's API, generated from
//! its model type (schemars).
//! docs/schema/ holds them, written by `photonscope schema --out docs/schema`; a test
//! fails when the committed files and the types differ.

use crate::figure::FigureJson;
use crate::inspect::dump::model::{
    CacheFile, DumpManifest, GatherFile, KdtreeFile, PhotonsFile, SppmFile, SppmManifest,
    SppmSnapshotFile,
};
use crate::inspect::explain::ExplainAnswer;
use crate::inspect::query::QueryAnswer;
use crate::inspect::set_manifest::{CheckManifest, ExplainManifest, QueryManifest, TraceManifest};
use crate::inspect::trace::{RangeAnswer, TraceAnswer};
use crate::serve::api::{
    ErrorAnswer, InfoAnswer, LegendAnswer, PhotonAt, RefusedFields, Started, StatusAnswer,
};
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

/// The schema of `T` as JSON text (draft 2020-12), as docs/schema/ holds it.
pub fn schema_of<T: JsonSchema>() -> String {
    let mut g = SchemaSettings::draft2020_12().into_generator();
    let s = g.root_schema_for::<T>();
    let mut text = serde_json::to_string_pretty(&s).unwrap_or_default();
    text.push('\n');
    text
}

/// Every schema, in a fixed order.
pub fn schemas() -> Vec<SchemaFile> {
    vec![
        SchemaFile {
            file: "explain.schema.json",
            describes: "explain --json and /api/explain",
            text: schema_of::<ExplainAnswer>(),
        },
        SchemaFile {
            file: "query.schema.json",
            describes: "query --json and /api/query",
            text: schema_of::<QueryAnswer>(),
        },
        SchemaFile {
            file: "trace.schema.json",
            describes: "trace --json and /api/trace",
            text: schema_of::<TraceAnswer>(),
        },
        SchemaFile {
            file: "trace-range.schema.json",
            describes: "trace --range A..B --json",
            text: schema_of::<RangeAnswer>(),
        },
        SchemaFile {
            file: "check.schema.json",
            describes: "check --json",
            text: crate::check::report::schema_json(),
        },
        SchemaFile {
            file: "check-photons.schema.json",
            describes: "check --photon-map FILE --json",
            text: crate::check::photons::schema_json(),
        },
        SchemaFile {
            file: "dump-photons.schema.json",
            describes: "dump's photons.json",
            text: schema_of::<PhotonsFile<'static>>(),
        },
        SchemaFile {
            file: "dump-kdtree.schema.json",
            describes: "dump's kdtree.json",
            text: schema_of::<KdtreeFile<'static>>(),
        },
        SchemaFile {
            file: "dump-gather.schema.json",
            describes: "dump's gather.json",
            text: schema_of::<GatherFile<'static>>(),
        },
        SchemaFile {
            file: "dump-cache.schema.json",
            describes: "dump's cache.json (with final gathering through the irradiance cache)",
            text: schema_of::<CacheFile>(),
        },
        SchemaFile {
            file: "dump-sppm.schema.json",
            describes: "dump --method sppm's sppm.json",
            text: schema_of::<SppmFile>(),
        },
        SchemaFile {
            file: "dump-sppm-iter.schema.json",
            describes: "dump --method sppm's sppm-iter-K.json",
            text: schema_of::<SppmSnapshotFile>(),
        },
        SchemaFile {
            file: "dump-manifest.schema.json",
            describes: "dump's manifest.json",
            text: schema_of::<DumpManifest>(),
        },
        SchemaFile {
            file: "dump-sppm-manifest.schema.json",
            describes: "dump --method sppm's manifest.json",
            text: schema_of::<SppmManifest>(),
        },
        SchemaFile {
            file: "figure.schema.json",
            describes: "a figure's description: manifest.json's files[].figure, /api/overlay.json and /api/step.json",
            text: schema_of::<FigureJson>(),
        },
        SchemaFile {
            file: "explain-manifest.schema.json",
            describes: "explain --out's manifest.json",
            text: schema_of::<ExplainManifest>(),
        },
        SchemaFile {
            file: "trace-manifest.schema.json",
            describes: "trace --out's manifest.json",
            text: schema_of::<TraceManifest>(),
        },
        SchemaFile {
            file: "query-manifest.schema.json",
            describes: "query --out's manifest.json",
            text: schema_of::<QueryManifest>(),
        },
        SchemaFile {
            file: "check-manifest.schema.json",
            describes: "check --out's manifest.json",
            text: schema_of::<CheckManifest>(),
        },
        SchemaFile {
            file: "api-info.schema.json",
            describes: "/api/info",
            text: schema_of::<InfoAnswer>(),
        },
        SchemaFile {
            file: "api-status.schema.json",
            describes: "/api/status",
            text: schema_of::<StatusAnswer>(),
        },
        SchemaFile {
            file: "api-render-started.schema.json",
            describes: "POST /api/render, accepted (202)",
            text: schema_of::<Started>(),
        },
        SchemaFile {
            file: "api-render-refused.schema.json",
            describes: "POST /api/render, refused fields (422)",
            text: schema_of::<RefusedFields>(),
        },
        SchemaFile {
            file: "api-legend.schema.json",
            describes: "/api/gather.json and /api/path.json",
            text: schema_of::<LegendAnswer>(),
        },
        SchemaFile {
            file: "api-photon-at.schema.json",
            describes: "/api/photon-at",
            text: schema_of::<PhotonAt>(),
        },
        SchemaFile {
            file: "api-error.schema.json",
            describes: "every refused /api request (4xx, 5xx)",
            text: schema_of::<ErrorAnswer>(),
        },
    ]
}
