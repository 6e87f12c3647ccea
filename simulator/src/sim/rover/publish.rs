//! A rover run's messages ([`crate::sim::msgs::rover`]), built from the run after a step and
//! handed to the recorder, in one reused buffer: every `every` steps the links' poses, the
//! joints, the feet, the tether and the status; the footprints every
//! [`HEIGHT_FIELD_PERIOD`] of simulated time.

use crate::sim::cdr::Cdr;
use crate::sim::math::DVec3;
use crate::sim::msgs::rover::{self as m, topic};
use crate::sim::msgs::{self, Header, Message, SOIL_BIN_FRAME};
use crate::sim::record::Recorder;
use crate::sim::run::{HEIGHT_FIELD_PERIOD, height_field_msg};

use super::config::Floor;
use super::urdf::leg_name;
use super::{RoverModel, RoverRun};

/// Builds and records a rover run's messages.
pub struct RoverPublisher {
    buf: Cdr,
    every: u64,
    height_every: u64,
    joints: Vec<String>,
    feet: Vec<String>,
}

impl RoverPublisher {
    /// A publisher recording every `every` steps (≥ 1).
    pub fn new(model: &RoverModel, every: u64) -> RoverPublisher {
        let legs = model.rover.legs();
        let leg = |i| leg_name(legs, i);
        let joints = (0..legs).flat_map(|i| ["coxa", "femur", "tibia"].map(|j| format!("{}_{j}", leg(i))));
        let dt = model.config().dt;
        RoverPublisher {
            buf: Cdr::new(),
            every: every.max(1),
            height_every: (HEIGHT_FIELD_PERIOD / dt).round().max(1.0) as u64,
            joints: joints.collect(),
            feet: (0..legs).map(|i| format!("{}_foot", leg(i))).collect(),
        }
    }

    /// Records what is due after the run's last step.
    pub fn step(&mut self, rec: &mut dyn Recorder, run: &RoverRun) -> anyhow::Result<()> {
        let t = run.time;
        if run.steps % self.height_every == 0 && matches!(run.model().config().floor, Floor::Soil(_)) {
            let msg = height_field_msg(Header::new(t, SOIL_BIN_FRAME), &run.soil.field);
            rec.record(topic::HEIGHT_FIELD, t, msgs::encode(&msg, &mut self.buf))?;
        }
        if run.steps % self.every != 0 {
            return Ok(());
        }
        send(&mut self.buf, rec, t, &tf(run))?;
        let legs = run.feet.len();
        let states: Vec<_> = (0..legs).flat_map(|i| run.joint_states(i)).collect();
        let joints = m::JointState {
            header: Header::new(t, ""),
            name: self.joints.iter().map(String::as_str).collect(),
            position: states.iter().map(|s| s.0).collect(),
            velocity: states.iter().map(|s| s.1).collect(),
            effort: Vec::new(),
        };
        send(&mut self.buf, rec, t, &joints)?;
        let feet = feet(run, &self.feet);
        send(&mut self.buf, rec, t, &feet)?;
        let tether = m::TetherLoadCell {
            header: Header::new(t, SOIL_BIN_FRAME),
            pull_n: run.tether,
            fraction_of_weight: run.tether / run.weight(),
        };
        send(&mut self.buf, rec, t, &tether)?;
        send(&mut self.buf, rec, t, &status(run))
    }
}

fn send<'a, M: Message<'a>>(buf: &mut Cdr, rec: &mut dyn Recorder, t: f64, msg: &M) -> anyhow::Result<()> {
    rec.record(M::TOPIC, t, msgs::encode(msg, buf))
}

/// Every link's pose in the bin.
fn tf(run: &RoverRun) -> msgs::TfMessage<'_> {
    let header = Header::new(run.time, SOIL_BIN_FRAME);
    let transforms = run.link_poses().map(|(name, (p, q))| msgs::TransformStamped {
        header: header.clone(),
        child_frame_id: name,
        transform: msgs::Transform {
            translation: p,
            rotation: q,
        },
    });
    msgs::TfMessage {
        transforms: transforms.collect(),
    }
}

/// Whether the run is walking (past its standing time, at a speed).
fn walking(run: &RoverRun) -> bool {
    let c = run.model().config();
    c.speed > 0.0 && run.time > c.stand
}

/// Every foot, leg order.
fn feet<'a>(run: &RoverRun, names: &'a [String]) -> m::RoverFeet<'a> {
    let threshold = run.load_threshold();
    let speed = run.model().config().speed;
    let feet = run.feet.iter().enumerate().map(|(i, f)| {
        let velocity = run.foot_velocity(i);
        let loaded = f.loaded(threshold);
        let c = &f.contact;
        m::RoverFoot {
            name: &names[i],
            planned_stance: f.planned_stance,
            loaded,
            position_m: f.position,
            velocity_m_s: velocity,
            force_n: f.force,
            sinkage_m: f.sinkage,
            shear_ho_n: c.shear_ho,
            draught_fd_n: c.draught_fd,
            active_fa_n: c.active_fa,
            friction_ff_n: c.friction_ff,
            rake_rad: c.rake,
            face_depth_m: c.face_depth,
            stance_slip: if loaded && f.planned_stance && walking(run) {
                -velocity.x / speed
            } else {
                f64::NAN
            },
        }
    });
    m::RoverFeet {
        header: Header::new(run.time, SOIL_BIN_FRAME),
        equal_share_n: run.equal_share(),
        feet: feet.collect(),
    }
}

/// The body and the gait.
fn status(run: &RoverRun) -> m::RoverStatus<'static> {
    let model = run.model();
    let c = model.config();
    let threshold = run.load_threshold();
    let (p, _) = run.body_pose();
    let v: DVec3 = run.body_velocity();
    let [yaw, pitch, roll] = run.body_attitude();
    let count = |n: u64| n.min(u32::MAX as u64) as u32;
    m::RoverStatus {
        header: Header::new(run.time, SOIL_BIN_FRAME),
        gait: c.gait.name(),
        phase: model.phase(run.time),
        planned_stance: run.feet.iter().filter(|f| f.planned_stance).count() as u32,
        loaded_feet: run.feet.iter().filter(|f| f.loaded(threshold)).count() as u32,
        stability_margin_m: run.stability_margin(threshold),
        body_touches: run.body_touches(),
        body_velocity_m_s: v,
        slip: if walking(run) {
            1.0 - v.x / c.speed
        } else {
            f64::NAN
        },
        body_height_m: p.z,
        yaw_rad: yaw,
        pitch_rad: pitch,
        roll_rad: roll,
        saturated_joint_steps: count(run.saturated),
        clamped_targets: count(run.clamped),
        unreachable_targets: count(run.unreachable),
    }
}
