//! Hostile input files (issue 28, parts 1, 3 and 7): every file photonscope takes is
//! read one way (src/input/: regular files only, the size checked first, Ctrl-C
//! heeded); photon maps are read strictly (src/photon/file.rs: line and column, values
//! escaped and cut, duplicates and wrong types refused, within the memory budget); and
//! `--photon-map` is refused under a method that reads no photon map.

use crate::common::{cli, temp_dir};
use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const SCENE: &str = r#"{
  "camera": {"eye": [0, 1, -4], "look_at": [0, 0.5, 0], "width": 32, "height": 24},
  "lights": [{"type": "point", "position": [0, 3, 0], "power": [10, 10, 10]}],
  "materials": {
    "white": {"type": "diffuse", "albedo": [0.7, 0.7, 0.7]},
    "glass": {"type": "glass", "ior": 1.5}
  },
  "objects": [
    {"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "white"},
    {"type": "sphere", "center": [0, 0.5, 0], "radius": 0.5, "material": "white"},
    {"type": "sphere", "center": [1, 0.3, 0], "radius": 0.3, "material": "glass"}
  ]
}"#;

/// Small maps and the seed's method, for every run here.
const FLAGS: [&str; 8] = [
    "--photons",
    "2000",
    "--caustic-photons",
    "2000",
    "--gather",
    "20",
    "--final-gather",
    "0",
];

