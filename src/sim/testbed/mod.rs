//! The rapier world of the single-leg testbed, built from `urdf/testbed.urdf`.
//!
//! Every URDF link with a movable joint above it is a dynamic rigid body (the root is fixed)
//! with the URDF's inertial properties; links hung by fixed joints are welded onto their
//! parent's body, their inertials added to it, and keep their own frames. The movable joints,
//! with the URDF's axes and limits, form one rapier multibody rooted at the fixed frame
//! (reduced coordinates: the chain cannot drift apart). URDF `<dynamics friction>` is a
//! Coulomb friction force (a velocity motor held at zero speed whose force saturates at the
//! friction), `<dynamics damping>` the multibody's viscous damping of that degree of freedom
//! (integrated implicitly by rapier, which otherwise puts 0.1 on every angular one). The leg
//! spring and the hip servo are rapier's passive joint springs on their degrees of freedom.
//! There are no colliders: the only contact is the soil, applied as a wrench on the foot.
//!
//! The split follows MuJoCo's mjModel / mjData: a [`TestbedModel`] is built once from the
//! URDF and the configuration ([`build`]) and never changes during a run; a [`Testbed`] is one
//! run's state (the rapier sets, the soil's memory, the controllers, time) with a shared handle
//! to its model. Cloning a `Testbed` is a checkpoint; a second run from the same model parses
//! no URDF. Links and joints are addressed by [`LinkId`] and [`JointId`], looked up once.
//!
//! Frames: the world is the soil bin, Z normal to the soil surface (z = 0), X along the rails,
//! uphill when the bin is tilted. Tilting the bin by θ turns gravity to (−g sin θ, 0, −g cos θ).

mod build;
mod carriage;
mod gait;

use std::sync::Arc;

use anyhow::Context;
use rapier3d::prelude::*;

pub use build::{foot_base_offset, foot_drop, set_foot_shape};
use carriage::CarriageState;
pub use carriage::LoadCell;
pub use gait::{GaitCycle, GaitState, Phase, gait_at};

use super::math::{DQuat, DVec3, dquat, dvec, fvec};
use super::soil_contact::{self, ContactForce, ContactInput, ContactLaws, ContactModel, ContactState};

/// Names of the links and joints the simulator drives; the URDF must have them.
pub mod names {
    /// The fixed frame carrying the rails.
    pub const FRAME: &str = "frame";
    /// The carriage on the rails.
    pub const CARRIAGE: &str = "carriage";
    /// The foot.
    pub const FOOT: &str = "foot";
    /// Rail joint (prismatic X).
    pub const RAIL: &str = "rail";
    /// Hip joint (revolute Y).
    pub const HIP: &str = "hip";
    /// Leg spring joint (prismatic along the leg).
    pub const LEG_SPRING: &str = "leg_spring";
    /// The joint carrying the foot on the F/T sensor.
    pub const FOOT_MOUNT: &str = "foot_mount";
    /// The lower leg, below the spring (the potentiometer's frame).
    pub const LOWER_LEG: &str = "lower_leg";
    /// The link the hip turns.
    pub const HIP_LINK: &str = "hip_link";
    /// The F/T sensor link (the frame of its readings).
    pub const FT_SENSOR: &str = "ft_sensor";
}

/// How the carriage moves on its bearings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CarriageMode {
    /// Bearing friction only.
    Free,
    /// Driven at `speed` [m/s] along +X with a drive force limit `max_force` [N].
    Driven {
        /// Set speed [m/s].
        speed: f64,
        /// Drive force limit [N].
        max_force: f64,
    },
    /// A Coulomb brake of `force` [N]: holds until the demand exceeds it, then slips.
    Braked {
        /// Brake force [N].
        force: f64,
    },
}

impl CarriageMode {
    /// `free`, `driven` or `braked`, as recorded.
    pub fn name(&self) -> &'static str {
        match self {
            CarriageMode::Free => "free",
            CarriageMode::Driven { .. } => "driven",
            CarriageMode::Braked { .. } => "braked",
        }
    }
}

/// The sprung telescopic leg and its load servo.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegSpring {
    /// Spring constant k [N/m], > 0.
    pub stiffness: f64,
    /// Spring damping c [N·s/m], ≥ 0 (added to the URDF joint damping).
    pub damping: f64,
    /// Preload at zero compression [N], ≥ 0.
    pub preload: f64,
    /// Leg-load set-point of the servo [N]; `None` holds the spring's base fixed.
    pub load_setpoint: Option<f64>,
    /// Servo gain: base speed per newton of load error [m/(N·s)], ≥ 0.
    pub servo_gain: f64,
    /// What the servo holds at the set-point.
    pub servo_feedback: ServoFeedback,
}

