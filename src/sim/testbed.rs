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
//! Frames: the world is the soil bin, Z normal to the soil surface (z = 0), X along the rails,
//! uphill when the bin is tilted. Tilting the bin by θ turns gravity to (−g sin θ, 0, −g cos θ).

use std::collections::HashMap;

use anyhow::{Context, bail};
use rapier3d::prelude::*;

use super::math::{cross, to_f64, to_glam};
use super::soil_contact::{self, ContactForce, ContactInput, ContactModel, ContactState};
use crate::terramech::LegModel;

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

/// The load the leg servo regulates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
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

/// Everything constant about one testbed run except the URDF.
#[derive(Debug, Clone, PartialEq)]
pub struct TestbedConfig {
    /// Height of the rail joint above the soil surface [m] (overrides the URDF origin z).
    pub carriage_height: f64,
    /// Bin tilt θ [rad], uphill along +X.
    pub tilt: f64,
    /// Gravity magnitude [m/s²].
    pub gravity: f64,
    /// Carriage mode.
    pub carriage: CarriageMode,
    /// The leg spring and servo.
    pub spring: LegSpring,
    /// The hip sweep; `None` locks the hip at 0 (leg vertical).
    pub hip: Option<HipProfile>,
    /// The soil coupling; `None` runs without soil (tests of the mechanism alone).
    pub contact: Option<ContactModel>,
    /// Time step [s], > 0.
    pub dt: f64,
    /// PGS iterations of the constraint solver per step (one substep), ≥ 1.
    pub solver_iterations: usize,
}

/// The soil's force on the foot and where it acts, this step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SoilWrench {
    /// The contact result (components, sinkage, slip).
    pub contact: ContactForce,
    /// Force in the world frame [N].
    pub force: [f64; 3],
    /// Point of application (foot base centre) in the world frame [m].
    pub point: [f64; 3],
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
    offset: [f64; 3],
    /// The link's own mass from the URDF [kg].
    mass: f64,
    /// The link's own centre of mass in the body's frame [m].
    com: [f64; 3],
}

struct JointInfo {
    /// The multibody joint; `None` for a fixed joint (the child is welded onto the parent).
    handle: Option<MultibodyJointHandle>,
    /// Revolute (true) or prismatic/fixed.
    revolute: bool,
    parent: RigidBodyHandle,
    child: RigidBodyHandle,
    axis: [f64; 3],
    /// The joint frame's origin in the parent body's frame [m].
    anchor: [f64; 3],
    damping: f64,
    /// The URDF's lower and upper limits [m or rad]; `None` for a fixed joint.
    limits: Option<[f64; 2]>,
}

/// The links and joints the step loop reads every step, looked up once.
struct Named {
    carriage: Link,
    hip_link: Link,
    ft_sensor: Link,
    foot: Link,
    rail: usize,
    hip: usize,
    spring: usize,
}

