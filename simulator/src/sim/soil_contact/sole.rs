//! The sole's geometry in the bin: its footprint's node ranges, the share of a node's cell it
//! covers, and its affine maps over the node offsets for one step.

use super::{ContactInput, ContactLaws, Motion};
use crate::sim::math::{DMat3, DVec3};
use crate::terramech::FootShape;

/// The sole's half extents in the bin plane [m].
pub(super) fn footprint_half_extents(laws: &ContactLaws, input: &ContactInput) -> (f64, f64) {
    let (ex, ey) = (input.rotation * DVec3::X, input.rotation * DVec3::Y);
    match laws.foot {
        FootShape::Rectangle { length, width } => (
            0.5 * (ex.x.abs() * length + ey.x.abs() * width),
            0.5 * (ex.y.abs() * length + ey.y.abs() * width),
        ),
        FootShape::Circle { radius } => (radius, radius),
    }
}

/// The node index ranges the sole's footprint covers.
pub(super) fn footprint(
    laws: &ContactLaws,
    input: &ContactInput,
) -> (std::ops::RangeInclusive<i64>, std::ops::RangeInclusive<i64>) {
    let (hx, hy) = footprint_half_extents(laws, input);
    let h = laws.spacing;
    let p = input.base;
    let lo = |c: f64, e: f64| ((c - e) / h - 0.5).floor() as i64;
    let hi = |c: f64, e: f64| ((c + e) / h + 0.5).ceil() as i64;
    (lo(p.x, hx)..=hi(p.x, hx), lo(p.y, hy)..=hi(p.y, hy))
}

/// The fraction of the cell of the node at sole coordinates (u, v) [m] the sole covers, with
/// the cell's extent (hu, hv) in sole coordinates, and how far inside the sole's edge the
/// node's centre is [m] (negative outside).
pub(super) fn coverage(foot: FootShape, u: f64, v: f64, hu: f64, hv: f64) -> (f64, f64) {
    let ramp = |inside: f64, h: f64| (inside / h + 0.5).clamp(0.0, 1.0);
    match foot {
        FootShape::Rectangle { length, width } => {
            let (du, dv) = (0.5 * length - u.abs(), 0.5 * width - v.abs());
            (ramp(du, hu) * ramp(dv, hv), du.min(dv))
        }
        FootShape::Circle { radius } => {
            let d = radius - (u * u + v * v).sqrt();
            (ramp(d, hu.max(hv)), d)
        }
    }
}

/// Where a node at sole coordinates (u, v) [m], `inside` [m] inside the edge by
/// [`coverage`], starts its shear path as it comes under the sole, having moved by (wu, wv)
/// [m] relative to the sole over the step: at minus the distance the sole's edge still has
/// to slide to reach its centre. A rectangle's edges run square to the rig's motion and
/// `inside` is that distance. A disc's edge meets the soil obliquely away from its centre
/// line, where the radial distance is shorter than the slide (a node starting there shears
/// early: the 8 mm disc's sole carried 4.2-4.9 % short of its own laws); so for a disc, the
/// chord along the node's motion, whatever the foot's yaw or its direction of slide. The
/// radial distance stays where that motion carries no chord to the centre: a node the sole
/// moves away from, one beside its path (a partly covered cell at its side), a sole not
/// sliding (a press); between, over the last cell `h` [m] of half chord, the start moves
/// linearly from the radial to the chord's, so that a node grazing the disc's side starts
/// where its neighbours just off the path do (the two differ by up to the slide still to
/// come there: a step in it turned a rounding of the node's offset into 0.9 % of thrust).
pub(super) fn path_start(
    foot: FootShape,
    (u, v): (f64, f64),
    (wu, wv): (f64, f64),
    inside: f64,
    h: f64,
) -> f64 {
    /// Below this slide over a step [m] the sole is taken as not sliding (0.1 mm/s at 1 ms).
    const STILL: f64 = 1e-7;
    let FootShape::Circle { radius } = foot else {
        return inside;
    };
    let w = wu.hypot(wv);
    if w <= STILL {
        return inside;
    }
    let (along, across) = ((u * wu + v * wv) / w, (u * wv - v * wu) / w);
    if along >= 0.0 || across.abs() >= radius {
        return inside;
    }
    let half_chord = (radius * radius - across * across).sqrt();
    let chord = along + half_chord;
    inside + (chord - inside) * (half_chord / h).min(1.0)
}

/// The sole this step as affine maps of a node's offset (X, Y) from the foot base centre in
/// the bin plane: the sole's height there, its coordinates (u, v) in the foot's frame, and the
/// displacement over the step of the sole's point there. One multiply-add each per node.
/// `t`: the unit directions in the sole's plane along which the nodes' shear acts and is
/// displaced: t₁ over the bin's X (∝ (1, 0, ∂z/∂x)), t₂ = n × t₁ (across; the bin's Y on a
/// level sole). `t_force`: the same over n_z, a node's shear force per unit of its bin-plane
/// area (the stress acting on the sole's area over the node, area / n_z).
pub(super) struct SoleMap {
    pub(super) z: [f64; 2],
    pub(super) u: [f64; 2],
    pub(super) v: [f64; 2],
    pub(super) d0: DVec3,
    pub(super) d: [DVec3; 2],
    pub(super) t: [DVec3; 2],
    pub(super) t_force: [DVec3; 2],
    /// The sole's area over a unit of bin-plane area, 1 / n_z.
    pub(super) area_ratio: f64,
}

impl SoleMap {
    pub(super) fn new(input: &ContactInput, motion: &Motion) -> SoleMap {
        let q = input.rotation;
        let (ex, ey, n) = (q * DVec3::X, q * DVec3::Y, q * DVec3::Z);
        let z = [-n.x / n.z, -n.y / n.z];
        let a = DMat3::IDENTITY - motion.m;
        let t1 = DVec3::new(1.0, 0.0, z[0]).normalize();
        let t = [t1, n.cross(t1)];
        SoleMap {
            z,
            u: [ex.x + ex.z * z[0], ex.y + ex.z * z[1]],
            v: [ey.x + ey.z * z[0], ey.y + ey.z * z[1]],
            d0: a * input.base - motion.t,
            d: [a * DVec3::new(1.0, 0.0, z[0]), a * DVec3::new(0.0, 1.0, z[1])],
            t,
            t_force: [t[0] / n.z, t[1] / n.z],
            area_ratio: 1.0 / n.z,
        }
    }
}
