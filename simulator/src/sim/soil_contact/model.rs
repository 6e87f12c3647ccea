//! The coupling's constants: the soil and foot a run simulates ([`ContactModel`]), the neutral
//! edits of its laws, and the laws prepared once per run for one foot ([`ContactLaws`]).

use super::face::{FaceLaw, FaceLaws};
use super::node::NodeLaws;
use super::state::SoilState;
use crate::terramech::error::{ParamError, check_non_negative, check_positive, check_range};
use crate::terramech::{FootShape, LegGeometry, ModelOptions, Soil, bekker};

/// Edits of the simulated soil's laws, neutral by default ([`LawEdits::NONE`]): data the
/// soil applies without knowing why. The validation's self-tests (G4) use them to write a
/// wrong law into the simulated soil alone and see a gate fail; no real run sets them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LawEdits {
    /// Bekker's n is multiplied by this (1: the soil's).
    pub bekker_n_factor: f64,
    /// K at the soil's reference plate, not scaled to the foot (Godbole–Alcock left out).
    pub unscaled_shear_modulus: bool,
    /// Janosi–Hanamoto's exponential replaced by a linear ramp to the same K.
    pub linear_shear: bool,
    /// The nodes' shear against the sole's motion (1) or along it (−1).
    pub shear_sign: f64,
    /// Added to the leg's rake [rad].
    pub rake_offset: f64,
    /// The face's wedge weighs this many times the soil's unit weight (1: the soil's).
    pub wedge_weight_factor: f64,
    /// The flanks carry no friction.
    pub no_flank_friction: bool,
    /// The face's width across travel taken from the foot's length along it (a swapped axis).
    pub face_width_from_length: bool,
    /// The soil the sole sweeps and excavates taken but never put down (deleted, not moved).
    pub moved_soil_lost: bool,
    /// The shear excavation's rate is multiplied by this (1: the soil's; 0: none).
    pub excavation_factor: f64,
    /// The shear excavation removes κ_s z Δj_p, of the whole depth, not of the column left.
    pub excavate_whole_depth: bool,
    /// A node records its yield as soon as the sole's edge touches its cell, not when the
    /// edge reaches its centre.
    pub yield_at_first_touch: bool,
    /// The face's elements move level along the rails, whatever the foot's motion.
    pub level_face_motion: bool,
    /// The face's strips read their depth and the profile ahead from the undisturbed surface,
    /// not the deformed one (a trench or berm unseen; the flanks unchanged).
    pub face_on_undisturbed_surface: bool,
}

impl LawEdits {
    /// The laws as the soil gives them.
    pub const NONE: LawEdits = LawEdits {
        bekker_n_factor: 1.0,
        unscaled_shear_modulus: false,
        linear_shear: false,
        shear_sign: 1.0,
        rake_offset: 0.0,
        wedge_weight_factor: 1.0,
        no_flank_friction: false,
        face_width_from_length: false,
        moved_soil_lost: false,
        excavation_factor: 1.0,
        excavate_whole_depth: false,
        yield_at_first_touch: false,
        level_face_motion: false,
        face_on_undisturbed_surface: false,
    };
}

impl Default for LawEdits {
    fn default() -> Self {
        LawEdits::NONE
    }
}

/// Checks a bristle stiffness ratio, in [1, 1000] (below 1 the bristle would be softer than
/// Janosi–Hanamoto's initial slope and could return energy), `(field, value)`, and an
/// excavation rate, in [0, max] in the field's units, `(field, value, max)`.
pub fn check_ratio_and_rate(ratio: (&str, f64), rate: (&str, f64, f64)) -> Result<(), ParamError> {
    check_range(ratio.0, ratio.1, 1.0, false, 1e3, false)?;
    check_range(rate.0, rate.1, 0.0, false, rate.2, false)
}

/// The constants of the coupling for one foot.

