//! `photonscope export` cannot be steered (issue 28, part 4): hostile material names,
//! scene paths and output paths are written so that pbrt-v4 and an XML parser read back
//! exactly the scene, or refused with exit 2; the files appear all together or not at
//! all (refusals, a failing rename, SIGINT and SIGTERM leave every name as it was); a
//! scene with a byte-order mark exports; `--width`, `--height`, `--max-depth` apply.
//!
//! pbrt-v4 files are read with [`pbrt_v4_tokens`], the rules of pbrt-v4's own tokenizer
//! (src/pbrt/parser.cpp: a string ends at the first `"` not escaped by `\`, a newline
//! inside one is an error, `\b \f \n \r \t \\ \' \"` are decoded, any other escape is an
//! error; a comment runs from `#` to the next newline or carriage return), and with the
//! pbrt4 crate where it can: pbrt4 0.2 decodes no escape (a `\"` ends its string) and
//! walks the text byte by byte (it panics on a non-ASCII character), so it reads only
//! the files without escapes. Mitsuba's XML is read with roxmltree.

use crate::common::{cli, temp_dir};
use crate::faults::{assert_no_temporaries, paused, signal, snapshot};
use std::ffi::{OsStr, OsString};
use std::path::{Path, PathBuf};

/// Runs photonscope with `args`; the exit code, stdout and stderr.
fn run<S: AsRef<OsStr>>(args: &[S], fault: &str) -> (i32, String, String) {
    let o = cli()
        .args(args)
        .env("PHOTONSCOPE_FAULT", fault)
        .output()
        .unwrap();
    let (out, err) = (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    );
    assert!(!err.contains("panicked"), "{err}");
    // Whatever the names, what photonscope prints holds no control character.
    for text in [&out, &err] {
        assert!(
            !text.chars().any(|c| c.is_control() && c != '\n'),
            "a raw control character in {text:?}"
        );
    }
    (o.status.code().unwrap_or(-1), out, err)
}

fn export_args(scene: &Path, to: &str, out: &Path, extra: &[&str]) -> Vec<OsString> {
    let mut a: Vec<OsString> = vec!["export".into(), scene.into(), "--to".into(), to.into()];
    a.extend(["-o".into(), out.into()]);
    a.extend(extra.iter().map(OsString::from));
    a
}

/// A scene whose sphere and mesh are of material `name` and whose quad is of `plain`,
/// lit by an area light: four shapes in either format. Written as `file` in `dir`, with
/// the one-triangle mesh `tri.obj` beside it.
fn hostile_scene(dir: &Path, file: &str, name: &str) -> PathBuf {
    std::fs::write(dir.join("tri.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let scene = serde_json::json!({
        "camera": {"eye": [0, 1, -4], "look_at": [0, 0.5, 0], "width": 32, "height": 24},
        "lights": [{"type": "area", "corner": [-0.5, 3, -0.5], "edge_u": [1, 0, 0],
                    "edge_v": [0, 0, 1], "radiance": [5, 5, 5]}],
        "materials": {
            name: {"type": "diffuse", "albedo": [0.5, 0.25, 0.125]},
            "plain": {"type": "diffuse", "albedo": [0.7, 0.7, 0.7]}
        },
        "objects": [
            {"type": "sphere", "center": [0, 0.5, 0], "radius": 0.5, "material": name},
            {"type": "quad", "vertices": [[-2, 0, -2], [2, 0, -2], [2, 0, 2], [-2, 0, 2]],
             "material": "plain"},
            {"type": "mesh", "obj": "tri.obj", "material": name}
        ]
    });
    let path = dir.join(file);
    std::fs::write(&path, serde_json::to_string_pretty(&scene).unwrap()).unwrap();
    path
}

/// A token of pbrt-v4's scene format.
#[derive(Clone, Debug, PartialEq)]
enum Tok {
    /// A quoted string, decoded.
    Str(String),
    /// A directive or a number.
    Word(String),
    Open,
    Close,
}

