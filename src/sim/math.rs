//! The one place where rapier's glam math types meet the model's f64 arrays.

use rapier3d::math::{Real, Vector};

/// glam (f32) vector → [f64; 3].
pub fn to_f64(v: Vector) -> [f64; 3] {
    [v.x as f64, v.y as f64, v.z as f64]
}

/// [f64; 3] → glam (f32) vector.
pub fn to_glam(v: [f64; 3]) -> Vector {
    Vector::new(v[0] as Real, v[1] as Real, v[2] as Real)
}
