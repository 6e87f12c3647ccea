//! The walking rover (issue 27): a body and its legs from a vehicle's `[vehicle.rover]`.
//!
//! - this file: each leg's kinematics, forward and inverse, in the body frame (X forward, Y
//!   left, Z up, origin at the body's centre);
//! - [`urdf`]: the rover as a URDF (the testbed's loader refuses its rotated joint origins;
//!   `build` loads it, taking its rotated frames);
//! - [`gait`]: wave, ripple, tripod and the crawl as foot paths in the body frame, and the static
//!   stability margin they leave;
//! - [`config`]: a run's settings; `build`: the URDF into rapier ([`RoverModel`], built once);
//!   [`walk`]: one run ([`RoverRun`]: the servos, the feet on the floor or the soil, the step).
//!
//! - [`drawbar`]: the tether and the drawbar pull protocol, beside LPTPT's; [`climb`]: the
//!   steepest slope a gait climbs, walked.
//! - [`scenario`]: rover scenario files (`scenarios/rover_*.toml`); [`publish`]: a run's
//!   messages for its recording ([`crate::sim::msgs::rover`]).
//!
//! Not yet here (issue 27, visibly unfinished): the cost of transport, touch-down by load, the
//! body's own soil contact, heading control.
//!
//! A leg (see [`testbed_model::data::Rover`]): its hip at (x_h, y_h, 0); the coxa yaws by q₁
//! from the leg's mounting direction (+90° on the left, −90° on the right: outward; about +Z on
//! both sides, so a positive q₁ swings a left leg back and a right leg forward); the femur
//! pitches by q₂ (positive lifts its far end); the tibia by q₃ relative to the femur (positive
//! folds it down). In the leg's vertical plane, at distance r from the hip axis and height z:
//!
//! ```text
//! r = c + f cos q₂ + t cos(q₂ − q₃),   z = f sin q₂ + t sin(q₂ − q₃)
//! ```
//! with c, f, t the coxa, femur and tibia lengths. The sole's centre is the tibia's end.

mod build;
pub mod climb;
pub mod config;
pub mod drawbar;
pub mod gait;
pub mod publish;
pub mod scenario;
pub mod urdf;
pub mod walk;

use std::f64::consts::FRAC_PI_2;

use rapier3d::prelude::{ColliderHandle, MultibodyJointHandle, PhysicsWorld, RigidBodyHandle};
use testbed_model::data::Rover;

use super::math::DVec3;
use super::soil_contact::{ContactLaws, SoilState};
use build::Frame;
pub use build::contact_geometry;
pub use config::{Floor, RoverConfig};
pub use walk::{FootReading, RoverRun};

/// A link of the rover's model, looked up once by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct RoverLinkId(usize);

/// A URDF link of the rover: the rigid body carrying it and its frame there.
#[derive(Debug, Clone, Copy, PartialEq)]
struct RoverPart {
    body: RigidBodyHandle,
    offset: Frame,
    mass: f64,
}

/// Each joint's servo, coxa, femur, tibia: stiffness [N·m/rad] and damping [N·m·s/rad]. The
/// damping is critical for a leg in stance, which moves its share of the body: the leg's own
/// inertia about the joint plus the body's mass over the legs at the foot's lever (a swinging
/// leg is then overdamped; damped on the leg alone, the stance servos rang and the feet
/// scuffed). The motor saturates at the joint's torque limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoGains {
    /// Stiffness per joint.
    pub stiffness: [f64; 3],
    /// Damping per joint.
    pub damping: [f64; 3],
    /// The leg's inertia about each joint at the nominal posture [kg·m²].
    pub inertia: [f64; 3],
    /// With the body's share at the foot [kg·m²].
    pub stance_inertia: [f64; 3],
}

impl ServoGains {
    /// The largest ω dt a servo may have: past it the implicit motor (rapier solves it as a soft
    /// constraint, stable at any gain) no longer follows its own gains: it lags and damps more
    /// than k and c say.
    pub const MAX_OMEGA_DT: f64 = 0.5;

    /// Gains that reach each joint's torque limit at an error of `saturation` [rad], critically
    /// damped; an error naming dt when a servo is too fast for it.
    fn for_rover(rover: &Rover, dt: f64, saturation: f64) -> anyhow::Result<ServoGains> {
        let inertia = leg_inertia(rover);
        let [c, f, t] = rover.links.map(|l| l.length);
        let share = rover.body_mass / rover.legs() as f64;
        let lever = [c + f, f.hypot(t), t];
        let mut g = ServoGains {
            stiffness: [0.0; 3],
            damping: [0.0; 3],
            inertia,
            stance_inertia: std::array::from_fn(|k| inertia[k] + share * lever[k] * lever[k]),
        };
        for k in 0..3 {
            let stiffness = rover.joints[k].torque / saturation;
            let omega = (stiffness / inertia[k]).sqrt();
            if omega * dt > Self::MAX_OMEGA_DT {
                let joint = ["coxa", "femur", "tibia"][k];
                anyhow::bail!(
                    "dt_s = {dt}: the {joint} servo's ω = {omega:.0} rad/s gives ω dt = {:.2}; allowed ≤ {} (a smaller dt, or a larger servo_saturation_rad)",
                    omega * dt,
                    Self::MAX_OMEGA_DT
                );
            }
            g.stiffness[k] = stiffness;
            g.damping[k] = 2.0 * (stiffness * g.stance_inertia[k]).sqrt();
        }
        Ok(g)
    }
}