/// `text` split into tokens by pbrt-v4's rules (see the module's comment), or the error
/// pbrt-v4 would stop with.
fn pbrt_v4_tokens(text: &str) -> Result<Vec<Tok>, String> {
    let mut out = Vec::new();
    let mut it = text.chars().peekable();
    while let Some(c) = it.next() {
        match c {
            ' ' | '\n' | '\t' | '\r' => {}
            '[' => out.push(Tok::Open),
            ']' => out.push(Tok::Close),
            '#' => while it.next_if(|&c| c != '\n' && c != '\r').is_some() {},
            '"' => {
                let mut s = String::new();
                loop {
                    match it.next() {
                        None => return Err("premature EOF".into()),
                        Some('\n') => return Err("unterminated string".into()),
                        Some('"') => break,
                        Some('\\') => s.push(match it.next() {
                            Some('b') => '\u{8}',
                            Some('f') => '\u{c}',
                            Some('n') => '\n',
                            Some('r') => '\r',
                            Some('t') => '\t',
                            Some(e @ ('\\' | '\'' | '"')) => e,
                            other => return Err(format!("unexpected escape {other:?}")),
                        }),
                        Some(c) => s.push(c),
                    }
                }
                out.push(Tok::Str(s));
            }
            c => {
                let mut w = c.to_string();
                while let Some(c) = it.next_if(|&c| !" \n\t\r\"[]".contains(c)) {
                    w.push(c);
                }
                out.push(Tok::Word(w));
            }
        }
    }
    Ok(out)
}

/// What a pbrt-v4 file holds, read by pbrt-v4's rules.
#[derive(Debug, Default)]
struct Pbrt {
    /// Every directive, in order.
    directives: Vec<String>,
    /// The names of MakeNamedMaterial and of NamedMaterial, in order.
    made: Vec<String>,
    used: Vec<String>,
    /// Every "string filename" value (the film's, the PLY meshes').
    filenames: Vec<String>,
}

fn read_pbrt(text: &str) -> Pbrt {
    let toks = pbrt_v4_tokens(text).unwrap_or_else(|e| panic!("pbrt-v4 stops: {e}\n{text}"));
    let mut p = Pbrt::default();
    for (i, t) in toks.iter().enumerate() {
        let next_str = || match toks.get(i + 1) {
            Some(Tok::Str(s)) => s.clone(),
            other => panic!("a string expected after {t:?}, got {other:?}"),
        };
        match t {
            Tok::Word(w) if w.starts_with(|c: char| c.is_ascii_uppercase()) => {
                p.directives.push(w.clone());
                match w.as_str() {
                    "MakeNamedMaterial" => p.made.push(next_str()),
                    "NamedMaterial" => p.used.push(next_str()),
                    _ => {}
                }
            }
            Tok::Str(s) if s == "string filename" => {
                assert_eq!(toks.get(i + 1), Some(&Tok::Open));
                if let Some(Tok::Str(f)) = toks.get(i + 2) {
                    p.filenames.push(f.clone());
                }
            }
            _ => {}
        }
    }
    p
}

fn count(v: &[String], what: &str) -> usize {
    v.iter().filter(|d| *d == what).count()
}

/// The shapes the pbrt4 crate reads in `text` (a file it can read: ASCII, no escapes).
fn pbrt4_shapes(text: &str) -> usize {
    let mut parser = pbrt4::Parser::new(text);
    let mut shapes = 0;
    loop {
        match parser.parse_next() {
            Ok(pbrt4::Element::Shape { .. }) => shapes += 1,
            Ok(_) => {}
            Err(pbrt4::Error::EndOfFile) => return shapes,
            Err(e) => panic!("pbrt4 cannot parse the export: {e:?}\n{text}"),
        }
    }
}

/// What a Mitsuba scene holds: its top-level shapes, its bsdf ids (in order), the ids
/// its shapes refer to and the mesh files they name.
struct Mitsuba {
    shapes: usize,
    bsdfs: Vec<String>,
    refs: Vec<String>,
    files: Vec<String>,
    comments: Vec<String>,
}

