//! The `predict` report: one serialisable structure, rendered as JSON, CSV or a table (the
//! command line) or handed to Python as a dict (the package in python/).
//!
//! The JSON is self-describing: it carries every input a reader needs to recompute the
//! numbers (SI, field names carry the unit), including the scaled K actually used and the
//! draught's failure angle and N-factors.

use std::collections::BTreeMap;
use std::fmt::Write;

use serde::Serialize;

use super::csv_table;

use crate::data::{SoilRecord, VehicleRecord};
use crate::terramech::{Conditions, FootShape, ModelOptions, Prediction};

/// The full `predict` result.
#[derive(Debug, Serialize)]
pub struct PredictReport {
    tool: String,
    vehicle: String,
    soil: String,
    gravity_m_s2: f64,
    gravity_source: String,
    gait: String,
    legs: u32,
    legs_in_stance: u32,
    vehicle_mass_kg: f64,
    leg_load_n: f64,
    slip: f64,
    sinkage_m: f64,
    sinkage_source: String,
    stepping_angle_deg: f64,
    slope_deg: f64,
    surcharge_pa: f64,
    foot: FootReport,
    leg_width_m: f64,
    soil_params: SoilParamsReport,
    forces_n: ForcesReport,
    drawbar_pull_n: f64,
    required_thrust_n: f64,
    thrust_margin_n: f64,
    static_sinkage_m: f64,
    slip_sinkage_m: f64,
    draught: DraughtReport,
    active: ActiveReport,
    friction: FrictionReport,
    analogues: BTreeMap<String, String>,
}

#[derive(Debug, Serialize)]
struct FootReport {
    shape: String,
    length_m: f64,
    width_m: f64,
    area_m2: f64,
    bekker_b_m: f64,
}

#[derive(Debug, Serialize)]
struct SoilParamsReport {
    cohesion_pa: f64,
    friction_angle_deg: f64,
    bulk_density_kg_m3: f64,
    unit_weight_n_m3: f64,
    kc: f64,
    kphi: f64,
    n: f64,
    shear_modulus_m: f64,
    shear_modulus_ref_m: f64,
    k_ref_plate_area_m2: f64,
    soil_tool_friction_deg: f64,
    adhesion_pa: f64,
    confidence: String,
    source: String,
}

#[derive(Debug, Serialize)]
struct ForcesReport {
    shear_ho: f64,
    draught_fd: f64,
    active_fa: f64,
    friction_ff: f64,
    soil_force_per_leg: f64,
}

#[derive(Debug, Serialize)]
struct DraughtReport {
    model: String,
    width_m: f64,
    depth_m: f64,
    failure_angle_deg: f64,
    n_gamma: f64,
    n_c: f64,
    n_q: f64,
    n_ca: f64,
    resultant_n: f64,
    rupture_distance_m: f64,
    warning: Option<String>,
}

#[derive(Debug, Serialize)]
struct ActiveReport {
    model: String,
    width_m: f64,
    ka: f64,
    tension_allowed: bool,
}

#[derive(Debug, Serialize)]
struct FrictionReport {
    model: String,
    side_length_m: f64,
    k0: f64,
}

impl FootReport {
    fn of(foot: &FootShape) -> FootReport {
        FootReport {
            shape: foot.name().to_string(),
            length_m: foot.length(),
            width_m: foot.width(),
            area_m2: foot.area(),
            bekker_b_m: foot.bekker_b(),
        }
    }
}

impl SoilParamsReport {
    /// The record's parameters at gravity `g` [m/s²], with K scaled to the foot [m].
    fn new(s: &SoilRecord, g: f64, shear_modulus: f64) -> SoilParamsReport {
        let soil = &s.soil;
        SoilParamsReport {
            cohesion_pa: soil.cohesion,
            friction_angle_deg: soil.friction_angle.to_degrees(),
            bulk_density_kg_m3: soil.bulk_density,
            unit_weight_n_m3: soil.unit_weight(g),
            kc: soil.k_c,
            kphi: soil.k_phi,
            n: soil.n,
            shear_modulus_m: shear_modulus,
            shear_modulus_ref_m: soil.shear_modulus_ref,
            k_ref_plate_area_m2: soil.shear_ref_area,
            soil_tool_friction_deg: soil.soil_tool_friction.to_degrees(),
            adhesion_pa: soil.adhesion,
            confidence: s.confidence.clone(),
            source: s.source.clone(),
        }
    }
}

