//! One scenario run: build the testbed, settle the foot, release the carriage, step, read the
//! sensors at their rates, record, and summarise.

use std::collections::BTreeMap;
use std::sync::Arc;
use std::time::Instant;

use anyhow::{Context, bail};
use serde::Serialize;

use super::cdr::Cdr;
use super::estimator::{Estimate, Estimator, EstimatorSpec, NAMES as ESTIMATED, Rig as EstimatorRig};
use super::math::DVec3;
use super::msgs::{self, Header, Message, SOIL_BIN_FRAME};
use super::record::Recorder;
use super::scenario::{ResolvedScenario, SoilSection};
use super::sensors::{Readings, Sensors, foot_base_from_marker};

use super::testbed::{
    CarriageMode, GaitState, Phase, SoilWrench, Testbed, TestbedModel, foot_drop, names, set_foot_shape,
};

/// What a run did, for the summary line and the tests.
#[derive(Debug, Clone, Serialize)]
pub struct RunSummary {
    /// Simulated time [s].
    pub simulated_s: f64,
    /// Steps taken.
    pub steps: u64,
    /// Wall-clock time of the step loop [s].
    pub wall_s: f64,
    /// Simulated seconds per wall-clock second.
    pub real_time_factor: f64,
    /// Mean slip ratio while the foot was in the soil during the pushes (ground truth).
    pub mean_slip: f64,
    /// Slip ratio of the first stroke from the sensors: 1 − V/Vt (encoder V, mocap Vt).
    pub stroke_slip: Option<f64>,
    /// Largest sinkage [m] (ground truth).
    pub max_sinkage_m: f64,
    /// Sinkage at the end of the first stroke from motion capture [m].
    pub stroke_sinkage_m: Option<f64>,
    /// Largest |horizontal soil force| on the foot [N].
    pub peak_horizontal_n: f64,
    /// Carriage travel over the run [m].
    pub carriage_travel_m: f64,
    /// The carriage speed [m/s]: the set speed, or for a run driven by slip (1 − i) h θ̇,
    /// its speed with the hip vertical.
    pub carriage_speed_m_s: Option<f64>,
    /// The stroke speed Vt = hip rate × hip height above the foot at release (a driven gait:
    /// at its last push's start) [m/s].
    pub stroke_speed_m_s: f64,
    /// Each push that happened, in order.
    pub strokes: Vec<StrokeSummary>,
    /// Steps of a gait's swings in which the lifted foot touched the soil (0: it cleared).
    pub swing_contact_steps: u64,
    /// The on-line estimator's last estimate, with an `[estimator]`.
    pub estimate: Option<Estimate>,
}

/// One push of the run.
#[derive(Debug, Clone, Serialize)]
pub struct StrokeSummary {
    /// The gait cycle, from 0.
    pub cycle: u32,
    /// Slip 1 − V/Vt from the sensors (encoder V, mocap Vt) over the push.
    pub slip: Option<f64>,
    /// Sinkage at the push's end from motion capture [m].
    pub sinkage_m: Option<f64>,
    /// Mean slip ratio while the foot was in the soil (ground truth).
    pub mean_slip: f64,
    /// Largest sinkage during the push [m] (ground truth).
    pub max_sinkage_m: f64,
    /// Largest |horizontal soil force| during the push [N].
    pub peak_horizontal_n: f64,
    /// Carriage travel during the push [m].
    pub carriage_travel_m: f64,
}

/// A run stopped by the user (Ctrl-C) at simulated time `t` [s]; the recording is finished.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interrupted {
    /// Simulated time of the stop [s].
    pub t: f64,
}

impl std::fmt::Display for Interrupted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "interrupted at t = {:.4} s; the recording up to then is kept",
            self.t
        )
    }
}

impl std::error::Error for Interrupted {}

/// The default bound on a run's time steps: a 33-minute run at 1 ms (`run --max-steps`, and
/// every run a validation suite generates).
pub const DEFAULT_MAX_STEPS: u64 = 2_000_000;