fn read_mitsuba(text: &str) -> Mitsuba {
    let doc = roxmltree::Document::parse(text)
        .unwrap_or_else(|e| panic!("the XML is not well-formed: {e}\n{text}"));
    let root = doc.root_element();
    let attr = |n: roxmltree::Node, a: &str| n.attribute(a).unwrap().to_string();
    let shapes: Vec<_> = root
        .children()
        .filter(|n| n.has_tag_name("shape"))
        .collect();
    Mitsuba {
        shapes: shapes.len(),
        bsdfs: root
            .children()
            .filter(|n| n.has_tag_name("bsdf"))
            .map(|n| attr(n, "id"))
            .collect(),
        refs: root
            .descendants()
            .filter(|n| n.has_tag_name("ref"))
            .map(|n| attr(n, "id"))
            .collect(),
        files: shapes
            .iter()
            .flat_map(|s| s.children())
            .filter(|n| n.has_tag_name("string") && n.attribute("name") == Some("filename"))
            .map(|n| attr(n, "value"))
            .collect(),
        comments: doc
            .descendants()
            .filter(|n| n.is_comment())
            .map(|n| n.text().unwrap_or("").to_string())
            .collect(),
    }
}

/// Each hostile material name, and whether Mitsuba gets a generated id for it.
const NAMES: &[(&str, bool)] = &[
    (
        r#"a" Shape "sphere" "float radius" [9] MakeNamedMaterial "b"#,
        false,
    ),
    (r"re\d", false),
    ("two\nlines", false),
    ("tab\tand\rcr", false),
    ("ff\u{c}bs\u{8}", true),
    ("\u{1}", true),
    ("esc\u{1b}[31mred", true),
    ("<x & 'y'> -- \"z\" ]]>", false),
    ("_reserved", true),
    ("$spp", true),
    ("naïve # not a comment", false),
];

