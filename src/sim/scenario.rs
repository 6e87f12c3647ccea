//! Scenario files (`scenarios/*.toml`): one testbed run, in SI or with a unit suffix
//! (`_deg`, `_mm`, `_hz`). Unknown keys are errors naming the key and line; every value is
//! checked, naming the field, before the run starts. This is the edge where degrees and
//! millimetres become SI.

use serde::{Deserialize, Serialize};

use super::math::DVec3;
use super::sensors::SensorSpec;
use super::soil_contact::{self, ContactModel};
use super::testbed::{CarriageMode, GaitCycle, HipProfile, LegSpring, ServoFeedback, TestbedConfig};

use crate::data::{DataError, SoilDb, VehicleDb};
use crate::terramech::error::{ParamError, check_non_negative, check_positive, check_range};
use crate::terramech::leg::check_stepping_angle_deg;
use crate::terramech::{FootShape, LegGeometry, ModelOptions};

/// A scenario as written in the file.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Short name; the default recording is `out/<name>.mcap`.
    pub name: String,
    /// What the run shows.
    #[serde(default)]
    pub description: String,
    /// Simulated duration [s], > 0.
    pub duration_s: f64,
    /// Time step [s], > 0 (1 ms is the design point).
    #[serde(default = "default_dt")]
    pub dt_s: f64,
    /// Constraint-solver (PGS) iterations per step, 1–32 (the joints are reduced coordinates;
    /// the iterations converge the motors and limits).
    #[serde(default = "default_iterations")]
    pub solver_iterations: usize,
    /// Noise seed (`--seed` overrides).
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// The soil bin.
    pub soil: SoilSection,
    /// The foot: from a vehicle of the database, or given here.
    pub foot: FootSection,
    /// The carriage.
    pub carriage: CarriageSection,
    /// The sprung leg and its servo.
    pub leg: LegSection,
    /// The hip sweep.
    pub hip: HipSection,
    /// A gait cycle repeating the sweep; absent: one stroke.
    #[serde(default)]
    pub gait: Option<GaitSection>,
    /// Sensors.
    #[serde(default)]
    pub sensors: SensorSection,
    /// An on-line soil estimator in the loop; absent: none.
    #[serde(default)]
    pub estimator: Option<EstimatorSection>,
}

/// `[estimator]`: the on-line soil estimator ([`super::estimator`]) and its live GO/NO-GO.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct EstimatorSection {
    /// The prior soil (a database id): the prior mean, and every value not estimated.
    pub prior_soil: String,
    /// The parameters estimated (of `k_eq`, `n`, `tau_max_pa`); the others are held at the
    /// prior's.
    #[serde(default = "all_estimated")]
    pub parameters: Vec<String>,
    /// Prior means of k_eq = kc/b + kphi on this foot [N/m^(n+2)], of n and of τ_max at the
    /// leg load [Pa], > 0; default the prior soil's (which also supplies φ, δ, c_a, K).
    #[serde(default)]
    pub prior_k_eq: Option<f64>,
    /// See `prior_k_eq`.
    #[serde(default)]
    pub prior_n: Option<f64>,
    /// See `prior_k_eq`.
    #[serde(default)]
    pub prior_tau_max_pa: Option<f64>,
    /// Prior σ of ln k_eq (a factor of e^σ), > 0.
    #[serde(default = "one")]
    pub prior_k_log_sigma: f64,
    /// Prior σ of n, > 0.
    #[serde(default = "prior_n_sigma")]
    pub prior_n_sigma: f64,
    /// The soil's rate coefficient [Pa·s/m], ≥ 0, taken as known: the load the settle's
    /// sinking speed carries; default the simulated soil's normal damping
    /// (`soil.damping_pa_s_m`), which a physical rig replaces with its soil's.
    #[serde(default)]
    pub rate_pa_s_m: Option<f64>,
    /// Prior σ of ln τ_max, > 0.
    #[serde(default = "one")]
    pub prior_tau_log_sigma: f64,
    /// Relative model error of each update, in [0, 1].
    #[serde(default = "model_error")]
    pub model_error: f64,
    /// The vehicle of the GO/NO-GO (a database id).
    pub vehicle: String,
    /// The slope [deg], in [0, 89.9].
    pub slope_deg: f64,
    /// The gait, `wave` or `tripod`.
    #[serde(default = "wave")]
    pub gait: String,
    /// Required thrust = margin × m g sin(slope), ≥ 1.
    #[serde(default = "one")]
    pub margin: f64,
    /// The slip the thrust is evaluated at, in (0, 1].
    #[serde(default = "half")]
    pub max_slip: f64,
}

