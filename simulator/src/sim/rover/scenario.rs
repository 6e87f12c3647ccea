//! Rover scenario files (`scenarios/rover_*.toml`): one walk of a rover of the vehicle
//! database through the drawbar protocol, in SI or with a unit suffix (`_deg`, `_mm`, `_hz`).
//! Unknown keys are errors naming the key and line; every value is checked, naming the field,
//! before the run starts. The run's length follows from the protocol: `[gait] stand_s`, then
//! for each of `[tether] levels` its settling and measured gait cycles (stopping early once the
//! rover goes backwards or its body reaches the floor, as [`super::drawbar`] does).
//!
//! ```toml
//! name = "rover_safer1_tripod"
//! [rover]
//! vehicle = "safer-1"
//! [gait]
//! gait = "tripod"            # wave, ripple, tripod or crawl (four legs)
//! [tether]
//! levels = [0.0, 0.1, 0.2]   # pulls over the weight m g cos θ, rising
//! [soil]                     # the testbed's [soil] keys but the bin's size (the field is unbounded)
//! id = "viking-vl1"
//! ```
//! or a rigid floor instead of `[soil]`: `[floor] friction = 0.8, gravity = "mars"`.

use anyhow::Context;
use serde::{Deserialize, Serialize};
use testbed_model::data::{DataError, SoilDb, VehicleDb, VehicleRecord};
use testbed_model::terramech::error::{ParamError, check_range};

use super::config::{Floor, RoverConfig};
use super::drawbar::DrawbarProtocol;
use super::gait::RoverGait;
use crate::sim::scenario::SoilSection;

/// A rover scenario as written in the file.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RoverScenario {
    /// Short name; the default recording is `out/<name>.mcap`.
    pub name: String,
    /// What the run shows.
    #[serde(default)]
    pub description: String,
    /// Time step [s], in (0, 0.01].
    #[serde(default = "default_dt")]
    pub dt_s: f64,
    /// Messages recorded per simulated second (the height field at most 10 a second), in
    /// (0, 1 / dt_s]; a message every round(1 / (record_hz dt_s)) steps, so the rate is the
    /// nearest whole divisor of the step rate (300 Hz at dt = 1 ms records at 333 Hz).
    #[serde(default = "default_record_hz")]
    pub record_hz: f64,
    /// The rover.
    pub rover: RoverSection,
    /// The gait.
    pub gait: RoverGaitSection,
    /// The tether and its levels.
    #[serde(default)]
    pub tether: TetherSection,
    /// The soil under every foot (exactly one of `[soil]` and `[floor]`).
    #[serde(default)]
    pub soil: Option<SoilSection>,
    /// A rigid floor instead.
    #[serde(default)]
    pub floor: Option<FloorSection>,
}

fn default_dt() -> f64 {
    1e-3
}
fn default_record_hz() -> f64 {
    100.0
}

/// `[rover]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RoverSection {
    /// Vehicle id; it needs a `[vehicle.rover]` section.
    pub vehicle: String,
    /// The hips' height above the undisturbed surface [mm]; default the tibia's length.
    pub body_height_mm: Option<f64>,
    /// Each foot's distance out from its hip [mm]; default coxa + femur.
    pub reach_mm: Option<f64>,
    /// The joint error at which a servo reaches its torque limit [rad]; default 0.05.
    pub servo_saturation_rad: Option<f64>,
}

/// `[gait]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RoverGaitSection {
    /// `wave`, `ripple`, `tripod` or `crawl` (four legs).
    pub gait: GaitName,
    /// Commanded body speed [mm/s]; default a tenth of the body's length per second.
    pub speed_mm_s: Option<f64>,
    /// Each stance foot's travel [mm]; default a third of the tibia.
    pub stride_mm: Option<f64>,
    /// Swing lift [mm]; default a quarter of the tibia.
    pub lift_mm: Option<f64>,
    /// Standing time before the gait starts [s]; default 1.
    pub stand_s: Option<f64>,
    /// The crawl's body sway across travel [mm]; default a fifth of the feet's distance from
    /// the centre line (0 for no sway; the other gaits ignore it).
    pub sway_mm: Option<f64>,
}

