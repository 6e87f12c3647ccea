//! The stable, seeded stand-ins for fuzz targets of every parser (issue 16): each property
//! takes a valid input shipped with the project, damages it (bytes flipped, inserted, deleted,
//! the text cut), and feeds it to the parser and the checks after it. Every outcome must be a
//! value or an error, never a panic (proptest reports a panic as a failure, with the input
//! shrunk). The recording reader's version is in `scenarios.rs` (a recording cut anywhere).

use proptest::prelude::*;

use testbed_sim::data::{SoilDb, VehicleDb};
use testbed_sim::identify::online::EstimatorSpec;
use testbed_sim::sim::scenario::Scenario;
use testbed_sim::sim::testbed::{TestbedConfig, TestbedModel};
use testbed_sim::validation::Suite;

const SCENARIO: &str = include_str!("../scenarios/gait_braked_level.toml");
const SOILS: &str = include_str!("../assets/soils.toml");
const VEHICLES: &str = include_str!("../assets/vehicles.toml");
const SUITE: &str = include_str!("../scenarios/validation/default.toml");
const URDF: &str = include_str!("../urdf/testbed.urdf");
const PLATE: &str = include_str!("../assets/samples/plate_synthetic.csv");
const SHEAR: &str = include_str!("../assets/samples/shear_synthetic.csv");

/// One damage to a text: (kind, position as a fraction of the length, byte).
fn edits() -> impl Strategy<Value = Vec<(u8, f64, u8)>> {
    prop::collection::vec((0u8..4, 0.0f64..1.0, any::<u8>()), 1..8)
}

/// `text` with `edits` applied: flip a byte, insert one, delete one, or cut the rest. The
/// result may not be UTF-8; it is read lossily, as a file on disk would be.
fn damaged(text: &str, edits: &[(u8, f64, u8)]) -> String {
    let mut b = text.as_bytes().to_vec();
    for &(kind, at, byte) in edits {
        let i = ((at * b.len() as f64) as usize).min(b.len().saturating_sub(1));
        match kind {
            0 if !b.is_empty() => b[i] = byte,
            1 => b.insert(i, byte),
            2 if !b.is_empty() => {
                b.remove(i);
            }
            _ => b.truncate(i),
        }
    }
    String::from_utf8_lossy(&b).into_owned()
}

fn config() -> ProptestConfig {
    // Seeded: the same inputs on every run (PROPTEST_CASES still sets how many).
    ProptestConfig {
        cases: 256,
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(16),
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(config())]

    // A scenario file: parsed, then resolved against the databases (every value checked).
    #[test]
    fn a_damaged_scenario_is_a_value_or_an_error(e in edits()) {
        let text = damaged(SCENARIO, &e);
        if let Ok(s) = Scenario::parse("fuzz.toml", &text) {
            // Its [estimator] too, as `run` resolves it.
            if let Ok(r) = s.resolve(&SoilDb::builtin(), &VehicleDb::builtin()) {
                let _ = EstimatorSpec::of(&r, &SoilDb::builtin(), &VehicleDb::builtin());
            }
        }
    }

    // The soil and vehicle databases.
    #[test]
    fn damaged_databases_are_values_or_errors(e in edits()) {
        let _ = SoilDb::parse("soils.toml", &damaged(SOILS, &e));
        let _ = VehicleDb::parse("vehicles.toml", &damaged(VEHICLES, &e));
    }

    // A validation suite: parsed and checked.
    #[test]
    fn a_damaged_suite_is_a_value_or_an_error(e in edits()) {
        if let Ok(s) = Suite::parse("suite.toml", &damaged(SUITE, &e)) {
            let _ = s.validate();
        }
    }

    // The URDF: parsed and built into the testbed's model.
    #[test]
    fn a_damaged_urdf_is_a_model_or_an_error(e in edits()) {
        let _ = TestbedModel::from_urdf_str("fuzz.urdf", &damaged(URDF, &e), TestbedConfig::default());
    }

    // The CSV inputs of identification: read as plate and as shear tables, and fitted.
    #[test]
    fn damaged_identification_csv_is_a_value_or_an_error(e in edits(), which in any::<bool>()) {
        use testbed_sim::identify::{plate, shear, table::Table};
        let text = damaged(if which { PLATE } else { SHEAR }, &e);
        if let Ok(t) = Table::parse("fuzz.csv", text.as_bytes()) {
            let opt = plate::Options::default();
            if let Ok(trials) = plate::read(&t) {
                let _ = plate::identify(&trials, &opt);
            }
            if let Ok(trials) = shear::read(&t) {
                let _ = shear::identify(&trials, 0.01, &opt);
            }
        }
    }
}
