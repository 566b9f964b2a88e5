//! The pictures in docs/ are what `cargo run --release --example docs_pictures` makes:
//! each job of examples/docs_pictures/jobs.rs runs again into a temporary folder and its
//! files must equal docs/'s byte for byte. The slow jobs (full-size renders and dumps)
//! are checked by an ignored test that .ci/run runs; `cargo test --release` checks the
//! small ones (kd-tree steps, queries).

#[path = "../examples/docs_pictures/jobs.rs"]
pub mod jobs;

use crate::common::{repo, temp_dir};

fn check(slow: bool) {
    let tmp = temp_dir(if slow { "docs-slow" } else { "docs-fast" });
    let mut differ = Vec::new();
    for (i, job) in jobs::all().enumerate().filter(|(_, j)| j.slow == slow) {
        let made = tmp.join("docs");
        jobs::run(job, &repo(), &tmp.join(i.to_string()), &made).unwrap();
        for (_, to) in job.copies {
            let ours = std::fs::read(repo().join("docs").join(to)).unwrap_or_default();
            if std::fs::read(made.join(to)).unwrap() != ours {
                differ.push(format!("docs/{to}"));
            }
        }
    }
    let _ = std::fs::remove_dir_all(&tmp);
    assert!(
        differ.is_empty(),
        "these pictures differ from what `cargo run --release --example docs_pictures` makes (run it and commit): {differ:?}"
    );
}

#[test]
fn docs_pictures_are_what_the_generator_makes() {
    check(false);
}

#[test]
#[ignore = "slow: full-size renders and dumps; .ci/run runs it"]
fn docs_renders_are_what_the_generator_makes() {
    check(true);
}
