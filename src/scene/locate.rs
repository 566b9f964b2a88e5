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

/// Splits `a.b[3].c` into segments.
pub fn parse_path(path: &str) -> Vec<Segment> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let mut rest = part;
        if let Some(i) = rest.find('[') {
            if i > 0 {
                out.push(Segment::Key(rest[..i].to_string()));
            }
            rest = &rest[i..];
            while let Some(stripped) = rest.strip_prefix('[') {
                let end = stripped.find(']').unwrap_or(stripped.len());
                if let Ok(n) = stripped[..end].parse() {
                    out.push(Segment::Index(n));
                }
                rest = stripped.get(end + 1..).unwrap_or("");
            }
        } else if !rest.is_empty() {
            out.push(Segment::Key(rest.to_string()));
        }
    }
    out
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
                        b'u' => self.i += 4,
                        b'n' => out.push(b'\n'),
                        b't' => out.push(b'\t'),
                        other => out.push(other),
                    }
                }
                other => out.push(other),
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
    fn finds_nested_fields() {
        let src = "{\n  \"a\": {\"x\": [1, 2]},\n  \"objects\": [\n    {\"type\": \"s\"},\n    {\"radius\": -1}\n  ]\n}";
        let off = locate(src, &parse_path("objects[1].radius")).unwrap();
        assert_eq!(line_col(src, off), (5, 16));
        let off = locate(src, &parse_path("objects[1].missing")).unwrap();
        assert_eq!(line_col(src, off), (5, 5));
        let off = locate(src, &parse_path("a.x[1]")).unwrap();
        assert_eq!(&src[off..off + 1], "2");
    }
}
