//! One leg in stance by resistive force theory: the planar RFT law ([`super::rft`]) integrated
//! over the same idealised leg LPTPT uses, a second model beside LPTPT's four forces.
//!
//! ```text
//! sole:  F = A ζ α(0, γ) z                         a horizontal plate at the sinkage z
//! face:  F = w ζ α(β_f, γ) z² / (2 sin α)          a plate at rake α from the sole's leading
//!                                                  edge to the surface: depths 0…z, length z/sin α
//! β_f = π − α                                      the face rises away from the soil it pushes
//!                                                  (α < 90°: it leans back, as Reece's rake does)
//! ```
//! A is the foot's area, w its width across travel (Reece's w), ζ the medium's scaling [N/m³]
//! under the body's gravity. The stroke moves the leg horizontally through the soil (γ = 0;
//! [`leg_forces_moving`] and [`leg_forces_3d_moving`] take a leg sinking or rising as it
//! pushes, γ = −atan r, the direction the simulated testbed's face moves in): the foot pushes
//! the soil behind it, the soil pushes the leg forward. The forces are positive forward (thrust) and up (lift).
//!
//! **What RFT has and has not.** No shank term: RFT loads leading surfaces only and the
//! shank's other face trails (LPTPT's Fa, Rankine's active pressure on it, has no counterpart).
//! No flank term: the planar law has no stress on faces parallel to the motion (LPTPT's Ff).
//! No slip: the law is fully yielded at any motion, so thrust does not grow with slip (the
//! sole's α(0, 0) is the drag of a plate dragged edgewise, Li et al.'s thin plate; the face
//! takes the leading edge). No cohesion: RFT is fitted on dry cohesionless media, so
//! [`cohesion_share`] says where it applies.
//!
//! **Sinkage.** RFT's own static sinkage is where the sole pressed straight down carries the
//! load, W = ζ z A (α_z(0, π/2) = 1); dragged horizontally the sole carries only
//! α_z(0, 0) = 0.375 of that, so a foot that slips sinks until the lift of its stroke carries
//! the load: [`drag_sinkage`]. A raked face is pushed down by the soil riding over it
//! (α_z(−α, 0) < 0 for α in 55–82°, −0.025 at 68.6°): there the stroke's lift peaks at some
//! depth, and below a load that peak cannot carry, no dragged equilibrium exists.
//!
//! **Idealisation.** As LPTPT's, the face is the foot's width from the sole's edge to the
//! surface: above the foot's own height it is really the shank, narrower. The sole's α(0, 0)
//! is Li et al.'s thin plate dragged edgewise (both faces and its edge), applied to a one-sided
//! sole whose leading edge the face also takes: it may count that edge twice (the sole is 12 %
//! of SAFER-1's RFT thrust in loose poppy seeds).

use super::error::{ParamError, check_positive, check_range};
use super::foot::LegGeometry;
use super::leg::check_stepping_angle_deg;
use super::reece::{self, DraughtInput, DraughtModel};
use super::rft::{self, Coefficients, GENERIC};
use super::rft3d;
use super::soil::Soil;
use super::vehicle::{Conditions, Vehicle, stance_load};

/// Earth's gravity, under which a medium's ζ is measured [m/s²].
pub const ZETA_GRAVITY: f64 = super::gravity::EARTH;

/// Above this share of Reece's passive force from cohesion and adhesion RFT is refused
/// (issue 26: RFT's domain is dry, cohesionless media).
pub const MAX_COHESION_SHARE: f64 = 0.05;

/// The RFT forces on one stance leg [N]: thrust > 0 forward, lift > 0 up.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RftLegForces {
    /// The sole's thrust.
    pub sole_thrust: f64,
    /// The face's thrust (LPTPT's Fd counterpart).
    pub face_thrust: f64,
    /// The sole's lift.
    pub sole_lift: f64,
    /// The face's lift.
    pub face_lift: f64,
}

impl RftLegForces {
    /// Thrust of the leg [N].
    pub fn thrust(&self) -> f64 {
        self.sole_thrust + self.face_thrust
    }

    /// Lift of the leg [N].
    pub fn lift(&self) -> f64 {
        self.sole_lift + self.face_lift
    }
}

/// ζ under gravity `g` [N/m³]: RFT's stresses scale with the medium's weight ρ g |z|
/// (Slonaker et al. 2017, arXiv 1604.02490), so ζ g / g_Earth: an assumption that
/// reduced-gravity experiments have not confirmed (terramechanics.md (f)).
pub fn zeta_at(zeta_earth: f64, g: f64) -> f64 {
    zeta_earth * g / ZETA_GRAVITY
}

