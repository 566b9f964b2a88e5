//! A rendered frame and its gather counts as bytes and back, bit for bit (the run
//! cache keeps render's frame, and check's reference frames, so).

use super::{Frame, PixelAnomalies};
use crate::persist::{Persist, Reader, Writer};
use crate::record::GatherCounts;
use glam::Vec3;

impl Persist for Frame {
    fn put(&self, w: &mut Writer) {
        let Frame {
            width,
            height,
            pixels,
            anomalies,
        } = self;
        width.put(w);
        height.put(w);
        pixels.put(w);
        anomalies.put(w);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        let width = u32::take(r)?;
        let height = u32::take(r)?;
        let pixels: Vec<Vec3> = Vec::take(r)?;
        if pixels.len() != width as usize * height as usize {
            return None;
        }
        Some(Frame {
            width,
            height,
            pixels,
            anomalies: PixelAnomalies::take(r)?,
        })
    }
}

impl Persist for PixelAnomalies {
    fn put(&self, w: &mut Writer) {
        self.count.put(w);
        self.first.put(w);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        Some(PixelAnomalies {
            count: u64::take(r)?,
            first: Persist::take(r)?,
        })
    }
}

impl Persist for GatherCounts {
    fn put(&self, w: &mut Writer) {
        let GatherCounts { global, caustic } = self;
        global.put(w);
        caustic.put(w);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        Some(GatherCounts {
            global: <(u64, u64)>::take(r)?,
            caustic: <(u64, u64)>::take(r)?,
        })
    }
}
