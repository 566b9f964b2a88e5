//! Finds where a field sits in a JSON source text, so that errors found after parsing
//! (a negative radius, an unknown material name) can still name the line and column.
//!
//! `serde_json` reports positions only for syntax and type errors; its `Value` keeps
//! none. This is a minimal JSON scanner that walks the text along a field path
//! (`objects[3].radius`) and returns the byte offset of the value it names, or of the
//! deepest enclosing value that exists.

/// One step of a field path.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Segment {
    /// A key of an object.
    Key(String),
    /// An index into an array.
    Index(usize),
}

/// Splits `a.b[3].c` into segments. A key that is not a plain name (one holding `.`,
/// `[`, quotes, spaces or control characters) is written as a JSON string in brackets,
/// `materials["a.b"]`, as `join_key` makes it.
pub fn parse_path(path: &str) -> Vec<Segment> {
    let mut out = Vec::new();
    let b = path.as_bytes();
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'.' => i += 1,
            b'[' if b.get(i + 1) == Some(&b'"') => {
                // A quoted key: a JSON string up to its closing quote, then `]`.
                let mut j = i + 2;
                while j < b.len() && b[j] != b'"' {
                    j += if b[j] == b'\\' { 2 } else { 1 };
                }
                let lit = path.get(i + 1..(j + 1).min(path.len())).unwrap_or("");
                out.push(Segment::Key(serde_json::from_str(lit).unwrap_or_default()));
                i = j + 2;
            }
            b'[' => {
                let end = path[i..].find(']').map_or(path.len(), |e| i + e);
                if let Ok(n) = path[i + 1..end].parse() {
                    out.push(Segment::Index(n));
                }
                i = end + 1;
            }
            _ => {
                let end = path[i..].find(['.', '[']).map_or(path.len(), |e| i + e);
                out.push(Segment::Key(path[i..end].to_string()));
                i = end;
            }
        }
    }
    out
}

/// `path.key`, or `path["key"]` when the key is not a plain name, so that every field
/// path names exactly one field and prints no control character.
pub fn join_key(path: &str, key: &str) -> String {
    let plain = is_plain(key);
    if plain && path.is_empty() {
        key.to_string()
    } else if plain {
        format!("{path}.{key}")
    } else {
        format!("{path}[{}]", quoted(key))
    }
}

/// A name that needs no quotes in a message: letters, digits, `_` and `-` only.
fn is_plain(name: &str) -> bool {
    !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_alphanumeric() || c == '_' || c == '-')
}

/// A name taken from a file (a material's), for a message: as it is when plain, else as
/// a JSON string literal ([`quoted`]), so that a message shows where the name ends and
/// never holds a control character from it.
pub fn shown_name(name: &str) -> String {
    if is_plain(name) {
        name.to_string()
    } else {
        quoted(name)
    }
}

/// `s` as a JSON string literal: quoted, with control characters escaped, so a
/// message can never hold a raw newline or terminal escape taken from a file.
pub fn quoted(s: &str) -> String {
    // JSON escapes only U+0000..U+001F; DEL and the C1 controls (found by the fuzz
    // tests) are escaped here too.
    serde_json::to_string(s)
        .unwrap_or_default()
        .chars()
        .map(|c| {
            if c.is_control() {
                format!("\\u{:04x}", c as u32)
            } else {
                c.to_string()
            }
        })
        .collect()
}

/// The text of the value starting at byte `offset`, as written in the file (at most
/// 40 characters, with control characters escaped).
pub fn written_at(source: &str, offset: usize) -> String {
    let rest = source.get(offset..).unwrap_or("");
    let end = if rest.starts_with('"') {
        let mut s = Scan {
            b: rest.as_bytes(),
            i: 0,
        };
        s.string().map_or(rest.len(), |_| s.i)
    } else {
        rest.find([',', '}', ']', ' ', '\t', '\n', '\r'])
            .unwrap_or(rest.len())
    };
    let text = &rest[..end];
    let short: String = text.chars().take(40).collect();
    let short = if short.len() < text.len() {
        format!("{short}...")
    } else {
        short
    };
    short.escape_debug().to_string().replace("\\\"", "\"")
}

/// The first key that repeats a key of the same object: its byte offset and the field
/// path of the object holding it. The source must be valid JSON (serde_json checked
/// it, including its nesting limit of 128, which bounds this scanner's recursion).
pub fn duplicate_key(source: &str) -> Option<(usize, String)> {
    let mut s = Scan {
        b: source.as_bytes(),
        i: 0,
    };
    s.ws();
    s.duplicates("")
}

