//! Drawbar pull measured as a rig measures it (issue 27): a tether pulls the body backwards
//! with a set force (its load cell reads it), raised in levels; at each level the rover walks
//! for a few gait cycles, settling first, and its mean speed over whole cycles gives the slip
//! i = 1 − v / v*; the pull stops rising once the speed turns negative (the protocol of
//! Chrono's RoboSimian-on-SCM drawbar demo), or once the body reaches the soil (the body has
//! no soil contact: it would sink through, so such a level is reported and ends the curve). Beside each point, LPTPT's drawbar pull at the same
//! slip, with the sinkage the rover's stance feet actually reached: the gait-summed gross
//! thrust of the paper (legs in stance × one leg's Ho + Fd + Fa + Ff, each signed as the model
//! signs it: Fa, the active pressure on the shank, is negative), and that pull taken apart
//! into the tether's, term by term ([`gap`]: the stance feet's own sinkage, footprints, load
//! transfer, stance overlap, what they mobilised, the unloaded stance feet, the swing feet's
//! drag, the slope, the momentum).

use std::sync::Arc;

use testbed_model::data::VehicleRecord;
use testbed_model::terramech::{self, Conditions, LegModel};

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
    /// Loaded stance feet (in stance by the plan, carrying more than the load threshold), mean
    /// per step: the feet [`terms`](Self::terms) is the mean of.
    pub stance_feet: f64,
    /// Feet in stance by the plan, mean per step (the gait's duty in feet, loaded or not).
    pub planned_feet: f64,
    /// The normal load on a loaded stance foot, mean over its foot-steps [N]: the soil's whole
    /// vertical force on the foot (sole, face and damper), what the leg carries (LPTPT's W).
    pub stance_load: f64,
    /// A loaded stance foot's sinkage below the undisturbed surface, mean over its foot-steps
    /// [m] (`sinkage` is over every loaded foot, swing feet dragging included).
    pub stance_sinkage: f64,
    /// The depth of a loaded stance foot's face below the deformed surface ahead of it, mean
    /// over its foot-steps (0 where the face is out of the soil) [m].
    pub stance_face_depth: f64,
    /// The share of the loaded stance foot-steps whose face is in the soil.
    pub face_in_soil: f64,
    /// LPTPT's Fd, Fa and Ff (in [`Terms`]; Ho and tilt 0) of a loaded stance foot at its own
    /// sinkage, and at its own face depth, each evaluated foot-step by foot-step and averaged
    /// (no Jensen gap: Fd and Ff grow as z²); `None` on the rigid floor or where LPTPT refuses
    /// the vehicle's stepping angle.
    pub lptpt_faces: Option<(Terms, Terms)>,
    /// The soil's mean thrust along X on the feet in stance by the plan but not loaded
    /// (touching down, lifting off) [N]: with the loaded stance feet's and the swing feet's it
    /// makes `soil_thrust`.
    pub unloaded_stance_thrust: f64,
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
    /// LPTPT's leg forces as terms (`sole_tilt` 0: the paper's sole is level).
    pub fn of_leg(f: terramech::LegForces) -> Terms {
        Terms {
            shear_ho: f.shear_ho,
            draught_fd: f.draught_fd,
            active_fa: f.active_fa,
            friction_ff: f.friction_ff,
            sole_tilt: 0.0,
        }
    }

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
    let leg = lptpt_leg(run.model());
    let (p0, t0) = (run.body_pose().0, run.time);
    let mut sums = Sums::default();
    while run.time < t0 + duration - 0.5 * run.model().config().dt {
        advance(run, observe)?;
        sums.add(run, threshold, leg.as_ref());
    }
    let per_stance = 1.0 / sums.stance.max(1) as f64;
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
        stance_feet: sums.stance as f64 / n,
        planned_feet: sums.planned as f64 / n,
        stance_load: sums.load * per_stance,
        stance_sinkage: sums.stance_sinkage * per_stance,
        stance_face_depth: sums.face_depth * per_stance,
        face_in_soil: sums.raked as f64 * per_stance,
        lptpt_faces: leg.map(|_| {
            (
                sums.at_sinkage.scaled(per_stance),
                sums.at_face.scaled(per_stance),
            )
        }),
        unloaded_stance_thrust: sums.unloaded / n,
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
    /// Σ of the normal load and of the face's depth over the loaded stance foot-steps.
    load: f64,
    face_depth: f64,
    /// Σ of the thrust on planned-stance feet below the load threshold.
    unloaded: f64,
    /// Feet in stance by the plan, summed over the steps.
    planned: u64,
    /// Σ of the sinkage, and of LPTPT's face terms at the sinkage and at the face depth, over
    /// the loaded stance foot-steps.
    stance_sinkage: f64,
    at_sinkage: Terms,
    at_face: Terms,
}