/// `[gait] gait` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum GaitName {
    /// One leg in swing at a time.
    Wave,
    /// Six legs, two in swing.
    Ripple,
    /// Alternate legs together.
    Tripod,
    /// Four legs, the wave's order at duty 5/6.
    Crawl,
}

/// `[tether]`: the drawbar protocol's levels.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TetherSection {
    /// Pulls over the weight m g cos θ, rising, each ≥ 0.
    #[serde(default = "default_levels")]
    pub levels: Vec<f64>,
    /// Gait cycles walked at each level before measuring, 0–100.
    #[serde(default = "default_settle")]
    pub settle_cycles: u32,
    /// Gait cycles measured at each level, 1–100.
    #[serde(default = "default_measure")]
    pub measure_cycles: u32,
}

impl Default for TetherSection {
    fn default() -> Self {
        TetherSection {
            levels: default_levels(),
            settle_cycles: default_settle(),
            measure_cycles: default_measure(),
        }
    }
}

fn default_levels() -> Vec<f64> {
    vec![0.0]
}
fn default_settle() -> u32 {
    1
}
fn default_measure() -> u32 {
    2
}

/// `[floor]`: a flat rigid floor.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FloorSection {
    /// Coulomb friction between foot and floor, in (0, 2).
    pub friction: f64,
    /// `earth`, `mars`, `moon` or a number in m/s².
    pub gravity: toml::Value,
    /// Floor tilt [deg], in (−45, 45): uphill along +X.
    #[serde(default)]
    pub tilt_deg: f64,
}

/// A rover scenario checked and resolved against the databases.
#[derive(Debug, Clone)]
pub struct ResolvedRover {
    /// As written.
    pub scenario: RoverScenario,
    /// The vehicle.
    pub vehicle: VehicleRecord,
    /// The soil's id, on the soil.
    pub soil_id: Option<String>,
    /// The run's settings.
    pub config: RoverConfig,
    /// The protocol.
    pub protocol: DrawbarProtocol,
    /// Steps between recorded messages, ≥ 1.
    pub record_every: u64,
}

fn bad(field: &str, value: f64, allowed: &str) -> ParamError {
    ParamError::new(field, value, allowed)
}

impl RoverScenario {
    /// Parses scenario text; errors name the file, line and key.
    pub fn parse(file: &str, text: &str) -> Result<RoverScenario, DataError> {
        toml::from_str(text).map_err(|e| DataError::from_toml(file, text, &e))
    }

    /// Checks every value and resolves the vehicle and the floor against the databases.
    pub fn resolve(self, soils: &SoilDb, vehicles: &VehicleDb) -> anyhow::Result<ResolvedRover> {
        crate::names::check_file_stem("name", &self.name)?;
        check_range("dt_s", self.dt_s, 0.0, true, 0.01, false)?;
        let max_hz = 1.0 / self.dt_s;
        check_range("record_hz", self.record_hz, 0.0, true, max_hz, false)?;
        let vehicle = vehicles
            .get(&self.rover.vehicle)
            .context("rover.vehicle")?
            .clone();
        let Some(rover) = &vehicle.rover else {
            anyhow::bail!(
                "rover.vehicle = '{}': it has no [vehicle.rover] (body, hips, links, limits); allowed a vehicle with one",
                vehicle.id
            );
        };
        let (floor, gravity, tilt_deg, soil_id) = self.floor(soils, &vehicle)?;
        let gait = match self.gait.gait {
            GaitName::Wave => RoverGait::Wave,
            GaitName::Ripple => RoverGait::Ripple,
            GaitName::Tripod => RoverGait::Tripod,
            GaitName::Crawl => RoverGait::Crawl,
        };
        self.check_mm(rover)?;
        let mut config = RoverConfig::for_rover(rover, gait, floor, gravity);
        config.dt = self.dt_s;
        config.tilt = tilt_deg.to_radians();
        self.apply_options(rover, &mut config);
        config
            .check(rover)
            .map_err(|e| anyhow::anyhow!("{}: {e}", scenario_key(&e.field)))?;
        let protocol = self.tether.resolve()?;
        let record_every = (1.0 / (self.record_hz * self.dt_s)).round().max(1.0) as u64;
        Ok(ResolvedRover {
            vehicle,
            soil_id,
            config,
            protocol,
            record_every,
            scenario: self,
        })
    }