/// A testbed world in progress: the rapier sets, the soil state and the controllers' state.
pub struct Testbed {
    /// The rapier world.
    pub world: PhysicsWorld,
    /// Every URDF link by name, sorted by name.
    links: Vec<(String, Link)>,
    /// Every URDF joint by name.
    joints: Vec<(String, JointInfo)>,
    named: Named,
    /// The bodies `step` applies forces to: the spring joint's (its preload) and the foot's.
    forced: Vec<RigidBodyHandle>,
    config: TestbedConfig,
    /// The analytic laws prepared for this soil and foot (the horizontal soil force).
    laws: Option<LegModel>,
    /// The soil's memory and the stance state.
    pub soil_state: ContactState,
    /// Offset of the spring's base along the leg axis, moved by the load servo [m].
    spring_base: f64,
    /// The foot base centre in the foot's body frame [m].
    foot_base: [f64; 3],
    /// Simulated time [s].
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// The last soil wrench applied.
    pub last_wrench: SoilWrench,
    /// Coulomb friction of the rail's bearings, from the URDF [N].
    bearing_friction: f64,
    /// The F/T sensor's last reading (force, torque) in its frame.
    ft_reading: ([f64; 3], [f64; 3]),
    /// Keep every joint limit switched on (see `arm_limits`); for the test that the switching
    /// changes nothing.
    always_limit: bool,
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

fn vec3(v: &urdf_rs::Vec3) -> [f64; 3] {
    [v.0[0], v.0[1], v.0[2]]
}

/// A pose as recorded: origin [m] and unit quaternion (x, y, z, w).
fn pose((origin, q): ([f64; 3], Rotation)) -> ([f64; 3], [f64; 4]) {
    (origin, [q.x as f64, q.y as f64, q.z as f64, q.w as f64])
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// Refuses what the testbed does not model: rotated inertial or joint frames, products of
/// inertia, non-positive masses, joint types other than prismatic, revolute and fixed.
fn check_supported(source: &str, robot: &urdf_rs::Robot) -> anyhow::Result<()> {
    for link in &robot.links {
        let i = &link.inertial;
        if vec3(&i.origin.rpy) != [0.0; 3]
            || i.inertia.ixy != 0.0
            || i.inertia.ixz != 0.0
            || i.inertia.iyz != 0.0
        {
            bail!(
                "{source}: link '{}': only axis-aligned diagonal inertia is supported",
                link.name
            );
        }
        if !i.mass.value.is_finite() || i.mass.value <= 0.0 {
            bail!(
                "{source}: link '{}': mass = {} must be > 0",
                link.name,
                i.mass.value
            );
        }
    }
    for j in &robot.joints {
        if vec3(&j.origin.rpy) != [0.0; 3] {
            bail!(
                "{source}: joint '{}': rotated joint origins are not supported yet",
                j.name
            );
        }
        if !matches!(
            j.joint_type,
            urdf_rs::JointType::Prismatic | urdf_rs::JointType::Revolute | urdf_rs::JointType::Fixed
        ) {
            bail!(
                "{source}: joint '{}' has type {:?}: the testbed uses prismatic, revolute and fixed",
                j.name,
                j.joint_type
            );
        }
    }
    Ok(())
}

/// Where a link sits at zero joint positions, and which body carries it.
#[derive(Debug, Clone, Copy)]
struct Placement<'a> {
    /// The link origin in the world [m].
    position: [f64; 3],
    /// The link whose body carries this one: itself, or the nearest ancestor it is welded to
    /// by fixed joints.
    carrier: &'a str,
    /// The link origin in the carrier's frame [m].
    offset: [f64; 3],
}

/// Walks the joint tree from the root (which must be the frame): every link's placement, and
/// the joints parent before child. `origin_of` gives a joint's origin in its parent's frame.
fn place_links<'a>(
    source: &str,
    robot: &'a urdf_rs::Robot,
    origin_of: &dyn Fn(&urdf_rs::Joint) -> [f64; 3],
) -> anyhow::Result<(&'a str, HashMap<&'a str, Placement<'a>>, Vec<&'a urdf_rs::Joint>)> {
    let child_of: HashMap<&str, &urdf_rs::Joint> =
        robot.joints.iter().map(|j| (j.child.link.as_str(), j)).collect();
    let root = robot
        .links
        .iter()
        .find(|l| !child_of.contains_key(l.name.as_str()))
        .context("the URDF has no root link")?;
    if root.name != names::FRAME {
        bail!(
            "{source}: the root link is '{}': the testbed expects '{}'",
            root.name,
            names::FRAME
        );
    }
    let root = root.name.as_str();
    let mut placed = HashMap::new();
    placed.insert(
        root,
        Placement {
            position: [0.0; 3],
            carrier: root,
            offset: [0.0; 3],
        },
    );
    let mut order = Vec::new();
    let mut pending: Vec<&urdf_rs::Joint> = robot.joints.iter().collect();
    while !pending.is_empty() {
        let before = pending.len();
        pending.retain(|j| {
            let Some(&parent) = placed.get(j.parent.link.as_str()) else {
                return true;
            };
            let o = origin_of(j);
            let position = add(parent.position, o);
            let child = j.child.link.as_str();
            let placement = match j.joint_type {
                urdf_rs::JointType::Fixed => Placement {
                    position,
                    carrier: parent.carrier,
                    offset: add(parent.offset, o),
                },
                _ => Placement {
                    position,
                    carrier: child,
                    offset: [0.0; 3],
                },
            };
            placed.insert(child, placement);
            order.push(*j);
            false
        });
        if pending.len() == before {
            bail!(
                "{source}: joints {:?} do not connect to the root",
                pending.iter().map(|j| &j.name).collect::<Vec<_>>()
            );
        }
    }
    Ok((root, placed, order))
}

impl Testbed {
    /// Builds the world from URDF text (named `source` in errors).
    pub fn from_urdf_str(source: &str, urdf: &str, config: TestbedConfig) -> anyhow::Result<Testbed> {
        let robot = urdf_rs::read_from_string(urdf).with_context(|| format!("reading URDF {source}"))?;
        Testbed::from_robot(source, &robot, config)
    }

