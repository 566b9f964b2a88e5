//! Parts 7 and 9: `--reference` guarded like every input, and messages that tell the truth.

use super::*;

// Part 7: --reference guarded like every input.

#[test]
fn a_reference_must_be_a_regular_file_of_the_size_its_header_says() {
    let dir = temp_dir("siege-reference");
    write_scene(&dir, "s.json", SMALL);
    let sppm = [
        "dump",
        "s.json",
        "--out",
        "d",
        "--method",
        "sppm",
        "--iterations",
        "4",
        "--photons-per-iteration",
        "500",
        "--quiet",
    ];
    let with = |reference: &str| -> Vec<String> {
        let mut v: Vec<String> = sppm.iter().map(|s| s.to_string()).collect();
        v.extend(["--reference".to_string(), reference.to_string()]);
        v
    };
    let header = b"PF\n32 24\n-1.0\n";
    let mut good = header.to_vec();
    for i in 0..32 * 24 * 3 {
        good.extend_from_slice(&(0.1 + (i % 7) as f32 * 0.01).to_le_bytes());
    }
    std::fs::write(dir.join("good.pfm"), &good).unwrap();
    let mut tail = good.clone();
    tail.extend(std::iter::repeat_n(0u8, 1 << 20));
    std::fs::write(dir.join("tail.pfm"), &tail).unwrap();
    std::fs::write(dir.join("short.pfm"), &good[..good.len() - 4]).unwrap();
    let _ = Command::new("mkfifo").arg(dir.join("fifo")).status();
    std::fs::create_dir_all(dir.join("folder")).unwrap();
    for r in [
        "missing.pfm",
        "folder",
        "fifo",
        "/dev/zero",
        "tail.pfm",
        "short.pfm",
    ] {
        if r == "fifo" && !dir.join("fifo").exists() {
            continue;
        }
        let args = with(r);
        let args: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
        let e = input_error(&args, &dir);
        assert!(e.contains(r), "{r}: {e}");
        assert!(!dir.join("d").exists());
    }
    let args = with("good.pfm");
    let args: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
    let o = run(&args, &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("d/sppm.json")).unwrap()).unwrap();
    assert!(j["iterations"][0]["error"].as_f64().unwrap() > 0.0);
    // An all-black reference: the relative error is undefined, and said to be, never 0.
    let mut black = header.to_vec();
    black.extend(std::iter::repeat_n(0u8, 32 * 24 * 12));
    std::fs::write(dir.join("black.pfm"), &black).unwrap();
    let args = with("black.pfm");
    let mut args: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
    args.retain(|a| *a != "--quiet");
    let o = run(&args, &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("undefined"), "{}", stderr(&o));
    let j: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("d/sppm.json")).unwrap()).unwrap();
    assert!(j["error_undefined"].as_str().unwrap().contains("undefined"));
    for it in j["iterations"].as_array().unwrap() {
        assert!(it.get("error").is_none(), "{it}");
    }
}

// Part 9: messages that tell the truth.

#[test]
fn messages_quote_values_as_written_and_a_byte_order_mark_is_skipped() {
    let dir = temp_dir("siege-messages");
    let glossy = SMALL.replace(
        r#""white": {"type": "diffuse", "albedo": [0.7, 0.7, 0.7]}"#,
        r#""white": {"type": "glossy", "roughness": 1e-50}"#,
    );
    write_scene(&dir, "g.json", &glossy);
    let e = input_error(&["render", "g.json", "-o", "x.png"], &dir);
    assert!(e.contains("got 1e-50") && !e.contains("got 0"), "{e}");
    // A byte-order mark before the scene and before an OBJ file.
    write_scene(&dir, "bom.json", &format!("\u{feff}{SMALL}"));
    let o = run(&["render", "bom.json", "-o", "x.png", "--quiet"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::write(
        dir.join("m.obj"),
        "\u{feff}v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n",
    )
    .unwrap();
    let mesh = SMALL.replace(
        r#"{"type": "sphere", "center": [0, 0.5, 0], "radius": 0.5, "material": "white"}"#,
        r#"{"type": "mesh", "obj": "m.obj", "material": "white"}"#,
    );
    write_scene(&dir, "mesh.json", &mesh);
    let e = input_error(&["render", "mesh.json", "-o", "x.png"], &dir);
    assert!(e.contains("m.obj:5:"), "{e}");
    // The maximum radius spans the whole map and the map holds fewer than n photons.
    write_scene(&dir, "s.json", SMALL);
    let o = run(
        &[
            "render", "s.json", "-o", "x.png", "--radius", "3e38", "--gather", "100000",
        ],
        &dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("holds fewer than 100000 admissible photons")
            && !text.contains("stopped at the maximum radius"),
        "{text}"
    );
    assert!(
        text.contains("--photons") && text.contains("--gather"),
        "{text}"
    );
}
