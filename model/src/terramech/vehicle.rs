//! A walking vehicle on a soil: leg loads, sinkage, drawbar pull and slope demand.
//!
//! ```text
//! W_leg = m g cos θ / n_stance                    load per stance leg [N]
//! z₀    = Bekker static sinkage of W_leg          (eq. 8)
//! z     = z₀ (1 + i)/(1 − 0.5 i)                  slip sinkage (eqs. 9–10), unless z is given
//! DP    = n_stance × (Ho + Fd + Fa + Ff)          drawbar pull (Table 1: 5 × 1.41, 3 × 1.51)
//! T_req = m g sin θ                               thrust needed to climb a slope θ
//! ```
//! Mass scaling (paper section 3): a vehicle of mass m' has its critical dimensions scaled by
//! (m'/m)^(1/3), i.e. constant construction density.

use super::bekker;
use super::error::{ParamError, check_positive, check_range};
use super::foot::LegGeometry;
use super::gait::Gait;
use super::leg::{LegEvaluation, LegState, ModelOptions, evaluate_leg};
use super::lyasko;
use super::soil::Soil;

/// A legged vehicle's constants.
#[derive(Debug, Clone, PartialEq)]
pub struct Vehicle {
    /// Total mass m [kg], > 0.
    pub mass: f64,
    /// Number of legs, ≥ 2.
    pub legs: u32,
    /// Geometry of each (identical) leg.
    pub leg: LegGeometry,
    /// Default stepping angle α [rad], in [20°, 90°].
    pub stepping_angle: f64,
    /// Gaits the vehicle uses.
    pub gaits: Vec<Gait>,
}

impl Vehicle {
    /// Validates the vehicle's numbers.
    pub fn validate(&self) -> Result<(), ParamError> {
        check_positive("mass_kg", self.mass)?;
        if self.legs < 2 {
            return Err(ParamError::new("legs", self.legs as f64, "an integer ≥ 2"));
        }
        self.leg.validate()?;
        super::leg::check_stepping_angle_deg("stepping_angle_deg", self.stepping_angle.to_degrees())
    }

    /// The same design at mass `mass` [kg]: every length scaled by the cube root of the mass ratio.
    pub fn scaled_to_mass(&self, mass: f64) -> Vehicle {
        let s = (mass / self.mass).cbrt();
        Vehicle {
            mass,
            leg: self.leg.scaled(s),
            ..self.clone()
        }
    }
}

/// Operating conditions of one prediction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Conditions {
    /// Gravity g [m/s²], > 0.
    pub gravity: f64,
    /// Gait in use.
    pub gait: Gait,
    /// Slip ratio i [-], in [0, 1] (1 = no forward motion).
    pub slip: f64,
    /// Sinkage z [m]; `None` means the predicted slip sinkage.
    pub sinkage: Option<f64>,
    /// Stepping angle α [rad], in [20°, 90°].
    pub stepping_angle: f64,
    /// Slope θ [rad], in [0, π/2). Loads use cos θ; the demand is m g sin θ.
    pub slope: f64,
    /// Surcharge q [Pa], ≥ 0.
    pub surcharge: f64,
}

/// A full prediction for one vehicle, soil and set of conditions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prediction {
    /// Legs in stance for the gait.
    pub legs_in_stance: u32,
    /// Load per stance leg W [N].
    pub leg_load: f64,
    /// Bekker static sinkage of that load z₀ [m].
    pub static_sinkage: f64,
    /// Lyasko slip sinkage at the given slip [m].
    pub slip_sinkage: f64,
    /// Sinkage the forces were evaluated at [m] (given, or `slip_sinkage`).
    pub sinkage: f64,
    /// Whether `sinkage` was given rather than predicted.
    pub sinkage_given: bool,
    /// The leg evaluation.
    pub leg: LegEvaluation,
    /// Vehicle drawbar pull DP [N].
    pub drawbar_pull: f64,
    /// Thrust required to climb the slope m g sin θ [N].
    pub required_thrust: f64,
}

/// The legs in stance for the gait and each one's load [N]: the weight's component normal to
/// the slope, W cos θ, shared among them (equal sharing, the paper's assumption). Errors when
/// the gait leaves no leg in stance.
pub(crate) fn stance_load(vehicle: &Vehicle, cond: &Conditions) -> Result<(u32, f64), ParamError> {
    let legs = cond.gait.legs_in_stance(vehicle.legs);
    if legs == 0 {
        return Err(ParamError::new(
            "legs",
            vehicle.legs as f64,
            format!("enough legs for the {} gait", cond.gait),
        ));
    }
    Ok((legs, vehicle.mass * cond.gravity * cond.slope.cos() / legs as f64))
}

/// Predicts the forces, sinkage and drawbar pull. Validates every input first.
pub fn predict(
    vehicle: &Vehicle,
    soil: &Soil,
    cond: &Conditions,
    options: &ModelOptions,
) -> Result<Prediction, ParamError> {
    vehicle.validate()?;
    soil.validate()?;
    check_range("slope_deg", cond.slope.to_degrees(), 0.0, false, 90.0, true)?;
    if let Some(z) = cond.sinkage {
        check_range("sinkage_m", z, 0.0, false, f64::INFINITY, true)?;
    }
    let (legs_in_stance, leg_load) = stance_load(vehicle, cond)?;
    let weight = vehicle.mass * cond.gravity;
    let foot = &vehicle.leg.foot;
    let static_sinkage = bekker::static_sinkage(
        leg_load,
        foot.area(),
        foot.bekker_b(),
        soil.k_c,
        soil.k_phi,
        soil.n,
    );
    let slip_sinkage = lyasko::slip_sinkage(static_sinkage, cond.slip);
    let sinkage = cond.sinkage.unwrap_or(slip_sinkage);

    let state = LegState {
        gravity: cond.gravity,
        load: leg_load,
        slip: cond.slip,
        sinkage,
        stepping_angle: cond.stepping_angle,
        surcharge: cond.surcharge,
    };
    state.validate()?;
    let leg = evaluate_leg(soil, &vehicle.leg, &state, options)?;

    Ok(Prediction {
        legs_in_stance,
        leg_load,
        static_sinkage,
        slip_sinkage,
        sinkage,
        sinkage_given: cond.sinkage.is_some(),
        leg,
        drawbar_pull: legs_in_stance as f64 * leg.forces.total(),
        required_thrust: weight * cond.slope.sin(),
    })
}