fn all_estimated() -> Vec<String> {
    super::estimator::NAMES.iter().map(|s| s.to_string()).collect()
}
fn one() -> f64 {
    1.0
}
fn half() -> f64 {
    0.5
}
fn prior_n_sigma() -> f64 {
    0.3
}
fn model_error() -> f64 {
    0.05
}
fn wave() -> String {
    "wave".into()
}

fn default_dt() -> f64 {
    1e-3
}
fn default_iterations() -> usize {
    4
}
fn default_seed() -> u64 {
    1
}

/// `[soil]`: the bin.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SoilSection {
    /// Soil id in the database.
    pub id: String,
    /// `earth`, `mars`, `moon` or a number in m/s²; default: the soil's body.
    pub gravity: Option<toml::Value>,
    /// Bin tilt [deg], in (−45, 45): the rails run uphill along +X.
    #[serde(default)]
    pub tilt_deg: f64,
    /// Bin length along the rails [m], centred under the carriage's start, > 0.
    #[serde(default = "default_bin_length")]
    pub bin_length_m: f64,
    /// Bin width across the rails [m], > 0.
    #[serde(default = "default_bin_width")]
    pub bin_width_m: f64,
    /// Soil depth in the bin [m], > 0: the foot must not reach the floor.
    #[serde(default = "default_bin_depth")]
    pub bin_depth_m: f64,
    /// Elastic unloading modulus [Pa/m] (Chrono SCM default 5e7).
    #[serde(default = "default_elastic")]
    pub elastic_modulus_pa_m: f64,
    /// Normal contact damping [Pa·s/m].
    #[serde(default = "default_damping")]
    pub damping_pa_s_m: f64,
    /// Displacement over which Fd, Fa, Ff mobilise [mm].
    #[serde(default = "default_mobilisation")]
    pub mobilisation_length_mm: f64,
    /// Spacing of the soil's nodes [mm], > 0 and at most a quarter of the foot's smaller side.
    #[serde(default = "default_node_spacing")]
    pub node_spacing_mm: f64,
    /// Shear bristle stiffness over Janosi–Hanamoto's initial slope, in [1, 1000].
    #[serde(default = "default_stiffness_ratio")]
    pub shear_stiffness_ratio: f64,
    /// Shear excavation rate κ (slip sinkage), in [0, 100]; 0 turns slip sinkage off.
    #[serde(default = "default_excavation")]
    pub excavation_rate: f64,
}
fn default_bin_length() -> f64 {
    1.0
}
fn default_bin_width() -> f64 {
    0.3
}
fn default_bin_depth() -> f64 {
    0.15
}
fn default_elastic() -> f64 {
    5e7
}
fn default_damping() -> f64 {
    8e4
}
fn default_mobilisation() -> f64 {
    0.5
}
/// 1.5 mm: halving it changes braked_slope's peak soil force by < 0.3 % (2 → 1 mm: 0.24 %,
/// 1 → 0.5 mm: 0.08 %; `node_spacing_converges`).
fn default_node_spacing() -> f64 {
    1.5
}
/// 20: a reversed node unloads over a twentieth of K (soil unloads in shear far more stiffly
/// than it loads; the monotonic curve is Janosi–Hanamoto's whatever the ratio, r_s ≥ 1).
/// Halving and doubling it changes the peak forces by < 2 % (`shear_stiffness_ratio_matters_little`).
fn default_stiffness_ratio() -> f64 {
    20.0
}

fn default_excavation() -> f64 {
    crate::sim::soil_contact::DEFAULT_EXCAVATION
}

/// `[foot]`: the vehicle whose foot and shank to use, or explicit dimensions.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FootSection {
    /// Vehicle id whose foot, shank and stepping angle to use.
    pub vehicle: Option<String>,
    /// `rectangle` or `circle` (instead of `vehicle`).
    pub shape: Option<FootShapeName>,
    /// Rectangle length along travel [mm].
    pub length_mm: Option<f64>,
    /// Rectangle width across travel [mm].
    pub width_mm: Option<f64>,
    /// Disc radius [mm].
    pub radius_mm: Option<f64>,
    /// Shank width [mm].
    pub leg_width_mm: Option<f64>,
    /// Stepping angle for the draught [deg], in [20, 90].
    pub stepping_angle_deg: Option<f64>,
}

/// A foot's shape in a scenario file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FootShapeName {
    /// `length_mm` × `width_mm`.
    Rectangle,
    /// `radius_mm`.
    Circle,
}

