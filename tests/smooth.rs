//! Smooth shading from OBJ vertex normals (issue 11, part 5): a tessellated sphere
//! with exact vertex normals renders like the analytic sphere with every method, and
//! a tilted shading normal lets no light through the geometric surface.

use crate::common::{scene_from, temp_dir};
use photonscope::render_frame;
use photonscope::Context;
use photonscope::Rgb;
use photonscope::{build_maps, BuildOptions};
use photonscope::{method_name, MethodName, Silent};
use std::f32::consts::PI;
use std::fmt::Write;
use std::path::Path;

/// A UV sphere of radius 1 at the origin, `lon` × `lat` quads (the caps are triangle
/// fans), with exact vertex normals (`vn`, the position itself) when `smooth`.
fn sphere_obj(lon: usize, lat: usize, smooth: bool) -> String {
    let mut s = String::new();
    let mut vertex = |p: [f32; 3]| {
        let _ = writeln!(s, "v {} {} {}", p[0], p[1], p[2]);
        if smooth {
            let _ = writeln!(s, "vn {} {} {}", p[0], p[1], p[2]);
        }
    };
    vertex([0.0, 1.0, 0.0]);
    for i in 1..lat {
        let theta = PI * i as f32 / lat as f32;
        for j in 0..lon {
            let phi = 2.0 * PI * j as f32 / lon as f32;
            vertex([
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin(),
            ]);
        }
    }
    vertex([0.0, -1.0, 0.0]);
    let bottom = 2 + (lat - 1) * lon;
    let ring = |i: usize, j: usize| 2 + (i - 1) * lon + j % lon;
    let corner = |k: usize| {
        if smooth {
            format!("{k}//{k}")
        } else {
            k.to_string()
        }
    };
    let mut face = |ks: &[usize]| {
        let c: Vec<String> = ks.iter().map(|&k| corner(k)).collect();
        let _ = writeln!(s, "f {}", c.join(" "));
    };
    for j in 0..lon {
        face(&[1, ring(1, j + 1), ring(1, j)]);
        for i in 1..lat - 1 {
            face(&[
                ring(i, j),
                ring(i, j + 1),
                ring(i + 1, j + 1),
                ring(i + 1, j),
            ]);
        }
        face(&[bottom, ring(lat - 1, j), ring(lat - 1, j + 1)]);
    }
    s
}

/// The sphere (analytic, or the mesh at `obj`) lit by a point light, seen from the
/// front at 64 × 64, on its own in black space: every pixel's light is direct.
fn sphere_scene(object: &str, method: MethodName) -> String {
    let method = method.name();
    format!(
        r#"{{
  "camera": {{"eye": [0, 0, -4], "look_at": [0, 0, 0], "fov_deg": 32, "width": 64, "height": 64}},
  "lights": [{{"type": "point", "position": [-3, 2.5, -3], "power": [400, 400, 400]}}],
  "materials": {{"white": {{"type": "diffuse", "albedo": [0.8, 0.8, 0.8]}}}},
  "objects": [{object}],
  "photons": {{"global": 20000, "caustic": 0, "seed": 3}},
  "render": {{"method": "{method}"}}
}}"#
    )
}

/// Image side in pixels.
const W: usize = 64;

fn render(json: &str) -> Vec<Rgb> {
    let (scene, settings) = scene_from("sphere.json", json);
    let maps = build_maps(&scene, &settings, BuildOptions::default(), &Silent);
    render_frame(&Context::new(&scene, &settings, &maps), &Silent).pixels
}

/// Relative RMSE of `got` against `want` over the pixels where both see the sphere and
/// so do their four neighbours (the mesh's silhouette is a polygon, the sphere's a
/// circle, and sppm jitters its eye rays over the pixel), and that pixel count.
fn rel_rmse(got: &[Rgb], want: &[Rgb]) -> (f64, usize) {
    let (mut se, mut sum, mut n) = (0.0f64, 0.0f64, 0usize);
    let lit = |i: usize| got[i].x > 0.0 && want[i].x > 0.0;
    for i in 0..got.len() {
        let (x, y) = (i % W, i / W);
        if x == 0 || y == 0 || x + 1 == W || y + 1 == W {
            continue;
        }
        let (g, w) = (got[i].x as f64, want[i].x as f64);
        if lit(i) && lit(i - 1) && lit(i + 1) && lit(i - W) && lit(i + W) {
            se += (g - w) * (g - w);
            sum += w;
            n += 1;
        }
    }
    let mean = sum / n.max(1) as f64;
    ((se / n.max(1) as f64).sqrt() / mean, n)
}

