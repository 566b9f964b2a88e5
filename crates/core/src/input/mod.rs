//! Every file photonscope takes, read one way: scene files, OBJ meshes, `dump
//! --reference`, check's images and photon maps all open their file through
//! [`InputFile::open`].
//!
//! - **Regular files only.** The path's metadata is read before the file is opened: a
//!   FIFO, a device such as /dev/zero, a socket or a folder is refused without being
//!   opened (opening a FIFO blocks until a writer comes). The file is then opened with
//!   `O_NONBLOCK`, so that one swapped for a FIFO in between cannot block either, and the
//!   opened file's own metadata is checked again: what is read is a regular file.
//! - **The size first.** Its size is known before a byte is read, and each format checks
//!   it against its header (a PFM's width × height) or a stated limit before reading:
//!   nothing is allocated for a tail the header does not announce.
//! - **Ctrl-C and SIGTERM** stop every read within a chunk of [`CHUNK`] bytes (or a line
//!   of a streamed file): the read ends with [`Error::Interrupted`].
//! - **One message shape.** Missing, unreadable, a symlink loop, not a regular file, too
//!   large: an input error (exit code 2) that names the file, `FILE: cannot read the WHAT:
//!   REASON`.
//!
//! Streamed formats (photon maps) read line by line through [`Lines`], which skips a UTF-8
//! byte-order mark, bounds the length of a line and locates a byte that is not UTF-8 by
//! line and column. [`shown_path`] and [`shown_value`] print a path or a value taken
//! from a file with its control characters escaped (and a value cut short).

pub mod locate;
pub mod pnm;

use crate::error::{Error, Result};
use std::fs::File;
use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};

/// Bytes read between two looks at the Ctrl-C flag.
pub const CHUNK: usize = 1 << 20;

/// The UTF-8 byte-order mark that some Windows editors write first; every text format
/// skips it, and positions count from the character after it.
pub const BOM: &[u8] = b"\xEF\xBB\xBF";

/// Characters of a value from a file that a message quotes; a longer value is cut, and
/// the message says its length.
pub const SHOWN_CHARS: usize = 80;

/// A path for a message, with control characters escaped.
pub fn shown_path(path: &Path) -> String {
    path.display().to_string().escape_debug().to_string()
}

/// A value taken from a file, for a message: in backquotes, control and other
/// unprintable characters escaped (`\u{1b}`, `\n`), cut to [`SHOWN_CHARS`] characters
/// with its length said (`` `aaaa…` (20000000 characters) ``).
pub fn shown_value(s: &str) -> String {
    let mut out = String::from("`");
    for (n, c) in s.chars().enumerate() {
        if n == SHOWN_CHARS {
            out.push_str("…`");
            out.push_str(&format!(" ({} characters)", s.chars().count()));
            return out;
        }
        match c {
            '"' | '\'' | '\\' => out.push(c),
            c => out.extend(c.escape_debug()),
        }
    }
    out.push('`');
    out
}

/// A regular file opened for reading, its size known before a byte is read.
#[derive(Debug)]
pub struct InputFile {
    file: File,
    path: PathBuf,
    what: &'static str,
    len: u64,
}

/// What a path that is not a regular file is, in a few words.
fn not_regular(meta: &std::fs::Metadata) -> Option<&'static str> {
    let t = meta.file_type();
    if t.is_file() {
        return None;
    }
    if t.is_dir() {
        return Some("a folder");
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return Some("a FIFO (named pipe)");
        }
        if t.is_char_device() {
            return Some("a character device");
        }
        if t.is_block_device() {
            return Some("a block device");
        }
        if t.is_socket() {
            return Some("a socket");
        }
    }
    Some("not a file")
}

#[cfg(unix)]
fn open_without_blocking(path: &Path) -> std::io::Result<File> {
    use std::os::unix::fs::OpenOptionsExt;
    std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK | libc::O_NOCTTY)
        .open(path)
}

#[cfg(not(unix))]
fn open_without_blocking(path: &Path) -> std::io::Result<File> {
    File::open(path)
}