/// Runs the scenario, recording through `recorder`; `progress(n)` is called every n steps and
/// `stop()` every step: when it returns true the recording is finished and the run returns
/// [`Interrupted`]. The recording is finished on every way out, error or not.
pub fn run(
    resolved: &ResolvedScenario,
    urdf: &str,
    seed: u64,
    recorder: &mut dyn Recorder,
    progress: &dyn Fn(u64),
    stop: &dyn Fn() -> bool,
) -> anyhow::Result<RunSummary> {
    let tb = build(resolved, urdf)?;
    run_built(resolved, tb, seed, recorder, progress, stop)
}

/// [`run`] on a testbed already [`build`]t from `resolved` (the command line builds it, and
/// checks its stability, before it creates the recording).
pub fn run_built(
    resolved: &ResolvedScenario,
    mut tb: Testbed,
    seed: u64,
    recorder: &mut dyn Recorder,
    progress: &dyn Fn(u64),
    stop: &dyn Fn() -> bool,
) -> anyhow::Result<RunSummary> {
    let sc = &resolved.scenario;
    let hip = resolved.hip;
    let mut control = CarriageControl::new(resolved, &tb);
    let mut sensors = Sensors::new(&resolved.sensors, sc.dt_s, seed);
    let mut stats = StrokeStats::new(&tb);
    let mut estimator = resolved
        .estimator
        .clone()
        .map(|s| Estimator::new(s, EstimatorRig::of(resolved, &tb)));
    let steps = (sc.duration_s / sc.dt_s).round() as u64;
    // Building messages costs more than the physics; skip it when nothing is kept.
    let recording = recorder.enabled();
    let mut publish = Publisher::default();
    let start = Instant::now();
    let result = (|| -> anyhow::Result<()> {
        for k in 0..steps {
            control.apply(&mut tb);
            if stop() {
                return Err(Interrupted { t: tb.time }.into());
            }
            let phase = tb.gait();
            let w = tb.step();
            check_state(&tb, &sc.soil, stats.x_foot0)?;
            let r = sensors.sample(&tb, k, recording || estimator.is_some());
            stats.add(phase, &tb, &w, &r);
            if recording {
                publish.step(recorder, &tb, &w, &r)?;
            }
            if let Some((est, e)) = estimator
                .as_mut()
                .and_then(|est| est.update(&tb, &r).map(|e| (est, e)))
            {
                if recording {
                    publish.estimate(recorder, tb.time, est.spec(), &e)?;
                }
                stats.estimate = Some(e);
            }
            if k % 100 == 99 {
                progress(100);
            }
        }
        Ok(())
    })();
    let wall = start.elapsed().as_secs_f64();
    let finished = recorder.finish();
    result?;
    finished?;
    Ok(stats.summary(&tb, &control, hip.rate, wall))
}

/// The URDF with the scenario's foot ([`set_foot_shape`]): what the run simulates and attaches.
pub fn scenario_robot(resolved: &ResolvedScenario, urdf: &str) -> anyhow::Result<urdf_rs::Robot> {
    let mut robot = urdf_rs::read_from_string(urdf).context("reading URDF urdf/testbed.urdf")?;
    set_foot_shape(&mut robot, &resolved.contact.leg.foot);
    Ok(robot)
}

/// The testbed of a scenario, its carriage at the height that gives the foot its clearance
/// with the hip at its start angle.
pub fn build(resolved: &ResolvedScenario, urdf: &str) -> anyhow::Result<Testbed> {
    let source = "urdf/testbed.urdf";
    let robot = scenario_robot(resolved, urdf)?;
    let drop = foot_drop(source, &robot, resolved.hip.start)?;
    let cfg = resolved.testbed_config(drop + resolved.clearance);
    let tb = Testbed::new(Arc::new(TestbedModel::from_robot(source, &robot, cfg)?));
    check_stability(resolved, &tb)?;
    Ok(tb)
}

/// The leg servo's largest loop gain per step: it integrates the load error, and diverges at
/// 2 (k·g·dt); half that keeps it well damped.
const SERVO_LOOP_GAIN: f64 = 1.0;

/// Where rapier's semi-implicit (symplectic) Euler step lets an explicit spring of stiffness
/// K on a mass m diverge: K dt² / m = 4.
const EXPLICIT_SPRING_LIMIT: f64 = 4.0;

