//! Image files, chosen by extension, and atomic writes.
//!
//! | extension | content |
//! |---|---|
//! | `.png` | 8-bit sRGB after exposure |
//! | `.ppm` | binary P6, 8-bit sRGB after exposure (the seed's format) |
//! | `.pfm` | linear 32-bit float radiance, little-endian, bottom row first as the format defines |
//! | `.exr` | linear 32-bit float radiance (OpenEXR) |
//!
//! Every file is written to a temporary name in the same folder and renamed over the
//! output name only when complete, so a failed or interrupted run never leaves a
//! partial file under the name asked for; folders of files (dumps, query pictures) go
//! through [`OutputDir`], which does the same for a whole folder, and files that belong
//! together in one folder (an exported scene and its meshes) through [`FileSet`].
//! docs/reliability.md lists these promises and the tests that hold them.

use crate::error::{Error, Result};
use crate::render::{linear_to_srgb8, Frame};
use std::io::{Seek, Write};
use std::path::{Path, PathBuf};

/// An image file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ImageFormat {
    /// 8-bit sRGB PNG.
    Png,
    /// Binary PPM (P6).
    Ppm,
    /// Portable float map.
    Pfm,
    /// OpenEXR, 32-bit float.
    Exr,
}

impl ImageFormat {
    /// The format for `path`'s extension, or an error naming the ones supported.
    pub fn from_path(path: &Path) -> Result<Self> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase());
        match ext.as_deref() {
            Some("png") => Ok(ImageFormat::Png),
            Some("ppm") => Ok(ImageFormat::Ppm),
            Some("pfm") => Ok(ImageFormat::Pfm),
            Some("exr") => Ok(ImageFormat::Exr),
            _ => Err(Error::input(format!(
                "{}: unknown image extension; use .png, .ppm, .pfm or .exr",
                path.display()
            ))),
        }
    }
}

/// Checks, before any work is done, that `path` can be written: a known extension and
/// an existing folder.
pub fn check_output(path: &Path) -> Result<ImageFormat> {
    let format = ImageFormat::from_path(path)?;
    check_folder_exists(path)?;
    Ok(format)
}

/// Checks, before any work is done, that the folder `path` would be written into
/// exists (an I/O error saying that it does not, otherwise).
pub fn check_folder_exists(path: &Path) -> Result<()> {
    let dir = parent_dir(path);
    if !dir.is_dir() {
        return Err(Error::io(
            path,
            "write",
            std::io::Error::new(
                std::io::ErrorKind::NotFound,
                format!("folder {} does not exist", dir.display()),
            ),
        ));
    }
    Ok(())
}

/// Whether `a` and `b` name the same existing file (after symlinks; hard links and a
/// case-insensitive file system's spellings included). A missing file is no other file.
pub fn same_file(a: &Path, b: &Path) -> bool {
    let (Ok(ma), Ok(mb)) = (std::fs::metadata(a), std::fs::metadata(b)) else {
        return false;
    };
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        ma.dev() == mb.dev() && ma.ino() == mb.ino()
    }
    #[cfg(not(unix))]
    {
        let _ = (ma, mb);
        matches!(
            (std::fs::canonicalize(a), std::fs::canonicalize(b)),
            (Ok(x), Ok(y)) if x == y
        )
    }
}

fn parent_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Encodes `frame` in `format` (after multiplying by `exposure` for the 8-bit ones), in
/// memory. The bytes are those [`write_image`] writes.
pub fn encode_image(frame: &Frame, format: ImageFormat, exposure: f32) -> Result<Vec<u8>> {
    let mut out = std::io::Cursor::new(Vec::new());
    encode_image_to(frame, format, exposure, &mut out)
        .map_err(|e| Error::input(format!("cannot encode the image: {e}")))?;
    Ok(out.into_inner())
}