    /// The values given in mm checked in mm, so that an error names the key, its value and what
    /// is allowed in the file's units (the rover's own checks then see SI values in range).
    fn check_mm(&self, rover: &testbed_model::data::Rover) -> Result<(), ParamError> {
        let (r, g) = (&self.rover, &self.gait);
        let [c, f, t] = rover.links.map(|l| l.length * 1e3);
        let some = |v: Option<f64>| v.unwrap_or(f64::NAN);
        if let Some(v) = g.speed_mm_s {
            check_range("gait.speed_mm_s", v, 0.0, true, 1e4, false)?;
        }
        for (key, v) in [("gait.stride_mm", g.stride_mm), ("gait.lift_mm", g.lift_mm)] {
            if v.is_some() {
                check_range(key, some(v), 0.0, true, f64::INFINITY, true)?;
            }
        }
        if let Some(v) = r.body_height_mm {
            check_range("rover.body_height_mm", v, 0.0, true, f + t, true)?;
        }
        if let Some(v) = r.reach_mm {
            check_range("rover.reach_mm", v, c, true, c + f + t, true)?;
        }
        if let Some(v) = g.sway_mm {
            let reach = r.reach_mm.unwrap_or(c + f);
            check_range("gait.sway_mm", v, 0.0, false, reach - c, true)?;
        }
        Ok(())
    }

    /// The optional `[rover]` and `[gait]` values over the defaults, in SI.
    fn apply_options(&self, rover: &testbed_model::data::Rover, config: &mut RoverConfig) {
        let (r, g) = (&self.rover, &self.gait);
        let mm = |v: Option<f64>, into: &mut f64| {
            if let Some(v) = v {
                *into = v * 1e-3;
            }
        };
        mm(r.body_height_mm, &mut config.body_height);
        mm(r.reach_mm, &mut config.reach);
        // The default sway follows the reach the scenario gives.
        config.sway = super::config::default_sway(rover, config.reach);
        mm(g.sway_mm, &mut config.sway);
        mm(g.speed_mm_s, &mut config.speed);
        mm(g.stride_mm, &mut config.stride);
        mm(g.lift_mm, &mut config.lift);
        config.servo_saturation = r.servo_saturation_rad.unwrap_or(config.servo_saturation);
        config.stand = g.stand_s.unwrap_or(config.stand);
    }

    /// The floor: the soil (its contact model for the vehicle's foot) or the rigid floor, with
    /// the gravity, the tilt [deg] and the soil's id.
    fn floor(
        &self,
        soils: &SoilDb,
        vehicle: &VehicleRecord,
    ) -> anyhow::Result<(Floor, f64, f64, Option<String>)> {
        match (&self.soil, &self.floor) {
            (Some(soil), None) => {
                unused_bin_keys(soil)?;
                let srec = soils.get(&soil.id)?;
                let g = soil.gravity(srec)?;
                let leg = vehicle.vehicle.leg;
                let contact = soil.contact(srec, leg, vehicle.vehicle.stepping_angle, g)?;
                contact.validate()?;
                Ok((Floor::Soil(contact), g, soil.tilt_deg, Some(srec.id.clone())))
            }
            (None, Some(f)) => {
                let g = match &f.gravity {
                    toml::Value::String(s) => testbed_model::data::parse_gravity(s)?,
                    toml::Value::Float(x) => *x,
                    toml::Value::Integer(x) => *x as f64,
                    other => anyhow::bail!(
                        "floor.gravity = {other}: allowed earth, mars, moon or a number in m/s²"
                    ),
                };
                check_range("floor.gravity", g, 0.0, true, 1000.0, false)?;
                check_range("floor.tilt_deg", f.tilt_deg, -45.0, true, 45.0, true)?;
                let floor = Floor::Rigid { friction: f.friction };
                Ok((floor, g, f.tilt_deg, None))
            }
            (Some(_), Some(_)) => anyhow::bail!("[soil] and [floor]: allowed one of them"),
            (None, None) => anyhow::bail!("no [soil] and no [floor]: allowed one of them"),
        }
    }
}

