//! A leg's LPTPT model prepared once for a soil, leg, gravity and stepping angle, so that
//! each evaluation does only the work that depends on load, slip, sinkage and surcharge.
//!
//! Same equations as [`evaluate_leg`](super::evaluate_leg), which stays the straightforward
//! reference (tests compare the two to 1e-12 relative). Precomputed: K scaled to the foot
//! (Godbole–Alcock), tan φ, the planar wedge's constants ([`PlanarWedge`]: β* in closed form, no
//! trigonometry per call), Rankine's K_a and √K_a, and Jáky's K₀ tan δ. What remains per call
//! is one `expm1` (eq. 7), one square root (β*) and arithmetic. A disc foot's Ho and the 3-D
//! draught factors fall back to the reference functions.

use super::error::ParamError;
use super::janosi_hanamoto::{self, mobilised_fraction};
use super::reece::{self, DraughtInput, DraughtModel, PlanarWedge};
use super::{FootShape, LegForces, LegGeometry, LegState, ModelOptions, Soil, rankine, side_friction};

/// A leg's forces that depend on sinkage and surcharge alone [N] ([`LegForces`]' but Ho).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SinkageForces {
    /// Draught Fd.
    pub draught_fd: f64,
    /// Active force Fa (signed).
    pub active_fa: f64,
    /// Side friction Ff.
    pub friction_ff: f64,
}

impl SinkageForces {
    /// The leg's four forces with Ho = `shear_ho` [N].
    pub fn with_thrust(&self, shear_ho: f64) -> LegForces {
        LegForces {
            shear_ho,
            draught_fd: self.draught_fd,
            active_fa: self.active_fa,
            friction_ff: self.friction_ff,
        }
    }
}

/// The prepared model of one leg (constant; evaluate with [`LegModel::forces`]).
#[derive(Debug, Clone, PartialEq)]
pub struct LegModel {
    soil: Soil,
    leg: LegGeometry,
    gravity: f64,
    stepping_angle: f64,
    options: ModelOptions,
    /// γ = ρ g [N/m³].
    gamma: f64,
    /// K scaled to the foot [m].
    k: f64,
    tan_phi: f64,
    /// The planar wedge, when its closed form applies.
    wedge: Option<PlanarWedge>,
    /// sin(α + δ): Fd = F sin(α + δ).
    sin_rake_delta: f64,
    ka: f64,
    sqrt_ka: f64,
    /// K₀ tan δ of the side friction.
    k0_tan_delta: f64,
}

impl LegModel {
    /// Prepares the model; errors where no planar failure wedge exists (α + δ + φ ≥ 180°).
    pub fn new(
        soil: &Soil,
        leg: &LegGeometry,
        gravity: f64,
        stepping_angle: f64,
        options: &ModelOptions,
    ) -> Result<LegModel, ParamError> {
        let probe = DraughtInput {
            rake: stepping_angle,
            phi: soil.friction_angle,
            delta: soil.soil_tool_friction,
            unit_weight: soil.unit_weight(gravity),
            cohesion: soil.cohesion,
            adhesion: soil.adhesion,
            surcharge: 0.0,
            depth: 0.0,
            width: leg.foot.width(),
        };
        reece::check_wedge(&probe)?;
        let ka = rankine::active_coefficient(soil.friction_angle);
        let tan_phi = soil.friction_angle.tan();
        Ok(LegModel {
            soil: soil.clone(),
            leg: *leg,
            gravity,
            stepping_angle,
            options: *options,
            gamma: soil.unit_weight(gravity),
            k: soil.shear_modulus_at(leg.foot.area()),
            tan_phi,
            wedge: match options.draught {
                DraughtModel::Planar2d => PlanarWedge::with_tan_phi(
                    stepping_angle,
                    soil.friction_angle,
                    tan_phi,
                    soil.soil_tool_friction,
                ),
                DraughtModel::SideCrescent3d => None,
            },
            sin_rake_delta: (stepping_angle + soil.soil_tool_friction).sin(),
            ka,
            sqrt_ka: ka.sqrt(),
            k0_tan_delta: side_friction::at_rest_coefficient(soil.friction_angle)
                * soil.soil_tool_friction.tan(),
        })
    }

