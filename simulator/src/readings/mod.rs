//! Readings: what a run's sensors said, decoded from its recorded messages, and the few
//! reductions every consumer of them shares. Below the gates (`validation`), the fitters
//! (`identify`) and the campaigns, above nothing but the simulator, so that those three read
//! a recording one way and never import each other.
//!
//! - [`capture`]: the decoder from a recording's messages to time series of sensor readings
//!   ([`Capture`], [`CaptureRecorder`], [`capture_run`]).
//! - [`window`]: a stroke's state over a window of readings ([`Window`]), the stroke window
//!   and the force domain where the model and the emergent soil are compared
//!   ([`STROKE_WINDOW_DEG`], [`in_force_domain`]), the model's leg state there ([`leg_state`]).
//! - [`stats`]: least-squares slopes and accelerations, the 95 % normal quantile [`Z95`].
//! - [`masses`]: the link masses the closed forms need, from the URDF.

pub mod capture;
pub mod masses;
pub mod stats;
pub mod window;

pub use capture::{Capture, CaptureRecorder, WrenchSample, capture_run};
pub use masses::{Masses, masses};
pub use stats::{RunningSlope, Z95, acceleration, slope};
pub use window::{FORCE_DOMAIN_MIN_SLIP, STROKE_WINDOW_DEG, Window, in_force_domain, leg_state, window_mean};
