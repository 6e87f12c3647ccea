//! Table 1 of the LPTPT paper (Yeomans & Saaj, ESA ASTRA 2011): the forces on one SAFER-1 leg
//! under Mars gravity, α = 90°, 10 mm sinkage and 100 % slip (the arm rig's case), on Viking
//! Lander 1 and 2 soils, wave and tripod gaits, as printed (two decimals, N). The regression
//! test and `testbed-sim figures` both read them from here.

use crate::terramech::{Conditions, Gait, gravity};

/// One column of Table 1: the soil, the gait and the printed forces [N].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Table1Column {
    /// Soil id in the built-in database.
    pub soil: &'static str,
    /// The gait.
    pub gait: Gait,
    /// Ho, soil shear thrust.
    pub shear_ho: f64,
    /// Fd, draught.
    pub draught_fd: f64,
    /// Fa, active force (negative: the tension zone).
    pub active_fa: f64,
    /// Ff, side friction.
    pub friction_ff: f64,
    /// Soil force on one leg, Ho + Fd + Fa + Ff as the paper adds them.
    pub soil_force: f64,
    /// The vehicle's drawbar pull.
    pub drawbar_pull: f64,
}

impl Table1Column {
    /// The printed values in the table's row order: Ho, Fd, Fa, Ff, soil force, DP.
    pub fn values(&self) -> [f64; 6] {
        [
            self.shear_ho,
            self.draught_fd,
            self.active_fa,
            self.friction_ff,
            self.soil_force,
            self.drawbar_pull,
        ]
    }
}

/// The table's row names, in [`Table1Column::values`] order.
pub const TABLE1_ROWS: [&str; 6] = ["Ho", "Fd", "Fa", "Ff", "Soil force on leg", "Vehicle DP"];

/// The vehicle of Table 1 (its foot and shank are back-calculated: see `assets/vehicles.toml`).
pub const TABLE1_VEHICLE: &str = "safer-1";

const fn column(soil: &'static str, gait: Gait, v: [f64; 6]) -> Table1Column {
    Table1Column {
        soil,
        gait,
        shear_ho: v[0],
        draught_fd: v[1],
        active_fa: v[2],
        friction_ff: v[3],
        soil_force: v[4],
        drawbar_pull: v[5],
    }
}

/// Table 1, VL1 wave, VL1 tripod, VL2 wave, VL2 tripod.
pub const TABLE1: [Table1Column; 4] = [
    column("viking-vl1", Gait::Wave, [0.31, 0.81, -0.03, 0.32, 1.41, 7.05]),
    column("viking-vl1", Gait::Tripod, [0.41, 0.81, -0.03, 0.32, 1.51, 4.53]),
    column("viking-vl2", Gait::Wave, [0.44, 0.76, -0.01, 0.22, 1.41, 7.05]),
    column("viking-vl2", Gait::Tripod, [0.67, 0.76, -0.01, 0.22, 1.64, 4.92]),
];

/// The operating point of Table 1 for `gait`: Mars, α = 90°, 10 mm sinkage, slip 1, level.
pub fn table1_conditions(gait: Gait) -> Conditions {
    Conditions {
        gravity: gravity::MARS,
        gait,
        slip: 1.0,
        sinkage: Some(0.010),
        stepping_angle: std::f64::consts::FRAC_PI_2,
        slope: 0.0,
        surcharge: 0.0,
    }
}
