//! The timings table of a run: each stage's wall-clock time, in pipeline order, as
//! `render --timings` prints it and `/api/status` returns it.

use crate::photon::PhotonMaps;
use std::time::Duration;

/// Each stage's wall-clock time, in pipeline order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Timings {
    /// (stage, time) rows.
    pub rows: Vec<(&'static str, Duration)>,
}

impl Timings {
    /// An empty table.
    pub fn new() -> Self {
        Self::default()
    }

    /// Appends a stage.
    pub fn push(&mut self, stage: &'static str, d: Duration) -> &mut Self {
        self.rows.push((stage, d));
        self
    }

    /// Appends the photon stages of `maps`: each map's tracing and balancing and the
    /// irradiance precomputation.
    pub fn photon_stages(&mut self, maps: &PhotonMaps) -> &mut Self {
        self.push("global photon tracing", maps.global.trace_time)
            .push("global map balancing", maps.global.balance_time)
            .push("caustic photon tracing", maps.caustic.trace_time)
            .push("caustic map balancing", maps.caustic.balance_time)
            .push("irradiance precomputation", maps.irradiance_time)
    }

    /// The time of the photon stages of `maps` together.
    pub fn photon_time(maps: &PhotonMaps) -> Duration {
        Timings::new().photon_stages(maps).sum()
    }

    /// The sum of the rows.
    pub fn sum(&self) -> Duration {
        self.rows.iter().map(|r| r.1).sum()
    }

    /// The stages on one line, as render's summary ends: every stage that took time, in
    /// pipeline order, and what the stages leave of the run's wall-clock `total`
    /// ("other": argument checks, stages under half a millisecond), so the parts add up
    /// to the total the line starts with.
    pub fn to_line(&self, total: Duration) -> String {
        let mut out = format!("time: {:.3} s =", total.as_secs_f64());
        let mut first = true;
        // A stage under half a millisecond prints as 0.000: it joins "other".
        let shown: Vec<_> = self
            .rows
            .iter()
            .filter(|(_, d)| d.as_secs_f64() >= 0.0005)
            .collect();
        let other = total.saturating_sub(shown.iter().map(|r| r.1).sum());
        for (name, d) in shown.into_iter().chain([&("other", other)]) {
            let plus = if first { " " } else { " + " };
            first = false;
            out.push_str(&format!("{plus}{name} {:.3}", d.as_secs_f64()));
        }
        out
    }

    /// The table as text, one row per stage and a last row `total`.
    pub fn to_text(&self, total: Duration) -> String {
        let mut out = String::from("timings:\n");
        for (name, d) in self.rows.iter().chain([&("total", total)]) {
            out.push_str(&format!("  {name:<28}{:>9.3} s\n", d.as_secs_f64()));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_line_adds_up_to_the_total() {
        let mut t = Timings::new();
        t.push("scene load + BVH", Duration::from_millis(10))
            .push("global map balancing", Duration::ZERO)
            .push("eye pass", Duration::from_millis(1500));
        assert_eq!(
            t.to_line(Duration::from_millis(1600)),
            "time: 1.600 s = scene load + BVH 0.010 + eye pass 1.500 + other 0.090"
        );
    }
}
