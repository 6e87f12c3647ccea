//! One rover run: the joint servos driven along the gait's foot paths, each foot on the rigid
//! floor or on the one height field of the soil, then rapier's step.
//!
//! **Foot targets.** Each foot follows its gait path ([`super::gait::GaitPlan::foot`]) about its
//! neutral point (out from its hip by the reach, the hips the body height above the soil) in
//! the body frame, as if the body stood level: a body that pitches or rolls on its planted feet
//! then finds them off their targets, and the servos push it back. (Targets taken through the
//! body's measured attitude, tried first, left its attitude free: any pitch with the feet where
//! they were met them, and SAFER-1 standing still drifted to 29° of pitch.) The stance legs'
//! extension holds the body against sinkage: a common Δ integrated on the hips' height error,
//! and a lean x P − y R integrated on the body's pitch and roll, each at `height_gain`. Inverse
//! kinematics gives each joint's target, clamped to its limits, with a rate from the next
//! step's target.
//!
//! **Servos** are rapier's joint motors (force based, implicit), τ = k (q* − q) + c (q̇* − q̇),
//! saturating at the joint's torque limit ([`super::ServoGains`]).
//!
//! **Feet.** On the rigid floor, rapier's contacts between a ball under each sole and the
//! floor (the normal load read from the contact impulses). On the soil, [`soil_contact::step`]
//! for each foot on the one height field (a foot that steps into an earlier footprint meets
//! it), the wrench applied to the foot's body at the sole's centre. The sole's shear acts in
//! the bin plane; the face and flanks along X only. The body has no soil contact
//! ([`RoverRun::body_touches`] reports it reaching the surface).

use std::sync::Arc;

use rapier3d::prelude::*;

use super::gait::stability_margin;
use super::{RoverLinkId, RoverModel, inverse, mounting_yaw};
use crate::sim::math::{DQuat, DVec3, dquat, dvec, fvec};
use crate::sim::soil_contact::{self, ContactForce, ContactInput, FootId, SoilState};
use crate::sim::world::copy_world;

/// A foot this step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FootReading {
    /// The sole's centre in the world [m].
    pub position: DVec3,
    /// The floor's force on the foot, world frame [N]: the soil's wrench's force; on the rigid
    /// floor only the contact's normal force (its friction is not read).
    pub force: DVec3,
    /// In stance by the gait plan.
    pub planned_stance: bool,
    /// Sinkage of the sole's centre below the undisturbed surface [m] (0 on the rigid floor).
    pub sinkage: f64,
    /// On the soil: the contact's result this step (its Ho, Fd, Fa, Ff, face depth, …).
    pub contact: ContactForce,
}

impl FootReading {
    /// Whether the floor carries the foot: a normal load above `threshold` [N].
    pub fn loaded(&self, threshold: f64) -> bool {
        self.force.z > threshold
    }
}

/// One rover run (the mjData of the split): the rapier world, the soil's memory, time, the
/// height hold's state and the feet's last readings.
pub struct RoverRun {
    model: Arc<RoverModel>,
    /// The rapier world.
    pub world: PhysicsWorld,
    /// The soil (one height field, each foot's contact state); empty on the rigid floor.
    pub soil: SoilState,
    /// Simulated time [s].
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// The stance legs' common extension Δ of the height hold [m].
    pub extension: f64,
    /// The tether's pull on the body, backwards along −X [N] (its load cell reads it).
    pub tether: f64,
    applied_tether: f64,
    /// The lean of the attitude hold: extension per metre forward (P) and per metre left (−R).
    pub lean: [f64; 2],
    /// Each foot, last step.
    pub feet: Vec<FootReading>,
    /// Joint targets clamped to a limit, and foot targets out of reach, counted over the run.
    pub clamped: u64,
    /// See `clamped`.
    pub unreachable: u64,
    /// Joint servos whose torque (k e + c ė) reached the limit, counted over joint-steps.
    pub saturated: u64,
}