/// Checks, before the run, that the explicit parts of a step are stable at the scenario's dt,
/// naming the parameter that is not: the leg servo's loop gain k·g·dt and its largest step
/// g·load·dt (the spring and hip servo are rapier's implicit springs, stable at any gain), and
/// the soil's elastic column under the foot, applied before rapier moves it: K_e A dt² / m for
/// the body that carries the foot. The soil's damper is not bounded here: it only pushes (its
/// pull is clamped at the nodes' load), so an overshoot chatters instead of growing, and a
/// real divergence is caught every step ([`MAX_FOOT_SPEED`]).
fn check_stability(r: &ResolvedScenario, tb: &Testbed) -> anyhow::Result<()> {
    let dt = r.scenario.dt_s;
    let s = &r.spring;
    let bad = |field: &str, value: f64, what: String| -> anyhow::Result<()> {
        Err(crate::terramech::ParamError::new(field, value, what).into())
    };
    if let Some(load) = s.load_setpoint {
        let loop_gain = s.stiffness * s.servo_gain * dt;
        if loop_gain > SERVO_LOOP_GAIN {
            let most = SERVO_LOOP_GAIN / (s.stiffness * dt);
            let why = format!(
                "≤ {most:.3e} at leg.spring_n_m = {} and dt_s = {dt} (the servo's loop gain per step k·gain·dt is {loop_gain:.3e}; it diverges at 2)",
                s.stiffness
            );
            return bad("leg.servo_gain_m_n_s", s.servo_gain, why);
        }
        let reach = s.servo_gain * load * dt;
        if reach > MAX_SERVO_STEP {
            let why = format!(
                "≤ {:.3e} N at leg.servo_gain_m_n_s = {} and dt_s = {dt} (the servo would move the leg {reach:.3e} m in one step; allowed {MAX_SERVO_STEP} m)",
                MAX_SERVO_STEP / (s.servo_gain * dt),
                s.servo_gain
            );
            return bad("leg.load_n", load, why);
        }
    }
    let c = &r.contact;
    let foot = tb.model().link_id(names::FOOT).context("the URDF's foot")?;
    let mass = tb.model().body_mass(foot);
    let area = c.leg.foot.area();
    let per_modulus = area * dt * dt / mass;
    if c.elastic_modulus * per_modulus >= EXPLICIT_SPRING_LIMIT {
        let why = format!(
            "< {:.3e} Pa/m for this foot ({area:.3e} m², {mass:.3} kg carried) at dt_s = {dt} (K_e A dt² / m diverges at {EXPLICIT_SPRING_LIMIT} under rapier's symplectic Euler step; lower dt_s or the modulus)",
            EXPLICIT_SPRING_LIMIT / per_modulus
        );
        return bad("soil.elastic_modulus_pa_m", c.elastic_modulus, why);
    }
    Ok(())
}

/// A foot faster than this has diverged [m/s]: strokes run at centimetres per second, and a
/// free fall from the rig's height reaches 3 m/s on Earth.
const MAX_FOOT_SPEED: f64 = 10.0;

/// The largest move of the leg servo in one step [m]: a millimetre, against sinkages of
/// millimetres to centimetres.
const MAX_SERVO_STEP: f64 = 1e-3;

/// The carriage's control input: braked (or free) while the foot settles, then the scenario's
/// mode; a carriage driven by slip follows the stroke's speed.
///
/// The load servo keeps the foot at its height h below the hip (a flat stroke), so the foot
/// moves along the rails at Vt(θ) = h θ̇ / cos² θ; h is taken at release from the leg as it
/// stands (extended by the servo, sunk into the soil), as an operator would measure it. A
/// carriage driven by slip follows V = (1 − i) Vt(θ) through the whole stroke, so the slip is
/// i at every hip angle; the summary reports Vt at the vertical, h θ̇.
pub struct CarriageControl {
    mode: CarriageMode,
    slip: Option<f64>,
    release_s: f64,
    hip_rate: f64,
    /// The hip's height above the foot base [m], measured at release and at the start of
    /// each later push of a gait.
    height: f64,
    /// The gait cycle `height` was measured in.
    cycle: u32,
    released: bool,
    /// The carriage speed the summary reports [m/s], once released.
    speed: Option<f64>,
}

