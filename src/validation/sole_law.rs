//! The sole's normal force against its own element laws integrated along the motion the foot
//! made: a consistency check of the simulated sole (its node grid, the coverage of its edges,
//! when a node records its yield, its reset on leaving contact, and its laws' parameters), not
//! a validation: the reference applies the very law the nodes apply ([`NodeLaws::update`]:
//! Bekker's yield with elastic unloading, the bristle's Janosi–Hanamoto shear, the shear
//! excavation), on lines of nodes 0.05 mm apart along X, to the sole pose the soil read at
//! each step (from /testbed/soil/contact), so that what is compared is the grid's integral of
//! the law over the sole with the law's own, at the pitch, sinking and sliding the stroke made.
//!
//! A sole pitched down towards its leading edge, or rising as it slides, loads only a strip
//! behind that edge (the elastic range σ/K_e is about 0.1 mm): the strip is what a grid of
//! 1.5 mm resolves badly (the simulated sole carried 24 % short of this reference on a stroke's
//! motion before its nodes recorded their yield at their centres' passing), and what a
//! level-sole closed form cannot describe at all.
//!
//! The reference is of the soil's record and unedited laws, whatever the simulated soil's
//! perturbation or mutation, so a wrong law in the simulated soil (no excavation, Bekker's n
//! off) shows as a gap.

use crate::sim::math::{DQuat, DVec3};
use crate::sim::soil_contact::{Node, NodeLaws, reset_shear};
use crate::terramech::FootShape;

/// The reference's node spacing along X [m]: on a recorded stroke's motion (VL1, SAFER-1,
/// slip 0.9, in the window) lines 0.02, 0.05, 0.1 and 0.2 mm apart agree within 1 %.
pub const LINE_SPACING: f64 = 0.05e-3;

/// Strips a disc's sole is cut into across travel (each a line along X of its chord).
const DISC_STRIPS: usize = 24;

/// A sole replayed over lines of nodes along X that apply the nodes' own law to the sole's
/// recorded motion: a rectangle by its centre line times its width (the rig's sole does not
/// roll), a disc by [`DISC_STRIPS`] strips across, each of its chord.
#[derive(Debug, Clone)]
pub struct SoleLine {
    laws: NodeLaws,
    /// Per strip: its offset across [m], its half length along the sole [m] and width [m].
    strips: Vec<(f64, f64, f64)>,
    /// Per strip: the first node's index (node k at (first + k) h) and the nodes, with
    /// whether each was under the sole last step.
    lines: Vec<(i64, Vec<(Node, bool)>)>,
    last: Option<(DVec3, DQuat)>,
}

impl SoleLine {
    /// Lines of untouched nodes [`LINE_SPACING`] apart under a sole of shape `foot`.
    pub fn new(laws: NodeLaws, foot: FootShape) -> SoleLine {
        let strips: Vec<(f64, f64, f64)> = match foot {
            FootShape::Rectangle { length, width } => vec![(0.0, 0.5 * length, width)],
            FootShape::Circle { radius } => {
                let w = 2.0 * radius / DISC_STRIPS as f64;
                (0..DISC_STRIPS)
                    .map(|k| {
                        let y = -radius + (k as f64 + 0.5) * w;
                        (y, (radius * radius - y * y).sqrt(), w)
                    })
                    .collect()
            }
        };
        SoleLine {
            laws,
            lines: vec![(0, Vec::new()); strips.len()],
            strips,
            last: None,
        }
    }

    /// Advances the nodes to the sole at `base` [m] (its centre, bin frame, z up from the
    /// undisturbed surface) turned by `rotation`, and returns the vertical force [N] they carry.
    pub fn step(&mut self, base: DVec3, rotation: DQuat) -> f64 {
        let (ex, ey, n) = (rotation * DVec3::X, rotation * DVec3::Y, rotation * DVec3::Z);
        let (p0, q0) = self.last.unwrap_or((base, rotation));
        self.last = Some((base, rotation));
        let motion = (p0, q0 * rotation.inverse());
        let mut normal = 0.0;
        for (&(y, half, width), line) in self.strips.iter().zip(&mut self.lines) {
            let centre = base + y * ey;
            let half = half * ex.x.abs();
            let sole = Strip {
                base,
                centre,
                half,
                n,
                ex,
            };
            normal += width * advance(&self.laws, line, &sole, motion);
        }
        normal
    }
}

impl SoleLine {
    /// The surface the replayed nodes left at `x` [m] along the strip nearest the sole's
    /// centre line [m, up from the undisturbed surface]; 0 where the line has no node.
    pub fn surface_at(&self, x: f64) -> f64 {
        let nearest = (self.strips.iter().enumerate())
            .min_by(|a, b| a.1.0.abs().total_cmp(&b.1.0.abs()))
            .map_or(0, |(k, _)| k);
        let (first, nodes) = &self.lines[nearest];
        let k = (x / LINE_SPACING).round() as i64 - first;
        usize::try_from(k)
            .ok()
            .and_then(|k| nodes.get(k))
            .map_or(0.0, |(n, _)| n.surface())
    }
}

