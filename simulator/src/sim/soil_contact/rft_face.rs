//! The leading face by resistive force theory, for dry cohesionless media ([`FaceLaw::Rft`]).
//!
//! Each strip of the face (one node column, as the wedge's) is a plate element from the sole's
//! edge to the surface beside it, at the leg's rake α, moving into the soil it pushes as the
//! face does (below). Its stress is RFT's element law (Li, Zhang & Goldman, Science 339:1408,
//! 2013, the generic fit of `model/`'s [`rft`](crate::terramech::rft)), σ = ζ α(β, γ) |z| at
//! the depth |z| below the *deformed* surface there (the height field's, trench and berm
//! included):
//!
//! ```text
//! F_k = w_k (d_k / sin α) ζ α(β_f, γ) (d_k / 2)      a strip: its area per width d_k / sin α,
//!                                                   the stress at its mean depth (exact: linear)
//! β_f = π − α                                       the face rises away from the soil it pushes
//! γ = −atan r                                       the motion's angle below the horizontal
//! ```
//! d_k is the strip's depth (the surface at the first node beyond the sole, above the sole's
//! edge), w_k its width. Unlike the wedge, RFT is local: the surface further ahead does not
//! enter, so a pile ahead of the face counts only where it stands against it. Every element
//! moves as the face's point does (the face moves as one rigid element): into the soil it
//! pushes along (1, r) in the push's frame, r the point's rise per unit of push
//! ([`FaceLaws::passive`](super::FaceLaws::passive)'s `rise`: a foot sinking as it pushes,
//! r < 0, meets the soil at γ > 0). The flanks carry nothing (the planar law has no stress on
//! faces parallel to the motion).
//!
//! **In 3-D** ([`FaceLaw::Rft3d`], `face_law = "rft3d"`): the same strips as plate elements of
//! Agarwal, Goldman & Kamrin's 3-D law (`model/`'s [`rft3d`](crate::terramech::rft3d)), and the
//! flanks too, row by row, each a vertical plate whose normal is across the motion:
//!
//! ```text
//! strip:  n̂ = (−s sin α, 0, cos α),  v ∝ (−s, 0, r)    F = σ(n̂, v̂, d_k/2) w_k d_k / sin α
//! flank:  n̂ = (0, ±1, 0),            v ∝ (−s, 0, r)    F = σ(n̂, v̂, d/2) Δl d, per row
//! ```
//! s = ±1 the side the face pushes, σ the law's stress (its medium scaling ξ_n from the soil's
//! density and tan φ, each element's tangential stress capped by the leg's tan δ). The flanks'
//! normal stress is small (0.2 % of ξ_n |z|), so their friction is 0.5–0.7 % of the face's force.
//!
//! [`FaceLaw::Rft`]: super::FaceLaw::Rft
//! [`FaceLaw::Rft3d`]: super::FaceLaw::Rft3d

use crate::terramech::rft::{self, GENERIC};
use crate::terramech::rft3d;

/// A strip's law: the force on a strip `width` wide and `depth` deep [m], (along the face's
/// push, up) [N].
pub(super) trait StripLaw {
    fn force(&self, width: f64, depth: f64) -> (f64, f64);
}

impl StripLaw for RftStrip {
    fn force(&self, width: f64, depth: f64) -> (f64, f64) {
        RftStrip::force(self, width, depth)
    }
}

/// The 3-D law's elements of a face pushing towards `side` (> 0: the rear face, moving back
/// into the soil behind, −x) at rake `rake` [rad]: a strip's face element from the sole's edge
/// to the surface, n̂ = (−s sin α, 0, cos α), and a flank's, n̂ = (0, ±1, 0), both moving along
/// (−s, 0, r); each element's stress at its mean depth over its area (exact: linear in depth).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Rft3dElements {
    /// ξ_n [N/m³].
    pub xi: f64,
    /// The leg's surface friction tan δ.
    pub mu_s: f64,
    /// The side the face pushes (±1).
    pub side: f64,
    /// The rake α [rad].
    pub rake: f64,
    /// The elements' rise r per unit of push [-] (> 0 up).
    pub rise: f64,
}

