//! Validation suite files (`scenarios/validation/*.toml`): which soils, feet, loads and slips
//! to run, the stroke protocol, the free and braked runs, and the tolerances.
//!
//! A suite is turned into ordinary scenario files (one per run), so any point of a report can
//! be re-run with `testbed-sim run` and looked at in Rerun.

use serde::Deserialize;

use crate::data::DataError;
use crate::sim::scenario::{FootSection, Settle};
use crate::sim::testbed::ServoFeedback;
use crate::terramech::error::{ParamError, check_non_negative, check_positive, check_range};

/// One validation suite.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Suite {
    /// Suite name (used in report file names).
    pub name: String,
    /// What it checks.
    #[serde(default)]
    pub description: String,
    /// Seed of the sensors' noise.
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Pass/fail limits.
    pub tolerances: Tolerances,
    /// The driven stroke used by every force/slip point.
    pub stroke: Stroke,
    /// Soil ids of the force/slip and slip/sinkage curves.
    pub soils: Vec<String>,
    /// Carriage slip ratios of each curve, each in (0, 1).
    pub slips: Vec<f64>,
    /// Feet of the curves.
    #[serde(rename = "foot")]
    pub feet: Vec<SuiteFoot>,
    /// Free-carriage runs.
    #[serde(default)]
    pub free: Vec<DynamicsRun>,
    /// Braked-carriage runs.
    #[serde(default)]
    pub braked: Vec<DynamicsRun>,
    /// Strokes with a free or braked carriage, whose slip is an outcome (G3's equilibria).
    #[serde(default)]
    pub equilibrium: Vec<EquilibriumRun>,
    /// Strokes into the trench the stroke before dug.
    #[serde(default)]
    pub trench: Vec<TrenchRun>,
    /// Sensor settings passed to every scenario (the scenario's `[sensors]` keys).
    #[serde(default)]
    pub sensors: Option<toml::Table>,
}

fn default_seed() -> u64 {
    1
}

/// Pass/fail limits of a suite. Relative errors are (measured − predicted) / predicted.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tolerances {
    /// G3's domain for the force/slip curve: points at a measured slip of at least this are
    /// gated, the others plotted and reported, in [0, 1].
    pub force_domain_min_slip: f64,
    /// ... and only for these soils (the others are reported).
    pub force_domain_soils: Vec<String>,
    /// RMS relative error of the gated force/slip points, > 0.
    pub force_rms: f64,
    /// Largest relative error of any gated force point, > 0.
    pub force_worst: f64,
    /// Relative error of the sinkage at the end of the settle (slip 0) against Bekker's at the
    /// measured load, > 0.
    pub static_sinkage: f64,
    /// Largest relative error of the simulated face's Fd + Ff against LPTPT's at every stroke,
    /// > 0: the flat-surface limit, for a suite whose soil is not moved (`bulldozing_flow` 0).
    /// Absent: the face is reported, not gated.
    pub face_flat: Option<f64>,
    /// Largest relative error of the sole's own normal force against its nodes' laws
    /// integrated along its recorded motion ([`super::sole_law`]), at every stroke, > 0.
    /// Absent: reported, not gated.
    pub sole_law: Option<f64>,
    /// Largest relative error of the simulated face's Fd in a trench run's second push against
    /// LPTPT's Fd at the face's depth below the trench's floor, > 0: the flat-surface limit
    /// with the surface ahead lowered to the floor, the floor where the sole's recorded poses
    /// left it (its laws replayed along them), not read from the simulated field. Absent:
    /// reported, not gated.
    pub trench_face: Option<f64>,

    /// Relative error of a free or slipping braked carriage's acceleration, > 0.
    pub acceleration: f64,
    /// Largest travel of a carriage the brake should hold [mm], > 0.
    pub hold_travel_mm: f64,
}

/// The driven stroke: the foot settles (carriage braked, or free: `settle_carriage`) with the hip at its start angle,
/// then the hip sweeps the foot back at a constant rate while the carriage is driven at
/// V = (1 − i) Vt. Forces, slip and sinkage are averaged while the hip is inside the window.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stroke {
    /// Settling time before the stroke [s], > 0.
    pub settle_s: f64,
    /// Hip angle at the start of the sweep [°].
    pub hip_start_deg: f64,
    /// Hip angle at the end of the sweep [°].
    pub hip_end_deg: f64,
    /// Hip rate [°/s], > 0.
    pub hip_rate_deg_s: f64,
    /// Hip angle where the measurement window opens [°].
    pub window_start_deg: f64,
    /// Hip angle where it closes [°], ≤ `hip_end_deg`.
    pub window_end_deg: f64,
    /// Stepping angle α for Fd [°].
    #[serde(default = "default_alpha")]
    pub stepping_angle_deg: f64,
    /// Leg spring stiffness [N/m].
    pub spring_n_m: f64,
    /// Leg spring damping [N·s/m].
    #[serde(default)]
    pub leg_damping_n_s_m: f64,
    /// Load servo gain [m/(N·s)]; the scenario default when absent.
    pub servo_gain_m_n_s: Option<f64>,
    /// What the servo holds: `potentiometer` or `vertical_load` (the scenario key).
    pub servo_feedback: Option<ServoFeedback>,
    /// Soil-contact keys of the scenario's `[soil]` section (elastic modulus, damping, …).
    #[serde(default)]
    pub soil_contact: Option<toml::Table>,
    /// The carriage while the foot settles: `braked` or `free` (the scenario's
    /// `carriage.settle`).
    pub settle_carriage: Option<Settle>,
}