/// One strip's sole this step: the sole's base, the strip's centre on the sole, its half
/// extent along X [m], the sole's normal and its direction over X.
struct Strip {
    base: DVec3,
    centre: DVec3,
    half: f64,
    n: DVec3,
    ex: DVec3,
}

/// Advances one strip's line of nodes and returns its vertical force per unit width [N/m];
/// `motion` maps a sole point now at p to where it was last step, p0 + back (p − base).
fn advance(laws: &NodeLaws, line: &mut (i64, Vec<(Node, bool)>), s: &Strip, motion: (DVec3, DQuat)) -> f64 {
    let h = LINE_SPACING;
    let lo = ((s.centre.x - s.half) / h).floor() as i64;
    let hi = ((s.centre.x + s.half) / h).ceil() as i64;
    cover(line, lo, hi);
    let (first, nodes) = line;
    let slope = -s.n.x / s.n.z;
    // A node's shear acts along the sole's direction over X, its vertical part τ t_z / n_z
    // per unit of the bin plane, as the simulated sole's does.
    let lift = DVec3::new(1.0, 0.0, slope).normalize().z / s.n.z;
    let (p0, back) = motion;
    let mut normal = 0.0;
    for (k, (node, was)) in nodes.iter_mut().enumerate() {
        let x = (*first + k as i64) as f64 * h;
        let at = DVec3::new(x, s.centre.y, s.centre.z + slope * (x - s.centre.x));
        let z = -at.z;
        // A half-open extent: l / h nodes under the sole whatever its phase on the line.
        let off = x - s.centre.x;
        if off < -s.half || off >= s.half || z <= node.plastic {
            *was = false;
            continue;
        }
        if !*was {
            reset_shear(node, 0.0);
        }
        *was = true;
        let dp = at - (p0 + back * (at - s.base));
        let stress = laws.update(node, z, [s.ex.dot(dp), 0.0], dp.dot(s.n) / s.n.z);
        normal += (stress.sigma + stress.tau * lift) * h;
    }
    normal
}