/// The load the leg servo regulates (`[leg] servo_feedback` in a scenario).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ServoFeedback {
    /// The spring's axial load, from the potentiometer.
    #[default]
    Potentiometer,
    /// The vertical load on the soil: the F/T sensor's force turned into the bin frame plus
    /// the foot's weight. A tilted leg passes part of the horizontal thrust along its axis
    /// (F tan θ); this holds the soil's normal load instead.
    VerticalLoad,
}

/// The hip actuator: a position servo following a constant-rate sweep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HipProfile {
    /// Hip angle at t = 0 [rad] (0: leg vertical; positive swings the foot toward −X).
    pub start: f64,
    /// Sweep rate [rad/s] (the foot's stroke speed Vt ≈ rate × leg length).
    pub rate: f64,
    /// Last angle of the sweep [rad]; the hip holds there.
    pub end: f64,
    /// Time the hip holds at `start` before sweeping [s] (lets the foot settle under load).
    pub hold: f64,
    /// Servo stiffness [N·m/rad], > 0. It must be stiff against the soil: at the foot it is
    /// stiffness / L², and the soil's horizontal stiffness at the start of motion is about
    /// (Fd + Fa + Ff) / j_m.
    pub stiffness: f64,
    /// Servo damping [N·m·s/rad], ≥ 0.
    pub damping: f64,
}

impl HipProfile {
    /// When the sweep passes hip angle `angle` [rad] [s] (the hold, then the rate).
    pub fn time_at(&self, angle: f64) -> f64 {
        self.hold + (angle - self.start).abs() / self.rate
    }
}

/// Everything constant about one testbed run except the URDF.
///
/// The default is the mechanism alone: leg lifted 0.6 m clear of the bin, Earth gravity, a
/// free carriage, a 500 N/m spring without servo, the hip held at 0, no soil, dt = 1 ms.
#[derive(Debug, Clone, PartialEq)]
pub struct TestbedConfig {
    /// Height of the rail joint above the soil surface [m] (overrides the URDF origin z).
    pub carriage_height: f64,
    /// Bin tilt θ [rad], uphill along +X.
    pub tilt: f64,
    /// Gravity magnitude [m/s²].
    pub gravity: f64,
    /// Carriage mode at the start (a run may switch it: [`Testbed::set_carriage`]).
    pub carriage: CarriageMode,
    /// The leg spring and servo.
    pub spring: LegSpring,
    /// The hip sweep; `None` locks the hip at 0 (leg vertical).
    pub hip: Option<HipProfile>,
    /// The return stroke that repeats the sweep; `None`: one stroke (needs `hip`).
    pub gait: Option<GaitCycle>,
    /// The soil coupling; `None` runs without soil (tests of the mechanism alone).
    pub contact: Option<ContactModel>,
    /// Time step [s], > 0.
    pub dt: f64,
    /// PGS iterations of the constraint solver per step (one substep), ≥ 1.
    pub solver_iterations: usize,
    /// Keep every joint limit's constraint in the solver, as rapier has it by default, instead
    /// of only near the ends of travel (see `Testbed::arm_limits`). The results are the same
    /// to the bit; this is here so that a test can show it.
    pub limits_always_on: bool,
}

impl Default for TestbedConfig {
    fn default() -> Self {
        TestbedConfig {
            carriage_height: 0.6,
            tilt: 0.0,
            gravity: crate::terramech::gravity::EARTH,
            carriage: CarriageMode::Free,
            spring: LegSpring {
                stiffness: 500.0,
                damping: 2.0,
                preload: 0.0,
                load_setpoint: None,
                servo_gain: 0.0,
                servo_feedback: ServoFeedback::Potentiometer,
            },
            hip: None,
            gait: None,
            contact: None,
            dt: 1e-3,
            solver_iterations: 4,
            limits_always_on: false,
        }
    }
}

/// The soil's force on the foot and where it acts, this step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SoilWrench {
    /// The contact result (components, sinkage, energy).
    pub contact: ContactForce,
    /// Force in the world frame [N].
    pub force: DVec3,
    /// The point the force is applied at (the foot base centre) in the world frame [m].
    pub point: DVec3,
    /// The moment about `point` [N·m] (centre of pressure, face force's line of action).
    pub moment: DVec3,
    /// Slip ratio 1 − V/Vt from the foot's velocity over the bin and its stroke speed
    /// (diagnostic: the soil is not told it).
    pub slip: f64,
}

/// Gain [N·s/m] of the velocity motors that model Coulomb friction, the brake and the drive:
/// below saturation the motor is a viscous force of this gain, so a held carriage creeps at
/// F / gain (2 µm/s under 2 N). Rapier solves the motor implicitly, so a high gain is stable.
const COULOMB_GAIN: Real = 1e6;

/// How near an end of travel a joint limit is switched on, as a fraction of the travel (see
/// `Testbed::arm_limits`; any value ≥ 0 gives the same results, this one leaves room for
/// rounding).
const LIMIT_MARGIN: f64 = 0.05;