/// The scenario key a setting of [`RoverConfig::check`] comes from.
fn scenario_key(field: &str) -> &str {
    match field {
        "speed_m_s" => "gait.speed_mm_s",
        "stride_m" => "gait.stride_mm",
        "sway_m" => "gait.sway_mm",
        "lift_m" => "gait.lift_mm",
        "stand_s" => "gait.stand_s",
        "body_height_m" => "rover.body_height_mm",
        "reach_m" => "rover.reach_mm",
        "servo_saturation_rad" => "rover.servo_saturation_rad",
        "tilt_rad" => "soil.tilt_deg or floor.tilt_deg",
        other => other,
    }
}

/// The bin's size has no meaning for a rover (its height field is unbounded): a value other
/// than the default is refused rather than ignored.
fn unused_bin_keys(soil: &SoilSection) -> anyhow::Result<()> {
    let defaults: SoilSection = toml::from_str("id = \"\"").expect("[soil]'s defaults");
    let keys = [
        ("soil.bin_length_m", soil.bin_length_m, defaults.bin_length_m),
        ("soil.bin_width_m", soil.bin_width_m, defaults.bin_width_m),
        ("soil.bin_depth_m", soil.bin_depth_m, defaults.bin_depth_m),
    ];
    for (key, value, default) in keys {
        if value != default {
            let allowed = "not set: a rover's soil is unbounded";
            return Err(bad(key, value, allowed).into());
        }
    }
    Ok(())
}

impl TetherSection {
    fn resolve(&self) -> anyhow::Result<DrawbarProtocol> {
        let rising = self.levels.windows(2).all(|w| w[1] > w[0]);
        let finite = self
            .levels
            .iter()
            .all(|l| l.is_finite() && *l >= 0.0 && *l < 10.0);
        if self.levels.is_empty() || !rising || !finite {
            anyhow::bail!(
                "tether.levels = {:?}: allowed rising fractions of the weight in [0, 10), one or more",
                self.levels
            );
        }
        let cycles = |field, v: u32, low: u32| {
            if (low..=100).contains(&v) {
                Ok(())
            } else {
                Err(bad(field, v as f64, &format!("an integer in [{low}, 100]")))
            }
        };
        cycles("tether.settle_cycles", self.settle_cycles, 0)?;
        cycles("tether.measure_cycles", self.measure_cycles, 1)?;
        Ok(DrawbarProtocol {
            levels: self.levels.clone(),
            settle_cycles: self.settle_cycles,
            measure_cycles: self.measure_cycles,
        })
    }
}