/// Every hostile name reads back exactly in pbrt-v4 and in Mitsuba's XML (or, where
/// XML or Mitsuba cannot take it as an id, under a generated id that a warning names),
/// and each file holds exactly the scene's shapes and materials.
#[test]
fn hostile_material_names_read_back_exactly() {
    let dir = temp_dir("hostile-names");
    for (k, &(name, generated)) in NAMES.iter().enumerate() {
        let scene = hostile_scene(&dir, &format!("s{k}.json"), name);
        let out = dir.join(format!("s{k}.pbrt"));
        let (code, stdout, err) = run(&export_args(&scene, "pbrt-v4", &out, &[]), "");
        assert_eq!(code, 0, "{name:?}: {stdout}{err}");
        let p = read_pbrt(&std::fs::read_to_string(&out).unwrap());
        assert_eq!(count(&p.directives, "Shape"), 4, "{name:?}: {p:?}");
        assert_eq!(count(&p.directives, "MakeNamedMaterial"), 2, "{name:?}");
        let mut made = p.made.clone();
        made.sort();
        let mut want = vec![name.to_string(), "plain".to_string()];
        want.sort();
        assert_eq!(made, want, "{name:?}");
        assert_eq!(p.used, [name, "plain", name], "{name:?}");

        let out = dir.join(format!("s{k}.xml"));
        let (code, stdout, err) = run(&export_args(&scene, "mitsuba3", &out, &[]), "");
        assert_eq!(code, 0, "{name:?}: {stdout}{err}");
        let m = read_mitsuba(&std::fs::read_to_string(&out).unwrap());
        assert_eq!(m.shapes, 4, "{name:?}");
        assert_eq!(m.bsdfs.len(), 2, "{name:?}");
        let id = m.bsdfs.iter().find(|b| *b != "plain").unwrap();
        if generated {
            assert!(id.starts_with("material-"), "{name:?}: {id}");
            let warning = format!("with the id \"{id}\"");
            assert!(stdout.contains(&warning), "{name:?}: {stdout}");
        } else {
            assert_eq!(id, name);
            assert!(!stdout.contains("warning"), "{stdout}");
        }
        assert_eq!(m.refs, [id.as_str(), "plain", id.as_str()]);
        // --strict refuses a generated id, as every inexact translation.
        let (code, _, err) = run(&export_args(&scene, "mitsuba3", &out, &["--strict"]), "");
        assert_eq!(code, if generated { 2 } else { 0 }, "{name:?}: {err}");
    }
    // The warning quotes the name with its control characters escaped.
    let k = NAMES.iter().position(|n| n.0.starts_with("esc")).unwrap();
    let (_, stdout, _) = run(
        &export_args(
            &dir.join(format!("s{k}.json")),
            "mitsuba3",
            &dir.join("w.xml"),
            &[],
        ),
        "",
    );
    assert!(
        stdout.contains(r#"warning: material "esc\u001b[31mred": its name holds U+001B, which XML 1.0 cannot hold; written with the id "material-0""#),
        "{stdout}"
    );
    assert_no_temporaries(&dir);
}

/// A scene path holding a newline, `--`, quotes or a backslash stays inside the header
/// comment: pbrt-v4 reads exactly the scene's directives after it (the pbrt4 crate
/// too), and the XML is well-formed with no `--` in its comment.
#[test]
fn hostile_scene_paths_stay_in_the_comment() {
    let dir = temp_dir("hostile-paths");
    let files = [
        "new\nline WorldBegin Shape \"sphere\" \"float radius\" [9].json",
        "cr\rShape \"sphere\".json",
        "dash--dash-.json",
        "-->x<!--.json",
        "q\"uo'te<&>.json",
        "back\\slash\\\".json",
    ];
    for (k, file) in files.iter().enumerate() {
        let scene = hostile_scene(&dir, file, "other");
        let out = dir.join(format!("p{k}.pbrt"));
        let (code, stdout, err) = run(&export_args(&scene, "pbrt-v4", &out, &[]), "");
        assert_eq!(code, 0, "{file:?}: {stdout}{err}");
        let text = std::fs::read_to_string(&out).unwrap();
        let mut lines = text.lines();
        assert!(lines.next().unwrap().starts_with("# "), "{text}");
        assert_eq!(lines.next(), Some("Scale -1 1 1"), "{file:?}: {text}");
        let p = read_pbrt(&text);
        assert_eq!(count(&p.directives, "Shape"), 4, "{file:?}");
        assert_eq!(count(&p.directives, "WorldBegin"), 1, "{file:?}");
        assert_eq!(pbrt4_shapes(&text), 4, "{file:?}");

        let out = dir.join(format!("p{k}.xml"));
        let (code, stdout, err) = run(&export_args(&scene, "mitsuba3", &out, &[]), "");
        assert_eq!(code, 0, "{file:?}: {stdout}{err}");
        let m = read_mitsuba(&std::fs::read_to_string(&out).unwrap());
        assert_eq!((m.shapes, m.comments.len()), (4, 1), "{file:?}");
        assert!(!m.comments[0].contains("--"), "{:?}", m.comments[0]);
    }
}

/// Output names with quotes, `&`, `<`, a backslash or a newline: the film and every mesh
/// file the scene names is the file written beside it.
#[test]
fn hostile_output_names_name_the_files_written() {
    let dir = temp_dir("hostile-out");
    let scene = hostile_scene(&dir, "scene.json", "other");
    for (k, stem) in [
        "my \"best\" & <x>",
        "it's\\here",
        "new\nline",
        "\u{1b}[1mbold",
    ]
    .into_iter()
    .enumerate()
    {
        let sub = dir.join(format!("d{k}"));
        std::fs::create_dir(&sub).unwrap();
        let out = sub.join(format!("{stem}.pbrt"));
        let (code, stdout, err) = run(&export_args(&scene, "pbrt-v4", &out, &[]), "");
        assert_eq!(code, 0, "{stem:?}: {stdout}{err}");
        let p = read_pbrt(&std::fs::read_to_string(&out).unwrap());
        assert_eq!(p.filenames[0], format!("{stem}.exr"));
        assert_eq!(p.filenames.len(), 2, "{p:?}");
        assert!(sub.join(&p.filenames[1]).is_file(), "{p:?}");

        let out = sub.join(format!("{stem}.xml"));
        let (code, stdout, err) = run(&export_args(&scene, "mitsuba3", &out, &[]), "");
        if stem.starts_with('\u{1b}') {
            // XML 1.0 cannot hold ESC: the mesh files named after it are refused.
            assert_eq!(code, 2, "{stdout}{err}");
            assert!(err.contains("U+001B, which XML 1.0 cannot hold"), "{err}");
            assert!(!out.exists());
            continue;
        }
        assert_eq!(code, 0, "{stem:?}: {stdout}{err}");
        let m = read_mitsuba(&std::fs::read_to_string(&out).unwrap());
        assert_eq!(m.files.len(), 2);
        for f in &m.files {
            assert!(f.starts_with(stem) && sub.join(f).is_file(), "{f:?}");
        }
        assert_no_temporaries(&sub);
    }
}

/// A row of refusals: the scene, `--to`, `-o`, more flags, the exit code and a fragment
/// of the message.
type Refusal<'a> = (&'a Path, &'a str, PathBuf, &'a [&'a str], i32, &'a str);

/// Refused before anything is written, each with its exit code and a one-line reason:
/// the scene itself as output, a mesh file over a mesh the scene reads, a folder, a
/// missing folder, a name the format cannot spell. The folder is left exactly as it was.
#[test]
fn refused_outputs_leave_everything_as_it_was() {
    let dir = temp_dir("hostile-refused");
    let scene = hostile_scene(&dir, "scene.json", "other");
    // A scene whose mesh (object 2) is read from the very name a Mitsuba export of
    // `x.xml` would give its side file.
    std::fs::copy(dir.join("tri.obj"), dir.join("x-object-2.obj")).unwrap();
    let text = std::fs::read_to_string(&scene).unwrap();
    let reads_x = dir.join("reads-x.json");
    std::fs::write(&reads_x, text.replace("tri.obj", "x-object-2.obj")).unwrap();
    std::fs::create_dir(dir.join("folder")).unwrap();
    let link = dir.join("link.pbrt");
    std::os::unix::fs::symlink(&scene, &link).unwrap();
    use std::os::unix::ffi::OsStringExt;
    let not_utf8 = dir.join(OsString::from_vec(b"bad\xff.pbrt".to_vec()));
    let rows: &[Refusal] = &[
        (
            &scene,
            "pbrt-v4",
            scene.clone(),
            &[],
            2,
            "over the scene file",
        ),
        (
            &scene,
            "mitsuba3",
            link.clone(),
            &[],
            2,
            "over the scene file",
        ),
        (
            &reads_x,
            "mitsuba3",
            dir.join("x.xml"),
            &[],
            2,
            "over the mesh",
        ),
        (
            &scene,
            "mitsuba3",
            dir.join("folder"),
            &[],
            1,
            "is a folder, not a file",
        ),
        (
            &scene,
            "pbrt-v4",
            dir.join("x.pbrt/"),
            &[],
            1,
            "names a folder",
        ),
        (
            &scene,
            "pbrt-v4",
            dir.join("no/x.pbrt"),
            &[],
            1,
            "does not exist",
        ),
        (&scene, "mitsuba3", dir.join("a\u{1}.xml"), &[], 2, "U+0001"),
        (&scene, "pbrt-v4", not_utf8, &[], 2, "not valid UTF-8"),
        (
            &scene,
            "pbrt-v4",
            dir.join("w.pbrt"),
            &["--width", "0"],
            2,
            "--width",
        ),
    ];
    let before = snapshot(&dir);
    for (scene, to, out, extra, want, fragment) in rows {
        let (code, stdout, err) = run(&export_args(scene, to, out, extra), "");
        assert_eq!(code, *want, "{out:?}: {stdout}{err}");
        assert!(err.contains(fragment), "{out:?}: {err}");
        // (clap's own messages about a flag end with a line of advice.)
        if !fragment.starts_with("--") {
            assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        }
        if fragment.starts_with("over") || fragment.contains("folder") {
            assert!(err.contains("nothing was written"), "{err}");
        }
        assert_eq!(snapshot(&dir), before, "{out:?}");
        assert!(std::fs::read_link(&link).is_ok());
        assert_no_temporaries(&dir);
    }
    // A FIFO where a mesh file would go is refused, not replaced (nor opened).
    let fifos = dir.join("fifos");
    std::fs::create_dir(&fifos).unwrap();
    let fifo = fifos.join("f-object-1.obj");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    assert!(made.is_ok_and(|s| s.success()));
    let (code, _, err) = run(
        &export_args(&scene, "mitsuba3", &fifos.join("f.xml"), &[]),
        "",
    );
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("not a regular file") && err.contains("nothing was written"));
    let left: Vec<_> = std::fs::read_dir(&fifos).unwrap().flatten().collect();
    assert_eq!(left.len(), 1);
    use std::os::unix::fs::FileTypeExt;
    assert!(left[0].file_type().unwrap().is_fifo());
}

