//! Field-by-field comparison of a stage's recorded JSON with a new run's, by the rules
//! of tolerances.rs. The fields of one column (the same path with other indices, such
//! as every pixel's `global.estimate[i][c]`) are reported together: how many differ, how
//! many lie beyond their tolerance, and the one furthest beyond it.

use super::report::{FieldReport, Verdict};
use super::rounding::last_digit;
use super::tolerances::{Context, Rule, Step};
use serde_json::Value;
use std::collections::HashMap;

/// A column's tally while the files are walked.
struct Column {
    path_shape: String,
    total: usize,
    differing: usize,
    beyond: usize,
    unjudged: usize,
    /// The element reported: the furthest beyond (ratio |Δ| / tolerance; infinite for an
    /// exact field that differs), or the first that differs.
    worst: Option<Worst>,
}

struct Worst {
    ratio: f64,
    path: String,
    recorded: Value,
    new: Value,
    tolerance: Option<f64>,
    rule: String,
}

/// The comparison of one file.
pub struct FileComparison {
    /// One report per column with a difference, in the order first met.
    pub fields: Vec<FieldReport>,
    /// Values compared that are the same in both runs.
    pub identical: usize,
}

/// Numbers in `v` (the count of numbers a check compares, for Bonferroni's k).
pub fn numbers_in(v: &Value) -> usize {
    match v {
        Value::Number(_) => 1,
        Value::Array(a) => a.iter().map(numbers_in).sum(),
        Value::Object(o) => o.values().map(numbers_in).sum(),
        _ => 0,
    }
}

fn leaves(v: &Value) -> usize {
    match v {
        Value::Array(a) => a.iter().map(leaves).sum::<usize>().max(1),
        Value::Object(o) => o.values().map(leaves).sum::<usize>().max(1),
        _ => 1,
    }
}

fn shown(path: &[Step]) -> String {
    let mut s = String::new();
    for step in path {
        match step {
            Step::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(k);
            }
            Step::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

fn shape(path: &[Step]) -> String {
    let mut s = String::new();
    for step in path {
        match step {
            Step::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(k);
            }
            Step::Index(_) => s.push_str("[i]"),
        }
    }
    s
}

struct Walk<'c> {
    ctx: &'c Context<'c>,
    k: f64,
    columns: Vec<Column>,
    index: HashMap<String, usize>,
    identical: usize,
}

impl Walk<'_> {
    fn column(&mut self, path: &[Step]) -> &mut Column {
        let key = shape(path);
        let i = match self.index.get(&key) {
            Some(&i) => i,
            None => {
                self.columns.push(Column {
                    path_shape: key.clone(),
                    total: 0,
                    differing: 0,
                    beyond: 0,
                    unjudged: 0,
                    worst: None,
                });
                self.index.insert(key, self.columns.len() - 1);
                self.columns.len() - 1
            }
        };
        &mut self.columns[i]
    }

    /// Records one field that differs.
    fn differ(&mut self, path: &[Step], a: &Value, b: &Value, ab: Option<(f64, f64)>) {
        let rule = self.ctx.rule(path, ab);
        let k = self.k;
        let (ratio, tolerance, text, verdict) = match &rule {
            Rule::Exact(why) => (
                f64::INFINITY,
                None,
                format!("exact: {why}"),
                Verdict::Beyond,
            ),
            Rule::Unjudged(why) => (0.0, None, format!("not judged: {why}"), Verdict::Unjudged),
            Rule::Noise { sigma, why } => match ab {
                Some((x, y)) => {
                    let tol = k * sigma + last_digit(x, y);
                    let d = (x - y).abs();
                    let ratio = if tol > 0.0 { d / tol } else { f64::INFINITY };
                    let v = if d <= tol {
                        Verdict::Within
                    } else {
                        Verdict::Beyond
                    };
                    (ratio, Some(tol), format!("k·σ, σ = {why}"), v)
                }
                None => (
                    f64::INFINITY,
                    None,
                    "its shape differs (a list's length or an object's keys)".into(),
                    Verdict::Beyond,
                ),
            },
        };
        let c = self.column(path);
        c.total += 1;
        c.differing += 1;
        match verdict {
            Verdict::Beyond => c.beyond += 1,
            Verdict::Unjudged => c.unjudged += 1,
            _ => {}
        }
        let replace = match &c.worst {
            None => true,
            Some(w) => ratio > w.ratio,
        };
        if replace {
            c.worst = Some(Worst {
                ratio,
                path: shown(path),
                recorded: a.clone(),
                new: b.clone(),
                tolerance,
                rule: text,
            });
        }
    }

    fn same(&mut self, path: &[Step], n: usize) {
        self.identical += n;
        self.column(path).total += n;
    }

    fn walk<'v>(&mut self, path: &mut Vec<Step<'v>>, a: &'v Value, b: &'v Value) {
        if a == b {
            let n = leaves(a);
            self.same(path, n);
            return;
        }
        match (a, b) {
            (Value::Object(x), Value::Object(y)) => {
                let same_keys = x.len() == y.len() && x.keys().all(|k| y.contains_key(k));
                if !same_keys {
                    let keys = |o: &serde_json::Map<String, Value>| {
                        Value::from(o.keys().cloned().collect::<Vec<_>>().join(", "))
                    };
                    self.differ(path, &keys(x), &keys(y), None);
                    return;
                }
                for (k, va) in x {
                    path.push(Step::Key(k));
                    self.walk(path, va, &y[k]);
                    path.pop();
                }
            }
            (Value::Array(x), Value::Array(y)) => {
                if x.len() != y.len() {
                    let len = |n: usize| Value::from(format!("{n} elements"));
                    self.differ(path, &len(x.len()), &len(y.len()), None);
                    return;
                }
                for (i, (va, vb)) in x.iter().zip(y).enumerate() {
                    path.push(Step::Index(i));
                    self.walk(path, va, vb);
                    path.pop();
                }
            }
            (Value::Number(x), Value::Number(y)) => {
                let ab = x.as_f64().zip(y.as_f64());
                self.differ(path, a, b, ab);
            }
            _ => self.differ(path, a, b, None),
        }
    }
}