    /// Builds the world from a parsed URDF.
    pub fn from_robot(
        source: &str,
        robot: &urdf_rs::Robot,
        config: TestbedConfig,
    ) -> anyhow::Result<Testbed> {
        let laws = match &config.contact {
            Some(c) => {
                c.validate()?;
                Some(c.laws()?)
            }
            None => None,
        };
        // The hip servo and the leg spring are passive joint springs (see `step`): a stiffness
        // of 0 would leave the servo's c ωt term and the spring's preload with nowhere to go.
        let (hip_k, _) = hip_gains(&config);
        if !(hip_k > 0.0 && config.spring.stiffness > 0.0) {
            bail!(
                "hip stiffness = {hip_k} N·m/rad, leg spring stiffness = {} N/m: both must be > 0",
                config.spring.stiffness
            );
        }
        let mut world = PhysicsWorld::new();
        let (s, c) = (config.tilt.sin(), config.tilt.cos());
        world.gravity = to_glam([-config.gravity * s, 0.0, -config.gravity * c]);
        world.integration_parameters.dt = config.dt as Real;
        // One substep per step, and `solver_iterations` PGS iterations inside it: the brake
        // and drive motor and any limit in reach act on one multibody and converge together (at 4, a
        // braked carriage under 2 N creeps at the motor's F / gain = 2 µm/s; with one PGS
        // iteration per substep it crept at 54 µm/s even with 4 substeps, at a quarter of
        // the speed).
        world.integration_parameters.num_solver_iterations = 1;
        world.integration_parameters.num_internal_pgs_iterations = config.solver_iterations.max(1);
        // No colliders, so nothing for CCD to do (0 also skips its per-body bookkeeping); and no
        // stabilization pass: reduced coordinates have no joint drift to correct, and the
        // limits' velocity constraints still act in the PGS iterations.
        world.integration_parameters.max_ccd_substeps = 0;
        world.integration_parameters.num_internal_stabilization_iterations = 0;

        check_supported(source, robot)?;
        let origin_of = |j: &urdf_rs::Joint| {
            let mut o = vec3(&j.origin.xyz);
            if j.name == names::RAIL {
                o[2] = config.carriage_height;
            }
            o
        };

        let (root, placed, order) = place_links(source, robot, &origin_of)?;

        // One body per carrying link, with the summed mass properties of the links it carries
        // (the URDF inertials: diagonal tensors about each link's centre of mass).
        let mut carried: HashMap<&str, MassProperties> = HashMap::new();
        for link in &robot.links {
            let Placement { carrier, offset, .. } = placed[link.name.as_str()];
            let i = &link.inertial;
            let props = MassProperties::new(
                to_glam(add(offset, vec3(&i.origin.xyz))),
                i.mass.value as Real,
                to_glam([i.inertia.ixx, i.inertia.iyy, i.inertia.izz]),
            );
            carried
                .entry(carrier)
                .and_modify(|m| *m += props)
                .or_insert(props);
        }
        let mut body_of: HashMap<&str, RigidBodyHandle> = HashMap::new();
        for link in &robot.links {
            let name = link.name.as_str();
            let Some(props) = carried.get(name) else {
                continue;
            };
            let builder = if name == root {
                RigidBodyBuilder::fixed()
            } else {
                RigidBodyBuilder::dynamic()
            };
            let body = builder
                .translation(to_glam(placed[name].position))
                .additional_mass_properties(*props)
                .can_sleep(false)
                .build();
            body_of.insert(name, world.bodies.insert(body));
        }
        let mut links: Vec<(String, Link)> = robot
            .links
            .iter()
            .map(|link| {
                let Placement { carrier, offset, .. } = placed[link.name.as_str()];
                let link_info = Link {
                    body: body_of[carrier],
                    offset,
                    mass: link.inertial.mass.value,
                    com: add(offset, vec3(&link.inertial.origin.xyz)),
                };
                (link.name.clone(), link_info)
            })
            .collect();
        links.sort_by(|a, b| a.0.cmp(&b.0));
        let link = |name: &str| -> anyhow::Result<Link> {
            links
                .iter()
                .find(|(n, _)| n == name)
                .map(|(_, l)| *l)
                .with_context(|| format!("{source}: the testbed needs a link named '{name}'"))
        };

        // Joints, parent before child. Movable ones form one multibody rooted at the fixed
        // frame: reduced coordinates (Featherstone), so each joint is exact by construction
        // and costs no constraint iterations; only motors and limits are solved. (Impulse
        // joints with 4 iterations ran the braked-slope scenario at 13× real time.)
        let mut joints = Vec::new();
        for j in order {
            let (parent, child) = (link(&j.parent.link)?, link(&j.child.link)?);
            let anchor = add(parent.offset, origin_of(j));
            let axis = vec3(&j.axis.xyz);
            let (lo, hi) = (j.limit.lower as Real, j.limit.upper as Real);
            let friction = j.dynamics.as_ref().map_or(0.0, |d| d.friction);
            let damping = j.dynamics.as_ref().map_or(0.0, |d| d.damping);
            let data: Option<GenericJoint> = match j.joint_type {
                urdf_rs::JointType::Prismatic => {
                    let mut b = PrismaticJointBuilder::new(to_glam(axis).normalize())
                        .local_anchor1(to_glam(anchor))
                        .local_anchor2(Vector::ZERO)
                        .limits([lo, hi])
                        .motor_model(MotorModel::ForceBased);
                    if friction > 0.0 {
                        b = b
                            .motor_velocity(0.0, COULOMB_GAIN)
                            .motor_max_force(friction as Real);
                    }
                    Some(b.build().into())
                }
                urdf_rs::JointType::Revolute => Some(
                    RevoluteJointBuilder::new(to_glam(axis).normalize())
                        .local_anchor1(to_glam(anchor))
                        .local_anchor2(Vector::ZERO)
                        .limits([lo, hi])
                        .build()
                        .into(),
                ),
                _ => None, // fixed: welded above
            };
            let handle = match data {
                Some(data) => Some(
                    world
                        .multibody_joints
                        .insert(parent.body, child.body, data, true)
                        .with_context(|| format!("{source}: joint '{}' closes a loop", j.name))?,
                ),
                None => None,
            };
            joints.push((
                j.name.clone(),
                JointInfo {
                    handle,
                    revolute: matches!(j.joint_type, urdf_rs::JointType::Revolute),
                    parent: parent.body,
                    child: child.body,
                    axis,
                    anchor,
                    damping,
                    limits: handle.map(|_| [j.limit.lower, j.limit.upper]),
                },
            ));
        }
        // URDF joint damping as the multibody's per-DoF damping: a generalized force −c q̇ that
        // rapier integrates implicitly. This also replaces rapier's own default of 0.1 on
        // every angular DoF, which the URDF does not have. The leg spring's and the hip's DoFs
        // also carry the spring's and the hip servo's own damping (see `step`).
        for (name, info) in &joints {
            let Some((mb, id)) = info.handle.and_then(|h| world.multibody_joints.get_mut(h)) else {
                continue;
            };
            let dof = mb.link(id).map(|l| l.assembly_id());
            if let Some(dof) = dof {
                let servo = match name.as_str() {
                    names::LEG_SPRING => config.spring.damping,
                    names::HIP => hip_gains(&config).1,
                    _ => 0.0,
                };
                mb.damping_mut()[dof] = (info.damping + servo) as Real;
            }
        }
        let joint = |name: &str| -> anyhow::Result<usize> {
            joints
                .iter()
                .position(|(n, _)| n == name)
                .with_context(|| format!("{source}: the testbed needs a joint named '{name}'"))
        };
        joint(names::FOOT_MOUNT)?;
        let named = Named {
            carriage: link(names::CARRIAGE)?,
            hip_link: link(names::HIP_LINK)?,
            ft_sensor: link(names::FT_SENSOR)?,
            foot: link(names::FOOT)?,
            rail: joint(names::RAIL)?,
            hip: joint(names::HIP)?,
            spring: joint(names::LEG_SPRING)?,
        };
        // The hip starts at its sweep's start angle (the foot's clearance in `run` is for this
        // pose). A multibody places its links from its joint coordinates (zero when inserted):
        // set the hip's and run the forward kinematics once.
        let hip_angle = config.hip.map_or(0.0, |h| h.start);
        if hip_angle != 0.0
            && let Some(handle) = joints[named.hip].1.handle
            && let Some((mb, link)) = world.multibody_joints.get_mut(handle)
        {
            if let Some(l) = mb.link_mut(link) {
                l.joint.apply_displacement(&[hip_angle as Real]);
            }
            mb.forward_kinematics(&world.bodies, false);
            mb.update_rigid_bodies(&mut world.bodies, true);
        }

        // The foot's base: the lowest point of its first visual box or cylinder.
        let foot_link = robot
            .links
            .iter()
            .find(|l| l.name == names::FOOT)
            .expect("checked above");
        let foot_base = match foot_link.visual.first() {
            Some(v) => {
                let o = vec3(&v.origin.xyz);
                let half_height = match &v.geometry {
                    urdf_rs::Geometry::Box { size } => 0.5 * size.0[2],
                    urdf_rs::Geometry::Cylinder { length, .. } => 0.5 * length,
                    urdf_rs::Geometry::Sphere { radius } => *radius,
                    _ => 0.0,
                };
                [o[0], o[1], o[2] - half_height]
            }
            None => [0.0; 3],
        };

        let mut forced: Vec<RigidBodyHandle> = Vec::new();
        let spring = &joints[named.spring].1;
        for h in [spring.parent, spring.child, named.foot.body] {
            if world.bodies[h].is_dynamic() && !forced.contains(&h) {
                forced.push(h);
            }
        }
        let mut tb = Testbed {
            forced,
            world,
            foot_base: add(named.foot.offset, foot_base),
            links,
            joints,
            named,
            config,
            laws,
            soil_state: ContactState::default(),
            spring_base: 0.0,
            time: 0.0,
            steps: 0,
            last_wrench: SoilWrench::default(),
            always_limit: false,
            bearing_friction: robot
                .joints
                .iter()
                .find(|j| j.name == names::RAIL)
                .and_then(|j| j.dynamics.as_ref())
                .map_or(0.0, |d| d.friction),
            ft_reading: ([0.0; 3], [0.0; 3]),
        };
        if let Some(c) = &tb.config.contact {
            tb.soil_state.trench.cell = c.trench_cell;
        }
        tb.apply_carriage_mode();
        tb.apply_spring();
        Ok(tb)
    }