/// Encodes `frame` in `format` into `out`, holding no second copy of the frame: PPM and
/// PFM rows are converted and written one at a time, OpenEXR reads its pixels from the
/// frame as it writes them; PNG's encoder alone takes the whole image, as 8-bit codes
/// (3 bytes per pixel) that it compresses into a buffer of the compressed size before
/// writing it (docs/performance.md, "Memory per pixel").
pub fn encode_image_to<W: Write + Seek>(
    frame: &Frame,
    format: ImageFormat,
    exposure: f32,
    out: &mut W,
) -> std::io::Result<()> {
    let (w, h) = (frame.width, frame.height);
    let rows = || frame.pixels.chunks(w.max(1) as usize);
    match format {
        ImageFormat::Png => write_png_rgb8(&frame.to_srgb8(exposure), w, h, out),
        ImageFormat::Ppm => {
            write!(out, "P6\n{w} {h}\n255\n")?;
            let mut line = Vec::with_capacity(3 * w as usize);
            for row in rows() {
                line.clear();
                line.extend(
                    row.iter()
                        .flat_map(|p| (*p * exposure).to_array().map(linear_to_srgb8)),
                );
                out.write_all(&line)?;
            }
            Ok(())
        }
        ImageFormat::Pfm => {
            write!(out, "PF\n{w} {h}\n-1.0\n")?;
            let mut line = Vec::with_capacity(12 * w as usize);
            // Bottom row first, as the format defines.
            for row in rows().rev() {
                line.clear();
                line.extend(
                    row.iter()
                        .flat_map(|p| p.to_array())
                        .flat_map(f32::to_le_bytes),
                );
                out.write_all(&line)?;
            }
            Ok(())
        }
        ImageFormat::Exr => {
            use exr::prelude::{Image, SpecificChannels, Vec2, WritableImage};
            let width = w as usize;
            // The channels and the layout of `image`'s OpenEXR encoder, which wrote
            // these files before (the same bytes).
            Image::from_channels(
                (width, h as usize),
                SpecificChannels::rgb(|at: Vec2<usize>| {
                    let p = frame.pixels[at.y() * width + at.x()];
                    (p.x, p.y, p.z)
                }),
            )
            .write()
            .to_buffered(out)
            .map_err(|e| std::io::Error::other(format!("cannot encode OpenEXR: {e}")))
        }
    }
}

/// PNG bytes of 8-bit RGB pixels.
pub fn encode_png_rgb8(rgb: &[u8], w: u32, h: u32) -> Result<Vec<u8>> {
    let mut out = Vec::new();
    write_png_rgb8(rgb, w, h, &mut out)
        .map_err(|e| Error::input(format!("cannot encode PNG: {e}")))?;
    Ok(out)
}

/// [`encode_png_rgb8`] written into `out` (the same bytes); an error of `out` is
/// returned as it came.
pub fn write_png_rgb8(rgb: &[u8], w: u32, h: u32, out: impl Write) -> std::io::Result<()> {
    use image::ImageEncoder;
    image::codecs::png::PngEncoder::new(out)
        .write_image(rgb, w, h, image::ExtendedColorType::Rgb8)
        .map_err(|e| match e {
            image::ImageError::IoError(e) => e,
            e => std::io::Error::other(format!("cannot encode PNG: {e}")),
        })
}

/// Writes `frame` to `path`, atomically, in the format its extension names, encoded
/// straight into the file ([`encode_image_to`]).
pub fn write_image(path: &Path, frame: &Frame, exposure: f32) -> Result<()> {
    let format = ImageFormat::from_path(path)?;
    write_image_as(path, frame, format, exposure)
}

/// [`write_image`] in `format`.
pub fn write_image_as(
    path: &Path,
    frame: &Frame,
    format: ImageFormat,
    exposure: f32,
) -> Result<()> {
    write_atomic_with(path, |out| encode_image_to(frame, format, exposure, out))
}

/// Writes `bytes` to a new temporary file next to `path` and renames it to `path`
/// when complete. The temporary file has an unpredictable name and is created
/// exclusively (never through an existing file or symlink) with the permissions of a
/// new file (0666 less the umask); it is removed on every error and on Ctrl-C.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic_with(path, |out| out.write_all(bytes))
}

