//! What a suite's run reports: each stroke point, curve and dynamics check, the self-test it
//! ran under, and the whole result with its failures.

use serde::Serialize;

use super::curves::{Line, errors};
use super::{EquilibriumCheck, SimMutation, Tolerances};
use crate::terramech::Soil;

/// A soil parameter that [`Perturbation`] can scale.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SoilField {
    /// Cohesion c.
    Cohesion,
    /// Friction angle φ.
    FrictionAngle,
    /// Shear deformation modulus K.
    ShearModulus,
    /// Bekker k_c.
    KC,
    /// Bekker k_φ.
    KPhi,
}

impl SoilField {
    /// The names `--perturb` accepts.
    pub const NAMES: [&str; 5] = ["cohesion", "friction_angle", "shear_modulus", "k_c", "k_phi"];

    /// Parses one of [`SoilField::NAMES`].
    pub fn parse(s: &str) -> Option<SoilField> {
        Some(match s {
            "cohesion" => SoilField::Cohesion,
            "friction_angle" => SoilField::FrictionAngle,
            "shear_modulus" => SoilField::ShearModulus,
            "k_c" => SoilField::KC,
            "k_phi" => SoilField::KPhi,
            _ => return None,
        })
    }
}

/// Scales one parameter of the *simulated* soil only, leaving the model's: a self-test showing
/// that the gate notices a soil that differs from its record.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Perturbation {
    /// Which parameter.
    pub field: SoilField,
    /// Factor applied to it, > 0.
    pub factor: f64,
}

impl Perturbation {
    pub(super) fn apply(&self, soil: &mut Soil) {
        let p = match self.field {
            SoilField::Cohesion => &mut soil.cohesion,
            SoilField::FrictionAngle => &mut soil.friction_angle,
            SoilField::ShearModulus => &mut soil.shear_modulus_ref,
            SoilField::KC => &mut soil.k_c,
            SoilField::KPhi => &mut soil.k_phi,
        };
        *p *= self.factor;
    }
}

/// A deliberate change of the simulation only, for the gates' self-tests: a perturbed soil
/// parameter, and/or a mutated law (G4).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct SelfTest {
    /// A soil parameter of the simulated soil scaled.
    pub perturbation: Option<Perturbation>,
    /// A law of the simulated soil changed.
    pub mutation: Option<SimMutation>,
}

/// What a curve compares.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CurveKind {
    /// Horizontal force against slip: F/T sensor against Ho + Fd + Fa + Ff.
    ForceSlip,
    /// Sinkage against slip: motion capture against z₀ (1 + i)/(1 − 0.5 i).
    SlipSinkage,
    /// Sinkage at the end of the settle (slip 0): motion capture against Bekker's z₀ at the
    /// F/T sensor's load.
    StaticSinkage,
    /// The simulated face's Fd + Ff (its own element laws, from /testbed/soil/contact) against
    /// LPTPT's at the measured sinkage: in the flat-surface limit the one must reduce to the
    /// other (a consistency check of the face's laws and geometry, not a validation).
    FaceFlat,
    /// The simulated face's thrust where its element law is RFT (`[soil] face_law = "rft"`,
    /// or `"rft3d"` with its flanks) against `model/`'s analytic RFT face of the same law at the
    /// measured sinkage: the same law over the same geometry in the flat-surface limit (a
    /// consistency check, not a validation).
    FaceRft,
    /// The sole's own normal force (its nodes', ground truth) against the nodes' element laws
    /// integrated along the sole's recorded motion ([`super::sole_law`]): a consistency check
    /// of the sole's discretisation and laws, the excavation's included, not a validation.
    SoleLaw,
    /// A trench run's second push ([`TrenchPoint`]): the simulated face's Fd against LPTPT's
    /// Fd at the face's depth below the trench's floor (from the sole's replay): the
    /// flat-surface limit with the surface ahead lowered to the floor (a consistency check of
    /// the face reading the deformed surface). The flanks, which read the surface beside the
    /// foot, are left out: beside a trench of the foot's width that is soil no foot touched,
    /// where they are Jáky's at the sinkage as on fresh soil.
    TrenchFace,
    /// A trench run's second push: the sole's own normal force against its laws replayed along
    /// the whole recorded motion, the first push's compaction included (a consistency check).
    TrenchSoleLaw,
}

impl CurveKind {
    /// Short name used in file names and messages.
    pub fn name(self) -> &'static str {
        match self {
            CurveKind::ForceSlip => "force-slip",
            CurveKind::SlipSinkage => "slip-sinkage",
            CurveKind::StaticSinkage => "static-sinkage",
            CurveKind::FaceFlat => "face",
            CurveKind::FaceRft => "face-rft",
            CurveKind::SoleLaw => "sole-law",
            CurveKind::TrenchFace => "trench-face",
            CurveKind::TrenchSoleLaw => "trench-sole-law",
        }
    }
}

