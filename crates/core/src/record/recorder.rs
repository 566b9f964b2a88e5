//! Recorders: how the shading and tracing code reports what it does without paying for
//! it when nobody listens.
//!
//! Every function that a debugger command explains takes a generic `R: Recorder`. Call
//! sites are written `if R::ENABLED { rec.record(...) }`; with [`NoRecord`] the
//! condition is a constant `false`, so the compiler removes the event and the work that
//! builds it, and `render` runs exactly the code it would run without a debugger.

use super::{Bound, Event, MapKind};

/// Receives events from the renderer.
pub trait Recorder {
    /// Whether events are wanted at all.
    const ENABLED: bool;
    /// Whether gather events should carry the full table of gathered photons.
    const DETAIL: bool;
    /// Takes one event.
    fn record(&mut self, event: Event);
    /// Whether the recorder counts what stopped each photon gather (one increment per
    /// gather, cheap enough for `render`'s summary).
    const COUNTS: bool = false;
    /// Counts one gather of `map` that `bound` stopped.
    #[inline(always)]
    fn gather_bound(&mut self, _map: MapKind, _bound: Bound) {}
}

/// Counts, per map, the gathers and those stopped by the maximum radius; records
/// nothing else. `render` uses it for the warning about gathers that stop at the radius.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct GatherCounts {
    /// Gathers of the global map, and how many of them reached the maximum radius.
    pub global: (u64, u64),
    /// The same for the caustic map.
    pub caustic: (u64, u64),
}

impl GatherCounts {
    /// The counts of `map`: (gathers, stopped by the maximum radius).
    pub fn of(&self, map: MapKind) -> (u64, u64) {
        match map {
            MapKind::Global => self.global,
            MapKind::Caustic => self.caustic,
        }
    }

    /// The sum of two counts.
    pub fn plus(self, o: GatherCounts) -> GatherCounts {
        GatherCounts {
            global: (self.global.0 + o.global.0, self.global.1 + o.global.1),
            caustic: (self.caustic.0 + o.caustic.0, self.caustic.1 + o.caustic.1),
        }
    }
}

impl Recorder for GatherCounts {
    const ENABLED: bool = false;
    const DETAIL: bool = false;
    const COUNTS: bool = true;
    #[inline(always)]
    fn record(&mut self, _event: Event) {}
    #[inline(always)]
    fn gather_bound(&mut self, map: MapKind, bound: Bound) {
        let c = match map {
            MapKind::Global => &mut self.global,
            MapKind::Caustic => &mut self.caustic,
        };
        c.0 += 1;
        c.1 += (bound == Bound::Radius) as u64;
    }
}

/// The recorder of a plain render: records nothing, costs nothing.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoRecord;

impl Recorder for NoRecord {
    const ENABLED: bool = false;
    const DETAIL: bool = false;
    #[inline(always)]
    fn record(&mut self, _event: Event) {}
}

/// Keeps every event, in order, with full detail.
#[derive(Clone, Debug, Default)]
pub struct EventLog {
    /// The events so far.
    pub events: Vec<Event>,
}

impl Recorder for EventLog {
    const ENABLED: bool = true;
    const DETAIL: bool = true;
    fn record(&mut self, event: Event) {
        self.events.push(event);
    }
}