impl RoverModel {
    /// The gait's phase at time `t` [s]: 0 while standing, then cycles (0 too when the speed
    /// is 0).
    pub fn phase(&self, t: f64) -> f64 {
        let c = &self.config;
        let walking = (t - c.stand).max(0.0);
        if c.speed == 0.0 {
            0.0
        } else {
            walking / c.period(self.plan.duty)
        }
    }

    /// Leg `i`'s foot target in the body frame at time `t`, the leg extended by `extension` [m].
    pub fn foot_target(&self, i: usize, t: f64, extension: f64) -> DVec3 {
        let c = &self.config;
        let [hx, hy] = self.rover.hips[i];
        let yaw = mounting_yaw(&self.rover, i);
        let neutral = DVec3::new(
            hx + c.reach * yaw.cos(),
            hy + c.reach * yaw.sin(),
            -c.body_height - extension,
        );
        self.plan
            .foot(i, self.phase(t), neutral, c.stride, c.lift, c.sway)
    }

    /// Stands the model's world in its posture at t = 0: the body level with the hips at the
    /// body height, each leg at its first target (every foot then on the floor: a gait's
    /// swing starts on it).
    pub(super) fn stand(&mut self) -> anyhow::Result<()> {
        let mut angles = Vec::with_capacity(self.rover.legs());
        for i in 0..self.rover.legs() {
            let q = inverse(&self.rover, i, self.foot_target(i, 0.0, 0.0)).map_err(|e| {
                let c = &self.config;
                anyhow::anyhow!(
                    "reach_m = {}, body_height_m = {}: leg {i}'s first foot target is out of reach ({e})",
                    c.reach,
                    c.body_height
                )
            })?;
            angles.push(q);
        }
        let h = self.config.body_height as Real;
        let world = &mut self.initial;
        for (leg, q) in self.joints.iter().zip(&angles) {
            for (handle, a) in leg.iter().zip(q) {
                if let Some((mb, link)) = world.multibody_joints.get_mut(*handle)
                    && let Some(l) = mb.link_mut(link)
                {
                    l.joint.apply_displacement(&[*a as Real]);
                }
            }
        }
        if let Some((mb, _)) = world.multibody_joints.get_mut(self.joints[0][0]) {
            mb.root_mut()
                .joint
                .apply_displacement(&[0.0, 0.0, h, 0.0, 0.0, 0.0]);
            mb.forward_kinematics(&world.bodies, false);
            mb.update_rigid_bodies(&mut world.bodies, true);
        }
        // A body's mass properties are rapier's to assemble (its own plus its colliders') at
        // the first step; assembled here, the centre of mass is defined from t = 0.
        for (_, body) in world.bodies.iter_mut() {
            body.recompute_mass_properties_from_colliders(&world.colliders);
        }
        Ok(())
    }

    fn part(&self, id: RoverLinkId) -> super::RoverPart {
        self.links[id.0].1
    }
}

impl RoverRun {
    /// A run from the model's initial state.
    pub fn new(model: Arc<RoverModel>) -> RoverRun {
        let legs = model.rover.legs();
        RoverRun {
            world: copy_world(&model.initial),
            soil: model.initial_soil.clone(),
            time: 0.0,
            steps: 0,
            extension: 0.0,
            lean: [0.0; 2],
            tether: 0.0,
            applied_tether: 0.0,
            feet: vec![FootReading::default(); legs],
            clamped: 0,
            unreachable: 0,
            saturated: 0,
            model,
        }
    }

    /// The model this run steps.
    pub fn model(&self) -> &Arc<RoverModel> {
        &self.model
    }

    /// One step: the servos' targets, the floor's forces on the feet, rapier's step.
    pub fn step(&mut self) {
        self.hold_height();
        self.servo_stage();
        self.soil_stage();
        self.pull_tether();
        self.world.step();
        self.floor_readings();
        self.time += self.model.config.dt;
        self.steps += 1;
    }

