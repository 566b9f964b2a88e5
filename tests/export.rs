//! `photonscope export`: the written scenes, parsed back with real parsers (the pbrt4
//! crate for pbrt-v4, roxmltree for Mitsuba's XML), agree field by field with the scene.

use crate::common::{repo, temp_dir};
use std::process::Command;

fn export(scene: &str, to: &str, out: &std::path::Path, extra: &[&str]) -> (i32, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_photonscope"))
        .args([
            "export",
            repo().join("scenes").join(scene).to_str().unwrap(),
            "--to",
            to,
            "-o",
            out.to_str().unwrap(),
        ])
        .args(extra)
        .output()
        .unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).to_string(),
        String::from_utf8_lossy(&o.stderr).to_string(),
    )
}

fn close(a: f32, b: f32) -> bool {
    (a - b).abs() <= 1e-4 * b.abs().max(1.0)
}

fn floats(p: &pbrt4::param::ParamList, name: &str) -> Vec<f32> {
    p.get(name)
        .unwrap_or_else(|| panic!("no parameter {name}"))
        .vec::<f32>()
        .unwrap()
}

/// The Cornell box for pbrt-v4: camera, area light, materials and shapes.
#[test]
fn pbrt_v4_cornell_box_field_by_field() {
    use pbrt4::Element;
    let dir = temp_dir("export-pbrt");
    let out = dir.join("cornell.pbrt");
    let (code, stdout, err) = export("cornell.json", "pbrt-v4", &out, &["--spp", "64"]);
    assert_eq!(code, 0, "{stdout}{err}");
    let text = std::fs::read_to_string(&out).unwrap();
    let (scene, settings) = crate::common::shipped("cornell.json");
    let mut parser = pbrt4::Parser::new(&text);
    let (mut scale, mut look, mut fov, mut film, mut spp) = (None, None, None, None, None);
    let (mut area, mut named, mut shapes) = (Vec::new(), Vec::new(), 0);
    loop {
        match parser.parse_next() {
            Ok(Element::Scale { v }) => scale = Some(v),
            Ok(Element::LookAt { eye, look_at, up }) => look = Some((eye, look_at, up)),
            Ok(Element::Camera { ty, params }) => {
                assert_eq!(ty, "perspective");
                fov = Some(params.float("fov", 0.0).unwrap());
            }
            Ok(Element::Film { params, .. }) => {
                film = Some((
                    params.integer("xresolution", 0).unwrap(),
                    params.integer("yresolution", 0).unwrap(),
                ))
            }
            Ok(Element::Sampler { params, .. }) => {
                spp = Some(params.integer("pixelsamples", 0).unwrap())
            }
            Ok(Element::AreaLightSource { ty, params }) => {
                assert_eq!(ty, "diffuse");
                area.push(params.get("L").unwrap().rgb().unwrap());
            }
            Ok(Element::MakeNamedMaterial { name, params }) => {
                named.push((
                    name.to_string(),
                    params.string("type").unwrap().trim_matches('"').to_string(),
                    params.get("reflectance").map(|r| r.rgb().unwrap()),
                ));
            }
            Ok(Element::Shape { .. }) => shapes += 1,
            Ok(_) => {}
            Err(pbrt4::Error::EndOfFile) => break,
            Err(e) => panic!("pbrt4 cannot parse the export: {e:?}"),
        }
    }
    assert_eq!(scale, Some([-1.0, 1.0, 1.0]));
    let (eye, target, up) = look.unwrap();
    let c = &scene.camera;
    assert_eq!(eye, c.eye.to_array());
    for k in 0..3 {
        assert!(close(target[k] - eye[k], c.forward[k]) && close(up[k], c.up[k]));
    }
    assert!(close(fov.unwrap(), c.fov_deg));
    assert_eq!(
        film,
        Some((settings.render.width as i32, settings.render.height as i32))
    );
    assert_eq!(spp, Some(64));
    // One area light with the scene's radiance.
    let photonscope::Light::Area { radiance, .. } = scene.lights[0] else {
        panic!()
    };
    assert_eq!(area, vec![radiance.to_array()]);
    // Every material, with its albedo.
    for (name, m) in scene.material_names.iter().zip(&scene.materials) {
        if let photonscope::Material::Diffuse { albedo, .. } = m {
            let n = named
                .iter()
                .find(|n| &n.0 == name)
                .unwrap_or_else(|| panic!("{name}"));
            assert_eq!(n.1, "diffuse");
            assert_eq!(n.2, Some(albedo.to_array()), "{name}");
        }
    }
    // One shape per object, and one for the light.
    assert_eq!(shapes, scene.file_objects + 1);
    let _ = floats;
}