/// One leg's inertia about its coxa, femur and tibia axes at the nominal posture (femur level,
/// tibia vertical) [kg·m²]: rods for the links, the foot a point at the tibia's end.
pub fn leg_inertia(rover: &Rover) -> [f64; 3] {
    let [c, f, t] = rover.links.map(|l| l.length);
    let [mc, mf, mt] = rover.links.map(|l| l.mass);
    let mp = rover.foot_mass;
    let r = c + f;
    [
        mc * c * c / 3.0 + mf * (c * c + c * f + f * f / 3.0) + (mt + mp) * r * r,
        mf * f * f / 3.0 + mt * (f * f + t * t / 3.0) + mp * (f * f + t * t),
        mt * t * t / 3.0 + mp * t * t,
    ]
}

/// What never changes during a rover run: the rover, its gait, its bodies and joints as built,
/// the feet's soil laws, the world at t = 0 (the mjModel of MuJoCo's split; [`RoverRun`] is
/// the mjData).
pub struct RoverModel {
    /// The vehicle's id.
    pub vehicle: String,
    /// The rover.
    pub rover: Rover,
    /// The gait laid out for its legs.
    pub plan: gait::GaitPlan,
    config: RoverConfig,
    /// Every URDF link by name, sorted ([`RoverLinkId`] indexes it).
    links: Vec<(String, RoverPart)>,
    base: RoverLinkId,
    /// Per leg: the foot link and the tibia link (the leg's axis runs from the sole to the knee).
    feet: Vec<(RoverLinkId, RoverLinkId)>,
    /// Per leg: coxa, femur and tibia joints.
    joints: Vec<[MultibodyJointHandle; 3]>,
    /// On the rigid floor: its collider, the feet's (leg order) and the body's.
    colliders: Option<(ColliderHandle, Vec<ColliderHandle>, ColliderHandle)>,
    /// On the soil: every foot's laws (the feet are alike).
    laws: Option<ContactLaws>,
    /// The servos.
    pub gains: ServoGains,
    /// The vehicle's mass [kg].
    pub mass: f64,
    initial: PhysicsWorld,
    initial_soil: SoilState,
}

impl RoverModel {
    /// The settings.
    pub fn config(&self) -> &RoverConfig {
        &self.config
    }

    /// The names of the URDF links, sorted.
    pub fn link_names(&self) -> impl Iterator<Item = &str> {
        self.links.iter().map(|(n, _)| n.as_str())
    }

    /// The link named `name`.
    pub fn link_id(&self, name: &str) -> Option<RoverLinkId> {
        self.links.iter().position(|(n, _)| n == name).map(RoverLinkId)
    }
}

/// Why a foot position cannot be reached.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum Unreachable {
    /// Farther from the femur joint than femur + tibia, or nearer than their difference.
    #[error(
        "the foot target is {distance:.4} m from the femur joint: the leg reaches {min:.4} to {max:.4} m"
    )]
    Distance {
        /// Distance from the femur joint [m].
        distance: f64,
        /// Reach [m].
        min: f64,
        /// See `min`.
        max: f64,
    },
    /// On the coxa's axis (no yaw defined).
    #[error("the foot target is on the coxa's axis")]
    OnAxis,
}

/// Leg `i`'s mounting yaw [rad]: outward, +90° on the left and −90° on the right.
pub fn mounting_yaw(rover: &Rover, i: usize) -> f64 {
    if rover.is_left(i) { FRAC_PI_2 } else { -FRAC_PI_2 }
}

/// The sole centre of leg `i` in the body frame [m] at joint angles `q` [rad].
pub fn forward(rover: &Rover, i: usize, q: [f64; 3]) -> DVec3 {
    let [c, f, t] = rover.links.map(|l| l.length);
    let [hx, hy] = rover.hips[i];
    let r = c + f * q[1].cos() + t * (q[1] - q[2]).cos();
    let z = f * q[1].sin() + t * (q[1] - q[2]).sin();
    let yaw = mounting_yaw(rover, i) + q[0];
    DVec3::new(hx + r * yaw.cos(), hy + r * yaw.sin(), z)
}