    /// The body's pose: the base's origin (the body's centre, the hips' plane) [m] and rotation.
    pub fn body_pose(&self) -> (DVec3, DQuat) {
        let b = &self.world.bodies[self.model.part(self.model.base).body];
        (dvec(b.translation()), dquat(*b.rotation()))
    }

    /// Leg `i`'s sole centre in the world now [m].
    pub fn foot_position(&self, i: usize) -> DVec3 {
        let part = self.model.part(self.model.feet[i].0);
        let body = &self.world.bodies[part.body];
        dvec(body.position().transform_point(fvec(part.offset.position)))
    }

    /// The body's velocity [m/s] (its origin's).
    pub fn body_velocity(&self) -> DVec3 {
        let b = &self.world.bodies[self.model.part(self.model.base).body];
        dvec(b.velocity_at_point(b.translation()))
    }

    /// Leg `i`'s sole centre's velocity in the world now [m/s].
    pub fn foot_velocity(&self, i: usize) -> DVec3 {
        let part = self.model.part(self.model.feet[i].0);
        let body = &self.world.bodies[part.body];
        let point = body.position().transform_point(fvec(part.offset.position));
        dvec(body.velocity_at_point(point))
    }

    /// The rover's weight normal to the floor, m g cos θ [N].
    pub fn weight(&self) -> f64 {
        let c = &self.model.config;
        self.model.mass * c.gravity * c.tilt.cos()
    }

    /// The weight shared by every foot, m g cos θ / n [N] (LPTPT's stance leg carries
    /// m g cos θ / n_stance).
    pub fn equal_share(&self) -> f64 {
        self.weight() / self.feet.len() as f64
    }

    /// The normal load above which a foot counts as carried [N]: 2 % of an equal share.
    pub fn load_threshold(&self) -> f64 {
        0.02 * self.weight() / self.feet.len() as f64
    }

    /// Every URDF link's name and pose in the world (its frame, not its body's centre). The
    /// rotation is renormalised: rapier's single-precision multibody drifts off unit length by
    /// up to about 1e-5 over a walk.
    pub fn link_poses(&self) -> impl Iterator<Item = (&str, (DVec3, DQuat))> {
        self.model.links.iter().map(|(name, part)| {
            let body = &self.world.bodies[part.body];
            let p = dvec(body.position().transform_point(fvec(part.offset.position)));
            let q = (dquat(*body.rotation()) * part.offset.rotation).normalize();
            (name.as_str(), (p, q))
        })
    }

    /// Leg `i`'s joints, coxa, femur, tibia: each angle [rad] and rate [rad/s].
    pub fn joint_states(&self, i: usize) -> [(f64, f64); 3] {
        std::array::from_fn(|k| {
            let handle = self.model.joints[i][k];
            let Some((mb, link)) = self.world.multibody_joints.get(handle) else {
                return (f64::NAN, f64::NAN);
            };
            let l = mb.link(link).expect("a joint's link");
            (
                l.joint.coords()[JointAxis::AngX as usize] as f64,
                mb.joint_velocity(l)[0] as f64,
            )
        })
    }

    /// The rover's rigid bodies, each once (links welded by fixed joints share one).
    fn bodies(&self) -> Vec<&RigidBody> {
        let mut seen: Vec<RigidBodyHandle> = Vec::new();
        for (_, part) in &self.model.links {
            if !seen.contains(&part.body) {
                seen.push(part.body);
            }
        }
        seen.into_iter().map(|h| &self.world.bodies[h]).collect()
    }

    /// The rover's mass as rapier carries it [kg].
    pub fn mass(&self) -> f64 {
        self.bodies().iter().map(|b| b.mass() as f64).sum()
    }