/// `[carriage] mode`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ModeName {
    /// Bearing friction only.
    Free,
    /// At `speed_m_s`, or at `slip`.
    Driven,
    /// At `brake_force_n`.
    Braked,
}

/// `[carriage] settle`: the carriage while the foot settles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Settle {
    /// Held by [`SETTLE_BRAKE_FORCE_N`].
    #[default]
    Braked,
    /// Bearing friction only.
    Free,
}

/// The brake that holds the carriage while the foot settles [N]: far above any force the
/// foot's soil can put on the rig (the default suite's largest is under 3 N), so the carriage
/// stays put to the brake's creep of F / gain (see `testbed`).
pub const SETTLE_BRAKE_FORCE_N: f64 = 1e3;

/// `[carriage]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CarriageSection {
    /// `free`, `driven` or `braked`.
    pub mode: ModeName,
    /// Foot clearance above the soil at the start [mm] (sets the carriage height), ≥ 0.
    #[serde(default = "default_clearance")]
    pub clearance_mm: f64,
    /// Driven: carriage speed [m/s]; or give `slip` instead.
    pub speed_m_s: Option<f64>,
    /// Driven: slip ratio in [0, 1]; the speed is (1 − slip) × the foot's stroke speed.
    pub slip: Option<f64>,
    /// Driven: drive force limit [N], > 0.
    #[serde(default = "default_drive_limit")]
    pub drive_force_limit_n: f64,
    /// Braked: brake force [N], ≥ 0.
    pub brake_force_n: Option<f64>,
    /// Time the carriage stays braked while the foot settles before its mode applies [s].
    #[serde(default)]
    pub release_s: f64,
    /// The carriage while the foot settles (before `release_s`): `braked` (default) or `free`.
    /// A leg tilted at the hip's start angle extends diagonally as it settles; a free
    /// carriage lets the rails take that motion instead of shearing the soil with it.
    #[serde(default)]
    pub settle: Settle,
}
fn default_clearance() -> f64 {
    2.0
}
fn default_drive_limit() -> f64 {
    50.0
}

/// `[leg]`: the sprung telescopic leg.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LegSection {
    /// Spring constant [N/m], > 0.
    pub spring_n_m: f64,
    /// Spring damping [N·s/m], ≥ 0.
    #[serde(default)]
    pub damping_n_s_m: f64,
    /// Preload [N], ≥ 0.
    #[serde(default)]
    pub preload_n: f64,
    /// Leg-load set-point of the servo [N], > 0.
    pub load_n: f64,
    /// Servo gain [m/(N·s)], > 0.
    #[serde(default = "default_servo_gain")]
    pub servo_gain_m_n_s: f64,
    /// What the servo holds at `load_n`: `potentiometer` (the spring's axial load, default)
    /// or `vertical_load` (the soil's normal load, from the F/T sensor).
    #[serde(default)]
    pub servo_feedback: ServoFeedback,
}
fn default_servo_gain() -> f64 {
    0.02
}

/// `[hip]`: the sweep.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct HipSection {
    /// Start angle [deg] (negative: foot ahead of the hip).
    pub start_deg: f64,
    /// End angle [deg].
    pub end_deg: f64,
    /// Sweep rate [deg/s], > 0.
    pub rate_deg_s: f64,
    /// Hold at the start while the foot settles [s], ≥ 0.
    #[serde(default)]
    pub hold_s: f64,
    /// Servo stiffness [N·m/rad].
    #[serde(default = "default_hip_k")]
    pub stiffness_n_m_rad: f64,
    /// Servo damping [N·m·s/rad].
    #[serde(default = "default_hip_c")]
    pub damping_n_m_s_rad: f64,
}
fn default_hip_k() -> f64 {
    2000.0
}
fn default_hip_c() -> f64 {
    20.0
}

/// `[gait]`: after each push but the last, lift the foot, swing it forward, place it again.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GaitSection {
    /// Pushes in the run, 1 to 100 000 (the run's duration decides how many happen).
    pub cycles: u32,
    /// How far the leg servo retracts the foot [mm], (0, 100]; it must clear the sinkage.
    #[serde(default = "default_lift")]
    pub lift_mm: f64,
    /// Speed of the lift and of the placing descent [mm/s], > 0.
    #[serde(default = "default_lift_rate")]
    pub lift_rate_mm_s: f64,
    /// Hip rate of the swing forward [deg/s], > 0.
    #[serde(default = "default_swing_rate")]
    pub swing_rate_deg_s: f64,
}
fn default_lift() -> f64 {
    15.0
}
fn default_lift_rate() -> f64 {
    50.0
}
fn default_swing_rate() -> f64 {
    30.0
}