impl InputFile {
    /// Opens the regular file at `path`, which is a `what` ("scene file", "image"),
    /// or says why not (exit code 2, naming the file).
    pub fn open(path: &Path, what: &'static str) -> Result<InputFile> {
        let fail =
            |why: String| Error::input(format!("{}: cannot read {what}: {why}", shown_path(path)));
        let kind = |meta: &std::fs::Metadata| {
            match not_regular(meta) {
            Some(k) => Err(fail(format!(
                "it is {k}, not a regular file (only regular files are read, so that a read can neither hang nor grow without bound)"
            ))),
            None => Ok(()),
        }
        };
        let meta = std::fs::metadata(path).map_err(|e| fail(e.to_string()))?;
        kind(&meta)?;
        let file = open_without_blocking(path).map_err(|e| fail(e.to_string()))?;
        // The file opened may not be the one looked at (a rename in between).
        let meta = file.metadata().map_err(|e| fail(e.to_string()))?;
        kind(&meta)?;
        Ok(InputFile {
            file,
            path: path.to_path_buf(),
            what,
            len: meta.len(),
        })
    }

    /// The file's size in bytes when it was opened.
    pub fn len(&self) -> u64 {
        self.len
    }

    /// Whether the file was empty when it was opened.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The path it was opened by.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The path for a message.
    pub fn shown(&self) -> String {
        shown_path(&self.path)
    }

    /// An input error about this file: `FILE: why`.
    pub fn refuse(&self, why: impl std::fmt::Display) -> Error {
        Error::input(format!("{}: {why}", self.shown()))
    }

    /// An error for a failed read: [`Error::Interrupted`] after Ctrl-C, otherwise an
    /// input error naming the file.
    pub fn read_error(&self, e: std::io::Error) -> Error {
        if crate::interrupt::requested() {
            Error::Interrupted
        } else {
            self.refuse(format!("cannot read {}: {e}", self.what))
        }
    }

    /// Refuses a file over `limit` bytes (`flag` says how to raise the limit, after
    /// the sentence).
    pub fn check_limit(&self, limit: u64, flag: &str) -> Result<()> {
        if self.len > limit {
            return Err(self.too_big(self.len, limit, flag));
        }
        Ok(())
    }

    fn too_big(&self, n: u64, limit: u64, flag: &str) -> Error {
        self.refuse(format!(
            "the {} is {n} bytes, more than the limit of {limit} bytes{flag}",
            self.what
        ))
    }

    /// Room for `n` bytes, or an input error (never an allocation abort).
    fn room(&self, buf: &mut Vec<u8>, n: u64) -> Result<()> {
        let extra = usize::try_from(n).unwrap_or(usize::MAX);
        buf.try_reserve_exact(extra).map_err(|_| {
            self.refuse(format!(
                "the {} needs {n} bytes of memory to be read, more than can be allocated",
                self.what
            ))
        })
    }

    /// Reads into `buf` until it holds `upto` bytes or the file ends, a chunk at a time,
    /// stopping at Ctrl-C.
    pub fn fill(&mut self, buf: &mut Vec<u8>, upto: u64) -> Result<()> {
        self.fill_with(buf, upto, true)
    }

    /// The first `n` bytes of the file (or all of it), after which the next read starts
    /// from the beginning again: a sample to estimate what reading the whole will take.
    pub fn sample(&mut self, n: u64) -> Result<Vec<u8>> {
        use std::io::Seek;
        let mut head = Vec::new();
        self.fill_with(&mut head, n, false)?;
        self.file.rewind().map_err(|e| self.read_error(e))?;
        Ok(head)
    }

    fn fill_with(&mut self, buf: &mut Vec<u8>, upto: u64, pause: bool) -> Result<()> {
        let want = upto.saturating_sub(buf.len() as u64);
        self.room(buf, want.min(self.len.saturating_add(1)))?;
        while (buf.len() as u64) < upto {
            crate::interrupt::check()?;
            let step = (upto - buf.len() as u64).min(CHUNK as u64);
            let got = (&mut self.file)
                .take(step)
                .read_to_end(buf)
                .map_err(|e| self.read_error(e))?;
            if pause {
                crate::interrupt::pause_at(&format!("read:{}", self.what));
            }
            if got == 0 {
                break;
            }
        }
        crate::interrupt::check()
    }

