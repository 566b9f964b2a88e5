//! Part 6: Ctrl-C and cancel stop every method within about a second.

use super::*;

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
