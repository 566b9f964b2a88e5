//! explain's text: the model's sentences in order, its tables cut to `rows` rows.

use super::model::{EventView, ExplainAnswer, RecordMade};
use crate::gather::PhotonTableNames;
use crate::text::Names;
use crate::values::t3;
use std::fmt::Write;

/// The explanation as `photonscope explain` prints it, from the model alone: its
/// header, then every step, the cache records made here, the SPPM history and the
/// summary. Lists longer than `rows` are cut, with a count of the rest. A saved
/// `--json` answer read back prints the very same text.
pub fn answer_text(a: &ExplainAnswer, rows: usize) -> String {
    let names = PhotonTableNames {
        traceable: a.photon_map.is_none(),
        note: a.photon_table_note.clone(),
    };
    text(a, &names, &a.header.join("\n"), rows)
}

/// The explanation as text under another `header` (the command and the render
/// settings), its photons named by `names`: as [`answer_text`] otherwise.
pub fn to_text(a: &ExplainAnswer, names: &Names, header: &str, rows: usize) -> String {
    text(a, &PhotonTableNames::of(names), header, rows)
}

/// The text under `header`, its photon tables named by `names`.
fn text(a: &ExplainAnswer, names: &PhotonTableNames, header: &str, rows: usize) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "{header}");
    for s in &a.events {
        let pad = " ".repeat(s.indent);
        let mut line = |l: &str| {
            let _ = if l.is_empty() {
                writeln!(out)
            } else {
                writeln!(out, "{pad}{l}")
            };
        };
        for l in &s.text {
            line(l);
        }
        match &s.data {
            EventView::Gather(g) => g.lines(names, rows).iter().for_each(|l| line(l)),
            EventView::CacheLookup {
                records,
                irradiance,
                ..
            } if !records.is_empty() => {
                records.iter().take(rows).for_each(|r| line(&r.text));
                if records.len() > rows {
                    line(&format!("    … {} more records", records.len() - rows));
                }
                line(&format!(
                    "    interpolated irradiance Σ w E / Σ w = {}; indirect = ρ/π × E",
                    t3(irradiance)
                ));
            }
            _ => {}
        }
    }
    for r in a.cache_records_made.iter().chain(&a.cache_records_used) {
        let _ = writeln!(out);
        record_text(&mut out, r, rows);
    }
    for j in &a.jensen_gathers {
        let _ = writeln!(out);
        let _ = writeln!(out, "{}", j.text[0]);
        for l in j.gather.lines(names, rows) {
            let _ = writeln!(out, "  {l}");
        }
        for l in &j.text[1..] {
            let _ = writeln!(out, "{l}");
        }
    }
    let _ = writeln!(out);
    for l in &a.summary {
        let _ = writeln!(out, "{l}");
    }
    if let Some(s) = &a.sppm {
        out.push_str(&s.table(rows.max(64)));
    }
    out
}

/// A cache record's gather: its sentences, its rays (cut to `rows`) and its result.
fn record_text(out: &mut String, r: &RecordMade, rows: usize) {
    for l in &r.text {
        let _ = writeln!(out, "{l}");
    }
    for ray in r.rays.iter().take(rows) {
        let end = if ray.reached_diffuse {
            format!(" at {}", t3(&ray.end))
        } else {
            String::new()
        };
        // An escaped or untraced ray that passed nothing has nothing more to say.
        let plain = ray.through.is_empty() && ray.surface < 0;
        let way = if plain {
            String::new()
        } else {
            format!(": {}{end}", ray.reached)
        };
        let _ = writeln!(
            out,
            "    ray {}: direction {}, {}{way}, brings back {}",
            ray.index,
            t3(&ray.direction),
            ray.outcome.name(),
            t3(&ray.radiance)
        );
    }
    if r.rays.len() > rows {
        let _ = writeln!(
            out,
            "    … {} more rays (--rows N shows more)",
            r.rays.len() - rows
        );
    }
    let _ = writeln!(out, "{}", r.result);
    for l in r.origins.lines() {
        let _ = writeln!(out, "  {l}");
    }
}