/// LPTPT's leg for the run's soil, at the vehicle's stepping angle (the contact model's, the
/// URDF's foot); `None` on the rigid floor or where LPTPT refuses the angle.
fn lptpt_leg(model: &RoverModel) -> Option<LegModel> {
    let c = model.config();
    let Floor::Soil(contact) = &c.floor else {
        return None;
    };
    LegModel::new(
        &contact.soil,
        &contact.leg,
        c.gravity,
        contact.stepping_angle,
        &contact.options,
    )
    .ok()
}

/// LPTPT's Fd, Fa, Ff at sinkage `z` [m], as [`Terms`].
fn face_terms(leg: &LegModel, z: f64) -> Terms {
    Terms::of_leg(leg.sinkage_forces(z.max(0.0), 0.0).with_thrust(0.0))
}

impl Terms {
    fn add(&mut self, o: Terms) {
        self.shear_ho += o.shear_ho;
        self.draught_fd += o.draught_fd;
        self.active_fa += o.active_fa;
        self.friction_ff += o.friction_ff;
        self.sole_tilt += o.sole_tilt;
    }
}

impl Sums {
    fn add(&mut self, run: &RoverRun, threshold: f64, leg: Option<&LegModel>) {
        self.steps += 1;
        self.planned += run.feet.iter().filter(|f| f.planned_stance).count() as u64;
        let feet: Vec<_> = run.feet.iter().filter(|f| f.loaded(threshold)).collect();
        self.loaded += feet.len() as f64;
        self.sinkage += feet.iter().map(|f| f.sinkage).sum::<f64>() / feet.len().max(1) as f64;
        self.thrust += run.feet.iter().map(|f| f.force.x).sum::<f64>();
        let swing = run.feet.iter().filter(|f| !f.planned_stance);
        self.drag += swing.map(|f| f.force.x).sum::<f64>();
        let unloaded = run
            .feet
            .iter()
            .filter(|f| f.planned_stance && !f.loaded(threshold));
        self.unloaded += unloaded.map(|f| f.force.x).sum::<f64>();
        self.touching += run.body_touches() as u64;
        for f in feet.iter().filter(|f| f.planned_stance) {
            let c = &f.contact;
            self.terms.add(Terms {
                shear_ho: c.shear_ho,
                draught_fd: c.draught_fd,
                active_fa: c.active_fa,
                friction_ff: c.friction_ff,
                sole_tilt: c.sole_tilt,
            });
            self.stance += 1;
            self.load += f.force.z;
            self.face_depth += c.face_depth;
            self.stance_sinkage += f.sinkage;
            if let Some(leg) = leg {
                self.at_sinkage.add(face_terms(leg, f.sinkage));
                self.at_face.add(face_terms(leg, c.face_depth));
            }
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
        leg: Terms::of_leg(f),
    }))
}

