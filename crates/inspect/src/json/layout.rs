//! The dumps' JSON layout as a serde_json [`Formatter`]: a typed model is written
//! straight to the file, one element at a time, in the layout of [`super::to_text`]
//! (two-space indentation, lists of scalars on one line, each element of a list of
//! records on a line of its own, a record longer than [`LONG_RECORD`] laid out over
//! several lines). A dump of a million pixels so never holds a million values.

use serde::Serialize;
use serde_json::ser::{CharEscape, CompactFormatter, Formatter};
use std::io::{self, Write};

/// A record whose compact form is longer than this is laid out over several lines.
pub const LONG_RECORD: usize = 240;

/// Writes `value` followed by a newline, in the dumps' layout.
pub fn write_model<T: Serialize + ?Sized>(w: &mut dyn Write, value: &T) -> io::Result<()> {
    let mut ser = serde_json::Serializer::with_formatter(&mut *w, Layout::default());
    value.serialize(&mut ser).map_err(io::Error::other)?;
    w.write_all(b"\n")
}

/// What a list laid out over lines holds, known from its first element.
#[derive(PartialEq)]
enum Kind {
    /// No element yet.
    Pending,
    /// Scalars: the list is one line.
    Scalars,
    /// Records or lists: one element per line.
    Records,
}

/// An object or a list laid out over lines.
enum Frame {
    Object { indent: usize, fields: bool },
    Array { indent: usize, kind: Kind },
}

/// One element of a list of records, written compactly into a buffer until it ends,
/// then laid out whole.
struct Element {
    buf: Vec<u8>,
    depth: usize,
    indent: usize,
}

/// The formatter: the frames laid out over lines, and the element being buffered.
#[derive(Default)]
struct Layout {
    stack: Vec<Frame>,
    element: Option<Element>,
}

fn pad<W: ?Sized + Write>(w: &mut W, indent: usize) -> io::Result<()> {
    for _ in 0..indent {
        w.write_all(b"  ")?;
    }
    Ok(())
}

/// Runs `$e` with `$o` bound to the buffered element if there is one, else to `$w`.
macro_rules! to {
    ($self:ident, $w:ident, |$o:ident| $e:expr) => {
        match $self.element.as_mut() {
            Some(el) => {
                let $o = &mut el.buf;
                $e
            }
            None => {
                let $o = $w;
                $e
            }
        }
    };
}

/// A scalar writer that first lets the layout place the value.
macro_rules! scalar {
    ($($name:ident: $t:ty),*) => {$(
        fn $name<W: ?Sized + Write>(&mut self, w: &mut W, v: $t) -> io::Result<()> {
            self.before_value(w, false)?;
            to!(self, w, |o| CompactFormatter.$name(o, v))
        }
    )*};
}

impl Layout {
    /// The indentation of a container that starts now outside an element.
    fn new_indent(&self) -> usize {
        match self.stack.last() {
            Some(Frame::Object { indent, .. }) => indent + 1,
            _ => 0,
        }
    }

    /// Places a value that starts now: the first element decides its list's layout,
    /// and a container inside a list is buffered as one element.
    fn before_value<W: ?Sized + Write>(&mut self, w: &mut W, container: bool) -> io::Result<()> {
        if self.element.is_some() {
            return Ok(());
        }
        if let Some(Frame::Array { indent, kind }) = self.stack.last_mut() {
            let indent = *indent;
            if *kind == Kind::Pending {
                if container {
                    *kind = Kind::Records;
                    w.write_all(b"[\n")?;
                    pad(w, indent + 1)?;
                } else {
                    *kind = Kind::Scalars;
                    w.write_all(b"[")?;
                }
            }
            if container {
                self.element = Some(Element {
                    buf: Vec::new(),
                    depth: 0,
                    indent: indent + 1,
                });
            }
        }
        Ok(())
    }