/// One driven stroke, measured and predicted.
#[derive(Debug, Clone, Serialize)]
pub struct StrokePoint {
    /// Carriage slip set-point.
    pub slip_set: f64,
    /// Slip measured from the encoder and motion capture, 1 − V/Vt.
    pub slip: f64,
    /// Carriage speed V [m/s] and the foot's stroke speed Vt [m/s], measured.
    pub carriage_speed_m_s: f64,
    /// Stroke speed Vt [m/s].
    pub stroke_speed_m_s: f64,
    /// Normal load from the F/T sensor plus the foot's weight [N].
    pub normal_n: f64,
    /// Horizontal force from the F/T sensor [N] (on the foot, opposing its slip: positive).
    pub force_n: f64,
    /// The carriage's load cell over the window [N]: the drive's force holding the carriage
    /// back against the foot's thrust (positive holding it back), the net pull a rig reads:
    /// the F/T force less the bearings' friction and the carriage's inertia.
    pub load_cell_n: f64,
    /// LPTPT force at the measured slip, sinkage and load [N].
    pub predicted_force_n: f64,
    /// The prediction's components Ho, Fd, Fa, Ff [N].
    pub predicted_components_n: [f64; 4],
    /// The simulated soil's own Ho, Fd, Fa, Ff over the window [N] (ground truth from
    /// /testbed/soil/contact; the sole's tilt makes up the rest of the horizontal force).
    pub simulated_components_n: [f64; 4],
    /// The simulated face's depth below the surface ahead of it over the window [m].
    pub face_depth_m: f64,
    /// Sinkage from motion capture [m].
    pub sinkage_m: f64,
    /// z₀ (1 + i)/(1 − 0.5 i) at the measured load and slip [m].
    pub predicted_sinkage_m: f64,
    /// Bekker static sinkage z₀ at the measured load [m].
    pub static_sinkage_m: f64,
    /// The sole's own vertical force over the window [N] (its nodes', ground truth from
    /// /testbed/soil/contact).
    pub sole_normal_n: f64,
    /// The nodes' element laws integrated along the sole's recorded motion, over the window
    /// [N] ([`super::sole_law`], the soil's record and laws unedited).
    pub sole_law_normal_n: f64,
    /// Samples averaged (F/T, motion capture).
    pub samples: [usize; 2],
    /// The soil's volume balance at the stroke's end: the soil moved onto nodes less the soil
    /// taken to move it, over the larger of the two (0 when none moved: a suite at flow 0).
    /// G1's conservation, gated at every stroke at [`VOLUME_TOLERANCE`]: a bookkeeping
    /// identity of the bulldozing (both sides are booked from the same sweep), which catches
    /// soil lost or created on its way, not a wrong amount moved.
    pub volume_imbalance: f64,
    /// Resistive force theory at the measured sinkage beside LPTPT, where it applies.
    pub rft: RftPoint,
    /// Wall-clock time of the run [s].
    pub wall_s: f64,
}

/// A stroke into the previous stroke's trench ([`super::TrenchRun`]): both pushes measured as
/// the suite's strokes are, and the trench's floor ahead of the second push's face.
#[derive(Debug, Clone, Serialize)]
pub struct TrenchPoint {
    /// The run's name.
    pub name: String,
    /// Soil id.
    pub soil: String,
    /// Foot name.
    pub foot: String,
    /// The first push, into fresh soil.
    pub first: StrokePoint,
    /// The second push, into the first's trench.
    pub second: StrokePoint,
    /// The trench's floor just beyond the loaded face's edge in the second window, below the
    /// undisturbed surface, as the sole's laws replayed along its recorded motion left it [m].
    pub floor_m: f64,
    /// The loaded face's edge below that floor over the second window [m].
    pub face_depth_below_floor_m: f64,
    /// How much deeper the floor lies [`FLOOR_REACH`] face depths further ahead [m] (0 on a
    /// flat floor, negative where it rises; a gated run fails past [`FLAT_FLOOR`] of the face's
    /// depth either way).
    pub floor_drop_m: f64,
    /// LPTPT's Fd at `face_depth_below_floor_m` [N].
    pub predicted_fd_n: f64,
}