/// Hip servo gains used when no sweep is given (the hip is held at 0).
pub const DEFAULT_HIP_STIFFNESS: f64 = 2000.0;
/// See [`DEFAULT_HIP_STIFFNESS`].
pub const DEFAULT_HIP_DAMPING: f64 = 20.0;

/// A link of the model, looked up once by name ([`TestbedModel::link_id`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct LinkId(usize);

/// A joint of the model, looked up once by name ([`TestbedModel::joint_id`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct JointId(usize);

/// A URDF link: the rigid body that carries it, and where on that body it sits.
///
/// A link hung from its parent by a fixed joint is welded onto the parent's body (its mass
/// added with its offset) instead of getting a body of its own: a weld has no dynamics, and in
/// rapier's reduced coordinates every multibody link costs its share of the mass matrix and
/// the kinematics each step, with or without degrees of freedom.
#[derive(Debug, Clone, Copy)]
struct Link {
    body: RigidBodyHandle,
    /// The link frame's origin in the body's frame [m] (zero for the body's own link).
    offset: DVec3,
    /// The link's own mass from the URDF [kg].
    mass: f64,
    /// The link's own centre of mass in the body's frame [m].
    com: DVec3,
}

#[derive(Debug, Clone)]
struct JointInfo {
    /// The multibody joint; `None` for a fixed joint (the child is welded onto the parent).
    handle: Option<MultibodyJointHandle>,
    /// Revolute (true) or prismatic/fixed.
    revolute: bool,
    parent: RigidBodyHandle,
    child: RigidBodyHandle,
    /// The joint's axis, a unit vector in the parent body's frame.
    axis: DVec3,
    damping: f64,
    /// The URDF's lower and upper limits [m or rad]; `None` for a fixed joint.
    limits: Option<[f64; 2]>,
}

/// The links and joints the step loop reads every step.
#[derive(Debug, Clone, Copy)]
struct Named {
    carriage: LinkId,
    hip_link: LinkId,
    ft_sensor: LinkId,
    foot: LinkId,
    rail: JointId,
    hip: JointId,
    spring: JointId,
}

/// What never changes during a run: the links and joints from the URDF, the configuration,
/// the soil laws, and the world as built. Shared by every run made from it (see the module
/// docs).
pub struct TestbedModel {
    config: TestbedConfig,
    /// Every URDF link by name, sorted by name ([`LinkId`] indexes it).
    links: Vec<(String, Link)>,
    /// Every URDF joint by name, parent before child ([`JointId`] indexes it).
    joints: Vec<(String, JointInfo)>,
    named: Named,
    /// The bodies `step` applies forces to: the spring joint's (its preload) and the foot's.
    forced: Vec<RigidBodyHandle>,
    /// The soil laws prepared for this soil and foot.
    laws: Option<ContactLaws>,
    /// The foot base centre in the foot's body frame [m].
    foot_base: DVec3,
    /// Coulomb friction of the rail's bearings, from the URDF [N].
    bearing_friction: f64,
    /// Pre-sliding gains of the carriage's brake, drive and bearings (k [N/m], c [N·s/m]).
    carriage_gains: (f64, f64),
    /// The mass moving with the carriage [kg].
    moving_mass: f64,
    /// The world at t = 0: every run starts from a copy.
    initial: PhysicsWorld,
    /// The soil at t = 0.
    initial_soil: ContactState,
}

/// One run of the testbed: the state a step changes, and the model it runs on.
pub struct Testbed {
    model: Arc<TestbedModel>,
    /// The rapier world.
    pub world: PhysicsWorld,
    /// The soil's memory and the stance state.
    pub soil_state: ContactState,
    /// The carriage's mode now (the control input).
    carriage: CarriageMode,
    /// The brake's, drive's and bearings' state, and the forces they apply.
    carriage_state: CarriageState,
    /// Offset of the spring's base along the leg axis, moved by the load servo [m].
    spring_base: f64,
    /// Simulated time [s].
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// The last soil wrench applied.
    pub last_wrench: SoilWrench,
    /// The F/T sensor's last reading (force, torque) in its frame.
    ft_reading: (DVec3, DVec3),
}

/// A copy of a world's state. rapier's pipelines are workspaces, rebuilt on the next step,
/// so a fresh one continues the copy exactly as the original would (a test checks it).
fn copy_world(w: &PhysicsWorld) -> PhysicsWorld {
    PhysicsWorld {
        gravity: w.gravity,
        integration_parameters: w.integration_parameters,
        islands: w.islands.clone(),
        broad_phase: w.broad_phase.clone(),
        narrow_phase: w.narrow_phase.clone(),
        bodies: w.bodies.clone(),
        colliders: w.colliders.clone(),
        impulse_joints: w.impulse_joints.clone(),
        multibody_joints: w.multibody_joints.clone(),
        soft_bodies: w.soft_bodies.clone(),
        ..PhysicsWorld::default()
    }
}

