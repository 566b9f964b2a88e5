//! The world of a scene file: camera, materials, lights and objects.

use super::*;

impl Ctx<'_> {
    /// The camera; its image size and samples per pixel are settings, read with the
    /// others (crates/core/src/load/settings.rs).
    pub(super) fn camera(&self, m: &Map<String, Value>) -> Result<Camera> {
        let p = "camera";
        let eye = self.vec3(self.get(m, p, "eye")?, "camera.eye")?;
        let look_at = self.vec3(self.get(m, p, "look_at")?, "camera.look_at")?;
        let up = self.opt(m, p, "up", Vec3::Y, |v, p| self.vec3(v, p))?;
        let fov = self.opt(m, p, "fov_deg", 40.0, |v, p| self.positive(v, p))?;
        if fov >= 180.0 {
            return Err(self.err(
                "camera.fov_deg",
                format!(
                    "must be below 180 degrees, got {}",
                    self.written("camera.fov_deg")
                ),
            ));
        }
        if look_at == eye {
            return Err(self.err("camera.look_at", "must differ from camera.eye"));
        }
        if (look_at - eye).try_normalize().is_none() {
            return Err(self.err(
                "camera.look_at",
                "is too close to (or too far from) camera.eye to give a view direction",
            ));
        }
        let camera = Camera::new(eye, look_at, up, fov).ok_or_else(|| {
            self.err(
                "camera.up",
                "must be non-zero and not parallel to the view direction",
            )
        })?;
        Ok(camera)
    }

    pub(super) fn material(&self, v: &Value, path: &str) -> Result<Material> {
        let m = self.object(
            v,
            path,
            "a material",
            &[
                "type",
                "albedo",
                "ambient",
                "reflectance",
                "ior",
                "tint",
                "roughness",
            ],
        )?;
        let kind = self.kind(m, path, &["diffuse", "mirror", "glass", "glossy"])?;
        let allowed: &[&str] = match kind {
            "diffuse" => &["type", "albedo", "ambient"],
            "mirror" => &["type", "reflectance"],
            "glossy" => &["type", "albedo", "roughness"],
            _ => &["type", "ior", "tint"],
        };
        self.object(v, path, &format!("a {kind} material"), allowed)?;
        Ok(match kind {
            "diffuse" => Material::Diffuse {
                albedo: self.opt(m, path, "albedo", Rgb::splat(0.8), |v, p| {
                    self.color(v, p, Some(1.0))
                })?,
                ambient: self.opt(m, path, "ambient", Rgb::ZERO, |v, p| self.color(v, p, None))?,
            },
            "mirror" => Material::Mirror {
                reflectance: self.opt(m, path, "reflectance", Rgb::ONE, |v, p| {
                    self.color(v, p, Some(1.0))
                })?,
            },
            "glossy" => Material::Glossy {
                albedo: self.opt(m, path, "albedo", Rgb::splat(0.8), |v, p| {
                    self.color(v, p, Some(1.0))
                })?,
                roughness: self.opt(m, path, "roughness", 0.3, |v, p| {
                    let r = self.number(v, p)?;
                    if (0.01..=1.0).contains(&r) {
                        Ok(r)
                    } else {
                        Err(self.err(p, format!("must lie in [0.01, 1], got {}", self.written(p))))
                    }
                })?,
            },
            _ => Material::Glass {
                ior: self.opt(m, path, "ior", 1.5, |v, p| {
                    let ior = self.positive_at_most(
                        v,
                        p,
                        MAX_IOR,
                        "denser media than any real one turn the Fresnel terms into NaN",
                    )?;
                    if ior < 1.0 / MAX_IOR {
                        return Err(self.err(
                            p,
                            format!(
                                "must be at least 1/{MAX_IOR} = {}, got {}",
                                1.0 / MAX_IOR,
                                self.written(p)
                            ),
                        ));
                    }
                    Ok(ior)
                })?,
                tint: self.opt(m, path, "tint", Rgb::ONE, |v, p| {
                    self.color(v, p, Some(1.0))
                })?,
            },
        })
    }

    pub(super) fn light(&self, v: &Value, path: &str) -> Result<Light> {
        let m = self.object(
            v,
            path,
            "a light",
            &[
                "type", "position", "power", "corner", "edge_u", "edge_v", "radiance",
            ],
        )?;
        let kind = self.kind(m, path, &["point", "area"])?;
        if kind == "point" {
            self.object(v, path, "a point light", &["type", "position", "power"])?;
            Ok(Light::Point {
                position: self.vec3(self.get(m, path, "position")?, &join(path, "position"))?,
                power: self.opt(m, path, "power", Rgb::splat(100.0), |v, p| {
                    self.color(v, p, None)
                })?,
            })
        } else {
            self.object(
                v,
                path,
                "an area light",
                &["type", "corner", "edge_u", "edge_v", "radiance"],
            )?;
            let l = Light::Area {
                corner: self.vec3(self.get(m, path, "corner")?, &join(path, "corner"))?,
                edge_u: self.vec3(self.get(m, path, "edge_u")?, &join(path, "edge_u"))?,
                edge_v: self.vec3(self.get(m, path, "edge_v")?, &join(path, "edge_v"))?,
                radiance: self.opt(m, path, "radiance", Rgb::ONE, |v, p| self.color(v, p, None))?,
            };
            if !(l.area() > 0.0) || !l.normal().is_finite() {
                return Err(self.err(
                    &join(path, "edge_v"),
                    "the edges must be non-zero and not parallel (the light has no area)",
                ));
            }
            Ok(l)
        }
    }

    pub(super) fn materials(
        &self,
        top: &Map<String, Value>,
    ) -> Result<(Vec<Material>, Vec<String>)> {
        let mats = self.get(top, "", "materials")?;
        let mats = mats.as_object().ok_or_else(|| {
            self.err("materials", "expected an object mapping names to materials")
        })?;
        let mut names: Vec<String> = mats.keys().cloned().collect();
        names.sort();
        let mut materials = Vec::new();
        for name in &names {
            materials.push(self.material(&mats[name], &join("materials", name))?);
        }
        Ok((materials, names))
    }

    pub(super) fn lights(&self, top: &Map<String, Value>) -> Result<Vec<Light>> {
        let lights_v = self.get(top, "", "lights")?;
        let lights_a = lights_v
            .as_array()
            .ok_or_else(|| self.err("lights", "expected a list of lights"))?;
        if lights_a.is_empty() {
            return Err(self.err("lights", "the scene has no lights"));
        }
        let mut lights = Vec::new();
        for (i, l) in lights_a.iter().enumerate() {
            let p = format!("lights[{i}]");
            let light = self.light(l, &p)?;
            // Derived: the power Φ = L A π of an area light can overflow although L and
            // the edges are finite; photons would then carry infinite power.
            let power = light.power();
            if !power.is_finite() {
                let field = if matches!(light, Light::Area { .. }) {
                    "radiance"
                } else {
                    "power"
                };
                return Err(self.err(
                    &join(&p, field),
                    format!("the light's power (radiance × area × π) is {power}, not a finite 32-bit number; lower the radiance or the edges"),
                ));
            }
            lights.push(light);
        }
        let total: Vec3 = lights.iter().map(|l| l.power()).sum();
        if !total.is_finite() {
            return Err(self.err(
                "lights",
                "the lights' total power overflows a 32-bit number",
            ));
        }
        if total.max_element() <= 0.0 {
            return Err(self.err("lights", "the lights emit no power"));
        }
        Ok(lights)
    }

    pub(super) fn objects(
        &self,
        top: &Map<String, Value>,
        materials: &[Material],
        names: &[String],
    ) -> Result<Parts> {
        let objs = self.get(top, "", "objects")?;
        let objs = objs
            .as_array()
            .ok_or_else(|| self.err("objects", "expected a list of objects"))?;
        let mut parts = Parts::default();
        for (i, o) in objs.iter().enumerate() {
            let p = format!("objects[{i}]");
            let built = self.object_def(o, &p, names)?;
            let tag = Tag {
                object: i as u32,
                material: built.material,
            };
            let specular = materials[built.material as usize].is_specular();
            let mut bounds = Aabb::EMPTY;
            let mut count = 0;
            let mut sphere_target = None;
            let first = parts.shapes.len();
            parts
                .normals
                .extend(built.normals.iter().map(|&(k, n)| (first + k, n)));
            for s in built.shapes {
                bounds = bounds.union(s.bounds());
                if let Shape::Sphere(sp) = s {
                    sphere_target = Some((sp.c, sp.r));
                }
                parts.shapes.push((s, tag));
                count += 1;
            }
            if count > 0 && !bounds.diagonal().is_finite() {
                return Err(self.err(
                    &p,
                    "the object's size overflows a 32-bit number (coordinates or radius near 3.4e38)",
                ));
            }
            if let Some(pl) = built.plane {
                parts.planes.push((pl, tag));
                count += 1;
                if specular {
                    parts.specular_targets.push(SpecularTarget {
                        object: i as u32,
                        shape: TargetShape::Plane {
                            point: pl.point,
                            normal: pl.n,
                        },
                    });
                }
            } else if specular {
                let (center, radius) = sphere_target.unwrap_or_else(|| {
                    let c = bounds.center();
                    (
                        c,
                        built
                            .vertices
                            .iter()
                            .map(|v| (*v - c).length())
                            .fold(0.0, f32::max),
                    )
                });
                parts.specular_targets.push(SpecularTarget {
                    object: i as u32,
                    shape: TargetShape::Sphere {
                        center,
                        // A little slack so rounding never leaves a silhouette outside the cone.
                        radius: radius * 1.0001,
                    },
                });
            }
            parts.objects.push(ObjectInfo {
                kind: built.kind,
                material: built.material,
                primitives: count,
            });
        }
        Ok(parts)
    }

    /// The scene's diagonal, which sizes the default gather radii: finite, and large
    /// enough that 1% of it is a usable radius, or an error naming what to set.
    pub(super) fn scene_size(&self, scene: &Scene, top: &Map<String, Value>) -> Result<f32> {
        let diag = scene.bounds().diagonal();
        if !diag.is_finite() {
            return Err(self.err(
                "objects",
                format!("the scene's bounding box (objects, lights and eye) has a diagonal of {diag}, which overflows a 32-bit number; bring the coordinates closer to the origin"),
            ));
        }
        let given = |k: &str| {
            top.get("photons")
                .and_then(|p| p.as_object())
                .is_some_and(|p| p.contains_key(k))
        };
        let tiny = ["radius", "caustic-radius"].into_iter().any(|flag| {
            crate::settings_table::setting(flag)
                .and_then(|s| s.default_value(diag))
                .is_some_and(
                    |v| !matches!(v, crate::settings_table::SettingValue::Real(r) if r.is_normal()),
                )
        });
        for key in ["max_radius", "caustic_max_radius"] {
            if tiny && !given(key) {
                let at = if top.contains_key("photons") {
                    "photons"
                } else {
                    ""
                };
                return Err(self.err(
                    at,
                    format!("photons.{key} is needed: its default is a fraction of the scene's size, but the objects, lights and eye span {diag} (only planes, with the light at the eye?); give photons.{key} in scene units"),
                ));
            }
        }
        Ok(diag)
    }

    pub(super) fn object_def(&self, v: &Value, path: &str, names: &[String]) -> Result<Built> {
        let m = self.object(
            v,
            path,
            "an object",
            &[
                "type",
                "material",
                "center",
                "radius",
                "point",
                "normal",
                "vertices",
                "obj",
                "scale",
                "translate",
            ],
        )?;
        let kind = self.kind(m, path, &["sphere", "plane", "triangle", "quad", "mesh"])?;
        let (kind, allowed): (&'static str, &[&str]) = match kind {
            "sphere" => ("sphere", &["type", "material", "center", "radius"]),
            "plane" => ("plane", &["type", "material", "point", "normal"]),
            "triangle" => ("triangle", &["type", "material", "vertices"]),
            "quad" => ("quad", &["type", "material", "vertices"]),
            _ => ("mesh", &["type", "material", "obj", "scale", "translate"]),
        };
        self.object(v, path, &format!("a {kind}"), allowed)?;
        let material = self.material_ref(m, path, names)?;
        let mut built = Built {
            kind,
            material,
            shapes: Vec::new(),
            normals: Vec::new(),
            plane: None,
            vertices: Vec::new(),
        };
        match kind {
            "sphere" => self.sphere(m, path, &mut built)?,
            "plane" => self.plane(m, path, &mut built)?,
            "triangle" | "quad" => self.polygon(m, path, &mut built)?,
            _ => self.mesh(m, path, &mut built)?,
        }
        Ok(built)
    }

    /// The index of the material an object names.
    pub(super) fn material_ref(
        &self,
        m: &Map<String, Value>,
        path: &str,
        names: &[String],
    ) -> Result<u32> {
        let mp = join(path, "material");
        let mname = self.string(self.get(m, path, "material")?, &mp)?;
        let index = names.iter().position(|n| n == mname).ok_or_else(|| {
            let known = if names.is_empty() {
                "none are defined".to_string()
            } else {
                names
                    .iter()
                    .map(|n| quoted(n))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            self.err(
                &mp,
                format!(
                    "unknown material {}; defined materials: {known}",
                    quoted(mname)
                ),
            )
        })?;
        Ok(index as u32)
    }

    pub(super) fn sphere(
        &self,
        m: &Map<String, Value>,
        path: &str,
        built: &mut Built,
    ) -> Result<()> {
        let c = self.vec3(self.get(m, path, "center")?, &join(path, "center"))?;
        let r = self.positive(self.get(m, path, "radius")?, &join(path, "radius"))?;
        built.shapes.push(Shape::Sphere(Sphere { c, r }));
        Ok(())
    }

    pub(super) fn plane(
        &self,
        m: &Map<String, Value>,
        path: &str,
        built: &mut Built,
    ) -> Result<()> {
        let point = self.vec3(self.get(m, path, "point")?, &join(path, "point"))?;
        let np = join(path, "normal");
        let n = self.vec3(self.get(m, path, "normal")?, &np)?;
        let n = n
            .try_normalize()
            .ok_or_else(|| self.err(&np, "must not have zero length"))?;
        built.plane = Some(Plane { point, n });
        Ok(())
    }

    pub(super) fn polygon(
        &self,
        m: &Map<String, Value>,
        path: &str,
        built: &mut Built,
    ) -> Result<()> {
        let kind = built.kind;
        let want = if kind == "triangle" { 3 } else { 4 };
        let vp = join(path, "vertices");
        let vs = self.get(m, path, "vertices")?;
        let vs = vs
            .as_array()
            .filter(|a| a.len() == want)
            .ok_or_else(|| self.err(&vp, format!("expected a list of {want} points")))?;
        let mut pts = Vec::new();
        for (i, x) in vs.iter().enumerate() {
            pts.push(self.vec3(x, &format!("{vp}[{i}]"))?);
        }
        let tris: &[[usize; 3]] = if want == 3 {
            &[[0, 1, 2]]
        } else {
            &[[0, 1, 2], [0, 2, 3]]
        };
        for t in tris {
            let tri = Triangle::new(pts[t[0]], pts[t[1]], pts[t[2]]).ok_or_else(|| {
                self.err(
                    &vp,
                    format!("the {kind} has no area (its points are collinear or repeated)"),
                )
            })?;
            built.shapes.push(Shape::Triangle(tri));
        }
        built.vertices = pts;
        Ok(())
    }

    pub(super) fn mesh(&self, m: &Map<String, Value>, path: &str, built: &mut Built) -> Result<()> {
        let op = join(path, "obj");
        let rel = self.string(self.get(m, path, "obj")?, &op)?;
        let scale = self.opt(m, path, "scale", 1.0, |v, p| self.positive(v, p))?;
        let translate = self.opt(m, path, "translate", Vec3::ZERO, |v, p| self.vec3(v, p))?;
        let file = self.file.parent().unwrap_or(Path::new("")).join(rel);
        let tris = load_obj_limited(&file, self.obj_limit).map_err(|e| match e {
            Error::Input(m) => self.err(&op, m),
            other => other,
        })?;
        for (corners, normals) in tris.iter() {
            let [a, b, c] = corners.map(|v| v * scale + translate);
            if let Some(t) = Triangle::new(a, b, c) {
                // A uniform scale and a translation leave the normals as they are.
                if let Some(n) = normals {
                    built.normals.push((built.shapes.len(), n));
                }
                built.shapes.push(Shape::Triangle(t));
                built.vertices.extend([a, b, c]);
            }
        }
        if built.shapes.is_empty() {
            return Err(self.err(
                &op,
                format!("{} holds no triangle with area", shown_path(&file)),
            ));
        }
        Ok(())
    }
}
