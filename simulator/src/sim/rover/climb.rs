//! The steepest slope a rover climbs, measured: the floor tilted (uphill along +X), the rover
//! walked without a tether on fresh ground at each tilt, and the steepest tilt at which it
//! still advances at a slip no larger than `max_slip` with its body off the floor: `assess`'s
//! question (is the thrust at an acceptable slip i_max enough for m g sin θ?) asked of the
//! walking machine. Found by bisection on the tilt, which assumes the slip rises with the
//! slope: the climbs/fails pattern of the walks is monotone by construction, so the evidence
//! that the assumption held is in their slips, all kept; where it does not hold the bisection
//! finds one transition, not necessarily the steepest.

use std::sync::Arc;

use testbed_model::data::VehicleRecord;
use testbed_model::terramech::error::check_range;

use super::drawbar::{self, Diverged, DrawbarPoint, DrawbarProtocol};
use super::{RoverConfig, RoverModel};

/// How the steepest slope is searched.
#[derive(Debug, Clone, PartialEq)]
pub struct ClimbSpec {
    /// The largest slip at which a walk counts as climbing, in (0, 1].
    pub max_slip: f64,
    /// The search stops when the bracket is this narrow [rad], > 0.
    pub resolution: f64,
    /// The steepest tilt tried [rad], in (0, 45°) (the floor's limit).
    pub max_tilt: f64,
    /// Gait cycles walked before measuring.
    pub settle_cycles: u32,
    /// Gait cycles measured, ≥ 1.
    pub measure_cycles: u32,
}

/// One walk of the search.
#[derive(Debug, Clone, PartialEq)]
pub struct ClimbWalk {
    /// The floor's tilt [rad].
    pub tilt: f64,
    /// What the walk measured (no tether: `pull` 0); `None` when it diverged.
    pub point: Option<DrawbarPoint>,
    /// Where the walk left the simulation's bounds (seen at 40° on VL1: the rover slides down
    /// and the solver explodes): it does not climb, and measured nothing.
    pub diverged: Option<Diverged>,
    /// Whether it counts as climbing: forward, at slip ≤ `max_slip`, the body off the floor.
    pub climbs: bool,
}

/// The search's result.
#[derive(Debug, Clone, PartialEq)]
pub struct Climb {
    /// The walks, in the order walked.
    pub walks: Vec<ClimbWalk>,
    /// The steepest tilt walked that climbs [rad] (`None`: not even the level floor).
    pub climbed: Option<f64>,
    /// The gentlest tilt walked that does not [rad] (`None`: even `max_tilt` climbs).
    pub failed: Option<f64>,
}

impl Climb {
    /// The steepest slope's estimate [rad]: the bracket's middle (its lower end at the floor's
    /// limit, 0 when the level floor does not climb).
    pub fn steepest(&self) -> f64 {
        match (self.climbed, self.failed) {
            (Some(lo), Some(hi)) => 0.5 * (lo + hi),
            (Some(lo), None) => lo,
            (None, _) => 0.0,
        }
    }
}

/// The steepest slope `record`'s rover climbs under `base` (its tilt replaced at each walk).
pub fn steepest_slope(record: &VehicleRecord, base: &RoverConfig, spec: &ClimbSpec) -> anyhow::Result<Climb> {
    check_range("max_slip", spec.max_slip, 0.0, true, 1.0, false)?;
    check_range("max_tilt", spec.max_tilt, 0.0, true, 45f64.to_radians(), true)?;
    check_range("resolution", spec.resolution, 0.0, true, spec.max_tilt, false)?;
    if spec.measure_cycles == 0 {
        anyhow::bail!("measure_cycles = 0: allowed 1 or more");
    }
    let mut walks = Vec::new();
    let mut walk = |tilt: f64| -> anyhow::Result<bool> {
        let w = walk_at(record, base, spec, tilt)?;
        let climbs = w.climbs;
        walks.push(w);
        Ok(climbs)
    };
    let (mut lo, mut hi) = (0.0, spec.max_tilt);
    if !walk(lo)? {
        drop(walk);
        return Ok(Climb {
            walks,
            climbed: None,
            failed: Some(0.0),
        });
    }
    if walk(hi)? {
        drop(walk);
        return Ok(Climb {
            walks,
            climbed: Some(hi),
            failed: None,
        });
    }
    while hi - lo > spec.resolution {
        let mid = 0.5 * (lo + hi);
        if walk(mid)? {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    drop(walk);
    Ok(Climb {
        walks,
        climbed: Some(lo),
        failed: Some(hi),
    })
}

/// One walk at `tilt` on fresh ground, without a tether.
fn walk_at(
    record: &VehicleRecord,
    base: &RoverConfig,
    spec: &ClimbSpec,
    tilt: f64,
) -> anyhow::Result<ClimbWalk> {
    let mut config = base.clone();
    config.tilt = tilt;
    let model = Arc::new(RoverModel::new(record, config)?);
    let protocol = DrawbarProtocol {
        levels: vec![0.0],
        settle_cycles: spec.settle_cycles,
        measure_cycles: spec.measure_cycles,
    };
    let point = match drawbar::measure(&model, &protocol) {
        Ok(points) => points[0],
        Err(e) => match e.downcast::<Diverged>() {
            Ok(d) => {
                let (point, diverged, climbs) = (None, Some(d), false);
                return Ok(ClimbWalk {
                    tilt,
                    point,
                    diverged,
                    climbs,
                });
            }
            Err(e) => return Err(e),
        },
    };
    let climbs = point.speed > 0.0 && point.slip <= spec.max_slip && point.body_contact_steps == 0;
    let (point, diverged) = (Some(point), None);
    Ok(ClimbWalk {
        tilt,
        point,
        diverged,
        climbs,
    })
}
