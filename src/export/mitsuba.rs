//! The Mitsuba 3 writer: one XML scene, every triangle object as an OBJ file beside it.
//!
//! Conventions: Mitsuba's `lookat` keeps a right-handed picture as photonscope draws it,
//! and `fov_axis` "y" takes photonscope's vertical field of view as it is. Diffuse and
//! mirror surfaces are wrapped in `twosided` (photonscope's surfaces are two-sided);
//! point lights give `intensity = Φ/(4π)`, area lights are rectangles with their radiance.
//!
//! The XML is well-formed whatever the names: attribute values are escaped ([`attr`]),
//! the header comment never holds `--` ([`comment`]), a material whose name XML 1.0
//! cannot hold (or Mitsuba reads otherwise: a leading `_`, a `$`) gets a generated id,
//! with a warning, and a mesh file whose name XML cannot hold is refused.

use super::{Exported, Shape};
use glam::Vec3;
use photonscope_core::input::shown_path;
use photonscope_core::light::Light;
use photonscope_core::load::shown_name;
use photonscope_core::material::{Material, Rgb};
use std::fmt::Write;

fn rgb(name: &str, c: Rgb) -> String {
    format!("<rgb name=\"{name}\" value=\"{}, {}, {}\"/>", c.x, c.y, c.z)
}

fn v3(v: Vec3) -> String {
    format!("{}, {}, {}", v.x, v.y, v.z)
}

/// Whether XML 1.0 can hold `c` at all, raw or as a character reference (its `Char`
/// production): not U+0000–U+0008, U+000B, U+000C, U+000E–U+001F, U+FFFE or U+FFFF.
pub fn xml_char(c: char) -> bool {
    matches!(c, '\t' | '\n' | '\r' | '\u{20}'..='\u{D7FF}' | '\u{E000}'..='\u{FFFD}' | '\u{10000}'..)
}

/// `s` as the text of a double-quoted attribute value that reads back as exactly `s`:
/// markup characters and both quotes as entities, tab, newline and carriage return as
/// character references (a parser turns them into spaces when raw). `s` must hold only
/// [`xml_char`]s.
pub fn attr(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\t' => out.push_str("&#9;"),
            '\n' => out.push_str("&#10;"),
            '\r' => out.push_str("&#13;"),
            c => out.push(c),
        }
    }
    out
}

/// `text` made fit for the inside of an XML comment: characters XML cannot hold are
/// written as `\u{..}` escapes, and the second `-` of every `--` as `\u{2d}`, since a
/// comment may not hold `--`.
pub fn comment(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        if !xml_char(c) || (c == '-' && out.ends_with('-')) {
            out.push_str(&format!("\\u{{{:x}}}", c as u32));
        } else {
            out.push(c);
        }
    }
    out
}

/// Why Mitsuba cannot take `name` as an object id as it is, if it cannot.
fn unfit_id(name: &str) -> Option<String> {
    if let Some(c) = name.chars().find(|&c| !xml_char(c)) {
        Some(format!(
            "its name holds U+{:04X}, which XML 1.0 cannot hold",
            c as u32
        ))
    } else if name.is_empty() {
        Some("its name is empty".into())
    } else if name.starts_with('_') {
        Some("Mitsuba reserves ids that start with `_`".into())
    } else if name.contains('$') {
        Some("Mitsuba reads `$` in an attribute as a parameter to substitute".into())
    } else {
        None
    }
}

/// The id each material is written with: its name, or where Mitsuba could not read that
/// back, `material-K` (K its index, made unique among the names), with a warning.
fn ids(names: &[String], materials: &[Material], warnings: &mut Vec<String>) -> Vec<String> {
    let mut ids: Vec<String> = names.to_vec();
    for (k, (name, m)) in names.iter().zip(materials).enumerate() {
        let Some(why) = unfit_id(name) else {
            continue;
        };
        let mut id = format!("material-{k}");
        while ids.contains(&id) {
            id.push('x');
        }
        if !matches!(m, Material::Emitter { .. }) {
            warnings.push(format!(
                "material {}: {why}; written with the id \"{id}\"",
                shown_name(name)
            ));
        }
        ids[k] = id;
    }
    ids
}