impl CarriageControl {
    /// The control of `resolved`'s carriage for the testbed `tb` built from it.
    pub fn new(resolved: &ResolvedScenario, tb: &Testbed) -> CarriageControl {
        CarriageControl {
            mode: resolved.mode,
            slip: resolved.slip,
            release_s: resolved.scenario.carriage.release_s,
            hip_rate: resolved.hip.rate,
            height: hip_to_foot(tb),
            cycle: 0,
            released: false,

            speed: None,
        }
    }

    /// Sets the carriage's mode for the coming step.
    pub fn apply(&mut self, tb: &mut Testbed) {
        if !self.released && tb.time >= self.release_s {
            self.height = hip_to_foot(tb);
            tb.set_carriage(self.mode);
            self.speed = match (self.mode, self.slip) {
                (CarriageMode::Driven { .. }, Some(i)) => Some((1.0 - i) * self.height * self.hip_rate),
                (CarriageMode::Driven { speed, .. }, None) => Some(speed),
                _ => None,
            };
            self.released = true;
        }
        if let (true, CarriageMode::Driven { max_force, .. }, Some(i), Some(g)) =
            (self.released, self.mode, self.slip, tb.gait())
        {
            // A gait's later pushes start from their own footprint: h is measured again.
            if g.cycle > self.cycle && g.phase == Phase::Push {
                self.height = hip_to_foot(tb);
                self.cycle = g.cycle;
            }
            // Only the push moves the carriage: it waits while a gait's foot returns.
            let rate = if g.phase == Phase::Push { g.hip_rate } else { 0.0 };
            let speed = (1.0 - i) * self.height * rate / g.hip_angle.cos().powi(2);
            tb.set_carriage(CarriageMode::Driven { speed, max_force });
        }
    }
}

/// The hip's height above the foot base [m].
fn hip_to_foot(tb: &Testbed) -> f64 {
    tb.hip_position().z - tb.foot_base_world().z
}

/// How close to an end stop a joint may come [m]: the run is stopped there, since a carriage
/// on its end stop or a leg at the end of its travel measures the rig, not the soil.
const END_STOP_MARGIN: f64 = 1e-4;

/// An error if the simulation went non-finite, the foot left the soil bin (its sides, or
/// down to its floor) or the rig reached an end stop; `x_foot0` is where the foot started
/// along the rails [m].
fn check_state(tb: &Testbed, bin: &SoilSection, x_foot0: f64) -> anyhow::Result<()> {
    let t = tb.time;
    if let Some(bad) = tb.non_finite_body() {
        bail!(
            "the simulation went non-finite at t = {t:.4} s in body '{bad}'; the recording up to then is kept"
        );
    }
    let speed = tb.foot_speed();
    if speed > MAX_FOOT_SPEED {
        bail!(
            "the simulation diverged at t = {t:.4} s: the foot moves at {speed:.3e} m/s (over \
             {MAX_FOOT_SPEED} m/s); an explicit element is unstable at dt_s = {}: lower dt_s, \
             soil.elastic_modulus_pa_m, soil.damping_pa_s_m or leg.servo_gain_m_n_s; the \
             recording up to then is kept",
            tb.config().dt
        );
    }
    let p = tb.foot_base_world();
    let x = p.x - x_foot0;

    if x.abs() > 0.5 * bin.bin_length_m || p.y.abs() > 0.5 * bin.bin_width_m || -p.z >= bin.bin_depth_m {
        bail!(
            "the foot left the soil bin at t = {t:.4} s (x {x:+.3} m from the start, y {:+.3} m, sinkage {:.3} m; \
             bin {} × {} × {} m); the recording up to then is kept",
            p.y,
            -p.z,
            bin.bin_length_m,
            bin.bin_width_m,
            bin.bin_depth_m
        );
    }
    if let Some((joint, q, [lo, hi])) = tb.at_end_stop(END_STOP_MARGIN) {
        let what = if joint == names::RAIL {
            "the carriage reached the end of its rails"
        } else {
            "the leg reached the end of its travel (the soil no longer carries the leg's load)"
        };
        bail!(
            "{what} at t = {t:.4} s: joint '{joint}' at {q:+.4} m, its travel [{lo:+.3}, {hi:+.3}] m \
             (urdf/testbed.urdf); foot sinkage {:.1} mm; the recording up to then is kept",
            -p.z * 1e3
        );
    }
    Ok(())
}

