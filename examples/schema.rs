//! Writes the JSON Schema of every debugger answer to docs/schema/ (or the folder
//! given), generated from the model types: `cargo run --release --example schema`.
//! tests/schema.rs fails when the committed files differ from what this writes.

fn main() -> std::process::ExitCode {
    let dir = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "docs/schema".to_string());
    if let Err(e) = std::fs::create_dir_all(&dir) {
        eprintln!("schema: cannot create {dir}: {e}");
        return std::process::ExitCode::from(1);
    }
    for s in photonscope::schemas() {
        let path = std::path::Path::new(&dir).join(s.file);
        if let Err(e) = std::fs::write(&path, &s.text) {
            eprintln!("schema: cannot write {}: {e}", path.display());
            return std::process::ExitCode::from(1);
        }
        println!("{} ({})", path.display(), s.describes);
    }
    std::process::ExitCode::SUCCESS
}
