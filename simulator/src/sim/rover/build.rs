//! URDF → [`RoverModel`]: the rover's URDF (as [`super::urdf::rover_urdf`] writes it) parsed
//! with urdf-rs, as the testbed's is, and built into one rapier multibody with a free root.
//!
//! Unlike the testbed's loader this one takes rotated joint frames (each leg is mounted at its
//! own yaw, and the foot's fixed joint turns it level): a link's pose is its parent's times the
//! joint's origin (URDF's xyz, then Rz(yaw) Ry(pitch) Rx(roll)). Every link with a revolute
//! joint above it is a body; a link on a fixed joint is welded onto its parent's body with its
//! inertia turned into that body's frame. A revolute joint's rapier frames are the URDF
//! origin followed by the rotation that takes X to the URDF axis, on both sides, so rapier's
//! coordinate is the URDF's angle about the URDF's axis (a test compares the built rover's feet
//! with [`super::forward`]). The root, `base_link`, is dynamic: rapier gives it a free joint
//! (six degrees of freedom), so the rover stands on what its feet meet.

use std::collections::HashMap;

use anyhow::{Context, bail};
use rapier3d::prelude::*;

use super::config::{Floor, RoverConfig};
use super::{RoverLinkId, RoverModel, RoverPart, ServoGains};
use crate::sim::math::{DQuat, DVec3, fvec};
use crate::sim::soil_contact::{ContactLaws, ContactModel, SoilState};
use crate::terramech::LegGeometry;
use testbed_model::data::VehicleRecord;

/// A pose in f64: translation [m] and rotation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Frame {
    pub(super) position: DVec3,
    pub(super) rotation: DQuat,
}

impl Frame {
    pub(super) const IDENTITY: Frame = Frame {
        position: DVec3::ZERO,
        rotation: DQuat::IDENTITY,
    };

    /// `self` then `other` (other expressed in self's frame).
    pub(super) fn then(self, other: Frame) -> Frame {
        Frame {
            position: self.position + self.rotation * other.position,
            rotation: self.rotation * other.rotation,
        }
    }

    fn pose(self) -> Pose {
        Pose::from_parts(fvec(self.position), self.rotation.as_quat())
    }
}

/// A URDF joint's origin: xyz, then URDF's fixed-axis roll, pitch, yaw.
fn origin(j: &urdf_rs::Joint) -> Frame {
    let [r, p, y] = j.origin.rpy.0;
    Frame {
        position: DVec3::from_array(j.origin.xyz.0),
        rotation: DQuat::from_rotation_z(y) * DQuat::from_rotation_y(p) * DQuat::from_rotation_x(r),
    }
}

/// Where each link sits at zero joint angles: its pose in the body frame, the link whose body
/// carries it, and its frame in that body's.
struct Placed<'a> {
    pose: Frame,
    carrier: &'a str,
    offset: Frame,
}

/// The links placed from `base_link`, and the joints parent before child.
fn place<'a>(
    source: &str,
    robot: &'a urdf_rs::Robot,
) -> anyhow::Result<(HashMap<&'a str, Placed<'a>>, Vec<&'a urdf_rs::Joint>)> {
    if !robot.links.iter().any(|l| l.name == "base_link") {
        bail!("{source}: the rover needs a link named 'base_link'");
    }
    let root = Placed {
        pose: Frame::IDENTITY,
        carrier: "base_link",
        offset: Frame::IDENTITY,
    };
    let mut placed = HashMap::from([("base_link", root)]);
    let mut order = Vec::new();
    let mut pending: Vec<&urdf_rs::Joint> = robot.joints.iter().collect();
    while !pending.is_empty() {
        let before = pending.len();
        pending.retain(|j| {
            let Some(parent) = placed.get(j.parent.link.as_str()) else {
                return true;
            };
            let o = origin(j);
            let child = j.child.link.as_str();
            let p = match j.joint_type {
                urdf_rs::JointType::Fixed => Placed {
                    pose: parent.pose.then(o),
                    carrier: parent.carrier,
                    offset: parent.offset.then(o),
                },
                _ => Placed {
                    pose: parent.pose.then(o),
                    carrier: child,
                    offset: Frame::IDENTITY,
                },
            };
            placed.insert(child, p);
            order.push(*j);
            false
        });
        if pending.len() == before {
            bail!(
                "{source}: joints {:?} do not connect to 'base_link'",
                pending.iter().map(|j| &j.name).collect::<Vec<_>>()
            );
        }
    }
    if let Some(l) = robot.links.iter().find(|l| !placed.contains_key(l.name.as_str())) {
        bail!("{source}: link '{}' is not connected to 'base_link'", l.name);
    }
    for j in &order {
        if !matches!(
            j.joint_type,
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Fixed
        ) {
            bail!(
                "{source}: joint '{}' has type {:?}: the rover uses revolute and fixed joints",
                j.name,
                j.joint_type
            );
        }
    }
    Ok((placed, order))
}

