//! URDF → [`TestbedModel`]: the checks, the tree walk that places and welds links, the bodies
//! with their summed inertials, the multibody joints with their limits, friction and damping.

use std::collections::HashMap;

use anyhow::{Context, bail};
use rapier3d::prelude::*;

use super::Foot;
use super::carriage;
use super::{
    COULOMB_GAIN, JointId, JointInfo, Link, LinkId, Named, TestbedConfig, TestbedModel, hip_gains, names,
    set_joint_spring,
};
use crate::sim::math::{DQuat, DVec3, fvec};
use crate::sim::soil_contact::SoilState;

fn vec3(v: &urdf_rs::Vec3) -> DVec3 {
    DVec3::from_array(v.0)
}

/// The foot's base in the foot link's frame [m]: the lowest point of its first collision box,
/// cylinder or sphere (the link origin if it has none). The soil acts there; `view` draws the
/// force arrows from there. A URDF without a foot collision (the testbed refuses to build one;
/// `view` meets them in recordings made before the soil read its geometry from the collisions)
/// falls back to the first visual.
pub fn foot_base_offset(robot: &urdf_rs::Robot) -> DVec3 {
    let foot = robot.links.iter().find(|l| l.name == names::FOOT);
    let shape = foot.and_then(|l| {
        let c = l.collision.first().map(|c| (&c.origin, &c.geometry));
        c.or_else(|| l.visual.first().map(|v| (&v.origin, &v.geometry)))
    });
    let Some((origin, geometry)) = shape else {
        return DVec3::ZERO;
    };
    let half_height = match geometry {
        urdf_rs::Geometry::Sphere { radius } => *radius,
        g => 0.5 * height(g).unwrap_or(0.0),
    };
    vec3(&origin.xyz) - half_height * DVec3::Z
}

/// A box's or a cylinder's extent along Z [m].
fn height(g: &urdf_rs::Geometry) -> Option<f64> {
    match g {
        urdf_rs::Geometry::Box { size } => Some(size.0[2]),
        urdf_rs::Geometry::Cylinder { length, .. } => Some(*length),
        _ => None,
    }
}

/// Where and how tall a link's contact solid is: its first collision's origin and Z extent, or
/// (a URDF written before it had one) its first visual's.
fn solid_frame(link: &urdf_rs::Link) -> Option<(urdf_rs::Pose, f64)> {
    let collision = link
        .collision
        .first()
        .and_then(|c| Some((c.origin.clone(), height(&c.geometry)?)));
    collision.or_else(|| {
        link.visual
            .first()
            .and_then(|v| Some((v.origin.clone(), height(&v.geometry)?)))
    })
}

/// Gives the URDF the scenario's contact geometry, where the soil's elements are sampled from
/// ([`contact_geometry`] reads it back): the foot link's collision a box `length × width` (along
/// X × Y) or a disc of the foot's radius (a cylinder along Z) at the collision's origin and
/// thickness (the visual's where it has none), with the inertia of that solid at the link's
/// mass, and its first visual the same solid so that the viewer shows it; the lower leg's
/// collision the shank, a square prism `leg_width` on a side over the collision's (or visual's)
/// length (the database gives the shank's width across travel only; along travel it is taken
/// equal, an assumption no soil force depends on: the simulated shank meets no soil). Refused,
/// naming the link, where neither a collision nor a visual is a box or a cylinder to take the
/// frame from.
pub fn set_contact_geometry(
    robot: &mut urdf_rs::Robot,
    leg: &crate::terramech::LegGeometry,
) -> anyhow::Result<()> {
    let refused = |name: &str| {
        anyhow::anyhow!(
            "URDF link '{name}' has no box or cylinder <collision> or <visual> to place the scenario's contact geometry in"
        )
    };
    let shank = robot.links.iter_mut().find(|l| l.name == names::LOWER_LEG);
    let shank = shank.ok_or_else(|| refused(names::LOWER_LEG))?;
    let (origin, length) = solid_frame(shank).ok_or_else(|| refused(names::LOWER_LEG))?;
    let w = leg.leg_width;
    shank.collision = vec![collision(
        &origin,
        urdf_rs::Geometry::Box {
            size: urdf_rs::Vec3([w, w, length]),
        },
    )];
    let foot = robot.links.iter_mut().find(|l| l.name == names::FOOT);
    let foot = foot.ok_or_else(|| refused(names::FOOT))?;
    let (origin, t) = solid_frame(foot).ok_or_else(|| refused(names::FOOT))?;
    let (geometry, [ixx, iyy, izz]) = foot_solid(&leg.foot, t, foot.inertial.mass.value);
    foot.collision = vec![collision(&origin, geometry.clone())];
    if let Some(v) = foot.visual.first_mut() {
        (v.origin, v.geometry) = (origin, geometry);
    }
    let i = &mut foot.inertial.inertia;
    (i.ixx, i.iyy, i.izz, i.ixy, i.ixz, i.iyz) = (ixx, iyy, izz, 0.0, 0.0, 0.0);
    Ok(())
}