    /// The whole file, at most `limit` bytes (`flag` as for [`InputFile::check_limit`]);
    /// its size is checked before a byte is read, and again after (a file that grew).
    pub fn read_all(mut self, limit: u64, flag: &str) -> Result<Vec<u8>> {
        self.check_limit(limit, flag)?;
        let mut out = Vec::new();
        self.room(&mut out, self.len)?;
        self.fill(&mut out, limit.saturating_add(1))?;
        if out.len() as u64 > limit {
            return Err(self.too_big(out.len() as u64, limit, flag));
        }
        Ok(out)
    }

    /// The file's lines, read as they are needed; a line may hold at most `max_line`
    /// bytes.
    pub fn lines(self, max_line: usize) -> Lines {
        Lines {
            source: ErrorSource::of(&self),
            reader: BufReader::with_capacity(1 << 16, self.file),
            buf: Vec::new(),
            number: 0,
            max_line,
        }
    }
}

/// What a reader's errors name: the file and what it is.
#[derive(Clone, Debug)]
pub struct ErrorSource {
    path: PathBuf,
    what: &'static str,
}

impl ErrorSource {
    /// What errors about `file` name.
    pub fn of(file: &InputFile) -> Self {
        ErrorSource {
            path: file.path.clone(),
            what: file.what,
        }
    }

    /// An input error about the file: `FILE: why`.
    pub fn refuse(&self, why: impl std::fmt::Display) -> Error {
        Error::input(format!("{}: {why}", shown_path(&self.path)))
    }

    /// An input error at a place in the file: `FILE:LINE:COL: why`.
    pub fn at(&self, line: usize, col: usize, why: impl std::fmt::Display) -> Error {
        Error::input(format!("{}:{line}:{col}: {why}", shown_path(&self.path)))
    }

    /// As [`InputFile::read_error`].
    pub fn read_error(&self, e: std::io::Error) -> Error {
        if crate::interrupt::requested() {
            Error::Interrupted
        } else {
            self.refuse(format!("cannot read {}: {e}", self.what))
        }
    }
}

/// A reader for decoders (PNG, OpenEXR) that looks at the Ctrl-C flag before each read:
/// once it is set, every read fails, and the decoder's error becomes
/// [`Error::Interrupted`] through [`InputFile::read_error`] or a check of
/// [`crate::interrupt::requested`].
#[derive(Debug)]
pub struct Watched<R>(R);

impl<R> Watched<R> {
    /// `inner`, watched.
    pub fn new(inner: R) -> Self {
        Watched(inner)
    }
}

fn stopped() -> std::io::Result<()> {
    if crate::interrupt::requested() {
        return Err(std::io::Error::other("interrupted"));
    }
    Ok(())
}

impl<R: Read> Read for Watched<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        stopped()?;
        let n = buf.len().min(CHUNK);
        self.0.read(&mut buf[..n])
    }
}

impl<R: BufRead> BufRead for Watched<R> {
    fn fill_buf(&mut self) -> std::io::Result<&[u8]> {
        stopped()?;
        self.0.fill_buf()
    }

    fn consume(&mut self, amt: usize) {
        self.0.consume(amt)
    }
}

impl<R: std::io::Seek> std::io::Seek for Watched<R> {
    fn seek(&mut self, pos: std::io::SeekFrom) -> std::io::Result<u64> {
        self.0.seek(pos)
    }
}

/// A file's lines, one at a time (see [`InputFile::lines`]): numbered from 1, without
/// their line ending (`\n` or `\r\n`), the first without a byte-order mark, each
/// checked to be UTF-8.
#[derive(Debug)]
pub struct Lines {
    source: ErrorSource,
    reader: BufReader<File>,
    buf: Vec<u8>,
    number: usize,
    max_line: usize,
}

impl Lines {
    /// What errors name.
    pub fn source(&self) -> &ErrorSource {
        &self.source
    }