/// The face's element angle for a stepping angle `alpha` [rad] (module docs).
pub fn face_angle(alpha: f64) -> f64 {
    rft::wrap_element_angle(std::f64::consts::PI - alpha)
}

/// The RFT forces on a leg at `sinkage` [m] and stepping angle `alpha` [rad] moving
/// horizontally through a medium of scaling `zeta` [N/m³] (already at the body's gravity).
pub fn leg_forces(c: &Coefficients, zeta: f64, leg: &LegGeometry, sinkage: f64, alpha: f64) -> RftLegForces {
    leg_forces_moving(c, zeta, leg, sinkage, alpha, 0.0)
}

/// [`leg_forces`] with the leg moving back through the soil along (−1, `rise`): `rise` [-] is
/// its vertical motion per unit of horizontal motion (> 0 up, < 0 sinking as it pushes), the
/// direction of motion every element's stress depends on (RFT is rate-independent: only the
/// direction enters).
pub fn leg_forces_moving(
    c: &Coefficients,
    zeta: f64,
    leg: &LegGeometry,
    sinkage: f64,
    alpha: f64,
    rise: f64,
) -> RftLegForces {
    let z = sinkage.max(0.0);
    // The leg moves back through the soil (−x): α_x then resists along +x, the thrust.
    let sole = rft::alpha(c, 0.0, -1.0, rise);
    let face = rft::alpha(c, -face_angle(alpha), -1.0, rise);
    let sole_stress = rft::stress(zeta, sole, z);
    let face_per_width = zeta * z * z / (2.0 * alpha.sin());
    let area = leg.foot.area();
    let w = leg.foot.width();
    RftLegForces {
        sole_thrust: -sole_stress.x * area,
        face_thrust: -face.x * face_per_width * w,
        sole_lift: sole_stress.z * area,
        face_lift: face.z * face_per_width * w,
    }
}

/// The 3-D RFT forces on one stance leg ([`super::rft3d`], Agarwal, Goldman & Kamrin 2023) [N]:
/// thrust > 0 forward, lift > 0 up. The same idealised leg as [`leg_forces`], moving back
/// (−x) through the soil, with the flanks the planar law cannot load:
///
/// ```text
/// sole:   n̂ = (0, 0, −1)            area A at depth z
/// face:   n̂ = (−sin α, 0, cos α)    area w z / sin α, from the sole's rear edge to the surface,
///                                   its stress at the mean depth z/2 (exact: linear in depth)
/// flanks: n̂ = (0, ±1, 0)            two of l z, the leg's sides below the surface (LPTPT's Ff's)
/// ```
/// `xi` is ξ_n at the body's gravity [N/m³], `mu_s` the leg's surface friction tan δ.
pub fn leg_forces_3d(xi: f64, mu_s: f64, leg: &LegGeometry, sinkage: f64, alpha: f64) -> Rft3dLegForces {
    leg_forces_3d_moving(xi, mu_s, leg, sinkage, alpha, 0.0)
}

/// [`leg_forces_3d`] with the leg moving back through the soil along (−1, 0, `rise`) (see
/// [`leg_forces_moving`]).
pub fn leg_forces_3d_moving(
    xi: f64,
    mu_s: f64,
    leg: &LegGeometry,
    sinkage: f64,
    alpha: f64,
    rise: f64,
) -> Rft3dLegForces {
    let z = sinkage.max(0.0);
    let back = [-1.0, 0.0, rise];
    let (sa, ca) = alpha.sin_cos();
    let sole = rft3d::stress([0.0, 0.0, -1.0], back, z, xi, mu_s);
    let face = rft3d::stress([-sa, 0.0, ca], back, 0.5 * z, xi, mu_s);
    let flank = rft3d::stress([0.0, 1.0, 0.0], back, 0.5 * z, xi, mu_s);
    let (area, face_area) = (leg.foot.area(), leg.foot.width() * z / sa);
    // The two flanks' sideways stresses cancel; their drag and lift add.
    let flanks_area = 2.0 * leg.foot.length() * z;
    Rft3dLegForces {
        sole_thrust: sole[0] * area,
        face_thrust: face[0] * face_area,
        flank_thrust: flank[0] * flanks_area,
        sole_lift: sole[2] * area,
        face_lift: face[2] * face_area,
        flank_lift: flank[2] * flanks_area,
    }
}