/// What a run printed and how it ended.
struct Out {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

fn spawn(args: &[&str], dir: &Path, fault: Option<&str>) -> std::process::Child {
    let mut c = cli();
    c.args(args)
        .args(FLAGS)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    if let Some(f) = fault {
        c.env("PHOTONSCOPE_FAULT", f);
    }
    c.spawn().unwrap()
}

/// Reads a child's pipe to its end on a thread.
fn drain(r: impl Read + Send + 'static) -> std::thread::JoinHandle<String> {
    std::thread::spawn(move || {
        let mut s = Vec::new();
        let _ = BufReader::new(r).read_to_end(&mut s);
        String::from_utf8_lossy(&s).to_string()
    })
}

/// Waits for `child`, killing it after 60 s: a read that hangs fails the test rather
/// than hanging the suite.
fn finish(
    mut child: std::process::Child,
    what: &str,
    out: std::thread::JoinHandle<String>,
    err: std::thread::JoinHandle<String>,
) -> Out {
    let t = Instant::now();
    let code = loop {
        if let Some(st) = child.try_wait().unwrap() {
            break st.code();
        }
        if t.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            panic!("{what}: still running after 60 s (a read that hangs)");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    Out {
        code,
        stdout: out.join().unwrap(),
        stderr: err.join().unwrap(),
    }
}

/// Runs photonscope with `args` and [`FLAGS`] in `dir`.
fn run(args: &[&str], dir: &Path) -> Out {
    let mut child = spawn(args, dir, None);
    let out = drain(child.stdout.take().unwrap());
    let err = drain(child.stderr.take().unwrap());
    finish(child, &format!("{args:?}"), out, err)
}

/// Runs photonscope with `PHOTONSCOPE_FAULT=pause=PHASE`, sends SIGINT once it says it
/// paused there, and returns how it ended. A run that ends without pausing fails.
fn interrupted_at(phase: &str, args: &[&str], dir: &Path) -> Out {
    let mut child = spawn(args, dir, Some(&format!("pause={phase}")));
    let out = drain(child.stdout.take().unwrap());
    let mut err = BufReader::new(child.stderr.take().unwrap());
    let mut seen = String::new();
    loop {
        let mut line = String::new();
        if err.read_line(&mut line).unwrap() == 0 {
            let _ = child.wait();
            panic!("{args:?} ended without pausing at {phase}: {seen}");
        }
        seen.push_str(&line);
        if line.contains(&format!("paused at {phase}")) {
            break;
        }
    }
    Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    finish(child, &format!("{args:?}"), out, drain(err))
}

/// Asserts a one-line input error (exit code 2) holding every fragment.
fn refused(o: &Out, case: &str, want: &[&str]) {
    assert_eq!(o.code, Some(2), "{case}: {}", o.stderr);
    let e = o.stderr.trim_end_matches('\n');
    assert!(
        !e.contains('\n') && !e.chars().any(|c| c.is_control()),
        "{case}: not one line without control characters: {e:?}"
    );
    for w in want {
        assert!(e.contains(w), "{case}: no {w:?} in {e}");
    }
}

/// A PFM of `w` × `h` grey-ish pixels.
fn pfm(w: u32, h: u32) -> Vec<u8> {
    let mut b = format!("PF\n{w} {h}\n-1.0\n").into_bytes();
    for i in 0..w * h * 3 {
        b.extend_from_slice(&(0.1 + (i % 7) as f32 * 0.01).to_le_bytes());
    }
    b
}

/// `n` photons on the floor plane as CSV lines (no header).
fn photon_lines(n: usize) -> String {
    (0..n)
        .map(|i| {
            let (x, z) = (
                (i % 97) as f32 / 50.0 - 1.0,
                (i / 97 % 89) as f32 / 45.0 - 1.0,
            );
            format!("{x},0,{z},0.005,0.005,0.005,0,1,0\n")
        })
        .collect()
}

const HEADER: &str = "x,y,z,r,g,b,wx,wy,wz\n";

fn setup(tag: &str) -> PathBuf {
    let dir = temp_dir(tag);
    std::fs::write(dir.join("s.json"), SCENE).unwrap();
    dir
}

fn mkfifo(p: &Path) -> bool {
    Command::new("mkfifo")
        .arg(p)
        .status()
        .is_ok_and(|s| s.success())
}

/// Part 1: check's images, photon maps, scenes, OBJ files and `dump --reference` are
/// all read one way: a missing file, a folder, a symlink loop, a FIFO, /dev/zero (or a
/// link to it) and a PFM with a 2 GiB tail its header does not announce are each an
/// input error naming the file, at once.
#[test]
fn every_input_file_is_a_regular_file_of_the_size_it_says() {
    let dir = setup("hostile-files");
    let d = |n: &str| dir.join(n);
    let mut tail = pfm(16, 12);
    let len = tail.len() as u64;
    std::fs::write(d("tail.pfm"), &tail).unwrap();
    std::fs::OpenOptions::new()
        .write(true)
        .open(d("tail.pfm"))
        .unwrap()
        .set_len(len + (2 << 30))
        .unwrap();
    tail.clear();
    for ext in ["pfm", "csv", "obj"] {
        std::fs::create_dir_all(d(&format!("folder.{ext}"))).unwrap();
        std::os::unix::fs::symlink(format!("loop.{ext}"), d(&format!("loop.{ext}"))).unwrap();
        std::os::unix::fs::symlink("/dev/zero", d(&format!("zero.{ext}"))).unwrap();
        assert!(mkfifo(&d(&format!("fifo.{ext}"))), "mkfifo");
    }
    assert!(mkfifo(&d("fifo.json")));
    let obj_scene = SCENE.replace(
        r#""objects": ["#,
        r#""objects": [{"type": "mesh", "obj": "fifo.obj", "material": "white"},"#,
    );
    std::fs::write(d("obj.json"), obj_scene).unwrap();
    let image = |f: &'static str| vec!["check", "s.json", f, "--seeds", "6"];
    let map = |f: &'static str| vec!["check", "s.json", "--photon-map", f];
    let explain =
        |f: &'static str| vec!["explain", "s.json", "--pixel", "16,12", "--photon-map", f];
    let reference = |f: &'static str| {
        vec![
            "dump",
            "s.json",
            "--out",
            "d",
            "--method",
            "sppm",
            "--iterations",
            "2",
            "--photons-per-iteration",
            "200",
            "--reference",
            f,
        ]
    };
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (image("missing.pfm"), vec!["missing.pfm: cannot read image: No such file"]),
        (image("folder.pfm"), vec!["folder.pfm: cannot read image: it is a folder, not a regular file"]),
        (image("loop.pfm"), vec!["loop.pfm: cannot read image:", "symbolic links"]),
        (image("zero.pfm"), vec!["zero.pfm: cannot read image: it is a character device"]),
        (image("/dev/zero"), vec!["/dev/zero: cannot read image: it is a character device"]),
        (image("fifo.pfm"), vec!["fifo.pfm: cannot read image: it is a FIFO (named pipe), not a regular file"]),
        (image("tail.pfm"), vec!["tail.pfm: the header says 16x12 pixels, 2318 bytes with the header, but the PFM image is 2147485966 bytes"]),
        (map("missing.csv"), vec!["missing.csv: cannot read photon map: No such file"]),
        (map("folder.csv"), vec!["folder.csv: cannot read photon map: it is a folder"]),
        (map("loop.csv"), vec!["loop.csv: cannot read photon map:", "symbolic links"]),
        (map("zero.csv"), vec!["zero.csv: cannot read photon map: it is a character device"]),
        (map("fifo.csv"), vec!["fifo.csv: cannot read photon map: it is a FIFO"]),
        (explain("fifo.csv"), vec!["fifo.csv: cannot read photon map: it is a FIFO"]),
        (explain("zero.csv"), vec!["zero.csv: cannot read photon map: it is a character device"]),
        (explain("/dev/zero"), vec!["/dev/zero: cannot read photon map: it is a character device"]),
        (vec!["render", "fifo.json", "-o", "a.png"], vec!["fifo.json: cannot read scene file: it is a FIFO"]),
        (vec!["render", "obj.json", "-o", "a.png"], vec!["objects[0].obj: fifo.obj: cannot read OBJ file: it is a FIFO"]),
        (reference("fifo.pfm"), vec!["--reference fifo.pfm: cannot read reference image: it is a FIFO"]),
    ];
    for (args, want) in &cases {
        let o = run(args, &dir);
        refused(&o, &args.join(" "), want);
    }
    assert!(!d("d").exists() && !d("a.png").exists());
}