impl DraughtReport {
    fn new(options: &ModelOptions, foot: &FootShape, p: &Prediction) -> DraughtReport {
        let d = &p.leg.draught;
        DraughtReport {
            model: options.draught.name().to_string(),
            width_m: foot.width(),
            depth_m: p.sinkage,
            failure_angle_deg: d.failure_angle().to_degrees(),
            n_gamma: d.factors.n_gamma,
            n_c: d.factors.n_c,
            n_q: d.factors.n_q,
            n_ca: d.factors.n_ca,
            resultant_n: d.resultant,
            rupture_distance_m: d.rupture_distance,
            warning: d
                .is_degenerate(p.sinkage)
                .then(|| degenerate_wedge_warning(d.rupture_distance, p.sinkage)),
        }
    }
}

impl PredictReport {
    /// Assembles the report from the inputs and the prediction.
    pub fn new(
        v: &VehicleRecord,
        s: &SoilRecord,
        cond: &Conditions,
        options: &ModelOptions,
        p: &Prediction,
        gravity_source: &str,
    ) -> PredictReport {
        let foot = &v.vehicle.leg.foot;
        let mut analogues = BTreeMap::new();
        for (k, why) in &s.analogue {
            analogues.insert(format!("soil.{k}"), why.clone());
        }
        for (k, why) in &v.analogue {
            analogues.insert(format!("vehicle.{k}"), why.clone());
        }
        PredictReport {
            tool: format!("testbed-sim {}", env!("CARGO_PKG_VERSION")),
            vehicle: v.id.clone(),
            soil: s.id.clone(),
            gravity_m_s2: cond.gravity,
            gravity_source: gravity_source.to_string(),
            gait: cond.gait.name().to_string(),
            legs: v.vehicle.legs,
            legs_in_stance: p.legs_in_stance,
            vehicle_mass_kg: v.vehicle.mass,
            leg_load_n: p.leg_load,
            slip: cond.slip,
            sinkage_m: p.sinkage,
            sinkage_source: if p.sinkage_given {
                "given".into()
            } else {
                "predicted slip sinkage".into()
            },
            stepping_angle_deg: cond.stepping_angle.to_degrees(),
            slope_deg: cond.slope.to_degrees(),
            surcharge_pa: cond.surcharge,
            foot: FootReport::of(foot),
            leg_width_m: v.vehicle.leg.leg_width,
            soil_params: SoilParamsReport::new(s, cond.gravity, p.leg.shear_modulus),
            forces_n: ForcesReport {
                shear_ho: p.leg.forces.shear_ho,
                draught_fd: p.leg.forces.draught_fd,
                active_fa: p.leg.forces.active_fa,
                friction_ff: p.leg.forces.friction_ff,
                soil_force_per_leg: p.leg.forces.total(),
            },
            drawbar_pull_n: p.drawbar_pull,
            required_thrust_n: p.required_thrust,
            thrust_margin_n: p.drawbar_pull - p.required_thrust,
            static_sinkage_m: p.static_sinkage,
            slip_sinkage_m: p.slip_sinkage,
            draught: DraughtReport::new(options, foot, p),
            active: ActiveReport {
                model: "rankine".into(),
                width_m: v.vehicle.leg.leg_width,
                ka: p.leg.active.ka,
                tension_allowed: p.leg.active.tension_allowed,
            },
            friction: FrictionReport {
                model: "adhesion + Jaky at-rest friction on two flanks".into(),
                side_length_m: p.leg.friction.side_length,
                k0: p.leg.friction.k0,
            },
            analogues,
        }
    }

    /// One header line and one data line; nested fields are joined with dots. The
    /// `analogues` map is left out (it is prose; see the JSON).
    pub fn to_csv(&self) -> String {
        let mut value = serde_json::to_value(self).expect("report serialises");
        value.as_object_mut().expect("object").remove("analogues");
        csv_table(&[value])
    }

    /// Aligned text for a terminal.
    pub fn to_table(&self) -> String {
        let mut t = self.table_conditions();
        t.push_str(&self.table_sinkage());
        t.push_str(&self.table_forces());
        if !self.analogues.is_empty() {
            let keys: Vec<&str> = self.analogues.keys().map(|k| k.as_str()).collect();
            let _ = writeln!(t);
            let _ = writeln!(
                t,
                "  values taken from analogues or assumptions (see --format json): {}",
                keys.join(", ")
            );
        }
        t
    }

