//! docs/dumps.md against the published schemas (issue 18 part 2): each answer's
//! section names every key of its schema, and every key-like name it shows in backticks
//! is a key or a value of that schema.

use crate::common::repo;
use crate::schema::{enum_values, property_names, schema};
use serde_json::Value;
use std::collections::BTreeSet;

/// The backticked snake-case names of docs/dumps.md between `from` and `to` headings.
fn documented(from: &str, to: &str) -> BTreeSet<String> {
    let doc = std::fs::read_to_string(repo().join("docs/dumps.md")).unwrap();
    let a = doc
        .find(from)
        .unwrap_or_else(|| panic!("docs/dumps.md has no {from}"));
    let b = doc[a..].find(to).map_or(doc.len(), |k| a + k);
    let mut out = BTreeSet::new();
    for part in doc[a..b].split('`').skip(1).step_by(2) {
        // A quoted value (`"leaf"`) names the value.
        let part = part.trim_matches('"');
        if !part.is_empty()
            && part
                .chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
        {
            out.insert(part.to_string());
        }
    }
    out
}

/// The definitions several schemas share that docs/dumps.md documents once, in its
/// manifest.json section: the settings echo and a picture's description.
const SHARED_DEFS: &[&str] = &[
    "SettingsEcho",
    "FigureJson",
    "LegendJson",
    "ColourBarJson",
    "AxesJson",
    "AxisJson",
    "PlotRect",
    "Mark",
    "Scale",
    "Palette",
    "Rounded",
    "OtherMap",
    "OtherMapCounts",
];

/// `schema` without the definitions named `defs`.
fn without_defs(mut schema: Value, defs: &[&str]) -> Value {
    if let Some(Value::Object(d)) = schema.get_mut("$defs") {
        for name in defs {
            d.remove(*name);
        }
    }
    schema
}

#[test]
fn dumps_md_documents_every_schema_key_and_no_other() {
    // Each answer's section of docs/dumps.md against its schema: every property is
    // named there, and every key-like name there is a property or a value of one.
    let sections: [(&[&str], &str, &str); 13] = [
        (
            &["dump-manifest.schema.json", "figure.schema.json"],
            "## manifest.json",
            "## photons.json",
        ),
        (
            &["dump-photons.schema.json"],
            "## photons.json",
            "## photons.png",
        ),
        (
            &["dump-kdtree.schema.json"],
            "## kdtree.json",
            "## kdtree.png",
        ),
        (
            &["dump-gather.schema.json"],
            "## gather.json",
            "## radius.png",
        ),
        (
            &["dump-cache.schema.json"],
            "## cache.json, cache.png",
            "## render.png",
        ),
        (
            &[
                "dump-sppm.schema.json",
                "dump-sppm-iter.schema.json",
                "dump-sppm-manifest.schema.json",
            ],
            "## `dump --method sppm`",
            "## The debugger's answers",
        ),
        (
            &["explain.schema.json"],
            "## `explain --json`",
            "## `trace --photon",
        ),
        (
            &["trace.schema.json"],
            "## `trace --photon",
            "## `trace --range",
        ),
        (
            &["trace-range.schema.json"],
            "## `trace --range",
            "## `trace --stored",
        ),
        (
            &["trace-batch.schema.json"],
            "## `trace --stored",
            "## `query --json`",
        ),
        (
            &["query.schema.json"],
            "## `query --json`",
            "## The pictures' manifest.json",
        ),
        (
            &[
                "explain-manifest.schema.json",
                "trace-manifest.schema.json",
                "query-manifest.schema.json",
                "check-manifest.schema.json",
            ],
            "## The pictures' manifest.json",
            "## The server's own answers",
        ),
        (
            &[
                "api-info.schema.json",
                "api-status.schema.json",
                "api-render-started.schema.json",
                "api-render-refused.schema.json",
                "api-legend.schema.json",
                "api-photon-at.schema.json",
                "api-error.schema.json",
            ],
            "## The server's own answers",
            "## Snapshot tests",
        ),
    ];
    // Values and words the sections name in backticks that are not keys.
    let values: BTreeSet<&str> = [
        "global",
        "caustic",
        "n",
        "radius",
        "reflect",
        "refract",
        "glossy",
        "none",
        "diffuse",
        "specular",
        "absorb",
        "outside",
        "rejected_behind",
        "rejected_normal",
        "rejected_excluded",
        "inserted",
        "inserted_evicting",
        "renderer",
        "book",
        "jensen",
        "sppm",
        "pathtrace",
        "seed",
        "event",
        "step",
        "indent",
        "text",
        "penumbra_rays",
        "spp",
        "max_depth",
        "render_pixel",
        // Other files' and commands' names: photons.json's `id`, the scene's `objects`.
        "id",
        "objects",
        "edge_samples",
        "render",
        "lights",
        "photon",
        "stored_index",
        "dump",
        "dump_limit",
        "x",
        "y",
        "z",
        "leaf",
    ]
    .into_iter()
    .collect();
    for (files, from, to) in sections {
        let (mut props, mut allowed) = (BTreeSet::new(), BTreeSet::new());
        for file in files {
            // The settings echo and the figure description are documented once, in
            // the manifest.json section; elsewhere a section names the key only.
            let own = files.contains(&"dump-manifest.schema.json");
            let s = if *file == "trace-batch.schema.json" {
                // Its lives are `trace --photon`'s answers, documented in that section.
                let mut s = schema(file);
                if let Some(o) = s.as_object_mut() {
                    o.remove("$defs");
                }
                s
            } else if own {
                schema(file)
            } else {
                without_defs(schema(file), SHARED_DEFS)
            };
            property_names(&s, &mut props);
            enum_values(&s, &mut allowed);
        }
        let file = files.join(" + ");
        let doc = documented(from, to);
        let missing: Vec<_> = props.iter().filter(|p| !doc.contains(*p)).collect();
        assert!(
            missing.is_empty(),
            "{file}: keys docs/dumps.md does not document: {missing:?}"
        );
        let unknown: Vec<_> = doc
            .iter()
            .filter(|d| {
                !props.contains(*d) && !allowed.contains(*d) && !values.contains(d.as_str())
            })
            .collect();
        assert!(
            unknown.is_empty(),
            "{file}: docs/dumps.md documents keys the schema lacks: {unknown:?}"
        );
    }
}
