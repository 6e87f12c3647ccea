//! A suite's runs as ordinary scenario files: the static press, the driven stroke, the
//! equilibrium and the free or braked run, each checked as a [`Scenario`] and written with a
//! header naming the suite.

use anyhow::Context;
use serde::Deserialize;

use super::suite::{
    DynamicsRun, EquilibriumRun, Suite, SuiteFoot, TRENCH_LIFT_RATE_MM_S, TRENCH_SWING_RATE_DEG_S, TrenchRun,
};
use crate::sim::scenario::Scenario;

/// Clearance of the lifted leg in free and braked runs [mm].
const LIFTED_CLEARANCE_MM: f64 = 50.0;

impl Suite {
    /// The scenario file of the static press of one soil and foot: the stroke's settle with
    /// the hip held at 0 (sole flat), the carriage braked, ending where the stroke would begin.
    pub fn static_scenario(&self, soil: &str, foot: &SuiteFoot) -> anyhow::Result<String> {
        let mut t: toml::Table = toml::from_str(&self.stroke_scenario(soil, foot, 0.0)?)?;
        let name = format!("{}_{}_{}_static", self.name, soil, foot.name);
        t.insert("name".into(), name.into());
        let what = format!("static press (hip at 0, slip 0): {soil}, foot {}", foot.name);
        t.insert("description".into(), what.into());
        t.insert("duration_s".into(), self.stroke.settle_s.into());
        let hip = t
            .get_mut("hip")
            .and_then(|h| h.as_table_mut())
            .context("the stroke's [hip]")?;
        // The sweep would begin when the press ends: the hip stays at 0 throughout.
        hip.insert("start_deg".into(), 0.0.into());
        hip.insert("end_deg".into(), 1.0.into());

        let carriage = t
            .get_mut("carriage")
            .and_then(|h| h.as_table_mut())
            .context("the stroke's [carriage]")?;
        // Braked, so that nothing shears the soil sideways while it is pressed.
        carriage.insert("mode".into(), "braked".into());
        carriage.insert(
            "brake_force_n".into(),
            crate::sim::scenario::SETTLE_BRAKE_FORCE_N.into(),
        );
        carriage.insert("settle".into(), "braked".into());
        carriage.remove("slip");
        carriage.remove("drive_force_limit_n");

        Ok(toml::to_string(&t)?)
    }

    /// The scenario file of one driven stroke at carriage slip `slip`.
    pub fn stroke_scenario(&self, soil: &str, foot: &SuiteFoot, slip: f64) -> anyhow::Result<String> {
        let s = &self.stroke;
        let mut soil_t = table([("id", soil.into())]);
        soil_t.extend(s.soil_contact.clone().unwrap_or_default());
        let mut foot_t = toml::Table::try_from(&foot.foot)?;
        foot_t.insert("stepping_angle_deg".into(), s.stepping_angle_deg.into());
        let mut carriage = table([
            ("mode", "driven".into()),
            ("slip", slip.into()),
            ("release_s", s.settle_s.into()),
        ]);
        if let Some(m) = s.settle_carriage {
            carriage.insert("settle".into(), toml::Value::try_from(m)?);
        }
        let mut leg = table([
            ("spring_n_m", s.spring_n_m.into()),
            ("damping_n_s_m", s.leg_damping_n_s_m.into()),
            ("load_n", foot.load_n.into()),
        ]);
        if let Some(g) = s.servo_gain_m_n_s {
            leg.insert("servo_gain_m_n_s".into(), g.into());
        }
        if let Some(f) = s.servo_feedback {
            leg.insert("servo_feedback".into(), toml::Value::try_from(f)?);
        }
        let hip = table([
            ("start_deg", s.hip_start_deg.into()),
            ("end_deg", s.hip_end_deg.into()),
            ("rate_deg_s", s.hip_rate_deg_s.into()),
            ("hold_s", s.settle_s.into()),
        ]);
        let scenario = table([
            (
                "name",
                format!("{}_{}_{}_slip{:.2}", self.name, soil, foot.name, slip).into(),
            ),
            (
                "description",
                format!("driven stroke at slip {slip}: {soil}, foot {}", foot.name).into(),
            ),
            ("duration_s", (self.time_at_hip(s.window_end_deg) + 0.01).into()),
            ("seed", seed(self.seed)?),
            ("soil", soil_t.into()),
            ("foot", foot_t.into()),
            ("carriage", carriage.into()),
            ("leg", leg.into()),
            ("hip", hip.into()),
        ]);
        self.scenario_text(scenario)
    }

    /// The scenario file of an equilibrium run: the stroke of `foot`, its carriage free or
    /// braked after the settle and the bin tilted.
    pub fn equilibrium_scenario(&self, run: &EquilibriumRun, foot: &SuiteFoot) -> anyhow::Result<String> {
        let mut t: toml::Table = toml::from_str(&self.stroke_scenario(&run.soil, foot, 0.5)?)?;
        let kind = if run.brake_force_n.is_some() {
            "braked"
        } else {
            "free"
        };
        t.insert("name".into(), format!("{}_{}", self.name, run.name).into());
        let what = format!(
            "stroke with a {kind} carriage, bin tilted {}°: {}, foot {}",
            run.tilt_deg, run.soil, foot.name
        );
        t.insert("description".into(), what.into());
        let section = |t: &mut toml::Table, name: &str| -> anyhow::Result<toml::Table> {
            let s = t.remove(name).and_then(|v| v.as_table().cloned());
            s.with_context(|| format!("the stroke's [{name}]"))
        };
        let mut soil = section(&mut t, "soil")?;
        soil.insert("tilt_deg".into(), run.tilt_deg.into());
        t.insert("soil".into(), soil.into());
        let mut carriage = section(&mut t, "carriage")?;
        carriage.insert("mode".into(), kind.into());
        carriage.remove("slip");
        // Held while the foot settles: a free carriage on a tilted bin would slide downhill
        // and start the stroke from a foot already ploughing.
        carriage.insert("settle".into(), "braked".into());

        if let Some(b) = run.brake_force_n {
            carriage.insert("brake_force_n".into(), b.into());
        }
        t.insert("carriage".into(), carriage.into());
        Ok(format!(
            "# Generated by `testbed-sim validate` from suite '{}'.\n{}",
            self.name,
            toml::to_string(&t)?
        ))
    }

