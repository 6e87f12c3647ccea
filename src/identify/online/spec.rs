//! The `[estimator]` section of a scenario, checked and resolved against the databases.

use anyhow::Context;
use serde::{Deserialize, Serialize};

use super::NAMES;
use crate::data::{DataError, SoilDb, VehicleDb};
use crate::sim::scenario::ResolvedScenario;
use crate::terramech::error::{check_non_negative, check_positive, check_range};
use crate::terramech::{Gait, Soil, Vehicle};

/// What the `[estimator]` section asks for, resolved.
#[derive(Debug, Clone)]
pub struct EstimatorSpec {
    /// The prior soil's id and soil: the prior mean, and every value not estimated.
    pub prior_id: String,
    /// See `prior_id`.
    pub prior: Soil,
    /// Prior means of k_eq, n and τ_max where given (else the prior soil's).
    pub prior_mean: [Option<f64>; 3],
    /// Prior σ of ln k_eq, of n and of ln τ_max.
    pub prior_sigma: [f64; 3],
    /// The soil's rate coefficient c_r [Pa·s/m] (known; see the module docs).
    pub rate: f64,
    /// Relative model error added to each update's noise.
    pub model_error: f64,
    /// The vehicle of the GO/NO-GO, its id.
    pub vehicle_id: String,
    /// See `vehicle_id`.
    pub vehicle: Vehicle,
    /// The slope [rad] and the gait.
    pub slope: f64,
    /// See `slope`.
    pub gait: Gait,
    /// Required thrust margin (≥ 1) and the largest acceptable slip.
    pub margin: f64,
    /// See `margin`.
    pub max_slip: f64,
}

/// `[estimator]`: the on-line soil estimator ([`Estimator`](super::Estimator)) and its live GO/NO-GO.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct EstimatorSection {
    /// The prior soil (a database id): the prior mean, and every value not estimated.
    pub prior_soil: String,
    /// The parameters estimated (of `k_eq`, `n`, `tau_max_pa`); the others are held at the
    /// prior's.
    #[serde(default = "all_estimated")]
    pub parameters: Vec<String>,
    /// Prior means of k_eq = kc/b + kphi on this foot [N/m^(n+2)], of n and of τ_max at the
    /// leg load [Pa], > 0; default the prior soil's (which also supplies φ, δ, c_a, K).
    #[serde(default)]
    pub prior_k_eq: Option<f64>,
    /// See `prior_k_eq`.
    #[serde(default)]
    pub prior_n: Option<f64>,
    /// See `prior_k_eq`.
    #[serde(default)]
    pub prior_tau_max_pa: Option<f64>,
    /// Prior σ of ln k_eq (a factor of e^σ), > 0.
    #[serde(default = "one")]
    pub prior_k_log_sigma: f64,
    /// Prior σ of n, > 0.
    #[serde(default = "prior_n_sigma")]
    pub prior_n_sigma: f64,
    /// The soil's rate coefficient [Pa·s/m], ≥ 0, taken as known: the load the settle's
    /// sinking speed carries; default the simulated soil's normal damping
    /// (`soil.damping_pa_s_m`), which a physical rig replaces with its soil's.
    #[serde(default)]
    pub rate_pa_s_m: Option<f64>,
    /// Prior σ of ln τ_max, > 0.
    #[serde(default = "one")]
    pub prior_tau_log_sigma: f64,
    /// Relative model error of each update, in [0, 1].
    #[serde(default = "model_error")]
    pub model_error: f64,
    /// The vehicle of the GO/NO-GO (a database id).
    pub vehicle: String,
    /// The slope [deg], in [0, 89.9].
    pub slope_deg: f64,
    /// The gait, `wave`, `ripple` or `tripod` (not checked against the vehicle's list).
    #[serde(default = "wave")]
    pub gait: String,
    /// Required thrust = margin × m g sin(slope), ≥ 1.
    #[serde(default = "one")]
    pub margin: f64,
    /// The slip the thrust is evaluated at, in (0, 1].
    #[serde(default = "half")]
    pub max_slip: f64,
}

fn all_estimated() -> Vec<String> {
    NAMES.iter().map(|s| s.to_string()).collect()
}
fn one() -> f64 {
    1.0
}
fn half() -> f64 {
    0.5
}
fn prior_n_sigma() -> f64 {
    0.3
}
fn model_error() -> f64 {
    0.05
}
fn wave() -> String {
    "wave".into()
}