/// The 3-D RFT forces on one stance leg [N] ([`leg_forces_3d`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Rft3dLegForces {
    /// The sole's thrust.
    pub sole_thrust: f64,
    /// The face's thrust (LPTPT's Fd counterpart).
    pub face_thrust: f64,
    /// The two flanks' thrust (LPTPT's Ff counterpart; < 0 is drag).
    pub flank_thrust: f64,
    /// The sole's lift.
    pub sole_lift: f64,
    /// The face's lift.
    pub face_lift: f64,
    /// The flanks' lift.
    pub flank_lift: f64,
}

impl Rft3dLegForces {
    /// Thrust of the leg [N].
    pub fn thrust(&self) -> f64 {
        self.sole_thrust + self.face_thrust + self.flank_thrust
    }

    /// Lift of the leg [N].
    pub fn lift(&self) -> f64 {
        self.sole_lift + self.face_lift + self.flank_lift
    }
}

/// 3-D RFT's static sinkage [m]: the sole pressed straight down carries `load` [N],
/// α_z(0, π/2, 0) ξ_n z A = W.
pub fn static_sinkage_3d(xi: f64, leg: &LegGeometry, load: f64) -> f64 {
    load.max(0.0) / (rft3d::pressed_plate() * xi * leg.foot.area())
}

/// RFT's static sinkage [m]: the sole pressed straight down carries `load` [N], ζ z A = W.
pub fn static_sinkage(zeta: f64, leg: &LegGeometry, load: f64) -> f64 {
    load.max(0.0) / (zeta * leg.foot.area())
}

/// The sinkage [m] at which a leg dragged horizontally at stepping angle `alpha` carries
/// `load` [N] on its lift: the first root of lift(z) = W, lift = a z + b z² (a > 0, the sole's;
/// b the face's, negative at some rakes). `None` where the lift never reaches the load (b < 0
/// and a²/4|b| < W: no dragged equilibrium).
pub fn drag_sinkage(c: &Coefficients, zeta: f64, leg: &LegGeometry, load: f64, alpha: f64) -> Option<f64> {
    let unit = leg_forces(c, zeta, leg, 1.0, alpha);
    let (a, b) = (unit.sole_lift, unit.face_lift);
    let w = load.max(0.0);
    let disc = a * a + 4.0 * b * w;
    // b z² + a z − W = 0, its first non-negative root, in the form without cancellation.
    (disc >= 0.0 && a > 0.0).then(|| 2.0 * w / (a + disc.sqrt()))
}

/// The share of Reece's passive force on the leg's face that cohesion and adhesion make,
/// (c N_c + c_a N_ca) / (γ z N_γ + c N_c + c_a N_ca + q N_q), at `sinkage` [m] and rake
/// `alpha` [rad] under gravity `g`, with the planar wedge's factors at its optimum. 0 for a
/// cohesionless medium; the limit z → 0 for a zero sinkage.
pub fn cohesion_share(
    soil: &Soil,
    leg: &LegGeometry,
    sinkage: f64,
    alpha: f64,
    g: f64,
) -> Result<f64, ParamError> {
    let input = DraughtInput {
        rake: alpha,
        phi: soil.friction_angle,
        delta: soil.soil_tool_friction,
        unit_weight: soil.unit_weight(g),
        cohesion: soil.cohesion,
        adhesion: soil.adhesion,
        surcharge: 0.0,
        depth: sinkage.max(0.0),
        width: leg.foot.width(),
    };
    let f = reece::draught(DraughtModel::Planar2d, &input)?.factors;
    let cohesive = input.cohesion * f.n_c + input.adhesion * f.n_ca;
    let total = input.unit_weight * input.depth * f.n_gamma + cohesive;
    Ok(if total > 0.0 { cohesive / total } else { 0.0 })
}

/// Refuses a soil outside RFT's domain: a cohesion share over [`MAX_COHESION_SHARE`]
/// (`share` from [`cohesion_share`]), or no measured ζ (`zeta`). `soil_id` names it.
pub fn check_domain(soil_id: &str, zeta: Option<f64>, share: f64, sinkage: f64) -> Result<f64, ParamError> {
    if share > MAX_COHESION_SHARE {
        return Err(ParamError::new(
            "cohesion_share",
            share,
            format!(
                "≤ {MAX_COHESION_SHARE}: cohesion and adhesion make {:.1} % of Reece's passive force on \
                 soil '{soil_id}' at {:.2} mm of sinkage, and RFT has no cohesion (fitted on dry, \
                 cohesionless media)",
                100.0 * share,
                sinkage * 1e3
            ),
        ));
    }
    let zeta = zeta.ok_or_else(|| {
        ParamError::new(
            "rft_zeta_n_m3",
            f64::NAN,
            format!("a measured RFT scaling ζ on soil '{soil_id}' (the record has none)"),
        )
    })?;
    check_positive("rft_zeta_n_m3", zeta)?;
    Ok(zeta)
}