    /// The configuration.
    pub fn config(&self) -> &TestbedConfig {
        &self.config
    }

    fn link(&self, name: &str) -> Link {
        match self.links.binary_search_by(|(n, _)| n.as_str().cmp(name)) {
            Ok(k) => self.links[k].1,
            Err(_) => panic!("the testbed has no link named '{name}'"),
        }
    }

    fn joint(&self, name: &str) -> &JointInfo {
        &self
            .joints
            .iter()
            .find(|(n, _)| n == name)
            .unwrap_or_else(|| panic!("the testbed has no joint named '{name}'"))
            .1
    }

    /// The names of the URDF links, sorted.
    pub fn link_names(&self) -> impl Iterator<Item = &str> {
        self.links.iter().map(|(n, _)| n.as_str())
    }

    /// The rigid body carrying a link (links welded by fixed joints share their parent's).
    pub fn link_body(&self, name: &str) -> Option<RigidBodyHandle> {
        let k = self.links.binary_search_by(|(n, _)| n.as_str().cmp(name)).ok()?;
        Some(self.links[k].1.body)
    }

    /// Position of a joint's coordinate: the child's offset from its anchor along the axis [m]
    /// (prismatic) or the rotation about the axis [rad] (revolute, small angles exact).
    pub fn joint_position(&self, name: &str) -> f64 {
        self.joint_position_of(self.joint(name))
    }