#[derive(Debug, Clone, PartialEq)]
pub struct ContactModel {
    /// The soil.
    pub soil: Soil,
    /// Foot and shank.
    pub leg: LegGeometry,
    /// Gravity magnitude [m/s²] (unit weight of the soil).
    pub gravity: f64,
    /// The vehicle's stepping angle [rad]: the analytic model's α, for comparisons only (the
    /// simulated face uses the leg's rake each step).
    pub stepping_angle: f64,
    /// Analytic-model options.
    pub options: ModelOptions,
    /// Elastic unloading modulus K_e [Pa/m], > 0 (Chrono SCM's default is 5e7).
    pub elastic_modulus: f64,
    /// Normal damping c_n [Pa·s/m], ≥ 0, on the contact area.
    pub damping: f64,
    /// Mobilisation length j_m of the face's passive forces [m], > 0.
    pub mobilisation_length: f64,
    /// Node spacing h [m], > 0 and at most a quarter of the foot's smaller dimension.
    pub node_spacing: f64,
    /// Bristle stiffness over Janosi–Hanamoto's initial slope τ_max/K, r_s ≥ 1.
    pub shear_stiffness_ratio: f64,
    /// Shear excavation rate κ_s [1/m], in [0, 1e4]: the share of a node's compressed column
    /// removed per metre of plastic slip (0: no slip sinkage). A soil constant, not the foot's.
    pub excavation: f64,
    /// The fraction of the swept soil the face moves on, in [0, 1] ([`bulldozing`](super::bulldozing)).
    pub bulldozing_flow: f64,
    /// The angle of repose the moved soil erodes to [rad], in (0, π/2).
    pub repose_angle: f64,
    /// The leading face's element law (the trial wedge, or RFT for cohesionless media).
    pub face_law: FaceLaw,
    /// Edits of the laws ([`LawEdits::NONE`] in every real run).
    pub edits: LawEdits,
}

/// The coupling's defaults, the scenario file's (`[soil]`; their reasons are given there).
pub mod defaults {
    /// Elastic unloading modulus [Pa/m] (Chrono SCM's default).
    pub const ELASTIC_MODULUS: f64 = 5e7;
    /// Normal contact damping [Pa·s/m].
    pub const DAMPING: f64 = 8e4;
    /// Mobilisation length of the face's passive forces [m].
    pub const MOBILISATION_LENGTH: f64 = 0.5e-3;
    /// Node spacing [m].
    pub const NODE_SPACING: f64 = 1.5e-3;
    /// Bristle stiffness ratio.
    pub const SHEAR_STIFFNESS_RATIO: f64 = 20.0;
}

impl ContactModel {
    /// `soil` under a foot `leg` at gravity `gravity` [m/s²], with the scenario file's defaults
    /// for every constant of the coupling (repose at the soil's friction angle, no bulldozing).
    pub fn with_defaults(soil: Soil, leg: LegGeometry, gravity: f64, stepping_angle: f64) -> ContactModel {
        let repose_angle = soil.friction_angle;
        ContactModel {
            soil,
            leg,
            gravity,
            stepping_angle,
            options: ModelOptions::default(),
            elastic_modulus: defaults::ELASTIC_MODULUS,
            damping: defaults::DAMPING,
            mobilisation_length: defaults::MOBILISATION_LENGTH,
            node_spacing: defaults::NODE_SPACING,
            shear_stiffness_ratio: defaults::SHEAR_STIFFNESS_RATIO,
            excavation: super::DEFAULT_EXCAVATION_RATE,
            bulldozing_flow: 0.0,
            repose_angle,
            face_law: FaceLaw::Wedge,
            edits: LawEdits::NONE,
        }
    }

    /// Checks the coupling's own constants (the soil and leg have their own `validate`).
    pub fn validate(&self) -> Result<(), ParamError> {
        self.soil.validate()?;
        self.leg.validate()?;
        check_positive("elastic_modulus_pa_m", self.elastic_modulus)?;
        check_non_negative("soil_damping_pa_s_m", self.damping)?;
        check_positive("mobilisation_length_m", self.mobilisation_length)?;
        let b = self.leg.foot.bekker_b();
        check_range("node_spacing_m", self.node_spacing, 0.0, true, b / 4.0, false)?;
        check_ratio_and_rate(
            ("shear_stiffness_ratio", self.shear_stiffness_ratio),
            (
                "excavation_rate_per_m",
                self.excavation,
                super::MAX_EXCAVATION_RATE,
            ),
        )?;
        check_range("bulldozing_flow", self.bulldozing_flow, 0.0, false, 1.0, false)?;
        check_range(
            "repose_angle_rad",
            self.repose_angle,
            0.0,
            true,
            std::f64::consts::FRAC_PI_2,
            true,
        )
    }