impl EstimatorSection {
    /// Checks the section and resolves its soil and vehicle; `damping` is the soil's normal
    /// damping [Pa·s/m] (the default rate coefficient).
    fn resolve(&self, soils: &SoilDb, vehicles: &VehicleDb, damping: f64) -> anyhow::Result<EstimatorSpec> {
        let prior = soils.get(&self.prior_soil).context("estimator.prior_soil")?;
        let vehicle = vehicles.get(&self.vehicle).context("estimator.vehicle")?;
        for p in &self.parameters {
            if !NAMES.contains(&p.as_str()) {
                anyhow::bail!("estimator.parameters: `{p}` is not one of {}", NAMES.join(", "));
            }
        }
        let sigmas = [
            ("estimator.prior_k_log_sigma", self.prior_k_log_sigma),
            ("estimator.prior_n_sigma", self.prior_n_sigma),
            ("estimator.prior_tau_log_sigma", self.prior_tau_log_sigma),
        ];
        for (field, v) in sigmas {
            check_positive(field, v)?;
        }
        check_range("estimator.model_error", self.model_error, 0.0, false, 1.0, false)?;
        let rate = self.rate_pa_s_m.unwrap_or(damping);
        check_non_negative("estimator.rate_pa_s_m", rate)?;
        check_range("estimator.slope_deg", self.slope_deg, 0.0, false, 89.9, false)?;
        check_range("estimator.margin", self.margin, 1.0, false, f64::INFINITY, true)?;
        check_range("estimator.max_slip", self.max_slip, 0.0, true, 1.0, false)?;
        let Some(gait) = crate::terramech::Gait::ALL
            .into_iter()
            .find(|g| g.name() == self.gait)
        else {
            anyhow::bail!("estimator.gait: `{}` is not wave, ripple or tripod", self.gait);
        };
        let held = |k: usize| !self.parameters.iter().any(|p| p == NAMES[k]);
        let means = [
            ("estimator.prior_k_eq", self.prior_k_eq),
            ("estimator.prior_n", self.prior_n),
            ("estimator.prior_tau_max_pa", self.prior_tau_max_pa),
        ];
        for (field, v) in means {
            v.map(|v| check_positive(field, v)).transpose()?;
        }
        Ok(EstimatorSpec {
            prior_id: prior.id.clone(),
            prior: prior.soil.clone(),
            prior_mean: means.map(|m| m.1),
            prior_sigma: [0, 1, 2].map(|k| if held(k) { 0.0 } else { sigmas[k].1 }),
            rate,
            model_error: self.model_error,
            vehicle_id: vehicle.id.clone(),
            vehicle: vehicle.vehicle.clone(),
            slope: self.slope_deg.to_radians(),
            gait,
            margin: self.margin,
            max_slip: self.max_slip,
        })
    }
}

impl EstimatorSpec {
    /// The `[estimator]` of `resolved`, checked and resolved against the databases (an error
    /// names the field); `None` without one.
    pub fn of(
        resolved: &ResolvedScenario,
        soils: &SoilDb,
        vehicles: &VehicleDb,
    ) -> anyhow::Result<Option<EstimatorSpec>> {
        let Some(table) = &resolved.estimator else {
            return Ok(None);
        };
        let section: EstimatorSection = toml::Value::Table(table.clone())
            .try_into()
            .map_err(|e: toml::de::Error| anyhow::anyhow!("estimator: {}", one_line(&e.to_string())))?;
        let damping = resolved.scenario.soil.damping_pa_s_m;
        section.resolve(soils, vehicles, damping).map(Some)
    }
}

/// The `[estimator]` section's own errors (an unknown key, a wrong type) in the scenario
/// file's text, with its file and line, as the rest of the scenario's are reported: what
/// `run` checks when it parses the file, before anything is resolved.
pub fn check_section(file: &str, text: &str) -> Result<(), DataError> {
    #[derive(Deserialize)]
    struct Only {
        #[serde(default)]
        #[allow(dead_code)]
        estimator: Option<EstimatorSection>,
        #[serde(flatten)]
        _rest: toml::Table,
    }
    toml::from_str::<Only>(text)
        .map(|_| ())
        .map_err(|e| DataError::from_toml(file, text, &e))
}

/// A message on one line (toml's errors span several).
fn one_line(message: &str) -> String {
    message.split_whitespace().collect::<Vec<_>>().join(" ")
}
