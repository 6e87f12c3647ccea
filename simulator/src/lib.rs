//! The simulated single-leg testbed of testbed-sim and the readings of its recordings: a crate
//! of its own below the gates (`validation`), the fitters (`identify`), the campaigns and the
//! command line, so that none of those can be imported from here (it does not depend on them).
//!
//! - [`sim`]: the testbed (rapier3d from a URDF), the emergent soil, sensors, messages, the
//!   MCAP recorder, scenarios and the run loop with its `StepObserver`.
//! - [`readings`]: a run's sensor readings decoded from its recorded messages, the stroke
//!   window and force domain, and the statistics the layers above share.
//! - [`names`], [`output`]: file stems, and outputs that appear whole or not at all.
//! - [`terramech`], [`data`], [`rng`], …: re-exported from `testbed-model`.
#![warn(missing_docs)]

pub mod names;
pub mod output;
pub mod readings;
pub mod sim;

// The analytic model (crate `testbed-model`), at the paths the simulator names it by.
pub use testbed_model::{analysis, data, query, report, rng, terramech};
