//! The testbed's mechanism alone in rapier: the frame, carriage, hip link and lower leg of
//! `urdf/testbed.urdf` as one multibody (rail prismatic along x, hip revolute about y, leg
//! prismatic along −z), under braked_slope's gravity, with no motors, no limits, no soil, no sensors and no
//! recording. It is the floor under the testbed's step: what rapier itself costs per step for
//! a chain of this size, which no work outside rapier can go below.
//!
//! Prints the real-time factor of 3 s at dt = 1 ms for 1 and for 4 PGS iterations (the testbed
//! runs 4). `benches/mujoco/compare.sh` runs it beside MuJoCo's bare model (`testbed_mujoco
//! testbed.xml N bare`) for the ratio of the two engines on the same mechanism.
//!
//! Run: `cargo run --release --example rapier_chain [REPEATS]`.

use std::time::Instant;

use rapier3d::prelude::*;

/// Simulated time and step of braked_slope.toml.
pub const DURATION_S: f64 = 3.0;
pub const DT_S: f64 = 1e-3;

/// The chain, with the URDF's masses [kg], diagonal inertias [kg·m²] and joint origins [m];
/// the lower leg carries the fixed-jointed F/T sensor and foot as the testbed welds them
/// (their 15 g added at the leg's centre: the cost per step does not depend on it).
pub fn chain(pgs_iterations: usize) -> PhysicsWorld {
    let mut world = PhysicsWorld::new();
    // braked_slope's gravity: Mars, the bin tilted 10° (the carriage slides down the rail).
    let (g, tilt): (Real, Real) = (3.7207, 10.0f32.to_radians());
    world.gravity = Vector::new(-g * tilt.sin(), 0.0, -g * tilt.cos());
    world.integration_parameters.dt = DT_S as Real;
    // The testbed's settings (src/sim/testbed/build.rs): one substep, no CCD, no stabilization.
    world.integration_parameters.num_solver_iterations = 1;
    world.integration_parameters.num_internal_pgs_iterations = pgs_iterations;
    world.integration_parameters.max_ccd_substeps = 0;
    world.integration_parameters.num_internal_stabilization_iterations = 0;

    let body = |fixed: bool, z: Real, mass: Real, inertia: [Real; 3], com_z: Real| {
        let builder = if fixed {
            RigidBodyBuilder::fixed()
        } else {
            RigidBodyBuilder::dynamic()
        };
        builder
            .translation(Vector::new(0.0, 0.0, z))
            .additional_mass_properties(MassProperties::new(
                Vector::new(0.0, 0.0, com_z),
                mass,
                Vector::new(inertia[0], inertia[1], inertia[2]),
            ))
            .can_sleep(false)
            .build()
    };
    let frame = world
        .bodies
        .insert(body(true, 0.0, 20.0, [0.15, 2.4, 2.55], 0.45));
    let carriage = world
        .bodies
        .insert(body(false, 0.42, 1.0, [0.0035, 0.0013, 0.0045], 0.0));
    let hip_link = world
        .bodies
        .insert(body(false, 0.40, 0.15, [5e-4, 5e-4, 5e-6], -0.1));
    let lower_leg = world
        .bodies
        .insert(body(false, 0.20, 0.045, [2.5e-5, 2.5e-5, 4e-7], -0.05));

    let rail = PrismaticJointBuilder::new(Vector::X)
        .local_anchor1(Vector::new(0.0, 0.0, 0.42))
        .local_anchor2(Vector::ZERO);
    let hip = RevoluteJointBuilder::new(Vector::Y)
        .local_anchor1(Vector::new(0.0, 0.0, -0.02))
        .local_anchor2(Vector::ZERO);
    let leg = PrismaticJointBuilder::new(-Vector::Z)
        .local_anchor1(Vector::new(0.0, 0.0, -0.2))
        .local_anchor2(Vector::ZERO);
    let joints = &mut world.multibody_joints;
    for (parent, child, data) in [
        (frame, carriage, GenericJoint::from(rail)),
        (carriage, hip_link, GenericJoint::from(hip)),
        (hip_link, lower_leg, GenericJoint::from(leg)),
    ] {
        joints
            .insert(parent, child, data, true)
            .expect("a tree: each child has one parent");
    }
    world
}

fn main() {
    let repeats: usize = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(1);
    let steps = (DURATION_S / DT_S).round() as usize;
    for _ in 0..repeats {
        for iterations in [1, 4] {
            let mut world = chain(iterations);
            let t0 = Instant::now();
            for _ in 0..steps {
                world.step();
            }
            let wall = t0.elapsed().as_secs_f64();
            let z = world
                .bodies
                .iter()
                .map(|(_, b)| b.translation().z)
                .fold(Real::MAX, Real::min);
            println!(
                "rapier chain, {iterations} PGS iteration(s): {steps} steps in {:.2} ms, \
                 real-time factor {:.1}; lowest body at z = {z:.3} m",
                wall * 1e3,
                DURATION_S / wall
            );
        }
    }
}
