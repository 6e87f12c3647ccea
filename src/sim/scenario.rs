//! Scenario files (`scenarios/*.toml`): one testbed run, in SI or with a unit suffix
//! (`_deg`, `_mm`, `_hz`). Unknown keys are errors naming the key and line; every value is
//! checked, naming the field, before the run starts. This is the edge where degrees and
//! millimetres become SI.

use serde::Deserialize;

use super::soil_contact::ContactModel;
use super::testbed::{CarriageMode, HipProfile, LegSpring, ServoFeedback, TestbedConfig};
use crate::data::{DataError, SoilDb, VehicleDb};
use crate::terramech::error::{ParamError, check_non_negative, check_positive, check_range};
use crate::terramech::leg::MIN_STEPPING_ANGLE_DEG;
use crate::terramech::{FootShape, LegGeometry, ModelOptions};

/// A scenario as written in the file.
#[derive(Debug, Clone, Deserialize)]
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
    /// Sensors.
    #[serde(default)]
    pub sensors: SensorSection,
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
#[derive(Debug, Clone, Deserialize)]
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

/// `[foot]`: the vehicle whose foot and shank to use, or explicit dimensions.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FootSection {
    /// Vehicle id whose foot, shank and stepping angle to use.
    pub vehicle: Option<String>,
    /// `rectangle` or `circle` (instead of `vehicle`).
    pub shape: Option<String>,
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

/// `[carriage]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CarriageSection {
    /// `free`, `driven` or `braked`.
    pub mode: String,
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
    #[serde(default = "default_settle")]
    pub settle: String,
}
fn default_settle() -> String {
    "braked".into()
}
fn default_clearance() -> f64 {
    2.0
}
fn default_drive_limit() -> f64 {
    50.0
}

/// `[leg]`: the sprung telescopic leg.
#[derive(Debug, Clone, Deserialize)]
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
    #[serde(default = "default_servo_feedback")]
    pub servo_feedback: String,
}
fn default_servo_feedback() -> String {
    "potentiometer".into()
}
fn default_servo_gain() -> f64 {
    0.02
}

/// `[hip]`: the sweep.
#[derive(Debug, Clone, Deserialize)]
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

/// `[sensors]`: rates, noise (1σ) and bias. Zero noise gives the exact readings.
#[derive(Debug, Clone, Deserialize)]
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
            pot_rate_hz: default_ft_rate(),
            pot_noise_mm: 0.0,
            mocap_rate_hz: default_mocap_rate(),
            mocap_noise_mm: 0.0,
            tf_rate_hz: default_mocap_rate(),
            encoder_resolution_mm: default_encoder(),
        }
    }
}