    /// Ends a container inside the buffered element; the element's own end writes it.
    fn close_in_element<W: ?Sized + Write>(&mut self, w: &mut W) -> io::Result<bool> {
        let Some(el) = self.element.as_mut() else {
            return Ok(false);
        };
        el.depth -= 1;
        if el.depth > 0 {
            return Ok(true);
        }
        let el = self.element.take().unwrap_or_else(|| unreachable!());
        if el.buf.len() <= LONG_RECORD {
            w.write_all(&el.buf)?;
        } else {
            // A long record: laid out over lines, as `to_text` lays out a long element.
            let v: serde_json::Value = serde_json::from_slice(&el.buf).map_err(io::Error::other)?;
            let mut s = String::new();
            super::write_value(&mut s, &v, el.indent);
            w.write_all(s.as_bytes())?;
        }
        Ok(true)
    }

    fn open_in_element(&mut self, bracket: &[u8]) -> bool {
        match self.element.as_mut() {
            Some(el) => {
                el.buf.extend_from_slice(bracket);
                el.depth += 1;
                true
            }
            None => false,
        }
    }
}

impl Formatter for Layout {
    scalar!(write_bool: bool, write_i8: i8, write_i16: i16, write_i32: i32, write_i64: i64,
        write_i128: i128, write_u8: u8, write_u16: u16, write_u32: u32, write_u64: u64,
        write_u128: u128, write_f32: f32, write_f64: f64);

    fn write_null<W: ?Sized + Write>(&mut self, w: &mut W) -> io::Result<()> {
        self.before_value(w, false)?;
        to!(self, w, |o| o.write_all(b"null"))
    }

    fn write_number_str<W: ?Sized + Write>(&mut self, w: &mut W, v: &str) -> io::Result<()> {
        self.before_value(w, false)?;
        to!(self, w, |o| o.write_all(v.as_bytes()))
    }

    fn begin_string<W: ?Sized + Write>(&mut self, w: &mut W) -> io::Result<()> {
        self.before_value(w, false)?;
        to!(self, w, |o| o.write_all(b"\""))
    }

    fn end_string<W: ?Sized + Write>(&mut self, w: &mut W) -> io::Result<()> {
        to!(self, w, |o| o.write_all(b"\""))
    }

    fn write_string_fragment<W: ?Sized + Write>(&mut self, w: &mut W, s: &str) -> io::Result<()> {
        to!(self, w, |o| o.write_all(s.as_bytes()))
    }

    fn write_char_escape<W: ?Sized + Write>(&mut self, w: &mut W, c: CharEscape) -> io::Result<()> {
        to!(self, w, |o| CompactFormatter.write_char_escape(o, c))
    }

    fn write_raw_fragment<W: ?Sized + Write>(&mut self, w: &mut W, s: &str) -> io::Result<()> {
        self.before_value(w, false)?;
        to!(self, w, |o| o.write_all(s.as_bytes()))
    }

    fn begin_array<W: ?Sized + Write>(&mut self, w: &mut W) -> io::Result<()> {
        self.before_value(w, true)?;
        if !self.open_in_element(b"[") {
            let indent = self.new_indent();
            self.stack.push(Frame::Array {
                indent,
                kind: Kind::Pending,
            });
        }
        Ok(())
    }

    fn end_array<W: ?Sized + Write>(&mut self, w: &mut W) -> io::Result<()> {
        if let Some(el) = self.element.as_mut() {
            el.buf.push(b']');
            return self.close_in_element(w).map(|_| ());
        }
        match self.stack.pop() {
            Some(Frame::Array { indent, kind }) => match kind {
                Kind::Pending => w.write_all(b"[]"),
                Kind::Scalars => w.write_all(b"]"),
                Kind::Records => {
                    w.write_all(b"\n")?;
                    pad(w, indent)?;
                    w.write_all(b"]")
                }
            },
            _ => Err(io::Error::other("the JSON layout lost its place")),
        }
    }

    fn begin_array_value<W: ?Sized + Write>(&mut self, w: &mut W, first: bool) -> io::Result<()> {
        if let Some(el) = self.element.as_mut() {
            return CompactFormatter.begin_array_value(&mut el.buf, first);
        }
        if first {
            return Ok(());
        }
        match self.stack.last() {
            Some(Frame::Array {
                kind: Kind::Records,
                indent,
            }) => {
                w.write_all(b",\n")?;
                pad(w, indent + 1)
            }
            _ => w.write_all(b", "),
        }
    }

