//! Go/no-go for a slope (paper section 3): is the thrust available from the soil — the lower
//! bound over a soil class, or a chosen percentile of its Monte-Carlo population — enough to
//! climb, with a margin, at an acceptable slip?
//!
//! ```text
//! available(θ) = statistic over the soils of DP(θ)    DP at slip i_max, Lyasko slip sinkage,
//!                                                     leg loads m g cos θ / n_stance
//! required(θ)  = margin × m g sin θ
//! GO           ⇔ available(θ) ≥ required(θ)  (and the sinkage stays under its cap, if set)
//! ```
//! The steepest slope a gait can climb is the root of available(θ) − required(θ), found by
//! bisection on θ ∈ [0°, 89.9°] (available falls and required rises with θ).

use crate::terramech::{Conditions, Gait, ModelOptions, ParamError, Soil, Vehicle, predict};

/// How the soils' drawbar pulls are reduced to one available thrust.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Statistic {
    /// The smallest over the soils (the paper's lower bound over a class).
    LowerBound,
    /// The p-th percentile (0–100), over Monte-Carlo samples.
    Percentile(f64),
}

/// What to assess.
#[derive(Debug, Clone)]
pub struct AssessSpec<'a> {
    /// The vehicle.
    pub vehicle: &'a Vehicle,
    /// The soils: a class's members, one soil, or Monte-Carlo samples, with labels.
    pub soils: Vec<(String, Soil)>,
    /// The statistic over `soils`.
    pub statistic: Statistic,
    /// Gaits to assess.
    pub gaits: Vec<Gait>,
    /// Slope θ [rad], in [0, π/2).
    pub slope: f64,
    /// Required thrust is `margin` × m g sin θ; ≥ 1.
    pub margin: f64,
    /// The largest acceptable slip, at which the thrust is evaluated, in (0, 1].
    pub max_slip: f64,
    /// Sinkage cap [m]: NO-GO if the predicted slip sinkage exceeds it on any soil.
    pub max_sinkage: Option<f64>,
    /// Gravity [m/s²].
    pub gravity: f64,
    /// Stepping angle [rad].
    pub stepping_angle: f64,
    /// Model options.
    pub options: ModelOptions,
}

/// The verdict for one gait.
#[derive(Debug, Clone, PartialEq)]
pub struct GaitVerdict {
    /// The gait.
    pub gait: Gait,
    /// Available thrust at the slope [N].
    pub available: f64,
    /// Required thrust margin × m g sin θ [N].
    pub required: f64,
    /// The soil (label) that sets `available` for a lower bound.
    pub limiting_soil: Option<String>,
    /// The largest predicted slip sinkage over the soils at the slope [m].
    pub max_sinkage: f64,
    /// GO for this gait.
    pub go: bool,
    /// Why, in words.
    pub reason: String,
    /// Steepest slope this gait can climb with the margin [rad].
    pub max_slope: f64,
}

impl AssessSpec<'_> {
    fn conditions(&self, gait: Gait, slope: f64) -> Conditions {
        Conditions {
            gravity: self.gravity,
            gait,
            slip: self.max_slip,
            sinkage: None,
            stepping_angle: self.stepping_angle,
            slope,
            surcharge: 0.0,
        }
    }

    /// Available thrust, limiting soil and worst sinkage for `gait` at `slope`.
    pub fn available(&self, gait: Gait, slope: f64) -> Result<(f64, Option<String>, f64), ParamError> {
        let cond = self.conditions(gait, slope);
        let mut dps = Vec::with_capacity(self.soils.len());
        let mut worst_sinkage = 0.0f64;
        for (_, s) in &self.soils {
            let p = predict(self.vehicle, s, &cond, &self.options)?;
            dps.push(p.drawbar_pull);
            worst_sinkage = worst_sinkage.max(p.sinkage);
        }
        Ok(match self.statistic {
            Statistic::LowerBound => {
                let (k, v) = dps
                    .iter()
                    .enumerate()
                    .min_by(|a, b| a.1.total_cmp(b.1))
                    .expect("at least one soil");
                (*v, Some(self.soils[k].0.clone()), worst_sinkage)
            }
            Statistic::Percentile(p) => (
                super::population::percentile(&dps, p).expect("p validated"),
                None,
                worst_sinkage,
            ),
        })
    }

    /// Required thrust at `slope` [N].
    pub fn required(&self, slope: f64) -> f64 {
        self.margin * self.vehicle.mass * self.gravity * slope.sin()
    }

    /// Steepest slope [rad] with available ≥ required, by bisection to 1e-4°.
    pub fn max_slope(&self, gait: Gait) -> Result<f64, ParamError> {
        let surplus =
            |th: f64| -> Result<f64, ParamError> { Ok(self.available(gait, th)?.0 - self.required(th)) };
        let (mut lo, mut hi) = (0.0, MAX_SLOPE_DEG.to_radians());
        if surplus(lo)? < 0.0 {
            return Ok(0.0);
        }
        if surplus(hi)? >= 0.0 {
            return Ok(hi);
        }
        while hi - lo > 1e-6f64.to_radians() {
            let mid = 0.5 * (lo + hi);
            if surplus(mid)? >= 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Ok(lo)
    }

    /// The verdict for every gait.
    pub fn run(&self) -> Result<Vec<GaitVerdict>, ParamError> {
        self.gaits
            .iter()
            .map(|&gait| {
                let (available, limiting_soil, max_sinkage) = self.available(gait, self.slope)?;
                let required = self.required(self.slope);
                let thrust_ok = available >= required;
                let sinkage_ok = self.max_sinkage.is_none_or(|cap| max_sinkage <= cap);
                let reason = match (thrust_ok, sinkage_ok) {
                    (true, true) => format!("available {available:.3} N ≥ required {required:.3} N"),
                    (false, _) => format!("available {available:.3} N < required {required:.3} N"),
                    (true, false) => format!(
                        "sinkage {:.1} mm exceeds the cap of {:.1} mm",
                        max_sinkage * 1e3,
                        self.max_sinkage.unwrap_or(0.0) * 1e3
                    ),
                };
                Ok(GaitVerdict {
                    gait,
                    available,
                    required,
                    limiting_soil,
                    max_sinkage,
                    go: thrust_ok && sinkage_ok,
                    reason,
                    max_slope: self.max_slope(gait)?,
                })
            })
            .collect()
    }
}

/// The steepest slope the search considers [deg].
pub const MAX_SLOPE_DEG: f64 = 89.9;
