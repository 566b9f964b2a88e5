//! Parts 1 to 3 and 8: what a page elsewhere, a flood of posts, slow clients, exhausted
//! file descriptors and another host address do to the server.

use super::*;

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