    /// K scaled to the foot [m] (Godbole–Alcock).
    pub fn shear_modulus(&self) -> f64 {
        self.soil.shear_modulus_at(self.leg.foot.area())
    }

    /// The laws prepared for [`step`](super::step); errors where the leg has no failure wedge at α = 20°.
    pub fn laws(&self) -> Result<ContactLaws, ParamError> {
        let (s, e) = (&self.soil, self.edits);
        let shear_k = match e.unscaled_shear_modulus {
            true => s.shear_modulus_ref,
            false => self.shear_modulus(),
        };
        Ok(ContactLaws {
            nodes: NodeLaws {
                bekker_k: s.k_c / self.leg.foot.bekker_b() + s.k_phi,
                bekker_n: s.n * e.bekker_n_factor,
                elastic_modulus: self.elastic_modulus,
                cohesion: s.cohesion,
                tan_phi: s.friction_angle.tan(),
                shear_k,
                stiffness_ratio: self.shear_stiffness_ratio,
                excavation: self.excavation * e.excavation_factor,
                whole_depth: e.excavate_whole_depth,
                linear_shear: e.linear_shear,
                shear_sign: e.shear_sign,
            },
            faces: FaceLaws::new(s, &self.leg, self.gravity)?
                .with_law(self.face_law)
                .edited(
                    e.wedge_weight_factor,
                    e.no_flank_friction,
                    e.face_width_from_length,
                )
                .on_undisturbed_surface(e.face_on_undisturbed_surface),
            rake_offset: e.rake_offset,
            flow: self.bulldozing_flow,
            lose_moved: e.moved_soil_lost,
            yield_at_touch: e.yield_at_first_touch,
            level_face_motion: e.level_face_motion,
            tan_repose: self.repose_angle.tan(),
            foot: self.leg.foot,
            spacing: self.node_spacing,
            damping: self.damping,
            mobilisation: self.mobilisation_length,
            across: false,
        })
    }

    /// A bin of untouched soil for one foot of this model.
    pub fn fresh_soil(&self) -> SoilState {
        SoilState::new(self.node_spacing, 1)
    }
}

/// The coupling's laws, prepared once per run.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactLaws {
    /// What each node applies.
    pub nodes: NodeLaws,
    /// The face's element laws.
    pub faces: FaceLaws,
    /// Added to the rake ([`LawEdits::rake_offset`]) [rad].
    pub(super) rake_offset: f64,
    /// The fraction of the swept soil moved on.
    pub(super) flow: f64,
    /// G4's soil taken and not put down ([`LawEdits::moved_soil_lost`]).
    pub(super) lose_moved: bool,
    /// G4's yield recorded at a cell's first touch ([`LawEdits::yield_at_first_touch`]).
    pub(super) yield_at_touch: bool,
    /// G4's face moving level ([`LawEdits::level_face_motion`]).
    pub(super) level_face_motion: bool,
    /// tan θ_r of the erosion.
    pub(super) tan_repose: f64,
    pub(super) foot: FootShape,
    pub(super) spacing: f64,
    pub(super) damping: f64,
    pub(super) mobilisation: f64,
    /// Whether the sole's nodes shear across travel (Y) as well as along it: off for the
    /// single-leg rig, whose sole moves in the X–Z plane by construction (what its rapier
    /// state gives across is rounding, and the second axis costs 45 % of the rig's step);
    /// on for a walking rover ([`ContactLaws::with_shear_across`]).
    pub(super) across: bool,
}

impl ContactLaws {
    /// The same laws with the nodes shearing across the sole's direction over X too.
    pub fn with_shear_across(self) -> ContactLaws {
        ContactLaws { across: true, ..self }
    }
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