    /// Ho, Fd, Fa and Ff [N] at leg load `load` [N], slip ratio `slip`, sinkage `sinkage` [m]
    /// and surcharge `surcharge` [Pa] (the same inputs as [`LegState`]).
    pub fn forces(&self, load: f64, slip: f64, sinkage: f64, surcharge: f64) -> LegForces {
        self.forces_at_fraction(load, self.shear_fraction(slip), sinkage, surcharge)
    }

    /// The mobilised fraction of the Mohr–Coulomb thrust at `slip`: Ho / (A c + W tan φ),
    /// eq. 7's bracket for a rectangle, the disc integral over A for a disc. It depends on
    /// slip alone, so a grid computes it once per slip.
    pub fn shear_fraction(&self, slip: f64) -> f64 {
        match self.leg.foot {
            FootShape::Rectangle { length, .. } => mobilised_fraction(slip * length / self.k),
            FootShape::Circle { radius } => {
                janosi_hanamoto::disc_integral(radius, slip, self.k) / self.leg.foot.area()
            }
        }
    }

    /// [`forces`](Self::forces) with the slip given as its [`shear_fraction`](Self::shear_fraction).
    pub fn forces_at_fraction(&self, load: f64, fraction: f64, sinkage: f64, surcharge: f64) -> LegForces {
        self.sinkage_forces(sinkage, surcharge)
            .with_thrust(self.thrust_at_fraction(load, fraction))
    }

    /// Ho [N] at leg load `load` [N] and mobilised fraction `fraction` ([`shear_fraction`](Self::shear_fraction)).
    pub fn thrust_at_fraction(&self, load: f64, fraction: f64) -> f64 {
        (self.leg.foot.area() * self.soil.cohesion + load * self.tan_phi) * fraction
    }

    /// Fd, Fa and Ff [N] at sinkage `sinkage` [m] and surcharge `surcharge` [Pa]: what depends
    /// on neither load nor slip, so that a grid computes it once per sinkage.
    pub fn sinkage_forces(&self, sinkage: f64, surcharge: f64) -> SinkageForces {
        let s = &self.soil;
        let foot = &self.leg.foot;
        let z = sinkage;

        let w = 0.5 * self.gamma * z + surcharge;
        let weighted = self.gamma * z + s.cohesion + surcharge + s.adhesion > 0.0;
        let closed = self.wedge.and_then(|wedge| {
            if weighted {
                wedge.optimum(w, s.cohesion, s.adhesion)
            } else {
                // No weights: the force is zero whatever β is.
                Some((0.0, 0.0))
            }
        });
        let fd = match closed {
            Some((_, g)) => foot.width() * z * g * self.sin_rake_delta,
            None => self.reference_draught(sinkage, surcharge),
        };

        let fa = self.leg.leg_width
            * rankine::active_force_per_width(
                self.ka,
                self.sqrt_ka,
                self.gamma,
                s.cohesion,
                surcharge,
                z,
                self.options.active_tension,
            );
        let ff = side_friction::side_friction_force(
            s.adhesion,
            self.k0_tan_delta,
            self.gamma,
            surcharge,
            z,
            foot.length(),
        );

        SinkageForces {
            draught_fd: fd,
            active_fa: fa,
            friction_ff: ff,
        }
    }

    /// Fd by the reference path (3-D factors, φ ≈ 0, or a minimum on the β = 90° boundary).
    fn reference_draught(&self, sinkage: f64, surcharge: f64) -> f64 {
        let state = LegState {
            gravity: self.gravity,
            load: 0.0,
            slip: 0.0,
            sinkage,
            stepping_angle: self.stepping_angle,
            surcharge,
        };
        // The wedge was checked in `new`, so the reference cannot refuse.
        super::evaluate_leg(&self.soil, &self.leg, &state, &self.options)
            .map_or(f64::NAN, |e| e.forces.draught_fd)
    }
}
