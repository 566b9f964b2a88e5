//! Which stage of the pipeline each setting feeds: the column of the settings table
//! that lets a command take only the flags of the stages it runs (the command line's
//! per-subcommand table, src/cli/command_settings.rs, lists those stages).

/// A stage of the pipeline, as the settings feed it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Stage {
    /// The photon passes: which maps the method traces (`method`), how many photons
    /// each gets and the seed of every random stream.
    Photons,
    /// The searches of the maps and their estimates: n, the maximum radii, the
    /// estimator and the filter.
    Gather,
    /// The image's size.
    Image,
    /// The camera's samples per pixel and the edges' supersampling.
    Samples,
    /// The longest eye path.
    Depth,
    /// Direct light from area lights: shadow and penumbra rays.
    Direct,
    /// Final gathering: its rays per diffuse hit, and whether they go through the
    /// irradiance cache.
    FinalGather,
    /// The irradiance cache's records: its error bound and spacings.
    Cache,
    /// Stochastic progressive photon mapping's iterations, radii and direct light.
    Sppm,
    /// 8-bit pictures: the exposure applied before encoding.
    Output,
}

impl Stage {
    /// Every stage, in the pipeline's order.
    pub const ALL: [Stage; 10] = [
        Stage::Photons,
        Stage::Gather,
        Stage::Image,
        Stage::Samples,
        Stage::Depth,
        Stage::Direct,
        Stage::FinalGather,
        Stage::Cache,
        Stage::Sppm,
        Stage::Output,
    ];
}

#[cfg(test)]
mod tests {
    use super::Stage;
    use crate::settings_table::SETTINGS;

    /// Every stage is fed by at least one setting (a stage no row names is a mistake in
    /// the table).
    #[test]
    fn every_stage_has_a_setting() {
        for stage in Stage::ALL {
            assert!(
                SETTINGS.iter().any(|s| s.stage == stage),
                "no setting feeds {stage:?}"
            );
        }
    }
}
