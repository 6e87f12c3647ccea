//! Foot–soil coupling: the LPTPT laws turned into a force on a moving foot, with memory.
//!
//! Normal support (after Chrono SCM's elastic–plastic scheme, with Bekker as the yield law):
//! ```text
//! σ_trial = K_e (z − s_p)                          elastic, from the plastic sinkage s_p
//! σ_yield = (k_c/b + k_φ) (z / K_ss(i))ⁿ           Bekker, softened by Lyasko's slip factor
//! σ       = σ_yield, s_p ← z − σ_yield/K_e         if σ_trial ≥ σ_yield (plastic loading)
//!         = max(σ_trial, 0)                        otherwise (elastic unloading / reloading)
//! N       = A · max(σ + c_n ż, 0)                  ż > 0 sinking; c_n damps the contact
//! ```
//! Under a constant load the foot therefore settles where A σ_yield = W: the Bekker static
//! sinkage z₀ at zero slip and z₀ K_ss(i) at slip i, the paper's eqs. 8–10. s_p is kept per
//! cell of a strip along the rails ([`Trench`]), so a footprint stays after the foot leaves.
//!
//! Horizontal force along travel, opposing the foot's slip displacement j accumulated during
//! the stance (reset when the foot leaves the soil):
//! ```text
//! i_eff = |ĵ| / max(ŝ, l)            local slip ratio: slip ĵ and stroke ŝ (relative to the
//!                                    carriage) accumulated over a window fading as e^(−s/l),
//!                                    l the foot length (ŝ → l + ds/2 in a steady stroke)
//! Ho    = Janosi–Hanamoto thrust at slip i_eff (eq. 7, the same function as the analytic model)
//! P     = (Fd + Fa + Ff)(z, N) · (1 − e^(−|j| / j_m))   passive resistances, mobilised over j_m
//! F_x   = −sign(j) (Ho + P)
//! ```
//! In a steady stance at slip i, i_eff → i (the window forgets a transient as e^(−s/l), l the
//! foot length), so the force is exactly the analytic model at slip i and the current sinkage:
//! what the validation suite compares against. The
//! mobilisation length j_m regularises the start of motion so that a braked foot is held by a
//! stiff but finite force rather than a discontinuity.

use crate::terramech::error::{ParamError, check_positive};
use crate::terramech::{
    FootShape, LegGeometry, LegModel, ModelOptions, Soil, bekker, godbole_alcock, lyasko,
};

/// The constants of the coupling for one foot.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactModel {
    /// The soil.
    pub soil: Soil,
    /// Foot and shank.
    pub leg: LegGeometry,
    /// Gravity magnitude [m/s²] (unit weight of the soil).
    pub gravity: f64,
    /// Stepping angle for Fd [rad].
    pub stepping_angle: f64,
    /// Analytic-model options.
    pub options: ModelOptions,
    /// Elastic unloading modulus K_e [Pa/m], > 0 (Chrono SCM's default is 5e7).
    pub elastic_modulus: f64,
    /// Normal damping c_n [Pa·s/m], ≥ 0.
    pub damping: f64,
    /// Mobilisation length j_m of the passive forces [m], > 0.
    pub mobilisation_length: f64,
    /// Cell size of the trench memory along the rails [m], > 0.
    pub trench_cell: f64,
}

impl ContactModel {
    /// Checks the coupling's own constants (the soil and leg have their own `validate`).
    pub fn validate(&self) -> Result<(), ParamError> {
        self.soil.validate()?;
        self.leg.validate()?;
        check_positive("elastic_modulus_pa_m", self.elastic_modulus)?;
        crate::terramech::error::check_non_negative("soil_damping_pa_s_m", self.damping)?;
        check_positive("mobilisation_length_m", self.mobilisation_length)?;
        check_positive("trench_cell_m", self.trench_cell)
    }

    /// The analytic laws of this soil and leg, prepared for [`step`]; errors where the model
    /// has no planar failure wedge (α + δ + φ ≥ 180°).
    pub fn laws(&self) -> Result<LegModel, ParamError> {
        LegModel::new(
            &self.soil,
            &self.leg,
            self.gravity,
            self.stepping_angle,
            &self.options,
        )
    }

    /// K scaled to the foot [m] (Godbole–Alcock).
    pub fn shear_modulus(&self) -> f64 {
        godbole_alcock::scaled_shear_modulus(
            self.soil.shear_modulus_ref,
            self.soil.shear_ref_area,
            self.leg.foot.area(),
        )
    }
}

/// Plastic sinkage remembered along the rails: one depth per cell of width `cell`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trench {
    /// Cell width [m].
    pub cell: f64,
    /// x of the left edge of cell 0 [m].
    pub origin: f64,
    /// Plastic depth of each cell [m].
    pub depth: Vec<f64>,
}

