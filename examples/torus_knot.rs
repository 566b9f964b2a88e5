//! Writes scenes/torus-knot.obj, the mesh of scenes/mesh.json: a (2, 3) torus knot
//! swept by a circular tube, 600 × 24 segments = 28,800 triangles, with a vertex normal
//! per vertex (`vn`, faces `v//vn`) so that photonscope shades the tube smoothly. The
//! normals are exact, not averaged from the faces: a tube of constant radius swept along
//! a curve has, at each point, the normal that points straight away from the curve.
//!
//! Run with `cargo run --release --example torus_knot`; `-- ALONG AROUND FILE` makes
//! other sizes (`-- 2084 24 /tmp/knot100k.obj` has 100,032 triangles).

use glam::Vec3;
use std::f32::consts::TAU;
use std::fmt::Write;

fn knot(t: f32) -> Vec3 {
    // The (p, q) = (2, 3) torus knot on a torus of radii 2 and 1.
    let (p, q) = (2.0, 3.0);
    let r = 2.0 + (q * t).cos();
    Vec3::new(r * (p * t).cos(), r * (p * t).sin(), -(q * t).sin())
}

fn main() -> std::io::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let along: usize = args.first().and_then(|a| a.parse().ok()).unwrap_or(600);
    let around: usize = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(24);
    let file = args
        .get(2)
        .cloned()
        .unwrap_or_else(|| "scenes/torus-knot.obj".into());
    let tube = 0.38f32;
    let mut obj =
        String::from("# (2,3) torus knot, written by photonscope's examples/torus_knot.rs\n");
    for i in 0..along {
        let t = TAU * i as f32 / along as f32;
        let c = knot(t);
        let tangent = (knot(t + 1e-3) - knot(t - 1e-3)).normalize();
        let side = tangent.cross(Vec3::Z).normalize();
        let up = side.cross(tangent);
        for j in 0..around {
            let a = TAU * j as f32 / around as f32;
            let n = side * a.cos() + up * a.sin();
            let v = c + n * tube;
            let _ = writeln!(obj, "v {:.5} {:.5} {:.5}", v.x, v.y, v.z);
            let _ = writeln!(obj, "vn {:.5} {:.5} {:.5}", n.x, n.y, n.z);
        }
    }
    let idx = |i: usize, j: usize| (i % along) * around + (j % around) + 1;
    for i in 0..along {
        for j in 0..around {
            let (a, b, c, d) = (idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1));
            let _ = writeln!(
                obj,
                "f {a}//{a} {b}//{b} {c}//{c}\nf {a}//{a} {c}//{c} {d}//{d}"
            );
        }
    }
    std::fs::write(file, obj)
}