fn bsdf(id: &str, m: &Material) -> String {
    let id = attr(id);
    match m {
        Material::Diffuse { albedo, .. } => format!(
            "  <bsdf type=\"twosided\" id=\"{id}\">\n    <bsdf type=\"diffuse\">{}</bsdf>\n  </bsdf>\n",
            rgb("reflectance", *albedo)
        ),
        Material::Mirror { reflectance } => format!(
            "  <bsdf type=\"twosided\" id=\"{id}\">\n    <bsdf type=\"conductor\"><string name=\"material\" value=\"none\"/>{}</bsdf>\n  </bsdf>\n",
            rgb("specular_reflectance", *reflectance)
        ),
        Material::Glass { ior, tint } => format!(
            "  <bsdf type=\"dielectric\" id=\"{id}\"><float name=\"int_ior\" value=\"{ior}\"/><float name=\"ext_ior\" value=\"1\"/>{}</bsdf>\n",
            rgb("specular_transmittance", *tint)
        ),
        Material::Glossy { albedo, roughness } => format!(
            "  <bsdf type=\"twosided\" id=\"{id}\">\n    <bsdf type=\"roughconductor\"><string name=\"material\" value=\"none\"/><string name=\"distribution\" value=\"beckmann\"/><float name=\"alpha\" value=\"{roughness}\"/>{}</bsdf>\n  </bsdf>\n",
            rgb("specular_reflectance", *albedo)
        ),
        Material::Emitter { .. } => String::new(),
    }
}

fn obj(p: &[[Vec3; 3]], n: Option<&Vec<[Vec3; 3]>>) -> Vec<u8> {
    let mut s = String::from("# photonscope export\n");
    for t in p {
        for v in t {
            let _ = writeln!(s, "v {} {} {}", v.x, v.y, v.z);
        }
    }
    if let Some(n) = n {
        for t in n {
            for v in t {
                let _ = writeln!(s, "vn {} {} {}", v.x, v.y, v.z);
            }
        }
    }
    for i in 0..p.len() {
        let (a, b, c) = (3 * i + 1, 3 * i + 2, 3 * i + 3);
        if n.is_some() {
            let _ = writeln!(s, "f {a}//{a} {b}//{b} {c}//{c}");
        } else {
            let _ = writeln!(s, "f {a} {b} {c}");
        }
    }
    s.into_bytes()
}

/// The camera, film and sampler.
fn sensor(ex: &Exported) -> String {
    let r = &ex.settings.render;
    let (eye, target, up, fov) = ex.camera();
    let mut s = String::new();
    let _ = writeln!(s, "  <sensor type=\"perspective\">");
    let _ = writeln!(
        s,
        "    <float name=\"fov\" value=\"{fov}\"/>\n    <string name=\"fov_axis\" value=\"y\"/>"
    );
    let _ = writeln!(
        s,
        "    <transform name=\"to_world\"><lookat origin=\"{}\" target=\"{}\" up=\"{}\"/></transform>",
        v3(eye),
        v3(target),
        v3(up)
    );
    let _ = writeln!(
        s,
        "    <sampler type=\"independent\"><integer name=\"sample_count\" value=\"{}\"/></sampler>",
        ex.spp
    );
    let _ = writeln!(
        s,
        "    <film type=\"hdrfilm\"><integer name=\"width\" value=\"{}\"/><integer name=\"height\" value=\"{}\"/><string name=\"pixel_format\" value=\"rgb\"/><rfilter type=\"box\"/></film>",
        r.width, r.height
    );
    let _ = writeln!(s, "  </sensor>");
    s
}

/// A point light, or an area light as an emitting rectangle.
fn light(l: &Light) -> String {
    let mut s = String::new();
    match *l {
        Light::Point { position, power } => {
            let _ = writeln!(
                    s,
                    "  <emitter type=\"point\"><point name=\"position\" x=\"{}\" y=\"{}\" z=\"{}\"/>{}</emitter>",
                    position.x,
                    position.y,
                    position.z,
                    rgb("intensity", Exported::intensity(power))
                );
        }
        Light::Area {
            corner,
            edge_u,
            edge_v,
            radiance,
        } => {
            // The rectangle spans [-1,1]² in its xy plane with its normal along +z:
            // columns u/2, v/2, n and the centre.
            let (a, b, n) = (edge_u * 0.5, edge_v * 0.5, l.normal());
            let c = corner + a + b;
            let m = [
                [a.x, b.x, n.x, c.x],
                [a.y, b.y, n.y, c.y],
                [a.z, b.z, n.z, c.z],
                [0.0, 0.0, 0.0, 1.0],
            ];
            let vals: Vec<String> = m.iter().flatten().map(|v| v.to_string()).collect();
            let _ = writeln!(
                    s,
                    "  <shape type=\"rectangle\"><transform name=\"to_world\"><matrix value=\"{}\"/></transform><bsdf type=\"diffuse\">{}</bsdf><emitter type=\"area\">{}</emitter></shape>",
                    vals.join(" "),
                    rgb("reflectance", Rgb::ZERO),
                    rgb("radiance", radiance)
                );
        }
    }
    s
}

