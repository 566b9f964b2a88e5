//! Bakes a hash of the pipeline's source (every file under src/) into the crate as
//! `PHOTONSCOPE_CORE_SOURCE`, so that the run cache keys its entries by the code that
//! computed them: a developer who edits the pipeline without raising the version does
//! not read the old code's answers.

use std::path::{Path, PathBuf};

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return;
    };
    for e in rd.flatten() {
        let p = e.path();
        if p.is_dir() {
            files(&p, out);
        } else {
            out.push(p);
        }
    }
}

fn main() {
    let src = Path::new("src");
    println!("cargo:rerun-if-changed=src");
    let mut all = Vec::new();
    files(src, &mut all);
    all.sort();
    // FNV-1a, 64 bits, over each file's path and bytes.
    let mut h: u64 = 0xcbf29ce484222325;
    let mut add = |b: &[u8]| {
        for &x in b {
            h ^= x as u64;
            h = h.wrapping_mul(0x100000001b3);
        }
    };
    for p in &all {
        add(p.to_string_lossy().as_bytes());
        add(&[0]);
        add(&std::fs::read(p).unwrap_or_default());
        add(&[0]);
    }
    println!("cargo:rustc-env=PHOTONSCOPE_CORE_SOURCE={h:016x}");
}