/// One dynamic body per carrying link at its pose, with the summed mass properties of what it
/// carries; every link with its body and frame there.
fn insert_bodies(
    world: &mut PhysicsWorld,
    robot: &urdf_rs::Robot,
    placed: &HashMap<&str, Placed>,
) -> HashMap<String, RoverPart> {
    let mut carried: HashMap<&str, MassProperties> = HashMap::new();
    for link in &robot.links {
        let p = &placed[link.name.as_str()];
        let i = &link.inertial;
        debug_assert!(
            i.origin.rpy.0 == [0.0; 3]
                && i.inertia.ixy == 0.0
                && i.inertia.ixz == 0.0
                && i.inertia.iyz == 0.0,
            "rover_urdf writes diagonal inertials in the link frame: {}",
            link.name
        );
        let com = p.offset.position + p.offset.rotation * DVec3::from_array(i.origin.xyz.0);
        let principal = DVec3::new(i.inertia.ixx, i.inertia.iyy, i.inertia.izz);
        let props = MassProperties::with_principal_inertia_frame(
            fvec(com),
            i.mass.value as Real,
            fvec(principal),
            p.offset.rotation.as_quat(),
        );
        carried
            .entry(p.carrier)
            .and_modify(|m| *m += props)
            .or_insert(props);
    }
    let mut body_of = HashMap::new();
    // In the URDF's order, not the map's (its order changes from process to process, and the
    // order of the bodies is the solver's).
    for link in &robot.links {
        let name = link.name.as_str();
        let Some(props) = carried.get(name) else {
            continue;
        };
        let pose = placed[name].pose;
        let body = RigidBodyBuilder::dynamic()
            .pose(pose.pose())
            .additional_mass_properties(*props)
            .can_sleep(false)
            .build();
        body_of.insert(name, world.bodies.insert(body));
    }
    robot
        .links
        .iter()
        .map(|l| {
            let p = &placed[l.name.as_str()];
            let part = RoverPart {
                body: body_of[p.carrier],
                offset: p.offset,
                mass: l.inertial.mass.value,
            };
            (l.name.clone(), part)
        })
        .collect()
}

/// The revolute joints into one multibody rooted at `base_link`: each joint's frames the URDF
/// origin (in the parent body's frame) and the turn taking X to its axis, its limits the URDF's.
fn insert_joints(
    source: &str,
    world: &mut PhysicsWorld,
    order: &[&urdf_rs::Joint],
    parts: &HashMap<String, RoverPart>,
) -> anyhow::Result<HashMap<String, MultibodyJointHandle>> {
    let mut handles = HashMap::new();
    for j in order
        .iter()
        .filter(|j| j.joint_type == urdf_rs::JointType::Revolute)
    {
        let (parent, child) = (&parts[&j.parent.link], &parts[&j.child.link]);
        let axis = DVec3::from_array(j.axis.xyz.0);
        if !(axis.length() > 0.0) {
            bail!("{source}: joint '{}' has no axis", j.name);
        }
        let turn = Frame {
            position: DVec3::ZERO,
            rotation: DQuat::from_rotation_arc(DVec3::X, axis.normalize()),
        };
        let data: GenericJoint = RevoluteJointBuilder::new(Vector::X)
            .limits([j.limit.lower as Real, j.limit.upper as Real])
            .motor_model(MotorModel::ForceBased)
            .motor_max_force(j.limit.effort as Real)
            .build()
            .into();
        let mut data = data;
        data.set_local_frame1(parent.offset.then(origin(j)).then(turn).pose());
        data.set_local_frame2(turn.pose());
        let h = world
            .multibody_joints
            .insert(parent.body, child.body, data, true)
            .with_context(|| format!("{source}: joint '{}' closes a loop", j.name))?;
        handles.insert(j.name.clone(), h);
    }
    Ok(handles)
}