/// Part 1 and 3: SIGINT while an input file is read (an image, a photon map line by
/// line) or while a photon file's kd-trees are built ends the run with exit code 130
/// and prints nothing: the read looks at the flag every MiB or 1024 lines. The pauses
/// (`PHOTONSCOPE_FAULT=pause=PHASE`, src/interrupt.rs) put the signal in the phase.
#[test]
fn sigint_stops_every_read_and_the_tree_build() {
    let dir = setup("hostile-sigint");
    std::fs::write(dir.join("good.pfm"), pfm(32, 24)).unwrap();
    std::fs::write(
        dir.join("map.csv"),
        format!("{HEADER}{}", photon_lines(5000)),
    )
    .unwrap();
    let explain = [
        "explain",
        "s.json",
        "--pixel",
        "16,12",
        "--photon-map",
        "map.csv",
    ];
    for (phase, args) in [
        (
            "read:image",
            &["check", "s.json", "good.pfm", "--seeds", "6"][..],
        ),
        ("read:scene file", &explain[..]),
        ("read:photon map", &explain[..]),
        ("balance", &explain[..]),
    ] {
        let o = interrupted_at(phase, args, &dir);
        assert_eq!(o.code, Some(130), "{phase}: {}", o.stderr);
        assert!(o.stdout.is_empty(), "{phase}: printed {}", o.stdout);
    }
}

