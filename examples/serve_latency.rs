//! How live the browser debugger feels: `photonscope serve` on the Cornell box at its
//! defaults (final gathering through the irradiance cache), asked over HTTP for pixel
//! explanations, search steps, photon traces, overlays and a re-render at 256×256,
//! next to the library's `render` pipeline at 256×256.
//!
//! Targets (issues 9 and 19): after the first run, a pixel explanation, one search
//! step and a photon's trace each under 100 ms median (the run's maps, precomputed
//! irradiance and cache records are reused, nothing is placed again); an overlay
//! under 200 ms; a re-render at 256×256 in about the time `render` takes. Each line
//! gives the wall-clock median and maximum, and the process's CPU seconds over the
//! requests (the server runs in this process), so a loaded machine can be told from
//! a slow answer.
//!
//! ```text
//! cargo run --release --example serve_latency
//! ```

use photonscope::{build_maps, load_scene, render_frame, BuildOptions, Context, Silent};
use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};

fn get(addr: &str, method: &str, path: &str, body: &str) -> (u16, Vec<u8>) {
    let mut s = TcpStream::connect(addr).expect("connect");
    let req = format!(
        "{method} {path} HTTP/1.1\r\nHost: {addr}\r\nOrigin: http://{addr}\r\nConnection: close\r\nContent-Type: application/json\r\nContent-Length: {}\r\n\r\n{body}",
        body.len()
    );
    s.write_all(req.as_bytes()).unwrap();
    let mut out = Vec::new();
    s.read_to_end(&mut out).unwrap();
    let split = out.windows(4).position(|w| w == b"\r\n\r\n").unwrap_or(0);
    let status = String::from_utf8_lossy(&out[..split.min(12)])
        .split_whitespace()
        .nth(1)
        .and_then(|c| c.parse().ok())
        .unwrap_or(0);
    (status, out[split + 4..].to_vec())
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// This process's CPU seconds so far (user + system), from /proc (0 elsewhere).
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // The fields after the command name's closing parenthesis; utime and stime are
    // the 14th and 15th fields of the line, in clock ticks (100 a second on Linux).
    let rest = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<f64> = rest
        .split_whitespace()
        .map(|x| x.parse().unwrap_or(0.0))
        .collect();
    if f.len() < 13 {
        return 0.0;
    }
    (f[11] + f[12]) / 100.0
}

/// Median and maximum of `n` timings of `f`, and the CPU milliseconds per call.
fn timed_cpu(n: usize, f: impl FnMut(usize)) -> (f64, f64, f64) {
    let c0 = cpu_seconds();
    let (med, max) = timed(n, f);
    (med, max, (cpu_seconds() - c0) * 1e3 / n as f64)
}

/// Median and maximum of `n` timings of `f`.
fn timed(n: usize, mut f: impl FnMut(usize)) -> (f64, f64) {
    let mut t: Vec<f64> = (0..n)
        .map(|i| {
            let t0 = Instant::now();
            f(i);
            ms(t0.elapsed())
        })
        .collect();
    t.sort_by(f64::total_cmp);
    (t[n / 2], t[n - 1])
}

