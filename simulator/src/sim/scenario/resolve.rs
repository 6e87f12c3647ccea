//! A scenario checked and resolved into SI against the databases: what a run is built from.

use super::*;
use crate::data::{DataError, SoilDb, VehicleDb};
use crate::sim::math::DVec3;
use crate::sim::sensors::SensorSpec;
use crate::sim::soil_contact::{self, ContactModel};
use crate::sim::testbed::{CarriageMode, GaitCycle, HipProfile, LegSpring, TestbedConfig};
use crate::terramech::error::{ParamError, check_non_negative, check_positive, check_range};
use crate::terramech::leg::check_stepping_angle_deg;
use crate::terramech::{FootShape, LegGeometry, ModelOptions};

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
    /// The `[estimator]` table, unresolved (see [`Scenario::estimator`]).
    pub estimator: Option<toml::Table>,
}

impl ResolvedScenario {
    /// The weight [N] of a foot of `mass` [kg] along the bin's normal, m g cos(tilt): what an
    /// F/T sensor above the foot does not see of the soil's normal load.
    pub fn foot_weight(&self, mass: f64) -> f64 {
        mass * self.gravity * self.tilt.cos()
    }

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
        let contact = self.soil.contact(srec, leg, alpha_deg.to_radians(), gravity)?;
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

        Ok(ResolvedScenario {
            estimator: self.estimator.clone(),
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

impl SoilSection {
    /// The soil-contact model of this `[soil]` for a foot `leg` pushed at `stepping_angle`
    /// [rad] under `gravity` [m/s²] (the rig's foot and the rover's feet alike).
    pub fn contact(
        &self,
        srec: &crate::data::SoilRecord,
        leg: LegGeometry,
        stepping_angle: f64,
        gravity: f64,
    ) -> anyhow::Result<ContactModel> {
        let contact = ContactModel {
            soil: srec.soil.clone(),
            leg,
            gravity,
            stepping_angle,
            options: ModelOptions::default(),
            elastic_modulus: self.elastic_modulus_pa_m,
            damping: self.damping_pa_s_m,
            mobilisation_length: self.mobilisation_length_mm * 1e-3,
            node_spacing: self.node_spacing_mm * 1e-3,
            shear_stiffness_ratio: self.shear_stiffness_ratio,
            excavation: self.excavation_rate_per_mm * 1e3,
            bulldozing_flow: self.bulldozing_flow,
            repose_angle: self
                .repose_angle_deg
                .map_or(srec.soil.friction_angle, f64::to_radians),
            face_law: self.face_law(srec, gravity)?,
            edits: soil_contact::LawEdits::NONE,
        };
        let quarter_mm = 250.0 * leg.foot.bekker_b();
        check_range(
            "soil.node_spacing_mm",
            self.node_spacing_mm,
            0.0,
            true,
            quarter_mm,
            false,
        )?;
        Ok(contact)
    }

    /// The gravity [m/s²] (given, or the soil's body's), with the bin's values checked.
    pub fn gravity(&self, srec: &crate::data::SoilRecord) -> anyhow::Result<f64> {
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
            (
                "soil.excavation_rate_per_mm",
                self.excavation_rate_per_mm,
                soil_contact::MAX_EXCAVATION_RATE * 1e-3,
            ),
        )?;
        check_range(
            "soil.bulldozing_flow",
            self.bulldozing_flow,
            0.0,
            false,
            1.0,
            false,
        )?;
        if let Some(a) = self.repose_angle_deg {
            check_range("soil.repose_angle_deg", a, 0.0, true, 90.0, true)?;
        }

        Ok(g)
    }

    /// The face's element law: RFT only on a cohesionless soil, the planar law where its
    /// record measures ζ, the 3-D law (ξ_n from its density and tan φ) on any.
    fn face_law(
        &self,
        srec: &crate::data::SoilRecord,
        gravity: f64,
    ) -> anyhow::Result<soil_contact::FaceLaw> {
        if self.face_law == super::FaceLawName::Wedge {
            return Ok(soil_contact::FaceLaw::Wedge);
        }
        let (c, ca) = (srec.soil.cohesion, srec.soil.adhesion);
        let name = if self.face_law == super::FaceLawName::Rft3d {
            "rft3d"
        } else {
            "rft"
        };
        if c > 0.0 || ca > 0.0 {
            anyhow::bail!(
                "soil.face_law = '{name}': soil '{}' has cohesion {c} Pa and adhesion {ca} Pa; allowed: RFT only on a \
                 cohesionless soil (c = c_a = 0; RFT has no cohesion), else 'wedge'",
                srec.id
            );
        }
        if self.face_law == super::FaceLawName::Rft3d {
            return Ok(soil_contact::FaceLaw::rft3d(&srec.soil, gravity));
        }
        let Some(zeta) = srec.rft_zeta else {
            anyhow::bail!(
                "soil.face_law = 'rft': soil '{}' has no rft_zeta_n_m3; allowed: a soil whose record measures RFT's ζ, else 'wedge'",
                srec.id
            );
        };
        Ok(soil_contact::FaceLaw::rft_or_wedge(Some(zeta), gravity))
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
        check_range(
            "sensors.ft_force_noise_fraction",
            self.ft_force_noise_fraction,
            0.0,
            false,
            1.0,
            true,
        )?;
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
            ft_force_noise_fraction: self.ft_force_noise_fraction,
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