/// A previous export, its files overwritten with markers so that any file replaced is
/// seen; returns the folder's snapshot.
fn previous_export(scene: &Path, out: &Path) -> std::collections::BTreeMap<PathBuf, Vec<u8>> {
    let (code, stdout, err) = run(&export_args(scene, "mitsuba3", out, &[]), "");
    assert_eq!(code, 0, "{stdout}{err}");
    let dir = out.parent().unwrap();
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if name.starts_with("prev") {
            std::fs::write(e.path(), format!("previous {name}")).unwrap();
        }
    }
    snapshot(dir)
}

/// A rename that fails at any point of the commit (setting a previous file aside,
/// moving a new one into place, halfway through) puts every previous file back.
#[test]
fn a_failing_rename_restores_every_previous_file() {
    let dir = temp_dir("hostile-rename");
    let scene = crate::common::repo().join("scenes/cornell.json");
    let out = dir.join("prev.xml");
    let before = previous_export(&scene, &out);
    // 16 files, each renamed twice (set aside, then replaced): renames 1 to 32.
    for k in [1, 2, 3, 17, 31, 32] {
        let fault = format!("rename-fail={k}");
        let (code, _, err) = run(&export_args(&scene, "mitsuba3", &out, &[]), &fault);
        assert_eq!(code, 1, "{fault}: {err}");
        assert!(err.contains("rename failed"), "{err}");
        assert_eq!(snapshot(&dir), before, "{fault}");
        assert_no_temporaries(&dir);
    }
    // Into an empty folder, a failure halfway leaves it empty.
    let empty = dir.join("empty");
    std::fs::create_dir(&empty).unwrap();
    let (code, _, err) = run(
        &export_args(&scene, "mitsuba3", &empty.join("c.xml"), &[]),
        "rename-fail=9",
    );
    assert_eq!(code, 1, "{err}");
    assert_eq!(std::fs::read_dir(&empty).unwrap().count(), 0);
}