impl Clone for Testbed {
    fn clone(&self) -> Testbed {
        Testbed {
            model: self.model.clone(),
            world: copy_world(&self.world),
            soil_state: self.soil_state.clone(),
            carriage: self.carriage,
            carriage_state: self.carriage_state,
            spring_base: self.spring_base,
            time: self.time,
            steps: self.steps,
            last_wrench: self.last_wrench,
            ft_reading: self.ft_reading,
        }
    }
}

/// The hip servo's stiffness [N·m/rad] and damping [N·m·s/rad]: the sweep's, or the
/// defaults that hold the hip at 0.
fn hip_gains(config: &TestbedConfig) -> (f64, f64) {
    config
        .hip
        .map_or((DEFAULT_HIP_STIFFNESS, DEFAULT_HIP_DAMPING), |h| {
            (h.stiffness, h.damping)
        })
}

/// The index of `name` in a list sorted by name.
fn find<T>(sorted: &[(String, T)], name: &str) -> Option<usize> {
    sorted.binary_search_by(|(n, _)| n.as_str().cmp(name)).ok()
}

/// A joint in the multibody (its coordinates, spring and parameters), to change it; `None`
/// for a welded (fixed) joint.
fn multibody_joint_mut<'w>(world: &'w mut PhysicsWorld, j: &JointInfo) -> Option<&'w mut MultibodyJoint> {
    let (mb, link) = world.multibody_joints.get_mut(j.handle?)?;
    Some(&mut mb.link_mut(link)?.joint)
}

/// Sets rapier's passive spring on a joint's degree of freedom: stiffness [N/m or N·m/rad]
/// and rest position [m or rad].
fn set_joint_spring(world: &mut PhysicsWorld, j: &JointInfo, axis: JointAxis, stiffness: f64, rest: f64) {
    if let Some(j) = multibody_joint_mut(world, j) {
        j.set_spring(axis as usize, stiffness as Real, rest as Real);
    }
}

impl TestbedModel {
    /// Builds the model from URDF text (named `source` in errors).
    pub fn from_urdf_str(source: &str, urdf: &str, config: TestbedConfig) -> anyhow::Result<TestbedModel> {
        let robot = urdf_rs::read_from_string(urdf).with_context(|| format!("reading URDF {source}"))?;
        TestbedModel::from_robot(source, &robot, config)
    }

    /// The configuration.
    pub fn config(&self) -> &TestbedConfig {
        &self.config
    }

    /// The link named `name`, if the URDF has it.
    pub fn link_id(&self, name: &str) -> Option<LinkId> {
        find(&self.links, name).map(LinkId)
    }

    /// The joint named `name`, if the URDF has it.
    pub fn joint_id(&self, name: &str) -> Option<JointId> {
        self.joints.iter().position(|(n, _)| n == name).map(JointId)
    }

    /// The names of the URDF links, sorted.
    pub fn link_names(&self) -> impl Iterator<Item = &str> {
        self.links.iter().map(|(n, _)| n.as_str())
    }

    /// A link's mass from the URDF [kg].
    pub fn link_mass(&self, link: LinkId) -> f64 {
        self.links[link.0].1.mass
    }

    /// The rigid body carrying a link (links welded by fixed joints share their parent's).
    pub fn link_body(&self, link: LinkId) -> RigidBodyHandle {
        self.links[link.0].1.body
    }

    /// The mass of the rigid body carrying a link: its links' URDF masses together [kg].
    pub fn body_mass(&self, link: LinkId) -> f64 {
        let body = self.link_body(link);
        self.links
            .iter()
            .filter(|(_, l)| l.body == body)
            .map(|(_, l)| l.mass)
            .sum()
    }
}

impl Testbed {
    /// A run from the model's initial state.
    pub fn new(model: Arc<TestbedModel>) -> Testbed {
        Testbed {
            world: copy_world(&model.initial),
            soil_state: model.initial_soil.clone(),
            carriage: model.config.carriage,
            carriage_state: CarriageState::default(),
            spring_base: 0.0,
            time: 0.0,
            steps: 0,
            last_wrench: SoilWrench::default(),
            ft_reading: (DVec3::ZERO, DVec3::ZERO),
            model,
        }
    }

    /// A model built from URDF text (named `source` in errors), and a run from its start.
    pub fn from_urdf_str(source: &str, urdf: &str, config: TestbedConfig) -> anyhow::Result<Testbed> {
        Ok(Testbed::new(Arc::new(TestbedModel::from_urdf_str(
            source, urdf, config,
        )?)))
    }

    /// The model this run steps.
    pub fn model(&self) -> &Arc<TestbedModel> {
        &self.model
    }

    /// The configuration.
    pub fn config(&self) -> &TestbedConfig {
        &self.model.config
    }

    /// The carriage's mode now.
    pub fn carriage_mode(&self) -> CarriageMode {
        self.carriage
    }

    fn link(&self, id: LinkId) -> Link {
        self.model.links[id.0].1
    }

    fn joint(&self, id: JointId) -> &JointInfo {
        &self.model.joints[id.0].1
    }