/// The run's statistics: ground truth during each push, and each stroke measured from the
/// sensors (encoder and motion capture at the start and end of its sweep).
struct StrokeStats {
    x0: f64,
    x_foot0: f64,
    max_sinkage: f64,
    peak_horizontal: f64,
    strokes: Vec<Stroke>,
    swing_contacts: u64,
    estimate: Option<Estimate>,
}

/// One push, as it is measured.
struct Stroke {
    cycle: u32,
    slip_sum: f64,
    slip_n: u64,
    max_sinkage: f64,
    peak_horizontal: f64,
    /// Carriage position at the push's first step [m].
    x0: f64,
    x1: f64,
    /// (t, encoder x, foot marker x − carriage marker x) at the sweep's first visible frame.
    start: Option<(f64, f64, f64)>,
    /// The same at its last, with the foot marker's sinkage.
    end: Option<(f64, f64, f64, f64)>,
}

impl Stroke {
    fn new(cycle: u32, x0: f64) -> Stroke {
        Stroke {
            cycle,
            slip_sum: 0.0,
            slip_n: 0,
            max_sinkage: 0.0,
            peak_horizontal: 0.0,
            x0,
            x1: x0,
            start: None,
            end: None,
        }
    }

    fn add(&mut self, tb: &Testbed, w: &SoilWrench, r: &Readings) {
        let t = tb.time;
        if w.contact.normal() > 0.0 {
            self.slip_sum += w.slip;
            self.slip_n += 1;
        }
        self.max_sinkage = self.max_sinkage.max(w.contact.sinkage);
        self.peak_horizontal = self.peak_horizontal.max(w.force.x.abs());
        self.x1 = tb.carriage_position();
        if let Some([c, f]) = r.mocap
            && let (Some(c), Some(f)) = (c.position, f.position)
        {
            let base = foot_base_from_marker(f, tb.foot_rotation());
            let rel = base.x - c.x;
            self.start.get_or_insert((t, r.encoder, rel));
            self.end = Some((t, r.encoder, rel, -base.z));
        }
    }

    /// The stroke's slip 1 − V/Vt from the sensors, and the foot's sinkage at its end.
    fn measured(&self) -> (Option<f64>, Option<f64>) {
        match (self.start, self.end) {
            (Some((t0, e0, r0)), Some((t1, e1, r1, z))) if t1 > t0 => {
                let v = (e1 - e0) / (t1 - t0);
                let vt = -(r1 - r0) / (t1 - t0);
                (Some(1.0 - v / vt), Some(z))
            }
            _ => (None, None),
        }
    }

    fn summary(&self) -> StrokeSummary {
        let (slip, sinkage) = self.measured();
        StrokeSummary {
            cycle: self.cycle,
            slip,
            sinkage_m: sinkage,
            mean_slip: self.slip_sum / (self.slip_n.max(1) as f64),
            max_sinkage_m: self.max_sinkage,
            peak_horizontal_n: self.peak_horizontal,
            carriage_travel_m: self.x1 - self.x0,
        }
    }
}

impl StrokeStats {
    fn new(tb: &Testbed) -> StrokeStats {
        StrokeStats {
            x0: tb.carriage_position(),
            x_foot0: tb.foot_base_world().x,
            max_sinkage: 0.0,
            peak_horizontal: 0.0,
            strokes: Vec::new(),
            swing_contacts: 0,
            estimate: None,
        }
    }

    /// Adds the step just taken, which `phase` commanded.
    fn add(&mut self, phase: Option<GaitState>, tb: &Testbed, w: &SoilWrench, r: &Readings) {
        self.max_sinkage = self.max_sinkage.max(w.contact.sinkage);
        self.peak_horizontal = self.peak_horizontal.max(w.force.x.abs());
        let touching = w.contact.nodes > 0 || w.contact.face_depth > 0.0;
        if touching && phase.is_some_and(|g| g.phase == Phase::Swing) {
            self.swing_contacts += 1;
        }
        let Some(g) = phase.filter(|g| g.phase == Phase::Push) else {
            return;
        };
        if self.strokes.last().is_none_or(|s| s.cycle != g.cycle) {
            self.strokes.push(Stroke::new(g.cycle, tb.carriage_position()));
        }
        if let Some(s) = self.strokes.last_mut() {
            s.add(tb, w, r);
        }
    }