    /// The next line and its number, `None` at the end of the file; an input error for
    /// a line longer than the limit or not UTF-8 (at its line and column),
    /// [`Error::Interrupted`] at Ctrl-C.
    pub fn next_line(&mut self) -> Result<Option<(usize, &str)>> {
        if self.number.is_multiple_of(1024) {
            crate::interrupt::check()?;
        }
        self.buf.clear();
        let limit = self.max_line as u64 + 1;
        let got = (&mut self.reader)
            .take(limit)
            .read_until(b'\n', &mut self.buf)
            .map_err(|e| self.source.read_error(e))?;
        if got == 0 {
            return Ok(None);
        }
        self.number += 1;
        let n = self.number;
        if n == 1024 {
            crate::interrupt::pause_at(&format!("read:{}", self.source.what));
        }
        if self.buf.last() == Some(&b'\n') {
            self.buf.pop();
            if self.buf.last() == Some(&b'\r') {
                self.buf.pop();
            }
        } else if got as u64 == limit {
            return Err(self.source.at(
                n,
                1,
                format!(
                    "the line is longer than {} bytes, the limit for one line of a {}",
                    self.max_line, self.source.what
                ),
            ));
        }
        let start = if n == 1 && self.buf.starts_with(BOM) {
            BOM.len()
        } else {
            0
        };
        let line = &self.buf[start..];
        match std::str::from_utf8(line) {
            Ok(s) => Ok(Some((n, s))),
            Err(e) => {
                let ok = e.valid_up_to();
                let col = std::str::from_utf8(&line[..ok]).map_or(1, |s| s.chars().count() + 1);
                Err(self.source.at(
                    n,
                    col,
                    format!("byte 0x{:02x} is not UTF-8 (text must be UTF-8)", line[ok]),
                ))
            }
        }
    }
}

/// The 1-based column of byte `offset` in `line`, counted in characters.
pub fn column(line: &str, offset: usize) -> usize {
    line.get(..offset.min(line.len()))
        .map_or(1, |s| s.chars().count() + 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_shown_value_is_escaped_and_cut_with_its_length() {
        assert_eq!(shown_value("global"), "`global`");
        assert_eq!(shown_value("a\u{1b}[2Jb\r\n"), "`a\\u{1b}[2Jb\\r\\n`");
        let long = "x".repeat(100_000);
        let s = shown_value(&long);
        assert!(s.len() < 120, "{s}");
        assert!(s.ends_with("…` (100000 characters)"), "{s}");
    }

    #[test]
    fn lines_skip_a_bom_strip_crlf_and_locate_bad_utf8() {
        let dir = std::env::temp_dir().join(format!("photonscope-input-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("l.txt");
        std::fs::write(&p, b"\xEF\xBB\xBFa,b\r\n\nxy\xffz\n").unwrap();
        let mut l = InputFile::open(&p, "test file").unwrap().lines(100);
        assert_eq!(l.next_line().unwrap(), Some((1, "a,b")));
        assert_eq!(l.next_line().unwrap(), Some((2, "")));
        let e = l.next_line().unwrap_err().to_string();
        assert!(
            e.ends_with("l.txt:3:3: byte 0xff is not UTF-8 (text must be UTF-8)"),
            "{e}"
        );
        std::fs::write(&p, "a".repeat(101)).unwrap();
        let mut l = InputFile::open(&p, "test file").unwrap().lines(100);
        assert!(l
            .next_line()
            .unwrap_err()
            .to_string()
            .contains(":1:1: the line is longer"));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn only_regular_files_are_opened() {
        for (p, kind) in [("/dev/zero", "a character device"), ("/", "a folder")] {
            let e = InputFile::open(Path::new(p), "image")
                .unwrap_err()
                .to_string();
            assert!(
                e.contains(&format!(
                    "cannot read image: it is {kind}, not a regular file"
                )),
                "{e}"
            );
        }
        let e = InputFile::open(Path::new("/nonexistent/x"), "image")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("/nonexistent/x: cannot read image: "), "{e}");
    }
}
