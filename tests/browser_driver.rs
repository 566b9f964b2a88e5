//! The browser tests' driver: Debian's headless Chromium through chromedriver, spoken
//! to with the W3C WebDriver protocol (plain JSON over HTTP, with the tests' own small
//! client, so no WebDriver crate and its async stack is needed), and the page of a
//! server on the Cornell box opened in it. Shared by tests/browser*.rs.

use crate::http::{raw, Server};
use serde_json::{json, Value};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// The key under which WebDriver returns an element reference.
const ELEMENT: &str = "element-6066-11e4-a52e-4f735466cecf";

pub(crate) struct Driver {
    child: Child,
    addr: String,
    session: String,
}

impl Drop for Driver {
    fn drop(&mut self) {
        // Ending the session closes Chromium; a failure here must not panic in a drop.
        let (addr, path) = (self.addr.clone(), format!("/session/{}", self.session));
        let _ =
            std::panic::catch_unwind(move || raw(&addr, "DELETE", &path, Some(&addr), &[], b""));
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

pub(crate) fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

impl Driver {
    pub(crate) fn start() -> Driver {
        let port = free_port();
        let child = Command::new("chromedriver")
            .arg(format!("--port={port}"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("chromedriver is not installed (apt-get install chromium chromium-driver)");
        let addr = format!("127.0.0.1:{port}");
        let t = Instant::now();
        while std::net::TcpStream::connect(&addr).is_err() {
            assert!(
                t.elapsed() < Duration::from_secs(20),
                "chromedriver did not start"
            );
            std::thread::sleep(Duration::from_millis(100));
        }
        let mut d = Driver {
            child,
            addr,
            session: String::new(),
        };
        let caps = json!({"capabilities": {"alwaysMatch": {
            "browserName": "chrome",
            "goog:chromeOptions": {
                "binary": std::env::var("CHROMIUM").unwrap_or_else(|_| "/usr/bin/chromium".into()),
                "args": ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                         "--window-size=1500,1000", "--hide-scrollbars", "--force-device-scale-factor=1"]
            }
        }}});
        let v = d.call("POST", "/session", Some(caps));
        d.session = v["sessionId"]
            .as_str()
            .unwrap_or_else(|| panic!("no session: {v}"))
            .to_string();
        d
    }

    /// One WebDriver command; returns its `value`.
    pub(crate) fn call(&self, method: &str, path: &str, body: Option<Value>) -> Value {
        let body = body.map(|b| b.to_string()).unwrap_or_default();
        let path = if path == "/session" {
            path.to_string()
        } else {
            format!("/session/{}{path}", self.session)
        };
        let a = raw(
            &self.addr,
            method,
            &path,
            Some(&self.addr),
            &[("Content-Type", "application/json")],
            body.as_bytes(),
        );
        let v = a.json();
        assert_eq!(a.status, 200, "{method} {path}: {v}");
        v["value"].clone()
    }

    pub(crate) fn script(&self, js: &str) -> Value {
        self.call(
            "POST",
            "/execute/sync",
            Some(json!({"script": js, "args": []})),
        )
    }

    /// Waits until `js` returns something truthy, and returns it.
    pub(crate) fn wait(&self, what: &str, js: &str) -> Value {
        let t = Instant::now();
        loop {
            let v = self.script(js);
            if !(v.is_null() || v == json!(false) || v == json!("")) {
                return v;
            }
            assert!(
                t.elapsed() < Duration::from_secs(120),
                "timed out waiting for {what}"
            );
            std::thread::sleep(Duration::from_millis(150));
        }
    }

    pub(crate) fn element(&self, css: &str) -> String {
        let v = self.call(
            "POST",
            "/element",
            Some(json!({"using": "css selector", "value": css})),
        );
        v[ELEMENT]
            .as_str()
            .unwrap_or_else(|| panic!("{css}: {v}"))
            .to_string()
    }

    pub(crate) fn click(&self, css: &str) {
        let e = self.element(css);
        self.call("POST", &format!("/element/{e}/click"), Some(json!({})));
    }

    pub(crate) fn type_into(&self, css: &str, text: &str) {
        let e = self.element(css);
        self.call("POST", &format!("/element/{e}/clear"), Some(json!({})));
        self.call(
            "POST",
            &format!("/element/{e}/value"),
            Some(json!({"text": text})),
        );
    }

    /// A real mouse click at viewport point (x, y).
    pub(crate) fn click_at(&self, x: i64, y: i64) {
        self.call(
            "POST",
            "/actions",
            Some(json!({"actions": [{
            "type": "pointer", "id": "mouse", "parameters": {"pointerType": "mouse"},
            "actions": [
                {"type": "pointerMove", "duration": 0, "origin": "viewport", "x": x, "y": y},
                {"type": "pointerDown", "button": 0},
                {"type": "pointerUp", "button": 0}
            ]}]})),
        );
    }

    pub(crate) fn screenshot(&self, name: &str) {
        let b64 = self.call("GET", "/screenshot", None);
        let png = base64_decode(b64.as_str().unwrap());
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("docs")
            .join(name);
        std::fs::write(&path, png).unwrap();
    }
}

pub(crate) fn base64_decode(s: &str) -> Vec<u8> {
    let val = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        _ => 63,
    };
    let bytes: Vec<u8> = s
        .bytes()
        .filter(|c| !c.is_ascii_whitespace() && *c != b'=')
        .collect();
    let mut out = Vec::with_capacity(bytes.len() * 3 / 4);
    for chunk in bytes.chunks(4) {
        let mut n = 0u32;
        for (i, c) in chunk.iter().enumerate() {
            n |= (val(*c) as u32) << (18 - 6 * i);
        }
        let b = n.to_be_bytes();
        out.extend_from_slice(&b[1..chunk.len()]);
    }
    out
}

/// The panel's radiance, once it shows run `run`.
pub(crate) fn panel_radiance(d: &Driver, run: u64) -> Vec<f64> {
    let text = d.wait(
        "the pixel panel",
        &format!(
            "const h = document.querySelector('#pixel-panel h2'); const r = document.getElementById('pixel-radiance');
             return h && h.textContent.includes('run {run}') && r ? r.dataset.radiance : null;"
        ),
    );
    serde_json::from_str::<Vec<f64>>(text.as_str().unwrap()).unwrap()
}

/// One test's page at a time: each starts a server and a Chromium, and two at once on a
/// small machine would time each other out.
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// A server on the Cornell box with `flags` (besides the scene), its first run shown
/// in a browser, and the lock that keeps the other tests waiting.
pub(crate) struct Page {
    pub(crate) d: Driver,
    pub(crate) server: Server,
    _turn: std::sync::MutexGuard<'static, ()>,
}

/// Without final gathering the eye pass searches the global map at pixel (100, 470),
/// so the panel has a photon table and a gather disc.
pub(crate) const FG0: [&str; 2] = ["--final-gather", "0"];

pub(crate) fn open(flags: &[&str]) -> Page {
    let p = open_early(flags, true);
    p.wait_for_first_run(flags);
    p
}

/// The page of a server started with `flags`, opened at once: before the first run is
/// done unless `after_run` (the server's first run is waited for before Chromium
/// starts, so that the two do not share the machine's cores).
pub(crate) fn open_early(flags: &[&str], after_run: bool) -> Page {
    let turn = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let mut args = vec!["scenes/cornell.json"];
    args.extend_from_slice(flags);
    let server = Server::start(&args);
    if after_run {
        server.wait_for_run(1);
    }
    let d = Driver::start();
    d.call(
        "POST",
        "/url",
        Some(json!({"url": format!("http://{}/", server.addr)})),
    );
    Page {
        d,
        server,
        _turn: turn,
    }
}

impl Page {
    /// Waits until the first run is on the page and its layout has settled.
    pub(crate) fn wait_for_first_run(&self, flags: &[&str]) {
        let d = &self.d;
        // The picture is as wide as the render: 512 unless the flags say otherwise.
        let width = flags
            .iter()
            .position(|f| *f == "--width")
            .and_then(|i| flags.get(i + 1))
            .map_or("512", |w| w);
        d.wait("the first run on the page", &format!("return document.getElementById('runinfo').textContent.includes('run 1') && document.getElementById('picture').width === {width}"));
        // The page fits its zoom to the window after the first run is in, and its legends
        // arrive after that: wait until the picture's place and size have settled (two reads
        // 150 ms apart agree), or a click computed from one layout lands in another.
        d.wait(
            "the picture's layout to settle",
            "const r = document.getElementById('picture').getBoundingClientRect(); \
             const k = [r.left, r.top, r.width, r.height].join(); \
             const same = window.__settled === k; window.__settled = k; return same;",
        );
    }
}

/// The viewport point at the centre of image pixel (x, y).
pub(crate) fn point_of(d: &Driver, x: f64, y: f64) -> (i64, i64) {
    let rect = d.script("const p = document.getElementById('picture'); const r = p.getBoundingClientRect(); return [r.left, r.top, r.width / p.width];");
    let (left, top, zoom) = (
        rect[0].as_f64().unwrap(),
        rect[1].as_f64().unwrap(),
        rect[2].as_f64().unwrap(),
    );
    // The nearest whole viewport point to the pixel's centre: within half a point of it,
    // so inside the pixel at any zoom of 1 or more (flooring could leave a pixel shown
    // 1.44 points wide: 280 + 100.5 × 1.4414 = 424.86 → 424, left of its 424.14).
    (
        (left + (x + 0.5) * zoom).round() as i64,
        (top + (y + 0.5) * zoom).round() as i64,
    )
}

/// Clicks pixel (100, 470) and waits for run `run`'s panel; returns its radiance.
pub(crate) fn click_pixel(d: &Driver, run: u64) -> Vec<f64> {
    let (cx, cy) = point_of(d, 100.0, 470.0);
    d.click_at(cx, cy);
    panel_radiance(d, run)
}