fn collision(origin: &urdf_rs::Pose, geometry: urdf_rs::Geometry) -> urdf_rs::Collision {
    urdf_rs::Collision {
        name: None,
        origin: origin.clone(),
        geometry,
    }
}

/// The foot's solid `t` thick of mass `m`: its geometry and its principal inertia.
fn foot_solid(foot: &crate::terramech::FootShape, t: f64, m: f64) -> (urdf_rs::Geometry, [f64; 3]) {
    match *foot {
        crate::terramech::FootShape::Rectangle { length, width } => (
            urdf_rs::Geometry::Box {
                size: urdf_rs::Vec3([length, width, t]),
            },
            [
                m * (width * width + t * t) / 12.0,
                m * (length * length + t * t) / 12.0,
                m * (length * length + width * width) / 12.0,
            ],
        ),
        crate::terramech::FootShape::Circle { radius } => {
            let side = m * (3.0 * radius * radius + t * t) / 12.0;
            (
                urdf_rs::Geometry::Cylinder { radius, length: t },
                [side, side, 0.5 * m * radius * radius],
            )
        }
    }
}

/// The contact geometry the soil's elements are sampled from: the collisions of the foot link
/// and of the lower leg (the shank), never the visuals ([`crate::sim::contact_geometry::read`]).
pub fn contact_geometry(
    source: &str,
    robot: &urdf_rs::Robot,
) -> anyhow::Result<crate::terramech::LegGeometry> {
    crate::sim::contact_geometry::read(source, robot, names::FOOT, names::LOWER_LEG)
}

/// The foot base's drop below the rail joint [m] with the hip at `hip_angle` [rad] and every
/// other joint at zero: from the URDF's joint origins, the hip's axis and the foot's collision
/// (link frames are parallel at zero joint positions: rotated origins are refused).
pub fn foot_drop(source: &str, robot: &urdf_rs::Robot, hip_angle: f64) -> anyhow::Result<f64> {
    check_supported(source, robot)?;
    let tree = place_links(source, robot, &|j| vec3(&j.origin.xyz))?;
    let joint = |name: &str| {
        let j = robot.joints.iter().find(|j| j.name == name);
        j.with_context(|| format!("{source}: the testbed needs a joint named '{name}'"))
    };
    let at = |link: &str| {
        let p = tree.placed.get(link).map(|p| p.position);
        p.with_context(|| format!("{source}: the testbed needs a link named '{link}'"))
    };
    let (hip, rail) = (joint(names::HIP)?, joint(names::RAIL)?);
    let pivot = at(&hip.child.link)?;
    let turn = DQuat::from_axis_angle(vec3(&hip.axis.xyz).normalize(), hip_angle);
    let foot = pivot + turn * (at(names::FOOT)? + foot_base_offset(robot) - pivot);
    Ok(at(&rail.child.link)?.z - foot.z)
}

