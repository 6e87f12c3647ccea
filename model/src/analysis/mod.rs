//! Trafficability analysis on top of the analytic model (paper section 3): sweeps over one
//! axis, soil-population bounds and Monte-Carlo percentiles, and go/no-go for a slope.
//!
//! Pure functions like [`crate::terramech`]: no I/O. Sweeps run in parallel (rayon) and report
//! progress through a caller-supplied callback, so the CLI can draw a bar and tests need none.

pub mod assess;
pub mod grid;
pub mod population;
pub mod sweep;