/// A vehicle's prediction by RFT: [`leg_forces`] on each stance leg, summed as LPTPT sums.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RftPrediction {
    /// Legs in stance for the gait.
    pub legs_in_stance: u32,
    /// Load per stance leg W [N] (equal shares of m g cos θ, as LPTPT's).
    pub leg_load: f64,
    /// ζ at the conditions' gravity [N/m³].
    pub zeta: f64,
    /// RFT's static sinkage W / (ζ A) [m].
    pub static_sinkage: f64,
    /// RFT's sinkage of a leg dragged through the soil, [`drag_sinkage`] [m]; `None`: no
    /// dragged equilibrium at this rake and load.
    pub drag_sinkage: Option<f64>,
    /// Sinkage the forces were evaluated at [m] (given, or `static_sinkage`).
    pub sinkage: f64,
    /// Whether `sinkage` was given.
    pub sinkage_given: bool,
    /// The cohesive terms' share of Reece's passive force at `sinkage` ([`cohesion_share`]).
    pub cohesion_share: f64,
    /// The forces on one stance leg.
    pub leg: RftLegForces,
    /// Drawbar pull: the stance legs' summed thrust [N].
    pub drawbar_pull: f64,
    /// 3-D RFT's medium scaling ξ_n from the soil's density and tan φ at the conditions'
    /// gravity [N/m³] ([`rft3d::xi_n`]; not from the measured ζ).
    pub xi_n: f64,
    /// 3-D RFT's static sinkage at ξ_n [m] ([`static_sinkage_3d`]).
    pub static_sinkage_3d: f64,
    /// 3-D RFT's forces on one stance leg at `sinkage` ([`leg_forces_3d`]).
    pub leg_3d: Rft3dLegForces,
    /// 3-D RFT's drawbar pull: the stance legs' summed thrust [N].
    pub drawbar_pull_3d: f64,
    /// Thrust required to climb the slope m g sin θ [N].
    pub required_thrust: f64,
}

