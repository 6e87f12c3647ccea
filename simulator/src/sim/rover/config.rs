//! A rover run's settings, in SI: the gait and its speed, the floor, the step; and their checks.

use testbed_model::data::Rover;
use testbed_model::terramech::error::{ParamError, check_positive, check_range};

use super::gait::RoverGait;
use crate::sim::soil_contact::ContactModel;

/// What the feet stand on.
#[derive(Debug, Clone, PartialEq)]
pub enum Floor {
    /// rapier's contacts with a flat rigid floor at z = 0, Coulomb friction μ.
    Rigid {
        /// Friction coefficient between foot and floor, > 0.
        friction: f64,
    },
    /// The emergent soil ([`crate::sim::soil_contact`]), one height field under every foot.
    Soil(ContactModel),
}

/// A rover run's settings.
#[derive(Debug, Clone, PartialEq)]
pub struct RoverConfig {
    /// The gait.
    pub gait: RoverGait,
    /// Commanded body speed along the body's X [m/s], ≥ 0 (0: the rover stands).
    pub speed: f64,
    /// Stride: each stance foot's travel in the body frame [m], > 0.
    pub stride: f64,
    /// Swing lift above the stance path [m], > 0.
    pub lift: f64,
    /// The hips' commanded height above the undisturbed surface [m], > 0.
    pub body_height: f64,
    /// Each foot's neutral distance out from its hip, in the leg's mounting direction [m].
    pub reach: f64,
    /// Standing time before the gait starts [s], ≥ 0.
    pub stand: f64,
    /// Time step [s], in (0, 0.01].
    pub dt: f64,
    /// Gravity [m/s²], > 0.
    pub gravity: f64,
    /// Floor tilt [rad], in (−45°, 45°): uphill along +X.
    pub tilt: f64,
    /// The joint error [rad] at which a servo reaches its torque limit: stiffness = limit / this.
    pub servo_saturation: f64,
    /// Gain [1/s] of the body-height hold (the stance legs' common extension).
    pub height_gain: f64,
    /// The crawl's body sway across travel [m], ≥ 0 and under the reach less the coxa (the
    /// other gaits do not sway: [`super::gait::GaitPlan::sway`]).
    pub sway: f64,
    /// What the feet stand on.
    pub floor: Floor,
}

/// The crawl's default sway [m] for feet `reach` [m] out from their hips: a fifth of the feet's
/// distance from the centre line.
pub fn default_sway(rover: &Rover, reach: f64) -> f64 {
    0.2 * (rover.hips[0][1] + reach)
}

impl RoverConfig {
    /// Defaults for `rover` on `floor`: the nominal posture (femur level, tibia vertical, the
    /// hips a tibia above the soil), a stride of a third of the tibia, a lift of a quarter of it, at
    /// a tenth of a body length per second, one second standing, dt = 1 ms.
    pub fn for_rover(rover: &Rover, gait: RoverGait, floor: Floor, gravity: f64) -> RoverConfig {
        let [c, f, t] = rover.links.map(|l| l.length);
        RoverConfig {
            gait,
            speed: 0.1 * rover.body_size[0],
            stride: t / 3.0,
            lift: 0.25 * t,
            body_height: t,
            reach: c + f,
            stand: 1.0,
            dt: 1e-3,
            gravity,
            tilt: 0.0,
            servo_saturation: 0.05,
            height_gain: 5.0,
            // A fifth of the feet's distance from the centre line: the crawl's worst margin
            // 1.3 mm without it, 7.3 mm with it (gait.rs).
            sway: default_sway(rover, c + f),
            floor,
        }
    }

    /// The gait's cycle period [s]: the stance covers the stride at the commanded speed,
    /// T = S / (β v); infinite standing still.
    pub fn period(&self, duty: f64) -> f64 {
        self.stride / (duty * self.speed)
    }

    /// Checks every value; errors name the field, the value and what is allowed.
    pub fn check(&self, rover: &Rover) -> Result<(), ParamError> {
        check_range("speed_m_s", self.speed, 0.0, false, 10.0, false)?;
        check_positive("stride_m", self.stride)?;
        check_positive("lift_m", self.lift)?;
        let [c, f, t] = rover.links.map(|l| l.length);
        check_range("body_height_m", self.body_height, 0.0, true, f + t, true)?;
        check_range("reach_m", self.reach, c, true, c + f + t, true)?;
        check_range("stand_s", self.stand, 0.0, false, 3600.0, false)?;
        // The inner feet, moved in towards their hips by the sway, stay outboard of the coxa.
        check_range("sway_m", self.sway, 0.0, false, self.reach - c, true)?;
        check_range("dt_s", self.dt, 0.0, true, 0.01, false)?;
        check_positive("gravity_m_s2", self.gravity)?;
        let q = std::f64::consts::FRAC_PI_4;
        check_range("tilt_rad", self.tilt, -q, true, q, true)?;
        check_range(
            "servo_saturation_rad",
            self.servo_saturation,
            0.0,
            true,
            0.5,
            false,
        )?;
        check_range(
            "height_gain_1_s",
            self.height_gain,
            0.0,
            false,
            0.2 / self.dt,
            false,
        )?;
        match &self.floor {
            Floor::Rigid { friction } => check_range("floor.friction", *friction, 0.0, true, 2.0, false),
            Floor::Soil(model) => model.validate(),
        }
    }
}