    fn joint_position_of(&self, j: &JointInfo) -> f64 {
        let (p, c) = (&self.world.bodies[j.parent], &self.world.bodies[j.child]);
        match j.revolute {
            true => {
                // revolute about the (unit) axis: angle of the child's rotation relative to the parent
                let rel = p.rotation().inverse() * *c.rotation();
                let (axis, angle) = rel.to_axis_angle();
                let a = to_f64(axis);
                angle as f64 * (a[0] * j.axis[0] + a[1] * j.axis[1] + a[2] * j.axis[2])
            }
            false => {
                let anchor = p.position().transform_point(to_glam(j.anchor));
                let d = to_f64(c.translation() - anchor);
                let axis_w = to_f64(p.rotation() * to_glam(j.axis).normalize());
                d[0] * axis_w[0] + d[1] * axis_w[1] + d[2] * axis_w[2]
            }
        }
    }

    /// Rate of change of a prismatic joint coordinate [m/s].
    pub fn joint_velocity(&self, name: &str) -> f64 {
        self.joint_velocity_of(self.joint(name))
    }

    fn joint_velocity_of(&self, j: &JointInfo) -> f64 {
        let (p, c) = (&self.world.bodies[j.parent], &self.world.bodies[j.child]);
        let axis_w = to_f64(p.rotation() * to_glam(j.axis).normalize());
        let dv = to_f64(c.linvel() - p.linvel());
        dv[0] * axis_w[0] + dv[1] * axis_w[1] + dv[2] * axis_w[2]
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
    pub fn ft_sensor(&self) -> ([f64; 3], [f64; 3]) {
        self.ft_reading
    }

    /// The foot's centre of mass [m] and its velocity [m/s], in the world frame.
    fn foot_com_motion(&self) -> ([f64; 3], [f64; 3]) {
        let foot = self.named.foot;
        let body = &self.world.bodies[foot.body];
        let com = body.position().transform_point(to_glam(foot.com));
        (to_f64(com), to_f64(body.velocity_at_point(com)))
    }

    fn update_ft_sensor(&mut self, wrench: &SoilWrench, com_velocity_before: [f64; 3]) {
        let m = self.named.foot.mass;
        let (com, v) = self.foot_com_motion();
        let g = to_f64(self.world.gravity);
        let dt = self.config.dt;
        let inertial: [f64; 3] = std::array::from_fn(|k| m * g[k] - m * (v[k] - com_velocity_before[k]) / dt);
        let f: [f64; 3] = std::array::from_fn(|k| wrench.force[k] + inertial[k]);
        // The mount is the foot link's origin (the fixed joint's frame).
        let anchor = self.link_world(self.named.foot).0;
        let arm = |p: [f64; 3]| [p[0] - anchor[0], p[1] - anchor[1], p[2] - anchor[2]];
        let (t1, t2) = (cross(arm(wrench.point), wrench.force), cross(arm(com), inertial));
        let t: [f64; 3] = std::array::from_fn(|k| t1[k] + t2[k]);
        let to_sensor = self.world.bodies[self.named.ft_sensor.body].rotation().inverse();
        self.ft_reading = (to_f64(to_sensor * to_glam(f)), to_f64(to_sensor * to_glam(t)));
    }

    /// Keeps every joint limit's constraint in the solver, as rapier has it by default,
    /// instead of only near the ends of travel. The results are the same to the bit; this is
    /// here so that a test can show it.
    pub fn keep_limits_always_on(&mut self) {
        self.always_limit = true;
    }

    /// A joint in the multibody (its coordinates, spring and parameters), to change it;
    /// `None` for a welded (fixed) joint.
    fn multibody_joint_mut(&mut self, joint: usize) -> Option<&mut MultibodyJoint> {
        let handle = self.joints[joint].1.handle?;
        let (mb, link) = self.world.multibody_joints.get_mut(handle)?;
        Some(&mut mb.link_mut(link)?.joint)
    }

    /// A joint's parameters (motors, limits) in the multibody, to change them.
    fn joint_data_mut(&mut self, joint: usize) -> Option<&mut GenericJoint> {
        self.multibody_joint_mut(joint).map(|j| &mut j.data)
    }

    /// A link's origin [m] and rotation in the world frame.
    fn link_world(&self, link: Link) -> ([f64; 3], Rotation) {
        let b = &self.world.bodies[link.body];
        (
            to_f64(b.position().transform_point(to_glam(link.offset))),
            *b.rotation(),
        )
    }

    /// A link's origin in the world frame [m].
    pub fn body_position(&self, name: &str) -> [f64; 3] {
        self.link_world(self.link(name)).0
    }

    /// A link's pose in the world frame: origin [m] and unit quaternion (x, y, z, w).
    pub fn body_pose(&self, name: &str) -> ([f64; 3], [f64; 4]) {
        pose(self.link_world(self.link(name)))
    }

    /// Every link's name and pose (as [`body_pose`](Self::body_pose)), sorted by name.
    pub fn link_poses(&self) -> impl Iterator<Item = (&str, ([f64; 3], [f64; 4]))> {
        self.links
            .iter()
            .map(|(n, l)| (n.as_str(), pose(self.link_world(*l))))
    }

    /// The links of the first body whose position or velocity is not finite, if any, joined
    /// with '+' (links welded by fixed joints share one body).
    pub fn non_finite_body(&self) -> Option<String> {
        let (_, bad) = self.links.iter().find(|(_, l)| {
            let b = &self.world.bodies[l.body];
            !(b.translation().is_finite()
                && b.linvel().is_finite()
                && b.angvel().is_finite()
                && b.rotation().is_finite())
        })?;
        let names: Vec<&str> = self
            .links
            .iter()
            .filter(|(_, l)| l.body == bad.body)
            .map(|(n, _)| n.as_str())
            .collect();
        Some(names.join("+"))
    }

    /// A link's mass from the URDF [kg].
    pub fn link_mass(&self, name: &str) -> f64 {
        self.link(name).mass
    }

    /// Carriage position along the rails [m].
    pub fn carriage_position(&self) -> f64 {
        self.joint_position_of(&self.joints[self.named.rail].1)
    }

    /// Carriage velocity along the rails [m/s].
    pub fn carriage_velocity(&self) -> f64 {
        self.joint_velocity_of(&self.joints[self.named.rail].1)
    }

    /// Spring compression [m]: how far the lower leg has been pushed back into the housing.
    pub fn leg_compression(&self) -> f64 {
        self.spring_base - self.joint_position_of(&self.joints[self.named.spring].1)
    }

    /// Leg load as the potentiometer gives it: preload + k × compression [N].
    pub fn potentiometer_load(&self) -> f64 {
        self.config.spring.preload + self.config.spring.stiffness * self.leg_compression()
    }

    /// Vertical load of the foot on the soil from the F/T sensor [N]: the sensor's force in
    /// the bin frame (z up) plus the foot's weight along the bin's normal.
    pub fn vertical_load(&self) -> f64 {
        let (f, _) = self.ft_sensor();
        let (_, rotation) = self.link_world(self.named.ft_sensor);
        let world = to_f64(rotation * to_glam(f));
        world[2] + self.named.foot.mass * self.config.gravity * self.config.tilt.cos()
    }

    /// The foot base centre in the world frame [m].
    pub fn foot_base_world(&self) -> [f64; 3] {
        let foot = &self.world.bodies[self.named.foot.body];
        to_f64(foot.position().transform_point(to_glam(self.foot_base)))
    }

    /// The carriage link's origin in the world frame [m] (its mocap marker).
    pub fn carriage_origin(&self) -> [f64; 3] {
        self.link_world(self.named.carriage).0
    }

    /// Switches the carriage mode (e.g. braked while the foot settles, then driven).
    pub fn set_carriage(&mut self, mode: CarriageMode) {
        self.config.carriage = mode;
        self.apply_carriage_mode();
    }

    /// Foot velocity along the rails relative to the carriage [m/s] (minus the stroke speed Vt).
    pub fn foot_stroke_velocity(&self) -> f64 {
        let p = self.foot_base_world();
        let v = to_f64(self.world.bodies[self.named.foot.body].velocity_at_point(to_glam(p)));
        v[0] - to_f64(self.world.bodies[self.named.carriage.body].linvel())[0]
    }

    fn apply_carriage_mode(&mut self) {
        let bearing = self.bearing_friction;
        let (target, force) = match self.config.carriage {
            CarriageMode::Free => (0.0, bearing),
            CarriageMode::Driven { speed, max_force } => (speed, max_force),
            CarriageMode::Braked { force } => (0.0, force + bearing),
        };
        let Some(data) = self.joint_data_mut(self.named.rail) else {
            return;
        };
        data.set_motor_model(JointAxis::LinX, MotorModel::ForceBased);
        data.set_motor_velocity(JointAxis::LinX, target as Real, COULOMB_GAIN);
        data.set_motor_max_force(JointAxis::LinX, force as Real);
    }

    /// Moves the leg spring's rest position to the servo's base.
    ///
    /// The spring is rapier's passive joint spring, F = −k (x − x_ref), integrated implicitly
    /// in the multibody's dynamics (k dt² on its mass matrix), and its damping c is the
    /// multibody's damping of that DoF (set at build). Neither is a constraint: a force-based
    /// position motor gave the same spring-damper as a row that the PGS iterations solve
    /// together with the brake and the hip servo. The preload is a constant force at the same
    /// joint, added in `step`.
    fn apply_spring(&mut self) {
        let (k, base) = (self.config.spring.stiffness, self.spring_base);
        self.set_joint_spring(self.named.spring, JointAxis::LinX, k, base);
    }

    /// Sets rapier's passive spring on a joint's degree of freedom: stiffness [N/m or
    /// N·m/rad] and rest position [m or rad].
    fn set_joint_spring(&mut self, joint: usize, axis: JointAxis, stiffness: f64, rest: f64) {
        if let Some(j) = self.multibody_joint_mut(joint) {
            j.set_spring(axis as usize, stiffness as Real, rest as Real);
        }
    }

    /// The hip servo's target now: angle [rad] and rate [rad/s] along the sweep.
    pub fn hip_target(&self) -> (f64, f64) {
        match self.config.hip {
            None => (0.0, 0.0),
            Some(h) if self.time < h.hold => (h.start, 0.0),
            Some(h) => {
                let a = h.start + h.rate * (self.time - h.hold);
                let done = if h.rate >= 0.0 { a >= h.end } else { a <= h.end };
                if done { (h.end, 0.0) } else { (a, h.rate) }
            }
        }
    }

    /// One step: servo and actuators, the soil wrench on the foot, then the rapier step.
    pub fn step(&mut self) -> SoilWrench {
        let dt = self.config.dt;

        // Leg load servo: move the spring's base until the potentiometer reads the set-point.
        // While the hip sweeps, it also feeds forward the leg length that keeps the foot at
        // its height, ℓ = h / cos θ (dℓ/dt = ℓ tan θ θ̇): without it the foot's arc (13 mm over
        // 16°) loads the soil by ℓ tan θ θ̇ / gain, 0.9 N at 0.2 rad/s, and the soil keeps
        // the extra sinkage.
        if let Some(set) = self.config.spring.load_setpoint {
            let err = set
                - match self.config.spring.servo_feedback {
                    ServoFeedback::Potentiometer => self.potentiometer_load(),
                    ServoFeedback::VerticalLoad => self.vertical_load(),
                };
            let mut rate = self.config.spring.servo_gain * err;
            if self.config.hip.is_some() {
                let (angle, hip_rate) = self.hip_target();
                let (h, f) = (self.link_world(self.named.hip_link).0, self.foot_base_world());
                let length = ((h[0] - f[0]).powi(2) + (h[2] - f[2]).powi(2)).sqrt();
                rate += length * angle.tan() * hip_rate;
            }
            self.spring_base += rate * dt;
            self.apply_spring();
        }
        // Hip actuator: a stiff position servo along the sweep, τ = k (θt − θ) + c (ωt − ω)
        // (absolute gains, N·m/rad, not scaled by the leg's small inertia). With no sweep the
        // hip is held at 0 with the default gains. It is rapier's passive joint spring with
        // the servo's c as the DoF's damping (set at build), both integrated implicitly and
        // neither a constraint; the c ωt term moves the spring's rest angle by (c / k) ωt,
        // since k (θt − θ) + c ωt = k (θt + c ωt / k − θ).
        let (angle, rate) = self.hip_target();
        let (k, c) = hip_gains(&self.config);
        let rest = angle + c / k * rate;
        self.set_joint_spring(self.named.hip, JointAxis::AngX, k, rest);

        // User forces persist in rapier until reset: clear them on the bodies that take them
        // (the same every step; touching a body marks it changed for rapier), then accumulate.
        for k in 0..self.forced.len() {
            let b = &mut self.world.bodies[self.forced[k]];
            b.reset_forces(false);
            b.reset_torques(false);
        }
        // The spring preload: a constant force along the leg, equal and opposite on the two
        // bodies of the spring joint. (Joint damping is the multibody's, set at build.)
        let preload = self.config.spring.preload;
        if preload != 0.0 {
            let info = &self.joints[self.named.spring].1;
            let a = to_f64(self.world.bodies[info.parent].rotation() * to_glam(info.axis).normalize());
            let (child, parent) = (info.child, info.parent);
            for (body, sign) in [(child, 1.0), (parent, -1.0)] {
                // (not the fixed frame: a mutable touch would mark it changed, for nothing)
                if self.world.bodies[body].is_dynamic() {
                    let f = sign * preload;
                    let force = to_glam([f * a[0], f * a[1], f * a[2]]);
                    self.world.bodies[body].add_force(force, false);
                }
            }
        }

        // The soil wrench on the foot, at the foot's base.
        let wrench = self.soil_wrench();
        let foot = self.named.foot.body;
        self.world.bodies[foot].add_force_at_point(to_glam(wrench.force), to_glam(wrench.point), false);
        self.last_wrench = wrench;
        let (_, com_velocity) = self.foot_com_motion();

        self.arm_limits();
        self.world.step();
        self.update_ft_sensor(&wrench, com_velocity);
        self.time += dt;
        self.steps += 1;
        wrench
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
        let (dt, always) = (self.config.dt, self.always_limit);
        for k in 0..self.joints.len() {
            let info = &self.joints[k].1;
            let Some([lo, hi]) = info.limits else {
                continue;
            };
            let (axis, mask) = match info.revolute {
                true => (JointAxis::AngX, JointAxesMask::ANG_X),
                false => (JointAxis::LinX, JointAxesMask::LIN_X),
            };
            let Some(joint) = self.multibody_joint_mut(k) else {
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
        let (Some(model), Some(laws)) = (&self.config.contact, &self.laws) else {
            return SoilWrench::default();
        };
        let p = self.foot_base_world();
        let foot = &self.world.bodies[self.named.foot.body];
        let carriage = &self.world.bodies[self.named.carriage.body];
        let v = to_f64(foot.velocity_at_point(to_glam(p)));
        let vc = to_f64(carriage.linvel());
        let input = ContactInput {
            x: p[0],
            sinkage: -p[2],
            sinking_speed: -v[2],
            slip_velocity: v[0],
            stroke_velocity: v[0] - vc[0],
            dt: self.config.dt,
        };
        let contact = soil_contact::step(model, laws, &mut self.soil_state, &input);
        SoilWrench {
            contact,
            force: [contact.horizontal, 0.0, contact.normal],
            point: p,
        }
    }
}
