//! Parts 4 and 5: one memory budget for every command and method, one validation, and
//! explain's memory that does not grow with the samples it does not print.

use super::*;

// Part 4: one memory budget, photons counted as they accrue.

#[test]
fn every_command_and_method_stops_at_the_memory_budget_with_exit_2() {
    let dir = temp_dir("siege-memory");
    write_scene(&dir, "white_closed.json", WHITE_CLOSED);
    write_scene(&dir, "s.json", SMALL);
    let w = "white_closed.json";
    for args in [
        vec![
            "render",
            w,
            "-o",
            "x.png",
            "--photons",
            "2000000",
            "--max-memory",
            "256M",
        ],
        vec![
            "dump",
            w,
            "--out",
            "d",
            "--photons",
            "2000000",
            "--max-memory",
            "256M",
        ],
        vec![
            "explain",
            w,
            "--pixel",
            "3,3",
            "--photons",
            "2000000",
            "--max-memory",
            "256M",
        ],
        vec![
            "render",
            w,
            "-o",
            "x.png",
            "--method",
            "sppm",
            "--photons-per-iteration",
            "500000",
            "--max-memory",
            "64M",
        ],
        vec![
            "dump",
            "s.json",
            "--out",
            "d",
            "--method",
            "sppm",
            "--width",
            "16384",
            "--height",
            "16384",
            "--max-memory",
            "256M",
        ],
        vec![
            "serve",
            w,
            "--port",
            "0",
            "--photons",
            "2000000",
            "--max-memory",
            "256M",
        ],
        vec![
            "serve",
            "s.json",
            "--port",
            "0",
            "--photons",
            "100000",
            "--max-memory",
            "2M",
        ],
    ] {
        let e = input_error(&args, &dir);
        assert!(e.contains("--max-memory"), "{args:?}: {e}");
        assert!(!dir.join("x.png").exists() && !dir.join("d").exists());
    }
    // Without the flag, under an address-space limit: the budget is what the limit
    // leaves, and the run stops with its message instead of an allocation abort.
    let exe = env!("CARGO_BIN_EXE_photonscope");
    let o = Command::new("sh")
        .args([
            "-c",
            &format!("ulimit -v 3000000 && exec '{exe}' render {w} -o x.png --photons 4000000 --threads 2"),
        ])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--photons"), "{}", stderr(&o));
    // Budgets that fit still run.
    let o = run(&["render", w, "-o", "x.png", "--max-memory", "256M"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
}

// Part 5: one validation.

#[test]
fn serve_validates_its_runs_as_render_does_and_takes_a_scene_named_with_a_dash() {
    let dir = temp_dir("siege-validate");
    write_scene(&dir, "s.json", SMALL);
    let render = input_error(
        &[
            "render",
            "s.json",
            "-o",
            "x.png",
            "--cache-min-spacing",
            "5",
            "--cache-max-spacing",
            "1",
        ],
        &dir,
    );
    let serve = input_error(
        &[
            "serve",
            "s.json",
            "--port",
            "0",
            "--cache-min-spacing",
            "5",
            "--cache-max-spacing",
            "1",
        ],
        &dir,
    );
    assert!(serve.contains("--cache-min-spacing"), "{serve}");
    assert_eq!(render, serve);
    // A scene whose name starts with `-`, re-rendered from the panel.
    write_scene(&dir, "-dash.json", SMALL);
    let s = Served::start(&["--port", "0", "--", "-dash.json"], &dir);
    s.wait(60, "first run", |st| st["current"] == 1);
    let r = post_json(&s.addr, "/api/render", &serde_json::json!({"gather": "12"}));
    assert_eq!(r.status, 202, "{}", r.text());
    s.wait(60, "the re-render", |st| st["current"] == 2);
}

/// The peak resident memory of `photonscope ARGS` in KiB, read from /proc while it runs
/// (VmHWM only grows, so the last reading before it ends is its peak but for the
/// printing at the end).
fn peak_kib(args: &[&str], cwd: &Path) -> u64 {
    let mut child = bin()
        .args(args)
        .current_dir(cwd)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut peak = 0;
    let t = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if let Ok(s) = std::fs::read_to_string(format!("/proc/{}/status", child.id())) {
            if let Some(kib) = s
                .lines()
                .find_map(|l| l.strip_prefix("VmHWM:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
            {
                peak = peak.max(kib);
            }
        }
        assert!(
            t.elapsed() < Duration::from_secs(120),
            "{args:?} did not end"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    peak
}

#[test]
fn explain_memory_does_not_grow_with_the_samples_it_does_not_print() {
    let dir = temp_dir("siege-explain-memory");
    write_scene(&dir, "s.json", SMALL);
    let args = |spp: &'static str| {
        [
            "explain",
            "s.json",
            "--pixel",
            "16,12",
            "--spp",
            spp,
            "--final-gather",
            "1024",
            "--irradiance-cache",
            "false",
            "--json",
        ]
    };
    let few = peak_kib(&args("10"), &dir);
    let many = peak_kib(&args("1000"), &dir);
    // Each sample's 1024 final-gather rays used to be kept: about 0.2 MiB a sample.
    assert!(
        many < few + 24 * 1024,
        "explain peaked at {few} KiB with 10 samples and {many} KiB with 1000"
    );
}