impl Rft3dElements {
    fn motion(&self) -> rft3d::Vec3 {
        [-self.side.signum(), 0.0, self.rise]
    }

    /// A flank cell's force per length along travel, `outward` its side in Y (±1), `depth` its
    /// depth [m]: (the drag along the face's push, up) [N/m].
    pub(super) fn flank(&self, outward: f64, depth: f64) -> (f64, f64) {
        let s = rft3d::stress(
            [0.0, outward, 0.0],
            self.motion(),
            0.5 * depth,
            self.xi,
            self.mu_s,
        );
        (self.side.signum() * s[0] * depth, s[2] * depth)
    }
}

impl StripLaw for Rft3dElements {
    fn force(&self, width: f64, depth: f64) -> (f64, f64) {
        let (sa, ca) = self.rake.sin_cos();
        let n = [-self.side.signum() * sa, 0.0, ca];
        let s = rft3d::stress(n, self.motion(), 0.5 * depth, self.xi, self.mu_s);
        let area = width * depth / sa;
        (self.side.signum() * s[0] * area, s[2] * area)
    }
}

/// One strip's RFT law at a rake: its stress per depth over its area per width.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct RftStrip {
    /// ζ α(β_f, γ) / (2 sin α): (horizontal, vertical) force per width per depth² [N/m³].
    per_depth2: rft::Alpha,
}

impl RftStrip {
    /// The law of a face at rake `rake` [rad] in a medium of scaling `zeta` [N/m³], the face
    /// moving forward (+x) into the soil it pushes, rising by `rise` [-] per unit of push.
    pub(super) fn new(zeta: f64, rake: f64, rise: f64) -> RftStrip {
        let a = rft::alpha(&GENERIC, element_angle(rake), 1.0, rise);
        // The strip's area per width d / sin α, its stress at its mean depth d / 2 (exact:
        // the stress is linear in depth).
        let s = rft::stress(zeta, a, 0.5 / rake.sin());
        RftStrip { per_depth2: s }
    }

    /// The force on a strip `width` wide and `depth` deep [m]: (along the face's push, up) [N].
    pub(super) fn force(&self, width: f64, depth: f64) -> (f64, f64) {
        let k = width * depth * depth;
        (k * self.per_depth2.x, k * self.per_depth2.z)
    }
}

/// The face's element angle in the fit's frame for a rake `alpha` [rad] (module docs).
fn element_angle(alpha: f64) -> f64 {
    rft::wrap_element_angle(std::f64::consts::PI - alpha)
}

#[cfg(test)]
mod tests {
    use super::*;

    // The strip is the element law times its area: at α = 90° the vertical plate's
    // α = (0.370, 0.037) of Li et al.'s fit over area w d at mean depth d/2.
    #[test]
    fn a_vertical_strip_is_the_plate_of_li_et_al() {
        let (zeta, w, d) = (2.54e5, 1.5e-3, 0.01);
        let (x, z) = RftStrip::new(zeta, std::f64::consts::FRAC_PI_2, 0.0).force(w, d);
        assert!((x / (0.370 * zeta * w * d * d / 2.0) - 1.0).abs() < 1e-3, "{x}");
        assert!((z / (0.037 * zeta * w * d * d / 2.0) - 1.0).abs() < 1e-2, "{z}");
    }

    // A raked face (α < 90°, leaning away from the soil it pushes) takes less, as Reece's.
    #[test]
    fn a_raked_strip_takes_less() {
        let f = |deg: f64| RftStrip::new(1.0, deg.to_radians(), 0.0).force(1.0, 1.0).0;
        assert!(
            f(60.0) < f(90.0) && f(30.0) < f(60.0),
            "{} {} {}",
            f(30.0),
            f(60.0),
            f(90.0)
        );
    }
}
