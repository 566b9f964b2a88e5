//! Issue 28, parts 5 and 6: the memory budget counts every pixel, and every refusal of
//! `photonscope serve` is one line of JSON.
//!
//! Part 5 measures what the commands hold: each run stops at a fault-injection pause
//! after its last byte is written (`PHOTONSCOPE_FAULT=pause=…`), its peak resident
//! memory (VmHWM) is read from /proc, and the run is then interrupted. The peak above a
//! tiny run's must stay within the command's own estimate (the figure it prints when it
//! refuses), and a render's cost per pixel within the 24 bytes docs/performance.md
//! states. Runs too large for `--max-memory` are refused before they start, with exit
//! code 2 and the estimate.

use crate::common::{repo, temp_dir};
use crate::faults::{paused, signal};
use crate::http::{raw, Server};

fn cornell() -> String {
    repo().join("scenes/cornell.json").display().to_string()
}

/// A byte count as photonscope prints it ("336.0 MiB"), in bytes.
fn parse_human(value: &str, unit: &str) -> f64 {
    let v: f64 = value
        .parse()
        .unwrap_or_else(|_| panic!("not a number: {value}"));
    let scale = match unit {
        "bytes" => 1.0,
        "KiB" => 1024.0,
        "MiB" => 1024.0 * 1024.0,
        "GiB" => 1024.0 * 1024.0 * 1024.0,
        "TiB" => 1024.0f64.powi(4),
        other => panic!("unknown unit {other}"),
    };
    v * scale
}

/// The estimate in a refusal's message: the bytes after its first "needs about".
fn estimate_in(message: &str) -> f64 {
    let rest = message
        .split("needs about ")
        .nth(1)
        .unwrap_or_else(|| panic!("no estimate in `{message}`"));
    let mut words = rest.split_whitespace();
    let (value, unit) = (words.next().unwrap(), words.next().unwrap());
    parse_human(value, unit)
}

/// Runs `args` with `--max-memory 1K`: the command's estimate of what it holds besides
/// its photons, from the message of its first refusal.
fn estimate_of(args: &[&str]) -> f64 {
    let out = crate::common::cli()
        .args(args)
        .args(["--max-memory", "1K"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    estimate_in(&err)
}

/// Runs `args` to the pause at `phase` (after every byte of its output is written) and
/// returns its peak resident memory in bytes; the run is then interrupted (exit 130).
fn peak_of(args: &[&str], phase: &str) -> f64 {
    let mut peak = 0.0;
    let (code, err) = paused(args, &format!("pause={phase}"), |pid| {
        let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap();
        let kb: f64 = status
            .lines()
            .find_map(|l| l.strip_prefix("VmHWM:"))
            .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
            .expect("VmHWM in /proc/PID/status");
        peak = kb * 1024.0;
        signal(pid, "-INT");
    });
    assert_eq!(code, 130, "{args:?}: {err}");
    peak
}

/// A row of the peak test: the command, its output flag and output, the image's side,
/// more flags, the fault-injection pause after its last write, and the most bytes per
/// pixel allowed besides the estimate.
type PeakRow<'a> = (
    &'a str,
    &'a str,
    &'a str,
    u32,
    &'a [&'a str],
    &'a str,
    Option<f64>,
);