    fn summary(&self, tb: &Testbed, control: &CarriageControl, hip_rate: f64, wall: f64) -> RunSummary {
        let strokes: Vec<StrokeSummary> = self.strokes.iter().map(Stroke::summary).collect();
        let (slip_sum, slip_n) = self
            .strokes
            .iter()
            .fold((0.0, 0), |(a, n), s| (a + s.slip_sum, n + s.slip_n));
        let first = strokes.first();
        RunSummary {
            simulated_s: tb.time,
            steps: tb.steps,
            wall_s: wall,
            real_time_factor: tb.time / wall.max(1e-9),
            mean_slip: if slip_n > 0 { slip_sum / slip_n as f64 } else { 0.0 },
            stroke_slip: first.and_then(|s| s.slip),
            max_sinkage_m: self.max_sinkage,
            stroke_sinkage_m: first.and_then(|s| s.sinkage_m),
            peak_horizontal_n: self.peak_horizontal,
            carriage_travel_m: tb.carriage_position() - self.x0,
            carriage_speed_m_s: control.speed,
            stroke_speed_m_s: control.height * hip_rate,
            strokes,
            swing_contact_steps: self.swing_contacts,
            estimate: self.estimate.clone(),
        }
    }
}

/// Builds each step's messages from the readings and hands them to the recorder, in one
/// reused buffer (each is recorded before the next is built).
#[derive(Default)]
struct Publisher {
    buf: Cdr,
}

impl Publisher {
    fn send<'a, M: Message<'a>>(&mut self, rec: &mut dyn Recorder, t: f64, msg: &M) -> anyhow::Result<()> {
        rec.record(M::TOPIC, t, msgs::encode(msg, &mut self.buf))
    }

    fn estimate(
        &mut self,
        rec: &mut dyn Recorder,
        t: f64,
        spec: &EstimatorSpec,
        e: &Estimate,
    ) -> anyhow::Result<()> {
        let msg = msgs::SoilEstimate {
            header: Header::new(t, SOIL_BIN_FRAME),
            names: ESTIMATED.to_vec(),
            values: e.values.to_vec(),
            sigmas: e.sigmas.to_vec(),
            identified: e.identified.to_vec(),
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
        };
        self.send(rec, t, &msg)
    }

    fn step(
        &mut self,
        rec: &mut dyn Recorder,
        tb: &Testbed,
        w: &SoilWrench,
        r: &Readings,
    ) -> anyhow::Result<()> {
        let t = tb.time;
        let header = |frame| Header::new(t, frame);
        if let Some(markers) = &r.mocap {
            let markers = markers.iter().map(|m| msgs::MocapMarker {
                name: m.name,
                occluded: m.position.is_none(),
                position_m: m.position.unwrap_or(DVec3::NAN),
            });
            let msg = msgs::MocapMarkers {
                header: header(SOIL_BIN_FRAME),
                markers: markers.collect(),
            };
            self.send(rec, t, &msg)?;
        }
        if let Some((force, torque)) = r.ft {
            let wrench = msgs::Wrench { force, torque };
            let msg = msgs::WrenchStamped {
                header: header(names::FT_SENSOR),
                wrench,
            };
            self.send(rec, t, &msg)?;
        }
        if let Some(c) = r.pot_compression {
            let spring = tb.config().spring;
            let msg = msgs::Potentiometer {
                header: header(names::LOWER_LEG),
                compression_m: c,
                load_n: spring.preload + spring.stiffness * c,
                setpoint_n: spring.load_setpoint.unwrap_or(f64::NAN),
            };
            self.send(rec, t, &msg)?;
        }
        if let Some(tow) = r.load_cell {
            let msg = msgs::LoadCell {
                header: header(SOIL_BIN_FRAME),
                tow_force_n: tow,
                bearing_friction_n: tb.load_cell().bearing,
            };
            self.send(rec, t, &msg)?;
        }
        let msg = msgs::Carriage {
            header: header(SOIL_BIN_FRAME),

            mode: tb.carriage_mode().name(),
            position_m: tb.carriage_position(),
            velocity_m_s: tb.carriage_velocity(),
            encoder_position_m: r.encoder,
        };
        self.send(rec, t, &msg)?;
        self.send(rec, t, &soil_contact_msg(header(names::FOOT), tb, w))?;
        let every = (HEIGHT_FIELD_PERIOD / tb.config().dt).round().max(1.0) as u64;
        if tb.steps % every == 0 {
            self.send(rec, t, &height_field_msg(header(SOIL_BIN_FRAME), tb))?;
        }
        if r.tf_due {
            let transforms = tb.link_poses().map(|(n, (p, q))| msgs::TransformStamped {
                header: header(SOIL_BIN_FRAME),
                child_frame_id: n,
                transform: msgs::Transform {
                    translation: p,
                    rotation: q,
                },
            });
            let msg = msgs::TfMessage {
                transforms: transforms.collect(),
            };
            self.send(rec, t, &msg)?;
        }
        Ok(())
    }
}

