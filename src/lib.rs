//! testbed-sim: traction of walking rovers on deformable soil.
//!
//! - [`terramech`], [`data`], [`analysis`], [`rng`]: re-exported from the `testbed-model`
//!   crate (`model/`), which has no simulator in its dependencies.
//! - [`terramech`]: the LPTPT analytic model, pure and engine-free (SI, radians inside).
//! - [`data`]: the soil and vehicle databases (TOML with sources), loaded with errors that
//!   name the file, line and field. Degrees and millimetres are converted here, at the edge.
//! - [`identify`]: soil parameters from plate-sinkage and shear tests, with standard errors,
//!   correlations and identifiability verdicts (robust fits, sandwich covariance).
//! - [`analysis`]: sweeps, soil-population bounds, Monte-Carlo percentiles, go/no-go.
//! - [`plot`]: PNG and SVG line charts (plotters).
//! - [`rng`]: the seeded random streams that the Monte-Carlo analysis and the simulated
//!   sensors' noise both draw from (below both, so neither depends on the other).
//! - [`sim`], [`readings`], [`names`], [`output`]: re-exported from the `testbed-simulator`
//!   crate (`simulator/`): the simulated single-leg testbed (rapier3d), scenarios, sensors,
//!   MCAP; a run's readings decoded from its recorded messages, the stroke window and force
//!   domain, and the statistics that validation, identify and campaigns share.
//! - [`validation`]: the simulated testbed checked against the analytic model (CI gate).
//! - [`viewer`]: recordings as rich Rerun recordings.
//! - [`cli`]: the `testbed-sim` command line.
#![warn(missing_docs)]

pub mod campaign;
pub mod cli;
pub mod identify;
pub mod plot;
pub mod validation;
pub mod viewer;

// The analytic model (crate `testbed-model`), at the paths it has always had here.
pub use testbed_model::{analysis, data, query, report, rng, terramech};
// The simulator and its readings (crate `testbed-simulator`, which cannot import the layers
// above it), at the same paths.
pub use testbed_simulator::{names, output, readings, sim};
