//! Drawbar pull measured as a rig measures it (issue 27): a tether pulls the body backwards
//! with a set force (its load cell reads it), raised in levels; at each level the rover walks
//! for a few gait cycles, settling first, and its mean speed over whole cycles gives the slip
//! i = 1 − v / v*; the pull stops rising once the speed turns negative (the protocol of
//! Chrono's RoboSimian-on-SCM drawbar demo), or once the body reaches the soil (the body has
//! no soil contact: it would sink through, so such a level is reported and ends the curve). Beside each point, LPTPT's drawbar pull at the same
//! slip, with the sinkage the rover's stance feet actually reached: the gait-summed gross
//! thrust of the paper (legs in stance × one leg's Ho + Fd + Fa + Ff, each signed as the model
//! signs it: Fa, the active pressure on the shank, is negative).

use std::sync::Arc;

use testbed_model::data::VehicleRecord;
use testbed_model::terramech::{self, Conditions};

use super::config::Floor;
use super::{RoverModel, RoverRun};

/// The levels and how long each is held.
#[derive(Debug, Clone, PartialEq)]
pub struct DrawbarProtocol {
    /// Tether pulls as fractions of the weight m g cos θ, rising, each ≥ 0.
    pub levels: Vec<f64>,
    /// Gait cycles walked at each level before measuring, ≥ 0.
    pub settle_cycles: u32,
    /// Gait cycles measured at each level, ≥ 1.
    pub measure_cycles: u32,
}

/// One level of the pull.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrawbarPoint {
    /// The tether's pull [N] (its load cell).
    pub pull: f64,
    /// Over the weight m g cos θ.
    pub fraction: f64,
    /// Mean body speed along X over the measured cycles [m/s].
    pub speed: f64,
    /// Slip 1 − v / v*.
    pub slip: f64,
    /// Mean sinkage of the loaded feet [m].
    pub sinkage: f64,
    /// Mean number of loaded feet.
    pub loaded_feet: f64,
    /// Mean horizontal soil force along X on all the feet, summed [N]: over whole cycles at a
    /// steady speed it balances the tether.
    pub soil_thrust: f64,
    /// The part of `soil_thrust` on the feet the gait has in swing [N] (their drag: negative
    /// when it holds the rover back); LPTPT's gross pull is the rest's counterpart.
    pub swing_drag: f64,
    /// Mean sideways speed [m/s].
    pub sideways_speed: f64,
    /// Steps of the measured cycles in which the body touched the floor.
    pub body_contact_steps: u64,
    /// The soil's force along X on a loaded stance foot, mean over foot-steps, in LPTPT's
    /// terms [N]: Ho (the sole's shear), Fd, Fa, Ff (the face's, mobilised), and the sole's
    /// pressure on its tilt.
    pub terms: Terms,
    /// The rake of the face a loaded stance foot pushes with, mean over the foot-steps whose
    /// face is in the soil [rad] (LPTPT's stepping angle: 90° a vertical shank; NaN when no
    /// face was in the soil).
    pub stance_rake: f64,
}

/// One leg's horizontal force in LPTPT's terms [N].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Terms {
    /// Ho.
    pub shear_ho: f64,
    /// Fd.
    pub draught_fd: f64,
    /// Fa.
    pub active_fa: f64,
    /// Ff.
    pub friction_ff: f64,
    /// The sole's pressure on its tilt (no LPTPT term: the paper's sole is level).
    pub sole_tilt: f64,
}

impl Terms {
    /// Their sum [N].
    pub fn total(&self) -> f64 {
        self.shear_ho + self.draught_fd + self.active_fa + self.friction_ff + self.sole_tilt
    }

    fn scaled(self, k: f64) -> Terms {
        Terms {
            shear_ho: k * self.shear_ho,
            draught_fd: k * self.draught_fd,
            active_fa: k * self.active_fa,
            friction_ff: k * self.friction_ff,
            sole_tilt: k * self.sole_tilt,
        }
    }
}

