//! photonscope under attack and overload (issue 20): a page on another site cannot
//! drive the server, threads and connections stay bounded, one memory budget holds
//! everywhere, Ctrl-C and cancel stop every method, `--reference` is guarded, and
//! messages tell the truth. Every network test talks to a server on 127.0.0.1 (or
//! another loopback address) only, with a bounded number of connections and bounded
//! waits.

use crate::common::temp_dir;
use crate::http::{get, post_json, raw, Answer};
use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

/// A small scene that renders in a fraction of a second.
const SMALL: &str = r#"{
  "camera": {"eye": [0, 1, -4], "look_at": [0, 0.5, 0], "width": 32, "height": 24},
  "lights": [{"type": "point", "position": [0, 3, 0], "power": [10, 10, 10]}],
  "materials": {"white": {"type": "diffuse", "albedo": [0.7, 0.7, 0.7]}},
  "objects": [
    {"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "white"},
    {"type": "sphere", "center": [0, 0.5, 0], "radius": 0.5, "material": "white"}
  ],
  "photons": {"global": 3000, "caustic": 0, "gather": 20}
}"#;

/// A closed box of white walls (albedo 0.98) around a point light: each photon emitted
/// bounces tens of times and is stored at every bounce.
const WHITE_CLOSED: &str = r#"{
  "camera": {"eye": [0, 0, -0.9], "look_at": [0, 0, 0], "width": 32, "height": 24},
  "lights": [{"type": "point", "position": [0, 0.5, 0], "power": [10, 10, 10]}],
  "materials": {"white": {"type": "diffuse", "albedo": [0.98, 0.98, 0.98]}},
  "objects": [
    {"type": "plane", "point": [0, -1, 0], "normal": [0, 1, 0], "material": "white"},
    {"type": "plane", "point": [0, 1, 0], "normal": [0, -1, 0], "material": "white"},
    {"type": "plane", "point": [-1, 0, 0], "normal": [1, 0, 0], "material": "white"},
    {"type": "plane", "point": [1, 0, 0], "normal": [-1, 0, 0], "material": "white"},
    {"type": "plane", "point": [0, 0, -1], "normal": [0, 0, 1], "material": "white"},
    {"type": "plane", "point": [0, 0, 1], "normal": [0, 0, -1], "material": "white"}
  ],
  "photons": {"global": 1000, "caustic": 0, "gather": 20,
              "max_radius": 0.2, "caustic_max_radius": 0.1}
}"#;

use crate::common::cli as bin;

