//! Soil parameters, grouped as the laws that use them.
//!
//! All fields are SI and angles are radians. Degrees exist only at the edges (data files, CLI),
//! where `data::soils` converts them. The record is constant during a run: soil *memory*
//! (plastic sinkage, accumulated shear) lives in per-run state elsewhere.

use super::error::{ParamError, check_non_negative, check_positive, check_range};

/// The constants of one soil, as used by every law in [`crate::terramech`].
#[derive(Debug, Clone, PartialEq)]
pub struct Soil {
    /// Cohesion c (Mohr–Coulomb) [Pa], ≥ 0.
    pub cohesion: f64,
    /// Internal friction angle φ [rad], in (0, π/2).
    pub friction_angle: f64,
    /// Bulk density ρ [kg/m³], > 0. Unit weight is γ = ρ g.
    pub bulk_density: f64,
    /// Bekker cohesive modulus k_c [N/m^(n+1)], ≥ 0.
    pub k_c: f64,
    /// Bekker frictional modulus k_φ [N/m^(n+2)], ≥ 0 (k_c and k_φ not both zero).
    pub k_phi: f64,
    /// Bekker sinkage exponent n [-], > 0 (typically 0.5–1.3).
    pub n: f64,
    /// Janosi–Hanamoto shear deformation modulus K measured on the reference plate [m], > 0.
    pub shear_modulus_ref: f64,
    /// Contact area of the plate on which `shear_modulus_ref` was measured [m²], > 0.
    /// Godbole–Alcock scaling (eq. 4) needs it.
    pub shear_ref_area: f64,
    /// Soil–tool (soil–leg) friction angle δ [rad], in [0, φ].
    pub soil_tool_friction: f64,
    /// Soil–tool adhesion c_a [Pa], in [0, c].
    pub adhesion: f64,
}

impl Soil {
    /// Validates every field; the error names the field in user-facing units.
    pub fn validate(&self) -> Result<(), ParamError> {
        check_non_negative("cohesion_pa", self.cohesion)?;
        check_range(
            "friction_angle_deg",
            self.friction_angle.to_degrees(),
            0.0,
            true,
            90.0,
            true,
        )?;
        check_positive("bulk_density_kg_m3", self.bulk_density)?;
        check_non_negative("kc", self.k_c)?;
        check_non_negative("kphi", self.k_phi)?;
        if self.k_c == 0.0 && self.k_phi == 0.0 {
            return Err(ParamError::new(
                "kphi",
                self.k_phi,
                "> 0 when kc = 0 (the soil must have some bearing stiffness)",
            ));
        }
        check_positive("n", self.n)?;
        check_positive("shear_modulus_k_m", self.shear_modulus_ref)?;
        check_positive("k_ref_plate_area_m2", self.shear_ref_area)?;
        check_range(
            "soil_tool_friction_deg",
            self.soil_tool_friction.to_degrees(),
            0.0,
            false,
            90.0,
            true,
        )?;
        check_non_negative("adhesion_pa", self.adhesion)?;
        // An interface stronger than the soil shears in the soil instead: δ ≤ φ, c_a ≤ c.
        if self.soil_tool_friction > self.friction_angle * (1.0 + 1e-12) {
            return Err(ParamError::new(
                "soil_tool_friction_deg",
                self.soil_tool_friction.to_degrees(),
                format!(
                    "≤ friction_angle_deg = {} (a rougher interface shears in the soil)",
                    self.friction_angle.to_degrees()
                ),
            ));
        }
        if self.adhesion > self.cohesion * (1.0 + 1e-12) {
            return Err(ParamError::new(
                "adhesion_pa",
                self.adhesion,
                format!(
                    "≤ cohesion_pa = {} (a stickier interface shears in the soil)",
                    self.cohesion
                ),
            ));
        }
        Ok(())
    }

    /// Unit weight γ = ρ g [N/m³] under gravity `g` [m/s²].
    pub fn unit_weight(&self, g: f64) -> f64 {
        self.bulk_density * g
    }

    /// K on a plate or foot of `area` [m²]: the reference K scaled by Godbole–Alcock (paper
    /// eq. 4) [m].
    pub fn shear_modulus_at(&self, area: f64) -> f64 {
        super::godbole_alcock::scaled_shear_modulus(self.shear_modulus_ref, self.shear_ref_area, area)
    }
}