impl GaitSection {
    fn resolve(&self) -> anyhow::Result<GaitCycle> {
        if !(1..=100_000).contains(&self.cycles) {
            let allowed = "an integer in [1, 100000]";
            return Err(bad("gait.cycles", f64::from(self.cycles), allowed).into());
        }
        check_range("gait.lift_mm", self.lift_mm, 0.0, true, 100.0, false)?;
        check_positive("gait.lift_rate_mm_s", self.lift_rate_mm_s)?;
        check_positive("gait.swing_rate_deg_s", self.swing_rate_deg_s)?;
        Ok(GaitCycle {
            cycles: self.cycles,
            lift: self.lift_mm * 1e-3,
            lift_speed: self.lift_rate_mm_s * 1e-3,
            swing_rate: self.swing_rate_deg_s.to_radians(),
        })
    }
}

/// `[sensors]`: rates, noise (1σ) and bias. Zero noise gives the exact readings.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSection {
    /// F/T sensor rate [Hz].
    #[serde(default = "default_ft_rate")]
    pub ft_rate_hz: f64,
    /// F/T force noise [N].
    #[serde(default)]
    pub ft_force_noise_n: f64,
    /// F/T torque noise [N·m].
    #[serde(default)]
    pub ft_torque_noise_n_m: f64,
    /// F/T force bias [N] (x, y, z in the sensor frame).
    #[serde(default)]
    pub ft_force_bias_n: [f64; 3],
    /// Carriage load cell noise [N] (sampled at the F/T rate).
    #[serde(default)]
    pub load_cell_noise_n: f64,
    /// Potentiometer rate [Hz].
    #[serde(default = "default_ft_rate")]
    pub pot_rate_hz: f64,
    /// Potentiometer noise, as length [mm].
    #[serde(default)]
    pub pot_noise_mm: f64,
    /// Motion-capture frame rate [Hz].
    #[serde(default = "default_mocap_rate")]
    pub mocap_rate_hz: f64,
    /// Motion-capture noise per axis [mm].
    #[serde(default)]
    pub mocap_noise_mm: f64,
    /// Rate of the ground-truth link poses on `/tf` [Hz]. The default is the motion capture's
    /// 200 Hz, which is plenty to watch a stroke. 1000 at dt = 1 ms gives every step, at about
    /// twice the file size and recording cost: `/tf` is the largest message, six transforms.
    #[serde(default = "default_mocap_rate")]
    pub tf_rate_hz: f64,
    /// Carriage encoder resolution [mm].
    #[serde(default = "default_encoder")]
    pub encoder_resolution_mm: f64,
}
fn default_ft_rate() -> f64 {
    1000.0
}
fn default_mocap_rate() -> f64 {
    200.0
}
fn default_encoder() -> f64 {
    0.01
}
impl Default for SensorSection {
    fn default() -> Self {
        SensorSection {
            ft_rate_hz: default_ft_rate(),
            ft_force_noise_n: 0.0,
            ft_torque_noise_n_m: 0.0,
            ft_force_bias_n: [0.0; 3],
            load_cell_noise_n: 0.0,
            pot_rate_hz: default_ft_rate(),
            pot_noise_mm: 0.0,
            mocap_rate_hz: default_mocap_rate(),
            mocap_noise_mm: 0.0,
            tf_rate_hz: default_mocap_rate(),
            encoder_resolution_mm: default_encoder(),
        }
    }
}

/// A scenario resolved against the databases and checked, in SI: what the testbed, the run
/// loop and the sensors need.
#[derive(Debug, Clone)]
pub struct ResolvedScenario {
    /// The file's content.
    pub scenario: Scenario,
    /// The soil coupling: soil, foot and shank, gravity, contact constants.
    pub contact: ContactModel,
    /// Bin tilt θ [rad].
    pub tilt: f64,
    /// Gravity [m/s²].
    pub gravity: f64,
    /// The leg spring and its servo.
    pub spring: LegSpring,
    /// The hip sweep.
    pub hip: HipProfile,
    /// The return stroke, if the run repeats the sweep.
    pub gait: Option<GaitCycle>,
    /// The carriage while the foot settles (before `release_s`).
    pub settle: CarriageMode,
    /// The carriage mode after `release_s`.
    pub mode: CarriageMode,
    /// Driven by slip: the requested slip (the speed is set once Vt is known).
    pub slip: Option<f64>,
    /// Foot clearance above the soil at the start [m].
    pub clearance: f64,
    /// The sensors.
    pub sensors: SensorSpec,
    /// Soil id, for the recording's metadata.
    pub soil_id: String,
    /// Vehicle id whose foot is used, if any.
    pub vehicle_id: Option<String>,
    /// The on-line estimator, if any.
    pub estimator: Option<super::estimator::EstimatorSpec>,
}