/// `model/`'s analytic RFT at a stroke's measured sinkage and the model's stepping angle: the
/// second model of the side-by-side table (LPTPT, RFT, simulated testbed).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct RftPoint {
    /// The stepping angle both models are evaluated at [deg].
    pub stepping_angle_deg: f64,
    /// The cohesive terms' share of Reece's passive force there (over 5 %: RFT does not apply).
    pub cohesion_share: f64,
    /// RFT's face thrust [N], where RFT applies (and the record measures ζ).
    pub face_n: Option<f64>,
    /// RFT's sole + face thrust [N], where it applies.
    pub total_n: Option<f64>,
    /// 3-D RFT's face + flanks thrust [N] (the counterpart of the simulated Fd + Ff), where
    /// RFT applies (ξ_n from the record's density and tan φ: no ζ needed), the mean over the
    /// simulated face's rakes in the window.
    pub face_3d_n: Option<f64>,
    /// 3-D RFT's sole + face + flanks thrust [N], where it applies (the face and flanks as in
    /// `face_3d_n`).
    pub total_3d_n: Option<f64>,
}

/// One compared point of a curve.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct CurvePoint {
    /// Measured slip.
    pub slip: f64,
    /// Measured value (N or m).
    pub measured: f64,
    /// Predicted value (N or m).
    pub predicted: f64,
    /// (measured − predicted) / predicted.
    pub error: f64,
    /// Inside G3's domain: the curve's verdict counts it.
    pub gated: bool,
}

/// A curve of one soil and foot, with its verdict.
#[derive(Debug, Clone, Serialize)]
pub struct Curve {
    /// What is compared.
    pub kind: CurveKind,
    /// Soil id.
    pub soil: String,
    /// Foot name.
    pub foot: String,
    /// The compared points, by slip.
    pub points: Vec<CurvePoint>,
    /// The analytic curve at the foot's nominal load over slip (for the plot): (slip, value).
    pub model_line: Vec<(f64, f64)>,
    /// The second model at each point's measured state, where it applies (for the plot): RFT's
    /// thrust on a force/slip curve (slip, N); empty elsewhere.
    pub second_model: Vec<(f64, f64)>,
    /// RMS relative error.
    pub rms_error: f64,
    /// Largest |relative error|.
    pub worst_error: f64,
    /// The tolerances applied (RMS, worst).
    pub tolerance: [f64; 2],
    /// Whether both are within tolerance.
    pub pass: bool,
}

impl CurvePoint {
    /// A point, its relative error computed.
    pub(super) fn new(slip: f64, measured: f64, predicted: f64, gated: bool) -> CurvePoint {
        CurvePoint {
            slip,
            measured,
            predicted,
            error: measured / predicted - 1.0,
            gated,
        }
    }
}

impl Curve {
    /// A curve of `points`, judged on its gated ones against `tolerance` (RMS, worst).
    pub(super) fn judged(
        kind: CurveKind,
        soil: &str,
        foot: &str,
        points: Vec<CurvePoint>,
        model_line: Line,
        tolerance: [f64; 2],
    ) -> Curve {
        let (rms, worst) = errors(&points);
        Curve {
            kind,
            soil: soil.to_string(),
            foot: foot.to_string(),
            points,
            model_line,
            second_model: Vec::new(),
            rms_error: rms,
            worst_error: worst,
            tolerance,
            pass: rms <= tolerance[0] && worst <= tolerance[1],
        }
    }

    /// `soil / foot / kind`, the curve's name in messages.
    pub fn label(&self) -> String {
        format!("{} / {} / {}", self.soil, self.foot, self.kind.name())
    }
}

/// What a free or braked run checks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum DynamicsKind {
    /// A free carriage accelerating downhill.
    Free,
    /// A free carriage that bearing friction holds.
    FreeHold,
    /// A braked carriage that the brake holds.
    BrakedHold,
    /// A braked carriage slipping downhill.
    BrakedSlip,
}

impl DynamicsKind {
    /// As in the report: `free`, `free-hold`, `braked-hold` or `braked-slip`.
    pub fn name(self) -> &'static str {
        match self {
            DynamicsKind::Free => "free",
            DynamicsKind::FreeHold => "free-hold",
            DynamicsKind::BrakedHold => "braked-hold",
            DynamicsKind::BrakedSlip => "braked-slip",
        }
    }

    /// A held carriage, whose check is its travel rather than its acceleration.
    pub fn is_hold(self) -> bool {
        matches!(self, DynamicsKind::FreeHold | DynamicsKind::BrakedHold)
    }
}