/// seed.json for pbrt-v4: the point light's intensity Φ/(4π), spheres where they are,
/// planes as large quads, and the ambient term named in a warning.
#[test]
fn pbrt_v4_point_light_spheres_and_warnings() {
    use pbrt4::Element;
    let dir = temp_dir("export-pbrt-seed");
    let out = dir.join("seed.pbrt");
    let (code, stdout, err) = export("seed.json", "pbrt-v4", &out, &[]);
    assert_eq!(code, 0, "{stdout}{err}");
    assert!(
        stdout.contains("warning: material floor: the ambient term"),
        "{stdout}"
    );
    assert!(
        stdout.contains("note: objects[0] (plane) is written as a square quad"),
        "{stdout}"
    );
    let text = std::fs::read_to_string(&out).unwrap();
    let mut parser = pbrt4::Parser::new(&text);
    let (mut point, mut translate, mut spheres, mut tris) = (None, None, Vec::new(), 0);
    loop {
        match parser.parse_next() {
            Ok(Element::LightSource { ty, params }) => {
                assert_eq!(ty, "point");
                point = Some((
                    floats(&params, "from"),
                    params.get("I").unwrap().rgb().unwrap(),
                ));
            }
            Ok(Element::Translate { v }) => translate = Some(v),
            Ok(Element::Shape {
                name: "sphere",
                params,
            }) => spheres.push((translate.unwrap(), params.float("radius", 0.0).unwrap())),
            Ok(Element::Shape {
                name: "trianglemesh",
                params,
            }) => tris += params.integers("indices").unwrap().unwrap().len() / 3,
            Ok(_) => {}
            Err(pbrt4::Error::EndOfFile) => break,
            Err(e) => panic!("{e:?}"),
        }
    }
    let (from, i) = point.unwrap();
    assert_eq!(from, vec![1.5, 4.5, -1.5]);
    assert!(close(i[0], 600.0 / (4.0 * std::f32::consts::PI)), "{i:?}");
    assert_eq!(
        spheres,
        vec![([-1.1, 0.8, 0.6], 0.8), ([1.2, 0.55, -0.3], 0.55)]
    );
    // Three planes of two triangles each and two triangles.
    assert_eq!(tris, 3 * 2 + 2);
    // --strict refuses what does not translate exactly, and writes nothing.
    let strict = dir.join("strict.pbrt");
    let (code, _, err) = export("seed.json", "pbrt-v4", &strict, &["--strict"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("does not translate exactly (--strict): material floor"),
        "{err}"
    );
    assert!(!strict.exists());
}

/// The Cornell box and the glossy mesh scene for Mitsuba 3, parsed with roxmltree.
#[test]
fn mitsuba3_field_by_field() {
    let dir = temp_dir("export-mitsuba");
    let out = dir.join("cornell.xml");
    let (code, stdout, err) = export("cornell.json", "mitsuba3", &out, &["--spp", "32"]);
    assert_eq!(code, 0, "{stdout}{err}");
    let text = std::fs::read_to_string(&out).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "scene");
    let (scene, settings) = crate::common::shipped("cornell.json");
    let find = |parent: roxmltree::Node<'_, '_>, tag: &str, name: &str| {
        parent
            .descendants()
            .find(|n| n.tag_name().name() == tag && n.attribute("name") == Some(name))
            .and_then(|n| n.attribute("value").map(str::to_string))
    };
    let sensor = root.children().find(|n| n.has_tag_name("sensor")).unwrap();
    assert_eq!(
        find(sensor, "float", "fov")
            .unwrap()
            .parse::<f32>()
            .unwrap(),
        scene.camera.fov_deg
    );
    assert_eq!(find(sensor, "string", "fov_axis").as_deref(), Some("y"));
    assert_eq!(
        find(sensor, "integer", "width").unwrap(),
        settings.render.width.to_string()
    );
    assert_eq!(
        find(sensor, "integer", "sample_count").as_deref(),
        Some("32")
    );
    let lookat = sensor
        .descendants()
        .find(|n| n.has_tag_name("lookat"))
        .unwrap();
    let e = scene.camera.eye;
    assert_eq!(
        lookat.attribute("origin"),
        Some(format!("{}, {}, {}", e.x, e.y, e.z).as_str())
    );
    // Materials by id, diffuse ones two-sided with their albedo.
    for (name, m) in scene.material_names.iter().zip(&scene.materials) {
        if let photonscope::Material::Diffuse { albedo, .. } = m {
            let b = root
                .children()
                .find(|n| n.attribute("id") == Some(name.as_str()))
                .unwrap();
            assert_eq!(b.attribute("type"), Some("twosided"));
            let r = find(b, "rgb", "reflectance").unwrap();
            assert_eq!(r, format!("{}, {}, {}", albedo.x, albedo.y, albedo.z));
        }
    }
    // The area light: a rectangle whose transform's third column is the light's normal.
    let photonscope::Light::Area { radiance, .. } = scene.lights[0] else {
        panic!()
    };
    let rect = root
        .children()
        .find(|n| n.attribute("type") == Some("rectangle"))
        .unwrap();
    let rad = find(rect, "rgb", "radiance").unwrap();
    assert_eq!(
        rad,
        format!("{}, {}, {}", radiance.x, radiance.y, radiance.z)
    );
    let m: Vec<f32> = find(rect, "matrix", "").map_or_else(
        || {
            rect.descendants()
                .find(|n| n.has_tag_name("matrix"))
                .unwrap()
                .attribute("value")
                .unwrap()
                .split(' ')
                .map(|v| v.parse().unwrap())
                .collect()
        },
        |v| v.split(' ').map(|x| x.parse().unwrap()).collect(),
    );
    let n = scene.lights[0].normal();
    assert!(
        close(m[2], n.x) && close(m[6], n.y) && close(m[10], n.z),
        "{m:?} vs {n:?}"
    );
    // Every object is a shape, its triangles in an OBJ file beside the XML.
    let shapes: Vec<_> = root
        .children()
        .filter(|n| n.has_tag_name("shape") && n.attribute("type") == Some("obj"))
        .collect();
    assert_eq!(shapes.len(), scene.file_objects);
    for s in shapes {
        let f = find(s, "string", "filename").unwrap();
        let obj = std::fs::read_to_string(dir.join(&f)).unwrap();
        assert!(obj.lines().any(|l| l.starts_with("f ")), "{f}");
    }
}