fn default_alpha() -> f64 {
    90.0
}

/// A foot of the suite: the scenario's `[foot]` keys (a vehicle's foot, or explicit sizes)
/// with a name and a load. The stroke sets the stepping angle.
#[derive(Debug, Clone, Deserialize)]
#[serde(try_from = "RawSuiteFoot")]
pub struct SuiteFoot {
    /// Label in the report.
    pub name: String,
    /// Leg-load set-point [N], > 0.
    pub load_n: f64,
    /// The foot, as a scenario's `[foot]`.
    pub foot: FootSection,
}

/// A `[[foot]]` as written: its name and load, the rest a scenario's `[foot]` keys. serde's
/// flatten cannot deny unknown keys, so the rest is kept as a table and read as a
/// [`FootSection`] on its own, which does.
#[derive(Deserialize)]
struct RawSuiteFoot {
    name: String,
    load_n: f64,
    #[serde(flatten)]
    rest: toml::Table,
}

impl TryFrom<RawSuiteFoot> for SuiteFoot {
    type Error = String;

    fn try_from(r: RawSuiteFoot) -> Result<SuiteFoot, String> {
        let foot = FootSection::deserialize(toml::Value::Table(r.rest))
            .map_err(|e| format!("[[foot]] '{}': {}", r.name, e.message().trim_end()))?;
        if foot.stepping_angle_deg.is_some() {
            return Err(format!(
                "[[foot]] '{}': stepping_angle_deg is not set per foot (the suite's stroke.stepping_angle_deg applies to every foot)",
                r.name
            ));
        }
        Ok(SuiteFoot {
            name: r.name,
            load_n: r.load_n,
            foot,
        })
    }
}

impl Stroke {
    /// Checks the protocol: a settling time, a sweep, and a window inside it.
    fn validate(&self) -> Result<(), ParamError> {
        let s = self;
        check_positive("stroke.settle_s", s.settle_s)?;
        check_positive("stroke.hip_rate_deg_s", s.hip_rate_deg_s)?;
        check_range("stroke.hip_start_deg", s.hip_start_deg, -45.0, false, 45.0, false)?;
        check_range(
            "stroke.hip_end_deg",
            s.hip_end_deg,
            s.hip_start_deg,
            true,
            45.0,
            false,
        )?;
        check_range(
            "stroke.window_start_deg",
            s.window_start_deg,
            s.hip_start_deg,
            true,
            s.hip_end_deg,
            true,
        )?;
        check_range(
            "stroke.window_end_deg",
            s.window_end_deg,
            s.window_start_deg,
            true,
            s.hip_end_deg,
            false,
        )?;
        check_positive("stroke.spring_n_m", s.spring_n_m)?;
        check_non_negative("stroke.leg_damping_n_s_m", s.leg_damping_n_s_m)?;
        if let Some(g) = s.servo_gain_m_n_s {
            check_positive("stroke.servo_gain_m_n_s", g)?;
        }
        Ok(())
    }
}

impl SuiteFoot {
    /// Checks the `k`-th foot's load.
    fn validate(&self, k: usize) -> Result<(), ParamError> {
        check_positive(&format!("foot[{k}].load_n"), self.load_n)
    }
}

/// A free or braked run with the leg lifted clear of the soil.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DynamicsRun {
    /// Label in the report.
    pub name: String,
    /// Bin tilt [°] (positive: the carriage's +x end up).
    pub tilt_deg: f64,
    /// Duration [s], > 0.
    pub duration_s: f64,
    /// Brake force [N] (braked runs only).
    pub brake_force_n: Option<f64>,
    /// Gravity: earth, mars, moon or m/s² (default earth).
    #[serde(default = "default_gravity")]
    pub gravity: String,
}

fn default_gravity() -> String {
    "earth".into()
}