/// A free or braked run against closed-form dynamics.
#[derive(Debug, Clone, Serialize)]
pub struct DynamicsCheck {
    /// Run name.
    pub name: String,
    /// What it checks.
    pub kind: DynamicsKind,
    /// What is compared, with its unit.
    pub quantity: String,
    /// Measured from the encoder.
    pub measured: f64,
    /// Closed form.
    pub expected: f64,
    /// Relative error (acceleration) or travel [mm] (hold).
    pub error: f64,
    /// Tolerance on `error`.
    pub tolerance: f64,
    /// Within tolerance.
    pub pass: bool,
    /// The closed form used.
    pub formula: String,
}

/// The suite's outcome.
#[derive(Debug, Clone, Serialize)]
pub struct SuiteResult {
    /// Suite name.
    pub suite: String,
    /// The simulation's deliberate change, if any.
    pub self_test: SelfTest,
    /// Tolerances used.
    #[serde(skip)]
    pub tolerances: Option<Tolerances>,
    /// Every stroke: (soil, foot, point).
    pub strokes: Vec<(String, String, StrokePoint)>,
    /// Force/slip and slip/sinkage curves.
    pub curves: Vec<Curve>,
    /// Free and braked runs.
    pub dynamics: Vec<DynamicsCheck>,
    /// Strokes with a free or braked carriage against LPTPT's equilibrium slip.
    pub equilibria: Vec<EquilibriumCheck>,
    /// Strokes into the previous stroke's trench.
    pub trenches: Vec<TrenchPoint>,
    /// The generated scenario files: (file name, text).
    #[serde(skip)]
    pub scenarios: Vec<(String, String)>,
    /// Wall-clock time of the whole suite [s].
    pub wall_s: f64,
    /// Every curve and run within tolerance.
    pub pass: bool,
}

/// The largest |volume imbalance| of a stroke: rounding (the worst measured is 6.1e-15, on
/// moved_soil; the soil invariants test holds the field to 1e-9 too).
pub const VOLUME_TOLERANCE: f64 = 1e-9;

/// How far ahead of the face a trench's floor is checked for flatness, in face depths: about
/// the reach of a passive wedge's rupture plane (H cot(45° − φ/2), 1.4 to 2 H for φ = 18–35°,
/// longer with soil–face friction).
pub const FLOOR_REACH: f64 = 3.0;

/// The largest change of a trench's floor (deeper or shallower) over [`FLOOR_REACH`] face
/// depths ahead of the face, as a share of the face's depth, at which the trench gate's
/// flat-surface limit is taken to hold (measured at most 3.3 %, the disc's, in the default
/// suite; VL1 at slip 0.8: 11 %).
pub const FLAT_FLOOR: f64 = 0.05;

impl TrenchPoint {
    /// Whether the floor ahead of the second face is flat enough for the trench gate.
    pub fn floor_flat(&self) -> bool {
        self.floor_drop_m.abs() <= FLAT_FLOOR * self.face_depth_below_floor_m
    }
}

impl StrokePoint {
    /// Whether the soil kept its volume, but for what it compacted.
    pub fn volume_kept(&self) -> bool {
        self.volume_imbalance.abs() <= VOLUME_TOLERANCE
    }
}

impl SuiteResult {
    /// The names of the curves and runs outside tolerance.
    pub fn failures(&self) -> Vec<String> {
        let mut f: Vec<String> = self
            .curves
            .iter()
            .filter(|c| !c.pass)
            .map(|c| c.label())
            .collect();
        f.extend(
            self.dynamics
                .iter()
                .filter(|d| !d.pass)
                .map(|d| format!("{} ({})", d.name, d.kind.name())),
        );
        let equilibria = self.equilibria.iter().filter(|e| !e.pass);
        f.extend(equilibria.map(|e| format!("{} (equilibrium)", e.name)));
        let lost = self.strokes.iter().filter(|(_, _, p)| !p.volume_kept());
        f.extend(lost.map(|(s, foot, p)| format!("{s} / {foot} / slip {:.2} (volume)", p.slip_set)));
        let lost = self.trenches.iter().filter(|t| !t.second.volume_kept());
        f.extend(lost.map(|t| format!("{} (trench volume)", t.name)));
        // A gated trench's face off a flat floor is outside the gate's limit: a failure, so
        // that a changed soil (or a slip too low) cannot pass it unseen.
        let gated = self.tolerances.as_ref().is_some_and(|t| t.trench_face.is_some());
        let sloped = self.trenches.iter().filter(|t| gated && !t.floor_flat());
        f.extend(sloped.map(|t| {
            format!(
                "{} (trench floor not flat: falls {:.1} % of the face's depth over {FLOOR_REACH} depths ahead; at most ±{:.0} %)",
                t.name,
                100.0 * t.floor_drop_m / t.face_depth_below_floor_m,
                100.0 * FLAT_FLOOR
            )
        }));
        f
    }
}