impl ResolvedRover {
    /// The longest the protocol can walk [s]: standing, then every level's cycles.
    pub fn max_duration(&self, duty: f64) -> f64 {
        let p = &self.protocol;
        let cycles = (p.settle_cycles + p.measure_cycles) as f64 * p.levels.len() as f64;
        self.config.stand + cycles * self.config.period(duty)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FILE: &str = r#"
name = "t"
[rover]
vehicle = "safer-1"
[gait]
gait = "tripod"
[tether]
levels = [0.0, 0.1]
[soil]
id = "viking-vl1"
"#;

    fn resolve(text: &str) -> anyhow::Result<ResolvedRover> {
        let s = RoverScenario::parse("t.toml", text)?;
        s.resolve(&SoilDb::builtin(), &VehicleDb::builtin())
    }

    fn error(text: &str) -> String {
        format!("{:#}", resolve(text).unwrap_err())
    }

    // A minimal file resolves to the defaults of `rover dbp` on the same vehicle and soil.
    #[test]
    fn a_minimal_file_takes_the_vehicles_defaults() {
        let r = resolve(FILE).unwrap();
        let rover = r.vehicle.rover.as_ref().unwrap();
        assert_eq!(r.config.speed, 0.1 * rover.body_size[0]);
        assert_eq!(r.config.gait, RoverGait::Tripod);
        assert_eq!(r.protocol.levels, [0.0, 0.1]);
        assert_eq!((r.protocol.settle_cycles, r.protocol.measure_cycles), (1, 2));
        assert_eq!(r.record_every, 10);
        assert_eq!(r.soil_id.as_deref(), Some("viking-vl1"));
        let Floor::Soil(c) = &r.config.floor else {
            panic!("not on the soil")
        };
        assert!((c.gravity - 3.71).abs() < 0.01, "{}", c.gravity);
    }

    // Bad input names the field, the value and what is allowed.
    #[test]
    fn bad_values_name_their_field() {
        let cases = [
            ("levels = [0.0, 0.1]", "levels = [0.1, 0.0]", "tether.levels"),
            (
                "[tether]",
                "[tether]\nmeasure_cycles = 0",
                "tether.measure_cycles",
            ),
            ("gait = \"tripod\"", "gait = \"trot\"", "unknown variant `trot`"),
            (
                "gait = \"tripod\"",
                "gait = \"tripod\"\nspeed_mm_s = -3",
                "gait.speed_mm_s = -3",
            ),
            (
                "gait = \"tripod\"",
                "gait = \"tripod\"\nstride_mm = 0",
                "gait.stride_mm",
            ),
            (
                "vehicle = \"safer-1\"",
                "vehicle = \"safer-1\"\nwheels = 6",
                "unknown field `wheels`",
            ),
            ("vehicle = \"safer-1\"", "vehicle = \"marsokhod\"", "marsokhod"),
            (
                "id = \"viking-vl1\"",
                "id = \"viking-vl1\"\nbin_length_m = 2.0",
                "soil.bin_length_m",
            ),
            (
                "id = \"viking-vl1\"",
                "id = \"viking-vl1\"\nnode_spacing_mm = 4",
                "soil.node_spacing_mm",
            ),
            ("name = \"t\"", "name = \"t\"\nrecord_hz = 5000", "record_hz"),
            ("name = \"t\"", "name = \"t/../x\"", "name"),
            ("[soil]\nid = \"viking-vl1\"", "", "no [soil] and no [floor]"),
        ];
        for (from, to, named) in cases {
            assert!(FILE.contains(from), "{from}");
            let e = error(&FILE.replacen(from, to, 1));
            assert!(e.contains(named), "{to}: {e}");
        }
        let e = error(&FILE.replace(
            "id = \"viking-vl1\"",
            "id = \"viking-vl1\"\n[floor]\nfriction = 0.8\ngravity = 3.71",
        ));
        assert!(e.contains("one of them"), "{e}");
    }

    // A rigid floor: its friction and gravity, checked.
    #[test]
    fn a_rigid_floor_takes_its_friction_and_gravity() {
        let rigid = FILE.replace(
            "[soil]\nid = \"viking-vl1\"",
            "[floor]\nfriction = 0.8\ngravity = \"mars\"\ntilt_deg = 5",
        );
        let r = resolve(&rigid).unwrap();
        assert_eq!(r.config.floor, Floor::Rigid { friction: 0.8 });
        assert!((r.config.tilt - 5f64.to_radians()).abs() < 1e-15);
        assert_eq!(r.soil_id, None);
        let e = error(&rigid.replace("friction = 0.8", "friction = 3.0"));
        assert!(e.contains("floor.friction"), "{e}");
    }
}