#[test]
fn a_smooth_tessellated_sphere_shades_like_the_analytic_one_with_every_method() {
    let dir = temp_dir("smooth-sphere");
    let (smooth, flat) = (dir.join("smooth.obj"), dir.join("flat.obj"));
    std::fs::write(&smooth, sphere_obj(24, 12, true)).unwrap();
    std::fs::write(&flat, sphere_obj(24, 12, false)).unwrap();
    let mesh = |p: &Path| {
        format!(
            r#"{{"type": "mesh", "obj": {}, "material": "white"}}"#,
            serde_json::to_string(p.to_str().unwrap()).unwrap()
        )
    };
    let analytic = r#"{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "white"}"#;
    for method in [
        method_name("pathtrace"),
        method_name("jensen"),
        method_name("sppm"),
    ] {
        let reference = render(&sphere_scene(analytic, method));
        let (e_smooth, n) = rel_rmse(&render(&sphere_scene(&mesh(&smooth), method)), &reference);
        let (e_flat, _) = rel_rmse(&render(&sphere_scene(&mesh(&flat), method)), &reference);
        println!(
            "{method:?}: relative RMSE smooth {e_smooth:.4}, flat {e_flat:.4} over {n} pixels"
        );
        assert!(n > 1500, "{method:?}: only {n} pixels see both spheres");
        // Facets of 15° × 15° tilt the normal by up to 7.5°, which changes cos θ by up to
        // sin 7.5° = 0.13 of the peak: the flat mesh is visibly off everywhere. The
        // interpolated normal of the smooth mesh is off by second order (about
        // (7.5°)²/2 = 0.9% of cos θ; measured 0.9%) except where the light grazes a
        // facet. sppm jitters its eye rays over the pixel, which the reference does the
        // same way but the silhouettes differ by (measured 2%). So: within 4%, and a
        // third of the flat mesh's error (measured 10%).
        assert!(e_smooth < 0.04, "{method:?}: smooth mesh off by {e_smooth}");
        assert!(
            e_smooth < e_flat / 3.0,
            "{method:?}: smooth {e_smooth} is not much closer than flat {e_flat}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A floor of two triangles at y = 0 (winding normal +y, 200 units wide) whose vertex
/// normals are all tilted 60° towards +x (or, without `smooth`, flat).
fn tilted_floor_obj(smooth: bool) -> String {
    let (s, c) = (60f32.to_radians().sin(), 60f32.to_radians().cos());
    let mut o = String::from("v -100 0 -100\nv -100 0 100\nv 100 0 100\nv 100 0 -100\n");
    if smooth {
        let _ = writeln!(o, "vn {s} {c} 0\nf 1//1 2//1 3//1\nf 1//1 3//1 4//1");
    } else {
        o.push_str("f 1 2 3\nf 1 3 4\n");
    }
    o
}

#[test]
fn a_tilted_shading_normal_lets_no_light_through_the_geometric_surface() {
    // The light and a diffuse sphere are under the floor, the camera and a second sphere
    // above it: every path from the light to the camera crosses the floor, so the flat
    // floor's image is black with every method, exactly (no noise: nothing is lit).
    // Seen from above, the tilted shading normal leans towards the light (at +x under
    // the floor): a shadow ray, final-gather ray, path or photon that trusted it would
    // carry light up through the floor. None may: the image stays exactly black.
    let dir = temp_dir("smooth-leak");
    let floors = [
        r#"{"type": "diffuse", "albedo": [0.8, 0.8, 0.8]}"#,
        r#"{"type": "mirror"}"#,
        r#"{"type": "glossy", "roughness": 0.5}"#,
        r#"{"type": "glossy", "roughness": 0.1}"#,
    ];
    for (smooth, floor) in [false, true]
        .into_iter()
        .flat_map(|s| floors.map(|f| (s, f)))
    {
        let obj = dir.join(format!("floor-{smooth}.obj"));
        std::fs::write(&obj, tilted_floor_obj(smooth)).unwrap();
        let scene = |method: &str, extra: &str| {
            format!(
                r#"{{
  "camera": {{"eye": [0, 4, -4], "look_at": [0, 0, 0], "width": 32, "height": 24, "spp": 2}},
  "lights": [{{"type": "point", "position": [3, -0.5, 0], "power": [1000, 1000, 1000]}}],
  "materials": {{"white": {{"type": "diffuse", "albedo": [0.8, 0.8, 0.8]}}, "floor": {floor}}},
  "objects": [
    {{"type": "mesh", "obj": {}, "material": "floor"}},
    {{"type": "sphere", "center": [1, -1.5, 0], "radius": 0.8, "material": "white"}},
    {{"type": "sphere", "center": [0, 1.2, 0], "radius": 0.6, "material": "white"}}
  ],
  "photons": {{"global": 20000, "caustic": 0, "gather": 20, "max_radius": 0.3, "seed": 5{extra}}},
  "render": {{"method": "{method}"}}
}}"#,
                serde_json::to_string(obj.to_str().unwrap()).unwrap()
            )
        };
        for (method, extra) in [
            ("pathtrace", ""),
            ("jensen", ""),
            (
                "jensen",
                r#", "final_gather": 16, "irradiance_cache": false"#,
            ),
            (
                "jensen",
                r#", "final_gather": 16, "irradiance_cache": true"#,
            ),
            ("sppm", ""),
            ("seed", ""),
        ] {
            let px = render(&scene(method, extra));
            let total: f64 = px.iter().map(|p| p.element_sum() as f64).sum();
            assert_eq!(
                total, 0.0,
                "{method}{extra}, {floor} (smooth: {smooth}): light leaked through the floor"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Runs photonscope with `args`: its exit code, stdout and stderr.
fn photonscope(args: &[&str]) -> (i32, String, String) {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_photonscope"))
        .args(args)
        .output()
        .unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn explain_and_trace_show_the_shading_normal_only_where_it_differs() {
    let dir = temp_dir("smooth-explain");
    let hit_events = |obj: Option<&str>, command: &[&str]| -> Vec<serde_json::Value> {
        let object = match obj {
            Some(text) => {
                std::fs::write(dir.join("s.obj"), text).unwrap();
                r#"{"type": "mesh", "obj": "s.obj", "material": "white"}"#.to_string()
            }
            None => r#"{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "white"}"#
                .to_string(),
        };
        let scene = dir.join("scene.json");
        std::fs::write(&scene, sphere_scene(&object, method_name("jensen"))).unwrap();
        let mut args = command.to_vec();
        args.push(scene.to_str().unwrap());
        args.push("--json");
        let (code, out, err) = photonscope(&args);
        assert_eq!(code, 0, "{err}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        let mut hits = Vec::new();
        let mut stack = vec![v];
        while let Some(v) = stack.pop() {
            match v {
                serde_json::Value::Object(m) => {
                    if m.get("event").and_then(|e| e.as_str()) == Some("hit") {
                        hits.push(serde_json::Value::Object(m.clone()));
                    }
                    stack.extend(m.into_iter().map(|(_, v)| v));
                }
                serde_json::Value::Array(a) => stack.extend(a),
                _ => {}
            }
        }
        assert!(!hits.is_empty(), "no hit event in {command:?}");
        hits
    };
    let explain = ["explain", "--pixel", "28,28"];
    // The first photon stored in the global map: it has hit the sphere.
    let trace = ["trace", "--stored", "0"];
    for command in [&explain[..], &trace[..]] {
        let smooth = hit_events(Some(&sphere_obj(24, 12, true)), command);
        for h in &smooth {
            let (n, ns) = (&h["normal"], &h["shading_normal"]);
            assert!(ns.is_array() && n != ns, "{command:?}: {h}");
        }
        for obj in [Some(sphere_obj(24, 12, false)), None] {
            for h in hit_events(obj.as_deref(), command) {
                assert!(h.get("shading_normal").is_none(), "{command:?}: {h}");
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_bad_normal_index_is_a_clean_error_naming_both_files() {
    let dir = temp_dir("smooth-errors");
    let scene = dir.join("scene.json");
    std::fs::write(
        &scene,
        sphere_scene(
            r#"{"type": "mesh", "obj": "bad.obj", "material": "white"}"#,
            method_name("jensen"),
        ),
    )
    .unwrap();
    for (obj, want) in [
        (
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//2\n",
            "bad.obj:5:16: normal index 2 is out of range: 1 defined before this line",
        ),
        (
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf -4//1 2//1 3//1\n",
            "bad.obj:5:3: vertex index -4 is out of range: 3 defined before this line",
        ),
        (
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 0\nf 1//1 2//1 3//1\n",
            "bad.obj:4:1: normal has zero length",
        ),
    ] {
        std::fs::write(dir.join("bad.obj"), obj).unwrap();
        let out = dir.join("out.png");
        let (code, _, err) = photonscope(&[
            "render",
            scene.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "-q",
        ]);
        assert_eq!(code, 2, "{err}");
        assert!(
            err.contains("scene.json:5:") && err.contains("objects[0].obj"),
            "{err}"
        );
        assert!(err.contains(want), "{err}");
        assert!(!err.contains("panicked") && !out.exists(), "{err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn photons_bounce_about_the_shading_normal() {
    // A 2 × 2 floor (winding normal +y) under a point light, inside a large diffuse
    // sphere. Photons that bounced once off the floor land on the sphere in the
    // directions they left the floor: cosine-distributed about the floor's normal. With
    // vertex normals tilted 45° towards +x they must lean towards +x: the mean of a
    // cosine lobe about n_s is (2/3) n_s, x = 0.47, and 0.41 once the geometric horizon
    // has cut off the directions below y = 0 (15% of them, lost). Where the light lies
    // below n_s's hemisphere (floor points with x > 0.5) photons bounce about n_g
    // instead (`SurfaceHit::normals`), which brings the mean down to a measured 0.36:
    // so it must be above 0.3 (10 standard errors below 0.36). The flat floor's lobe is
    // symmetric, mean x = 0 (and y = 2/3). About 9,000 photons (of 40,000 emitted)
    // make the mean's standard error 0.5/√9000 = 0.005 (the x of a cosine lobe has
    // E[x²] = 1/4), so |x| < 0.03 is 6 of them.
    let dir = temp_dir("smooth-photons");
    let s = std::f32::consts::FRAC_1_SQRT_2;
    for smooth in [false, true] {
        let mut obj = String::from("v -1 0 -1\nv -1 0 1\nv 1 0 1\nv 1 0 -1\n");
        if smooth {
            let _ = writeln!(obj, "vn {s} {s} 0\nf 1//1 2//1 3//1\nf 1//1 3//1 4//1");
        } else {
            obj.push_str("f 1 2 3\nf 1 3 4\n");
        }
        let path = dir.join(format!("floor-{smooth}.obj"));
        std::fs::write(&path, obj).unwrap();
        let json = format!(
            r#"{{
  "camera": {{"eye": [0, 5, -5], "look_at": [0, 0, 0], "width": 8, "height": 8}},
  "lights": [{{"type": "point", "position": [0, 0.5, 0], "power": [100, 100, 100]}}],
  "materials": {{"white": {{"type": "diffuse", "albedo": [0.8, 0.8, 0.8]}}}},
  "objects": [
    {{"type": "mesh", "obj": {}, "material": "white"}},
    {{"type": "sphere", "center": [0, 0, 0], "radius": 20, "material": "white"}}
  ],
  "photons": {{"global": 40000, "caustic": 0, "seed": 11}}
}}"#,
            serde_json::to_string(path.to_str().unwrap()).unwrap()
        );
        let (scene, settings) = scene_from("photons.json", &json);
        let opts = BuildOptions {
            keep_traced: true,
            ..BuildOptions::default()
        };
        let maps = build_maps(&scene, &settings, opts, &Silent);
        // Photons on the sphere after one bounce, which came from the floor: followed
        // back along ω_i they cross y = 0 inside the floor's square.
        let from_floor = |p: glam::Vec3, wi: glam::Vec3| {
            let t = -p.y / wi.y;
            let q = p + wi * t;
            wi.y != 0.0 && t > 0.0 && q.x.abs() <= 1.0 && q.z.abs() <= 1.0
        };
        let dirs: Vec<glam::Vec3> = maps
            .global
            .pass
            .photons
            .iter()
            .filter(|ph| ph.depth == 1 && ph.p.length() > 19.0 && from_floor(ph.p, ph.wi))
            .map(|ph| -ph.wi)
            .collect();
        let n = dirs.len();
        let mean = dirs.iter().copied().sum::<glam::Vec3>() / n as f32;
        println!("smooth {smooth}: {n} photons from the floor, mean direction {mean}");
        assert!(n > 8000, "only {n} photons bounced off the floor");
        assert!(
            dirs.iter().all(|d| d.y > 0.0),
            "a photon left below the floor"
        );
        if smooth {
            assert!(
                mean.x > 0.3,
                "photons ignore the shading normal: mean {mean}"
            );
        } else {
            assert!(mean.x.abs() < 0.03, "flat floor: mean {mean}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