/// 1-based line and column of byte `offset` in `source`.
pub fn line_col(source: &str, offset: usize) -> (usize, usize) {
    let before = &source[..offset.min(source.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// Byte offset of the value at `path` in `source` (or of its deepest existing parent).
pub fn locate(source: &str, path: &[Segment]) -> Option<usize> {
    let mut s = Scan {
        b: source.as_bytes(),
        i: 0,
    };
    s.ws();
    s.find(path)
}

struct Scan<'a> {
    b: &'a [u8],
    i: usize,
}

impl Scan<'_> {
    fn peek(&self) -> Option<u8> {
        self.b.get(self.i).copied()
    }

    fn ws(&mut self) {
        while matches!(self.peek(), Some(b' ' | b'\t' | b'\n' | b'\r')) {
            self.i += 1;
        }
    }

    fn eat(&mut self, c: u8) -> Option<()> {
        self.ws();
        (self.peek()? == c).then(|| self.i += 1)
    }

    fn string(&mut self) -> Option<String> {
        self.eat(b'"')?;
        let mut out = Vec::new();
        loop {
            let c = self.peek()?;
            self.i += 1;
            match c {
                b'"' => return String::from_utf8(out).ok(),
                b'\\' => {
                    let e = self.peek()?;
                    self.i += 1;
                    match e {
                        b'u' => {
                            let c = self.unicode_escape()?;
                            out.extend_from_slice(c.encode_utf8(&mut [0; 4]).as_bytes());
                        }
                        b'n' => out.push(b'\n'),
                        b't' => out.push(b'\t'),
                        b'r' => out.push(b'\r'),
                        b'b' => out.push(8),
                        b'f' => out.push(12),
                        other => out.push(other),
                    }
                }
                other => out.push(other),
            }
        }
    }

    fn hex4(&mut self) -> Option<u32> {
        let h = std::str::from_utf8(self.b.get(self.i..self.i + 4)?).ok()?;
        self.i += 4;
        u32::from_str_radix(h, 16).ok()
    }

    /// After `\\u`: the character, joining a UTF-16 surrogate pair as JSON does.
    fn unicode_escape(&mut self) -> Option<char> {
        let hi = self.hex4()?;
        if (0xD800..0xDC00).contains(&hi) && self.b.get(self.i..self.i + 2) == Some(b"\\u") {
            self.i += 2;
            let lo = self.hex4()?;
            return char::from_u32(
                0x10000 + ((hi - 0xD800) << 10) + (lo.wrapping_sub(0xDC00) & 0x3FF),
            );
        }
        Some(char::from_u32(hi).unwrap_or('\u{FFFD}'))
    }

    /// Walks the value here, returning the first repeated key of an object.
    fn duplicates(&mut self, path: &str) -> Option<(usize, String)> {
        self.ws();
        match self.peek()? {
            b'{' => {
                self.i += 1;
                self.ws();
                if self.peek()? == b'}' {
                    self.i += 1;
                    return None;
                }
                let mut seen = std::collections::HashSet::new();
                loop {
                    self.ws();
                    let at = self.i;
                    let k = self.string()?;
                    if !seen.insert(k.clone()) {
                        return Some((at, join_key(path, &k)));
                    }
                    self.eat(b':')?;
                    if let Some(d) = self.duplicates(&join_key(path, &k)) {
                        return Some(d);
                    }
                    self.ws();
                    match self.peek()? {
                        b',' => self.i += 1,
                        _ => {
                            self.i += 1;
                            return None;
                        }
                    }
                }
            }
            b'[' => {
                self.i += 1;
                self.ws();
                if self.peek()? == b']' {
                    self.i += 1;
                    return None;
                }
                let mut n = 0;
                loop {
                    if let Some(d) = self.duplicates(&format!("{path}[{n}]")) {
                        return Some(d);
                    }
                    n += 1;
                    self.ws();
                    match self.peek()? {
                        b',' => self.i += 1,
                        _ => {
                            self.i += 1;
                            return None;
                        }
                    }
                }
            }
            _ => {
                self.skip_value();
                None
            }
        }
    }

    fn skip_value(&mut self) -> Option<()> {
        self.ws();
        match self.peek()? {
            b'"' => self.string().map(|_| ()),
            b'{' => {
                self.i += 1;
                self.ws();
                if self.peek()? == b'}' {
                    self.i += 1;
                    return Some(());
                }
                loop {
                    self.string()?;
                    self.eat(b':')?;
                    self.skip_value()?;
                    self.ws();
                    match self.peek()? {
                        b',' => self.i += 1,
                        b'}' => {
                            self.i += 1;
                            return Some(());
                        }
                        _ => return None,
                    }
                }
            }
            b'[' => {
                self.i += 1;
                self.ws();
                if self.peek()? == b']' {
                    self.i += 1;
                    return Some(());
                }
                loop {
                    self.skip_value()?;
                    self.ws();
                    match self.peek()? {
                        b',' => self.i += 1,
                        b']' => {
                            self.i += 1;
                            return Some(());
                        }
                        _ => return None,
                    }
                }
            }
            _ => {
                while matches!(self.peek(), Some(c) if !matches!(c, b',' | b'}' | b']' | b' ' | b'\t' | b'\n' | b'\r'))
                {
                    self.i += 1;
                }
                Some(())
            }
        }
    }

    /// At the start of a value: follow `path` into it.
    fn find(&mut self, path: &[Segment]) -> Option<usize> {
        self.ws();
        let start = self.i;
        let Some((first, rest)) = path.split_first() else {
            return Some(start);
        };
        let found = match first {
            Segment::Key(k) => self.find_key(k, rest),
            Segment::Index(n) => self.find_index(*n, rest),
        };
        Some(found.unwrap_or(start))
    }

    fn find_key(&mut self, key: &str, rest: &[Segment]) -> Option<usize> {
        self.eat(b'{')?;
        self.ws();
        if self.peek()? == b'}' {
            return None;
        }
        loop {
            let k = self.string()?;
            self.eat(b':')?;
            if k == key {
                return self.find(rest);
            }
            self.skip_value()?;
            self.ws();
            match self.peek()? {
                b',' => self.i += 1,
                _ => return None,
            }
        }
    }

    fn find_index(&mut self, n: usize, rest: &[Segment]) -> Option<usize> {
        self.eat(b'[')?;
        for _ in 0..n {
            self.skip_value()?;
            self.ws();
            match self.peek()? {
                b',' => self.i += 1,
                _ => return None,
            }
        }
        self.find(rest)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_shown_plain_or_quoted() {
        assert_eq!(shown_name("floor_2-b"), "floor_2-b");
        assert_eq!(shown_name("a b"), r#""a b""#);
        assert_eq!(shown_name("x\n\u{1b}\"y"), r#""x\n\u001b\"y""#);
        assert_eq!(shown_name(""), r#""""#);
    }

    #[test]
    fn finds_nested_fields() {
        let src = "{\n  \"a\": {\"x\": [1, 2]},\n  \"objects\": [\n    {\"type\": \"s\"},\n    {\"radius\": -1}\n  ]\n}";
        let off = locate(src, &parse_path("objects[1].radius")).unwrap();
        assert_eq!(line_col(src, off), (5, 16));
        let off = locate(src, &parse_path("objects[1].missing")).unwrap();
        assert_eq!(line_col(src, off), (5, 5));
        let off = locate(src, &parse_path("a.x[1]")).unwrap();
        assert_eq!(&src[off..off + 1], "2");
    }

    #[test]
    fn quoted_keys_and_escapes() {
        assert_eq!(join_key("materials", "a.b"), "materials[\"a.b\"]");
        assert_eq!(join_key("materials", "red"), "materials.red");
        assert_eq!(join_key("m", "x\ny"), "m[\"x\\ny\"]");
        assert_eq!(quoted("r\u{7f}\u{85}"), "\"r\\u007f\\u0085\"");
        assert_eq!(
            parse_path("materials[\"a.b[1]\"].albedo[2]"),
            vec![
                Segment::Key("materials".into()),
                Segment::Key("a.b[1]".into()),
                Segment::Key("albedo".into()),
                Segment::Index(2)
            ]
        );
        let src = "{\"m\": {\"a.b\": {\"\\u0072adius\": 1e-50}}}";
        let off = locate(src, &parse_path(&join_key(&join_key("m", "a.b"), "radius"))).unwrap();
        assert_eq!(written_at(src, off), "1e-50");
        assert_eq!(line_col("", 0), (1, 1));
    }

    #[test]
    fn finds_the_second_of_two_keys() {
        let src = "{\"a\": 1, \"b\": {\"x\": 1, \"\\u0078\": 2}, \"a\": 3}";
        let (off, path) = duplicate_key(src).unwrap();
        assert_eq!(path, "b.x");
        assert_eq!(&src[off..off + 3], "\"\\u");
        assert_eq!(duplicate_key("{\"a\": [{\"b\": 1}, {\"b\": 2}]}"), None);
    }
}
