//! Regenerates every picture in docs/ with photonscope itself:
//!
//! ```sh
//! cargo run --release --example docs_pictures            # all pictures
//! cargo run --release --example docs_pictures -- --fast  # all but the slow renders
//! cargo run --release --example docs_pictures -- --only glossy/  # the jobs that make docs/glossy/…
//! ```
//!
//! The command lines are in jobs.rs; tests/docs_pictures.rs fails when a picture in
//! docs/ differs from what they make.

mod jobs;
#[path = "../../tests/other_mapper/mod.rs"]
mod other_mapper;

use std::path::Path;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let fast = args.iter().any(|a| a == "--fast");
    let only = args
        .iter()
        .position(|a| a == "--only")
        .and_then(|i| args.get(i + 1));
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scratch = std::env::temp_dir().join(format!("photonscope-docs-{}", std::process::id()));
    for (i, job) in jobs::all().enumerate() {
        if fast && job.slow {
            continue;
        }
        if only.is_some_and(|o| !job.copies.iter().any(|(_, to)| to.contains(o.as_str()))) {
            continue;
        }
        println!("photonscope {}", job.args.join(" "));
        if let Err(e) = jobs::run(job, repo, &scratch.join(i.to_string()), &repo.join("docs")) {
            eprintln!("docs_pictures: {e}");
            std::process::exit(1);
        }
        for (_, to) in job.copies {
            println!("  docs/{to}");
        }
    }
    let _ = std::fs::remove_dir_all(&scratch);
}
