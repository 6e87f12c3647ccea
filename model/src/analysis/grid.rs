//! Design grids: the drawbar pull of many (soil, vehicle) designs over slip × sinkage, fast.
//!
//! Each (soil, vehicle) is validated once and prepared once as a [`LegModel`]; over its grid,
//! Fd, Fa and Ff are evaluated once per sinkage and Ho's slip dependence once per slip, so a
//! point costs one Ho and the sum. Every value equals
//! [`predict`](crate::terramech::predict)'s drawbar pull at the same inputs (tests check this
//! to 1e-12), so a grid is a faster way to the same numbers, not another model.

use rayon::prelude::*;

use crate::terramech::error::{check_non_negative, check_range};
use crate::terramech::vehicle::stance_load;
use crate::terramech::{
    Conditions, LegModel, LegState, ModelOptions, ParamError, Soil, Vehicle, bekker, lyasko,
};

/// The slip × sinkage grid of one design: `values[i * sinkages.len() + k]` is the drawbar
/// pull [N] at `slips[i]` and `sinkages[k]`.
///
/// `cond` gives gravity, gait, stepping angle, slope and surcharge; its slip and sinkage are
/// replaced by the grid's. With `sinkages` empty, each slip uses the predicted Lyasko slip
/// sinkage instead (one value per slip).
pub fn drawbar_pull_grid(
    vehicle: &Vehicle,
    soil: &Soil,
    cond: &Conditions,
    slips: &[f64],
    sinkages: &[f64],
    options: &ModelOptions,
) -> Result<Vec<f64>, ParamError> {
    vehicle.validate()?;
    soil.validate()?;
    check_range("slope_deg", cond.slope.to_degrees(), 0.0, false, 90.0, true)?;
    for &i in slips {
        check_range("slip", i, 0.0, false, 1.0, false)?;
    }
    for &z in sinkages {
        check_non_negative("sinkage_m", z)?;
    }
    let (stance, load) = stance_load(vehicle, cond)?;
    // The state's own checks (gravity, load, stepping angle, surcharge), once.
    LegState {
        gravity: cond.gravity,
        load,
        slip: 0.0,
        sinkage: 0.0,
        stepping_angle: cond.stepping_angle,
        surcharge: cond.surcharge,
    }
    .validate()?;
    let model = LegModel::new(soil, &vehicle.leg, cond.gravity, cond.stepping_angle, options)?;
    let n = stance as f64;
    let mut out = Vec::with_capacity(slips.len() * sinkages.len().max(1));
    if sinkages.is_empty() {
        let foot = &vehicle.leg.foot;
        let z0 = bekker::static_sinkage(load, foot.area(), foot.bekker_b(), soil.k_c, soil.k_phi, soil.n);
        for &i in slips {
            let z = lyasko::slip_sinkage(z0, i);
            out.push(n * model.forces(load, i, z, cond.surcharge).total());
        }
    } else {
        // Fd, Fa and Ff depend on sinkage alone (once per column), Ho's slip dependence (one
        // exp, or a 32-point quadrature for a disc) on slip alone (once per row): a point is
        // then Ho and the sum.
        let columns: Vec<_> = sinkages
            .iter()
            .map(|&z| model.sinkage_forces(z, cond.surcharge))
            .collect();
        for &i in slips {
            let ho = model.thrust_at_fraction(load, model.shear_fraction(i));
            out.extend(columns.iter().map(|c| n * c.with_thrust(ho).total()));
        }
    }
    Ok(out)
}

/// [`drawbar_pull_grid`] for every (soil, vehicle) pair, in parallel over the pairs, in the
/// order soil → vehicle. Each vehicle uses its own stepping angle.
pub fn design_grids(
    soils: &[&Soil],
    vehicles: &[&Vehicle],
    cond: &Conditions,
    slips: &[f64],
    sinkages: &[f64],
    options: &ModelOptions,
) -> Result<Vec<Vec<f64>>, ParamError> {
    let pairs: Vec<(&Soil, &Vehicle)> = soils
        .iter()
        .flat_map(|s| vehicles.iter().map(move |v| (*s, *v)))
        .collect();
    pairs
        .par_iter()
        .map(|(s, v)| {
            let c = Conditions {
                stepping_angle: v.stepping_angle,
                ..*cond
            };
            drawbar_pull_grid(v, s, &c, slips, sinkages, options)
        })
        .collect()
}