/// The suite's stroke with the carriage free or braked instead of driven: the slip is what the
/// soil's thrust and the carriage's resistance make it.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EquilibriumRun {
    /// Label in the report.
    pub name: String,
    /// Soil id.
    pub soil: String,
    /// The name of one of the suite's `[[foot]]`.
    pub foot: String,
    /// Bin tilt [°], in (−30, 30) (positive: the carriage climbs).
    #[serde(default)]
    pub tilt_deg: f64,
    /// Brake force [N], ≥ 0; absent: a free carriage.
    pub brake_force_n: Option<f64>,
    /// Declared inside G3's force domain (its soil listed there): gated, and failed if its
    /// measured slip falls below the domain's minimum. Otherwise reported.
    #[serde(default)]
    pub gated: bool,
}

/// A stroke into the previous stroke's trench (issue 26): the suite's stroke at `slip`, then
/// the foot lifted, swung back to the start angle and placed again, and pushed a second time.
/// The carriage moves on by (1 − i) of the first push's travel, so at a high slip the second
/// footprint lands a little ahead of the first and slides back along its trench: the window of
/// the second push (the stroke's window, one gait cycle later) is inside it.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrenchRun {
    /// Label in the report.
    pub name: String,
    /// Soil id.
    pub soil: String,
    /// The name of one of the suite's `[[foot]]` (one trench run per soil and foot).
    pub foot: String,
    /// Carriage slip of both pushes, in [0.6, 1). Measured, the run is refused (exit 2) if the
    /// second window's face is not below the trench's floor at every step, and fails its gate
    /// (exit 1) when the suite gates the trench's face and the floor ahead of it is not flat:
    /// at a lower slip the window lies where the first push was still sinking (the suite's
    /// stroke needs about 0.9 on VL1; 0.6 to 0.8 fail the flatness there).
    pub slip: f64,
    /// How far the servo lifts the foot between the pushes [mm], in (0, 100]: it must clear
    /// the sinkage.
    #[serde(default = "default_trench_lift")]
    pub lift_mm: f64,
}

fn default_trench_lift() -> f64 {
    30.0
}

/// The lift's and the placing descent's speed of a trench run [mm/s] (the scenario's default).
pub const TRENCH_LIFT_RATE_MM_S: f64 = 50.0;
/// The swing's hip rate of a trench run [°/s] (the scenario's default).
pub const TRENCH_SWING_RATE_DEG_S: f64 = 30.0;

impl Suite {
    /// Parses a suite; TOML errors name the file, line and key.
    pub fn parse(file: &str, text: &str) -> Result<Suite, DataError> {
        toml::from_str(text).map_err(|e| DataError::from_toml(file, text, &e))
    }

    /// Checks every value, naming the field.
    pub fn validate(&self) -> anyhow::Result<()> {
        self.validate_names()?;
        Ok(self.validate_values()?)
    }

    /// Checks every number and reference, naming the field.
    fn validate_values(&self) -> Result<(), ParamError> {
        let t = &self.tolerances;

        for (name, v) in [
            ("tolerances.force_rms", t.force_rms),
            ("tolerances.force_worst", t.force_worst),
            ("tolerances.static_sinkage", t.static_sinkage),
            ("tolerances.acceleration", t.acceleration),
            ("tolerances.hold_travel_mm", t.hold_travel_mm),
        ] {
            check_positive(name, v)?;
        }
        if let Some(f) = t.sole_law {
            check_positive("tolerances.sole_law", f)?;
        }
        if let Some(f) = t.face_flat {
            check_positive("tolerances.face_flat", f)?;
        }
        if let Some(f) = t.trench_face {
            check_positive("tolerances.trench_face", f)?;
        }
        let domain = t.force_domain_min_slip;
        crate::terramech::error::check_range(
            "tolerances.force_domain_min_slip",
            domain,
            0.0,
            false,
            1.0,
            false,
        )?;

        self.stroke.validate()?;
        if self.soils.is_empty() {
            return Err(ParamError::new("soils", 0.0, "at least one soil id"));
        }
        if self.slips.is_empty() {
            return Err(ParamError::new("slips", 0.0, "at least one slip ratio"));
        }
        for (k, &i) in self.slips.iter().enumerate() {
            check_range(&format!("slips[{k}]"), i, 0.0, true, 1.0, true)?;
        }
        if self.feet.is_empty() {
            return Err(ParamError::new("foot", 0.0, "at least one [[foot]]"));
        }
        for (k, f) in self.feet.iter().enumerate() {
            f.validate(k)?;
        }
        for (k, r) in self.free.iter().chain(&self.braked).enumerate() {
            check_positive(&format!("run[{k}] '{}'.duration_s", r.name), r.duration_s)?;
        }
        if let Some(v) = self.sensors.as_ref().and_then(|s| s.get("tf_rate_hz")) {
            return Err(ParamError::new(
                "sensors.tf_rate_hz",
                v.as_float()
                    .or(v.as_integer().map(|i| i as f64))
                    .unwrap_or(f64::NAN),
                "not set in a suite: /tf runs at the F/T rate, each reading needs its step's pose",
            ));
        }
        self.validate_equilibria()?;
        self.validate_trenches()?;
        for r in &self.braked {
            if r.brake_force_n.is_none() {
                return Err(ParamError::new(
                    format!("braked '{}'.brake_force_n", r.name),
                    f64::NAN,
                    "a brake force in N (it is missing)",
                ));
            }
        }
        Ok(())
    }

