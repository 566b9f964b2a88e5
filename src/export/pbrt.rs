//! The pbrt-v4 writer: one .pbrt file, meshes as PLY files beside it.
//!
//! Conventions: pbrt's camera space is left-handed, so the file starts with
//! `Scale -1 1 1` before `LookAt` (as pbrt's own Cornell box does) to keep photonscope's
//! right-handed picture unmirrored; pbrt's `fov` is the shorter image axis's, so a
//! portrait image gets the horizontal angle. Point lights give `I = Φ/(4π)`, area lights
//! their radiance `L` (one-sided, as photonscope's).
//!
//! Strings (material names, file names) are written by pbrt-v4's rules for quoted
//! strings ([`quoted`]); the header comment holds the scene's path with every control
//! character escaped, so that it ends where its line does.

use super::{rgb_text, Exported, Shape};
use glam::Vec3;
use photonscope_core::input::shown_path;
use photonscope_core::light::Light;
use photonscope_core::load::shown_name;
use photonscope_core::material::{Material, Rgb};
use std::fmt::Write;

/// `s` as a pbrt-v4 quoted string that reads back as exactly `s`. pbrt-v4's tokenizer
/// (src/pbrt/parser.cpp) ends a string at the first `"` not preceded by `\`, refuses a
/// newline inside one, and decodes `\b \f \n \r \t \\ \' \"`; every other
/// character stands for itself. So `"` and `\` are escaped, and the characters that
/// have an escape are written with it (a raw tab or carriage return would read back
/// too, but is invisible in the file).
pub fn quoted(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            '\u{8}' => out.push_str("\\b"),
            '\u{c}' => out.push_str("\\f"),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

fn v3(v: Vec3) -> String {
    format!("{} {} {}", v.x, v.y, v.z)
}

fn rgb(c: Rgb) -> String {
    format!("\"rgb\" [{} {} {}]", c.x, c.y, c.z)
}

/// The material's pbrt-v4 parameters (after the type), and a warning when inexact.
fn material(name: &str, m: &Material) -> (String, Option<String>) {
    match m {
        Material::Diffuse { albedo, .. } => (
            format!("\"string type\" \"diffuse\" \"rgb reflectance\" {}", rgb(*albedo).trim_start_matches("\"rgb\" ")),
            None,
        ),
        Material::Mirror { reflectance } => {
            // pbrt-v4's conductor turns a reflectance into Fresnel terms (k from r): below
            // 1 it brightens towards grazing angles, and at exactly 1 k is infinite.
            let r = reflectance.min(Rgb::splat(0.9999));
            let warn = (*reflectance != Rgb::ONE).then(|| format!(
                "material {}: pbrt-v4's conductor with reflectance {} follows Fresnel (brighter at grazing angles) where photonscope's mirror is constant",
                shown_name(name),
                rgb_text(*reflectance)
            ));
            (
                format!(
                    "\"string type\" \"conductor\" \"rgb reflectance\" [{} {} {}] \"float roughness\" [0]",
                    r.x, r.y, r.z
                ),
                warn,
            )
        }
        Material::Glass { ior, .. } => (
            format!("\"string type\" \"dielectric\" \"float eta\" [{ior}]"),
            None,
        ),
        Material::Glossy { albedo, roughness } => (
            format!(
                "\"string type\" \"conductor\" \"rgb reflectance\" [{} {} {}] \"float roughness\" [{}]",
                albedo.x.min(0.9999),
                albedo.y.min(0.9999),
                albedo.z.min(0.9999),
                // pbrt-v4 remaps a roughness r to the microfacet α = √r.
                roughness * roughness
            ),
            None,
        ),
        Material::Emitter { .. } => ("\"string type\" \"diffuse\" \"rgb reflectance\" [0 0 0]".into(), None),
    }
}

fn triangles(p: &[[Vec3; 3]], n: Option<&Vec<[Vec3; 3]>>) -> String {
    let pts: Vec<String> = p.iter().flat_map(|t| t.iter().map(|&v| v3(v))).collect();
    let idx: Vec<String> = (0..p.len() * 3).map(|i| i.to_string()).collect();
    let mut s = format!(
        "Shape \"trianglemesh\" \"point3 P\" [{}] \"integer indices\" [{}]",
        pts.join(" "),
        idx.join(" ")
    );
    if let Some(n) = n {
        let ns: Vec<String> = n.iter().flat_map(|t| t.iter().map(|&v| v3(v))).collect();
        let _ = write!(s, " \"normal N\" [{}]", ns.join(" "));
    }
    s
}

fn ply(p: &[[Vec3; 3]], n: Option<&Vec<[Vec3; 3]>>) -> Vec<u8> {
    let mut s = format!(
        "ply\nformat ascii 1.0\ncomment photonscope export\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\n",
        p.len() * 3
    );
    if n.is_some() {
        s.push_str("property float nx\nproperty float ny\nproperty float nz\n");
    }
    let _ = write!(
        s,
        "element face {}\nproperty list uchar int vertex_indices\nend_header\n",
        p.len()
    );
    for (i, t) in p.iter().enumerate() {
        for (k, v) in t.iter().enumerate() {
            match n {
                Some(n) => {
                    let _ = writeln!(s, "{} {}", v3(*v), v3(n[i][k]));
                }
                None => {
                    let _ = writeln!(s, "{}", v3(*v));
                }
            }
        }
    }
    for i in 0..p.len() {
        let _ = writeln!(s, "3 {} {} {}", 3 * i, 3 * i + 1, 3 * i + 2);
    }
    s.into_bytes()
}

/// The .pbrt text, the side files (name, bytes) and the warnings.
pub fn write(ex: &Exported, stem: &str) -> super::Written {
    let mut warnings = ex.common_warnings();
    let mut side = Vec::new();
    let r = &ex.settings.render;
    let (eye, target, up, fov) = ex.camera();
    // pbrt's fov spans the shorter axis; photonscope's the vertical one.
    let fov = if r.width < r.height {
        2.0 * ((fov.to_radians() * 0.5).tan() * r.width as f32 / r.height as f32)
            .atan()
            .to_degrees()
    } else {
        fov
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# {}: exported by photonscope for pbrt-v4",
        shown_path(&ex.scene.path)
    );
    let _ = writeln!(s, "Scale -1 1 1");
    let _ = writeln!(s, "LookAt {}  {}  {}", v3(eye), v3(target), v3(up));
    let _ = writeln!(s, "Camera \"perspective\" \"float fov\" [{fov}]");
    let _ = writeln!(
        s,
        "Film \"rgb\" \"integer xresolution\" [{}] \"integer yresolution\" [{}] \"string filename\" [{}]",
        r.width,
        r.height,
        quoted(&format!("{stem}.exr"))
    );
    // The box filter of radius 0.5 (pbrt-v4's default radius): each sample counts for
    // its own pixel only, as in photonscope.
    let _ = writeln!(s, "PixelFilter \"box\"");
    let _ = writeln!(
        s,
        "Sampler \"independent\" \"integer pixelsamples\" [{}]",
        ex.spp
    );
    let _ = writeln!(
        s,
        "Integrator \"path\" \"integer maxdepth\" [{}]",
        r.max_depth
    );
    let _ = writeln!(s, "WorldBegin");
    for (name, m) in ex.scene.material_names.iter().zip(&ex.scene.materials) {
        if matches!(m, Material::Emitter { .. }) {
            continue;
        }
        let (params, warn) = material(name, m);
        warnings.extend(warn);
        let _ = writeln!(s, "MakeNamedMaterial {} {params}", quoted(name));
    }
    for l in &ex.scene.lights {
        match l {
            Light::Point { position, power } => {
                let _ = writeln!(
                    s,
                    "LightSource \"point\" \"point3 from\" [{}] \"rgb I\" [{}]",
                    v3(*position),
                    v3(Exported::intensity(*power))
                );
            }
            Light::Area { radiance, .. } => {
                let tris = Exported::light_triangles(l).unwrap_or_default();
                let _ = writeln!(s, "AttributeBegin");
                let _ = writeln!(
                    s,
                    "  AreaLightSource \"diffuse\" \"rgb L\" [{}]",
                    v3(*radiance)
                );
                let _ = writeln!(s, "  Material \"diffuse\" \"rgb reflectance\" [0 0 0]");
                let _ = writeln!(s, "  {}", triangles(&tris, None));
                let _ = writeln!(s, "AttributeEnd");
            }
        }
    }
    for (i, o) in ex.objects.iter().enumerate() {
        let name = &ex.scene.material_names[o.material];
        let _ = writeln!(s, "AttributeBegin");
        let _ = writeln!(s, "  NamedMaterial {}", quoted(name));
        match &o.shape {
            Shape::Sphere { center, radius } => {
                let _ = writeln!(s, "  Translate {}", v3(*center));
                let _ = writeln!(s, "  Shape \"sphere\" \"float radius\" [{radius}]");
            }
            Shape::Triangles { p, n } if o.kind == "mesh" => {
                let file = format!("{stem}-object-{i}.ply");
                side.push((file.clone(), ply(p, n.as_ref())));
                let _ = writeln!(
                    s,
                    "  Shape \"plymesh\" \"string filename\" [{}]",
                    quoted(&file)
                );
            }
            Shape::Triangles { p, n } => {
                let _ = writeln!(s, "  {}", triangles(p, n.as_ref()));
            }
        }
        let _ = writeln!(s, "AttributeEnd");
    }
    (s, side, warnings)
}

#[cfg(test)]
mod tests {
    use super::quoted;

    #[test]
    fn strings_are_escaped_by_pbrt_v4_rules() {
        assert_eq!(quoted("plain"), "\"plain\"");
        assert_eq!(quoted(r#"a" Shape "b"#), r#""a\" Shape \"b""#);
        assert_eq!(quoted(r"re\d"), r#""re\\d""#);
        assert_eq!(quoted("a\nb\rc\td\u{8}e\u{c}"), r#""a\nb\rc\td\be\f""#);
        // No escape exists for the other characters; pbrt-v4 reads them as they are.
        assert_eq!(quoted("\u{1}\u{1b}é#"), "\"\u{1}\u{1b}é#\"");
    }
}
