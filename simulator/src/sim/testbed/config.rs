//! The testbed's configuration: the names the URDF must have, the carriage's modes, the leg
//! spring and its servo, the hip sweep, and everything constant about a run but the URDF.

use super::GaitCycle;
use crate::sim::soil_contact::ContactModel;

/// Names of the links and joints the simulator drives; the URDF must have them.
pub mod names {
    /// The fixed frame carrying the rails.
    pub const FRAME: &str = "frame";
    /// The carriage on the rails.
    pub const CARRIAGE: &str = "carriage";
    /// The foot.
    pub const FOOT: &str = "foot";
    /// Rail joint (prismatic X).
    pub const RAIL: &str = "rail";
    /// Hip joint (revolute Y).
    pub const HIP: &str = "hip";
    /// Leg spring joint (prismatic along the leg).
    pub const LEG_SPRING: &str = "leg_spring";
    /// The joint carrying the foot on the F/T sensor.
    pub const FOOT_MOUNT: &str = "foot_mount";
    /// The lower leg, below the spring (the potentiometer's frame).
    pub const LOWER_LEG: &str = "lower_leg";
    /// The link the hip turns.
    pub const HIP_LINK: &str = "hip_link";
    /// The F/T sensor link (the frame of its readings).
    pub const FT_SENSOR: &str = "ft_sensor";
}

/// How the carriage moves on its bearings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CarriageMode {
    /// Bearing friction only.
    Free,
    /// Driven at `speed` [m/s] along +X with a drive force limit `max_force` [N].
    Driven {
        /// Set speed [m/s].
        speed: f64,
        /// Drive force limit [N].
        max_force: f64,
    },
    /// A Coulomb brake of `force` [N]: holds until the demand exceeds it, then slips.
    Braked {
        /// Brake force [N].
        force: f64,
    },
}

impl CarriageMode {
    /// `free`, `driven` or `braked`, as recorded.
    pub fn name(&self) -> &'static str {
        match self {
            CarriageMode::Free => "free",
            CarriageMode::Driven { .. } => "driven",
            CarriageMode::Braked { .. } => "braked",
        }
    }
}

/// The sprung telescopic leg and its load servo.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegSpring {
    /// Spring constant k [N/m], > 0.
    pub stiffness: f64,
    /// Spring damping c [N·s/m], ≥ 0 (added to the URDF joint damping).
    pub damping: f64,
    /// Preload at zero compression [N], ≥ 0.
    pub preload: f64,
    /// Leg-load set-point of the servo [N]; `None` holds the spring's base fixed.
    pub load_setpoint: Option<f64>,
    /// Servo gain: base speed per newton of load error [m/(N·s)], ≥ 0.
    pub servo_gain: f64,
    /// What the servo holds at the set-point.
    pub servo_feedback: ServoFeedback,
}

/// The load the leg servo regulates (`[leg] servo_feedback` in a scenario).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ServoFeedback {
    /// The spring's axial load, from the potentiometer.
    #[default]
    Potentiometer,
    /// The vertical load on the soil: the F/T sensor's force turned into the bin frame plus
    /// the foot's weight. A tilted leg passes part of the horizontal thrust along its axis
    /// (F tan θ); this holds the soil's normal load instead.
    VerticalLoad,
}

/// The hip actuator: a position servo following a constant-rate sweep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HipProfile {
    /// Hip angle at t = 0 [rad] (0: leg vertical; positive swings the foot toward −X).
    pub start: f64,
    /// Sweep rate [rad/s] (the foot's stroke speed Vt ≈ rate × leg length).
    pub rate: f64,
    /// Last angle of the sweep [rad]; the hip holds there.
    pub end: f64,
    /// Time the hip holds at `start` before sweeping [s] (lets the foot settle under load).
    pub hold: f64,
    /// Servo stiffness [N·m/rad], > 0. It must be stiff against the soil: at the foot it is
    /// stiffness / L², and the soil's horizontal stiffness at the start of motion is about
    /// (Fd + Fa + Ff) / j_m.
    pub stiffness: f64,
    /// Servo damping [N·m·s/rad], ≥ 0.
    pub damping: f64,
}

impl HipProfile {
    /// When the sweep passes hip angle `angle` [rad] [s] (the hold, then the rate).
    pub fn time_at(&self, angle: f64) -> f64 {
        self.hold + (angle - self.start).abs() / self.rate
    }
}

/// Everything constant about one testbed run except the URDF.
///
/// The default is the mechanism alone: leg lifted 0.6 m clear of the bin, Earth gravity, a
/// free carriage, a 500 N/m spring without servo, the hip held at 0, no soil, dt = 1 ms.
#[derive(Debug, Clone, PartialEq)]
pub struct TestbedConfig {
    /// Height of the rail joint above the soil surface [m] (overrides the URDF origin z).
    pub carriage_height: f64,
    /// Bin tilt θ [rad], uphill along +X.
    pub tilt: f64,
    /// Gravity magnitude [m/s²].
    pub gravity: f64,
    /// Carriage mode at the start (a run may switch it: [`Testbed::set_carriage`]).
    pub carriage: CarriageMode,
    /// The leg spring and servo.
    pub spring: LegSpring,
    /// The hip sweep; `None` locks the hip at 0 (leg vertical).
    pub hip: Option<HipProfile>,
    /// The return stroke that repeats the sweep; `None`: one stroke (needs `hip`).
    pub gait: Option<GaitCycle>,
    /// The soil coupling; `None` runs without soil (tests of the mechanism alone).
    pub contact: Option<ContactModel>,
    /// Time step [s], > 0.
    pub dt: f64,
    /// PGS iterations of the constraint solver per step (one substep), ≥ 1.
    pub solver_iterations: usize,
    /// Keep every joint limit's constraint in the solver, as rapier has it by default, instead
    /// of only near the ends of travel (see `Testbed::arm_limits`). The results are the same
    /// to the bit; this is here so that a test can show it.
    pub limits_always_on: bool,
}

impl Default for TestbedConfig {
    fn default() -> Self {
        TestbedConfig {
            carriage_height: 0.6,
            tilt: 0.0,
            gravity: crate::terramech::gravity::EARTH,
            carriage: CarriageMode::Free,
            spring: LegSpring {
                stiffness: 500.0,
                damping: 2.0,
                preload: 0.0,
                load_setpoint: None,
                servo_gain: 0.0,
                servo_feedback: ServoFeedback::Potentiometer,
            },
            hip: None,
            gait: None,
            contact: None,
            dt: 1e-3,
            solver_iterations: 4,
            limits_always_on: false,
        }
    }
}
