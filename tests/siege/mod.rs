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

mod budget;
mod interrupt;
mod messages;
mod network;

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