/// Simulated time between height-field messages [s]: footprints change at a stroke's pace.
const HEIGHT_FIELD_PERIOD: f64 = 0.1;

/// The nodes below the undisturbed surface, sorted by position (the field's storage order is
/// a hash map's, and a recording must not depend on it).
fn height_field_msg<'a>(header: Header<'a>, tb: &Testbed) -> msgs::SoilHeightField<'a> {
    let field = &tb.soil_state.field;
    let mut nodes: Vec<DVec3> = field
        .nodes()
        .filter(|(_, _, n)| n.plastic > 0.0)
        .map(|(x, y, n)| DVec3::new(x, y, -n.plastic))
        .collect();
    nodes.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    msgs::SoilHeightField {
        header,
        node_spacing_m: field.spacing(),
        nodes_m: nodes,
    }
}

fn soil_contact_msg<'a>(header: Header<'a>, tb: &Testbed, w: &SoilWrench) -> msgs::SoilContact<'a> {
    let c = &w.contact;
    let totals = &tb.soil_state.totals;
    msgs::SoilContact {
        header,
        sinkage_m: c.sinkage,
        plastic_sinkage_m: c.plastic_sinkage,
        slip: w.slip,
        shear_displacement_m: c.stance_shear_displacement,
        normal_n: c.normal(),
        horizontal_n: c.horizontal(),
        shear_ho_n: c.shear_ho,
        draught_fd_n: c.draught_fd,
        active_fa_n: c.active_fa,
        friction_ff_n: c.friction_ff,
        rake_rad: c.rake,
        face_depth_m: c.face_depth,
        pressure_centre_x_m: c.pressure_centre_x,
        contact_area_m2: c.contact_area,
        moment_y_n_m: c.moment.y,
        elastic_energy_j: c.elastic_energy,
        work_j: totals.work,
        dissipation_j: totals.dissipation,
        slack_j: totals.slack,
    }
}

