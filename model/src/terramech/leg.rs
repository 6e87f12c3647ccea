//! One leg in stance: all four LPTPT forces at a given load, slip and sinkage.
//!
//! ```text
//! soil force per leg = Ho + Fd + Fa + Ff          (paper section 2.2; Table 1's "Soil Force on Leg")
//! ```
//! Ho acts on the foot base, Fd on the face of the foot cutting through the soil, Fa on the
//! shank's trailing face, Ff on the foot's two flanks. All are horizontal components, positive
//! forward (thrust), Fa with the paper's sign (see [`super::rankine`]).

use super::error::{ParamError, check_non_negative, check_positive, check_range};
use super::foot::LegGeometry;
use super::janosi_hanamoto;
use super::rankine::{self, Active};
use super::reece::{self, Draught, DraughtInput, DraughtModel};
use super::side_friction::{self, SideFriction};
use super::soil::Soil;

/// Modelling choices the paper leaves open, with the defaults that reproduce its Table 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ModelOptions {
    /// N-factors for the draught (default: McKyes 2-D).
    pub draught: DraughtModel,
    /// Keep the tension zone in the active pressure (default: true, as the paper's negative Fa implies).
    pub active_tension: bool,
}

impl Default for ModelOptions {
    fn default() -> Self {
        ModelOptions {
            draught: DraughtModel::Planar2d,
            active_tension: true,
        }
    }
}

/// Smallest stepping angle the model accepts [deg]. Below about 19.5° McKyes' adhesion factor
/// can make the passive force negative even with c_a ≤ c (2 − cot²α / 4 > 0 is what keeps it
/// positive); legs in walking stance are far steeper, and the paper works at α ≈ 90°.
pub const MIN_STEPPING_ANGLE_DEG: f64 = 20.0;

/// Checks a stepping angle in degrees against the model's range [20, 90] (`field` names it).
pub fn check_stepping_angle_deg(field: &str, deg: f64) -> Result<(), ParamError> {
    check_range(field, deg, MIN_STEPPING_ANGLE_DEG, false, 90.0, false)
}

/// The state of one stance leg.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegState {
    /// Gravity g [m/s²], > 0.
    pub gravity: f64,
    /// Normal load on the foot W [N], ≥ 0.
    pub load: f64,
    /// Slip ratio i = 1 − V/Vt [-], in [0, 1].
    pub slip: f64,
    /// Sinkage z of the foot base below the surface [m], ≥ 0.
    pub sinkage: f64,
    /// Stepping angle α of the leg from the horizontal [rad], in [20°, 90°].
    pub stepping_angle: f64,
    /// Surcharge on the soil surface q [Pa], ≥ 0 (normally 0).
    pub surcharge: f64,
}

impl LegState {
    /// Validates each field; errors are in user-facing units.
    pub fn validate(&self) -> Result<(), ParamError> {
        check_positive("gravity_m_s2", self.gravity)?;
        check_non_negative("leg_load_n", self.load)?;
        check_range("slip", self.slip, 0.0, false, 1.0, false)?;
        check_non_negative("sinkage_m", self.sinkage)?;
        check_stepping_angle_deg("stepping_angle_deg", self.stepping_angle.to_degrees())?;
        check_non_negative("surcharge_pa", self.surcharge)
    }
}

/// The four horizontal force components on one leg [N].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegForces {
    /// Soil shear thrust Ho on the foot base.
    pub shear_ho: f64,
    /// Draught Fd (horizontal component of Reece's resultant).
    pub draught_fd: f64,
    /// Active force Fa (signed, see [`super::rankine`]).
    pub active_fa: f64,
    /// Side friction Ff.
    pub friction_ff: f64,
}

impl LegForces {
    /// Soil force per leg Ho + Fd + Fa + Ff [N].
    pub fn total(&self) -> f64 {
        self.shear_ho + self.draught_fd + self.active_fa + self.friction_ff
    }
}

/// A leg evaluation with the intermediate values a report needs to be recomputable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegEvaluation {
    /// The force components.
    pub forces: LegForces,
    /// Shear modulus K scaled to this foot [m] (eq. 4).
    pub shear_modulus: f64,
    /// The draught solution (β*, N-factors).
    pub draught: Draught,
    /// The active-force solution.
    pub active: Active,
    /// The side-friction solution.
    pub friction: SideFriction,
}

/// Evaluates Ho, Fd, Fa and Ff for one leg.
///
/// The soil, leg and state are assumed individually valid (their `validate`); the one check
/// that needs all three, that a failure wedge exists, is made here.
pub fn evaluate_leg(
    soil: &Soil,
    leg: &LegGeometry,
    state: &LegState,
    options: &ModelOptions,
) -> Result<LegEvaluation, ParamError> {
    let foot = &leg.foot;
    let gamma = soil.unit_weight(state.gravity);

    // Ho: Mohr–Coulomb + Janosi–Hanamoto over the foot base, K scaled to the foot (eqs. 3–7).
    let k = soil.shear_modulus_at(foot.area());
    // tan φ once, for Mohr–Coulomb here and the wedge's cot φ in the draught.
    let tan_phi = soil.friction_angle.tan();
    let ho = janosi_hanamoto::foot_thrust_tan(foot, soil.cohesion, tan_phi, state.load, state.slip, k);

    // Fd: Reece's equation on the face the foot presents to the soil (eq. 2).
    let draught = reece::draught_tan(
        options.draught,
        &DraughtInput {
            rake: state.stepping_angle,
            phi: soil.friction_angle,
            delta: soil.soil_tool_friction,
            unit_weight: gamma,
            cohesion: soil.cohesion,
            adhesion: soil.adhesion,
            surcharge: state.surcharge,
            depth: state.sinkage,
            width: foot.width(),
        },
        tan_phi,
    )?;

    // Fa: Rankine active pressure on the shank's trailing face.
    let active = rankine::active_force(
        gamma,
        soil.cohesion,
        soil.friction_angle,
        state.surcharge,
        state.sinkage,
        leg.leg_width,
        options.active_tension,
    );

    // Ff: adhesion and at-rest friction on the two flanks of the foot.
    let friction = side_friction::side_friction(
        soil.adhesion,
        soil.soil_tool_friction,
        soil.friction_angle,
        gamma,
        state.surcharge,
        state.sinkage,
        foot.length(),
    );

    Ok(LegEvaluation {
        forces: LegForces {
            shear_ho: ho,
            draught_fd: draught.horizontal,
            active_fa: active.force,
            friction_ff: friction.force,
        },
        shear_modulus: k,
        draught,
        active,
        friction,
    })
}