/// [`write_atomic`] of what `fill` writes: into the temporary file through a buffer,
/// checking for Ctrl-C and injected faults as the bytes go.
pub fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut std::io::BufWriter<CheckedFile<'_>>) -> std::io::Result<()>,
) -> Result<()> {
    let tmp = staged(path, fill)?;
    fault::pause("rename");
    crate::interrupt::check()?;
    fault::rename()
        .and_then(|()| tmp.persist(path).map(|_| ()).map_err(|e| e.error))
        .map_err(|e| Error::io(path, "write", e))
}

/// What `fill` writes, through a buffer into a new temporary file next to `path` (see
/// [`write_atomic`]) that is synced and removed when dropped; each write checks for
/// Ctrl-C and the injected faults.
fn staged(
    path: &Path,
    fill: impl FnOnce(&mut std::io::BufWriter<CheckedFile<'_>>) -> std::io::Result<()>,
) -> Result<tempfile::NamedTempFile> {
    crate::interrupt::check()?;
    let prefix = format!(".{}.", file_name(path));
    let mut tmp = temp_builder(&prefix)
        .tempfile_in(parent_dir(path))
        .map_err(|e| Error::io(path, "create a temporary file for", e))?;
    let mut out = std::io::BufWriter::with_capacity(1 << 16, CheckedFile::new(tmp.as_file_mut()));
    fill(&mut out)
        .and_then(|()| out.flush())
        .map_err(|e| io_or_interrupt(path, e))?;
    drop(out);
    tmp.as_file()
        .sync_all()
        .map_err(|e| Error::io(path, "write", e))?;
    Ok(tmp)
}

/// Files that appear together or not at all (a scene and the meshes beside it).
///
/// [`FileSet::add`] writes each file to a temporary name in its own folder, as
/// [`write_atomic`] does; [`FileSet::commit`] then renames them all into place, in the
/// order they were added. A file already at one of the names is first set aside under a
/// temporary name and deleted only when every file is in place; if a rename fails, or
/// Ctrl-C arrives during the commit, the files already moved are taken back and the
/// previous ones restored. Dropping a set without committing (an error, a Ctrl-C while
/// writing) removes its temporary files, so every name is then as it was.
#[derive(Debug, Default)]
pub struct FileSet {
    staged: Vec<(PathBuf, tempfile::NamedTempFile)>,
}

/// A file of a [`FileSet`] moved into place, with the previous file at its name, set
/// aside (removed when dropped).
struct Placed {
    path: PathBuf,
    previous: Option<tempfile::TempPath>,
}

impl FileSet {
    /// An empty set.
    pub fn new() -> Self {
        Self::default()
    }

    /// Writes `bytes` to a temporary file that [`FileSet::commit`] renames to `path`.
    /// Only a regular file or a symlink at `path` is replaced (a symlink itself, not
    /// what it points to): a folder, FIFO or device there is refused at once.
    pub fn add(&mut self, path: &Path, bytes: &[u8]) -> Result<()> {
        if let Ok(m) = std::fs::symlink_metadata(path) {
            if !m.is_file() && !m.is_symlink() {
                return Err(Error::io(
                    path,
                    "replace",
                    std::io::Error::new(
                        std::io::ErrorKind::AlreadyExists,
                        "it is not a regular file (a folder, FIFO or device); nothing was written",
                    ),
                ));
            }
        }
        let tmp = staged(path, |out| out.write_all(bytes))?;
        self.staged.push((path.to_path_buf(), tmp));
        Ok(())
    }

    /// Renames every file into place, or leaves every name as it was.
    pub fn commit(self) -> Result<()> {
        fault::pause("rename");
        crate::interrupt::check()?;
        let mut placed: Vec<Placed> = Vec::new();
        for (k, (path, tmp)) in self.staged.into_iter().enumerate() {
            if k > 0 {
                fault::pause("swap");
            }
            let moved = if crate::interrupt::requested() {
                Err(Error::Interrupted)
            } else {
                place(&path, tmp)
            };
            match moved {
                Ok(p) => placed.push(p),
                Err(e) => {
                    for p in placed.into_iter().rev() {
                        p.undo();
                    }
                    return Err(e);
                }
            }
        }
        // Dropping `placed` deletes the previous files, now replaced.
        Ok(())
    }
}

/// Moves `tmp` to `path`, setting aside the file there first.
fn place(path: &Path, tmp: tempfile::NamedTempFile) -> Result<Placed> {
    let previous = match std::fs::symlink_metadata(path) {
        Err(_) => None,
        Ok(_) => {
            // An empty file of an unpredictable name, which the previous file replaces.
            let aside = temp_builder(&format!(".{}.", file_name(path)))
                .suffix(".old")
                .tempfile_in(parent_dir(path))
                .map_err(|e| Error::io(path, "make room to replace", e))?
                .into_temp_path();
            fault::rename()
                .and_then(|()| std::fs::rename(path, &aside))
                .map_err(|e| Error::io(path, "set aside the previous", e))?;
            Some(aside)
        }
    };
    let placed = Placed {
        path: path.to_path_buf(),
        previous,
    };
    match fault::rename().and_then(|()| tmp.persist(path).map(|_| ()).map_err(|e| e.error)) {
        Ok(()) => Ok(placed),
        Err(e) => {
            placed.restore();
            Err(Error::io(path, "write", e))
        }
    }
}

impl Placed {
    /// Takes the new file back out and puts the previous one back.
    fn undo(self) {
        if self.previous.is_none() {
            let _ = std::fs::remove_file(&self.path);
        }
        self.restore();
    }

    /// Puts the previous file (if any) back at its name.
    fn restore(self) {
        if let Some(aside) = self.previous {
            // Should the rename back fail, the previous file stays under its temporary
            // name rather than be deleted.
            if let Ok(aside) = aside.keep() {
                let _ = std::fs::rename(&aside, &self.path);
            }
        }
    }
}

/// A file being written by [`write_atomic_with`]: each write stops on Ctrl-C and obeys
/// the injected faults, and the writes pause (for `PHOTONSCOPE_FAULT=pause=write`)
/// between chunks of `WRITE_CHUNK` bytes.
pub struct CheckedFile<'a> {
    file: &'a mut std::fs::File,
    written: u64,
}