    /// The table's head: vehicle, soil, gravity, gait, slip, angles, foot.
    fn table_conditions(&self) -> String {
        let mut t = String::new();
        let _ = writeln!(t, "LPTPT prediction: {} on {}", self.vehicle, self.soil);
        let _ = writeln!(
            t,
            "  gravity {:.3} m/s² ({}), gait {} ({} of {} legs in stance), slip {:.3}",
            self.gravity_m_s2, self.gravity_source, self.gait, self.legs_in_stance, self.legs, self.slip
        );
        let _ = writeln!(
            t,
            "  stepping angle {:.1}°, slope {:.1}°",
            self.stepping_angle_deg, self.slope_deg
        );
        let foot = match self.foot.shape.as_str() {
            "circle" => format!("disc r = {:.1} mm", self.foot.length_m * 500.0),
            _ => format!(
                "{:.1} × {:.1} mm (along × across travel)",
                self.foot.length_m * 1e3,
                self.foot.width_m * 1e3
            ),
        };
        let _ = writeln!(
            t,
            "  foot {foot}, area {:.3e} m², shank {:.1} mm",
            self.foot.area_m2,
            self.leg_width_m * 1e3
        );
        let _ = writeln!(t);
        t
    }

    /// Load, sinkages, K and the draught's wedge.
    fn table_sinkage(&self) -> String {
        let (mut t, sp, d) = (String::new(), &self.soil_params, &self.draught);
        let _ = writeln!(t, "  leg load              {:>9.4} N", self.leg_load_n);
        let _ = writeln!(
            t,
            "  sinkage               {:>9.3} mm ({})",
            self.sinkage_m * 1e3,
            self.sinkage_source
        );
        let _ = writeln!(
            t,
            "  static sinkage z0     {:>9.3} mm (Bekker, eq. 8)",
            self.static_sinkage_m * 1e3
        );
        let _ = writeln!(
            t,
            "  slip sinkage          {:>9.3} mm (Lyasko, eqs. 9-10)",
            self.slip_sinkage_m * 1e3
        );
        let _ = writeln!(
            t,
            "  shear modulus K       {:>9.3} mm (scaled from {:.1} mm on {:.4} m², eq. 4)",
            sp.shear_modulus_m * 1e3,
            sp.shear_modulus_ref_m * 1e3,
            sp.k_ref_plate_area_m2
        );
        let _ = writeln!(
            t,
            "  draught               {}, β* = {:.2}°, Nγ {:.3}  Nc {:.3}  Nq {:.3}  Nca {:.3}",
            d.model, d.failure_angle_deg, d.n_gamma, d.n_c, d.n_q, d.n_ca
        );
        if let Some(w) = &d.warning {
            let _ = writeln!(t, "  WARNING: {w}");
        }
        let _ = writeln!(t);
        t
    }

    /// The four forces, their sum, the drawbar pull and the slope's demand.
    fn table_forces(&self) -> String {
        let (mut t, f) = (String::new(), &self.forces_n);
        let _ = writeln!(t, "  force per leg (horizontal)        N");
        let _ = writeln!(t, "  Ho  soil shear thrust     {:>9.4}", f.shear_ho);
        let _ = writeln!(t, "  Fd  draught               {:>9.4}", f.draught_fd);
        let tension = if self.active.tension_allowed {
            "tension allowed"
        } else {
            "no tension"
        };
        let _ = writeln!(
            t,
            "  Fa  active                {:>9.4}   ({tension})",
            f.active_fa
        );
        let _ = writeln!(t, "  Ff  side friction         {:>9.4}", f.friction_ff);
        let _ = writeln!(t, "  soil force per leg        {:>9.4}", f.soil_force_per_leg);
        let _ = writeln!(t);
        let _ = writeln!(
            t,
            "  drawbar pull ({} legs)     {:>9.3} N",
            self.legs_in_stance, self.drawbar_pull_n
        );
        if self.slope_deg > 0.0 {
            let _ = writeln!(
                t,
                "  slope demand m g sin θ    {:>9.3} N   margin {:+.3} N",
                self.required_thrust_n, self.thrust_margin_n
            );
        }
        t
    }
}

/// The text of the degenerate-wedge warning.
pub fn degenerate_wedge_warning(rupture: f64, depth: f64) -> String {
    format!(
        "the planar failure wedge reaches {:.0} × the sinkage ahead of the leg ({:.3} m): McKyes planar \
         factors overpredict strongly here (large δ + φ); treat Fd as an upper bound",
        rupture / depth,
        rupture
    )
}
