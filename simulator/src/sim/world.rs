//! What the testbed and the rover share of a rapier world.

use rapier3d::prelude::PhysicsWorld;

/// A copy of a world's state. rapier's pipelines are workspaces, rebuilt on the next step,
/// so a fresh one continues the copy exactly as the original would (a test checks it).
pub fn copy_world(w: &PhysicsWorld) -> PhysicsWorld {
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