/// A scenario resolved against the databases: the testbed configuration plus what the run
/// loop and the sensors need.
#[derive(Debug, Clone)]
pub struct ResolvedScenario {
    /// The file's content.
    pub scenario: Scenario,
    /// The testbed configuration (the carriage height is set from the URDF by the caller).
    pub config: TestbedConfig,
    /// Foot clearance above the soil at the start [m].
    pub clearance: f64,
    /// The carriage mode after `release_s` (the carriage is braked before it).
    pub mode: CarriageMode,
    /// Driven by slip: the requested slip (the speed is set once Vt is known).
    pub slip: Option<f64>,
    /// Soil id and vehicle id (if any), for the recording's metadata.
    pub soil_id: String,
    /// Vehicle id whose foot is used, if any.
    pub vehicle_id: Option<String>,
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
        check_positive("duration_s", self.duration_s)?;
        check_range("dt_s", self.dt_s, 0.0, true, 0.01, false)?;
        if !(1..=32).contains(&self.solver_iterations) {
            return Err(bad(
                "solver_iterations",
                self.solver_iterations as f64,
                "an integer in [1, 32]",
            )
            .into());
        }
        let srec = soils.get(&self.soil.id)?;
        let g = match &self.soil.gravity {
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
        check_range("soil.tilt_deg", self.soil.tilt_deg, -45.0, true, 45.0, true)?;
        check_positive("soil.bin_length_m", self.soil.bin_length_m)?;
        check_positive("soil.bin_width_m", self.soil.bin_width_m)?;
        check_positive("soil.bin_depth_m", self.soil.bin_depth_m)?;
        check_positive("soil.elastic_modulus_pa_m", self.soil.elastic_modulus_pa_m)?;
        check_non_negative("soil.damping_pa_s_m", self.soil.damping_pa_s_m)?;
        check_positive("soil.mobilisation_length_mm", self.soil.mobilisation_length_mm)?;

        // The foot: a vehicle's, or explicit.
        let f = &self.foot;
        let (leg, alpha_deg, vehicle_id) = match (&f.vehicle, &f.shape) {
            (Some(v), None) => {
                let vrec = vehicles.get(v)?;
                let a = f
                    .stepping_angle_deg
                    .unwrap_or(vrec.vehicle.stepping_angle.to_degrees());
                (vrec.vehicle.leg, a, Some(vrec.id.clone()))
            }
            (None, Some(shape)) => {
                let mm = |v: Option<f64>, name: &str| -> anyhow::Result<f64> {
                    let x = v.ok_or_else(|| anyhow::anyhow!("foot.{name} is missing for shape '{shape}'"))?;
                    check_positive(&format!("foot.{name}"), x)?;
                    Ok(x * 1e-3)
                };
                let foot = match shape.as_str() {
                    "rectangle" => FootShape::Rectangle {
                        length: mm(f.length_mm, "length_mm")?,
                        width: mm(f.width_mm, "width_mm")?,
                    },
                    "circle" => FootShape::Circle {
                        radius: mm(f.radius_mm, "radius_mm")?,
                    },
                    other => anyhow::bail!("foot.shape = '{other}': allowed rectangle, circle"),
                };
                let leg = LegGeometry {
                    foot,
                    leg_width: mm(f.leg_width_mm, "leg_width_mm")?,
                };
                (leg, f.stepping_angle_deg.unwrap_or(90.0), None)
            }
            _ => anyhow::bail!(
                "foot: give either vehicle = \"ID\" or shape = \"rectangle\" | \"circle\" with its sizes"
            ),
        };
        check_range(
            "foot.stepping_angle_deg",
            alpha_deg,
            MIN_STEPPING_ANGLE_DEG,
            false,
            90.0,
            false,
        )?;

        // Carriage.
        let c = &self.carriage;
        check_non_negative("carriage.clearance_mm", c.clearance_mm)?;
        check_non_negative("carriage.release_s", c.release_s)?;
        let (mode, slip) = match c.mode.as_str() {
            "free" => (CarriageMode::Free, None),
            "braked" => {
                let f = c
                    .brake_force_n
                    .ok_or_else(|| anyhow::anyhow!("carriage.brake_force_n is needed for mode 'braked'"))?;
                check_non_negative("carriage.brake_force_n", f)?;
                (CarriageMode::Braked { force: f }, None)
            }
            "driven" => {
                check_positive("carriage.drive_force_limit_n", c.drive_force_limit_n)?;
                match (c.speed_m_s, c.slip) {
                    (Some(v), None) => {
                        check_range("carriage.speed_m_s", v, -10.0, false, 10.0, false)?;
                        (
                            CarriageMode::Driven {
                                speed: v,
                                max_force: c.drive_force_limit_n,
                            },
                            None,
                        )
                    }
                    (None, Some(i)) => {
                        check_range("carriage.slip", i, 0.0, false, 1.0, false)?;
                        (
                            CarriageMode::Driven {
                                speed: 0.0,
                                max_force: c.drive_force_limit_n,
                            },
                            Some(i),
                        )
                    }
                    _ => anyhow::bail!("carriage: mode 'driven' needs speed_m_s or slip (one of them)"),
                }
            }
            other => anyhow::bail!("carriage.mode = '{other}': allowed free, driven, braked"),
        };

        let settle_mode = match c.settle.as_str() {
            "braked" => CarriageMode::Braked { force: 1e3 },
            "free" => CarriageMode::Free,
            other => anyhow::bail!("carriage.settle = '{other}': allowed braked, free"),
        };

        let l = &self.leg;
        check_positive("leg.spring_n_m", l.spring_n_m)?;
        check_non_negative("leg.damping_n_s_m", l.damping_n_s_m)?;
        check_non_negative("leg.preload_n", l.preload_n)?;
        check_positive("leg.load_n", l.load_n)?;
        check_positive("leg.servo_gain_m_n_s", l.servo_gain_m_n_s)?;
        let servo_feedback = match l.servo_feedback.as_str() {
            "potentiometer" => ServoFeedback::Potentiometer,
            "vertical_load" => ServoFeedback::VerticalLoad,
            other => anyhow::bail!("leg.servo_feedback = '{other}': allowed potentiometer, vertical_load"),
        };

        let h = &self.hip;
        check_range("hip.start_deg", h.start_deg, -45.0, false, 45.0, false)?;
        check_range("hip.end_deg", h.end_deg, -45.0, false, 45.0, false)?;
        check_positive("hip.rate_deg_s", h.rate_deg_s)?;
        check_non_negative("hip.hold_s", h.hold_s)?;
        check_positive("hip.stiffness_n_m_rad", h.stiffness_n_m_rad)?;
        check_non_negative("hip.damping_n_m_s_rad", h.damping_n_m_s_rad)?;
        if h.end_deg <= h.start_deg {
            return Err(bad(
                "hip.end_deg",
                h.end_deg,
                &format!(
                    "> hip.start_deg = {} (the sweep runs the foot backward)",
                    h.start_deg
                ),
            )
            .into());
        }

        let s = &self.sensors;
        for (name, v) in [
            ("sensors.ft_rate_hz", s.ft_rate_hz),
            ("sensors.pot_rate_hz", s.pot_rate_hz),
            ("sensors.mocap_rate_hz", s.mocap_rate_hz),
            ("sensors.tf_rate_hz", s.tf_rate_hz),
        ] {
            check_range(name, v, 0.0, true, 1.0 / self.dt_s, false)?;
        }
        for (name, v) in [
            ("sensors.ft_force_noise_n", s.ft_force_noise_n),
            ("sensors.ft_torque_noise_n_m", s.ft_torque_noise_n_m),
            ("sensors.pot_noise_mm", s.pot_noise_mm),
            ("sensors.mocap_noise_mm", s.mocap_noise_mm),
        ] {
            check_non_negative(name, v)?;
        }
        check_positive("sensors.encoder_resolution_mm", s.encoder_resolution_mm)?;
        for (k, b) in s.ft_force_bias_n.iter().enumerate() {
            check_range(
                &format!("sensors.ft_force_bias_n[{k}]"),
                *b,
                -1e3,
                false,
                1e3,
                false,
            )?;
        }

        let contact = ContactModel {
            soil: srec.soil.clone(),
            leg,
            gravity: g,
            stepping_angle: alpha_deg.to_radians(),
            options: ModelOptions::default(),
            elastic_modulus: self.soil.elastic_modulus_pa_m,
            damping: self.soil.damping_pa_s_m,
            mobilisation_length: self.soil.mobilisation_length_mm * 1e-3,
            trench_cell: 1e-3,
        };
        contact.validate()?;
        let config = TestbedConfig {
            carriage_height: 0.0,
            tilt: self.soil.tilt_deg.to_radians(),
            gravity: g,
            carriage: settle_mode,
            spring: LegSpring {
                stiffness: l.spring_n_m,
                damping: l.damping_n_s_m,
                preload: l.preload_n,
                load_setpoint: Some(l.load_n),
                servo_gain: l.servo_gain_m_n_s,
                servo_feedback,
            },
            hip: Some(HipProfile {
                start: h.start_deg.to_radians(),
                rate: h.rate_deg_s.to_radians(),
                end: h.end_deg.to_radians(),
                hold: h.hold_s,
                stiffness: h.stiffness_n_m_rad,
                damping: h.damping_n_m_s_rad,
            }),
            contact: Some(contact),
            dt: self.dt_s,
            solver_iterations: self.solver_iterations,
        };
        Ok(ResolvedScenario {
            clearance: self.carriage.clearance_mm * 1e-3,
            mode,
            slip,
            soil_id: srec.id.clone(),
            vehicle_id,
            config,
            scenario: self,
        })
    }
}
