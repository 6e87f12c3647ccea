//! One step of the testbed: the rig's servos and actuators, the soil wrench on the foot, then
//! rapier's step.

use super::*;

impl Testbed {
    /// One step: servo and actuators, the soil wrench on each foot, then the rapier step.
    pub fn step(&mut self) -> SoilWrench {
        self.leg_servo();
        self.hip_servo();
        self.apply_preload();
        self.carriage_forces();
        let wrench = self.soil_stage();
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

    /// The soil stage: the bin's clock, then each foot's contact on the one height field and
    /// its wrench applied to the foot's body; returns the rig's foot's wrench (the first),
    /// with its slip.
    fn soil_stage(&mut self) -> SoilWrench {
        // Field borrows, not `&self` methods, past this point: the model is read while the
        // soil state and the bodies are written.
        let model = &*self.model;
        if model.feet.is_empty() {
            return SoilWrench::default();
        }
        self.soil_state.tick();
        let mut first = SoilWrench::default();
        for (k, foot) in model.feet.iter().enumerate() {
            let input = foot_input(model, &self.world, foot);
            let c = soil_contact::step(&foot.laws, &mut self.soil_state, FootId(k), &input);
            let body = &mut self.world.bodies[model.links[foot.link.0].1.body];
            body.add_force_at_point(fvec(c.force), fvec(input.base), false);
            body.add_torque(fvec(c.moment), false);
            if k == 0 {
                first = SoilWrench {
                    contact: c,
                    force: c.force,
                    point: input.base,
                    rotation: input.rotation,
                    moment: c.moment,
                    slip: 0.0,
                };
            }
        }
        first.slip = self.stroke_slip(first.point);
        first
    }

    /// The foot's slip ratio 1 − V/Vt from its velocity over the bin at `base` and the
    /// carriage's (the rig's diagnostic: the soil is not told it).
    fn stroke_slip(&self, base: DVec3) -> f64 {
        let model = &*self.model;
        let foot = &self.world.bodies[model.links[model.named.foot.0].1.body];
        let v = dvec(foot.velocity_at_point(fvec(base))).x;
        let carriage = &self.world.bodies[model.links[model.named.carriage.0].1.body];
        let stroke = v - dvec(carriage.linvel()).x;
        if stroke.abs() > 1e-9 {
            (v / stroke).clamp(0.0, 1.0)
        } else {
            0.0
        }
    }
}

/// A foot's pose this step, as the soil takes it: its sole's centre, its orientation and the
/// unit vector from the sole towards the link its leg turns about.
fn foot_input(model: &TestbedModel, world: &PhysicsWorld, foot: &Foot) -> ContactInput {
    let body = &world.bodies[model.links[foot.link.0].1.body];
    let base = dvec(body.position().transform_point(fvec(foot.base)));
    let toward = model.links[foot.toward.0].1;
    let pivot = dvec(
        world.bodies[toward.body]
            .position()
            .transform_point(fvec(toward.offset)),
    );
    ContactInput {
        base,
        rotation: dquat(*body.rotation()),
        leg_axis: (pivot - base).normalize_or(DVec3::Z),
        dt: model.config.dt,
    }
}