/// SIGINT or SIGTERM while a mesh file is written, before the renames and between two
/// of them: exit 130, and every file is as it was.
#[test]
fn sigint_while_exporting_leaves_every_file_as_it_was() {
    let dir = temp_dir("hostile-signal");
    // mesh.json's torus knot is an OBJ file of several MiB: its writing passes the
    // checks made after each MiB.
    let scene = crate::common::repo().join("scenes/mesh.json");
    let out = dir.join("prev.xml");
    let before = previous_export(&scene, &out);
    let args = export_args(&scene, "mitsuba3", &out, &[]);
    let args: Vec<&str> = args.iter().map(|a| a.to_str().unwrap()).collect();
    for (phase, sig) in [
        ("write", "-INT"),
        ("rename", "-INT"),
        ("swap", "-INT"),
        ("swap", "-TERM"),
    ] {
        let (code, err) = paused(&args, &format!("pause={phase}"), |pid| signal(pid, sig));
        assert_eq!(code, 130, "{phase} {sig}: {err}");
        assert!(err.contains("no output was written or changed"), "{err}");
        assert_eq!(snapshot(&dir), before, "{phase} {sig}");
        assert_no_temporaries(&dir);
    }
}

/// A scene file that starts with a UTF-8 byte-order mark exports as render reads it:
/// the same files as without the mark.
#[test]
fn a_byte_order_mark_is_skipped() {
    let dir = temp_dir("hostile-bom");
    let text = std::fs::read(crate::common::repo().join("scenes/cornell.json")).unwrap();
    for (sub, bytes) in [
        ("plain", text.clone()),
        ("bom", [b"\xEF\xBB\xBF".to_vec(), text].concat()),
    ] {
        std::fs::create_dir(dir.join(sub)).unwrap();
        std::fs::write(dir.join(sub).join("s.json"), bytes).unwrap();
    }
    for ext in ["pbrt", "xml"] {
        let to = if ext == "pbrt" { "pbrt-v4" } else { "mitsuba3" };
        let mut texts = Vec::new();
        for sub in ["plain", "bom"] {
            let d = dir.join(sub);
            let out = d.join(format!("s.{ext}"));
            let (code, stdout, err) = run(&export_args(&d.join("s.json"), to, &out, &[]), "");
            assert_eq!(code, 0, "{sub} {ext}: {stdout}{err}");
            // All but the header comment, which names the scene's path.
            let t = std::fs::read_to_string(&out).unwrap();
            let body: Vec<&str> = t.lines().filter(|l| !l.contains("exported by")).collect();
            texts.push(body.join("\n"));
        }
        assert_eq!(texts[0], texts[1], "{ext}");
    }
}