fn write_scene(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn run(args: &[&str], cwd: &Path) -> Output {
    bin()
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("run photonscope")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The one-line error of a run that must fail with exit code 2, never an abort.
fn input_error(args: &[&str], cwd: &Path) -> String {
    let o = run(args, cwd);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "photonscope {args:?}: {e}");
    assert_eq!(e.trim_end().lines().count(), 1, "{e}");
    e
}

/// `photonscope serve ARGS` started in `cwd`, with its stderr kept.
struct Served {
    child: Child,
    addr: String,
}

impl Served {
    fn start(args: &[&str], cwd: &Path) -> Served {
        let mut child = bin()
            .arg("serve")
            .args(args)
            .current_dir(cwd)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("start photonscope serve");
        let mut out = BufReader::new(child.stdout.take().unwrap());
        let mut line = String::new();
        out.read_line(&mut line).unwrap();
        let addr = line
            .split("http://")
            .nth(1)
            .and_then(|r| r.split('/').next())
            .unwrap_or_else(|| panic!("no URL in `{line}`"))
            .to_string();
        Served { child, addr }
    }

    fn pid(&self) -> u32 {
        self.child.id()
    }

    fn threads(&self) -> usize {
        let s = std::fs::read_to_string(format!("/proc/{}/status", self.pid())).unwrap();
        s.lines()
            .find_map(|l| l.strip_prefix("Threads:"))
            .unwrap()
            .trim()
            .parse()
            .unwrap()
    }

    fn status(&self) -> serde_json::Value {
        get(&self.addr, "/api/status").json()
    }

    /// Waits (at most `secs` seconds) until `done(status)` holds.
    fn wait(&self, secs: u64, what: &str, done: impl Fn(&serde_json::Value) -> bool) {
        let t = Instant::now();
        loop {
            let s = self.status();
            if done(&s) {
                return;
            }
            assert!(t.elapsed() < Duration::from_secs(secs), "{what}: {s}");
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    fn origin(&self) -> String {
        format!("http://{}", self.addr)
    }
}

impl Drop for Served {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn post(addr: &str, headers: &[(&str, &str)], body: &str) -> Answer {
    raw(
        addr,
        "POST",
        "/api/render",
        Some(addr),
        headers,
        body.as_bytes(),
    )
}

fn one_line_error(a: &Answer) -> String {
    let e = a.json()["error"].as_str().unwrap_or_default().to_string();
    assert!(!e.is_empty() && !e.contains('\n'), "{}", a.text());
    e
}

// Part 1: same origin only for what changes state.

#[test]
fn a_page_elsewhere_cannot_start_or_cancel_a_run() {
    let dir = temp_dir("siege-csrf");
    write_scene(&dir, "s.json", SMALL);
    let s = Served::start(&["s.json", "--port", "0"], &dir);
    s.wait(60, "first run", |st| st["current"] == 1);
    let a = &s.addr;
    let own = s.origin();
    let body = r#"{"gather":"11"}"#;
    for (headers, status) in [
        (
            vec![
                ("Origin", "http://evil.example"),
                ("Content-Type", "text/plain"),
            ],
            403,
        ),
        (
            vec![
                ("Origin", "http://evil.example"),
                ("Content-Type", "application/json"),
            ],
            403,
        ),
        (
            vec![
                ("Origin", "null"),
                ("Content-Type", "application/x-www-form-urlencoded"),
            ],
            403,
        ),
        (
            vec![("Origin", "null"), ("Content-Type", "application/json")],
            403,
        ),
        (vec![("Content-Type", "application/json")], 403),
        (
            vec![
                ("Origin", own.as_str()),
                ("Sec-Fetch-Site", "cross-site"),
                ("Content-Type", "application/json"),
            ],
            403,
        ),
        (
            vec![("Origin", own.as_str()), ("Content-Type", "text/plain")],
            415,
        ),
        (vec![("Origin", own.as_str())], 415),
    ] {
        let r = post(a, &headers, body);
        assert_eq!(r.status, status, "{headers:?}: {}", r.text());
        one_line_error(&r);
    }
    // Nothing was started or cancelled, and GETs change nothing.
    for _ in 0..3 {
        let st = s.status();
        assert_eq!(st["job"]["id"], 1, "{st}");
        assert_eq!(st["job"]["state"], "done", "{st}");
        assert_eq!(get(a, "/api/info").status, 200);
    }
    // The debugger's own page: its Origin, or Sec-Fetch-Site: same-origin.
    let r = post(
        a,
        &[
            ("Origin", own.as_str()),
            ("Content-Type", "application/json"),
        ],
        body,
    );
    assert_eq!(r.status, 202, "{}", r.text());
    let r = post(
        a,
        &[
            ("Sec-Fetch-Site", "same-origin"),
            ("Content-Type", "application/json; charset=utf-8"),
        ],
        body,
    );
    assert_eq!(r.status, 202, "{}", r.text());
    s.wait(60, "the page's run", |st| st["current"] == 3);
}

// Part 2: one worker, latest wins, no thread per request.

#[test]
fn two_hundred_posts_leave_the_threads_bounded_and_the_latest_wins() {
    let dir = temp_dir("siege-threads");
    write_scene(&dir, "s.json", SMALL);
    // A first run slow enough that every request arrives while it runs.
    let s = Served::start(
        &[
            "s.json",
            "--port",
            "0",
            "--threads",
            "2",
            "--photons",
            "1000000",
            "--width",
            "128",
            "--height",
            "96",
        ],
        &dir,
    );
    let before = s.threads();
    let addr = s.addr.clone();
    let peak = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(before));
    let watching = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(true));
    let pid = s.pid();
    let watcher = {
        let (peak, watching) = (peak.clone(), watching.clone());
        std::thread::spawn(move || {
            while watching.load(std::sync::atomic::Ordering::Relaxed) {
                if let Ok(t) = std::fs::read_to_string(format!("/proc/{pid}/status")) {
                    if let Some(n) = t
                        .lines()
                        .find_map(|l| l.strip_prefix("Threads:"))
                        .and_then(|v| v.trim().parse::<usize>().ok())
                    {
                        peak.fetch_max(n, std::sync::atomic::Ordering::Relaxed);
                    }
                }
                std::thread::sleep(Duration::from_millis(10));
            }
        })
    };
    let clients: Vec<_> = (0..200)
        .map(|i| {
            let addr = addr.clone();
            std::thread::spawn(move || {
                let gather = format!("{}", 10 + i % 50);
                post_json(
                    &addr,
                    "/api/render",
                    &serde_json::json!({"gather": gather, "photons": "2000", "width": "32", "height": "24"}),
                )
                .status
            })
        })
        .collect();
    for c in clients {
        assert_eq!(c.join().unwrap(), 202);
    }
    watching.store(false, std::sync::atomic::Ordering::Relaxed);
    watcher.join().unwrap();
    let peak = peak.load(std::sync::atomic::Ordering::Relaxed);
    // The runtime's blocking threads and the worker are made once; requests add none.
    assert!(
        peak <= before + 8,
        "threads went from {before} to {peak} during 200 requests"
    );
    // The latest request wins: run 201 becomes the current run, and the ones between
    // were replaced or cancelled, never run to the end.
    s.wait(120, "the latest run", |st| st["current"] == 201);
    let st = s.status();
    assert_eq!(st["job"]["id"], 201, "{st}");
    assert_eq!(st["job"]["state"], "done", "{st}");
    assert!(s.threads() <= before + 8);
}

// Part 3: bounded connections.

#[test]
fn slow_clients_are_dropped_and_a_huge_declared_body_is_refused_at_once() {
    let dir = temp_dir("siege-slow");
    write_scene(&dir, "s.json", SMALL);
    let s = Served::start(&["s.json", "--port", "0"], &dir);
    let a = s.addr.clone();
    // A declared 100 TB body: 413 at once, without waiting for it.
    let t = Instant::now();
    let mut c = TcpStream::connect(&a).unwrap();
    c.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
    write!(
        c,
        "POST /api/render HTTP/1.1\r\nHost: {a}\r\nOrigin: http://{a}\r\nContent-Type: application/json\r\nContent-Length: 100000000000000\r\n\r\n"
    )
    .unwrap();
    let mut answer = [0u8; 12];
    c.read_exact(&mut answer).unwrap();
    assert_eq!(&answer, b"HTTP/1.1 413");
    assert!(t.elapsed() < Duration::from_secs(5), "{:?}", t.elapsed());
    // Fifty clients that send half their headers, and one that sends half its body.
    let mut slow: Vec<TcpStream> = (0..50)
        .map(|_| {
            let mut c = TcpStream::connect(&a).unwrap();
            c.write_all(b"GET /api/status HTTP/1.1\r\nHost: ").unwrap();
            c
        })
        .collect();
    let mut half = TcpStream::connect(&a).unwrap();
    write!(
        half,
        "POST /api/render HTTP/1.1\r\nHost: {a}\r\nOrigin: http://{a}\r\nContent-Type: application/json\r\nContent-Length: 100\r\n\r\n{{\"gather\""
    )
    .unwrap();
    // Meanwhile the server answers others.
    assert_eq!(get(&a, "/api/status").status, 200);
    // The server closes each slow connection (header timeout: 10 s) well within 40 s.
    let t = Instant::now();
    for c in &mut slow {
        c.set_read_timeout(Some(Duration::from_secs(40))).unwrap();
        let mut buf = Vec::new();
        let r = c.read_to_end(&mut buf);
        assert!(
            r.is_ok() || t.elapsed() < Duration::from_secs(40),
            "a slow client was kept open"
        );
        assert!(
            t.elapsed() < Duration::from_secs(40),
            "a slow client was kept open"
        );
    }
    half.set_read_timeout(Some(Duration::from_secs(40)))
        .unwrap();
    let mut buf = String::new();
    let _ = half.read_to_string(&mut buf);
    assert!(buf.starts_with("HTTP/1.1 408"), "{buf}");
    assert_eq!(get(&a, "/api/status").status, 200);
}

#[test]
fn the_server_recovers_when_file_descriptors_run_out() {
    let dir = temp_dir("siege-fds");
    write_scene(&dir, "s.json", SMALL);
    let exe = env!("CARGO_BIN_EXE_photonscope");
    // 64 open files at most for the server.
    let mut child = Command::new("sh")
        .args([
            "-c",
            &format!("ulimit -n 64 && exec '{exe}' serve s.json --port 0"),
        ])
        .current_dir(&dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut out = BufReader::new(child.stdout.take().unwrap());
    let mut line = String::new();
    out.read_line(&mut line).unwrap();
    let a = line
        .split("http://")
        .nth(1)
        .and_then(|r| r.split('/').next())
        .unwrap()
        .to_string();
    // 150 connections that send half their headers and stay open: far more than the
    // server may open files.
    let held: Vec<TcpStream> = (0..150)
        .filter_map(|_| {
            let mut c = TcpStream::connect(&a).ok()?;
            c.write_all(b"GET /api/status HTTP/1.1\r\nHost: ").ok()?;
            Some(c)
        })
        .collect();
    std::thread::sleep(Duration::from_millis(500));
    // While they are still held, the server answers again within a bounded wait (the
    // connections it took time out, the others were refused at once).
    let t = Instant::now();
    loop {
        let ok = std::panic::catch_unwind(|| get(&a, "/api/status").status == 200).unwrap_or(false);
        if ok {
            break;
        }
        assert!(
            t.elapsed() < Duration::from_secs(30),
            "the server did not answer again"
        );
        std::thread::sleep(Duration::from_millis(200));
    }
    drop(held);
    assert_eq!(get(&a, "/api/status").status, 200);
    assert!(child.try_wait().unwrap().is_none(), "the server ended");
    let _ = child.kill();
    let _ = child.wait();
}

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

// Part 6: Ctrl-C and cancel stop everything.

fn interrupted_after(
    args: &[&str],
    cwd: &Path,
    after: Duration,
) -> (Option<i32>, Duration, Vec<u8>) {
    let mut child = bin()
        .args(args)
        .current_dir(cwd)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(after);
    assert!(
        child.try_wait().unwrap().is_none(),
        "{args:?} ended before the signal"
    );
    Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    let t = Instant::now();
    let mut stdout = child.stdout.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut v = Vec::new();
        let _ = stdout.read_to_end(&mut v);
        v
    });
    loop {
        if let Some(st) = child.try_wait().unwrap() {
            return (st.code(), t.elapsed(), reader.join().unwrap());
        }
        if t.elapsed() > Duration::from_secs(30) {
            let _ = child.kill();
            panic!("{args:?} still running 30 s after SIGINT");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn sigint_ends_sppm_render_and_explain_within_about_a_second() {
    let dir = temp_dir("siege-sigint");
    write_scene(&dir, "s.json", SMALL);
    let (code, took, _) = interrupted_after(
        &[
            "render",
            "s.json",
            "-o",
            "x.png",
            "--method",
            "sppm",
            "--iterations",
            "100000",
            "--photons-per-iteration",
            "1000",
            "--quiet",
        ],
        &dir,
        Duration::from_millis(1500),
    );
    assert_eq!(code, Some(130));
    assert!(
        took < Duration::from_secs(3),
        "render --method sppm took {took:?}"
    );
    assert!(!dir.join("x.png").exists());
    let (code, took, out) = interrupted_after(
        &[
            "explain",
            "s.json",
            "--pixel",
            "16,12",
            "--method",
            "sppm",
            "--iterations",
            "100000",
            "--photons-per-iteration",
            "1000",
            "--json",
        ],
        &dir,
        Duration::from_millis(1500),
    );
    assert_eq!(code, Some(130));
    assert!(took < Duration::from_secs(3), "explain took {took:?}");
    assert!(
        out.is_empty(),
        "an interrupted explain printed {} bytes",
        out.len()
    );
}

#[test]
fn a_cancelled_serve_run_frees_the_worker_within_about_a_second() {
    let dir = temp_dir("siege-cancel");
    write_scene(&dir, "s.json", SMALL);
    // A first run of 6 million photons: tens of seconds of tracing and balancing.
    let s = Served::start(
        &[
            "s.json",
            "--port",
            "0",
            "--photons",
            "6000000",
            "--threads",
            "2",
        ],
        &dir,
    );
    s.wait(60, "the first run to start tracing", |st| {
        st["job"]["stage"]
            .as_str()
            .unwrap_or("")
            .contains("tracing")
    });
    std::thread::sleep(Duration::from_millis(500));
    let t = Instant::now();
    let r = post_json(
        &s.addr,
        "/api/render",
        &serde_json::json!({"photons": "2000", "width": "32", "height": "24"}),
    );
    assert_eq!(r.status, 202, "{}", r.text());
    s.wait(30, "the new run", |st| st["current"] == 2);
    assert!(
        t.elapsed() < Duration::from_secs(4),
        "the replacement took {:?}",
        t.elapsed()
    );
}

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

// Part 8: --host that works.

#[test]
fn another_host_address_accepts_loopback_names_and_its_own_address() {
    let dir = temp_dir("siege-host");
    write_scene(&dir, "s.json", SMALL);
    let s = Served::start(&["s.json", "--port", "0", "--host", "127.0.0.2"], &dir);
    let port = s.addr.rsplit(':').next().unwrap().to_string();
    assert!(s.addr.starts_with("127.0.0.2:"), "{}", s.addr);
    for host in [
        format!("127.0.0.2:{port}"),
        format!("127.0.0.1:{port}"),
        format!("localhost:{port}"),
        format!("[::1]:{port}"),
    ] {
        let r = raw(&s.addr, "GET", "/api/status", Some(&host), &[], b"");
        assert_eq!(r.status, 200, "{host}");
    }
    for host in [format!("evil.example:{port}"), format!("127.0.0.3:{port}")] {
        let r = raw(&s.addr, "GET", "/api/status", Some(&host), &[], b"");
        assert_eq!(r.status, 403, "{host}");
        assert!(one_line_error(&r).contains("DNS rebinding"));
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