/// Refuses what the testbed does not model: rotated inertial or joint frames, products of
/// inertia, non-positive masses, joint types other than prismatic, revolute and fixed.
fn check_supported(source: &str, robot: &urdf_rs::Robot) -> anyhow::Result<()> {
    for link in &robot.links {
        let i = &link.inertial;
        if vec3(&i.origin.rpy) != DVec3::ZERO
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
        if vec3(&j.origin.rpy) != DVec3::ZERO {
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

/// Refuses a configuration the testbed cannot run: soil constants out of range, a soil and
/// leg without a failure wedge, or a spring or servo without stiffness.
fn check_config(config: &TestbedConfig) -> anyhow::Result<()> {
    if let Some(c) = &config.contact {
        c.validate()?;
    }
    // The hip servo and the leg spring are passive joint springs (see `Testbed::step`): a
    // stiffness of 0 would leave the servo's c ωt term and the spring's preload with nowhere
    // to go.
    let (hip_k, _) = hip_gains(config);
    if !(hip_k > 0.0 && config.spring.stiffness > 0.0) {
        bail!(
            "hip stiffness = {hip_k} N·m/rad, leg spring stiffness = {} N/m: both must be > 0",
            config.spring.stiffness
        );
    }
    Ok(())
}

/// An empty rapier world for the testbed: gravity of the tilted bin, the time step, the solver.
fn new_world(config: &TestbedConfig) -> PhysicsWorld {
    let mut world = PhysicsWorld::new();
    let (s, c) = (config.tilt.sin(), config.tilt.cos());
    world.gravity = fvec(DVec3::new(-config.gravity * s, 0.0, -config.gravity * c));
    let p = &mut world.integration_parameters;
    p.dt = config.dt as Real;
    // One substep per step, and `solver_iterations` PGS iterations inside it: the brake and
    // drive motor and any limit in reach act on one multibody and converge together (at 4, a
    // braked carriage under 2 N creeps at the motor's F / gain = 2 µm/s; with one PGS
    // iteration per substep it crept at 54 µm/s even with 4 substeps, at a quarter of the
    // speed).
    p.num_solver_iterations = 1;
    p.num_internal_pgs_iterations = config.solver_iterations.max(1);
    // No colliders, so nothing for CCD to do (0 also skips its per-body bookkeeping); and no
    // stabilization pass: reduced coordinates have no joint drift to correct, and the limits'
    // velocity constraints still act in the PGS iterations.
    p.max_ccd_substeps = 0;
    p.num_internal_stabilization_iterations = 0;
    world
}

/// Where a link sits at zero joint positions, and which body carries it.
#[derive(Debug, Clone, Copy)]
struct Placement<'a> {
    /// The link origin in the world [m].
    position: DVec3,
    /// The link whose body carries this one: itself, or the nearest ancestor it is welded to
    /// by fixed joints.
    carrier: &'a str,
    /// The link origin in the carrier's frame [m].
    offset: DVec3,
}

/// The links placed at zero joint positions, and the joints parent before child.
struct Tree<'a> {
    root: &'a str,
    placed: HashMap<&'a str, Placement<'a>>,
    order: Vec<&'a urdf_rs::Joint>,
}

/// Walks the joint tree from the root (which must be the frame): every link's placement, and
/// the joints parent before child. `origin_of` gives a joint's origin in its parent's frame.
fn place_links<'a>(
    source: &str,
    robot: &'a urdf_rs::Robot,
    origin_of: &dyn Fn(&urdf_rs::Joint) -> DVec3,
) -> anyhow::Result<Tree<'a>> {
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
    let at_root = Placement {
        position: DVec3::ZERO,
        carrier: root,
        offset: DVec3::ZERO,
    };
    let mut placed = HashMap::from([(root, at_root)]);
    let mut order = Vec::new();
    let mut pending: Vec<&urdf_rs::Joint> = robot.joints.iter().collect();
    while !pending.is_empty() {
        let before = pending.len();
        pending.retain(|j| {
            let Some(&parent) = placed.get(j.parent.link.as_str()) else {
                return true;
            };
            let o = origin_of(j);
            let (position, child) = (parent.position + o, j.child.link.as_str());
            let placement = match j.joint_type {
                urdf_rs::JointType::Fixed => Placement {
                    position,
                    carrier: parent.carrier,
                    offset: parent.offset + o,
                },
                _ => Placement {
                    position,
                    carrier: child,
                    offset: DVec3::ZERO,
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
    // A link no joint reaches would have no place, and no body to ride on.
    if let Some(l) = robot.links.iter().find(|l| !placed.contains_key(l.name.as_str())) {
        bail!(
            "{source}: link '{}' is not connected to the root '{root}' by any joint",
            l.name
        );
    }
    Ok(Tree { root, placed, order })
}

/// One body per carrying link, with the summed mass properties of the links it carries (the
/// URDF inertials: diagonal tensors about each link's centre of mass); every link, sorted by
/// name, with the body that carries it.
fn insert_bodies(world: &mut PhysicsWorld, robot: &urdf_rs::Robot, tree: &Tree) -> Vec<(String, Link)> {
    let mut carried: HashMap<&str, MassProperties> = HashMap::new();
    for link in &robot.links {
        let Placement { carrier, offset, .. } = tree.placed[link.name.as_str()];
        let i = &link.inertial;
        let props = MassProperties::new(
            fvec(offset + vec3(&i.origin.xyz)),
            i.mass.value as Real,
            fvec(DVec3::new(i.inertia.ixx, i.inertia.iyy, i.inertia.izz)),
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
        let builder = if name == tree.root {
            RigidBodyBuilder::fixed()
        } else {
            RigidBodyBuilder::dynamic()
        };
        let body = builder
            .translation(fvec(tree.placed[name].position))
            .additional_mass_properties(*props)
            .can_sleep(false)
            .build();
        body_of.insert(name, world.bodies.insert(body));
    }
    let mut links: Vec<(String, Link)> = robot
        .links
        .iter()
        .map(|link| {
            let Placement { carrier, offset, .. } = tree.placed[link.name.as_str()];
            let l = Link {
                body: body_of[carrier],
                offset,
                mass: link.inertial.mass.value,
                com: offset + vec3(&link.inertial.origin.xyz),
            };
            (link.name.clone(), l)
        })
        .collect();
    links.sort_by(|a, b| a.0.cmp(&b.0));
    links
}

/// A URDF joint as rapier joint data: prismatic (with its Coulomb friction as a saturated
/// velocity motor) or revolute, with the URDF's axis and limits; `None` for a fixed joint.
fn joint_data(j: &urdf_rs::Joint, anchor: DVec3) -> Option<GenericJoint> {
    let axis = fvec(vec3(&j.axis.xyz).normalize());
    let limits = [j.limit.lower as Real, j.limit.upper as Real];
    let friction = j.dynamics.as_ref().map_or(0.0, |d| d.friction);
    match j.joint_type {
        urdf_rs::JointType::Prismatic => {
            let mut b = PrismaticJointBuilder::new(axis)
                .local_anchor1(fvec(anchor))
                .local_anchor2(Vector::ZERO)
                .limits(limits)
                .motor_model(MotorModel::ForceBased);
            // The rail's friction is the carriage module's (an explicit force the load cell sees).
            if friction > 0.0 && j.name != names::RAIL {
                b = b
                    .motor_velocity(0.0, COULOMB_GAIN)
                    .motor_max_force(friction as Real);
            }
            Some(b.build().into())
        }
        urdf_rs::JointType::Revolute => Some(
            RevoluteJointBuilder::new(axis)
                .local_anchor1(fvec(anchor))
                .local_anchor2(Vector::ZERO)
                .limits(limits)
                .build()
                .into(),
        ),
        _ => None, // fixed: welded in `insert_bodies`
    }
}

/// The joints, parent before child. Movable ones form one multibody rooted at the fixed frame:
/// reduced coordinates (Featherstone), so each joint is exact by construction and costs no
/// constraint iterations; only motors and limits are solved. (Impulse joints with 4 iterations
/// ran the braked-slope scenario at 13× real time.)
fn insert_joints(
    source: &str,
    world: &mut PhysicsWorld,
    tree: &Tree,
    links: &[(String, Link)],
    origin_of: &dyn Fn(&urdf_rs::Joint) -> DVec3,
) -> anyhow::Result<Vec<(String, JointInfo)>> {
    let link = |name: &str| -> anyhow::Result<Link> {
        super::find(links, name)
            .map(|k| links[k].1)
            .with_context(|| format!("{source}: the testbed needs a link named '{name}'"))
    };
    let mut joints = Vec::new();
    for j in &tree.order {
        let (parent, child) = (link(&j.parent.link)?, link(&j.child.link)?);
        let anchor = parent.offset + origin_of(j);
        let handle = match joint_data(j, anchor) {
            Some(data) => Some(
                world
                    .multibody_joints
                    .insert(parent.body, child.body, data, true)
                    .with_context(|| format!("{source}: joint '{}' closes a loop", j.name))?,
            ),
            None => None,
        };
        let info = JointInfo {
            handle,
            revolute: matches!(j.joint_type, urdf_rs::JointType::Revolute),
            parent: parent.body,
            child: child.body,
            axis: vec3(&j.axis.xyz).normalize(),
            damping: j.dynamics.as_ref().map_or(0.0, |d| d.damping),
            limits: handle.map(|_| [j.limit.lower, j.limit.upper]),
        };
        joints.push((j.name.clone(), info));
    }
    Ok(joints)
}

/// URDF joint damping as the multibody's per-DoF damping: a generalized force −c q̇ that rapier
/// integrates implicitly. This also replaces rapier's own default of 0.1 on every angular DoF,
/// which the URDF does not have. The leg spring's and the hip's DoFs also carry the spring's
/// and the hip servo's own damping (see `Testbed::step`).
fn set_damping(world: &mut PhysicsWorld, joints: &[(String, JointInfo)], config: &TestbedConfig) {
    for (name, info) in joints {
        let Some((mb, id)) = info.handle.and_then(|h| world.multibody_joints.get_mut(h)) else {
            continue;
        };
        let Some(dof) = mb.link(id).map(|l| l.assembly_id()) else {
            continue;
        };
        let servo = match name.as_str() {
            names::LEG_SPRING => config.spring.damping,
            names::HIP => hip_gains(config).1,
            _ => 0.0,
        };
        mb.damping_mut()[dof] = (info.damping + servo) as Real;
    }
}

/// The mass that moves with the carriage [kg]: every link on a dynamic body.
fn moving_mass(world: &PhysicsWorld, links: &[(String, Link)]) -> f64 {
    links
        .iter()
        .filter(|(_, l)| world.bodies[l.body].is_dynamic())
        .map(|(_, l)| l.mass)
        .sum()
}

/// The links and joints the step loop uses, looked up once.
fn named(source: &str, links: &[(String, Link)], joints: &[(String, JointInfo)]) -> anyhow::Result<Named> {
    let link = |name: &str| {
        super::find(links, name)
            .map(LinkId)
            .with_context(|| format!("{source}: the testbed needs a link named '{name}'"))
    };
    let joint = |name: &str| {
        joints
            .iter()
            .position(|(n, _)| n == name)
            .map(JointId)
            .with_context(|| format!("{source}: the testbed needs a joint named '{name}'"))
    };
    joint(names::FOOT_MOUNT)?;
    Ok(Named {
        carriage: link(names::CARRIAGE)?,
        hip_link: link(names::HIP_LINK)?,
        ft_sensor: link(names::FT_SENSOR)?,
        foot: link(names::FOOT)?,
        rail: joint(names::RAIL)?,
        hip: joint(names::HIP)?,
        spring: joint(names::LEG_SPRING)?,
    })
}

/// Stands the hip at its sweep's start angle (the foot's clearance in `run` is for this
/// pose). A multibody places its links from its joint coordinates (zero when inserted): set
/// the hip's and run the forward kinematics once.
fn stand_hip(world: &mut PhysicsWorld, hip: &JointInfo, angle: f64) {
    if angle == 0.0 {
        return;
    }
    if let Some(handle) = hip.handle
        && let Some((mb, link)) = world.multibody_joints.get_mut(handle)
    {
        if let Some(l) = mb.link_mut(link) {
            l.joint.apply_displacement(&[angle as Real]);
        }
        mb.forward_kinematics(&world.bodies, false);
        mb.update_rigid_bodies(&mut world.bodies, true);
    }
}

/// The contact model's foot and shank must be the URDF's collision geometry, which the soil's
/// elements are sampled from ([`contact_geometry`]): a model built for another foot is refused,
/// naming both, rather than run on the wrong one.
fn check_contact_geometry(
    source: &str,
    robot: &urdf_rs::Robot,
    leg: &crate::terramech::LegGeometry,
) -> anyhow::Result<()> {
    let urdf = contact_geometry(source, robot)?;
    let hint = "write the scenario's foot into the URDF (set_contact_geometry)";
    crate::sim::contact_geometry::require(source, &urdf, leg, hint)
}

impl TestbedModel {
    /// Builds the model from a parsed URDF (named `source` in errors) and the configuration.
    pub fn from_robot(
        source: &str,
        robot: &urdf_rs::Robot,
        config: TestbedConfig,
    ) -> anyhow::Result<TestbedModel> {
        check_config(&config)?;
        if let Some(contact) = &config.contact {
            check_contact_geometry(source, robot, &contact.leg)?;
        }
        let laws = config.contact.as_ref().map(|c| c.laws()).transpose()?;
        check_supported(source, robot)?;
        let mut world = new_world(&config);
        let origin_of = |j: &urdf_rs::Joint| {
            let mut o = vec3(&j.origin.xyz);
            if j.name == names::RAIL {
                o.z = config.carriage_height;
            }
            o
        };
        let tree = place_links(source, robot, &origin_of)?;
        let links = insert_bodies(&mut world, robot, &tree);
        let joints = insert_joints(source, &mut world, &tree, &links, &origin_of)?;
        set_damping(&mut world, &joints, &config);
        let named = named(source, &links, &joints)?;
        stand_hip(
            &mut world,
            &joints[named.hip.0].1,
            config.hip.map_or(0.0, |h| h.start),
        );

        let foot_base = links[named.foot.0].1.offset + foot_base_offset(robot);
        // The rig's one foot; a robot with more lists each of its feet here.
        let feet: Vec<Foot> = laws
            .into_iter()
            .map(|laws| Foot {
                link: named.foot,
                base: foot_base,
                toward: named.hip_link,
                laws,
            })
            .collect();
        let forced = forced_bodies(&world, &links, &joints, named, &feet);
        let spring = &joints[named.spring.0].1;
        let bearing_friction = robot
            .joints
            .iter()
            .find(|j| j.name == names::RAIL)
            .and_then(|j| j.dynamics.as_ref())
            .map_or(0.0, |d| d.friction);
        // One height field under every foot, at the soil's node spacing.
        let soil = config
            .contact
            .as_ref()
            .map_or_else(SoilState::default, |c| SoilState::new(c.node_spacing, feet.len()));
        set_joint_spring(&mut world, spring, JointAxis::LinX, config.spring.stiffness, 0.0);
        let (mass, dt) = (moving_mass(&world, &links), config.dt);
        Ok(TestbedModel {
            foot_base,
            feet,
            forced,
            links,
            joints,
            named,
            config,
            bearing_friction,
            carriage_gains: carriage::gains(mass, dt),
            moving_mass: mass,
            initial: world,
            initial_soil: soil,
        })
    }
}

/// The bodies `step` applies forces to, each once: the spring joint's (its preload), the rig's
/// foot's, the carriage's (brake, drive, bearings) and every foot's (the soil).
fn forced_bodies(
    world: &PhysicsWorld,
    links: &[(String, Link)],
    joints: &[(String, JointInfo)],
    named: Named,
    feet: &[Foot],
) -> Vec<RigidBodyHandle> {
    let spring = &joints[named.spring.0].1;
    let feet_bodies = feet.iter().map(|f| links[f.link.0].1.body);
    let rig = [
        spring.parent,
        spring.child,
        links[named.foot.0].1.body,
        links[named.carriage.0].1.body,
    ];
    let mut forced: Vec<RigidBodyHandle> = Vec::new();
    for h in rig.into_iter().chain(feet_bodies) {
        if world.bodies[h].is_dynamic() && !forced.contains(&h) {
            forced.push(h);
        }
    }
    forced
}