    /// A joint's coordinate, the multibody's own: the child's offset along the axis [m]
    /// (prismatic) or its rotation about it [rad] (revolute); 0 for a welded joint.
    pub fn joint_position(&self, id: JointId) -> f64 {
        let j = self.joint(id);
        self.multibody_dof(j).map_or(0.0, |(mb, link, axis)| {
            mb.link(link).map_or(0.0, |l| l.joint.coords()[axis] as f64)
        })
    }

    /// A joint's rate [m/s or rad/s], the multibody's generalized velocity; 0 for a welded
    /// joint.
    pub fn joint_velocity(&self, id: JointId) -> f64 {
        let j = self.joint(id);
        self.multibody_dof(j).map_or(0.0, |(mb, link, _)| {
            mb.link(link).map_or(0.0, |l| mb.joint_velocity(l)[0] as f64)
        })
    }

    /// A movable joint's multibody, its link there, and the index of its free axis in the
    /// joint's coordinates.
    fn multibody_dof(&self, j: &JointInfo) -> Option<(&Multibody, usize, usize)> {
        let (mb, link) = self.world.multibody_joints.get(j.handle?)?;
        let axis = if j.revolute {
            JointAxis::AngX
        } else {
            JointAxis::LinX
        };
        Some((mb, link, axis as usize))
    }

    /// The F/T sensor between leg and foot: the force and torque the foot exerts on the sensor,
    /// in the sensor frame [N, N·m], over the last step.
    ///
    /// Reduced coordinates have no joint reaction to read (and the foot is welded onto the
    /// leg's body), so the sensor is the foot's Newton–Euler balance: the foot pushes on the
    /// sensor with F = F_soil + m g − m a (m and the centre of mass the foot link's own, a from
    /// the change of that point's velocity over the step), and with the moment of those
    /// forces about the mounting point (the foot's own rotational inertia, I ω̇ of a 5 g
    /// part, is left out). The hanging-mass and pressed-foot tests check both ends.
    pub fn ft_sensor(&self) -> (DVec3, DVec3) {
        self.ft_reading
    }

    /// The foot's centre of mass [m] and its velocity [m/s], in the world frame.
    fn foot_com_motion(&self) -> (DVec3, DVec3) {
        let foot = self.link(self.model.named.foot);
        let body = &self.world.bodies[foot.body];
        let com = body.position().transform_point(fvec(foot.com));
        (dvec(com), dvec(body.velocity_at_point(com)))
    }

    fn update_ft_sensor(&mut self, wrench: &SoilWrench, com_velocity_before: DVec3) {
        let named = self.model.named;
        let m = self.link(named.foot).mass;
        let (com, v) = self.foot_com_motion();
        let g = dvec(self.world.gravity);
        let inertial = m * g - m * (v - com_velocity_before) / self.model.config.dt;
        let f = wrench.force + inertial;
        // Torques about the sensor frame's origin, as the sensor reports them.
        let (anchor, rotation) = self.link_world(self.link(named.ft_sensor));
        let t = (wrench.point - anchor).cross(wrench.force) + wrench.moment + (com - anchor).cross(inertial);
        let to_sensor = rotation.inverse();
        self.ft_reading = (to_sensor * f, to_sensor * t);
    }

    /// A link's origin [m] and rotation in the world frame.
    fn link_world(&self, link: Link) -> (DVec3, DQuat) {
        let b = &self.world.bodies[link.body];
        (
            dvec(b.position().transform_point(fvec(link.offset))),
            dquat(*b.rotation()),
        )
    }

    /// A link's origin in the world frame [m].
    pub fn link_position(&self, id: LinkId) -> DVec3 {
        self.link_world(self.link(id)).0
    }

    /// A link's pose in the world frame: origin [m] and unit quaternion (x, y, z, w).
    pub fn link_pose(&self, id: LinkId) -> (DVec3, DQuat) {
        self.link_world(self.link(id))
    }

    /// Every link's name and pose (as [`link_pose`](Self::link_pose)), sorted by name.
    pub fn link_poses(&self) -> impl Iterator<Item = (&str, (DVec3, DQuat))> {
        self.model
            .links
            .iter()
            .map(|(n, l)| (n.as_str(), self.link_world(*l)))
    }

    /// The links of the first body whose position or velocity is not finite, if any, joined
    /// with '+' (links welded by fixed joints share one body).
    pub fn non_finite_body(&self) -> Option<String> {
        let links = &self.model.links;
        let (_, bad) = links.iter().find(|(_, l)| {
            let b = &self.world.bodies[l.body];
            !(b.translation().is_finite()
                && b.linvel().is_finite()
                && b.angvel().is_finite()
                && b.rotation().is_finite())
        })?;
        let names: Vec<&str> = links
            .iter()
            .filter(|(_, l)| l.body == bad.body)
            .map(|(n, _)| n.as_str())
            .collect();
        Some(names.join("+"))
    }