impl<'a> CheckedFile<'a> {
    fn new(file: &'a mut std::fs::File) -> Self {
        CheckedFile { file, written: 0 }
    }
}

impl Write for CheckedFile<'_> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let chunk = WRITE_CHUNK as u64;
        if self.written > 0 && self.written.is_multiple_of(chunk) && !buf.is_empty() {
            fault::pause("write");
        }
        if crate::interrupt::requested() {
            return Err(interrupted());
        }
        // Up to the next chunk boundary at most.
        let room = (chunk - self.written % chunk) as usize;
        let n = fault::allow(buf.len().min(room))?;
        let n = self.file.write(&buf[..n])?;
        self.written += n as u64;
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.file.flush()
    }
}

impl Seek for CheckedFile<'_> {
    fn seek(&mut self, to: std::io::SeekFrom) -> std::io::Result<u64> {
        self.file.seek(to)
    }
}

/// Bytes written between two checks for Ctrl-C.
const WRITE_CHUNK: usize = 1 << 20;

/// A write failed because Ctrl-C was pressed. Not `ErrorKind::Interrupted`, which
/// `write_all` retries forever.
fn interrupted() -> std::io::Error {
    std::io::Error::other("interrupted by a signal")
}

/// A write that failed after Ctrl-C becomes [`Error::Interrupted`], any other an I/O error.
fn io_or_interrupt(path: &Path, e: std::io::Error) -> Error {
    if crate::interrupt::requested() {
        Error::Interrupted
    } else {
        Error::io(path, "write", e)
    }
}

fn file_name(path: &Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".into())
}