/// LPTPT's gait-summed pull taken apart, term by term, into the pull the tether measured [N]
/// (each term a difference of LPTPT evaluations, or a measured force): `lptpt` + `sinkage` +
/// `trench` + `load` + `overlap` + `mobilised` is what the loaded stance feet carried; with
/// `unloaded` and `swing` it is the soil's thrust on every foot; with `slope` and `momentum`
/// the tether's pull. The order of the terms sets how a cross effect is shared (the overlap
/// is counted at the measured load and face depth, the load at the plan's legs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gap {
    /// LPTPT's drawbar pull: the gait's n legs in stance (LPTPT's) × one leg's force at the
    /// equal share m g cos θ / n and the loaded feet's mean sinkage.
    pub lptpt: f64,
    /// The stance feet's own sinkage: LPTPT's face terms at each loaded stance foot's sinkage,
    /// foot-step by foot-step, in place of the one mean sinkage of every loaded foot (the
    /// swing feet dragging excluded, and Fd's and Ff's growth as z² kept).
    pub sinkage: f64,
    /// Footprints and trenches: LPTPT's face terms at each stance face's depth below the
    /// deformed surface ahead of it (0 out of the soil) in place of its sole's sinkage below the
    /// undisturbed surface.
    pub trench: f64,
    /// Load transfer: LPTPT's Ho at a loaded stance foot's measured mean load instead of the
    /// equal share (Ho is linear in the load: the mean is exact).
    pub load: f64,
    /// Stance overlap: the loaded stance feet measured per step instead of LPTPT's n (the
    /// plan's duty and the feet below the load threshold).
    pub overlap: f64,
    /// Mobilisation: what the loaded stance feet carried along X, measured, less LPTPT's force
    /// at their load, face depths and the rover's slip. Ho's part is a model gap at every level
    /// (LPTPT's Ho is at the measured slip); Fd's and Ff's are capacities, mobilised only as
    /// far as the tether and the swing feet ask, so below the traction limit they hold a reserve.
    pub mobilised: f64,
    /// `mobilised` per loaded stance foot by LPTPT's terms: the simulated Ho, Fd, Fa, Ff less
    /// LPTPT's there, and the sole's tilt (no LPTPT term). The simulated shank meets no soil
    /// (its Fa is 0), so the Fa part is minus LPTPT's Fa, a term not modelled, not mobilised.
    pub mobilised_terms: Terms,
    /// The thrust on the feet in stance by the plan but below the load threshold, measured.
    pub unloaded: f64,
    /// The swing feet's drag along X, measured (negative: it holds the rover back).
    pub swing: f64,
    /// The weight's component along the rails, −m g sin θ (0 on a level bin).
    pub slope: f64,
    /// The tether's pull less the soil's thrust and the weight along the rails: minus the
    /// rover's change of momentum over the window per unit time (near 0 at a steady speed).
    pub momentum: f64,
}

impl Gap {
    /// Its terms in order, LPTPT's first and the momentum last (the table's and the CSV's).
    pub fn terms(&self) -> [f64; 10] {
        [
            self.lptpt,
            self.sinkage,
            self.trench,
            self.load,
            self.overlap,
            self.mobilised,
            self.unloaded,
            self.swing,
            self.slope,
            self.momentum,
        ]
    }
}