impl ResolvedScenario {
    /// When the foot's settle ends [s]: the carriage's release or the hip's first move.
    pub fn settle_end(&self) -> f64 {
        self.scenario.carriage.release_s.min(self.hip.hold)
    }

    /// The foot centre's sinkage below which its whole sole is in the soil [m]: the sole leans
    /// with the leg at the hip's start angle θ, its edge ½ l sin θ below its centre.
    pub fn whole_sole_depth(&self) -> f64 {
        0.5 * self.contact.leg.foot.length() * self.hip.start.sin().abs()
    }

    /// When the sweep has the leg within `angle` [rad] of vertical: (t0, t1) [s], `None` if
    /// it never passes vertical.
    pub fn vertical_window(&self, angle: f64) -> Option<(f64, f64)> {
        let h = &self.hip;
        let passes = h.start.min(h.end) <= -angle && h.start.max(h.end) >= angle;
        let (a, b) = (h.time_at(-angle), h.time_at(angle));
        passes.then(|| (a.min(b), a.max(b)))
    }

    /// The testbed's configuration with the rail joint `carriage_height` [m] above the soil.
    pub fn testbed_config(&self, carriage_height: f64) -> TestbedConfig {
        TestbedConfig {
            carriage_height,
            tilt: self.tilt,
            gravity: self.gravity,
            carriage: self.settle,
            spring: self.spring,
            hip: Some(self.hip),
            gait: self.gait,
            contact: Some(self.contact.clone()),
            dt: self.scenario.dt_s,
            solver_iterations: self.scenario.solver_iterations,
            limits_always_on: false,
        }
    }
}

fn bad(field: &str, value: f64, allowed: &str) -> ParamError {
    ParamError::new(field, value, allowed)
}

impl Scenario {
    /// Parses scenario text; errors name the file, line and key.
    pub fn parse(file: &str, text: &str) -> Result<Scenario, DataError> {
        toml::from_str(text).map_err(|e| DataError::from_toml(file, text, &e))
    }

    /// Checks every value and resolves the soil and foot against the databases.
    pub fn resolve(self, soils: &SoilDb, vehicles: &VehicleDb) -> anyhow::Result<ResolvedScenario> {
        crate::names::check_file_stem("name", &self.name)?;
        check_positive("duration_s", self.duration_s)?;

        check_range("dt_s", self.dt_s, 0.0, true, 0.01, false)?;
        if !(1..=32).contains(&self.solver_iterations) {
            let n = self.solver_iterations as f64;
            return Err(bad("solver_iterations", n, "an integer in [1, 32]").into());
        }
        let srec = soils.get(&self.soil.id)?;
        let gravity = self.soil.gravity(srec)?;
        let (leg, alpha_deg, vehicle_id) = self.foot.resolve(vehicles)?;
        let (mode, slip, settle) = self.carriage.resolve()?;
        let contact = ContactModel {
            soil: srec.soil.clone(),
            leg,
            gravity,
            stepping_angle: alpha_deg.to_radians(),
            options: ModelOptions::default(),
            elastic_modulus: self.soil.elastic_modulus_pa_m,
            damping: self.soil.damping_pa_s_m,
            mobilisation_length: self.soil.mobilisation_length_mm * 1e-3,
            node_spacing: self.soil.node_spacing_mm * 1e-3,
            shear_stiffness_ratio: self.soil.shear_stiffness_ratio,
            excavation: self.soil.excavation_rate,
            mutation: None,
        };
        let quarter_mm = 250.0 * leg.foot.bekker_b();
        check_range(
            "soil.node_spacing_mm",
            self.soil.node_spacing_mm,
            0.0,
            true,
            quarter_mm,
            false,
        )?;
        let (spring, hip, sensors) = (
            self.leg.resolve()?,
            self.hip.resolve()?,
            self.sensors.resolve(self.dt_s)?,
        );
        contact.validate()?;
        let gait = self.gait.as_ref().map(GaitSection::resolve).transpose()?;
        if gait.is_some() && self.leg.preload_n >= 0.5 * self.leg.load_n {
            // Touch-down is the leg load reaching half its set-point: a preload at or above it
            // would read as touched down in the air.
            let allowed = format!("< half of leg.load_n = {} with a [gait]", self.leg.load_n);
            return Err(bad("leg.preload_n", self.leg.preload_n, &allowed).into());
        }

        let estimator = self
            .estimator
            .as_ref()
            .map(|e| e.resolve(soils, vehicles, self.soil.damping_pa_s_m))
            .transpose()?;
        Ok(ResolvedScenario {
            estimator,
            contact,
            tilt: self.soil.tilt_deg.to_radians(),
            gravity,
            spring,
            hip,
            gait,
            settle,
            mode,
            slip,
            clearance: self.carriage.clearance_mm * 1e-3,
            sensors,
            soil_id: srec.id.clone(),
            vehicle_id,
            scenario: self,
        })
    }
}

