//! The LPTPT paper's Table 1 (Yeomans & Saaj 2011): SAFER-1 under Mars gravity, α = 90°,
//! 10 mm sinkage, VL1 and VL2 soils, wave and tripod gaits, at 100 % slip (the arm rig's case).
//!
//! One documented SAFER-1 geometry (`assets/vehicles.toml`) and one record per site
//! (`viking-vl1`, `viking-vl2` in `assets/soils.toml`) serve all four columns.
//! Tolerance: ±15 % on Ho, Fd, Ff, soil force per leg and DP; ±0.05 N on Fa, which must be
//! negative. The paper prints two decimals.

use testbed_sim::data::table1::{TABLE1, TABLE1_VEHICLE, table1_conditions};
use testbed_sim::data::{SoilDb, VehicleDb};
use testbed_sim::terramech::{Gait, ModelOptions, Prediction, predict};

fn run(soil: &str, gait: Gait) -> Prediction {
    let soils = SoilDb::builtin();
    let vehicles = VehicleDb::builtin();
    predict(
        &vehicles.get(TABLE1_VEHICLE).unwrap().vehicle,
        &soils.get(soil).unwrap().soil,
        &table1_conditions(gait),
        &ModelOptions::default(),
    )
    .unwrap()
}

const REL: f64 = 0.15;
const FA_ABS: f64 = 0.05;

#[test]
fn table1_within_tolerance() {
    for c in TABLE1 {
        let (soil, gait, fa) = (c.soil, c.gait, c.active_fa);
        let [ho, fd, _, ff, total, dp] = c.values();
        let p = run(soil, gait);
        let f = p.leg.forces;
        for (name, got, want) in [
            ("Ho", f.shear_ho, ho),
            ("Fd", f.draught_fd, fd),
            ("Ff", f.friction_ff, ff),
            ("soil force per leg", f.total(), total),
            ("DP", p.drawbar_pull, dp),
        ] {
            assert!(
                (got / want - 1.0).abs() <= REL,
                "{soil} {gait} {name}: {got:.3} vs paper {want} ({:+.1} %)",
                (got / want - 1.0) * 100.0
            );
        }
        assert!(
            f.active_fa < 0.0,
            "{soil} {gait}: Fa must be negative, got {}",
            f.active_fa
        );
        assert!(
            (f.active_fa - fa).abs() <= FA_ABS,
            "{soil} {gait} Fa: {:.3} vs paper {fa}",
            f.active_fa
        );
        assert_eq!(p.legs_in_stance, if gait == Gait::Wave { 5 } else { 3 });
    }
}

#[test]
fn wave_gait_gives_more_drawbar_pull_than_tripod() {
    for soil in ["viking-vl1", "viking-vl2"] {
        let (w, t) = (run(soil, Gait::Wave), run(soil, Gait::Tripod));
        assert!(
            w.drawbar_pull > t.drawbar_pull,
            "{soil}: wave {} vs tripod {}",
            w.drawbar_pull,
            t.drawbar_pull
        );
        // Gait changes only Ho (through the leg load), as the paper says; Fd, Fa, Ff are equal.
        assert_eq!(w.leg.forces.draught_fd, t.leg.forces.draught_fd);
        assert_eq!(w.leg.forces.friction_ff, t.leg.forces.friction_ff);
        assert!(t.leg.forces.shear_ho > w.leg.forces.shear_ho);
    }
}