    /// The first of the rig's end stops the state has reached: the rail joint at the end of
    /// the rails, or the leg spring's joint at the end of the leg's travel, within `margin`
    /// [m]. Returns the joint's name, its position [m] and its URDF limits [m].
    pub fn at_end_stop(&self, margin: f64) -> Option<(&'static str, f64, [f64; 2])> {
        let named = self.model.named;
        [(names::RAIL, named.rail), (names::LEG_SPRING, named.spring)]
            .into_iter()
            .find_map(|(name, id)| {
                let [lo, hi] = self.joint(id).limits?;
                let q = self.joint_position(id);
                (q <= lo + margin || q >= hi - margin).then_some((name, q, [lo, hi]))
            })
    }

    /// Carriage position along the rails [m].
    pub fn carriage_position(&self) -> f64 {
        self.joint_position(self.model.named.rail)
    }

    /// Carriage velocity along the rails [m/s].
    pub fn carriage_velocity(&self) -> f64 {
        self.joint_velocity(self.model.named.rail)
    }

    /// Spring compression [m]: how far the lower leg has been pushed back into the housing.
    pub fn leg_compression(&self) -> f64 {
        self.spring_base - self.joint_position(self.model.named.spring)
    }

    /// Leg load as the potentiometer gives it: preload + k × compression [N].
    pub fn potentiometer_load(&self) -> f64 {
        let spring = &self.model.config.spring;
        spring.preload + spring.stiffness * self.leg_compression()
    }

    /// Vertical load of the foot on the soil from the F/T sensor [N]: the sensor's force in
    /// the bin frame (z up) plus the foot's weight along the bin's normal.
    pub fn vertical_load(&self) -> f64 {
        let (f, _) = self.ft_sensor();
        let named = self.model.named;
        let (_, rotation) = self.link_world(self.link(named.ft_sensor));
        let c = &self.model.config;
        (rotation * f).z + self.link(named.foot).mass * c.gravity * c.tilt.cos()
    }

    /// The mass of the foot link below the F/T sensor [kg].
    pub fn foot_mass(&self) -> f64 {
        self.link(self.model.named.foot).mass
    }

    /// The F/T sensor's orientation in the world frame (the leg's kinematics).
    pub fn ft_sensor_rotation(&self) -> DQuat {
        self.link_world(self.link(self.model.named.ft_sensor)).1
    }

    /// The foot's orientation in the world frame.
    pub fn foot_rotation(&self) -> DQuat {
        self.link_world(self.link(self.model.named.foot)).1
    }

    /// The foot base centre in the world frame [m].
    pub fn foot_base_world(&self) -> DVec3 {
        let foot = &self.world.bodies[self.link(self.model.named.foot).body];
        dvec(foot.position().transform_point(fvec(self.model.foot_base)))
    }

    /// The foot base's speed in the world frame [m/s].
    pub fn foot_speed(&self) -> f64 {
        let body = &self.world.bodies[self.link(self.model.named.foot).body];
        let p = fvec(self.foot_base_world());
        dvec(body.velocity_at_point(p)).length()
    }

    /// The carriage link's origin in the world frame [m] (its mocap marker).
    pub fn carriage_origin(&self) -> DVec3 {
        self.link_position(self.model.named.carriage)
    }

    /// The hip link's origin in the world frame [m].
    pub fn hip_position(&self) -> DVec3 {
        self.link_position(self.model.named.hip_link)
    }

    /// Switches the carriage mode (e.g. braked while the foot settles, then driven). A new
    /// kind of mode starts held where the carriage stands; a new speed or limit of the same
    /// kind keeps the drive's set-point.
    pub fn set_carriage(&mut self, mode: CarriageMode) {
        if std::mem::discriminant(&mode) != std::mem::discriminant(&self.carriage) {
            let cell = self.carriage_state.load_cell;
            self.carriage_state = CarriageState::at(self.carriage_position());
            self.carriage_state.load_cell = cell;
        }
        self.carriage = mode;
    }

    /// The carriage's load cell and bearing friction over the last step [N, along +X].
    pub fn load_cell(&self) -> LoadCell {
        self.carriage_state.load_cell
    }

    /// The moving assembly's momentum along the rails [kg·m/s], from the links' masses and
    /// their centres' velocities (for the momentum balance).
    pub fn rail_momentum(&self) -> f64 {
        self.model
            .links
            .iter()
            .filter(|(_, l)| self.world.bodies[l.body].is_dynamic())
            .map(|(_, l)| {
                let b = &self.world.bodies[l.body];
                let com = b.position().transform_point(fvec(l.com));
                l.mass * dvec(b.velocity_at_point(com)).x
            })
            .sum()
    }

    /// The stiffness of the carriage's pre-sliding spring [N/m]: a held carriage deflects
    /// by the force on it over this.
    pub fn presliding_stiffness(&self) -> f64 {
        self.model.carriage_gains.0
    }