/// A temporary-file builder named after `name`, creating files with the permissions a
/// new file gets (0666 less the umask) instead of tempfile's private 0600.
fn temp_builder(prefix: &str) -> tempfile::Builder<'_, 'static> {
    let mut b = tempfile::Builder::new();
    b.prefix(prefix).suffix(".tmp");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        b.permissions(std::fs::Permissions::from_mode(0o666));
    }
    b
}

/// The empty file that marks a folder as an [`OutputDir`], which a later run may replace.
pub const MARKER: &str = ".photonscope-output";

/// Checks, before any work is done and without creating anything, that `path` can
/// become an output folder: it is missing, an empty folder, or a folder that
/// photonscope wrote (it holds [`MARKER`]). Any other folder is refused rather than
/// replaced, so that `--out .` can never delete the user's files.
pub fn check_folder_target(path: &Path) -> Result<()> {
    let refuse = |why: &str| {
        Err(Error::io(
            path,
            "write into",
            std::io::Error::new(std::io::ErrorKind::AlreadyExists, why.to_string()),
        ))
    };
    match std::fs::symlink_metadata(path) {
        Err(_) => Ok(()),
        Ok(m) if !m.is_dir() => refuse("it exists and is not a folder"),
        Ok(_) => {
            let mut entries =
                std::fs::read_dir(path).map_err(|e| Error::io(path, "read the folder", e))?;
            if entries.next().is_none() || path.join(MARKER).is_file() {
                Ok(())
            } else {
                refuse("the folder holds files that photonscope did not write (it replaces only empty folders and its own outputs); choose a new folder")
            }
        }
    }
}

/// An output folder that appears complete or not at all.
///
/// Files are written into a temporary folder beside the output (unpredictable name,
/// created exclusively); [`OutputDir::commit`] renames it into place. An existing
/// output folder is replaced only then, when the new one is complete, and is restored
/// if the replacement fails. Dropping an `OutputDir` without committing (an error, a
/// Ctrl-C) removes the temporary folder and leaves the output as it was.
///
/// ```no_run
/// # fn main() -> photonscope_core::Result<()> {
/// let mut out = photonscope_core::output::OutputDir::create("figures".as_ref())?;
/// out.write("a.png", b"...")?;
/// out.commit()?;
/// # Ok(()) }
/// ```
#[derive(Debug)]
pub struct OutputDir {
    path: PathBuf,
    tmp: tempfile::TempDir,
    names: Vec<String>,
}

impl OutputDir {
    /// Starts a new output folder at `path`. Call it only after the input is valid: it
    /// creates the missing parent folders (and the temporary folder inside the parent).
    /// Fails at once if `path` exists and is not a folder.
    pub fn create(path: &Path) -> Result<Self> {
        check_folder_target(path)?;
        let parent = parent_dir(path);
        std::fs::create_dir_all(&parent)
            .map_err(|e| Error::io(&parent, "create the output folder's parent", e))?;
        let tmp = tempfile::Builder::new()
            .prefix(&format!(".{}.", file_name(path)))
            .suffix(".tmp")
            .tempdir_in(&parent)
            .map_err(|e| Error::io(path, "create a temporary folder for", e))?;
        std::fs::File::create_new(tmp.path().join(MARKER))
            .map_err(|e| Error::io(path, "write into", e))?;
        Ok(OutputDir {
            path: path.to_path_buf(),
            tmp,
            names: Vec::new(),
        })
    }

    /// Adds the file `name` with content `bytes`.
    pub fn write(&mut self, name: &str, bytes: &[u8]) -> Result<()> {
        let mut f = self.file(name)?;
        f.write_all(bytes).map_err(|e| f.error(e))?;
        f.finish()
    }

