//! The simulated single-leg testbed (paper section 2.4): a rapier3d world built from
//! `urdf/testbed.urdf`, with the LPTPT soil forces applied to the foot each step.
//!
//! - [`soil_contact`]: the foot–soil coupling, engine-free: sinkage, slip and shear state in,
//!   one wrench out, with the soil's memory (plastic sinkage, trench).
//! - [`testbed`]: the rapier world from the URDF: carriage on linear bearings (free, driven,
//!   braked), hip actuator, sprung telescopic leg, F/T sensor, foot.
//!
//! Status: the world, the carriage modes, the sprung leg and the soil coupling exist and are
//! tested; scenarios, the `run` command, sensors with noise and the recording do not yet.

pub mod cdr;
pub(crate) mod math;
pub mod msgs;
pub mod record;
pub mod run;
pub mod scenario;
pub mod sensors;
pub mod soil_contact;
pub mod testbed;