    /// The mass moving with the carriage [kg].
    pub fn moving_mass(&self) -> f64 {
        self.model.moving_mass
    }

    /// Foot velocity along the rails relative to the carriage [m/s] (minus the stroke speed Vt).
    pub fn foot_stroke_velocity(&self) -> f64 {
        let p = self.foot_base_world();
        let named = self.model.named;
        let v = dvec(self.world.bodies[self.link(named.foot).body].velocity_at_point(fvec(p)));
        v.x - dvec(self.world.bodies[self.link(named.carriage).body].linvel()).x
    }

    /// The hip servo's target now: angle [rad] and rate [rad/s] along the schedule.
    pub fn hip_target(&self) -> (f64, f64) {
        self.gait().map_or((0.0, 0.0), |g| (g.hip_angle, g.hip_rate))
    }

    /// Where the stroke schedule is now (`None` without a hip sweep).
    pub fn gait(&self) -> Option<GaitState> {
        let c = &self.model.config;
        Some(gait_at(c.hip.as_ref()?, c.gait.as_ref(), self.time))
    }

    /// One step: servo and actuators, the soil wrench on the foot, then the rapier step.
    pub fn step(&mut self) -> SoilWrench {
        self.leg_servo();
        self.hip_servo();
        self.apply_preload();
        self.carriage_forces();
        let wrench = self.soil_wrench();
        let foot = self.link(self.model.named.foot).body;
        let body = &mut self.world.bodies[foot];
        body.add_force_at_point(fvec(wrench.force), fvec(wrench.point), false);
        body.add_torque(fvec(wrench.moment), false);
        self.last_wrench = wrench;
        let (_, com_velocity) = self.foot_com_motion();
        self.arm_limits();
        self.world.step();
        self.update_ft_sensor(&wrench, com_velocity);
        self.time += self.model.config.dt;
        self.steps += 1;
        wrench
    }

    /// Leg load servo: moves the spring's base until the potentiometer (or the vertical load)
    /// reads the set-point, and the spring's rest position with it.
    ///
    /// While the hip sweeps it also feeds forward the leg length that keeps the foot at its
    /// height, ℓ = h / cos θ (dℓ/dt = ℓ tan θ θ̇): without it the foot's arc (13 mm over 16°)
    /// loads the soil by ℓ tan θ θ̇ / gain, 0.9 N at 0.2 rad/s, and the soil keeps the extra
    /// sinkage. The spring is rapier's passive joint spring, F = −k (x − x_ref), integrated
    /// implicitly (k dt² on the multibody's mass matrix), its damping the DoF's (set at
    /// build): no constraint row.
    fn leg_servo(&mut self) {
        let c = &self.model.config;
        let Some(set) = c.spring.load_setpoint else {
            return;
        };
        let load = match c.spring.servo_feedback {
            ServoFeedback::Potentiometer => self.potentiometer_load(),
            ServoFeedback::VerticalLoad => self.vertical_load(),
        };
        let mut rate = self.servo_rate(set, load);
        if let Some(g) = self.gait() {
            let (angle, hip_rate) = (g.hip_angle, g.hip_rate);
            let (h, f) = (self.hip_position(), self.foot_base_world());
            let length = ((h.x - f.x).powi(2) + (h.z - f.z).powi(2)).sqrt();
            rate += length * angle.tan() * hip_rate;
        }
        self.spring_base += rate * c.dt;
        let spring = &self.model.joints[self.model.named.spring.0].1;
        set_joint_spring(
            &mut self.world,
            spring,
            JointAxis::LinX,
            c.spring.stiffness,
            self.spring_base,
        );
    }

    /// The load servo's base speed [m/s] before the feed-forward: load control on the soil;
    /// in a gait's return the lift at its speed, the base held through the swing, and the
    /// placing descent at the lift speed until the load reaches half the set-point (touch-down:
    /// from there the load control takes the foot in without the descent's overshoot).
    fn servo_rate(&self, set: f64, load: f64) -> f64 {
        let c = &self.model.config;
        let regulate = c.spring.servo_gain * (set - load);
        let (Some(g), Some(gait)) = (self.gait(), c.gait) else {
            return regulate;
        };
        match g.phase {
            Phase::Lift => -gait.lift_speed,
            Phase::Swing => 0.0,
            Phase::Place if load < 0.5 * set => gait.lift_speed,
            _ => regulate,
        }
    }

    /// Hip actuator: a stiff position servo along the sweep, τ = k (θt − θ) + c (ωt − ω)
    /// (absolute gains, N·m/rad, not scaled by the leg's small inertia). With no sweep the hip
    /// is held at 0 with the default gains. It is rapier's passive joint spring with the
    /// servo's c as the DoF's damping (set at build), both integrated implicitly and neither a
    /// constraint; the c ωt term moves the spring's rest angle by (c / k) ωt, since
    /// k (θt − θ) + c ωt = k (θt + c ωt / k − θ).
    fn hip_servo(&mut self) {
        let (angle, rate) = self.hip_target();
        let (k, c) = hip_gains(&self.model.config);
        let rest = angle + c / k * rate;
        let hip = &self.model.joints[self.model.named.hip.0].1;
        set_joint_spring(&mut self.world, hip, JointAxis::AngX, k, rest);
    }

