//! The one place where rapier's f32 glam types meet the simulator's f64 vectors and rotations:
//! glam's `DVec3` and `DQuat`, of the glam version rapier itself uses (through glamx).

pub use rapier3d::glamx::{DMat3, DQuat, DVec3};
use rapier3d::math::{Rotation, Vector};

/// rapier's f32 vector as f64.
pub fn dvec(v: Vector) -> DVec3 {
    v.as_dvec3()
}

/// An f64 vector as rapier's f32 one.
pub fn fvec(v: DVec3) -> Vector {
    v.as_vec3()
}

/// rapier's f32 rotation as f64.
pub fn dquat(q: Rotation) -> DQuat {
    q.as_dquat()
}
