//! The command a page gives for a picture is the command that made it.
//!
//! Every picture of docs/ is made by a job of examples/docs_pictures/jobs.rs, and
//! tests/docs_pictures.rs checks that the jobs make the committed files byte for byte.
//! This test closes the loop: each page (README.md and docs/*.md) that shows a picture
//! made by a job must also give that job's command line (in a code span or a code
//! block), so a reader who runs the page's command gets the page's picture. The output
//! folder (`--out`, `-o`) and `--quiet` may differ, and a file the job writes into its
//! scratch folder may be named by any path with the same file name.

use crate::common::repo;
use crate::docs_pictures::jobs::{Job, JOBS};
use std::path::{Component, Path, PathBuf};

/// The photonscope command lines a page gives, as argument lists (without the program
/// name), from code spans and code blocks (with `\` continuations joined).
fn commands(md: &str) -> Vec<Vec<String>> {
    let mut texts = Vec::new();
    let mut in_block = false;
    let mut pending = String::new();
    for line in md.lines() {
        if line.trim_start().starts_with("```") {
            in_block = !in_block;
            continue;
        }
        if in_block {
            let l = line.trim();
            if let Some(head) = l.strip_suffix('\\') {
                pending.push_str(head);
                pending.push(' ');
                continue;
            }
            pending.push_str(l);
            texts.push(std::mem::take(&mut pending));
        } else {
            // Code spans: the text between pairs of backticks.
            texts.extend(line.split('`').skip(1).step_by(2).map(str::to_string));
        }
    }
    // A span may break across lines in prose: join spans that the line broke by reading
    // the whole text too.
    let joined = md.replace('\n', " ");
    texts.extend(joined.split('`').skip(1).step_by(2).map(str::to_string));
    texts
        .iter()
        .filter_map(|t| {
            let words: Vec<&str> = t.split_whitespace().collect();
            let at = words
                .iter()
                .position(|w| *w == "photonscope" || w.ends_with("/photonscope"))?;
            let rest: Vec<String> = words[at + 1..].iter().map(|s| s.to_string()).collect();
            (!rest.is_empty()).then_some(rest)
        })
        .collect()
}

/// The arguments without the output folder or file and without `--quiet`.
fn normalised(args: &[String]) -> Vec<String> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < args.len() {
        match args[i].as_str() {
            "--out" | "-o" => i += 2,
            "--quiet" => i += 1,
            a => {
                out.push(a.to_string());
                i += 1;
            }
        }
    }
    out
}

/// Whether a page's argument matches a job's: equal, or the job's `{dir}/NAME` against
/// any path whose file name is NAME.
fn same_word(job: &str, page: &str) -> bool {
    match job.strip_prefix("{dir}/") {
        Some(name) => Path::new(page).file_name().is_some_and(|f| f == name),
        None => job == page,
    }
}

fn gives(page: &[Vec<String>], job: &Job) -> bool {
    let want = normalised(&job.args.iter().map(|s| s.to_string()).collect::<Vec<_>>());
    page.iter()
        .map(|c| normalised(c))
        .any(|got| got.len() == want.len() && want.iter().zip(&got).all(|(w, g)| same_word(w, g)))
}

/// The pictures a page shows, as paths under docs/.
fn pictures(md: &str, page_dir: &Path, docs: &Path) -> Vec<String> {
    md.split("](")
        .skip(1)
        .filter_map(|s| s.split(')').next())
        .filter(|t| t.ends_with(".png"))
        .filter_map(|t| {
            let mut p = PathBuf::new();
            for c in page_dir.join(t).components() {
                match c {
                    Component::ParentDir => {
                        p.pop();
                    }
                    Component::CurDir => {}
                    c => p.push(c),
                }
            }
            p.strip_prefix(docs)
                .ok()
                .map(|r| r.to_string_lossy().into_owned())
        })
        .collect()
}

#[test]
fn every_page_gives_the_command_that_made_each_of_its_pictures() {
    let root = repo();
    let docs = root.join("docs");
    let mut pages = vec![root.join("README.md")];
    let mut md: Vec<PathBuf> = std::fs::read_dir(&docs)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    md.sort();
    pages.extend(md);
    let mut missing = Vec::new();
    let mut checked = 0;
    for page in &pages {
        let text = std::fs::read_to_string(page).unwrap();
        let given = commands(&text);
        let dir = page.parent().unwrap();
        for picture in pictures(&text, dir, &docs) {
            let Some(job) = JOBS
                .iter()
                .find(|j| j.copies.iter().any(|(_, to)| *to == picture))
            else {
                continue;
            };
            checked += 1;
            if !gives(&given, job) {
                missing.push(format!(
                    "{}: docs/{picture} is made by `photonscope {}`, which the page does not give",
                    page.strip_prefix(&root).unwrap().display(),
                    normalised(&job.args.iter().map(|s| s.to_string()).collect::<Vec<_>>())
                        .join(" ")
                ));
            }
        }
    }
    assert!(checked > 30, "only {checked} pictures were checked");
    assert!(missing.is_empty(), "{}", missing.join("\n"));
}

#[test]
fn a_command_without_a_flag_the_job_has_is_not_the_job() {
    let job = Job {
        args: &[
            "dump",
            "scenes/cornell.json",
            "--final-gather",
            "0",
            "--out",
            "{dir}",
        ],
        before: &[],
        copies: &[],
        slow: false,
    };
    let page = commands("Run `photonscope dump scenes/cornell.json --out /tmp/s --quiet`.");
    assert!(!gives(&page, &job));
    let page = commands(
        "```sh\nphotonscope dump scenes/cornell.json \\\n    --final-gather 0 --out /tmp/s\n```",
    );
    assert!(gives(&page, &job));
}