    /// Clears last step's user forces and applies the spring preload: a constant force along
    /// the leg, equal and opposite on the two bodies of the spring joint.
    fn apply_preload(&mut self) {
        // User forces persist in rapier until reset: clear them on the bodies that take them
        // (the same every step; touching a body marks it changed for rapier), then accumulate.
        for &h in &self.model.forced {
            let b = &mut self.world.bodies[h];
            b.reset_forces(false);
            b.reset_torques(false);
        }
        let preload = self.model.config.spring.preload;
        if preload == 0.0 {
            return;
        }
        let info = self.joint(self.model.named.spring);
        let a = dquat(*self.world.bodies[info.parent].rotation()) * info.axis;
        let (child, parent) = (info.child, info.parent);
        for (body, sign) in [(child, 1.0), (parent, -1.0)] {
            // (not the fixed frame: a mutable touch would mark it changed, for nothing)
            if self.world.bodies[body].is_dynamic() {
                self.world.bodies[body].add_force(fvec(sign * preload * a), false);
            }
        }
    }

    /// The brake, drive and bearing friction on the carriage, along the rails.
    fn carriage_forces(&mut self) {
        let (x, v) = (self.carriage_position(), self.carriage_velocity());
        let m = &*self.model;
        let f = self.carriage_state.forces(
            self.carriage,
            m.bearing_friction,
            m.carriage_gains,
            x,
            v,
            m.config.dt,
        );
        let body = m.links[m.named.carriage.0].1.body;
        self.world.bodies[body].add_force(fvec(DVec3::X * f.total()), false);
    }

    /// Switches each joint limit on only near an end of travel.
    ///
    /// Rapier builds a limit's constraint row every step: an LU solve against the multibody's
    /// mass matrix, and the row in every PGS iteration. But the row can only push when the
    /// joint is already past the limit at the start of the step (its impulse is bounded to
    /// [0, 0] otherwise), and the limit only caps the joint motor's target speed at the speed
    /// that reaches it within the step. Farther than a step at that speed plus
    /// `LIMIT_MARGIN` of the travel from both ends, the row is a no-op: leaving it out changes
    /// no result by a bit (a test compares runs with the limits always on). On braked_slope
    /// no joint comes near a limit, and the rail's motor is the step's only row.
    fn arm_limits(&mut self) {
        let (dt, always) = (self.model.config.dt, self.model.config.limits_always_on);
        for (_, info) in &self.model.joints {
            let Some([lo, hi]) = info.limits else {
                continue;
            };
            let (axis, mask) = match info.revolute {
                true => (JointAxis::AngX, JointAxesMask::ANG_X),
                false => (JointAxis::LinX, JointAxesMask::LIN_X),
            };
            let Some(joint) = multibody_joint_mut(&mut self.world, info) else {
                continue;
            };
            // The coordinate rapier itself tests against the limit.
            let q = joint.coords()[axis as usize] as f64;
            let reach = joint.data.motors[axis as usize].target_vel.abs() as f64 * dt;
            let margin = LIMIT_MARGIN * (hi - lo) + reach;
            let near = always || q < lo + margin || q > hi - margin;
            joint.data.limit_axes.set(mask, near);
        }
    }

    fn soil_wrench(&mut self) -> SoilWrench {
        // Field borrows, not `&self` methods, past this point: the model is read while the
        // soil state is written.
        let model = &*self.model;
        let Some(laws) = &model.laws else {
            return SoilWrench::default();
        };
        let named = model.named;
        let foot_link = model.links[named.foot.0].1;
        let foot = &self.world.bodies[foot_link.body];
        let base = dvec(foot.position().transform_point(fvec(model.foot_base)));
        let hip = &self.world.bodies[model.links[named.hip_link.0].1.body];
        let hip_at = dvec(
            hip.position()
                .transform_point(fvec(model.links[named.hip_link.0].1.offset)),
        );
        let input = ContactInput {
            base,
            rotation: dquat(*foot.rotation()),
            leg_axis: (hip_at - base).normalize_or(DVec3::Z),
            dt: model.config.dt,
        };
        let c = soil_contact::step(laws, &mut self.soil_state, &input);
        let v = dvec(foot.velocity_at_point(fvec(base))).x;
        let stroke = v - dvec(self.world.bodies[model.links[named.carriage.0].1.body].linvel()).x;
        SoilWrench {
            contact: c,
            force: c.force,
            point: base,
            moment: c.moment,
            slip: if stroke.abs() > 1e-9 {
                (v / stroke).clamp(0.0, 1.0)
            } else {
                0.0
            },
        }
    }
}