impl EstimatorSection {
    /// Checks the section and resolves its soil and vehicle; `damping` is the soil's normal
    /// damping [Pa·s/m] (the default rate coefficient).
    fn resolve(
        &self,
        soils: &SoilDb,
        vehicles: &VehicleDb,
        damping: f64,
    ) -> anyhow::Result<super::estimator::EstimatorSpec> {
        use super::estimator::NAMES;
        use anyhow::Context;
        let prior = soils.get(&self.prior_soil).context("estimator.prior_soil")?;
        let vehicle = vehicles.get(&self.vehicle).context("estimator.vehicle")?;
        for p in &self.parameters {
            if !NAMES.contains(&p.as_str()) {
                anyhow::bail!("estimator.parameters: `{p}` is not one of {}", NAMES.join(", "));
            }
        }
        let sigmas = [
            ("estimator.prior_k_log_sigma", self.prior_k_log_sigma),
            ("estimator.prior_n_sigma", self.prior_n_sigma),
            ("estimator.prior_tau_log_sigma", self.prior_tau_log_sigma),
        ];
        for (field, v) in sigmas {
            check_positive(field, v)?;
        }
        check_range("estimator.model_error", self.model_error, 0.0, false, 1.0, false)?;
        let rate = self.rate_pa_s_m.unwrap_or(damping);
        check_non_negative("estimator.rate_pa_s_m", rate)?;
        check_range("estimator.slope_deg", self.slope_deg, 0.0, false, 89.9, false)?;
        check_range("estimator.margin", self.margin, 1.0, false, f64::INFINITY, true)?;
        check_range("estimator.max_slip", self.max_slip, 0.0, true, 1.0, false)?;
        let Some(gait) = crate::terramech::Gait::ALL
            .into_iter()
            .find(|g| g.name() == self.gait)
        else {
            anyhow::bail!("estimator.gait: `{}` is not wave or tripod", self.gait);
        };
        let held = |k: usize| !self.parameters.iter().any(|p| p == NAMES[k]);
        let means = [
            ("estimator.prior_k_eq", self.prior_k_eq),
            ("estimator.prior_n", self.prior_n),
            ("estimator.prior_tau_max_pa", self.prior_tau_max_pa),
        ];
        for (field, v) in means {
            v.map(|v| check_positive(field, v)).transpose()?;
        }
        Ok(super::estimator::EstimatorSpec {
            prior_id: prior.id.clone(),
            prior: prior.soil.clone(),
            prior_mean: means.map(|m| m.1),
            prior_sigma: [0, 1, 2].map(|k| if held(k) { 0.0 } else { sigmas[k].1 }),
            rate,
            model_error: self.model_error,
            vehicle_id: vehicle.id.clone(),
            vehicle: vehicle.vehicle.clone(),
            slope: self.slope_deg.to_radians(),
            gait,
            margin: self.margin,
            max_slip: self.max_slip,
        })
    }
}

