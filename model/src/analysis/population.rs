//! Soil populations: the bounds of a quantity over every member of a class (paper Fig. 7) and
//! Monte-Carlo percentiles with each parameter drawn within its published range.
//!
//! Sampling rule: a sample picks a member of the class uniformly, then draws every parameter
//! that has a published `range` uniformly within it; parameters without one keep the member's
//! value. The soil–leg interface keeps its ratio to the soil (δ/φ and c_a/c stay the member's),
//! so that a sample never has an interface stronger than the soil. Each sample has its own
//! random stream (seed, sample index), so results do not depend on thread scheduling.

use std::collections::BTreeMap;

use rayon::prelude::*;

use crate::data::NUMERIC_FIELDS;
use crate::rng::SplitMix64;
use crate::terramech::Soil;

/// A member of a soil population: its parameters and published ranges (file units).
#[derive(Debug, Clone, PartialEq)]
pub struct Member<'a> {
    /// Soil id.
    pub id: &'a str,
    /// Parameters.
    pub soil: &'a Soil,
    /// Published ranges [lo, hi] by field name, in the data file's units (degrees for angles).
    pub range: &'a BTreeMap<String, [f64; 2]>,
}

impl<'a> From<&'a crate::data::SoilRecord> for Member<'a> {
    fn from(r: &'a crate::data::SoilRecord) -> Self {
        Member {
            id: &r.id,
            soil: &r.soil,
            range: &r.range,
        }
    }
}

/// The smallest and largest value and the members that give them.
#[derive(Debug, Clone, PartialEq)]
pub struct Bounds {
    /// Lower bound.
    pub lower: f64,
    /// Member giving the lower bound.
    pub lower_id: String,
    /// Upper bound.
    pub upper: f64,
    /// Member giving the upper bound.
    pub upper_id: String,
}

/// Bounds of `values` (one per member, same order as `ids`); `None` if empty or any is NaN.
pub fn bounds(ids: &[&str], values: &[f64]) -> Option<Bounds> {
    if values.is_empty() || values.iter().any(|v| v.is_nan()) {
        return None;
    }
    let (mut lo, mut hi) = (0, 0);
    for (k, v) in values.iter().enumerate() {
        if *v < values[lo] {
            lo = k;
        }
        if *v > values[hi] {
            hi = k;
        }
    }
    Some(Bounds {
        lower: values[lo],
        lower_id: ids[lo].to_string(),
        upper: values[hi],
        upper_id: ids[hi].to_string(),
    })
}

/// One random soil of the population (see the module docs for the rule).
pub fn sample_soil(members: &[Member], rng: &mut SplitMix64) -> Soil {
    let m = &members[rng.index(members.len())];
    let mut s = m.soil.clone();
    let delta_ratio = if s.friction_angle > 0.0 {
        s.soil_tool_friction / s.friction_angle
    } else {
        0.0
    };
    let adhesion_ratio = if s.cohesion > 0.0 {
        s.adhesion / s.cohesion
    } else {
        0.0
    };
    for (field, &[lo, hi]) in m.range {
        set_field(&mut s, field, rng.uniform(lo, hi));
    }
    s.soil_tool_friction = delta_ratio * s.friction_angle;
    s.adhesion = adhesion_ratio * s.cohesion;
    s
}

/// The fields a sample may set (file units: degrees for φ): the database's numeric fields
/// but δ and c_a, which follow φ and c by ratio.
pub const SAMPLED_FIELDS: &[&str] = NUMERIC_FIELDS.split_at(8).0;

/// Sets one of [`SAMPLED_FIELDS`] (file units); δ and c_a are not set here (they follow φ and
/// c by ratio, module docs), nor is any other name.
fn set_field(s: &mut Soil, field: &str, v: f64) {
    match field {
        "cohesion_pa" => s.cohesion = v,
        "friction_angle_deg" => s.friction_angle = v.to_radians(),
        "bulk_density_kg_m3" => s.bulk_density = v,
        "kc" => s.k_c = v,
        "kphi" => s.k_phi = v,
        "n" => s.n = v,
        "shear_modulus_k_m" => s.shear_modulus_ref = v,
        "k_ref_plate_area_m2" => s.shear_ref_area = v,
        _ => {}
    }
}

/// `base` with `values` (field, file units) put in, the soil–leg interface keeping its ratios
/// to φ and c (a joint sample from `identify --samples`). A base without cohesion has no
/// ratio c_a/c to keep: the database's default applies (the identified record states it).
pub fn soil_with(base: &Soil, values: &[(&str, f64)]) -> Soil {
    use crate::data::{DEFAULT_ADHESION_OVER_COHESION, DEFAULT_DELTA_OVER_PHI};
    let mut s = base.clone();
    for &(f, v) in values {
        set_field(&mut s, f, v);
    }
    let ratio = |a: f64, b: f64, default: f64| if b > 0.0 { a / b } else { default };
    s.soil_tool_friction = ratio(
        base.soil_tool_friction,
        base.friction_angle,
        DEFAULT_DELTA_OVER_PHI,
    ) * s.friction_angle;
    s.adhesion = ratio(base.adhesion, base.cohesion, DEFAULT_ADHESION_OVER_COHESION) * s.cohesion;
    s
}

/// `samples` random soils from `seed`: sample k always comes from stream k.
pub fn sample_soils(members: &[Member], samples: usize, seed: u64) -> Vec<Soil> {
    (0..samples)
        .into_par_iter()
        .map(|k| sample_soil(members, &mut SplitMix64::new(seed, k as u64)))
        .collect()
}

/// The p-th percentile (0–100) of `values` by linear interpolation between order statistics
/// (the "linear" rule, numpy's default). `None` if empty or p is outside [0, 100].
pub fn percentile(values: &[f64], p: f64) -> Option<f64> {
    if values.is_empty() || !(0.0..=100.0).contains(&p) {
        return None;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let rank = p / 100.0 * (v.len() - 1) as f64;
    let (i, frac) = (rank.floor() as usize, rank.fract());
    Some(if i + 1 < v.len() {
        v[i] + frac * (v[i + 1] - v[i])
    } else {
        v[i]
    })
}