/// The XML text, the side files (name, bytes) and the warnings; or why not, when a mesh
/// file named after `stem` could not be named in XML.
pub fn write(ex: &Exported, stem: &str) -> Result<super::Written, String> {
    let mut warnings = ex.common_warnings();
    let ids = ids(&ex.scene.material_names, &ex.scene.materials, &mut warnings);
    let mut side = Vec::new();
    let r = &ex.settings.render;
    let mut s = String::new();
    let _ = writeln!(s, "<?xml version=\"1.0\" encoding=\"utf-8\"?>");
    let _ = writeln!(
        s,
        "<!-- {}: exported by photonscope for Mitsuba 3 -->",
        comment(&shown_path(&ex.scene.path))
    );
    let _ = writeln!(s, "<scene version=\"3.0.0\">");
    let _ = writeln!(
        s,
        "  <integrator type=\"path\"><integer name=\"max_depth\" value=\"{}\"/></integrator>",
        r.max_depth
    );
    s.push_str(&sensor(ex));
    for (id, m) in ids.iter().zip(&ex.scene.materials) {
        s.push_str(&bsdf(id, m));
    }
    for l in &ex.scene.lights {
        s.push_str(&light(l));
    }
    for (i, o) in ex.objects.iter().enumerate() {
        let id = attr(&ids[o.material]);
        match &o.shape {
            Shape::Sphere { center, radius } => {
                let _ = writeln!(
                    s,
                    "  <shape type=\"sphere\"><point name=\"center\" x=\"{}\" y=\"{}\" z=\"{}\"/><float name=\"radius\" value=\"{radius}\"/><ref id=\"{id}\"/></shape>",
                    center.x, center.y, center.z
                );
            }
            Shape::Triangles { p, n } => {
                let file = format!("{stem}-object-{i}.obj");
                if let Some(c) = file.chars().find(|&c| !xml_char(c)) {
                    return Err(format!(
                        "the mesh files beside it are named after it, and it holds U+{:04X}, which XML 1.0 cannot hold",
                        c as u32
                    ));
                }
                side.push((file.clone(), obj(p, n.as_ref())));
                let _ = writeln!(
                    s,
                    "  <shape type=\"obj\"><string name=\"filename\" value=\"{}\"/><boolean name=\"face_normals\" value=\"{}\"/><ref id=\"{id}\"/></shape>",
                    attr(&file),
                    n.is_none()
                );
            }
        }
    }
    let _ = writeln!(s, "</scene>");
    Ok((s, side, warnings))
}

#[cfg(test)]
mod tests {
    use super::{attr, comment, ids, xml_char};
    use photonscope_core::material::{Material, Rgb};

    #[test]
    fn attribute_values_and_comments_are_well_formed() {
        assert_eq!(
            attr("<a & 'b'> \"c\"\t\n\r"),
            "&lt;a &amp; &apos;b&apos;&gt; &quot;c&quot;&#9;&#10;&#13;"
        );
        assert_eq!(comment("a--b---c-"), r"a-\u{2d}b-\u{2d}-c-");
        assert_eq!(comment("x\u{1}\u{fffe}y"), r"x\u{1}\u{fffe}y");
        assert!(!comment("----").contains("--"));
        assert!(xml_char('\n') && xml_char('é') && xml_char('\u{10000}'));
        assert!(!xml_char('\u{0}') && !xml_char('\u{1b}') && !xml_char('\u{ffff}'));
    }

    #[test]
    fn unfit_ids_are_replaced_by_unique_generated_ones() {
        let m = Material::Mirror {
            reflectance: Rgb::ONE,
        };
        let names: Vec<String> = ["\u{1}", "_x", "material-0", "ok"]
            .map(String::from)
            .to_vec();
        let mut w = Vec::new();
        let got = ids(&names, &vec![m; 4], &mut w);
        assert_eq!(got, ["material-0x", "material-1", "material-0", "ok"]);
        assert_eq!(w.len(), 2);
        assert!(
            w[0].contains(r#""\u0001""#) && w[0].contains("U+0001"),
            "{w:?}"
        );
    }
}