impl SoilSection {
    /// The gravity [m/s²] (given, or the soil's body's), with the bin's values checked.
    fn gravity(&self, srec: &crate::data::SoilRecord) -> anyhow::Result<f64> {
        let g = match &self.gravity {
            None => crate::data::body_gravity(&srec.body).ok_or_else(|| {
                anyhow::anyhow!("soil.gravity: soil '{}' has no gravity preset; give one", srec.id)
            })?,
            Some(toml::Value::String(s)) => crate::data::parse_gravity(s)?,
            Some(toml::Value::Float(x)) => *x,
            Some(toml::Value::Integer(x)) => *x as f64,
            Some(other) => {
                anyhow::bail!("soil.gravity = {other}: allowed earth, mars, moon or a number in m/s²")
            }
        };
        check_range("soil.gravity", g, 0.0, true, 1000.0, false)?;
        check_range("soil.tilt_deg", self.tilt_deg, -45.0, true, 45.0, true)?;
        check_positive("soil.bin_length_m", self.bin_length_m)?;
        check_positive("soil.bin_width_m", self.bin_width_m)?;
        check_positive("soil.bin_depth_m", self.bin_depth_m)?;
        check_positive("soil.elastic_modulus_pa_m", self.elastic_modulus_pa_m)?;
        check_non_negative("soil.damping_pa_s_m", self.damping_pa_s_m)?;
        check_positive("soil.mobilisation_length_mm", self.mobilisation_length_mm)?;
        check_positive("soil.node_spacing_mm", self.node_spacing_mm)?;
        soil_contact::check_ratio_and_rate(
            ("soil.shear_stiffness_ratio", self.shear_stiffness_ratio),
            ("soil.excavation_rate", self.excavation_rate),
        )?;

        Ok(g)
    }
}

impl FootSection {
    /// The foot and shank, the stepping angle [deg] and the vehicle they come from, if any.
    pub fn resolve(&self, vehicles: &VehicleDb) -> anyhow::Result<(LegGeometry, f64, Option<String>)> {
        let (leg, alpha_deg, vehicle_id) = match (&self.vehicle, self.shape) {
            (Some(v), None) => {
                let vrec = vehicles.get(v)?;
                let a = self
                    .stepping_angle_deg
                    .unwrap_or(vrec.vehicle.stepping_angle.to_degrees());
                (vrec.vehicle.leg, a, Some(vrec.id.clone()))
            }
            (None, Some(shape)) => (
                self.geometry(shape)?,
                self.stepping_angle_deg.unwrap_or(90.0),
                None,
            ),
            _ => anyhow::bail!(
                "foot: give either vehicle = \"ID\" or shape = \"rectangle\" | \"circle\" with its sizes"
            ),
        };
        check_stepping_angle_deg("foot.stepping_angle_deg", alpha_deg)?;
        Ok((leg, alpha_deg, vehicle_id))
    }

    /// The explicit sizes of a `shape` foot, in SI.
    fn geometry(&self, shape: FootShapeName) -> anyhow::Result<LegGeometry> {
        let mm = |v: Option<f64>, name: &str| -> anyhow::Result<f64> {
            let x =
                v.ok_or_else(|| anyhow::anyhow!("foot.{name} is missing for shape '{}'", shape.name()))?;
            check_positive(&format!("foot.{name}"), x)?;
            Ok(x * 1e-3)
        };
        let foot = match shape {
            FootShapeName::Rectangle => FootShape::Rectangle {
                length: mm(self.length_mm, "length_mm")?,
                width: mm(self.width_mm, "width_mm")?,
            },
            FootShapeName::Circle => FootShape::Circle {
                radius: mm(self.radius_mm, "radius_mm")?,
            },
        };
        Ok(LegGeometry {
            foot,
            leg_width: mm(self.leg_width_mm, "leg_width_mm")?,
        })
    }
}

impl FootShapeName {
    /// As written in the file.
    pub fn name(self) -> &'static str {
        match self {
            FootShapeName::Rectangle => "rectangle",
            FootShapeName::Circle => "circle",
        }
    }
}

impl CarriageSection {
    /// The mode after release, the slip a driven carriage follows (if driven by slip), and the
    /// mode while the foot settles.
    fn resolve(&self) -> anyhow::Result<(CarriageMode, Option<f64>, CarriageMode)> {
        check_non_negative("carriage.clearance_mm", self.clearance_mm)?;
        check_non_negative("carriage.release_s", self.release_s)?;
        let (mode, slip) = match self.mode {
            ModeName::Free => (CarriageMode::Free, None),
            ModeName::Braked => {
                let f = self
                    .brake_force_n
                    .ok_or_else(|| anyhow::anyhow!("carriage.brake_force_n is needed for mode 'braked'"))?;
                check_non_negative("carriage.brake_force_n", f)?;
                (CarriageMode::Braked { force: f }, None)
            }
            ModeName::Driven => {
                let max_force = self.drive_force_limit_n;
                check_positive("carriage.drive_force_limit_n", max_force)?;
                let speed = match (self.speed_m_s, self.slip) {
                    (Some(v), None) => {
                        check_range("carriage.speed_m_s", v, -10.0, false, 10.0, false).map(|_| v)?
                    }
                    (None, Some(i)) => {
                        check_range("carriage.slip", i, 0.0, false, 1.0, false).map(|_| 0.0)?
                    }
                    _ => anyhow::bail!("carriage: mode 'driven' needs speed_m_s or slip (one of them)"),
                };
                (CarriageMode::Driven { speed, max_force }, self.slip)
            }
        };
        let settle = match self.settle {
            Settle::Braked => CarriageMode::Braked {
                force: SETTLE_BRAKE_FORCE_N,
            },
            Settle::Free => CarriageMode::Free,
        };
        Ok((mode, slip, settle))
    }
}