/// `--width`, `--height` and `--max-depth` (the settings table's flags) set the image
/// size and depth both formats ask for.
#[test]
fn export_takes_the_image_size_and_depth() {
    let dir = temp_dir("hostile-size");
    let scene = crate::common::repo().join("scenes/cornell.json");
    let flags = ["--width", "40", "--height", "30", "--max-depth", "3"];
    let out = dir.join("c.pbrt");
    let (code, stdout, err) = run(&export_args(&scene, "pbrt-v4", &out, &flags), "");
    assert_eq!(code, 0, "{stdout}{err}");
    let text = std::fs::read_to_string(&out).unwrap();
    let (mut film, mut depth) = (None, None);
    let mut parser = pbrt4::Parser::new(&text);
    loop {
        match parser.parse_next() {
            Ok(pbrt4::Element::Film { params, .. }) => {
                film = Some((
                    params.integer("xresolution", 0).unwrap(),
                    params.integer("yresolution", 0).unwrap(),
                ))
            }
            Ok(pbrt4::Element::Integrator { params, .. }) => {
                depth = Some(params.integer("maxdepth", 0).unwrap())
            }
            Ok(_) => {}
            Err(pbrt4::Error::EndOfFile) => break,
            Err(e) => panic!("{e:?}"),
        }
    }
    assert_eq!((film, depth), (Some((40, 30)), Some(3)));
    let out = dir.join("c.xml");
    let (code, stdout, err) = run(&export_args(&scene, "mitsuba3", &out, &flags), "");
    assert_eq!(code, 0, "{stdout}{err}");
    let text = std::fs::read_to_string(&out).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let value = |tag: &str, name: &str| {
        doc.descendants()
            .find(|n| n.has_tag_name(tag) && n.attribute("name") == Some(name))
            .and_then(|n| n.attribute("value"))
            .map(str::to_string)
    };
    assert_eq!(value("integer", "width").as_deref(), Some("40"));
    assert_eq!(value("integer", "height").as_deref(), Some("30"));
    assert_eq!(value("integer", "max_depth").as_deref(), Some("3"));
}
