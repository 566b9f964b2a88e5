//! Each part of a run read from the cache or built (and then kept): the photon maps,
//! the irradiance cache's records, render's frame, and the whole run a dump (and the
//! browser debugger) draws from.
//!
//! The maps are keyed by which of the two maps the run builds (a method that reads
//! one, or a debugging run that builds both); one entry serves every command that
//! builds the same maps: an entry with the traced photons and the precomputed
//! irradiance answers `render` (which drops the traced photons), `query` and `trace`
//! (which drop the irradiance) as well as `explain` and `dump`. The irradiance cache
//! and the frame are keyed the same way, since they are computed from those maps.

use super::hash::{key, scene_hash};
use super::store::{Lookup, Store};
use photonscope_core::error::Result;
use photonscope_core::method::{build_maps, get as method, map_needs};
use photonscope_core::persist::{from_bytes, Persist, Reader, Writer};
use photonscope_core::photon::{BuildOptions, IrradianceMap, PhotonMaps};
use photonscope_core::progress::Progress;
use photonscope_core::record::GatherCounts;
use photonscope_core::render::{Context, Frame, IrradianceCache};
use photonscope_core::scene::Scene;
use photonscope_core::settings::Settings;
use photonscope_inspect::dump::Run;
use std::time::{Duration, Instant};

/// A part of a run and where it came from.
pub struct Cached<T> {
    /// The part.
    pub value: T,
    /// Whether it was read from the cache (`false`: built now).
    pub from_cache: bool,
    /// The time it took now: to read it, or to build it.
    pub time: Duration,
}

/// The irradiance cache placed for a run.
pub struct Placed {
    /// The records and their grid.
    pub cache: IrradianceCache,
    /// The time placing them took when they were placed (now, or for the entry).
    pub built: Duration,
}

/// render's frame and what its summary reports of the eye pass.
pub struct RenderedFrame {
    /// The frame.
    pub frame: Frame,
    /// The gathers counted over the frame (for the radius warnings).
    pub counts: GatherCounts,
    /// The eye pass's time when it ran (now, or for the entry).
    pub eye_time: Duration,
}

impl Persist for RenderedFrame {
    fn put(&self, w: &mut Writer) {
        self.frame.put(w);
        self.counts.put(w);
        self.eye_time.put(w);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        Some(RenderedFrame {
            frame: Frame::take(r)?,
            counts: GatherCounts::take(r)?,
            eye_time: Duration::take(r)?,
        })
    }
}

/// A scene at its settings, with the store its parts are kept in (none: every part
/// is built, nothing kept).
pub struct Runs<'a> {
    store: Option<&'a Store>,
    scene: &'a Scene,
    settings: &'a Settings,
    scene_hash: u128,
}

/// A maps entry: whether it holds the traced photons and the precomputed irradiance,
/// and the maps.
struct MapsEntry {
    traced: bool,
    irradiance: bool,
    maps: PhotonMaps,
}

impl Persist for MapsEntry {
    fn put(&self, w: &mut Writer) {
        self.traced.put(w);
        self.irradiance.put(w);
        self.maps.put(w);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        Some(MapsEntry {
            traced: bool::take(r)?,
            irradiance: bool::take(r)?,
            maps: PhotonMaps::take(r)?,
        })
    }
}

/// The run cache over `store` for `scene` at `settings`.
///
/// Under SPPM it also names the run's recorded passes (`<key>.sppm`, see
/// [`Runs::sppm_passes`]): a render records them there, and explain, query and the
/// server's clicks read them.
pub fn runs<'a>(store: Option<&'a Store>, scene: &'a Scene, settings: &'a Settings) -> Runs<'a> {
    let runs = Runs {
        store,
        scene,
        settings,
        // Hashing the scene costs a little: only when there is a store to key.
        scene_hash: store.map_or(0, |_| scene_hash(scene)),
    };
    runs.sppm_passes();
    runs
}

impl<'a> Runs<'a> {
    /// The key of the run's SPPM passes: the scene and every setting, not the maps
    /// (SPPM traces its own photons).
    pub fn sppm_key(&self) -> u128 {
        key(self.scene_hash, self.settings, "sppm passes")
    }