/// The joint angles [rad] that put leg `i`'s sole centre at `p` (body frame) [m], the tibia
/// folded down from the femur (q₃ ≥ 0), the foot outboard of the coxa's axis, q₁ within ±180° of the
/// mounting direction. Joint limits are not
/// applied here: the servo stage clamps and reports them.
pub fn inverse(rover: &Rover, i: usize, p: DVec3) -> Result<[f64; 3], Unreachable> {
    let [c, f, t] = rover.links.map(|l| l.length);
    let [hx, hy] = rover.hips[i];
    let (dx, dy) = (p.x - hx, p.y - hy);
    if dx.hypot(dy) < 1e-12 {
        return Err(Unreachable::OnAxis);
    }
    let q1 = wrap(dy.atan2(dx) - mounting_yaw(rover, i));
    let (r, z) = (dx.hypot(dy) - c, p.z);
    let d2 = r * r + z * z;
    let (min, max) = ((f - t).abs(), f + t);
    let distance = d2.sqrt();
    if !(distance <= max * (1.0 + 1e-12) && distance >= min * (1.0 - 1e-12)) {
        return Err(Unreachable::Distance { distance, min, max });
    }
    let cos_knee = ((d2 - f * f - t * t) / (2.0 * f * t)).clamp(-1.0, 1.0);
    let q3 = cos_knee.acos();
    // The femur's angle: the target's elevation plus the angle the bent tibia takes off it.
    let q2 = wrap(z.atan2(r) + (t * q3.sin()).atan2(f + t * q3.cos()));
    Ok([q1, q2, q3])
}

/// `a` wrapped into (−π, π].
fn wrap(a: f64) -> f64 {
    let w = a.rem_euclid(std::f64::consts::TAU);
    if w > std::f64::consts::PI {
        w - std::f64::consts::TAU
    } else {
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use testbed_model::data::VehicleDb;

    fn safer() -> Rover {
        VehicleDb::builtin()
            .get("safer-1")
            .unwrap()
            .rover
            .clone()
            .unwrap()
    }

    // By hand: SAFER-1's left front leg at q = (0, 0, 90°) has the coxa and femur straight
    // out along +Y and the tibia straight down: the sole at (x_h, y_h + c + f, −t).
    #[test]
    fn the_nominal_posture_by_hand() {
        let r = safer();
        let [c, f, t] = r.links.map(|l| l.length);
        let p = forward(&r, 0, [0.0, 0.0, FRAC_PI_2]);
        let [hx, hy] = r.hips[0];
        assert!((p - DVec3::new(hx, hy + c + f, -t)).length() < 1e-12, "{p}");
        // The right side mirrors it.
        let k = r.legs() / 2;
        let p = forward(&r, k, [0.0, 0.0, FRAC_PI_2]);
        assert!((p - DVec3::new(hx, -hy - c - f, -t)).length() < 1e-12, "{p}");
        // Lifting the femur lifts the foot; yawing the left coxa forward moves it forward.
        assert!(forward(&r, 0, [0.0, 0.2, FRAC_PI_2]).z > -t);
        assert!(forward(&r, 0, [-0.2, 0.0, FRAC_PI_2]).x > hx);
    }

    // A target out of reach is an error naming the reach, not a NaN.
    #[test]
    fn an_unreachable_target_is_an_error() {
        let r = safer();
        let far = DVec3::new(0.0, 1.0, 0.0);
        assert!(matches!(inverse(&r, 0, far), Err(Unreachable::Distance { .. })));
        let [hx, hy] = r.hips[0];
        assert_eq!(
            inverse(&r, 0, DVec3::new(hx, hy, -0.01)),
            Err(Unreachable::OnAxis)
        );
    }

    proptest! {
        // Inverse undoes forward for any posture with the knee above the foot, on every leg.
        #[test]
        fn inverse_undoes_forward(
            leg in 0usize..6,
            q1 in -1.2f64..1.2,
            q2 in -1.2f64..1.2,
            q3 in 0.05f64..3.0,
        ) {
            let r = safer();
            let [c, f, t] = r.links.map(|l| l.length);
            // The foot outboard of the coxa's axis: inboard, the same point is the other
            // solution, the leg yawed half a turn.
            prop_assume!(c + f * q2.cos() + t * (q2 - q3).cos() > 1e-3);
            let p = forward(&r, leg, [q1, q2, q3]);
            let q = inverse(&r, leg, p).unwrap();
            let back = forward(&r, leg, q);
            prop_assert!((back - p).length() < 1e-9, "{p} -> {q:?} -> {back}");
            prop_assert!((q[0] - q1).abs() < 1e-9 && (q[1] - q2).abs() < 1e-7 && (q[2] - q3).abs() < 1e-7, "{q:?}");
        }
    }
}
