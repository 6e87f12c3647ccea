//! The simulated single-leg testbed (paper section 2.4): a rapier3d world built from
//! `urdf/testbed.urdf`, with the LPTPT soil forces applied to the foot each step.
//!
//! - [`contact_geometry`]: the foot and shank the soil touches, read from a URDF's collisions.
//! - [`soil_contact`]: the foot–soil coupling, engine-free: sinkage, slip and shear state in,
//!   one wrench out, with the soil's memory (plastic sinkage, trench).
//! - [`testbed`]: the rapier world from the URDF: carriage on linear bearings (free, driven,
//!   braked), hip actuator, sprung telescopic leg, F/T sensor, foot.
//! - [`msgs`]: every recorded message, declared once (schema, encoder, decoder); [`cdr`] the
//!   wire format, [`record`] the MCAP writer.
//! - [`sensors`]: F/T sensor, potentiometer, motion capture, encoder: rates and seeded noise.
//! - [`scenario`]: scenario files (TOML) resolved into SI; [`run`]: the run loop;
//!   [`observe`]: the trait through which user code (an on-line estimator) sees each step.

pub mod cdr;
pub mod contact_geometry;
pub mod math;
pub mod msgs;
pub mod observe;
pub mod record;
pub mod replay;
pub mod rover;
pub mod run;
pub mod scenario;
pub mod sensors;
pub mod soil_contact;
pub mod testbed;
pub mod world;