/// The gap of `point`, at its own slip (clamped to [0, 1]), for the leg `leg` (at the vehicle's
/// stepping angle), LPTPT's `legs` legs in stance each at the equal share `share` [N], the
/// weight along the rails `slope` [N]; `None` without the point's LPTPT face terms.
pub fn gap(leg: &LegModel, legs: u32, share: f64, slope: f64, point: &DrawbarPoint) -> Option<Gap> {
    let (at_sinkage, at_face) = point.lptpt_faces?;
    let fraction = leg.shear_fraction(point.slip.clamp(0.0, 1.0));
    let ho = |load: f64| leg.thrust_at_fraction(load, fraction);
    let n = f64::from(legs);
    let paper = ho(share) + face_terms(leg, point.sinkage).total();
    let own = ho(share) + at_sinkage.total();
    let face = ho(share) + at_face.total();
    let loaded = ho(point.stance_load) + at_face.total();
    let (m, t) = (point.stance_feet, point.terms);
    Some(Gap {
        lptpt: n * paper,
        sinkage: n * (own - paper),
        trench: n * (face - own),
        load: n * (loaded - face),
        overlap: (m - n) * loaded,
        mobilised: m * (t.total() - loaded),
        mobilised_terms: Terms {
            shear_ho: t.shear_ho - ho(point.stance_load),
            draught_fd: t.draught_fd - at_face.draught_fd,
            active_fa: t.active_fa - at_face.active_fa,
            friction_ff: t.friction_ff - at_face.friction_ff,
            sole_tilt: t.sole_tilt,
        },
        unloaded: point.unloaded_stance_thrust,
        swing: point.swing_drag,
        slope,
        momentum: point.pull - point.soil_thrust - slope,
    })
}