/// An empty world: gravity of the tilted floor (Z normal to it, X uphill), the time step, and
/// rapier's default solver (the rigid floor's contacts need its stabilization).
fn new_world(config: &RoverConfig, length_unit: f64) -> PhysicsWorld {
    let mut world = PhysicsWorld::new();
    let (s, c) = (config.tilt.sin(), config.tilt.cos());
    world.gravity = fvec(DVec3::new(-config.gravity * s, 0.0, -config.gravity * c));
    world.integration_parameters.dt = config.dt as Real;
    // rapier's contact tolerances are in units of this length (1 m by default: a millimetre
    // of allowed penetration, nearly SAFER-1's 1.25 mm foot ball). The tibia sets the rover's scale.
    world.integration_parameters.length_unit = length_unit as Real;
    world
}

/// The collision groups: the floor meets the feet and the body, nothing else meets anything.
const FLOOR_GROUP: Group = Group::GROUP_1;
const ROVER_GROUP: Group = Group::GROUP_2;

/// The rigid floor (a fixed slab under z = 0) and a collider on each foot and on the body, with
/// the floor's friction; returns the floor's collider, the feet's (in leg order) and the body's.
fn insert_colliders(
    world: &mut PhysicsWorld,
    record: &VehicleRecord,
    feet: &[RoverPart],
    base: &RoverPart,
    friction: f64,
) -> (ColliderHandle, Vec<ColliderHandle>, ColliderHandle) {
    let floor_body = world.bodies.insert(RigidBodyBuilder::fixed().build());
    let floor = ColliderBuilder::cuboid(100.0, 100.0, 0.5)
        .translation(Vector::new(0.0, 0.0, -0.5))
        .friction(friction as Real)
        .collision_groups(InteractionGroups::new(
            FLOOR_GROUP,
            ROVER_GROUP,
            InteractionTestMode::And,
        ))
        .build();
    let floor = world
        .colliders
        .insert_with_parent(floor, floor_body, &mut world.bodies);
    let groups = InteractionGroups::new(ROVER_GROUP, FLOOR_GROUP, InteractionTestMode::And);
    // A ball under each sole, touching the floor at the sole's centre: one contact point, so
    // the foot's yaw (it turns with the coxa, ±11° over a stance) twists it freely. The pad
    // itself, four contact points, had to scuff round through each stance: sliding in twist
    // it had no friction left against translation, and SAFER-1's wave at μ = 0.8 slid back
    // 11 % of its speed (μ = 1.9 held it).
    let radius = 0.5 * super::urdf::foot_thickness(&record.vehicle.leg.foot);
    let feet = feet
        .iter()
        .map(|f| {
            let ball = f.offset.then(Frame {
                position: DVec3::new(0.0, 0.0, radius),
                rotation: DQuat::IDENTITY,
            });
            let c = ColliderBuilder::ball(radius as Real)
                .position(ball.pose())
                .friction(friction as Real)
                .density(0.0)
                .collision_groups(groups)
                .build();
            world.colliders.insert_with_parent(c, f.body, &mut world.bodies)
        })
        .collect();
    let [l, w, h] = record.rover.as_ref().map_or([0.0; 3], |r| r.body_size);
    let body = ColliderBuilder::cuboid((0.5 * l) as Real, (0.5 * w) as Real, (0.5 * h) as Real)
        .density(0.0)
        .friction(friction as Real)
        .collision_groups(groups)
        .build();
    let body = world
        .colliders
        .insert_with_parent(body, base.body, &mut world.bodies);
    (floor, feet, body)
}

/// The contact geometry of every foot of `robot`'s `legs` legs, read from its collisions (the
/// `{leg}_foot` link's and the `{leg}_tibia`'s, [`crate::sim::contact_geometry::read`]): the one
/// soil model serves every foot, so a leg whose geometry differs from the first's is refused,
/// naming it.
pub fn contact_geometry(source: &str, robot: &urdf_rs::Robot, legs: usize) -> anyhow::Result<LegGeometry> {
    let read = |i: usize| {
        let leg = super::urdf::leg_name(legs, i);
        let (foot, tibia) = (format!("{leg}_foot"), format!("{leg}_tibia"));
        crate::sim::contact_geometry::read(source, robot, &foot, &tibia).map(|g| (leg, g))
    };
    let (first, geometry) = read(0)?;
    for i in 1..legs {
        let (leg, g) = read(i)?;
        if g != geometry {
            bail!(
                "{source}: leg '{leg}' has the contact geometry {g:?}, leg '{first}' {geometry:?}; \
                 allowed: one foot and shank for every leg (one soil model serves them all)"
            );
        }
    }
    Ok(geometry)
}

