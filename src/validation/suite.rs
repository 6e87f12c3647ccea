//! Validation suite files (`scenarios/validation/*.toml`): which soils, feet, loads and slips
//! to run, the stroke protocol, the free and braked runs, and the tolerances.
//!
//! A suite is turned into ordinary scenario files (one per run), so any point of a report can
//! be re-run with `testbed-sim run` and looked at in Rerun.

use std::fmt::Write;

use serde::Deserialize;

use crate::data::DataError;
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
    /// Sensor settings passed to every scenario (the scenario's `[sensors]` keys).
    #[serde(default)]
    pub sensors: Option<toml::Table>,
}

fn default_seed() -> u64 {
    1
}

/// Pass/fail limits of a suite. Relative errors are (measured − predicted) / predicted.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tolerances {
    /// RMS relative error of a force/slip curve, > 0.
    pub force_rms: f64,
    /// Largest relative error of any force point, > 0.
    pub force_worst: f64,
    /// RMS relative error of a slip/sinkage curve, > 0.
    pub sinkage_rms: f64,
    /// Largest relative error of any sinkage point, > 0.
    pub sinkage_worst: f64,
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
    pub servo_feedback: Option<String>,
    /// Soil-contact keys of the scenario's `[soil]` section (elastic modulus, damping, …).
    #[serde(default)]
    pub soil_contact: Option<toml::Table>,
    /// The carriage while the foot settles: `braked` or `free` (the scenario's
    /// `carriage.settle`).
    pub settle_carriage: Option<String>,
}

fn default_alpha() -> f64 {
    90.0
}

/// A foot of the suite: a vehicle's, or explicit sizes (the scenario's `[foot]` keys).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuiteFoot {
    /// Label in the report.
    pub name: String,
    /// Leg-load set-point [N], > 0.
    pub load_n: f64,
    /// A vehicle id whose foot to use.
    pub vehicle: Option<String>,
    /// `rectangle` or `circle`.
    pub shape: Option<String>,
    /// Rectangle length along travel [mm].
    pub length_mm: Option<f64>,
    /// Rectangle width [mm].
    pub width_mm: Option<f64>,
    /// Disc radius [mm].
    pub radius_mm: Option<f64>,
    /// Shank width [mm].
    pub leg_width_mm: Option<f64>,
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

/// Clearance of the lifted leg in free and braked runs [mm].
const LIFTED_CLEARANCE_MM: f64 = 50.0;

impl Suite {
    /// Parses a suite; TOML errors name the file, line and key.
    pub fn parse(file: &str, text: &str) -> Result<Suite, DataError> {
        toml::from_str(text).map_err(|e| DataError::from_toml(file, text, &e))
    }

