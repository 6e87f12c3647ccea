//! What never changes during a run: the links and joints from the URDF, the configuration,
//! the soil laws, the world as built; and the soil's wrench on the foot, the step's result.

use super::*;

/// The soil's force on the foot and where it acts, this step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SoilWrench {
    /// The contact result (components, sinkage, energy).
    pub contact: ContactForce,
    /// Force in the world frame [N].
    pub force: DVec3,
    /// The point the force is applied at (the foot base centre) in the world frame [m].
    pub point: DVec3,
    /// The foot's orientation as the soil read it, at the start of the step.
    pub rotation: DQuat,
    /// The moment about `point` [N·m] (centre of pressure, face force's line of action).
    pub moment: DVec3,
    /// Slip ratio 1 − V/Vt from the foot's velocity over the bin and its stroke speed
    /// (diagnostic: the soil is not told it).
    pub slip: f64,
}

/// Gain [N·s/m] of the velocity motors that model Coulomb friction, the brake and the drive:
/// below saturation the motor is a viscous force of this gain, so a held carriage creeps at
/// F / gain (2 µm/s under 2 N). Rapier solves the motor implicitly, so a high gain is stable.
pub(super) const COULOMB_GAIN: Real = 1e6;

/// How near an end of travel a joint limit is switched on, as a fraction of the travel (see
/// `Testbed::arm_limits`; any value ≥ 0 gives the same results, this one leaves room for
/// rounding).
pub(super) const LIMIT_MARGIN: f64 = 0.05;

/// Hip servo gains used when no sweep is given (the hip is held at 0).
pub const DEFAULT_HIP_STIFFNESS: f64 = 2000.0;
/// See [`DEFAULT_HIP_STIFFNESS`].
pub const DEFAULT_HIP_DAMPING: f64 = 20.0;

/// A link of the model, looked up once by name ([`TestbedModel::link_id`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct LinkId(pub(super) usize);

/// A joint of the model, looked up once by name ([`TestbedModel::joint_id`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct JointId(pub(super) usize);

/// A URDF link: the rigid body that carries it, and where on that body it sits.
///
/// A link hung from its parent by a fixed joint is welded onto the parent's body (its mass
/// added with its offset) instead of getting a body of its own: a weld has no dynamics, and in
/// rapier's reduced coordinates every multibody link costs its share of the mass matrix and
/// the kinematics each step, with or without degrees of freedom.
#[derive(Debug, Clone, Copy)]
pub(super) struct Link {
    pub(super) body: RigidBodyHandle,
    /// The link frame's origin in the body's frame [m] (zero for the body's own link).
    pub(super) offset: DVec3,
    /// The link's own mass from the URDF [kg].
    pub(super) mass: f64,
    /// The link's own centre of mass in the body's frame [m].
    pub(super) com: DVec3,
}

#[derive(Debug, Clone)]
pub(super) struct JointInfo {
    /// The multibody joint; `None` for a fixed joint (the child is welded onto the parent).
    pub(super) handle: Option<MultibodyJointHandle>,
    /// Revolute (true) or prismatic/fixed.
    pub(super) revolute: bool,
    pub(super) parent: RigidBodyHandle,
    pub(super) child: RigidBodyHandle,
    /// The joint's axis, a unit vector in the parent body's frame.
    pub(super) axis: DVec3,
    pub(super) damping: f64,
    /// The URDF's lower and upper limits [m or rad]; `None` for a fixed joint.
    pub(super) limits: Option<[f64; 2]>,
}

/// The links and joints the step loop reads every step.
#[derive(Debug, Clone, Copy)]
pub(super) struct Named {
    pub(super) carriage: LinkId,
    pub(super) hip_link: LinkId,
    pub(super) ft_sensor: LinkId,
    pub(super) foot: LinkId,
    pub(super) rail: JointId,
    pub(super) hip: JointId,
    pub(super) spring: JointId,
}

/// A foot on the soil: the link its sole is on, the sole's centre in that link's body frame,
/// the link its leg turns about (the leg's axis points from the sole to it, for the face's
/// rake), and its soil laws.
#[derive(Debug, Clone)]
pub struct Foot {
    /// The sole's link.
    pub link: LinkId,
    /// The sole's centre in the link's body frame [m].
    pub base: DVec3,
    /// The link the leg turns about (the testbed's hip link).
    pub toward: LinkId,
    /// The soil laws prepared for this soil and foot.
    pub laws: ContactLaws,
}

/// What never changes during a run: the links and joints from the URDF, the configuration,
/// the soil laws, and the world as built. Shared by every run made from it (see the module
/// docs).
pub struct TestbedModel {
    pub(super) config: TestbedConfig,
    /// Every URDF link by name, sorted by name ([`LinkId`] indexes it).
    pub(super) links: Vec<(String, Link)>,
    /// Every URDF joint by name, parent before child ([`JointId`] indexes it).
    pub(super) joints: Vec<(String, JointInfo)>,
    pub(super) named: Named,
    /// The bodies `step` applies forces to: the spring joint's (its preload) and the foot's.
    pub(super) forced: Vec<RigidBodyHandle>,
    /// The feet on the soil, in [`FootId`](crate::sim::soil_contact::FootId) order, each with
    /// its soil laws (none: a run without soil).
    pub(super) feet: Vec<Foot>,
    /// The foot base centre in the foot's body frame [m].
    pub(super) foot_base: DVec3,
    /// Coulomb friction of the rail's bearings, from the URDF [N].
    pub(super) bearing_friction: f64,
    /// Pre-sliding gains of the carriage's brake, drive and bearings (k [N/m], c [N·s/m]).
    pub(super) carriage_gains: (f64, f64),
    /// The mass moving with the carriage [kg].
    pub(super) moving_mass: f64,
    /// The world at t = 0: every run starts from a copy.
    pub(super) initial: PhysicsWorld,
    /// The soil at t = 0.
    pub(super) initial_soil: SoilState,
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

    /// The feet on the soil, in [`FootId`](crate::sim::soil_contact::FootId) order.
    pub fn feet(&self) -> &[Foot] {
        &self.feet
    }
}