/// Compares `old` with `new` (one stage file of each run) with tolerance k σ.
pub fn compare(ctx: &Context, k: f64) -> FileComparison {
    let mut w = Walk {
        ctx,
        k,
        columns: Vec::new(),
        index: HashMap::new(),
        identical: 0,
    };
    w.walk(&mut Vec::new(), ctx.old, ctx.new);
    let file = ctx.file.to_string();
    let fields = w
        .columns
        .into_iter()
        .filter(|c| c.differing > 0)
        .map(|c| {
            let worst = c
                .worst
                .expect("a column that differs has an element that does");
            let verdict = if c.beyond > 0 {
                Verdict::Beyond
            } else if c.unjudged == c.differing {
                Verdict::Unjudged
            } else {
                Verdict::Within
            };
            FieldReport {
                file: file.clone(),
                path: worst.path,
                column: (c.total > 1).then_some(c.path_shape),
                recorded: worst.recorded,
                new: worst.new,
                tolerance: worst.tolerance,
                rule: worst.rule,
                compared: c.total,
                differing: c.differing,
                beyond: c.beyond,
                verdict,
            }
        })
        .collect();
    FileComparison {
        fields,
        identical: w.identical,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ctx<'a>(old: &'a Value, new: &'a Value) -> Context<'a> {
        Context {
            file: "gather.json",
            old,
            new,
            photons_identical: false,
            same_seed: true,
        }
    }

    #[test]
    fn a_column_reports_its_element_furthest_beyond() {
        let old = serde_json::json!({"width": 2, "global": {"found": [100, 100], "estimate": [[1.0, 1.0, 1.0], [1.0, 1.0, 1.0]]}});
        let new = serde_json::json!({"width": 2, "global": {"found": [100, 100], "estimate": [[1.05, 1.0, 1.0], [3.0, 1.0, 1.0]]}});
        let c = compare(&ctx(&old, &new), 3.0);
        assert_eq!(c.fields.len(), 1);
        let f = &c.fields[0];
        assert_eq!(f.path, "global.estimate[1][0]");
        assert_eq!(f.column.as_deref(), Some("global.estimate[i][i]"));
        assert_eq!((f.compared, f.differing, f.beyond), (6, 2, 1));
        assert_eq!(f.verdict, Verdict::Beyond);
        // σ = 3 / √100 = 0.3, k σ = 0.9, plus one unit of the sixth digit.
        assert!((f.tolerance.unwrap() - 0.90001).abs() < 1e-9);
        // width, the two counts, and the four channels that did not move.
        assert_eq!(c.identical, 1 + 2 + 4);
    }

    #[test]
    fn an_exact_field_that_differs_is_beyond() {
        let old = serde_json::json!({"width": 2});
        let new = serde_json::json!({"width": 3});
        let c = compare(&ctx(&old, &new), 5.0);
        assert_eq!(c.fields[0].verdict, Verdict::Beyond);
        assert_eq!(c.fields[0].column, None);
    }
}
