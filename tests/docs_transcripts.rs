//! Whole command outputs in the docs, re-run (issue 19 part 7). An HTML comment
//! `<!--$ photonscope ARGS -->` on the line before a fenced block says that the block is
//! that command's standard output, run from the repository root. The block may open
//! with the command itself as a prompt line (`$ photonscope ARGS`, exactly the
//! comment's command); a line that is only `…` (indentation allowed) stands for any run
//! of lines, so a long output can be cut. Nothing else is fuzzy: every other line is
//! compared as it stands. Outputs with run times in them are elided around those lines.

use crate::common::repo;
use crate::docs_numbers::photonscope_stdout;
use std::collections::HashMap;

/// The comment that names a block's command.
const TRANSCRIPT: &str = "<!--$ photonscope ";

/// The elision line: any run of lines, none included.
const ELISION: &str = "…";

/// The docs whose transcripts are checked, with the fewest each must keep.
const FLOORS: [(&str, usize); 5] = [
    ("README.md", 1),
    ("docs/stages.md", 0),
    ("docs/figures.md", 0),
    ("docs/tutorial.md", 8),
    ("docs/web.md", 0),
];

/// One checked block: the command's arguments, the block's lines and the doc's line
/// number of its first line.
struct Transcript {
    args: String,
    lines: Vec<String>,
    line: usize,
}

/// The transcripts of one doc's text.
fn transcripts(doc: &str, text: &str) -> Vec<Transcript> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        let Some(rest) = l.trim().strip_prefix(TRANSCRIPT) else {
            continue;
        };
        let args = rest
            .strip_suffix("-->")
            .unwrap_or_else(|| panic!("{doc}:{}: an unclosed `<!--$`", i + 1))
            .trim()
            .to_string();
        let fence = lines.get(i + 1).map_or("", |f| f.trim());
        assert!(
            fence.starts_with("```"),
            "{doc}:{}: `<!--$` must stand right before a fenced block",
            i + 1
        );
        let body: Vec<String> = lines[i + 2..]
            .iter()
            .take_while(|b| !b.trim_start().starts_with("```"))
            .map(|b| b.to_string())
            .collect();
        let prompt = format!("$ photonscope {args}");
        let skip = usize::from(body.first() == Some(&prompt));
        out.push(Transcript {
            args,
            lines: body[skip..].to_vec(),
            line: i + 3 + skip,
        });
    }
    out
}

/// Whether `block` (lines, with elision lines) matches `output` in full. Returns the
/// first block line that could not be matched otherwise, with the output line tried.
fn matches(block: &[String], output: &[&str]) -> Result<(), (usize, String)> {
    let segments: Vec<&[String]> = block.split(|l| l.trim() == ELISION).collect();
    let found_at = |seg: &[String], out: &[&str], at: usize| {
        seg.iter().zip(&out[at..]).all(|(a, b)| a == b) && out.len() - at >= seg.len()
    };
    // The first segment is anchored at the start, the last at the end; those between
    // are found in order, each as early as it can be (a glob with `*` between lines).
    let first = segments[0];
    let mut at = 0;
    if !found_at(first, output, 0) {
        return Err(first_difference(first, output, 0, 0));
    }
    at += first.len();
    if segments.len() == 1 {
        return if at == output.len() {
            Ok(())
        } else {
            Err((first.len(), output[at].to_string()))
        };
    }
    let mut line = first.len() + 1;
    for seg in &segments[1..segments.len() - 1] {
        match (at..=output.len()).find(|&k| found_at(seg, output, k)) {
            Some(k) => at = k + seg.len(),
            None => return Err((line, "(not found after the previous lines)".into())),
        }
        line += seg.len() + 1;
    }
    let last = segments[segments.len() - 1];
    if output.len() < at + last.len() || !found_at(last, output, output.len() - last.len()) {
        let from = output.len().saturating_sub(last.len()).max(at);
        return Err(first_difference(last, output, from, line));
    }
    Ok(())
}

/// The first line of `seg` that differs from `output` read from `from`, numbered from
/// `line`, with the output line found there.
fn first_difference(seg: &[String], output: &[&str], from: usize, line: usize) -> (usize, String) {
    for (k, s) in seg.iter().enumerate() {
        let got = output.get(from + k).copied().unwrap_or("(end of output)");
        if s != got {
            return (line + k, got.to_string());
        }
    }
    (line + seg.len(), "(more output)".into())
}

/// Every transcript in the five docs is its command's output today, line by line, and
/// each doc keeps at least its floor of transcripts.
#[test]
fn transcripts_in_the_docs_are_what_the_commands_print() {
    let mut cache: HashMap<String, String> = HashMap::new();
    let mut wrong = Vec::new();
    let mut counts = Vec::new();
    for (doc, floor) in FLOORS {
        let text = std::fs::read_to_string(repo().join(doc)).unwrap();
        let found = transcripts(doc, &text);
        for t in &found {
            let out = cache.entry(t.args.clone()).or_insert_with(|| {
                photonscope_stdout(&t.args.split_whitespace().collect::<Vec<_>>())
            });
            let output: Vec<&str> = out.lines().collect();
            if let Err((k, got)) = matches(&t.lines, &output) {
                let want = t.lines.get(k).map_or("(end of block)", |s| s.as_str());
                wrong.push(format!(
                    "{doc}:{}: photonscope {}\n  doc:     {want}\n  command: {got}",
                    t.line + k,
                    t.args
                ));
            }
        }
        counts.push((doc, found.len(), floor));
    }
    eprintln!("transcripts checked per doc (doc, blocks, floor): {counts:?}");
    assert!(wrong.is_empty(), "stale transcripts:\n{}", wrong.join("\n"));
    let thin: Vec<_> = counts.iter().filter(|c| c.1 < c.2).collect();
    assert!(
        thin.is_empty(),
        "docs below their floor of transcripts: {thin:?}"
    );
}

/// The matcher: exact lines, elisions that stand for any run of lines, and nothing else.
#[test]
fn transcript_matching_is_exact_but_for_elisions() {
    let b = |s: &[&str]| s.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    let out = ["a", "b", "c", "d", "e"];
    assert!(matches(&b(&out), &out).is_ok());
    assert!(matches(&b(&["a", "…", "e"]), &out).is_ok());
    assert!(matches(&b(&["…", "c", "  …", "e"]), &out).is_ok());
    assert!(matches(&b(&["…"]), &out).is_ok());
    assert!(matches(&b(&["a", "b", "c", "d"]), &out).is_err());
    assert!(matches(&b(&["a", "…", "d"]), &out).is_err());
    assert!(matches(&b(&["b", "…"]), &out).is_err());
    assert!(matches(&b(&["a", "…", "x", "…"]), &out).is_err());
    assert!(matches(&b(&["a", "...", "e"]), &out).is_err());
    assert!(matches(&b(&["a ", "…"]), &out).is_err());
    let doc = "x\n<!--$ photonscope trace a -->\n```text\n$ photonscope trace a\nl1\n…\n```\n";
    let t = transcripts("d", doc);
    assert_eq!((t.len(), t[0].args.as_str()), (1, "trace a"));
    assert_eq!((t[0].lines.clone(), t[0].line), (b(&["l1", "…"]), 5));
}