/// Part 3: a photon file is read strictly. Every error names the line and column (a
/// header after comments counted right; a byte that is not UTF-8 located); a BOM is
/// skipped; values are echoed escaped and cut with their length; duplicate columns and
/// keys, wrong types, a total power beyond 32 bits and depths that are not whole
/// numbers from 0 to 255 are refused; `# emitted: N` is read.
#[test]
fn a_photon_file_is_read_strictly_and_quoted() {
    let dir = setup("hostile-strict");
    let good = photon_lines(100);
    let mut utf8 = format!("{HEADER}{}", photon_lines(11)).into_bytes();
    utf8.extend_from_slice(b"0.1,0,\xff,1,1,1,0,1,0\n");
    let long = format!("{HEADER}{},0,0,1,1,1,0,1,0\n", "a".repeat(20_000_000));
    let jl = |extra: &str| {
        format!("{{\"p\": [0, 0, 0], \"power\": [0.1, 0.1, 0.1], \"wi\": [0, 1, 0]{extra}}}\n")
    };
    let depth = |d: &str| {
        format!("x,y,z,r,g,b,wx,wy,wz,depth\n0,0,0,1,1,1,0,1,0,1\n0,0,0,1,1,1,0,1,0,{d}\n")
    };
    let cases: Vec<(&str, Vec<u8>, i32, Vec<&str>)> = vec![
        ("utf8.csv", utf8, 2, vec!["utf8.csv:13:7: byte 0xff is not UTF-8"]),
        ("bom.csv", format!("\u{feff}{HEADER}{good}").into_bytes(), 0,
            vec!["photon map bom.csv (csv): 100 photons in place of photonscope's global map; 0 in place of its caustic map"]),
        ("late.csv", b"# one\n# two\n\nx,y,z,r,g,b,wx,wy\n".to_vec(), 2,
            vec!["late.csv:4:1: the header has no column `wz`"]),
        ("escape.csv", b"x,y,z,r,g,b,wx,wy,wz,map\n0,0,0,1,1,1,0,1,0,\x1b[2J\rred\n".to_vec(), 2,
            vec!["escape.csv:2:19: map: `\\u{1b}[2J\\rred` is not global or caustic"]),
        ("long.csv", long.into_bytes(), 2,
            vec!["long.csv:2:1: x: `aaaaaaaaaa", "…` (20000000 characters) is not a finite number"]),
        ("dup.csv", b"x,y,z,r,g,b,wx,wy,wz,y\n".to_vec(), 2,
            vec!["dup.csv:1:22: the header names column `y` twice (fields 2 and 10)"]),
        ("fields.csv", format!("{HEADER}0,0,0,1,1,1,0,1,0,7\n").into_bytes(), 2,
            vec!["fields.csv:2:19: the line has 10 fields but the header names 9 columns"]),
        ("dup.jsonl", jl(", \"p\": [1, 1, 1]").into_bytes(), 2,
            vec!["dup.jsonl:1:61: the key `p` repeats a key of the same object"]),
        ("map5.jsonl", format!("# a comment\n{}", jl(", \"map\": 5")).into_bytes(), 2,
            vec!["map5.jsonl:2:68: map: expected the string \"global\" or \"caustic\", got the number `5`"]),
        ("depth.jsonl", jl(", \"depth\": \"1\"").into_bytes(), 2,
            vec!["depth.jsonl:1:70: depth: expected a whole number from 0 to 255, got the string `1`"]),
        ("power.csv", format!("{HEADER}0,0,0,3e38,1,1,0,1,0\n0,0,0,3e38,1,1,0,1,0\n").into_bytes(), 2,
            vec!["power.csv:3:7: r: the global map's total power reaches 6.000e38 W with this photon, more than a 32-bit float holds (3.403e38)"]),
        ("minus.csv", depth("-3").into_bytes(), 2,
            vec!["minus.csv:3:19: depth: `-3` is not a whole number from 0 to 255"]),
        ("half.csv", depth("1.5").into_bytes(), 2, vec!["half.csv:3:19: depth: `1.5` is not a whole number from 0 to 255"]),
        ("big.csv", depth("1e9").into_bytes(), 2, vec!["big.csv:3:19: depth: `1e9` is not a whole number from 0 to 255"]),
        ("emitted.csv", format!("# emitted: global 123, caustic 45\n{HEADER}{good}").into_bytes(), 0,
            vec!["100 photons in place of photonscope's global map, 123 emitted; 0 in place of its caustic map, 45 emitted"]),
        ("inf.csv", format!("{HEADER}1e39,0,0,1,1,1,0,1,0\n").into_bytes(), 2,
            vec!["inf.csv:2:1: x: `1e39` is not finite in 32 bits"]),
        ("wi.csv", format!("{HEADER}0,0,0,1,1,1,0,0.5,0\n").into_bytes(), 2,
            vec!["wi.csv:2:13: wx: the incoming direction has length 0.5; it must be a unit vector"]),
    ];
    for (name, bytes, code, want) in &cases {
        std::fs::write(dir.join(name), bytes).unwrap();
        let o = run(
            &[
                "explain",
                "s.json",
                "--pixel",
                "16,12",
                "--photon-map",
                name,
            ],
            &dir,
        );
        if *code == 2 {
            refused(&o, name, want);
            assert!(
                o.stderr.len() < 400,
                "{name}: a message of {} bytes",
                o.stderr.len()
            );
        } else {
            assert_eq!(o.code, Some(*code), "{name}: {}", o.stderr);
            for w in want {
                assert!(o.stdout.contains(w), "{name}: no {w:?} in {}", o.stdout);
            }
        }
    }
    // check compares the emitted counts the file gives with its own.
    let o = run(&["check", "s.json", "--photon-map", "emitted.csv"], &dir);
    refused(&o, "check emitted.csv", &["emitted.csv: the global map was traced with 123 photons but photonscope would emit 2000; pass --photons 123"]);
}