    /// Checks the names that become report file names: the suite's, each soil id, foot and
    /// run name (plain file stems, see [`crate::names`]).
    fn validate_names(&self) -> Result<(), crate::names::NameError> {
        use crate::names::check_file_stem;
        check_file_stem("name", &self.name)?;
        for (k, s) in self.soils.iter().enumerate() {
            check_file_stem(&format!("soils[{k}]"), s)?;
        }
        for (k, f) in self.feet.iter().enumerate() {
            check_file_stem(&format!("foot[{k}].name"), &f.name)?;
        }
        let runs = self.free.iter().map(|r| ("free", &r.name));
        let runs = runs.chain(self.braked.iter().map(|r| ("braked", &r.name)));
        let runs = runs.chain(self.equilibrium.iter().map(|r| ("equilibrium", &r.name)));
        let runs = runs.chain(self.trench.iter().map(|r| ("trench", &r.name)));
        for (k, (table, name)) in runs.enumerate() {
            check_file_stem(&format!("{table} run {k}: name"), name)?;
        }
        Ok(())
    }

    /// Checks the equilibrium runs: tilt, brake, a foot of the suite, and a gated run's soil
    /// inside G3's domain.
    fn validate_equilibria(&self) -> Result<(), ParamError> {
        let t = &self.tolerances;
        for (k, e) in self.equilibrium.iter().enumerate() {
            let field = |f: &str| format!("equilibrium[{k}] '{}'.{f}", e.name);
            check_range(&field("tilt_deg"), e.tilt_deg, -30.0, true, 30.0, true)?;
            if let Some(b) = e.brake_force_n {
                check_non_negative(&field("brake_force_n"), b)?;
            }
            if e.gated && !t.force_domain_soils.contains(&e.soil) {
                return Err(ParamError::new(
                    field("gated"),
                    1.0,
                    format!(
                        "false: '{}' is not among tolerances.force_domain_soils ({})",
                        e.soil,
                        t.force_domain_soils.join(", ")
                    ),
                ));
            }
            self.check_foot(field("foot"), &e.foot)?;
        }
        Ok(())
    }

    /// Checks that `foot` names a `[[foot]]` of the suite (`field` names the key).
    fn check_foot(&self, field: String, foot: &str) -> Result<(), ParamError> {
        if self.feet.iter().any(|f| f.name == foot) {
            return Ok(());
        }
        let names: Vec<&str> = self.feet.iter().map(|f| f.name.as_str()).collect();
        Err(ParamError::new(
            field,
            f64::NAN,
            format!("'{foot}' is not a [[foot]] of the suite ({})", names.join(", ")),
        ))
    }

    /// Checks the trench runs: slip, lift, a foot of the suite, one run per soil and foot.
    fn validate_trenches(&self) -> Result<(), ParamError> {
        for (k, r) in self.trench.iter().enumerate() {
            let field = |f: &str| format!("trench[{k}] '{}'.{f}", r.name);
            check_range(&field("slip"), r.slip, 0.6, false, 1.0, true)?;
            check_range(&field("lift_mm"), r.lift_mm, 0.0, true, 100.0, false)?;
            self.check_foot(field("foot"), &r.foot)?;
            if self.trench[..k]
                .iter()
                .any(|o| o.soil == r.soil && o.foot == r.foot)
            {
                return Err(ParamError::new(
                    field("foot"),
                    f64::NAN,
                    format!(
                        "'{}' on '{}' a second time: one trench run per soil and foot",
                        r.foot, r.soil
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The length of one gait cycle of a trench run lifting `lift_mm` [s]: load (the settle),
    /// push, lift, swing back, place (the testbed's schedule, `GaitCycle::period`).
    pub fn trench_period(&self, lift_mm: f64) -> f64 {
        let s = &self.stroke;
        let sweep = s.hip_end_deg - s.hip_start_deg;
        s.settle_s
            + sweep / s.hip_rate_deg_s
            + 2.0 * lift_mm / TRENCH_LIFT_RATE_MM_S
            + sweep / TRENCH_SWING_RATE_DEG_S
    }

    /// Time from the start of the run at which the hip reaches `angle_deg` in the sweep [s].
    pub fn time_at_hip(&self, angle_deg: f64) -> f64 {
        let s = &self.stroke;
        s.settle_s + (angle_deg - s.hip_start_deg) / s.hip_rate_deg_s
    }
}