/// A smooth OBJ mesh goes beside the scene with its normals (Mitsuba: OBJ; pbrt: PLY).
#[test]
fn meshes_are_written_beside_with_their_normals() {
    let dir = temp_dir("export-mesh");
    let (code, stdout, err) = export("mesh.json", "mitsuba3", &dir.join("mesh.xml"), &[]);
    assert_eq!(code, 0, "{stdout}{err}");
    let files: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    let knot = files.iter().map(|f| dir.join(f)).find(|p| {
        std::fs::read_to_string(p)
            .is_ok_and(|t| t.lines().filter(|l| l.starts_with("f ")).count() == 28_800)
    });
    let knot = knot.unwrap_or_else(|| panic!("no 28,800-triangle OBJ among {files:?}"));
    let t = std::fs::read_to_string(knot).unwrap();
    assert_eq!(
        t.lines().filter(|l| l.starts_with("vn ")).count(),
        3 * 28_800
    );
    let (code, stdout, err) = export("mesh.json", "pbrt-v4", &dir.join("mesh.pbrt"), &[]);
    assert_eq!(code, 0, "{stdout}{err}");
    let pbrt = std::fs::read_to_string(dir.join("mesh.pbrt")).unwrap();
    let ply = pbrt.lines().find(|l| l.contains("plymesh")).unwrap();
    let name = ply.split('"').nth(5).unwrap();
    let head = std::fs::read_to_string(dir.join(name)).unwrap();
    assert!(head.contains("element face 28800") && head.contains("property float nx"));
}