/// Predicts a vehicle's thrust by RFT on a medium of ζ `zeta_earth` under Earth's gravity
/// [N/m³] (`None`: unmeasured), refusing a soil outside RFT's domain ([`check_domain`]). The
/// slip is not used (RFT is fully yielded, module docs); a sinkage not given is RFT's static
/// one. Validates every input first.
pub fn predict_rft(
    vehicle: &Vehicle,
    soil: (&str, &Soil, Option<f64>),
    cond: &Conditions,
) -> Result<RftPrediction, ParamError> {
    let (soil_id, soil, zeta_earth) = soil;
    vehicle.validate()?;
    soil.validate()?;
    check_range("slope_deg", cond.slope.to_degrees(), 0.0, false, 90.0, true)?;
    check_stepping_angle_deg("stepping_angle_deg", cond.stepping_angle.to_degrees())?;
    check_positive("gravity_m_s2", cond.gravity)?;
    if let Some(z) = cond.sinkage {
        check_range("sinkage_m", z, 0.0, false, f64::INFINITY, true)?;
    }
    let (legs_in_stance, leg_load) = stance_load(vehicle, cond)?;
    let leg = &vehicle.leg;
    // Without a ζ there is no RFT sinkage: the domain is judged at LPTPT's static one.
    let foot = &leg.foot;
    let bekker_z = || {
        super::bekker::static_sinkage(
            leg_load,
            foot.area(),
            foot.bekker_b(),
            soil.k_c,
            soil.k_phi,
            soil.n,
        )
    };
    let judged_at = cond.sinkage.unwrap_or_else(|| match zeta_earth {
        Some(z) => static_sinkage(zeta_at(z, cond.gravity), leg, leg_load),
        None => bekker_z(),
    });
    let share = cohesion_share(soil, leg, judged_at, cond.stepping_angle, cond.gravity)?;
    let zeta = zeta_at(check_domain(soil_id, zeta_earth, share, judged_at)?, cond.gravity);
    let static_z = static_sinkage(zeta, leg, leg_load);
    let sinkage = cond.sinkage.unwrap_or(static_z);
    let forces = leg_forces(&GENERIC, zeta, leg, sinkage, cond.stepping_angle);
    let xi = rft3d::xi_n(soil.bulk_density, soil.friction_angle.tan(), cond.gravity);
    let leg_3d = leg_forces_3d(
        xi,
        soil.soil_tool_friction.tan(),
        leg,
        sinkage,
        cond.stepping_angle,
    );
    Ok(RftPrediction {
        legs_in_stance,
        leg_load,
        zeta,
        static_sinkage: static_z,
        drag_sinkage: drag_sinkage(&GENERIC, zeta, leg, leg_load, cond.stepping_angle),
        sinkage,
        sinkage_given: cond.sinkage.is_some(),
        cohesion_share: share,
        leg: forces,
        drawbar_pull: legs_in_stance as f64 * forces.thrust(),
        xi_n: xi,
        static_sinkage_3d: static_sinkage_3d(xi, leg, leg_load),
        leg_3d,
        drawbar_pull_3d: legs_in_stance as f64 * leg_3d.thrust(),
        required_thrust: vehicle.mass * cond.gravity * cond.slope.sin(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::terramech::FootShape;
    use crate::terramech::rft::GENERIC;
    use std::f64::consts::FRAC_PI_2;

    /// Viking Lander 1's drift as the database has it (assets/soils.toml).
    fn vl1() -> Soil {
        Soil {
            cohesion: 1600.0,
            friction_angle: 18f64.to_radians(),
            bulk_density: 1150.0,
            k_c: 1400.0,
            k_phi: 820000.0,
            n: 1.0,
            shear_modulus_ref: 0.018,
            shear_ref_area: 0.01,
            soil_tool_friction: 0.0,
            adhesion: 1600.0,
        }
    }

    fn leg() -> LegGeometry {
        LegGeometry {
            foot: FootShape::Rectangle {
                length: 0.0125,
                width: 0.010,
            },
            leg_width: 0.008,
        }
    }

    #[test]
    fn a_vertical_leg_is_the_plates_of_li_et_al() {
        // α = 90°: the face is a vertical plate dragged edge-on, α_x(π/2, 0) = 0.370, over
        // depths 0…z: F = 0.370 ζ w z²/2 (RFT's width · depth² scaling of a vertical plate).
        let (zeta, z) = (2.54e5, 0.004);
        let f = leg_forces(&GENERIC, zeta, &leg(), z, FRAC_PI_2);
        let a = GENERIC.series(FRAC_PI_2, 0.0);
        assert!((f.face_thrust - a.x * zeta * 0.010 * z * z / 2.0).abs() < 1e-15);
        assert!((f.face_lift - a.z * zeta * 0.010 * z * z / 2.0).abs() < 1e-15);
        let s = GENERIC.series(0.0, 0.0);
        assert!((f.sole_thrust - s.x * zeta * z * 0.0125 * 0.010).abs() < 1e-15);
        assert!(f.face_thrust > 0.0 && f.sole_thrust > 0.0 && f.lift() > 0.0);
    }

    // A leg sinking as it pushes, 15° below the horizontal: each element takes that motion.
    // Planar: the vertical face is Li et al.'s plate at γ = +15° (their γ, the motion's angle
    // below the horizontal; the face's α_x at γ = 0 is 0.370, at 15° another), the sole too.
    // 3-D: each element's stress along the motion at any speed (the law is rate-independent).
    // A rise of 0 is the horizontal leg. Catches the rise's sign turned or left out.
    #[test]
    fn a_leg_sinking_as_it_pushes_takes_its_motion_into_every_element() {
        let (zeta, z, g) = (2.54e5, 0.004, 15f64.to_radians());
        let f = leg_forces_moving(&GENERIC, zeta, &leg(), z, FRAC_PI_2, -g.tan());
        let a = GENERIC.series(FRAC_PI_2, g);
        assert!(
            (f.face_thrust - a.x * zeta * 0.010 * z * z / 2.0).abs() < 1e-15,
            "{f:?}"
        );
        assert!(
            (f.face_lift - a.z * zeta * 0.010 * z * z / 2.0).abs() < 1e-15,
            "{f:?}"
        );
        let s = GENERIC.series(0.0, g);
        assert!(
            (f.sole_lift - s.z * zeta * z * 0.0125 * 0.010).abs() < 1e-15,
            "{f:?}"
        );
        let flat = leg_forces(&GENERIC, zeta, &leg(), z, FRAC_PI_2);
        assert!(
            (f.face_thrust / flat.face_thrust - 1.0).abs() > 0.01,
            "{f:?} {flat:?}"
        );
        assert_eq!(leg_forces_moving(&GENERIC, zeta, &leg(), z, FRAC_PI_2, 0.0), flat);

        let (xi, mu) = (5e5, 0.3);
        let m = leg_forces_3d_moving(xi, mu, &leg(), z, FRAC_PI_2, -g.tan());
        let v = [-3.0, 0.0, -3.0 * g.tan()];
        let face = crate::terramech::rft3d::stress([-1.0, 0.0, 0.0], v, z / 2.0, xi, mu);
        assert!((m.face_thrust - face[0] * 0.010 * z).abs() < 1e-12, "{m:?}");
        assert!((m.face_lift - face[2] * 0.010 * z).abs() < 1e-12, "{m:?}");
        let sole = crate::terramech::rft3d::stress([0.0, 0.0, -1.0], v, z, xi, mu);
        assert!((m.sole_lift - sole[2] * 0.0125 * 0.010).abs() < 1e-12, "{m:?}");
        let flank = crate::terramech::rft3d::stress([0.0, 1.0, 0.0], v, z / 2.0, xi, mu);
        assert!(
            (m.flank_thrust - flank[0] * 2.0 * 0.0125 * z).abs() < 1e-12,
            "{m:?}"
        );
        let level = leg_forces_3d(xi, mu, &leg(), z, FRAC_PI_2);
        assert!(
            (m.face_thrust / level.face_thrust - 1.0).abs() > 0.01,
            "{m:?} {level:?}"
        );
        assert_eq!(leg_forces_3d_moving(xi, mu, &leg(), z, FRAC_PI_2, 0.0), level);
    }

    // 3-D RFT on the vertical leg, integrated by hand from the pinned element values
    // (rft3d.rs): the face a vertical plate dragged (normal 0.22945, lift through friction
    // up to 0.08870), the sole dragged edgewise (normal 0.11029 up, drag 0.04193), the flanks
    // (normal 0.00212, drag 0.06796, lift 0.02634), each capped by μ_s times its normal.
    #[test]
    fn the_3d_vertical_leg_is_its_elements_integrated_by_hand() {
        let (xi, mu, z) = (5e5, 0.3, 0.004);
        let f = leg_forces_3d(xi, mu, &leg(), z, FRAC_PI_2);
        let (w, l) = (0.010, 0.0125);
        let face = xi * (z / 2.0) * w * z;
        assert!((f.face_thrust - 0.22945 * face).abs() < 1e-12, "{f:?}");
        assert!(
            (f.face_lift - (mu * 0.22945f64).min(0.08870) * face).abs() < 1e-12,
            "{f:?}"
        );
        let sole = xi * z * w * l;
        assert!((f.sole_lift - 0.11029 * sole).abs() < 1e-12, "{f:?}");
        assert!(
            (f.sole_thrust - (mu * 0.11029f64).min(0.04193) * sole).abs() < 1e-12,
            "{f:?}"
        );
        let flanks = xi * (z / 2.0) * 2.0 * l * z;
        let (drag, lift) = (0.06796, 0.02634);
        let k = (mu * 0.00212 / f64::hypot(drag, lift)).min(1.0);
        assert!((f.flank_thrust - k * drag * flanks).abs() < 1e-12, "{f:?}");
        assert!((f.flank_lift - k * lift * flanks).abs() < 1e-12, "{f:?}");
        // A raked face (60°): its area w z / sin α, its normal (−sin α, 0, cos α).
        let a = 60f64.to_radians();
        let r = leg_forces_3d(xi, mu, &leg(), z, a);
        let s = crate::terramech::rft3d::stress([-a.sin(), 0.0, a.cos()], [-1.0, 0.0, 0.0], z / 2.0, xi, mu);
        assert!((r.face_thrust - s[0] * w * z / a.sin()).abs() < 1e-15, "{r:?}");
        assert!((r.face_lift - s[2] * w * z / a.sin()).abs() < 1e-15, "{r:?}");
        // A smooth leg (δ = 0): the face and sole carry only their normal stresses.
        let s = leg_forces_3d(xi, 0.0, &leg(), z, FRAC_PI_2);
        assert!(
            s.sole_thrust == 0.0 && s.face_lift.abs() < 1e-15 && s.flank_thrust == 0.0,
            "{s:?}"
        );
        let p = 0.11029 * xi * leg().foot.area();
        assert!((static_sinkage_3d(xi, &leg(), 0.87574 / 0.11029 * p * z) - z).abs() < 1e-12);
    }

    #[test]
    fn a_leaning_face_is_the_mirrored_plate() {
        // α = 60°: the face rises away from the soil it pushes; the leg moves back, so in the
        // fit's forward frame the plate is at β = −60° (a "\" plate moving forward).
        let f = leg_forces(&GENERIC, 1.0, &leg(), 1.0, 60f64.to_radians());
        let a = GENERIC.series(-60f64.to_radians(), 0.0);
        let per_width = 1.0 / (2.0 * 60f64.to_radians().sin());
        assert!((f.face_thrust - a.x * per_width * 0.010).abs() < 1e-15);
        // Less than the vertical face, as Reece's wedge has it.
        assert!(f.face_thrust < leg_forces(&GENERIC, 1.0, &leg(), 1.0, FRAC_PI_2).face_thrust);
    }

    #[test]
    fn the_sinkages() {
        let l = leg();
        let z0 = static_sinkage(2.54e5, &l, 2.0);
        assert!((2.54e5 * z0 * l.foot.area() - 2.0).abs() < 1e-12);
        let zd = drag_sinkage(&GENERIC, 2.54e5, &l, 2.0, FRAC_PI_2).unwrap();
        let lift = leg_forces(&GENERIC, 2.54e5, &l, zd, FRAC_PI_2).lift();
        assert!((lift - 2.0).abs() < 1e-12, "{lift}");
        assert!(zd > z0, "dragged, the sole carries 0.375 of its pressed load");
        // At 70° the raked face is pushed down: the lift a z + b z² (b < 0) peaks at a²/4|b|;
        // a load under the peak finds the first root, one over it none.
        let unit = leg_forces(&GENERIC, 2.54e5, &l, 1.0, 70f64.to_radians());
        assert!(unit.face_lift < 0.0, "{unit:?}");
        let peak = unit.sole_lift * unit.sole_lift / (4.0 * -unit.face_lift);
        let below = drag_sinkage(&GENERIC, 2.54e5, &l, 0.9 * peak, 70f64.to_radians()).unwrap();
        let at = leg_forces(&GENERIC, 2.54e5, &l, below, 70f64.to_radians()).lift();
        assert!((at / (0.9 * peak) - 1.0).abs() < 1e-9, "{at}");
        assert_eq!(
            drag_sinkage(&GENERIC, 2.54e5, &l, 1.1 * peak, 70f64.to_radians()),
            None
        );
    }

    #[test]
    fn cohesionless_soil_has_no_share_and_a_cohesive_one_is_refused() {
        let mut soil = vl1();
        let share = cohesion_share(&soil, &leg(), 0.004, FRAC_PI_2, 3.71).unwrap();
        assert!(share > 0.5, "{share}");
        let e = check_domain("viking-vl1", Some(1e5), share, 0.004).unwrap_err();
        assert!(e.to_string().contains("viking-vl1"), "{e}");
        soil.cohesion = 0.0;
        soil.adhesion = 0.0;
        assert_eq!(
            cohesion_share(&soil, &leg(), 0.004, FRAC_PI_2, 3.71).unwrap(),
            0.0
        );
        assert_eq!(check_domain("x", Some(1e5), 0.0, 0.004).unwrap(), 1e5);
        assert!(check_domain("x", None, 0.0, 0.004).is_err());
    }

    #[test]
    fn the_share_at_the_edge_of_the_domain() {
        // The cohesion at which the cohesive terms are 5 % of Reece's force (bisection; the
        // share rises with c): a hair below it is RFT's, a hair above is refused. On VL1's
        // friction and density at 4 mm, that is about 1 Pa: RFT's domain is narrow.
        let mut soil = vl1();
        soil.adhesion = 0.0;
        let mut share = |c: f64| {
            soil.cohesion = c;
            cohesion_share(&soil, &leg(), 0.004, FRAC_PI_2, 9.81).unwrap()
        };
        let (mut lo, mut hi) = (0.0, 1e4);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if share(mid) > MAX_COHESION_SHARE {
                hi = mid
            } else {
                lo = mid
            }
        }
        // By hand: at α = 90°, δ = 0 the wedge is Rankine's, N_γ = K_p/2, N_c = 2√K_p
        // (K_p = tan²(45° + φ/2) = 1.894); a hair of cohesion leaves β* at 45° − φ/2, so the
        // edge is c = (0.05/0.95) γ z N_γ / N_c = 0.817 Pa.
        let rankine = 0.05 / 0.95 * 1150.0 * 9.81 * 0.004 * 0.9472136 / 2.7527638;
        assert!((lo / rankine - 1.0).abs() < 1e-6, "{lo} Pa against {rankine}");
        assert!(check_domain("x", Some(1.0), share(0.99 * lo), 0.004).is_ok());
        assert!(check_domain("x", Some(1.0), share(1.01 * lo), 0.004).is_err());
        // Adhesion counts: the same cohesion with c_a = c has the larger share.
        let mut sticky = vl1();
        sticky.cohesion = 5.0;
        sticky.adhesion = 5.0;
        let with = cohesion_share(&sticky, &leg(), 0.004, FRAC_PI_2, 9.81).unwrap();
        sticky.adhesion = 0.0;
        let without = cohesion_share(&sticky, &leg(), 0.004, FRAC_PI_2, 9.81).unwrap();
        assert!(with > 1.05 * without, "{with} vs {without}");
        // The share is Reece's own terms at its optimum, term by term.
        sticky.adhesion = 5.0;
        let input = DraughtInput {
            rake: FRAC_PI_2,
            phi: sticky.friction_angle,
            delta: 0.0,
            unit_weight: sticky.unit_weight(9.81),
            cohesion: 5.0,
            adhesion: 5.0,
            surcharge: 0.0,
            depth: 0.004,
            width: leg().foot.width(),
        };
        let d = reece::draught(DraughtModel::Planar2d, &input).unwrap();
        let f = d.factors;
        let want = (5.0 * f.n_c + 5.0 * f.n_ca)
            / (input.unit_weight * 0.004 * f.n_gamma + 5.0 * f.n_c + 5.0 * f.n_ca);
        assert!((with - want).abs() < 1e-12, "{with} vs {want}");
        // A cohesionless soil at zero depth: no share (not 0/0).
        let mut dry = vl1();
        (dry.cohesion, dry.adhesion) = (0.0, 0.0);
        assert_eq!(cohesion_share(&dry, &leg(), 0.0, FRAC_PI_2, 9.81).unwrap(), 0.0);
    }

    #[test]
    fn the_sums_the_gravity_and_the_vehicle() {
        let f = leg_forces(&GENERIC, 3e5, &leg(), 0.01, 1.2);
        assert_eq!(f.thrust(), f.sole_thrust + f.face_thrust);
        assert_eq!(f.lift(), f.sole_lift + f.face_lift);
        assert!((zeta_at(2.54e5, 3.71) - 2.54e5 * 3.71 / 9.81).abs() < 1e-9);
        // A hexapod in a wave gait on a 10° slope: five legs share m g cos θ, their thrust
        // sums, and the slope asks m g sin θ.
        let vehicle = Vehicle {
            mass: 0.85,
            legs: 6,
            leg: leg(),
            stepping_angle: FRAC_PI_2,
            gaits: vec![crate::terramech::Gait::Wave],
        };
        let mut dry = vl1();
        (dry.cohesion, dry.adhesion, dry.soil_tool_friction) = (0.0, 0.0, 0.2);
        let cond = Conditions {
            gravity: 9.81,
            gait: crate::terramech::Gait::Wave,
            slip: 0.5,
            sinkage: Some(0.01),
            stepping_angle: FRAC_PI_2,
            slope: 10f64.to_radians(),
            surcharge: 0.0,
        };
        let p = predict_rft(&vehicle, ("dry", &dry, Some(2.54e5)), &cond).unwrap();
        let (m, g, th) = (vehicle.mass, 9.81, 10f64.to_radians());
        assert_eq!(p.legs_in_stance, 5);
        assert!((p.leg_load - m * g * th.cos() / 5.0).abs() < 1e-12);
        assert!((p.drawbar_pull - 5.0 * p.leg.thrust()).abs() < 1e-12);
        assert!((p.required_thrust - m * g * th.sin()).abs() < 1e-12);
        assert!((p.static_sinkage - p.leg_load / (2.54e5 * leg().foot.area())).abs() < 1e-15);
        // 3-D RFT beside it: ξ_n from the soil's density and tan φ at the run's gravity, the
        // leg's forces at the same sinkage, their sums and the stance legs' pull.
        let mu = dry.friction_angle.tan();
        let cubic = dry.bulk_density * g * (894.0 * mu.powi(3) - 386.0 * mu * mu + 89.0 * mu);
        assert!((p.xi_n / cubic - 1.0).abs() < 1e-12);
        let xi = crate::terramech::rft3d::xi_n(dry.bulk_density, mu, g);
        let f = leg_forces_3d(xi, dry.soil_tool_friction.tan(), &leg(), 0.01, FRAC_PI_2);
        assert_eq!(p.leg_3d, f);
        assert_eq!(f.thrust(), f.sole_thrust + f.face_thrust + f.flank_thrust);
        assert_eq!(f.lift(), f.sole_lift + f.face_lift + f.flank_lift);
        assert!(
            f.flank_thrust != 0.0 && f.sole_lift != 0.0 && f.flank_lift != 0.0,
            "{f:?}"
        );
        assert!((p.drawbar_pull_3d - 5.0 * f.thrust()).abs() < 1e-12);
    }
}