/// The soil model's foot and shank must be the ones the URDF's collisions give: a model for
/// another foot is refused, naming both, rather than run on the wrong one.
fn check_contact_geometry(
    source: &str,
    robot: &urdf_rs::Robot,
    legs: usize,
    model: &ContactModel,
) -> anyhow::Result<()> {
    let urdf = contact_geometry(source, robot, legs)?;
    crate::sim::contact_geometry::require(source, &urdf, &model.leg, "")
}

/// The soil's laws for every foot and its fresh state, on a soil floor (none on the rigid one),
/// the model's foot checked against the URDF's.
fn soil_of(
    floor: &Floor,
    source: &str,
    robot: &urdf_rs::Robot,
    legs: usize,
) -> anyhow::Result<(Option<ContactLaws>, SoilState)> {
    Ok(match floor {
        Floor::Soil(model) => {
            check_contact_geometry(source, robot, legs, model)?;
            (
                Some(model.laws()?.with_shear_across()),
                SoilState::new(model.node_spacing, legs),
            )
        }
        Floor::Rigid { .. } => (None, SoilState::default()),
    })
}

impl RoverModel {
    /// The rover of `record` (its `[vehicle.rover]` written as a URDF and loaded back) on the
    /// configuration's floor, standing in its nominal posture with its soles at z = 0.
    pub fn new(record: &VehicleRecord, config: RoverConfig) -> anyhow::Result<RoverModel> {
        let urdf = super::urdf::rover_urdf(record)?;
        let source = format!("rover urdf of '{}'", record.id);
        let robot = urdf_rs::read_from_string(&urdf).with_context(|| format!("reading {source}"))?;
        let rover = record.rover.clone().context("checked by rover_urdf")?;
        let plan = super::gait::GaitPlan::new(config.gait, rover.legs())
            .map_err(|e| anyhow::anyhow!("gait = '{}' for '{}': {e}", config.gait.name(), record.id))?;
        config.check(&rover)?;
        let mut world = new_world(&config, rover.links[2].length);
        let (placed, order) = place(&source, &robot)?;
        let parts = insert_bodies(&mut world, &robot, &placed);
        let handles = insert_joints(&source, &mut world, &order, &parts)?;
        let mut links: Vec<(String, RoverPart)> = parts.into_iter().collect();
        links.sort_by(|a, b| a.0.cmp(&b.0));
        let id = |name: &str| -> anyhow::Result<RoverLinkId> {
            let k = links.iter().position(|(n, _)| n == name);
            k.map(RoverLinkId)
                .with_context(|| format!("{source}: no link '{name}'"))
        };
        let legs = rover.legs();
        let mut feet = Vec::with_capacity(legs);
        let mut joints = Vec::with_capacity(legs);
        for i in 0..legs {
            let leg = super::urdf::leg_name(legs, i);
            feet.push((id(&format!("{leg}_foot"))?, id(&format!("{leg}_tibia"))?));
            let j = |k: &str| {
                let name = format!("{leg}_{k}");
                handles
                    .get(&name)
                    .copied()
                    .with_context(|| format!("{source}: no joint '{name}'"))
            };
            joints.push([j("coxa")?, j("femur")?, j("tibia")?]);
        }
        // rapier puts a viscous 0.1 on every angular degree of freedom of a multibody (the free
        // root's included); the URDF has no damping, and a servo fighting it lags more each
        // stride: none.
        if let Some((mb, _)) = world.multibody_joints.get_mut(joints[0][0]) {
            mb.damping_mut().fill(0.0);
        }
        let base = id("base_link")?;
        let foot_parts: Vec<RoverPart> = feet.iter().map(|(f, _)| links[f.0].1).collect();
        let colliders = match config.floor {
            Floor::Rigid { friction } => Some(insert_colliders(
                &mut world,
                record,
                &foot_parts,
                &links[base.0].1,
                friction,
            )),
            Floor::Soil(_) => None,
        };
        let (laws, soil) = soil_of(&config.floor, &source, &robot, legs)?;
        let gains = ServoGains::for_rover(&rover, config.dt, config.servo_saturation)?;
        let mut model = RoverModel {
            vehicle: record.id.clone(),
            rover,
            plan,
            links,
            base,
            feet,
            joints,
            colliders,
            laws,
            gains,
            mass: record.vehicle.mass,
            initial: world,
            initial_soil: soil,
            config,
        };
        model.stand()?;
        Ok(model)
    }
}