/// Grows the line to hold nodes lo..=hi.
fn cover((first, nodes): &mut (i64, Vec<(Node, bool)>), lo: i64, hi: i64) {
    if nodes.is_empty() {
        *first = lo;
    }
    if lo < *first {
        let grow = (*first - lo) as usize;
        nodes.splice(0..0, std::iter::repeat_n((Node::default(), false), grow));
        *first = lo;
    }
    let end = *first + nodes.len() as i64;
    if hi >= end {
        nodes.extend(std::iter::repeat_n(
            (Node::default(), false),
            (hi + 1 - end) as usize,
        ));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn laws(excavation: f64) -> NodeLaws {
        NodeLaws {
            bekker_k: 2e6,
            bekker_n: 1.1,
            elastic_modulus: 5e7,
            cohesion: 170.0,
            tan_phi: 0.3,
            shear_k: 1e-3,
            stiffness_ratio: 20.0,
            excavation,
            whole_depth: false,
            linear_shear: false,
            shear_sign: 1.0,
        }
    }

    fn press(line: &mut SoleLine, depth: f64) -> f64 {
        let mut f = 0.0;
        for k in 0..=100 {
            f = line.step(DVec3::new(0.0, 0.0, -depth * k as f64 / 100.0), DQuat::IDENTITY);
        }
        f
    }

    // A level press carries Bekker's k zⁿ A on either shape (the disc's strips sum to its
    // area to 0.3 %: the strips' chords at their centres).
    #[test]
    fn a_level_press_carries_bekker() {
        let disc = FootShape::Circle { radius: 0.006 };
        let rect = FootShape::Rectangle {
            length: 0.010,
            width: 0.0125,
        };
        for (foot, tol) in [(rect, 2e-3), (disc, 5e-3)] {
            let got = press(&mut SoleLine::new(laws(0.0), foot), 0.004);
            let want = 2e6 * 0.004f64.powf(1.1) * foot.area();
            assert!((got / want - 1.0).abs() < tol, "{foot:?}: {got} {want}");
        }
    }

    // The surface the replayed nodes leave: pressed 4 mm and lifted, a level sole leaves its
    // footprint at the nodes' plastic sinkage, z less the elastic σ/K_e, under its length (both
    // shapes: a disc's nearest strip to its centre line); beside it and where the line has no
    // node the surface is the undisturbed one.
    #[test]
    fn a_lifted_sole_leaves_its_footprint_on_the_line() {
        let rect = FootShape::Rectangle {
            length: 0.010,
            width: 0.0125,
        };
        for foot in [rect, FootShape::Circle { radius: 0.005 }] {
            let law = laws(0.0);
            let mut line = SoleLine::new(law, foot);
            press(&mut line, 0.004);
            line.step(DVec3::new(0.0, 0.0, 0.01), DQuat::IDENTITY);
            let sigma = law.bekker_k * 0.004f64.powf(law.bekker_n);
            let want = -(0.004 - sigma / law.elastic_modulus);
            for x in [-0.0049, -0.002, 0.0, 0.0031, 0.0049] {
                let got = line.surface_at(x);
                assert!(
                    (got / want - 1.0).abs() < 1e-9,
                    "{foot:?} at {x}: {got} vs {want}"
                );
            }
            for x in [-0.0052, 0.0051, 0.5, -3.0] {
                assert_eq!(line.surface_at(x), 0.0, "{foot:?} at {x}");
            }
        }
    }

    // Pitched by 30° and pressed (every node loading plastically), the sole covers l cos θ of
    // the line and carries k w ∫ z dx over it, k w l cos θ z_c for n = 1 (z_c at its centre).
    // A frictionless soil: pressed along Z, a pitched sole slides along itself over the nodes,
    // and a bristle's vertical part, τ tan θ, would add to the pressure's (17 % here).
    #[test]
    fn a_pitched_press_covers_the_soles_projection() {
        let (l, w, zc) = (0.010, 0.0125, 0.006);
        let law = NodeLaws {
            bekker_n: 1.0,
            cohesion: 0.0,
            tan_phi: 0.0,
            ..laws(0.0)
        };
        let mut line = SoleLine::new(law, FootShape::Rectangle { length: l, width: w });
        let q = DQuat::from_rotation_y(30f64.to_radians());
        let mut got = 0.0;
        for k in 0..=400 {
            got = line.step(DVec3::new(0.0, 0.0, -zc * k as f64 / 400.0), q);
        }
        let want = 2e6 * w * l * 30f64.to_radians().cos() * zc;
        assert!((got / want - 1.0).abs() < 0.01, "{got} {want}");
    }

    // Slid at a fixed depth far past its length, a level rectangle carries the steady state
    // of the excavation: k zⁿ w ∫₀ˡ e^(−n κ_s j_p(x)) dx with j_p = x − K (1 − e^(−x/K)) / r_s,
    // here by the trapezoidal rule on a fine grid (the law's own closed form, independent of
    // the line's stepping).
    #[test]
    fn a_slid_sole_carries_the_excavations_steady_state() {
        let (l, w, z) = (0.010, 0.0125, 0.004);
        let foot = FootShape::Rectangle { length: l, width: w };
        let law = laws(159.4);
        let mut line = SoleLine::new(law, foot);
        press(&mut line, z);
        let mut got = 0.0;
        for k in 1..=4000 {
            got = line.step(DVec3::new(-10e-6 * k as f64, 0.0, -z), DQuat::IDENTITY);
        }
        let left = |x: f64| {
            let plastic = x - law.shear_k * -(-x / law.shear_k).exp_m1() / law.stiffness_ratio;
            (-law.bekker_n * law.excavation * plastic.max(0.0)).exp()
        };
        let m = 20_000;
        let dx = l / m as f64;
        let integral: f64 = (0..=m)
            .map(|i| if i == 0 || i == m { 0.5 } else { 1.0 } * left(i as f64 * dx) * dx)
            .sum();
        let want = law.bekker_k * z.powf(law.bekker_n) * w * integral;
        assert!((got / want - 1.0).abs() < 0.01, "{got} {want}");
        // Without excavation the same slide carries Bekker's whole load.
        let mut plain = SoleLine::new(laws(0.0), foot);
        press(&mut plain, z);
        let full = (1..=4000)
            .map(|k| plain.step(DVec3::new(-10e-6 * k as f64, 0.0, -z), DQuat::IDENTITY))
            .last()
            .unwrap();
        assert!(full > 1.5 * got, "{full} {got}");
    }

    // Pitched down towards its leading edge by 2°, a slid sole carries on a strip behind it:
    // less than level, and the deeper the pitch the less.
    #[test]
    fn a_pitched_sole_carries_on_a_strip_behind_its_leading_edge() {
        let foot = FootShape::Rectangle {
            length: 0.010,
            width: 0.0125,
        };
        let slid = |deg: f64| {
            let q = DQuat::from_rotation_y(-deg.to_radians());
            let mut line = SoleLine::new(laws(0.0), foot);
            let mut f = 0.0;
            for k in 0..=100 {
                f = line.step(DVec3::new(0.0, 0.0, -0.004 * k as f64 / 100.0), q);
            }
            for k in 1..=3000 {
                f = line.step(DVec3::new(-10e-6 * k as f64, 0.0, -0.004), q);
            }
            f
        };
        let (level, two, five) = (slid(0.0), slid(2.0), slid(5.0));
        assert!(five < two && two < 0.8 * level, "{level} {two} {five}");
    }
}
