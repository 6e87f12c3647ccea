//! The filter in the run loop: it observes each step's readings through the simulator's
//! [`StepObserver`] and records its estimates on `/testbed/estimate`; [`Online`] makes one
//! for each run whose scenario asks for it.

use super::{Estimate, Estimator, EstimatorSpec, NAMES};
use crate::data::{SoilDb, VehicleDb};
use crate::sim::msgs::{self, Header, SOIL_BIN_FRAME};
use crate::sim::observe::{Observers, Outbox, StepObserver};
use crate::sim::scenario::ResolvedScenario;
use crate::sim::sensors::Readings;
use crate::sim::testbed::Testbed;

impl Estimator {
    /// The `/testbed/estimate` message of estimate `e` at time `t` [s].
    fn message(&self, t: f64, e: &Estimate) -> msgs::SoilEstimate<'_> {
        let spec = &self.spec;
        msgs::SoilEstimate {
            header: Header::new(t, SOIL_BIN_FRAME),
            names: NAMES.to_vec(),
            values: e.values.to_vec(),
            sigmas: e.sigmas.to_vec(),
            identified: e.identified.to_vec(),
            innovation_chi2: e.innovations.chi2,
            innovation_count: e.innovations.count,
            lack_of_fit: e.innovations.rejected,
            rate_pa_s_m: spec.rate,
            sigma_ref_pa: e.sigma_ref,
            bekker_b_m: e.bekker_b,
            vehicle: &spec.vehicle_id,
            slope_deg: spec.slope.to_degrees(),
            verdict: e.verdict,
            available_n: e.available,
            available_low_n: e.available_low,
            available_high_n: e.available_high,
            required_n: e.required,
        }
    }
}

/// The filter in the run loop: it reads every sensor, and records each estimate on
/// `/testbed/estimate`.
impl StepObserver for Estimator {
    fn needs_readings(&self) -> bool {
        true
    }

    fn observe(&mut self, r: &Readings, out: &mut Outbox<'_>) -> anyhow::Result<()> {
        if let Some(e) = self.update(r) {
            if out.enabled() {
                out.send(r.t, &self.message(r.t, &e))?;
            }
            self.last = Some(e);
        }
        Ok(())
    }
}

/// The estimators of runs whose scenario has an `[estimator]`, resolved against these
/// databases: what the command line hands the run loop and the campaigns.
pub struct Online<'a> {
    /// The soils of the prior.
    pub soils: &'a SoilDb,
    /// The vehicles of the GO/NO-GO.
    pub vehicles: &'a VehicleDb,
}

impl Online<'_> {
    /// The estimator of a run of `resolved` on `tb`, if its scenario has one.
    pub fn estimator(&self, resolved: &ResolvedScenario, tb: &Testbed) -> anyhow::Result<Option<Estimator>> {
        let spec = EstimatorSpec::of(resolved, self.soils, self.vehicles)?;
        Ok(spec.map(|s| Estimator::for_run(s, resolved, tb)))
    }
}

impl Observers for Online<'_> {
    fn check(&self, resolved: &ResolvedScenario) -> anyhow::Result<String> {
        let spec = EstimatorSpec::of(resolved, self.soils, self.vehicles)?;
        Ok(spec.map_or_else(String::new, |s| format!("{s:?}")))
    }

    fn make(&self, resolved: &ResolvedScenario, tb: &Testbed) -> anyhow::Result<Box<dyn StepObserver>> {
        Ok(match self.estimator(resolved, tb)? {
            Some(e) => Box::new(e),
            None => Box::new(()),
        })
    }
}