/// The peak memory of a render, a dump (its pictures, records and second pass) and a
/// render through the irradiance cache, above a 16×16 render's, within the command's
/// estimate; a render's, per pixel, within 24 bytes (the frame, the eye pass and the
/// PNG encoder). On the code before issue 28 a render held 88 bytes per pixel (218
/// with the cache's candidates), a dump 300, over estimates of 27 and 142.
#[test]
fn what_a_run_holds_per_pixel_is_within_its_estimate() {
    let dir = temp_dir("pixels-peak");
    let scene = cornell();
    let png = dir.join("a.png").display().to_string();
    let folder = dir.join("dump").display().to_string();
    let base_args = [
        "render",
        &scene,
        "-o",
        &png,
        "-q",
        "--photons",
        "2000",
        "--final-gather",
        "0",
        "--width",
        "16",
        "--height",
        "16",
    ];
    let base = peak_of(&base_args, "rename");
    let rows: &[PeakRow] = &[
        (
            "render",
            "-o",
            &png,
            768,
            &["--final-gather", "0"],
            "rename",
            Some(24.0),
        ),
        (
            "render",
            "-o",
            &png,
            512,
            &["--final-gather", "32"],
            "rename",
            Some(24.0),
        ),
        (
            "dump",
            "--out",
            &folder,
            384,
            &["--final-gather", "32"],
            "commit",
            None,
        ),
    ];
    for &(cmd, flag, out, size, flags, phase, per_pixel) in rows {
        let side = size.to_string();
        let mut args = vec![cmd, scene.as_str(), flag, out, "-q", "--photons", "2000"];
        args.extend(["--width", &side, "--height", &side]);
        args.extend(flags);
        let estimate = estimate_of(&args);
        let held = peak_of(&args, phase) - base;
        let pixels = (size * size - 16 * 16) as f64;
        assert!(
            held <= estimate,
            "{cmd} {size}x{size} {flags:?}: held {:.1} MiB above a 16x16 render, more than its estimate of {:.1} MiB",
            held / 1048576.0,
            estimate / 1048576.0
        );
        if let Some(limit) = per_pixel {
            assert!(
                held / pixels <= limit,
                "{cmd} {size}x{size} {flags:?}: {:.1} bytes per pixel, more than {limit}",
                held / pixels
            );
        }
        assert!(!dir.join("dump").exists() && !dir.join("a.png").exists());
    }
}

/// A run larger than `--max-memory` is refused before it starts (exit 2, the size and
/// the estimate in the message, no output), and one that fits runs.
#[test]
fn a_run_beyond_the_budget_is_refused_at_once_with_the_estimate() {
    let dir = temp_dir("pixels-refused");
    let scene = cornell();
    let png = dir.join("a.png").display().to_string();
    let folder = dir.join("dump").display().to_string();
    // (arguments, expected exit code, fragments of stderr)
    let rows: &[(&[&str], i32, &[&str])] = &[
        (
            &[
                "render",
                &scene,
                "-o",
                &png,
                "--width",
                "4096",
                "--height",
                "4096",
                "--max-memory",
                "256M",
            ],
            2,
            &[
                "a 4096x4096 frame needs about 336.0 MiB",
                "the --max-memory limit of 256.0 MiB",
                "lower --width and --height",
            ],
        ),
        (
            &[
                "render",
                &scene,
                "-o",
                &png,
                "--width",
                "16384",
                "--height",
                "16384",
                "--photons",
                "2000",
                "--max-memory",
                "4G",
            ],
            2,
            &[
                "a 16384x16384 frame needs about 5.2 GiB",
                "the --max-memory limit of 4.0 GiB",
            ],
        ),
        (
            &[
                "render",
                &scene,
                "-o",
                &png,
                "--method",
                "sppm",
                "--width",
                "2048",
                "--height",
                "2048",
                "--max-memory",
                "256M",
            ],
            2,
            &["sppm over 2048x2048 pixels needs about"],
        ),
        // Estimated at 142 MiB before issue 28 (the dump then held 300 MiB and ran).
        (
            &[
                "dump",
                &scene,
                "--out",
                &folder,
                "--width",
                "1024",
                "--height",
                "1024",
                "--photons",
                "2000",
                "--max-memory",
                "180M",
            ],
            2,
            &[
                "a dump of 1024x1024 pixels needs about",
                "lower --width and --height",
            ],
        ),
        (
            &[
                "explain",
                &scene,
                "--pixel",
                "0,0",
                "--width",
                "16384",
                "--height",
                "16384",
                "--max-memory",
                "2G",
            ],
            2,
            &["a run of 16384x16384 pixels needs about 5.2 GiB"],
        ),
        (
            &[
                "serve",
                &scene,
                "--port",
                "0",
                "--width",
                "4096",
                "--height",
                "4096",
                "--max-memory",
                "256M",
            ],
            2,
            &["a debugging run of 4096x4096 pixels needs about"],
        ),
        (
            &[
                "render",
                &scene,
                "-o",
                &png,
                "-q",
                "--width",
                "256",
                "--height",
                "256",
                "--photons",
                "2000",
                "--final-gather",
                "0",
                "--max-memory",
                "64M",
            ],
            0,
            &[],
        ),
    ];
    for &(args, code, fragments) in rows {
        let out = crate::common::cli().args(args).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{args:?}: {err}");
        for f in fragments {
            assert!(err.contains(f), "{args:?}: `{f}` not in `{err}`");
        }
        if code == 2 {
            assert_eq!(err.trim().lines().count(), 1, "{err}");
            assert!(out.stdout.is_empty(), "{args:?} printed {:?}", out.stdout);
            assert!(!dir.join("a.png").exists() && !dir.join("dump").exists());
        } else {
            assert!(dir.join("a.png").is_file());
            std::fs::remove_file(dir.join("a.png")).unwrap();
        }
    }
}