    /// Adds the file `name` and returns a buffered writer for its content, so large
    /// files are streamed instead of held in memory. Call `OutputFile::finish`.
    pub fn file(&mut self, name: &str) -> Result<OutputFile> {
        let final_path = self.path.join(name);
        if name.contains(['/', '\\']) || name.starts_with('.') || name.is_empty() {
            return Err(Error::input(format!(
                "internal: bad output file name {name:?}"
            )));
        }
        crate::interrupt::check()?;
        let f = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(self.tmp.path().join(name))
            .map_err(|e| Error::io(&final_path, "write", e))?;
        self.names.push(name.to_string());
        Ok(OutputFile {
            w: std::io::BufWriter::with_capacity(1 << 16, f),
            path: final_path,
            since_check: 0,
        })
    }

    /// Moves the complete folder into place, replacing an existing output folder.
    pub fn commit(self) -> Result<()> {
        crate::interrupt::check()?;
        fault::pause("commit");
        crate::interrupt::check()?;
        let parent = parent_dir(&self.path);
        // One commit at a time per parent folder, so that two processes writing the same
        // output both end with a complete folder there (the later one's).
        let lock = std::fs::File::open(&parent).and_then(|f| f.lock().map(|()| f));
        let lock = lock.map_err(|e| Error::io(&parent, "lock", e))?;
        let result = self.swap_into_place(&parent);
        drop(lock);
        result
    }

    fn swap_into_place(self, parent: &Path) -> Result<()> {
        let path = &self.path;
        let existing = std::fs::symlink_metadata(path);
        if matches!(&existing, Ok(m) if !m.is_dir()) {
            return Err(Error::io(
                path,
                "replace",
                std::io::Error::new(
                    std::io::ErrorKind::AlreadyExists,
                    "it is no longer a folder",
                ),
            ));
        }
        if existing.is_ok() {
            // Checked again under the lock: the folder may have changed during the run.
            check_folder_target(path)?;
        }
        if existing.is_err() {
            fault::rename().map_err(|e| Error::io(path, "move the new folder to", e))?;
            let tmp = self.tmp.keep();
            return std::fs::rename(&tmp, path).map_err(|e| {
                let _ = std::fs::remove_dir_all(&tmp);
                Error::io(path, "move the new folder to", e)
            });
        }
        // The old folder moves onto an empty temporary folder (rename replaces an empty
        // folder), the new one moves to the output name, and only then is the old one
        // deleted. If the second rename fails the old folder goes back.
        let old = tempfile::Builder::new()
            .prefix(&format!(".{}.", file_name(path)))
            .suffix(".old")
            .tempdir_in(parent)
            .map_err(|e| Error::io(path, "make room to replace", e))?;
        fault::rename().map_err(|e| Error::io(path, "set aside the previous", e))?;
        std::fs::rename(path, old.path())
            .map_err(|e| Error::io(path, "set aside the previous", e))?;
        fault::pause("swap");
        // Ctrl-C here still leaves the output as it was: the previous folder goes back.
        let moved = if crate::interrupt::requested() {
            Err(interrupted())
        } else {
            fault::rename().and_then(|()| std::fs::rename(self.tmp.path(), path))
        };
        if let Err(e) = moved {
            // Put the previous output back; `old` is then an empty name that drop removes.
            let back = std::fs::rename(old.path(), path);
            if back.is_ok() {
                let _ = std::fs::create_dir(old.path());
            }
            return Err(match io_or_interrupt(path, e) {
                Error::Io { source, .. } => Error::io(path, "move the new folder to", source),
                other => other,
            });
        }
        let _ = self.tmp.keep();
        // Dropping `old` deletes the previous output, now replaced.
        drop(old);
        Ok(())
    }
}

/// A file being written into an [`OutputDir`].
#[derive(Debug)]
pub struct OutputFile {
    w: std::io::BufWriter<std::fs::File>,
    path: PathBuf,
    since_check: usize,
}

impl OutputFile {
    /// Flushes the file to disk; any error names the file's final path.
    pub fn finish(mut self) -> Result<()> {
        self.w.flush().map_err(|e| self.error(e))?;
        self.w.get_ref().sync_all().map_err(|e| self.error(e))
    }