impl LegSection {
    fn resolve(&self) -> anyhow::Result<LegSpring> {
        check_positive("leg.spring_n_m", self.spring_n_m)?;
        check_non_negative("leg.damping_n_s_m", self.damping_n_s_m)?;
        check_non_negative("leg.preload_n", self.preload_n)?;
        check_positive("leg.load_n", self.load_n)?;
        check_positive("leg.servo_gain_m_n_s", self.servo_gain_m_n_s)?;
        Ok(LegSpring {
            stiffness: self.spring_n_m,
            damping: self.damping_n_s_m,
            preload: self.preload_n,
            load_setpoint: Some(self.load_n),
            servo_gain: self.servo_gain_m_n_s,
            servo_feedback: self.servo_feedback,
        })
    }
}

impl HipSection {
    fn resolve(&self) -> anyhow::Result<HipProfile> {
        check_range("hip.start_deg", self.start_deg, -45.0, false, 45.0, false)?;
        check_range("hip.end_deg", self.end_deg, -45.0, false, 45.0, false)?;
        check_positive("hip.rate_deg_s", self.rate_deg_s)?;
        check_non_negative("hip.hold_s", self.hold_s)?;
        check_positive("hip.stiffness_n_m_rad", self.stiffness_n_m_rad)?;
        check_non_negative("hip.damping_n_m_s_rad", self.damping_n_m_s_rad)?;
        if self.end_deg <= self.start_deg {
            let allowed = format!(
                "> hip.start_deg = {} (the sweep runs the foot backward)",
                self.start_deg
            );
            return Err(bad("hip.end_deg", self.end_deg, &allowed).into());
        }
        Ok(HipProfile {
            start: self.start_deg.to_radians(),
            rate: self.rate_deg_s.to_radians(),
            end: self.end_deg.to_radians(),
            hold: self.hold_s,
            stiffness: self.stiffness_n_m_rad,
            damping: self.damping_n_m_s_rad,
        })
    }
}

impl SensorSection {
    /// The sensors in SI, checked; no rate may exceed the step rate 1 / `dt` [Hz].
    fn resolve(&self, dt: f64) -> anyhow::Result<SensorSpec> {
        for (name, v) in [
            ("sensors.ft_rate_hz", self.ft_rate_hz),
            ("sensors.pot_rate_hz", self.pot_rate_hz),
            ("sensors.mocap_rate_hz", self.mocap_rate_hz),
            ("sensors.tf_rate_hz", self.tf_rate_hz),
        ] {
            check_range(name, v, 0.0, true, 1.0 / dt, false)?;
        }
        for (name, v) in [
            ("sensors.ft_force_noise_n", self.ft_force_noise_n),
            ("sensors.ft_torque_noise_n_m", self.ft_torque_noise_n_m),
            ("sensors.pot_noise_mm", self.pot_noise_mm),
            ("sensors.mocap_noise_mm", self.mocap_noise_mm),
            ("sensors.load_cell_noise_n", self.load_cell_noise_n),
        ] {
            check_non_negative(name, v)?;
        }
        check_positive("sensors.encoder_resolution_mm", self.encoder_resolution_mm)?;
        for (k, b) in self.ft_force_bias_n.iter().enumerate() {
            check_range(
                &format!("sensors.ft_force_bias_n[{k}]"),
                *b,
                -1e3,
                false,
                1e3,
                false,
            )?;
        }
        Ok(SensorSpec {
            ft_rate_hz: self.ft_rate_hz,
            ft_force_noise: self.ft_force_noise_n,
            ft_torque_noise: self.ft_torque_noise_n_m,
            ft_force_bias: DVec3::from_array(self.ft_force_bias_n),
            load_cell_noise: self.load_cell_noise_n,
            pot_rate_hz: self.pot_rate_hz,

            pot_noise: self.pot_noise_mm * 1e-3,
            mocap_rate_hz: self.mocap_rate_hz,
            mocap_noise: self.mocap_noise_mm * 1e-3,
            tf_rate_hz: self.tf_rate_hz,
            encoder_resolution: self.encoder_resolution_mm * 1e-3,
        })
    }
}