    /// The whole rover's centre of mass [m] and linear momentum [kg·m/s].
    pub fn centre_of_mass(&self) -> (DVec3, DVec3) {
        let (mut m, mut mc, mut p) = (0.0, DVec3::ZERO, DVec3::ZERO);
        for b in self.bodies() {
            let (mass, com) = (b.mass() as f64, b.center_of_mass());
            m += mass;
            mc += mass * dvec(com);
            p += mass * dvec(b.velocity_at_point(com));
        }
        (mc / m, p)
    }

    /// Yaw, pitch and roll of the body [rad] (Z, then Y, then X).
    pub fn body_attitude(&self) -> [f64; 3] {
        let (_, q) = self.body_pose();
        let (yaw, pitch, roll) = q.to_euler(rapier3d::glamx::EulerRot::ZYX);
        [yaw, pitch, roll]
    }

    /// The static stability margin now [m]: of the ground projection of the centre of mass
    /// within the feet carrying more than `threshold` [N] ([`stability_margin`]).
    pub fn stability_margin(&self, threshold: f64) -> f64 {
        let (com, _) = self.centre_of_mass();
        let feet: Vec<[f64; 2]> = self
            .feet
            .iter()
            .filter(|f| f.loaded(threshold))
            .map(|f| [f.position.x - com.x, f.position.y - com.y])
            .collect();
        stability_margin(&feet)
    }

    /// Whether the body box touches the floor: its lowest corner below the undisturbed surface
    /// (z = 0; the soil's moved surface is not consulted) or, on the rigid floor, in contact.
    pub fn body_touches(&self) -> bool {
        if let Some((floor, _, body)) = &self.model.colliders {
            let pair = self.world.narrow_phase.contact_pair(*floor, *body);
            return pair.is_some_and(|p| p.has_any_active_contact());
        }
        let (p, q) = self.body_pose();
        let [l, w, h] = self.model.rover.body_size;
        let corners = (0..8).map(|k| {
            let s = |bit: usize| if k >> bit & 1 == 1 { 0.5 } else { -0.5 };
            p + q * DVec3::new(s(0) * l, s(1) * w, s(2) * h)
        });
        corners.map(|c| c.z).fold(f64::INFINITY, f64::min) < 0.0
    }

    /// The height and attitude hold: Δ grows while the hips are below the body height, the lean
    /// while the body pitches nose down (front legs extend) or rolls left side up (left legs
    /// shorten).
    fn hold_height(&mut self) {
        let c = &self.model.config;
        let (p, _) = self.body_pose();
        let [_, pitch, roll] = self.body_attitude();
        let limit = 0.5 * self.model.rover.links[2].length;
        let k = c.height_gain * c.dt;
        self.extension = (self.extension + k * (c.body_height - p.z)).clamp(-limit, limit);
        let tilt = 0.5;
        self.lean[0] = (self.lean[0] + k * pitch.tan()).clamp(-tilt, tilt);
        self.lean[1] = (self.lean[1] - k * roll.tan()).clamp(-tilt, tilt);
    }

    /// Leg `i`'s joint targets at time `t`: its target in the body frame, by inverse
    /// kinematics, clamped to the limits; `None` out of reach.
    fn joint_targets(&self, i: usize, t: f64) -> Option<([f64; 3], bool)> {
        let [hx, hy] = self.model.rover.hips[i];
        let extension = self.extension + self.lean[0] * hx + self.lean[1] * hy;
        let p = self.model.foot_target(i, t, extension);
        let q = inverse(&self.model.rover, i, p).ok()?;
        let mut clamped = false;
        let mut out = [0.0; 3];
        for k in 0..3 {
            let j = self.model.rover.joints[k];
            out[k] = q[k].clamp(j.lower, j.upper);
            clamped |= out[k] != q[k];
        }
        Some((out, clamped))
    }

