//! Campaigns: many testbed runs of one base scenario over axes (any scenario key), a soil
//! class drawn by Monte Carlo from its published ranges, and seeds; run in parallel, sharded
//! over a cluster's job array, resumed from a manifest, summarised as CSV and Parquet with
//! LPTPT beside every run.
//!
//! - [`spec`]: the campaign file, checked and expanded into runs (a fixed order: axes in file
//!   order, the first slowest, then the soil draw, then the seed).
//! - [`shard`]: the slices a campaign is split into.
//! - [`table`]: one summary row per run, its columns, the manifest, CSV and Parquet.
//! - [`exec`]: one run measured (the stroke window of the sensors, LPTPT at its state), and a
//!   shard's runs over the cores.
//! - [`plots`]: each axis against the soil force and the sinkage, LPTPT over the points.
//! - [`rover`]: a campaign over a rover scenario (its base has `[rover]`): each point's drawbar
//!   protocol walked, one row per tether level, LPTPT's gait-summed pull beside it.

pub mod exec;
pub mod plots;
pub mod rover;
pub mod shard;
pub mod spec;
pub mod table;

pub use shard::Shard;
pub use spec::Campaign;
pub use table::Row;