/// Every route of the server: (path, the methods it answers).
const ROUTES: &[(&str, &str)] = &[
    ("/", "GET"),
    ("/app.js", "GET"),
    ("/style.css", "GET"),
    ("/api/info", "GET"),
    ("/api/status", "GET"),
    ("/api/render.png", "GET"),
    ("/api/radiance", "GET"),
    ("/api/overlay.png", "GET"),
    ("/api/overlay.json", "GET"),
    ("/api/explain", "GET"),
    ("/api/trace", "GET"),
    ("/api/query", "GET"),
    ("/api/gather.png", "GET"),
    ("/api/path.png", "GET"),
    ("/api/gather.json", "GET"),
    ("/api/path.json", "GET"),
    ("/api/photon-at", "GET"),
    ("/api/step.png", "GET"),
    ("/api/final-gather.png", "GET"),
    ("/api/step.json", "GET"),
    ("/api/render", "POST"),
];

/// Methods tried on every route that does not answer them.
const METHODS: &[&str] = &[
    "GET", "HEAD", "POST", "PUT", "DELETE", "PATCH", "OPTIONS", "TRACE", "BREW",
];

/// Every refusal over real HTTP, table-driven over (method, path): each route with each
/// method it does not answer (405, with the methods it does in Allow), and paths that
/// are no route (404): the status, `content-type: application/json` and a body of one
/// line that parses as JSON and validates against docs/schema/api-error.schema.json
/// (HEAD answers carry no body). Before issue 28, a wrong method got 405 with an empty
/// body and no content type.
#[test]
fn every_refusal_is_one_line_of_json_with_its_status() {
    let s = Server::start(&[
        "scenes/cornell.json",
        "--width",
        "32",
        "--height",
        "24",
        "--photons",
        "500",
    ]);
    let a = s.addr.as_str();
    let origin = format!("http://{a}");
    // Requests that pass the same-origin checks, so that the router answers them.
    let own: &[(&str, &str)] = &[("Content-Type", "application/json"), ("Origin", &origin)];
    let mut rows: Vec<(&str, String, u16)> = Vec::new();
    for &(path, answers) in ROUTES {
        for &m in METHODS {
            let ok = m == answers || (answers == "GET" && m == "HEAD");
            if !ok {
                rows.push((m, path.to_string(), 405));
            }
        }
    }
    for path in [
        "/nope",
        "/api",
        "/api/",
        "/api/nope",
        "/api/info/",
        "/API/INFO",
        "/app.js/x",
        "/api/render/x",
        "//api/info",
        "/%2e%2e/etc/passwd",
        "/api/info%00",
        "/index.html",
    ] {
        for m in ["GET", "HEAD", "POST", "PUT"] {
            rows.push((m, path.to_string(), 404));
        }
    }
    for (method, path, status) in &rows {
        let r = raw(a, method, path, Some(a), own, b"");
        let what = format!("{method} {path}");
        assert_eq!(r.status, *status, "{what}: {}", r.text());
        let ty = r.header("content-type").unwrap_or_default();
        assert!(
            ty.starts_with("application/json"),
            "{what}: content-type `{ty}`"
        );
        if *status == 405 {
            let allow = r.header("allow").unwrap_or_default();
            assert!(!allow.is_empty(), "{what}: no Allow header");
        }
        if *method == "HEAD" {
            assert!(r.body.is_empty(), "{what}: a HEAD answer with a body");
            continue;
        }
        let text = r.text();
        assert_eq!(text.trim_end().lines().count(), 1, "{what}: `{text}`");
        crate::schema::assert_valid_text("api-error.schema.json", &text);
        let message = r.json()["error"].as_str().unwrap_or_default().to_string();
        assert!(
            !message.is_empty() && !message.contains('\n'),
            "{what}: `{text}`"
        );
        if *status == 405 {
            assert!(message.contains(path.as_str()), "{what}: `{message}`");
        }
    }
    // Still serving.
    assert_eq!(crate::http::get(a, "/api/info").status, 200);
}
