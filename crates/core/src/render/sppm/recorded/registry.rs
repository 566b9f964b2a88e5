//! Which recorded passes answer a (scene, settings): the application says where a run's
//! passes are to be written ([`record_into`]) or where they already are
//! ([`use_recorded`]); the SPPM render writes them there, and a pixel's story reads
//! them ([`recorded`]).
//!
//! Why a table rather than a field of the eye pass's context: a pixel's story is asked
//! for through `method::pixel_story(ctx, x, y)` by explain, query and every picture
//! of a click, and the context knows only the scene, the settings and the maps. The
//! record belongs to the run of that scene at those settings, so it is found by them:
//! the scene by its address (the commands hold one scene for their whole life, the
//! server one for the process's) and the settings by value. The table holds at most
//! [`KEPT`] runs, the most recently named last.

use super::read::PassFile;
use crate::error::{Error, Result};
use crate::scene::Scene;
use crate::settings::Settings;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// Runs the table remembers (the server's A/B pair and a few more).
pub const KEPT: usize = 8;

/// What a recorded file must say of itself to answer a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Expect {
    /// The caller's key.
    pub key: u128,
}

enum Slot {
    /// The render writes its passes to this file, with this key.
    Record(PathBuf, u128),
    /// The passes are in this file.
    Ready(Arc<PassFile>),
}

type Entry = (usize, Settings, Slot);

static TABLE: Mutex<Vec<Entry>> = Mutex::new(Vec::new());

fn id(scene: &Scene) -> usize {
    scene as *const Scene as usize
}

fn set(scene: &Scene, settings: &Settings, slot: Slot) {
    let mut t = TABLE.lock().unwrap_or_else(|e| e.into_inner());
    t.retain(|(s, st, _)| !(*s == id(scene) && st == settings));
    t.push((id(scene), settings.clone(), slot));
    if t.len() > KEPT {
        t.remove(0);
    }
}

/// The SPPM render of `scene` at `settings` writes its passes to `path` (through a
/// temporary file), with `key`; once it has, they answer that run's stories.
pub fn record_into(scene: &Scene, settings: &Settings, path: &Path, key: u128) {
    set(scene, settings, Slot::Record(path.to_path_buf(), key));
}

/// Where the render of `scene` at `settings` is to write its passes, and the key.
pub fn recording(scene: &Scene, settings: &Settings) -> Option<(PathBuf, u128)> {
    let t = TABLE.lock().unwrap_or_else(|e| e.into_inner());
    t.iter().find_map(|(s, st, slot)| match slot {
        Slot::Record(p, k) if *s == id(scene) && st == settings => Some((p.clone(), *k)),
        _ => None,
    })
}

/// The passes in `file` answer `scene` at `settings` from now on.
pub fn ready(scene: &Scene, settings: &Settings, file: PassFile) {
    set(scene, settings, Slot::Ready(Arc::new(file)));
}

/// Opens the passes at `path` for `scene` at `settings`, checking the file whole and
/// that it is the run's (its key, iteration and photon counts); an error says why not.
pub fn use_recorded(scene: &Scene, settings: &Settings, path: &Path, expect: Expect) -> Result<()> {
    let f = PassFile::open(path)?;
    let sp = &settings.sppm;
    if f.key != expect.key
        || f.iterations != sp.iterations
        || f.photons_per_iteration != sp.photons_per_iteration
    {
        return Err(Error::input(format!(
            "{}: an SPPM pass record of another run",
            crate::input::shown_path(path)
        )));
    }
    ready(scene, settings, f);
    Ok(())
}

/// The recorded passes that answer `scene` at `settings`, when there are.
pub fn recorded(scene: &Scene, settings: &Settings) -> Option<Arc<PassFile>> {
    let t = TABLE.lock().unwrap_or_else(|e| e.into_inner());
    t.iter().find_map(|(s, st, slot)| match slot {
        Slot::Ready(f) if *s == id(scene) && st == settings => Some(f.clone()),
        _ => None,
    })
}

/// Forgets `scene` at `settings`: its stories are computed afresh.
pub fn forget(scene: &Scene, settings: &Settings) {
    let mut t = TABLE.lock().unwrap_or_else(|e| e.into_inner());
    t.retain(|(s, st, _)| !(*s == id(scene) && st == settings));
}