    /// Checks every value, naming the field.
    pub fn validate(&self) -> Result<(), ParamError> {
        let t = &self.tolerances;
        for (name, v) in [
            ("tolerances.force_rms", t.force_rms),
            ("tolerances.force_worst", t.force_worst),
            ("tolerances.sinkage_rms", t.sinkage_rms),
            ("tolerances.sinkage_worst", t.sinkage_worst),
            ("tolerances.acceleration", t.acceleration),
            ("tolerances.hold_travel_mm", t.hold_travel_mm),
        ] {
            check_positive(name, v)?;
        }
        let s = &self.stroke;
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
            check_positive(&format!("foot[{k}].load_n"), f.load_n)?;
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

    /// Time from the start of the run at which the hip reaches `angle_deg` in the sweep [s].
    pub fn time_at_hip(&self, angle_deg: f64) -> f64 {
        let s = &self.stroke;
        s.settle_s + (angle_deg - s.hip_start_deg) / s.hip_rate_deg_s
    }

    /// The scenario file of one driven stroke at carriage slip `slip`.
    pub fn stroke_scenario(&self, soil: &str, foot: &SuiteFoot, slip: f64) -> String {
        let s = &self.stroke;
        let mut t = String::new();
        let name = format!("{}_{}_{}_slip{:.2}", self.name, soil, foot.name, slip);
        let duration = self.time_at_hip(s.window_end_deg) + 0.01;
        let _ = writeln!(
            t,
            "# Generated by `testbed-sim validate` from suite '{}'.",
            self.name
        );
        let _ = writeln!(t, "name = {}", quote(&name));
        let _ = writeln!(
            t,
            "description = {}",
            quote(&format!(
                "driven stroke at slip {slip}: {soil}, foot {}",
                foot.name
            ))
        );
        let _ = writeln!(t, "duration_s = {duration}");
        let _ = writeln!(t, "seed = {}\n", self.seed);
        let _ = writeln!(t, "[soil]\nid = {}", quote(soil));
        if let Some(extra) = &s.soil_contact {
            t.push_str(&table_body(extra));
        }
        t.push_str("\n[foot]\n");
        push_foot(&mut t, foot);
        let _ = writeln!(t, "stepping_angle_deg = {}", s.stepping_angle_deg);
        let _ = writeln!(
            t,
            "\n[carriage]\nmode = \"driven\"\nslip = {slip}\nrelease_s = {}",
            s.settle_s
        );
        if let Some(m) = &s.settle_carriage {
            let _ = writeln!(t, "settle = {}", quote(m));
        }
        let _ = writeln!(
            t,
            "\n[leg]\nspring_n_m = {}\ndamping_n_s_m = {}\nload_n = {}",
            s.spring_n_m, s.leg_damping_n_s_m, foot.load_n
        );
        if let Some(g) = s.servo_gain_m_n_s {
            let _ = writeln!(t, "servo_gain_m_n_s = {g}");
        }
        if let Some(f) = &s.servo_feedback {
            let _ = writeln!(t, "servo_feedback = {}", quote(f));
        }
        let _ = writeln!(
            t,
            "\n[hip]\nstart_deg = {}\nend_deg = {}\nrate_deg_s = {}\nhold_s = {}",
            s.hip_start_deg, s.hip_end_deg, s.hip_rate_deg_s, s.settle_s
        );
        self.push_sensors(&mut t);
        t
    }

    /// The scenario file of a free or braked run: leg lifted, hip held, bin tilted.
    pub fn dynamics_scenario(&self, run: &DynamicsRun, braked: bool, soil: &str, foot: &SuiteFoot) -> String {
        let mut t = String::new();
        let kind = if braked { "braked" } else { "free" };
        let _ = writeln!(
            t,
            "# Generated by `testbed-sim validate` from suite '{}'.",
            self.name
        );
        let _ = writeln!(t, "name = {}", quote(&format!("{}_{}", self.name, run.name)));
        let _ = writeln!(
            t,
            "description = {}",
            quote(&format!(
                "{kind} carriage, leg lifted, bin tilted {}°",
                run.tilt_deg
            ))
        );
        let _ = writeln!(t, "duration_s = {}\nseed = {}\n", run.duration_s, self.seed);
        let _ = writeln!(
            t,
            "[soil]\nid = {}\ngravity = {}\ntilt_deg = {}",
            quote(soil),
            quote(&run.gravity),
            run.tilt_deg
        );
        t.push_str("\n[foot]\n");
        push_foot(&mut t, foot);
        let _ = writeln!(
            t,
            "\n[carriage]\nmode = \"{kind}\"\nclearance_mm = {LIFTED_CLEARANCE_MM}"
        );
        if let Some(b) = run.brake_force_n {
            let _ = writeln!(t, "brake_force_n = {b}");
        }
        // The hip holds its start angle for the whole run: no sweep reaction on the carriage.
        let _ = writeln!(
            t,
            "\n[leg]\nspring_n_m = {}\nload_n = {}\n\n[hip]\nstart_deg = 0.0\nend_deg = 1.0\nrate_deg_s = 1.0\nhold_s = {}",
            self.stroke.spring_n_m,
            foot.load_n,
            run.duration_s + 1.0
        );
        self.push_sensors(&mut t);
        t
    }

    fn push_sensors(&self, t: &mut String) {
        t.push_str("\n[sensors]\n");
        if let Some(s) = &self.sensors {
            t.push_str(&table_body(s));
        }
        // Each F/T reading is turned into the bin frame with the sensor's /tf pose of its own
        // step, so /tf runs at the F/T rate (`validate` refuses a tf_rate_hz of the suite's).
        let ft_rate = self
            .sensors
            .as_ref()
            .and_then(|s| s.get("ft_rate_hz"))
            .and_then(|v| v.as_float().or(v.as_integer().map(|i| i as f64)))
            .unwrap_or(1000.0);
        let _ = writeln!(t, "tf_rate_hz = {ft_rate:?}");
    }
}

fn push_foot(t: &mut String, f: &SuiteFoot) {
    if let Some(v) = &f.vehicle {
        let _ = writeln!(t, "vehicle = {}", quote(v));
    }
    if let Some(s) = &f.shape {
        let _ = writeln!(t, "shape = {}", quote(s));
    }
    for (k, v) in [
        ("length_mm", f.length_mm),
        ("width_mm", f.width_mm),
        ("radius_mm", f.radius_mm),
        ("leg_width_mm", f.leg_width_mm),
    ] {
        if let Some(v) = v {
            let _ = writeln!(t, "{k} = {v}");
        }
    }
}

/// A TOML basic string.
fn quote(s: &str) -> String {
    toml::Value::String(s.to_string()).to_string()
}

/// `key = value` lines of a table.
fn table_body(table: &toml::Table) -> String {
    table.iter().map(|(k, v)| format!("{k} = {v}\n")).collect()
}