    fn end_array_value<W: ?Sized + Write>(&mut self, _: &mut W) -> io::Result<()> {
        Ok(())
    }

    fn begin_object<W: ?Sized + Write>(&mut self, w: &mut W) -> io::Result<()> {
        self.before_value(w, true)?;
        if !self.open_in_element(b"{") {
            let indent = self.new_indent();
            self.stack.push(Frame::Object {
                indent,
                fields: false,
            });
        }
        Ok(())
    }

    fn end_object<W: ?Sized + Write>(&mut self, w: &mut W) -> io::Result<()> {
        if let Some(el) = self.element.as_mut() {
            el.buf.push(b'}');
            return self.close_in_element(w).map(|_| ());
        }
        match self.stack.pop() {
            Some(Frame::Object { fields: false, .. }) => w.write_all(b"{}"),
            Some(Frame::Object { indent, .. }) => {
                w.write_all(b"\n")?;
                pad(w, indent)?;
                w.write_all(b"}")
            }
            _ => Err(io::Error::other("the JSON layout lost its place")),
        }
    }

    fn begin_object_key<W: ?Sized + Write>(&mut self, w: &mut W, first: bool) -> io::Result<()> {
        if let Some(el) = self.element.as_mut() {
            return CompactFormatter.begin_object_key(&mut el.buf, first);
        }
        if let Some(Frame::Object { indent, fields }) = self.stack.last_mut() {
            w.write_all(if *fields { b",\n" } else { b"{\n" })?;
            *fields = true;
            let indent = *indent;
            pad(w, indent + 1)?;
        }
        Ok(())
    }

    fn end_object_key<W: ?Sized + Write>(&mut self, _: &mut W) -> io::Result<()> {
        Ok(())
    }

    fn begin_object_value<W: ?Sized + Write>(&mut self, w: &mut W) -> io::Result<()> {
        match self.element.as_mut() {
            Some(el) => el.buf.write_all(b":"),
            None => w.write_all(b": "),
        }
    }

    fn end_object_value<W: ?Sized + Write>(&mut self, _: &mut W) -> io::Result<()> {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::{num, obj, to_text};
    use super::*;
    use serde_json::Value;

    fn written(v: &impl Serialize) -> String {
        let mut out = Vec::new();
        write_model(&mut out, v).unwrap();
        String::from_utf8(out).unwrap()
    }

    #[test]
    fn a_value_is_laid_out_as_to_text_lays_it_out() {
        let long: Vec<Value> = (0..60).map(|i| num(i as f64 / 7.0)).collect();
        let v = obj([
            ("a", Value::from(vec![1, 2])),
            (
                "b",
                Value::Array(vec![obj([("x", num(0.5))]), Value::from(vec![1.5, -2.0])]),
            ),
            ("c", Value::Array(vec![])),
            ("d", obj([("e", Value::from("f \"quoted\"\n"))])),
            ("e", obj([])),
            (
                "f",
                Value::Array(vec![obj([("long", Value::Array(long.clone()))]), obj([])]),
            ),
            ("g", Value::Array(long)),
            (
                "h",
                obj([("i", obj([("j", Value::Null), ("k", Value::from(true))]))]),
            ),
        ]);
        assert_eq!(written(&v), to_text(&v));
        assert_eq!(written(&Value::from(3)), "3\n");
        assert_eq!(written(&Value::Array(vec![])), "[]\n");
    }

    #[test]
    fn a_listing_streams_the_same_text() {
        #[derive(Serialize)]
        struct File<'a> {
            n: u32,
            rows: super::super::Listing<'a, [u32; 2]>,
            values: super::super::Listing<'a, u32>,
        }
        let f = File {
            n: 3,
            rows: super::super::Listing::new((0..3).map(|i| [i, 5])),
            values: super::super::Listing::new(0..4),
        };
        let expected = obj([
            ("n", Value::from(3)),
            ("rows", serde_json::json!([[0, 5], [1, 5], [2, 5]])),
            ("values", serde_json::json!([0, 1, 2, 3])),
        ]);
        assert_eq!(written(&f), to_text(&expected));
        // A listing is made once: writing it again is an error, never an empty list.
        assert!(serde_json::to_string(&f.rows).is_err());
    }
}