/// [`gap`] for `record` on the model's soil at each point (the vehicle's stepping angle, the
/// model's gait); `None` on the rigid floor or where LPTPT refuses the stepping angle.
pub fn gaps(
    model: &RoverModel,
    record: &VehicleRecord,
    points: &[DrawbarPoint],
) -> anyhow::Result<Option<Vec<Gap>>> {
    let c = model.config();
    let Some(leg) = lptpt_leg(model) else {
        return Ok(None);
    };
    let v = &record.vehicle;
    let cond = Conditions {
        gravity: c.gravity,
        gait: c.gait.model_gait(),
        slip: 0.0,
        sinkage: None,
        stepping_angle: v.stepping_angle,
        slope: c.tilt.abs(),
        surcharge: 0.0,
    };
    let Floor::Soil(contact) = &c.floor else {
        return Ok(None);
    };
    let p = terramech::predict(v, &contact.soil, &cond, &contact.options)?;
    // (0 − …: a level bin's is +0, not −0.)
    let slope = 0.0 - model.mass * c.gravity * c.tilt.sin();
    let gaps = points
        .iter()
        .map(|pt| gap(&leg, p.legs_in_stance, p.leg_load, slope, pt));
    Ok(gaps.collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use testbed_model::data::{SoilDb, VehicleDb};
    use testbed_model::terramech::ModelOptions;

    const LEGS: u32 = 5;
    const SHARE: f64 = 0.63;
    const SLIP: f64 = 0.4;
    const SINKAGE: f64 = 0.012;

    fn leg() -> LegModel {
        let v = VehicleDb::builtin().get("safer-1").unwrap().vehicle.clone();
        let soil = SoilDb::builtin().get("viking-vl1").unwrap().soil.clone();
        LegModel::new(&soil, &v.leg, 3.71, v.stepping_angle, &ModelOptions::default()).unwrap()
    }

    /// Each foot carrying LPTPT's force at its own load and face depth.
    fn carrying(leg: &LegModel, load: f64, depth: f64) -> Terms {
        Terms::of_leg(leg.forces(load, SLIP, depth, 0.0))
    }

    /// LPTPT's total leg force at the fixture's slip [N].
    fn force(load: f64, depth: f64) -> f64 {
        leg().forces(load, SLIP, depth, 0.0).total()
    }

    /// A point whose every measurement is LPTPT's own: every stance foot and face at the
    /// sinkage, the equal share, LPTPT's legs in stance, each carrying LPTPT's force, no swing
    /// drag, a level bin, the tether balanced.
    fn lptpts_own(leg: &LegModel) -> DrawbarPoint {
        let n = f64::from(LEGS);
        let total = n * force(SHARE, SINKAGE);
        let faces = face_terms(leg, SINKAGE);
        DrawbarPoint {
            pull: total,
            fraction: 0.0,
            speed: 0.01,
            slip: SLIP,
            sinkage: SINKAGE,
            loaded_feet: n,
            soil_thrust: total,
            swing_drag: 0.0,
            sideways_speed: 0.0,
            body_contact_steps: 0,
            terms: carrying(leg, SHARE, SINKAGE),
            stance_rake: std::f64::consts::FRAC_PI_2,
            stance_feet: n,
            planned_feet: n,
            stance_load: SHARE,
            stance_sinkage: SINKAGE,
            stance_face_depth: SINKAGE,
            face_in_soil: 1.0,
            lptpt_faces: Some((faces, faces)),
            unloaded_stance_thrust: 0.0,
        }
    }

    /// The point moved from LPTPT's own by `edit`, and its gap on a bin whose weight along the
    /// rails is `slope` [N].
    fn moved(slope: f64, edit: impl Fn(&LegModel, DrawbarPoint) -> DrawbarPoint) -> (DrawbarPoint, Gap) {
        let leg = leg();
        let p = edit(&leg, lptpts_own(&leg));
        let g = gap(&leg, LEGS, SHARE, slope, &p).unwrap();
        (p, g)
    }

    /// The named term is `want`, and every other term between LPTPT and the tether is 0.
    fn only(g: Gap, field: fn(&Gap) -> f64, want: f64) {
        let named = field(&g);
        assert!(
            (named - want).abs() < 1e-12 * want.abs().max(1.0),
            "{named} against {want}: {g:?}"
        );
        let others: f64 = g.terms()[1..].iter().map(|t| t.abs()).sum::<f64>() - named.abs();
        assert!(others < 1e-12, "{g:?}");
    }

    // Measured as LPTPT assumes, LPTPT's pull is the tether's and every term between is 0; a
    // point without LPTPT's face terms (the rigid floor) has no gap.
    #[test]
    fn measured_as_lptpt_assumes_every_term_between_is_zero() {
        let (p, g) = moved(0.0, |_, p| p);
        only(g, |g| g.trench, 0.0);
        assert!((g.lptpt - p.pull).abs() < 1e-12, "{g:?}");
        let bare = DrawbarPoint {
            lptpt_faces: None,
            ..p
        };
        assert!(gap(&leg(), LEGS, SHARE, 0.0, &bare).is_none());
    }

    // Each measurement moved alone shows in its own term only, as its own LPTPT difference: the
    // stance feet sunk 2 mm deeper than every loaded foot's mean in `sinkage`, the faces 4 mm
    // above their soles in `trench` (down), a heavier stance foot in `load`, half a foot fewer
    // in `overlap`, a weaker Fd in `mobilised` (and its Fd column), a swing drag in `swing`, a
    // tilted bin in `slope`, a tether not balanced in `momentum`.
    #[test]
    fn each_difference_shows_in_its_own_term() {
        let n = f64::from(LEGS);
        let (_, g) = moved(0.0, |leg, p| {
            let own = face_terms(leg, 0.014);
            DrawbarPoint {
                stance_sinkage: 0.014,
                stance_face_depth: 0.014,
                lptpt_faces: Some((own, own)),
                terms: carrying(leg, SHARE, 0.014),
                ..p
            }
        });
        only(
            g,
            |g| g.sinkage,
            n * (force(SHARE, 0.014) - force(SHARE, SINKAGE)),
        );
        let (_, g) = moved(0.0, |leg, p| DrawbarPoint {
            stance_face_depth: 0.008,
            lptpt_faces: Some((face_terms(leg, SINKAGE), face_terms(leg, 0.008))),
            terms: carrying(leg, SHARE, 0.008),
            ..p
        });
        only(g, |g| g.trench, n * (force(SHARE, 0.008) - force(SHARE, SINKAGE)));
        assert!(g.trench < 0.0, "{g:?}");
        let (_, g) = moved(0.0, |leg, p| DrawbarPoint {
            stance_load: 0.8,
            terms: carrying(leg, 0.8, SINKAGE),
            ..p
        });
        only(g, |g| g.load, n * (force(0.8, SINKAGE) - force(SHARE, SINKAGE)));
        let (_, g) = moved(0.0, |_, p| DrawbarPoint {
            stance_feet: 4.5,
            ..p
        });
        only(g, |g| g.overlap, -0.5 * force(SHARE, SINKAGE));
        let (_, g) = moved(0.0, |_, p| DrawbarPoint {
            terms: Terms {
                draught_fd: p.terms.draught_fd - 0.1,
                ..p.terms
            },
            ..p
        });
        only(g, |g| g.mobilised, -0.1 * n);
        assert!((g.mobilised_terms.draught_fd + 0.1).abs() < 1e-12, "{g:?}");
        let (_, g) = moved(0.0, |_, p| DrawbarPoint {
            swing_drag: -0.2,
            ..p
        });
        only(g, |g| g.swing, -0.2);
        // A tether balancing the soil's thrust less the weight down a slope.
        let (_, g) = moved(-0.3, |_, p| DrawbarPoint {
            pull: p.pull - 0.3,
            ..p
        });
        only(g, |g| g.slope, -0.3);
        let (_, g) = moved(0.0, |_, p| DrawbarPoint {
            pull: p.pull + 0.05,
            ..p
        });
        only(g, |g| g.momentum, 0.05);
    }

    // Everything moved at once: fewer, heavier stance feet in shallower faces, each carrying
    // less than LPTPT there. The overlap is counted at the measured load and face depth, the
    // mobilised at the measured feet (not LPTPT's n), the Ho split at the measured load; the
    // terms add up to what the loaded stance feet carried, and with the unloaded and swing feet
    // to the soil's thrust. Catches the overlap taken at the equal share or the sinkage, the
    // mobilised multiplied by n, two terms swapped.
    #[test]
    fn moved_together_each_term_keeps_its_own_difference() {
        let leg = leg();
        let (m, load, depth) = (4.5, 0.8, 0.008);
        let carried = Terms {
            shear_ho: 0.05,
            draught_fd: 0.1,
            active_fa: 0.0,
            friction_ff: 0.07,
            sole_tilt: -0.01,
        };
        // The soil's thrust is every foot's, the tether 10 mN off it.
        let thrust = m * carried.total() + 0.03 - 0.2;
        let (p, g) = moved(0.0, |leg, p| DrawbarPoint {
            stance_feet: m,
            stance_load: load,
            stance_face_depth: depth,
            lptpt_faces: Some((face_terms(leg, SINKAGE), face_terms(leg, depth))),
            terms: carried,
            swing_drag: -0.2,
            unloaded_stance_thrust: 0.03,
            soil_thrust: thrust,
            pull: thrust + 0.01,
            ..p
        });
        let there = force(load, depth);
        assert!((g.overlap - (m - 5.0) * there).abs() < 1e-12, "{g:?}");
        assert!(
            (g.mobilised - m * (p.terms.total() - there)).abs() < 1e-12,
            "{g:?}"
        );
        let ho = leg.forces(load, SLIP, depth, 0.0).shear_ho;
        assert!((g.mobilised_terms.shear_ho - (0.05 - ho)).abs() < 1e-12, "{g:?}");
        assert!(
            (g.mobilised - m * g.mobilised_terms.total()).abs() < 1e-12,
            "{g:?}"
        );
        let stance = g.lptpt + g.sinkage + g.trench + g.load + g.overlap + g.mobilised;
        assert!((stance - m * p.terms.total()).abs() < 1e-12, "{g:?}");
        let every_foot = stance + g.unloaded + g.swing;
        assert!((every_foot - p.soil_thrust).abs() < 1e-12, "{g:?}");
        assert!((g.momentum - 0.01).abs() < 1e-12, "{g:?}");
    }
}