    /// Under SPPM with a store: the passes kept for this run answer its pixels' stories
    /// when the store holds them whole (their use renews them, as a read renews an
    /// entry); otherwise (none, or damaged: removed and counted) the next render of
    /// this run records them there. Without a store, or under another method, nothing.
    fn sppm_passes(&self) {
        let Some(s) = self.store else { return };
        if self.settings.render.method.name() != "sppm" {
            return;
        }
        let k = self.sppm_key();
        let path = s.path("sppm", k);
        if path.exists() {
            let expect = photonscope_core::render::sppm::recorded::Expect { key: k };
            match photonscope_core::render::sppm::recorded::use_recorded(
                self.scene,
                self.settings,
                &path,
                expect,
            ) {
                Ok(()) => {
                    if let Ok(f) = std::fs::File::options().append(true).open(&path) {
                        let _ = f.set_modified(std::time::SystemTime::now());
                    }
                    // The last render's record may have taken the folder past its limit.
                    s.evict();
                    return;
                }
                Err(_) => {
                    s.damaged.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let _ = std::fs::remove_file(&path);
                }
            }
        }
        photonscope_core::render::sppm::recorded::record_into(self.scene, self.settings, &path, k);
    }

    /// The store.
    pub fn store(&self) -> Option<&'a Store> {
        self.store
    }

    /// Which maps `opts` builds (global, caustic): the part of the key that tells one
    /// run's maps from another's at the same settings.
    fn which(&self, opts: BuildOptions) -> String {
        let needs = map_needs(method(self.settings.render.method), self.scene);
        format!(
            "global {} caustic {}",
            opts.all_maps || needs.global,
            opts.all_maps || needs.caustic
        )
    }

    fn key(&self, kind: &str, opts: BuildOptions) -> u128 {
        key(
            self.scene_hash,
            self.settings,
            &format!("{kind} {}", self.which(opts)),
        )
    }

    /// Keeps `value` as entry `key` of `kind`; a cache that cannot be written is a
    /// note, not a failure of the command.
    fn keep<T: Persist>(&self, kind: &str, key: u128, value: &T) {
        let Some(s) = self.store else { return };
        // A run cut short by Ctrl-C is thrown away, never kept.
        if photonscope_core::interrupt::check().is_err() {
            return;
        }
        // Streamed to the entry's file: a frame or a map is never held twice.
        let len = photonscope_core::persist::byte_len(value);
        let mut body = |sink: &mut dyn FnMut(&[u8])| {
            photonscope_core::persist::stream(value, sink);
        };
        if let Err(e) = s.put_with(kind, key, len, &mut body) {
            eprintln!("photonscope: note: the run was not kept in the cache: {e}");
        }
    }

    fn lookup<T: Persist>(&self, kind: &str, key: u128) -> Option<T> {
        match self.store?.get(kind, key) {
            Lookup::Hit(body) => {
                let v = from_bytes(&body);
                if v.is_none() {
                    // Whole and with the right checksum, but not a value of this build:
                    // damaged all the same.
                    self.store?
                        .damaged
                        .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                }
                v
            }
            Lookup::Miss | Lookup::Damaged => None,
        }
    }

    /// The photon maps `opts` asks for: read from the cache when an entry holds at
    /// least what `opts` keeps (the traced photons, the precomputed irradiance), the
    /// rest dropped; otherwise built by [`build_maps`] and kept. Maps over
    /// `opts.max_stored` are built afresh (their pass reports the limit) and never kept.
    pub fn maps(&self, opts: BuildOptions, progress: &dyn Progress) -> Cached<PhotonMaps> {
        let t = Instant::now();
        let k = self.key("maps", opts);
        let limit = opts.max_stored.unwrap_or(u64::MAX);
        if let Some(e) = self.lookup::<MapsEntry>("maps", k) {
            let fits = (e.maps.global.stored + e.maps.caustic.stored) as u64 <= limit;
            if fits && (e.traced || !opts.keep_traced) && (e.irradiance || opts.skip_irradiance) {
                let mut maps = e.maps;
                if !opts.keep_traced {
                    // What build_maps keeps without them: the counts, not the photons.
                    for m in [&mut maps.global, &mut maps.caustic] {
                        m.pass.photons = Vec::new();
                        m.order = Vec::new();
                    }
                }
                if opts.skip_irradiance {
                    maps.irradiance = IrradianceMap::default();
                    maps.irradiance_time = Duration::ZERO;
                }
                return Cached {
                    value: maps,
                    from_cache: true,
                    time: t.elapsed(),
                };
            }
        }
        let maps = build_maps(self.scene, self.settings, opts, progress);
        let over = maps.global.pass.over_limit.is_some() || maps.caustic.pass.over_limit.is_some();
        if !over && !progress.cancelled() {
            let e = MapsEntry {
                traced: opts.keep_traced,
                irradiance: !opts.skip_irradiance,
                maps,
            };
            self.keep("maps", k, &e);
            return Cached {
                value: e.maps,
                from_cache: false,
                time: t.elapsed(),
            };
        }
        Cached {
            value: maps,
            from_cache: false,
            time: t.elapsed(),
        }
    }

    /// The irradiance cache of the run over `maps` (built with `opts`), when the eye
    /// pass reads one: read from the cache, or placed (reporting to `progress`) and kept.
    pub fn irradiance_cache(
        &self,
        maps: &PhotonMaps,
        opts: BuildOptions,
        progress: &dyn Progress,
    ) -> Option<Cached<Placed>> {
        let ctx = Context::without_cache(self.scene, self.settings, maps);
        if !ctx.uses_cache() {
            return None;
        }
        let t = Instant::now();
        // Another program's photons are never kept.
        let store = maps.origin.is_none();
        let k = self.key("cache", opts);
        if store {
            if let Some((cache, built)) = self.lookup::<(IrradianceCache, Duration)>("cache", k) {
                return Some(Cached {
                    value: Placed { cache, built },
                    from_cache: true,
                    time: t.elapsed(),
                });
            }
        }
        let mut ctx = ctx.placing_cache(progress);
        let cache = ctx.cache.take()?.into_owned();
        let built = ctx.cache_time;
        drop(ctx);
        let entry = (cache, built);
        if store && !progress.cancelled() {
            self.keep("cache", k, &entry);
        }
        Some(Cached {
            value: Placed {
                cache: entry.0,
                built,
            },
            from_cache: false,
            time: t.elapsed(),
        })
    }

    /// render's frame of the run whose maps `opts` built: read from the cache, or
    /// rendered by `render` and kept.
    pub fn frame(
        &self,
        opts: BuildOptions,
        render: impl FnOnce() -> Result<RenderedFrame>,
    ) -> Result<Cached<RenderedFrame>> {
        let t = Instant::now();
        let k = self.key("render", opts);
        if let Some(f) = self.lookup::<RenderedFrame>("render", k) {
            return Ok(Cached {
                value: f,
                from_cache: true,
                time: t.elapsed(),
            });
        }
        let f = render()?;
        self.keep("render", k, &f);
        Ok(Cached {
            value: f,
            from_cache: false,
            time: t.elapsed(),
        })
    }
}

/// The run a dump draws from ([`Run::with_limit`]'s, bit for bit), with its maps and
/// irradiance cache read from `store` when it holds them, and kept there when built:
/// `photonscope dump`, `trace --out` and the browser debugger build their runs so.
pub fn dump_run<'a>(
    store: Option<&Store>,
    scene: &'a Scene,
    settings: &'a Settings,
    max_stored: u64,
    progress: &dyn Progress,
) -> Run<'a> {
    let runs = runs(store, scene, settings);
    let opts = BuildOptions {
        max_stored: Some(max_stored),
        ..BuildOptions::DEBUG
    };
    let maps = runs.maps(opts, progress).value;
    if maps.global.pass.over_limit.is_some() || maps.caustic.pass.over_limit.is_some() {
        return Run::with_maps(scene, settings, maps, progress);
    }
    let cache = runs
        .irradiance_cache(&maps, opts, progress)
        .map(|c| c.value.cache);
    let run = Run::with_maps_and_cache(scene, settings, maps, cache, progress);
    // Under SPPM the render may just have recorded its passes beside the entries.
    if let Some(s) = store {
        s.evict();
    }
    run
}