/// Metadata for the recording: the soil, foot and run parameters.
pub fn metadata(resolved: &ResolvedScenario, seed: u64) -> BTreeMap<String, BTreeMap<String, String>> {
    let mut m = BTreeMap::new();
    let c = &resolved.contact;
    let soil = &c.soil;
    let pairs = |v: &[(&str, String)]| {
        v.iter()
            .map(|(k, x)| (k.to_string(), x.clone()))
            .collect::<BTreeMap<_, _>>()
    };
    m.insert(
        "run".into(),
        pairs(&[
            (
                "tool",
                concat!("testbed-sim ", env!("CARGO_PKG_VERSION")).to_string(),
            ),
            ("scenario", resolved.scenario.name.clone()),
            ("seed", seed.to_string()),
            ("dt_s", resolved.scenario.dt_s.to_string()),
            ("gravity_m_s2", c.gravity.to_string()),
            ("tilt_deg", resolved.scenario.soil.tilt_deg.to_string()),
            ("bin_length_m", resolved.scenario.soil.bin_length_m.to_string()),
            ("bin_width_m", resolved.scenario.soil.bin_width_m.to_string()),
            ("bin_depth_m", resolved.scenario.soil.bin_depth_m.to_string()),
        ]),
    );
    m.insert(
        "soil".into(),
        pairs(&[
            ("id", resolved.soil_id.clone()),
            ("cohesion_pa", soil.cohesion.to_string()),
            ("friction_angle_deg", soil.friction_angle.to_degrees().to_string()),
            ("bulk_density_kg_m3", soil.bulk_density.to_string()),
            ("kc", soil.k_c.to_string()),
            ("kphi", soil.k_phi.to_string()),
            ("n", soil.n.to_string()),
            ("shear_modulus_k_m", soil.shear_modulus_ref.to_string()),
            ("k_ref_plate_area_m2", soil.shear_ref_area.to_string()),
            (
                "soil_tool_friction_deg",
                soil.soil_tool_friction.to_degrees().to_string(),
            ),
            ("adhesion_pa", soil.adhesion.to_string()),
        ]),
    );
    let f = &c.leg.foot;
    m.insert(
        "foot".into(),
        pairs(&[
            ("vehicle", resolved.vehicle_id.clone().unwrap_or_default()),
            ("shape", f.name().to_string()),
            ("length_m", f.length().to_string()),
            ("width_m", f.width().to_string()),
            ("area_m2", f.area().to_string()),
            ("leg_width_m", c.leg.leg_width.to_string()),
            ("stepping_angle_deg", c.stepping_angle.to_degrees().to_string()),
        ]),
    );
    m
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::{SoilDb, VehicleDb};
    use crate::sim::scenario::Scenario;

    // The elastic bound sits at rapier's limit, K_e A dt² / m = 4 for the body that carries
    // SAFER-1's foot: a modulus 2 % under it builds, 2 % over it is refused by name.
    #[test]
    fn the_soil_stiffness_bound_sits_at_the_explicit_limit() {
        let text = include_str!("../../scenarios/braked_slope.toml");
        let urdf = include_str!("../../urdf/testbed.urdf");
        let mut r = Scenario::parse("braked_slope.toml", text)
            .unwrap()
            .resolve(&SoilDb::builtin(), &VehicleDb::builtin())
            .unwrap();
        let tb = build(&r, urdf).unwrap();
        let m = tb.model().body_mass(tb.model().link_id(names::FOOT).unwrap());
        let (a, dt) = (r.contact.leg.foot.area(), r.scenario.dt_s);
        let limit = EXPLICIT_SPRING_LIMIT * m / (a * dt * dt);
        r.contact.elastic_modulus = 0.98 * limit;
        assert!(build(&r, urdf).is_ok());
        r.contact.elastic_modulus = 1.02 * limit;
        let err = build(&r, urdf).err().unwrap().to_string();
        assert!(
            err.contains("soil.elastic_modulus_pa_m") && err.contains("diverges at 4"),
            "{err}"
        );
    }

    // The per-step check reports a diverging foot as a divergence, naming what to lower,
    // before it reaches the bin's walls (the pre-run bounds keep the shipped scenarios far
    // from it, so the foot is thrown here by hand).
    #[test]
    fn a_diverging_foot_is_reported_as_a_divergence() {
        let text = include_str!("../../scenarios/braked_slope.toml");
        let s = Scenario::parse("braked_slope.toml", text).unwrap();
        let r = s.resolve(&SoilDb::builtin(), &VehicleDb::builtin()).unwrap();
        let mut tb = build(&r, include_str!("../../urdf/testbed.urdf")).unwrap();
        for _ in 0..10 {
            tb.step();
        }
        let x0 = tb.foot_base_world().x;
        assert!(check_state(&tb, &r.scenario.soil, x0).is_ok());
        let foot = tb.model().link_id(names::FOOT).unwrap();
        let body = tb.model().link_body(foot);
        tb.world.bodies[body].set_linvel(rapier3d::prelude::Vector::new(0.0, 0.0, -50.0), true);
        let err = check_state(&tb, &r.scenario.soil, x0).unwrap_err().to_string();
        assert!(err.contains("the simulation diverged at t = 0.0100 s"), "{err}");
        assert!(err.contains("soil.elastic_modulus_pa_m"), "{err}");
    }
}