impl Trench {
    fn range(&mut self, x_lo: f64, x_hi: f64) -> std::ops::Range<usize> {
        if self.depth.is_empty() {
            self.origin = (x_lo / self.cell).floor() * self.cell;
        }
        // Grow to the left or right as the foot travels.
        while x_lo < self.origin {
            self.origin -= self.cell;
            self.depth.insert(0, 0.0);
        }
        let lo = ((x_lo - self.origin) / self.cell).floor().max(0.0) as usize;
        let hi = ((x_hi - self.origin) / self.cell).ceil() as usize;
        if self.depth.len() < hi {
            self.depth.resize(hi, 0.0);
        }
        lo..hi.max(lo + 1)
    }
}

/// The soil's memory and the stance's shear state: per run, cloned with the simulation state.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ContactState {
    /// Plastic sinkage along the rails.
    pub trench: Trench,
    /// Slip displacement j of the foot during this stance [m] (signed along travel).
    pub shear_displacement: f64,
    /// Stroke s travelled relative to the carriage during this stance [m].
    pub stroke: f64,
    /// Slip displacement over the fading window (one foot length of stroke) [m].
    pub window_slip: f64,
    /// Stroke over the fading window [m].
    pub window_stroke: f64,
    /// Whether the foot is in the soil.
    pub in_contact: bool,
    /// Number of stances begun.
    pub stances: u32,
}

/// The foot's kinematics relative to the soil surface, for one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactInput {
    /// x of the foot centre along the rails [m].
    pub x: f64,
    /// Sinkage of the foot base below the undisturbed surface [m] (≤ 0: above it).
    pub sinkage: f64,
    /// Sinking speed ż [m/s] (> 0 going down).
    pub sinking_speed: f64,
    /// Foot velocity along travel relative to the soil [m/s].
    pub slip_velocity: f64,
    /// Foot velocity along travel relative to the carriage [m/s] (the stroke speed).
    pub stroke_velocity: f64,
    /// Time step [s].
    pub dt: f64,
}

/// What the soil does to the foot this step (forces positive up / forward on the foot).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactForce {
    /// Normal support N [N], ≥ 0, upward.
    pub normal: f64,
    /// Total horizontal force along travel [N].
    pub horizontal: f64,
    /// Ho component magnitude [N].
    pub shear_ho: f64,
    /// Fd component (mobilised) [N].
    pub draught_fd: f64,
    /// Fa component (mobilised) [N].
    pub active_fa: f64,
    /// Ff component (mobilised) [N].
    pub friction_ff: f64,
    /// The stance's effective slip ratio i_eff.
    pub slip: f64,
    /// Sinkage [m].
    pub sinkage: f64,
    /// Plastic sinkage under the foot after this step [m].
    pub plastic_sinkage: f64,
}

/// Advances the coupling one step and returns the soil's force on the foot. `laws` is the
/// analytic model prepared for this soil and leg ([`ContactModel::laws`]).
pub fn step(
    model: &ContactModel,
    laws: &LegModel,
    state: &mut ContactState,
    input: &ContactInput,
) -> ContactForce {
    let foot = &model.leg.foot;
    let half = 0.5 * foot.length();
    let footprint = (input.x - half, input.x + half);
    let z = input.sinkage;
    let cells = state.trench.range(footprint.0, footprint.1);
    let floor = state.trench.depth[cells.clone()]
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);

    // Out of contact: above the surface, or above the compacted floor of an earlier footprint
    // everywhere under the foot. No force, and the stance ends, so shear displacement resets.
    if z <= 0.0 || z <= floor {
        if state.in_contact {
            state.end_stance();
        }
        return ContactForce {
            sinkage: z.max(0.0),
            plastic_sinkage: state.trench.depth[cells].iter().copied().fold(0.0, f64::max),
            ..ContactForce::default()
        };
    }
    if !state.in_contact {
        state.in_contact = true;
        state.stances += 1;
    }
    let (j, slip) = state.advance_shear(input, foot.length());
    let (stress, plastic_sinkage) = normal_stress(model, &mut state.trench, cells, footprint, z, slip);
    let normal = (foot.area() * (stress + model.damping * input.sinking_speed)).max(0.0);

    // Horizontal: the analytic laws at the stance's slip, sinkage and normal load (the same
    // equations as `evaluate_leg`, prepared once per run).
    let forces = laws.forces(normal, slip, z, 0.0);
    let (ho, fd, fa, ff) = (
        forces.shear_ho,
        forces.draught_fd,
        forces.active_fa,
        forces.friction_ff,
    );
    let mobilised = -(-j / model.mobilisation_length).exp_m1();
    let (fd, fa, ff) = (fd * mobilised, fa * mobilised, ff * mobilised);
    let direction = -state.shear_displacement.signum() * (j > 0.0) as u8 as f64;
    ContactForce {
        normal,
        horizontal: direction * (ho + fd + fa + ff),
        shear_ho: ho,
        draught_fd: fd,
        active_fa: fa,
        friction_ff: ff,
        slip,
        sinkage: z,
        plastic_sinkage,
    }
}