    /// The scenario file of a trench run: the stroke of `foot` at the run's slip as a gait of
    /// two cycles, lasting until the second push's window has closed.
    pub fn trench_scenario(&self, run: &TrenchRun, foot: &SuiteFoot) -> anyhow::Result<String> {
        let mut t: toml::Table = toml::from_str(&self.stroke_scenario(&run.soil, foot, run.slip)?)?;
        t.insert("name".into(), format!("{}_{}", self.name, run.name).into());
        let what = format!(
            "two driven strokes at slip {}, the second into the first's trench: {}, foot {}",
            run.slip, run.soil, foot.name
        );
        t.insert("description".into(), what.into());
        let period = self.trench_period(run.lift_mm);
        let end = period + self.time_at_hip(self.stroke.window_end_deg) + 0.01;
        t.insert("duration_s".into(), end.into());
        let gait = table([
            ("cycles", 2.into()),
            ("lift_mm", run.lift_mm.into()),
            ("lift_rate_mm_s", TRENCH_LIFT_RATE_MM_S.into()),
            ("swing_rate_deg_s", TRENCH_SWING_RATE_DEG_S.into()),
        ]);
        t.insert("gait".into(), gait.into());
        Ok(format!(
            "# Generated by `testbed-sim validate` from suite '{}'.\n{}",
            self.name,
            toml::to_string(&t)?
        ))
    }

    /// The scenario file of a free or braked run: leg lifted, hip held, bin tilted.
    pub fn dynamics_scenario(
        &self,
        run: &DynamicsRun,
        braked: bool,
        soil: &str,
        foot: &SuiteFoot,
    ) -> anyhow::Result<String> {
        let kind = if braked { "braked" } else { "free" };
        let soil_t = table([
            ("id", soil.into()),
            ("gravity", run.gravity.as_str().into()),
            ("tilt_deg", run.tilt_deg.into()),
        ]);
        let mut carriage = table([
            ("mode", kind.into()),
            ("clearance_mm", LIFTED_CLEARANCE_MM.into()),
        ]);
        if let Some(b) = run.brake_force_n {
            carriage.insert("brake_force_n".into(), b.into());
        }
        let leg = table([
            ("spring_n_m", self.stroke.spring_n_m.into()),
            ("load_n", foot.load_n.into()),
        ]);
        // The hip holds its start angle for the whole run: no sweep reaction on the carriage.
        let hip = table([
            ("start_deg", 0.0.into()),
            ("end_deg", 1.0.into()),
            ("rate_deg_s", 1.0.into()),
            ("hold_s", (run.duration_s + 1.0).into()),
        ]);
        let scenario = table([
            ("name", format!("{}_{}", self.name, run.name).into()),
            (
                "description",
                format!("{kind} carriage, leg lifted, bin tilted {}°", run.tilt_deg).into(),
            ),
            ("duration_s", run.duration_s.into()),
            ("seed", seed(self.seed)?),
            ("soil", soil_t.into()),
            ("foot", toml::Table::try_from(&foot.foot)?.into()),
            ("carriage", carriage.into()),
            ("leg", leg.into()),
            ("hip", hip.into()),
        ]);
        self.scenario_text(scenario)
    }

    /// A scenario from its keys, with the suite's sensors, checked as a [`Scenario`] (the
    /// sections' defaults filled in) and written with a header naming the suite.
    fn scenario_text(&self, mut keys: toml::Table) -> anyhow::Result<String> {
        let mut sensors = self.sensors.clone().unwrap_or_default();
        // Each F/T reading is turned into the bin frame with the sensor's /tf pose of its own
        // step, so /tf runs at the F/T rate (`validate` refuses a tf_rate_hz of the suite's).
        let ft_rate = sensors.get("ft_rate_hz").cloned().unwrap_or(1000.0.into());
        sensors.insert("tf_rate_hz".into(), ft_rate);
        keys.insert("sensors".into(), sensors.into());
        let scenario = Scenario::deserialize(toml::Value::Table(keys))?;
        let text = toml::to_string(&scenario)?;
        Ok(format!(
            "# Generated by `testbed-sim validate` from suite '{}'.\n{text}",
            self.name
        ))
    }
}

/// A TOML table of `pairs`.
fn table<const N: usize>(pairs: [(&str, toml::Value); N]) -> toml::Table {
    pairs.into_iter().map(|(k, v)| (k.to_string(), v)).collect()
}

/// A seed as a TOML integer (which is an i64).
fn seed(seed: u64) -> anyhow::Result<toml::Value> {
    let s =
        i64::try_from(seed).map_err(|_| anyhow::anyhow!("seed = {seed}: allowed at most {}", i64::MAX))?;
    Ok(s.into())
}