    /// The error for a failed write to this file.
    pub fn error(&self, e: std::io::Error) -> Error {
        io_or_interrupt(&self.path, e)
    }
}

impl Write for OutputFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.since_check += buf.len();
        if self.since_check >= WRITE_CHUNK {
            self.since_check = 0;
            fault::pause("write");
        }
        if crate::interrupt::requested() {
            return Err(interrupted());
        }
        let n = fault::allow(buf.len())?;
        self.w.write(&buf[..n])
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.w.flush()
    }
}

/// Faults injected by the test suite through the `PHOTONSCOPE_FAULT` environment
/// variable (docs/reliability.md): `write-fail-after=N` makes every write past the
/// N-th byte of the process fail as a full disk would; `rename-fail=K` makes the K-th
/// rename (from 1) fail; `pause=PHASE` stops at the phase (`write`, `rename`, `commit`,
/// `swap`) for up to 20 s or until a signal arrives, and prints `paused at PHASE` to
/// stderr so that a test knows when to send it. Unset, each check is one relaxed load.
pub mod fault {
    use std::sync::atomic::{AtomicU64, Ordering};
    use std::sync::OnceLock;

    #[derive(Default)]
    struct Plan {
        write_fail_after: Option<u64>,
        rename_fail: Option<u64>,
    }

    static WRITTEN: AtomicU64 = AtomicU64::new(0);
    static RENAMES: AtomicU64 = AtomicU64::new(0);

    fn plan() -> &'static Plan {
        static PLAN: OnceLock<Plan> = OnceLock::new();
        PLAN.get_or_init(|| {
            let mut p = Plan::default();
            let spec = std::env::var("PHOTONSCOPE_FAULT").unwrap_or_default();
            for item in spec.split(',') {
                match item.split_once('=') {
                    Some(("write-fail-after", n)) => p.write_fail_after = n.parse().ok(),
                    Some(("rename-fail", k)) => p.rename_fail = k.parse().ok(),
                    _ => {}
                }
            }
            p
        })
    }

    /// How many of `n` bytes may be written now (an error once the budget is spent).
    pub(super) fn allow(n: usize) -> std::io::Result<usize> {
        let Some(limit) = plan().write_fail_after else {
            return Ok(n);
        };
        let before = WRITTEN.fetch_add(n as u64, Ordering::SeqCst);
        if before >= limit {
            return Err(std::io::Error::new(
                std::io::ErrorKind::StorageFull,
                "no space left on device (injected by PHOTONSCOPE_FAULT)",
            ));
        }
        Ok(n.min((limit - before) as usize))
    }

    /// Fails if this rename is the one the plan names.
    pub(super) fn rename() -> std::io::Result<()> {
        let k = RENAMES.fetch_add(1, Ordering::SeqCst) + 1;
        if plan().rename_fail == Some(k) {
            return Err(std::io::Error::other(
                "rename failed (injected by PHOTONSCOPE_FAULT)",
            ));
        }
        Ok(())
    }

    /// Waits at `phase` if the plan says so (the first time only), until a signal
    /// arrives or 20 s pass ([`crate::interrupt::pause_at`], which the readers share).
    pub(super) fn pause(phase: &str) {
        crate::interrupt::pause_at(phase)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::Rgb;

    #[test]
    fn pfm_is_bottom_row_first() {
        let mut f = Frame::new(1, 2);
        f.pixels[0] = Rgb::new(1.0, 2.0, 3.0); // top
        f.pixels[1] = Rgb::new(4.0, 5.0, 6.0); // bottom
        let b = encode_image(&f, ImageFormat::Pfm, 1.0).unwrap();
        let header = b"PF\n1 2\n-1.0\n".len();
        let first = f32::from_le_bytes(b[header..header + 4].try_into().unwrap());
        assert_eq!(first, 4.0);
    }

    #[test]
    fn unknown_extension_is_an_input_error() {
        assert_eq!(
            ImageFormat::from_path(Path::new("a.jpg"))
                .unwrap_err()
                .exit_code(),
            2
        );
    }
}
