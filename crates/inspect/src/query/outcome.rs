//! What one photon test of a search did, as a query step names it.

use photonscope_core::photon::{Consider, Reject};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// What happened to a photon the search tested: a name for each of the kd-tree's
/// [`Consider`] outcomes (a refusal by its reason), shared by SPPM's grid search.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum TestOutcome {
    /// Not closer than the current radius.
    Outside,
    /// Added to the heap.
    Inserted,
    /// Added to the full heap, evicting the farthest photon held.
    InsertedEvicting,
    /// Refused: it arrived from behind the query surface.
    RejectedBehind,
    /// Refused: its surface normal disagrees with the query's.
    RejectedNormal,
    /// Refused: the estimate does not use its class.
    RejectedExcluded,
}

impl TestOutcome {
    /// The outcome of a kd-tree test.
    pub fn of(c: Consider) -> Self {
        match c {
            Consider::Outside => TestOutcome::Outside,
            Consider::Inserted => TestOutcome::Inserted,
            Consider::Evicting(_) => TestOutcome::InsertedEvicting,
            Consider::Rejected(r) => TestOutcome::rejected(r),
        }
    }

    /// A refusal for `why`.
    pub fn rejected(why: Reject) -> Self {
        match why {
            Reject::Behind => TestOutcome::RejectedBehind,
            Reject::Normal => TestOutcome::RejectedNormal,
            Reject::Excluded => TestOutcome::RejectedExcluded,
        }
    }
}