/// LPTPT beside one point: its drawbar pull and one stance leg's terms at the point's slip and
/// sinkage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lptpt {
    /// Drawbar pull: the legs in stance × one leg's force [N].
    pub drawbar_pull: f64,
    /// The legs in stance.
    pub legs_in_stance: u32,
    /// One stance leg's load, m g cos θ / n [N].
    pub leg_load: f64,
    /// One leg's terms (`sole_tilt` 0).
    pub leg: Terms,
}

/// Walks `model` through the protocol on one run (one soil, its footprints kept from level to
/// level); the points up to and including the first with a negative speed.
pub fn measure(model: &Arc<RoverModel>, protocol: &DrawbarProtocol) -> anyhow::Result<Vec<DrawbarPoint>> {
    measure_observed(model, protocol, &mut |_| Ok(()))
}

/// What observes a run after each of its steps (a recorder): an error stops the walk.
pub type Observer<'o> = dyn FnMut(&RoverRun) -> anyhow::Result<()> + 'o;

/// [`measure`], `observe` called after every step, the standing included.
pub fn measure_observed(
    model: &Arc<RoverModel>,
    protocol: &DrawbarProtocol,
    observe: &mut Observer<'_>,
) -> anyhow::Result<Vec<DrawbarPoint>> {
    let c = model.config();
    if c.speed <= 0.0 {
        anyhow::bail!(
            "speed_m_s = {}: a drawbar pull needs a walking rover (> 0)",
            c.speed
        );
    }
    if protocol.measure_cycles == 0 {
        anyhow::bail!("measure_cycles = 0: allowed ≥ 1");
    }
    if let Some(bad) = protocol.levels.iter().find(|l| !(l.is_finite() && **l >= 0.0)) {
        anyhow::bail!("drawbar level = {bad}: allowed a fraction of the weight ≥ 0");
    }
    let weight = model.mass * c.gravity * c.tilt.cos();
    let period = c.period(model.plan.duty);
    let mut run = RoverRun::new(model.clone());
    while run.time < c.stand {
        advance(&mut run, observe)?;
    }
    let mut points = Vec::new();
    for &fraction in &protocol.levels {
        run.tether = fraction * weight;
        let settle_until = run.time + protocol.settle_cycles as f64 * period;
        while run.time < settle_until {
            advance(&mut run, observe)?;
        }
        let duration = period * protocol.measure_cycles as f64;
        let point = measure_level(&mut run, duration, weight, observe)?;
        let stop = point.speed < 0.0 || point.body_contact_steps > 0;
        points.push(point);
        if stop {
            break;
        }
    }
    Ok(points)
}

/// A walk whose physics left its bounds (a solver's explosion, not a walk): the body not
/// finite, more than 1 m above or below the floor, or faster than 10 m/s, at time `t` [s].
/// The walk stops with this error rather than report the numbers of an exploded state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Diverged {
    /// Simulated time [s].
    pub t: f64,
    /// The body's height above the floor's plane [m] and its speed [m/s] then.
    pub height: f64,
    /// Speed [m/s].
    pub speed: f64,
}

impl std::fmt::Display for Diverged {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "the walk diverged at t = {:.3} s (body {:.3e} m above the floor at {:.3e} m/s): the simulation left its bounds; the numbers after it are not a walk",
            self.t, self.height, self.speed
        )
    }
}

impl std::error::Error for Diverged {}

/// One step and its observer, stopped with [`Diverged`] when the state leaves its bounds.
fn advance(run: &mut RoverRun, observe: &mut Observer<'_>) -> anyhow::Result<()> {
    run.step();
    observe(run)?;
    let (height, speed) = (run.body_pose().0.z, run.body_velocity().length());
    if !(height.abs() <= 1.0 && speed <= 10.0) {
        return Err(Diverged {
            t: run.time,
            height,
            speed,
        }
        .into());
    }
    Ok(())
}

