//! The value readers of the scene loader: each one checks a JSON value and names the
//! file, line, column and field when it is wrong.

use super::*;

impl Ctx<'_> {
    pub(super) fn err(&self, path: &str, msg: impl Display) -> Error {
        let off = locate(self.source, &parse_path(path)).unwrap_or(0);
        let (line, col) = line_col(self.source, off);
        let field = if path.is_empty() { "(top level)" } else { path };
        Error::input(format!(
            "{}:{line}:{col}: {field}: {msg}",
            shown_path(self.file)
        ))
    }

    /// The value at `path` as the file writes it.
    pub(super) fn written(&self, path: &str) -> String {
        written_at(
            self.source,
            locate(self.source, &parse_path(path)).unwrap_or(0),
        )
    }

    /// The root value, after JSON syntax and a check for repeated keys.
    pub(super) fn syntax(&self) -> Result<Value> {
        let root: Value = serde_json::from_str(self.source).map_err(|e| {
            let msg = e.to_string();
            let msg = msg.split(" at line ").next().unwrap_or(&msg).to_string();
            // serde_json counts columns from 1 but says 0 before the first character.
            Error::input(format!(
                "{}:{}:{}: invalid JSON: {msg}",
                shown_path(self.file),
                e.line().max(1),
                e.column().max(1)
            ))
        })?;
        if let Some((off, path)) = duplicate_key(self.source) {
            let (line, col) = line_col(self.source, off);
            let first = locate(self.source, &parse_path(&path)).unwrap_or(0);
            let (l0, c0) = line_col(self.source, first);
            return Err(Error::input(format!(
                "{}:{line}:{col}: {path}: repeats a key already given at line {l0}, column {c0}; each key may appear once",
                shown_path(self.file)
            )));
        }
        Ok(root)
    }

    pub(super) fn object<'v>(
        &self,
        v: &'v Value,
        path: &str,
        what: &str,
        allowed: &[&str],
    ) -> Result<&'v Map<String, Value>> {
        let m = v.as_object().ok_or_else(|| {
            self.err(
                path,
                format!("expected an object for {what}, found {}", kind_of(v)),
            )
        })?;
        for k in m.keys() {
            if !allowed.contains(&k.as_str()) {
                return Err(self.err(
                    &join(path, k),
                    format!(
                        "unknown field {} in {what}; expected one of: {}",
                        quoted(k),
                        allowed.join(", ")
                    ),
                ));
            }
        }
        Ok(m)
    }

    pub(super) fn get<'v>(
        &self,
        m: &'v Map<String, Value>,
        path: &str,
        key: &str,
    ) -> Result<&'v Value> {
        m.get(key)
            .ok_or_else(|| self.err(path, format!("missing required field `{key}`")))
    }

    pub(super) fn number(&self, v: &Value, path: &str) -> Result<f32> {
        let x = v
            .as_f64()
            .ok_or_else(|| self.err(path, format!("expected a number, found {}", kind_of(v))))?;
        let f = x as f32;
        if !f.is_finite() {
            return Err(self.err(
                path,
                format!(
                    "{} is too large for a 32-bit number (at most 3.4e38)",
                    self.written(path)
                ),
            ));
        }
        Ok(f)
    }

    pub(super) fn positive(&self, v: &Value, path: &str) -> Result<f32> {
        let x = self.number(v, path)?;
        if x > 0.0 && x.is_normal() {
            Ok(x)
        } else if v.as_f64().is_some_and(|x| x > 0.0) {
            Err(self.err(
                path,
                format!(
                    "must be positive, got {}, which is too small for a 32-bit number (below 1.2e-38)",
                    self.written(path)
                ),
            ))
        } else {
            Err(self.err(
                path,
                format!("must be positive, got {}", self.written(path)),
            ))
        }
    }

    /// A positive number no larger than `max`.
    pub(super) fn positive_at_most(
        &self,
        v: &Value,
        path: &str,
        max: f32,
        why: &str,
    ) -> Result<f32> {
        let x = self.positive(v, path)?;
        if x <= max {
            Ok(x)
        } else {
            Err(self.err(
                path,
                format!("must be at most {max} ({why}), got {}", self.written(path)),
            ))
        }
    }

    pub(super) fn uint(&self, v: &Value, path: &str, min: u64, max: u64) -> Result<u64> {
        let n = v.as_u64().ok_or_else(|| {
            self.err(
                path,
                format!(
                    "expected a whole number from {min} to {max}, found {}",
                    self.written(path)
                ),
            )
        })?;
        if n < min || n > max {
            return Err(self.err(
                path,
                format!("must be from {min} to {max}, got {}", self.written(path)),
            ));
        }
        Ok(n)
    }

    pub(super) fn string<'v>(&self, v: &'v Value, path: &str) -> Result<&'v str> {
        v.as_str()
            .ok_or_else(|| self.err(path, format!("expected a string, found {}", kind_of(v))))
    }

    pub(super) fn vec3(&self, v: &Value, path: &str) -> Result<Vec3> {
        let a = v.as_array().filter(|a| a.len() == 3).ok_or_else(|| {
            self.err(
                path,
                format!("expected a list of 3 numbers, found {}", kind_of(v)),
            )
        })?;
        Ok(Vec3::new(
            self.number(&a[0], &format!("{path}[0]"))?,
            self.number(&a[1], &format!("{path}[1]"))?,
            self.number(&a[2], &format!("{path}[2]"))?,
        ))
    }

    /// A non-negative RGB triple, at most `max` per channel when given.
    pub(super) fn color(&self, v: &Value, path: &str, max: Option<f32>) -> Result<Rgb> {
        let c = self.vec3(v, path)?;
        for (i, x) in c.to_array().into_iter().enumerate() {
            if x < 0.0 {
                let p = format!("{path}[{i}]");
                return Err(self.err(
                    &p,
                    format!("must not be negative, got {}", self.written(&p)),
                ));
            }
            if let Some(m) = max {
                if x > m {
                    let p = format!("{path}[{i}]");
                    return Err(self.err(
                        &p,
                        format!("must be at most {m} (a surface cannot reflect more than it receives), got {}", self.written(&p)),
                    ));
                }
            }
        }
        Ok(c)
    }

    pub(super) fn opt<T>(
        &self,
        m: &Map<String, Value>,
        path: &str,
        key: &str,
        default: T,
        f: impl Fn(&Value, &str) -> Result<T>,
    ) -> Result<T> {
        match m.get(key) {
            Some(v) => f(v, &join(path, key)),
            None => Ok(default),
        }
    }

    pub(super) fn kind<'v>(
        &self,
        m: &'v Map<String, Value>,
        path: &str,
        allowed: &[&str],
    ) -> Result<&'v str> {
        let t = self.string(self.get(m, path, "type")?, &join(path, "type"))?;
        if allowed.contains(&t) {
            Ok(t)
        } else {
            Err(self.err(
                &join(path, "type"),
                format!(
                    "unknown type {}; expected one of: {}",
                    quoted(t),
                    allowed.join(", ")
                ),
            ))
        }
    }
}