/// Part 3: a photon file is read within the memory budget. One whose size implies more
/// photons than fit is refused at once with the estimate (the first MiB of a 314 MiB
/// file, the rest a sparse tail); one whose first lines make the estimate too low is
/// refused at the line where the photons pass the budget, never an allocation abort.
#[test]
fn a_photon_file_is_read_within_the_memory_budget() {
    let dir = setup("hostile-budget");
    let mut head = String::from(HEADER);
    while head.len() < 1 << 20 {
        head.push_str(&photon_lines(1000));
    }
    std::fs::write(dir.join("huge.csv"), &head).unwrap();
    std::fs::OpenOptions::new()
        .write(true)
        .open(dir.join("huge.csv"))
        .unwrap()
        .set_len(314 << 20)
        .unwrap();
    let o = run(
        &[
            "explain",
            "s.json",
            "--pixel",
            "16,12",
            "--photon-map",
            "huge.csv",
            "--max-memory",
            "256M",
        ],
        &dir,
    );
    refused(&o, "huge.csv", &[
        "reading the photon map huge.csv (314.0 MiB, about ",
        " bytes a photon in its first 1048",
        "more than the --max-memory limit of 256.0 MiB; give a photon map of fewer photons, or raise --max-memory",
    ]);
    // Long first lines (padded with spaces), then 300,000 short ones.
    let padded: String = photon_lines(1100)
        .lines()
        .map(|l| format!("{l}{}\n", " ".repeat(1000)))
        .collect();
    let text = format!("{HEADER}{padded}{}", photon_lines(300_000));
    std::fs::write(dir.join("under.csv"), text).unwrap();
    let o = run(
        &[
            "explain",
            "s.json",
            "--pixel",
            "16,12",
            "--photon-map",
            "under.csv",
            "--max-memory",
            "64M",
        ],
        &dir,
    );
    refused(
        &o,
        "under.csv",
        &[
            "under.csv:",
            ":1: the file holds more than",
            "photons, more than fit the memory budget",
        ],
    );
}

/// Part 7: `--photon-map` under a method that reads no photon map is refused with the
/// registry's reason; explain names the file it read, its photons and the maps they
/// replace in its header.
#[test]
fn photon_map_needs_a_method_that_reads_one_and_explain_names_it() {
    let dir = setup("hostile-method");
    let mut text = String::from("x,y,z,r,g,b,wx,wy,wz,map\n");
    for l in photon_lines(60).lines() {
        text.push_str(&format!("{l},global\n"));
    }
    for l in photon_lines(40).lines() {
        text.push_str(&format!("{l},caustic\n"));
    }
    std::fs::write(dir.join("both.csv"), text).unwrap();
    let explain = |m: &'static str| {
        vec![
            "explain",
            "s.json",
            "--pixel",
            "16,12",
            "--photon-map",
            "both.csv",
            "--method",
            m,
        ]
    };
    let reads_none = "reads no photon map, so --photon-map";
    for (args, code, want) in [
        (explain("pathtrace"), 2, vec!["--method pathtrace reads no photon map, so --photon-map has nothing to replace; use a method that reads one (jensen, seed, seed-as-written)"]),
        (explain("sppm"), 2, vec!["--method sppm", reads_none]),
        (vec!["check", "s.json", "--photon-map", "both.csv", "--method", "pathtrace"], 2, vec!["--method pathtrace", reads_none, "has no map of photonscope's to be compared with"]),
        (explain("jensen"), 0, vec!["\nphoton map both.csv (csv, with map names): 60 photons in place of photonscope's global map; 40 in place of its caustic map\n"]),
        (explain("seed"), 0, vec!["\nphoton map both.csv (csv, with map names): 60 photons in place of photonscope's global map; its 40 caustic photons unused (--method seed reads no caustic map)\n"]),
    ] {
        let o = run(&args, &dir);
        if code == 2 {
            refused(&o, &args.join(" "), &want);
        } else {
            assert_eq!(o.code, Some(0), "{args:?}: {}", o.stderr);
            for w in want {
                assert!(o.stdout.contains(w), "{args:?}: no {w:?} in {}", o.stdout);
            }
        }
    }
}