/// Walks `duration` [s] at the run's tether pull and averages what it measured.
fn measure_level(
    run: &mut RoverRun,
    duration: f64,
    weight: f64,
    observe: &mut Observer<'_>,
) -> anyhow::Result<DrawbarPoint> {
    let threshold = run.load_threshold();
    let (p0, t0) = (run.body_pose().0, run.time);
    let mut sums = Sums::default();
    while run.time < t0 + duration - 0.5 * run.model().config().dt {
        advance(run, observe)?;
        sums.add(run, threshold);
    }
    let n = sums.steps.max(1) as f64;
    let (p1, elapsed) = (run.body_pose().0, run.time - t0);
    let speed = (p1.x - p0.x) / elapsed;
    Ok(DrawbarPoint {
        pull: run.tether,
        fraction: run.tether / weight,
        speed,
        slip: 1.0 - speed / run.model().config().speed,
        sinkage: sums.sinkage / n,
        loaded_feet: sums.loaded / n,
        soil_thrust: sums.thrust / n,
        swing_drag: sums.drag / n,
        sideways_speed: (p1.y - p0.y) / elapsed,
        body_contact_steps: sums.touching,
        terms: sums.terms.scaled(1.0 / sums.stance.max(1) as f64),
        stance_rake: if sums.raked > 0 {
            sums.rake / sums.raked as f64
        } else {
            f64::NAN
        },
    })
}

/// What a level's steps add up.
#[derive(Default)]
struct Sums {
    steps: u64,
    sinkage: f64,
    loaded: f64,
    thrust: f64,
    drag: f64,
    touching: u64,
    /// Over loaded stance feet, `stance` of them (foot-steps).
    terms: Terms,
    stance: u64,
    /// Σ of the face's rake over the `raked` loaded stance foot-steps with a face in the soil.
    rake: f64,
    raked: u64,
}

impl Sums {
    fn add(&mut self, run: &RoverRun, threshold: f64) {
        self.steps += 1;
        let feet: Vec<_> = run.feet.iter().filter(|f| f.loaded(threshold)).collect();
        self.loaded += feet.len() as f64;
        self.sinkage += feet.iter().map(|f| f.sinkage).sum::<f64>() / feet.len().max(1) as f64;
        self.thrust += run.feet.iter().map(|f| f.force.x).sum::<f64>();
        let swing = run.feet.iter().filter(|f| !f.planned_stance);
        self.drag += swing.map(|f| f.force.x).sum::<f64>();
        self.touching += run.body_touches() as u64;
        for f in feet.iter().filter(|f| f.planned_stance) {
            let c = &f.contact;
            self.terms.shear_ho += c.shear_ho;
            self.terms.draught_fd += c.draught_fd;
            self.terms.active_fa += c.active_fa;
            self.terms.friction_ff += c.friction_ff;
            self.terms.sole_tilt += c.sole_tilt;
            self.stance += 1;
            if c.face_depth > 0.0 {
                self.rake += c.rake;
                self.raked += 1;
            }
        }
    }
}

/// LPTPT's drawbar pull and one leg's terms for `record` in `gait` at slip `slip` (clamped to
/// [0, 1]), sinkage `sinkage` [m] and stepping angle `stepping_angle` [rad] (the vehicle's,
/// SAFER-1's 90°, or the rake the stance feet pushed with: [`DrawbarPoint::stance_rake`]), on
/// the model's soil and gravity; `None` on the rigid floor; an error where the model refuses
/// the angle (outside LPTPT's [20°, 90°], or NaN: no face in the soil).
pub fn lptpt(
    model: &RoverModel,
    record: &VehicleRecord,
    slip: f64,
    sinkage: f64,
    stepping_angle: f64,
) -> anyhow::Result<Option<Lptpt>> {
    let c = model.config();
    let Floor::Soil(contact) = &c.floor else {
        return Ok(None);
    };
    let gait = c.gait.model_gait();
    let cond = Conditions {
        gravity: c.gravity,
        gait,
        slip: slip.clamp(0.0, 1.0),
        sinkage: Some(sinkage.max(0.0)),
        stepping_angle,
        slope: c.tilt.abs(),
        surcharge: 0.0,
    };
    let p = terramech::predict(&record.vehicle, &contact.soil, &cond, &contact.options)?;
    let f = p.leg.forces;
    Ok(Some(Lptpt {
        drawbar_pull: p.drawbar_pull,
        legs_in_stance: p.legs_in_stance,
        leg_load: p.leg_load,
        leg: Terms {
            shear_ho: f.shear_ho,
            draught_fd: f.draught_fd,
            active_fa: f.active_fa,
            friction_ff: f.friction_ff,
            sole_tilt: 0.0,
        },
    }))
}
