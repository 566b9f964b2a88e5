//! The Mitsuba 3 writer: one XML scene, every triangle object as an OBJ file beside it.
//!
//! Conventions: Mitsuba's `lookat` keeps a right-handed picture as photonscope draws it,
//! and `fov_axis` "y" takes photonscope's vertical field of view as it is. Diffuse and
//! mirror surfaces are wrapped in `twosided` (photonscope's surfaces are two-sided);
//! point lights give `intensity = Φ/(4π)`, area lights are rectangles with their radiance.

use super::{Exported, Shape};
use glam::Vec3;
use photonscope_core::light::Light;
use photonscope_core::material::{Material, Rgb};
use std::fmt::Write;

fn rgb(name: &str, c: Rgb) -> String {
    format!("<rgb name=\"{name}\" value=\"{}, {}, {}\"/>", c.x, c.y, c.z)
}

fn v3(v: Vec3) -> String {
    format!("{}, {}, {}", v.x, v.y, v.z)
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn bsdf(id: &str, m: &Material) -> String {
    let id = esc(id);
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

/// The XML text, the side files (name, bytes) and the warnings.
pub fn write(ex: &Exported, stem: &str) -> super::Written {
    let warnings = ex.common_warnings();
    let mut side = Vec::new();
    let r = &ex.settings.render;
    let mut s = String::new();
    let _ = writeln!(s, "<?xml version=\"1.0\" encoding=\"utf-8\"?>");
    let _ = writeln!(
        s,
        "<!-- {}: exported by photonscope for Mitsuba 3 -->",
        esc(&ex.scene.path.display().to_string())
    );
    let _ = writeln!(s, "<scene version=\"3.0.0\">");
    let _ = writeln!(
        s,
        "  <integrator type=\"path\"><integer name=\"max_depth\" value=\"{}\"/></integrator>",
        r.max_depth
    );
    s.push_str(&sensor(ex));
    for (name, m) in ex.scene.material_names.iter().zip(&ex.scene.materials) {
        s.push_str(&bsdf(name, m));
    }
    for l in &ex.scene.lights {
        s.push_str(&light(l));
    }
    for (i, o) in ex.objects.iter().enumerate() {
        let id = esc(&ex.scene.material_names[o.material]);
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
                side.push((file.clone(), obj(p, n.as_ref())));
                let _ = writeln!(
                    s,
                    "  <shape type=\"obj\"><string name=\"filename\" value=\"{}\"/><boolean name=\"face_normals\" value=\"{}\"/><ref id=\"{id}\"/></shape>",
                    esc(&file),
                    n.is_none()
                );
            }
        }
    }
    let _ = writeln!(s, "</scene>");
    (s, side, warnings)
}