    /// Sets every joint motor's target and rate from the gait (see the module docs).
    fn servo_stage(&mut self) {
        let (t, dt) = (self.time, self.model.config.dt);
        let gains = self.model.gains;
        for i in 0..self.model.rover.legs() {
            let (Some((now, clamped)), Some((next, _))) =
                (self.joint_targets(i, t), self.joint_targets(i, t + dt))
            else {
                self.unreachable += 1;
                continue;
            };
            self.clamped += clamped as u64;
            let states = self.joint_states(i);
            for (k, (q, v)) in states.into_iter().enumerate() {
                let handle = self.model.joints[i][k];
                let Some((mb, link)) = self.world.multibody_joints.get_mut(handle) else {
                    continue;
                };
                let rate = (next[k] - now[k]) / dt;
                let torque = gains.stiffness[k] * (now[k] - q) + gains.damping[k] * (rate - v);
                self.saturated += (torque.abs() >= self.model.rover.joints[k].torque) as u64;
                let joint = &mut mb.link_mut(link).expect("a joint's link").joint.data;
                joint.set_motor(
                    JointAxis::AngX,
                    now[k] as Real,
                    rate as Real,
                    gains.stiffness[k] as Real,
                    gains.damping[k] as Real,
                );
            }
        }
    }

    /// The tether's pull at the body's centre, along −X (the bin's rails, not the body's
    /// heading), set on the body when it changes (rapier keeps user forces until reset).
    fn pull_tether(&mut self) {
        if self.tether == self.applied_tether {
            // (rapier keeps it; touching the body would mark it changed for nothing)
            return;
        }
        let body = &mut self.world.bodies[self.model.part(self.model.base).body];
        body.reset_forces(false);
        body.add_force(fvec(DVec3::new(-self.tether, 0.0, 0.0)), false);
        self.applied_tether = self.tether;
    }

    /// On the soil: each foot's contact on the one height field, its wrench on the foot's body.
    fn soil_stage(&mut self) {
        let model = &*self.model;
        let Some(laws) = &model.laws else {
            return;
        };
        self.soil.tick();
        for (k, &(foot, tibia)) in model.feet.iter().enumerate() {
            let part = model.part(foot);
            let body = &self.world.bodies[part.body];
            let pose = body.position();
            let base = dvec(pose.transform_point(fvec(part.offset.position)));
            let rotation = dquat(*body.rotation()) * part.offset.rotation;
            let knee_part = model.part(tibia);
            let knee = dvec(self.world.bodies[knee_part.body].translation());
            let input = ContactInput {
                base,
                rotation,
                leg_axis: (knee - base).normalize_or(DVec3::Z),
                dt: model.config.dt,
            };
            let c = soil_contact::step(laws, &mut self.soil, FootId(k), &input);
            let body = &mut self.world.bodies[part.body];
            body.reset_forces(false);
            body.reset_torques(false);
            body.add_force_at_point(fvec(c.force), fvec(base), false);
            body.add_torque(fvec(c.moment), false);
            self.feet[k].force = c.force;
            self.feet[k].sinkage = c.sinkage;
            self.feet[k].contact = c;
        }
    }

    /// Each foot's position and plan after the step, and on the rigid floor its contact force.
    fn floor_readings(&mut self) {
        let model = &*self.model;
        let phase = model.phase(self.time + model.config.dt);
        for k in 0..model.feet.len() {
            self.feet[k].position = self.foot_position(k);
            self.feet[k].planned_stance = model.plan.leg(k, phase).0;
            if let Some((floor, feet, _)) = &model.colliders {
                let pair = self.world.narrow_phase.contact_pair(*floor, feet[k]);
                let impulse = pair.map_or(DVec3::ZERO, |p| dvec(p.total_impulse()));
                // The contact normal points from the pair's first collider to its second, and
                // the normal impulse pushes the second along it (friction is not included).
                let sign = match pair {
                    Some(p) if p.collider1 == *floor => 1.0,
                    _ => -1.0,
                };
                self.feet[k].force = sign * impulse / model.config.dt;
            }
        }
    }
}
