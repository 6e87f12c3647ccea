//! testbed-model: LPTPT, the analytic model of the traction a walking rover gets from a
//! deformable soil, with no simulator in its dependency tree (no rapier, no rerun): what the
//! `testbed-sim` command line, its simulated testbed and a Python notebook share.
//!
//! - [`terramech`]: the LPTPT analytic model, pure and engine-free (SI, radians inside).
//! - [`data`]: the soil and vehicle databases (TOML with sources), loaded with errors that
//!   name the file, line and field. Degrees and millimetres are converted here, at the edge.
//! - [`analysis`]: sweeps, soil-population bounds, Monte-Carlo percentiles, go/no-go.
//! - [`query`]: the questions as users spell them (ids, names, degrees, mm), checked once for
//!   the command line and the Python package alike.
//! - [`report`]: the answers as serialisable structures (the CLI's JSON, Python's dicts).
//! - [`rng`]: the seeded random streams that the Monte-Carlo analysis and the simulated
//!   sensors' noise both draw from.
#![warn(missing_docs)]

pub mod analysis;
pub mod data;
pub mod query;
pub mod report;
pub mod rng;
pub mod terramech;