fn wait_for(addr: &str, run: u64) {
    loop {
        let (_, b) = get(addr, "GET", "/api/status", "");
        let v: serde_json::Value = serde_json::from_slice(&b).unwrap();
        if v["current"].as_u64() >= Some(run) {
            return;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn main() {
    let scene = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes/cornell.json");
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let args = [
        "photonscope".to_string(),
        "serve".to_string(),
        scene.to_string_lossy().to_string(),
        "--port".to_string(),
        port.to_string(),
    ];
    let t0 = Instant::now();
    std::thread::spawn(move || photonscope::run_cli(args).expect("serve"));
    let addr = format!("127.0.0.1:{port}");
    while TcpStream::connect(&addr).is_err() {
        std::thread::sleep(Duration::from_millis(10));
    }
    wait_for(&addr, 1);
    println!(
        "first run (Cornell box, 512x512, 200,000 photons): {:.0} ms",
        ms(t0.elapsed())
    );

    let pixels = [(100, 470), (256, 256), (30, 200), (400, 100), (480, 480)];
    let (med, max, cpu) = timed_cpu(20, |i| {
        let (x, y) = pixels[i % pixels.len()];
        let (s, _) = get(&addr, "GET", &format!("/api/explain?x={x}&y={y}"), "");
        assert_eq!(s, 200);
    });
    println!(
        "pixel explanation (/api/explain): median {med:.1} ms, max {max:.1} ms, CPU {cpu:.1} ms a request (target < 100 ms)"
    );
    let (med, max, cpu) = timed_cpu(10, |i| {
        let (x, y) = pixels[i % pixels.len()];
        let (s, _) = get(&addr, "GET", &format!("/api/gather.png?x={x}&y={y}"), "");
        assert_eq!(s, 200);
    });
    println!(
        "gather marks (/api/gather.png): median {med:.1} ms, max {max:.1} ms, CPU {cpu:.1} ms"
    );
    let (med, max, cpu) = timed_cpu(10, |i| {
        let (x, y) = pixels[i % pixels.len()];
        let (s, _) = get(&addr, "GET", &format!("/api/query?x={x}&y={y}"), "");
        assert_eq!(s, 200);
    });
    println!("a pixel's search (/api/query, every step): median {med:.1} ms, max {max:.1} ms, CPU {cpu:.1} ms");
    for order in ["renderer", "book"] {
        let (med, max, cpu) = timed_cpu(10, |i| {
            let (s, _) = get(
                &addr,
                "GET",
                &format!("/api/step.png?x=100&y=470&order={order}&step={}", 50 * i),
                "",
            );
            assert_eq!(s, 200);
        });
        println!(
            "one search step, {order} order (/api/step.png): median {med:.1} ms, max {max:.1} ms, CPU {cpu:.1} ms (target < 100 ms)"
        );
    }
    let (med, max, cpu) = timed_cpu(20, |i| {
        let (s, _) = get(&addr, "GET", &format!("/api/trace?photon={}", 7 * i), "");
        assert_eq!(s, 200);
    });
    println!(
        "a photon's trace (/api/trace): median {med:.1} ms, max {max:.1} ms, CPU {cpu:.1} ms (target < 100 ms)"
    );
    let (med, max, cpu) = timed_cpu(10, |i| {
        let (s, _) = get(&addr, "GET", &format!("/api/path.png?photon={}", 7 * i), "");
        assert_eq!(s, 200);
    });
    println!(
        "its path picture (/api/path.png): median {med:.1} ms, max {max:.1} ms, CPU {cpu:.1} ms"
    );

    for name in [
        "photons.png",
        "kdtree.png",
        "radius.png",
        "count.png",
        "bound.png",
    ] {
        let t = Instant::now();
        let (s, _) = get(
            &addr,
            "GET",
            &format!("/api/overlay.png?name={name}&depth=6"),
            "",
        );
        assert_eq!(s, 200);
        let cold = ms(t.elapsed());
        let t = Instant::now();
        get(
            &addr,
            "GET",
            &format!("/api/overlay.png?name={name}&depth=6"),
            "",
        );
        println!(
            "overlay {name:<12} first {cold:6.1} ms, again (kept) {:5.1} ms (target < 200 ms)",
            ms(t.elapsed())
        );
    }
    let (med, max) = timed(3, |i| {
        let (s, _) = get(
            &addr,
            "GET",
            &format!("/api/overlay.png?name=kdtree.png&depth={}", 1 + i),
            "",
        );
        assert_eq!(s, 200);
    });
    println!("kd-tree overlay at another level count (1..3): median {med:.1} ms, max {max:.1} ms");

    // A re-render at 256x256, from the POST to the finished run.
    let t = Instant::now();
    let (s, b) = get(
        &addr,
        "POST",
        "/api/render",
        r#"{"width":"256","height":"256"}"#,
    );
    assert_eq!(s, 202, "{}", String::from_utf8_lossy(&b));
    wait_for(&addr, 2);
    let rerender = ms(t.elapsed());

    // What `photonscope render` runs, at the same size: both passes, the eye pass.
    let (sc, mut settings) = load_scene(&scene).unwrap();
    settings.render.width = 256;
    settings.render.height = 256;
    let (med_render, _) = timed(3, |_| {
        let maps = build_maps(&sc, &settings, BuildOptions::default(), &Silent);
        let ctx = Context::new(&sc, &settings, &maps);
        std::hint::black_box(render_frame(&ctx, &Silent));
    });
    println!(
        "re-render at 256x256: {rerender:.0} ms; the render pipeline at 256x256: {med_render:.0} ms (ratio {:.2})",
        rerender / med_render
    );
}