impl ContactState {
    /// The foot has left the soil: the stance's shear state resets.
    fn end_stance(&mut self) {
        self.in_contact = false;
        self.shear_displacement = 0.0;
        self.stroke = 0.0;
        self.window_slip = 0.0;
        self.window_stroke = 0.0;
    }

    /// Adds this step's slip and stroke to the stance; returns |j| [m] and the local slip
    /// ratio over a window of one foot length `l` [m].
    fn advance_shear(&mut self, input: &ContactInput, l: f64) -> (f64, f64) {
        let (dj, ds) = (
            input.slip_velocity * input.dt,
            input.stroke_velocity.abs() * input.dt,
        );
        self.shear_displacement += dj;
        self.stroke += ds;
        let fade = (-ds / l).exp();
        self.window_slip = self.window_slip * fade + dj;
        self.window_stroke = self.window_stroke * fade + ds;
        // The window's stroke is one foot length in a steady stroke; dividing by at least
        // that makes the slip build up over the first foot length of travel, as shearing
        // does, and reads creep of a standing foot (a few µm of slip over as little stroke)
        // as no slip.
        let slip = (self.window_slip.abs() / self.window_stroke.max(l)).min(1.0);
        (self.shear_displacement.abs(), slip)
    }
}

/// The mean normal stress under the foot [Pa] and the deepest plastic sinkage under it [m].
///
/// Per cell of the footprint `(x_lo, x_hi)` [m], an elastic trial against the
/// Lyasko-softened Bekker yield at sinkage `z` and slip `slip`. Each cell keeps its own
/// plastic depth, so a foot moving onto fresh soil is carried by the fresh cells and can ride
/// up out of a deeper rut behind it; at constant z every cell sits at the yield stress and the
/// plate obeys Bekker over its whole area.
fn normal_stress(
    model: &ContactModel,
    trench: &mut Trench,
    cells: std::ops::Range<usize>,
    (x_lo, x_hi): (f64, f64),
    z: f64,
    slip: f64,
) -> (f64, f64) {
    let foot = &model.leg.foot;
    let k_ss = lyasko::slip_sinkage_factor(slip);
    let (k_c, k_phi, n) = (model.soil.k_c, model.soil.k_phi, model.soil.n);
    let yield_stress = bekker::pressure(k_c, k_phi, n, foot.bekker_b(), z / k_ss);
    let new_plastic = z - yield_stress / model.elastic_modulus;
    let (cell, origin, start) = (trench.cell, trench.origin, cells.start);
    let (mut stress, mut plastic_sinkage) = (0.0, 0.0f64);
    for (k, s_p) in trench.depth[cells].iter_mut().enumerate() {
        let left = origin + (start + k) as f64 * cell;
        let overlap = (left + cell).min(x_hi) - left.max(x_lo);
        let trial = model.elastic_modulus * (z - *s_p);
        let sigma = if trial >= yield_stress {
            *s_p = s_p.max(new_plastic);
            yield_stress
        } else {
            trial.max(0.0)
        };
        stress += sigma * overlap.max(0.0);
        plastic_sinkage = plastic_sinkage.max(*s_p);
    }
    (stress / foot.length(), plastic_sinkage)
}

/// Bekker static sinkage of `load` on this foot, for tests and reports.
pub fn static_sinkage(model: &ContactModel, load: f64) -> f64 {
    let f: &FootShape = &model.leg.foot;
    bekker::static_sinkage(
        load,
        f.area(),
        f.bekker_b(),
        model.soil.k_c,
        model.soil.k_phi,
        model.soil.n,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn depth_at(t: &Trench, x: f64) -> f64 {
        t.depth[((x - t.origin) / t.cell).floor() as usize]
    }

    // The trench grows to cover any footprint, to the left as to the right, and every cell
    // keeps its depth at its place along the rails: a 10 mm foot pressed 2 mm deep at
    // x = 0.1 m, then moved 20 mm back and 30 mm forward (1 mm cells).
    #[test]
    fn trench_covers_each_footprint_and_keeps_its_depths() {
        let mut t = Trench {
            cell: 1e-3,
            ..Trench::default()
        };
        let covers = |t: &Trench, r: &std::ops::Range<usize>, lo: f64, hi: f64| {
            t.origin + r.start as f64 * t.cell <= lo + 1e-12 && t.origin + r.end as f64 * t.cell >= hi - 1e-12
        };
        let r = t.range(0.095, 0.105);
        assert!(covers(&t, &r, 0.095, 0.105) && r.len() <= 11, "{r:?}");
        for d in &mut t.depth[r] {
            *d = 0.002;
        }
        for (lo, hi) in [(0.075, 0.085), (0.125, 0.135)] {
            let r = t.range(lo, hi);
            assert!(covers(&t, &r, lo, hi), "{lo}..{hi}: {r:?}");
            assert_eq!(depth_at(&t, 0.1), 0.002, "the footprint stays where it was");
            assert_eq!(depth_at(&t, lo + 0.005), 0.0, "fresh soil at {lo}");
        }
    }
}
