//! The rover's gaits as foot paths in the body frame (issue 27), and the static stability
//! margin they leave.
//!
//! A gait is a cycle of period T in which each leg is in stance for the duty factor β of it,
//! starting at its own phase offset: wave (β = (n − 1)/n, one leg in swing at a time, back to
//! front on one side, then the other), ripple (β = 2/3, six legs: a wave on each side, the
//! sides half a cycle apart, so two legs swing at once, one a side), tripod (β = 1/2, alternate legs together). In stance the foot moves
//! back in a straight line at the commanded body speed v; in swing it returns forward,
//! x = −S/2 + S g(s) with g the cubic Hermite from 0 to 1 whose slope at both ends is the
//! stance's, −(1 − β)/β (s the swing's phase; the tripod's path, at slope −1, overshoots ±S/2
//! by 4.4 % of S), lifted by h (1 − cos 2πs) / 2. So the
//! foot leaves and meets the ground at rest on the ground (moving back at v relative to the
//! body, as in stance) and with no vertical speed: the path's velocity is continuous at both
//! changeovers. (A cycloid in x, at rest relative to the body at its ends, was tried first:
//! each lifting foot, still loaded, was dragged forward at v over the ground and the planted
//! feet slid back against it; SAFER-1's wave on a rigid floor lost 11 % of its speed.) The
//! stride is the stance's travel, S = v β T, centred on the leg's neutral foot position.
//!
//! The static stability margin: the distance from the body's centre of mass, projected on the
//! ground, to the nearest edge of the convex hull of the feet in stance (negative outside it;
//! Song & Waldron, *Machines that Walk*, 1989). The body's centre is taken as the centre of
//! mass: the legs are symmetric about it, so their masses move it by less than a stride times
//! the legs' share of the mass.

use std::f64::consts::PI;

use super::super::math::DVec3;

/// The gaits a rover walks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RoverGait {
    /// One leg in swing at a time: β = (n − 1)/n.
    Wave,
    /// Six legs: two in swing, one on each side: β = 2/3.
    Ripple,
    /// Alternate legs together: β = 1/2.
    Tripod,
    /// Four legs: the wave's swing order (left back, left front, right back, right front)
    /// at β = 5/6, so that all four feet are down for a twelfth of the cycle before each
    /// swing. The quadruped's wave at β = 3/4 is not statically stable: at each changeover
    /// from one side to the other the centre lies on the diagonal both support triangles
    /// share, a margin of zero (McGhee & Frank, Math. Biosci. 3, 1968); any β > 3/4 lifts it
    /// off that diagonal.
    Crawl,
}

impl RoverGait {
    /// The gait LPTPT sums the legs of: the crawl as the wave (n − 1 legs in stance, the
    /// fewest the crawl has down).
    pub fn model_gait(self) -> testbed_model::terramech::Gait {
        use testbed_model::terramech::Gait;
        match self {
            RoverGait::Wave | RoverGait::Crawl => Gait::Wave,
            RoverGait::Ripple => Gait::Ripple,
            RoverGait::Tripod => Gait::Tripod,
        }
    }

    /// The gait's name in scenarios, on the command line and in recordings.
    pub fn name(self) -> &'static str {
        match self {
            RoverGait::Wave => "wave",
            RoverGait::Ripple => "ripple",
            RoverGait::Tripod => "tripod",
            RoverGait::Crawl => "crawl",
        }
    }
}

/// The crawl's duty factor: each swing a sixth of the cycle, the four swings a quarter apart.
pub const CRAWL_DUTY: f64 = 5.0 / 6.0;

/// A gait laid out for a rover of `legs` legs (left front to back, then right).
#[derive(Debug, Clone, PartialEq)]
pub struct GaitPlan {
    /// Duty factor β.
    pub duty: f64,
    /// Each leg's phase offset in the cycle, in [0, 1): its stance starts there.
    pub offsets: Vec<f64>,
    /// The crawl's: the phase at which its body sways across the centre line to the left,
    /// half a cycle before it sways back ([`GaitPlan::sway`]); none for the other gaits.
    pub sway_phase: Option<f64>,
}

impl GaitPlan {
    /// `gait` for `legs` legs; an error naming what it needs when it has no layout for them.
    pub fn new(gait: RoverGait, legs: usize) -> Result<GaitPlan, String> {
        if legs < 4 || legs % 2 != 0 {
            return Err(format!("a rover needs an even number of legs, 4 or more: {legs}"));
        }
        let per_side = legs / 2;
        let n = legs as f64;
        // The swing order of the wave: the left side back to front, then the right.
        let wave_slot = |i: usize| {
            let (side, k) = (i / per_side, i % per_side);
            (side * per_side + (per_side - 1 - k)) as f64
        };
        Ok(match gait {
            RoverGait::Wave => GaitPlan {
                duty: (n - 1.0) / n,
                // Leg in slot j swings over [j/n, (j+1)/n): its stance starts at (j+1)/n.
                offsets: (0..legs).map(|i| ((wave_slot(i) + 1.0) / n).fract()).collect(),
                sway_phase: None,
            },
            RoverGait::Ripple => {
                if legs != 6 {
                    return Err(format!("the ripple gait is laid out for six legs, not {legs}"));
                }
                // Each side a wave of its three legs (swings a third of the cycle apart), the
                // sides half a cycle apart: the two back (or front) legs never swing together.
                // (Half a swing apart, tried first, lifts both back legs for a sixth of the
                // cycle: a 3.2 mm margin on SAFER-1, under the tripod's.)
                let slot =
                    |i: usize| (per_side - 1 - i % per_side) as f64 / 3.0 + 0.5 * (i / per_side) as f64;
                GaitPlan {
                    duty: 2.0 / 3.0,
                    offsets: (0..legs).map(|i| (slot(i) + 1.0 / 3.0).fract()).collect(),
                    sway_phase: None,
                }
            }
            RoverGait::Crawl => {
                if legs != 4 {
                    return Err(format!("the crawl is laid out for four legs, not {legs}"));
                }
                // The wave's slots, each swing ending where the wave's would: the left legs
                // swing in the cycle's first half, the right ones in its second; the body
                // crosses to the left in the middle of the four-foot support between the
                // left front's landing (1/2) and the right back's lift-off.
                GaitPlan {
                    duty: CRAWL_DUTY,
                    offsets: (0..legs).map(|i| ((wave_slot(i) + 1.0) / n).fract()).collect(),
                    sway_phase: Some(0.5 + 0.5 * (0.25 - (1.0 - CRAWL_DUTY))),
                }
            }
            RoverGait::Tripod => GaitPlan {
                duty: 0.5,
                // Left front with right middle with left back…: alternate legs along each side,
                // the sides in opposition.
                offsets: (0..legs)
                    .map(|i| 0.5 * (((i % per_side) + i / per_side) % 2) as f64)
                    .collect(),
                sway_phase: None,
            },
        })
    }

    /// Leg `i` at cycle phase `phase` (any real; the cycle repeats): in stance, and how far
    /// through its stance or swing, in [0, 1).
    pub fn leg(&self, i: usize, phase: f64) -> (bool, f64) {
        let u = (phase - self.offsets[i]).rem_euclid(1.0);
        if u < self.duty {
            (true, u / self.duty)
        } else {
            (false, (u - self.duty) / (1.0 - self.duty))
        }
    }

    /// The body's sway across travel at `phase`, a fraction of its amplitude in [−1, 1]
    /// (positive: the body to the left of its path): towards the side whose legs are down
    /// while the other side's swing, crossing over in the four-foot supports between; a
    /// sine flattened by tanh(k sin)/tanh(k), k = 2, so the body holds its side for most of
    /// each swing. 0 for the gaits that do not sway.
    pub fn sway(&self, phase: f64) -> f64 {
        const K: f64 = 2.0;
        self.sway_phase.map_or(0.0, |c| {
            let s = (2.0 * PI * (phase - c)).sin();
            (K * s).tanh() / K.tanh()
        })
    }

    /// The legs in stance at `phase`.
    pub fn in_stance(&self, phase: f64) -> usize {
        (0..self.offsets.len()).filter(|&i| self.leg(i, phase).0).count()
    }

    /// Leg `i`'s foot target in the body frame [m] at `phase`, for neutral position `neutral`,
    /// stride `stride` [m], swing lift `lift` [m] and sway amplitude `sway` [m] (the body
    /// swaying by s to the left is each foot moving by s to the right under it).
    pub fn foot(&self, i: usize, phase: f64, neutral: DVec3, stride: f64, lift: f64, sway: f64) -> DVec3 {
        let neutral = neutral - DVec3::new(0.0, sway * self.sway(phase), 0.0);
        let (stance, s) = self.leg(i, phase);
        if stance {
            neutral + DVec3::new(0.5 * stride - stride * s, 0.0, 0.0)
        } else {
            let a = 2.0 * PI * s;
            // Hermite basis: h01 = s²(3 − 2s) from 0 to 1; h10 + h11 = s(1 − s)(1 − 2s) carries
            // the two end slopes, both −a.
            let slope = (1.0 - self.duty) / self.duty;
            let g = s * s * (3.0 - 2.0 * s) - slope * s * (1.0 - s) * (1.0 - 2.0 * s);
            neutral + DVec3::new(-0.5 * stride + stride * g, 0.0, 0.5 * lift * (1.0 - a.cos()))
        }
    }
}

/// The static stability margin [m] of the feet `feet` (ground-plane x, y) about the origin:
/// the distance to the nearest edge of their convex hull; outside it, the worst edge's signed
/// distance (negative; not the Euclidean distance to the hull); −∞ for fewer than three feet
/// or feet on one line.
pub fn stability_margin(feet: &[[f64; 2]]) -> f64 {
    let hull = convex_hull(feet);
    if hull.len() < 3 {
        return f64::NEG_INFINITY;
    }
    let mut margin = f64::INFINITY;
    for k in 0..hull.len() {
        let (a, b) = (hull[k], hull[(k + 1) % hull.len()]);
        let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
        // Counter-clockwise hull: the origin's signed distance to the edge's left.
        let d = (ex * (-a[1]) - ey * (-a[0])) / ex.hypot(ey);
        margin = margin.min(d);
    }
    margin
}

/// The convex hull, counter-clockwise (Andrew's monotone chain): the lower chain left to
/// right, then the upper one right to left, each without its last point (the other's first).
fn convex_hull(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut p = points.to_vec();
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let mut hull = chain(p.iter().copied());
    hull.extend(chain(p.iter().rev().copied()));
    hull
}

/// One chain of the monotone-chain hull over `points` in order: only left turns kept, the
/// last point dropped.
fn chain(points: impl Iterator<Item = [f64; 2]>) -> Vec<[f64; 2]> {
    let cross =
        |o: [f64; 2], a: [f64; 2], b: [f64; 2]| (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
    let mut c: Vec<[f64; 2]> = Vec::new();
    for q in points {
        while c.len() >= 2 && cross(c[c.len() - 2], c[c.len() - 1], q) <= 0.0 {
            c.pop();
        }
        c.push(q);
    }
    c.pop();
    c
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::rover::forward;
    use proptest::prelude::*;
    use std::f64::consts::FRAC_PI_2;
    use testbed_model::data::VehicleDb;

    // Away from the instants a leg changes over, the wave keeps n − 1 feet down, the ripple
    // four of six, the tripod half: the count the paper's gait summation assumes.
    #[test]
    fn each_gait_keeps_its_legs_in_stance() {
        for (gait, legs, want) in [
            (RoverGait::Wave, 6, 5),
            (RoverGait::Wave, 8, 7),
            (RoverGait::Wave, 4, 3),
            (RoverGait::Ripple, 6, 4),
            (RoverGait::Tripod, 6, 3),
            (RoverGait::Tripod, 4, 2),
        ] {
            let plan = GaitPlan::new(gait, legs).unwrap();
            for k in 0..997 {
                // Off the changeover instants (multiples of a twenty-fourth or an eighth).
                let phase = (k as f64 + 0.37) / 997.0;
                assert_eq!(plan.in_stance(phase), want, "{gait:?} {legs} legs at {phase}");
            }
        }
        assert!(GaitPlan::new(RoverGait::Ripple, 8).is_err());
        assert!(GaitPlan::new(RoverGait::Wave, 5).is_err());
        assert!(GaitPlan::new(RoverGait::Crawl, 6).is_err());
    }

    // The crawl: one leg in swing at a time, for a sixth of the cycle each, the four swings a
    // quarter apart in the wave's order; so all four feet are down for a third of the cycle
    // (four twelfths), three for the rest.
    #[test]
    fn the_crawl_has_four_feet_down_a_third_of_the_time() {
        let plan = GaitPlan::new(RoverGait::Crawl, 4).unwrap();
        let n = 9973;
        let mut count = [0usize; 5];
        for k in 0..n {
            count[plan.in_stance((k as f64 + 0.37) / n as f64)] += 1;
        }
        assert_eq!(count[..3], [0, 0, 0], "{count:?}");
        let four = count[4] as f64 / n as f64;
        assert!((four - 1.0 / 3.0).abs() < 2e-3, "{count:?}");
        let wave = GaitPlan::new(RoverGait::Wave, 4).unwrap();
        for i in 0..4 {
            // The same swing order as the wave: each swing ends where the wave's does.
            let end = |p: &GaitPlan| (p.offsets[i] + 1.0).rem_euclid(1.0);
            assert!((end(&plan) - end(&wave)).abs() < 1e-12, "leg {i}");
        }
        assert_eq!(
            RoverGait::Crawl.model_gait(),
            testbed_model::terramech::Gait::Wave
        );
    }

    // The tripod's stance sets: left front, right middle, left back, then the others.
    #[test]
    fn the_tripods_alternate() {
        let plan = GaitPlan::new(RoverGait::Tripod, 6).unwrap();
        let down: Vec<bool> = (0..6).map(|i| plan.leg(i, 0.25).0).collect();
        assert_eq!(down, [true, false, true, false, true, false]);
    }

    // Where stance and swing meet, the path and its velocity are continuous (the foot at rest
    // on the ground: moving back at the stance's rate relative to the body) and the foot has no
    // vertical speed; mid-swing it moves forward and is lifted: every leg, every gait. Catches
    // a swing at rest relative to the body at its ends (the cycloid tried first).
    #[test]
    fn the_path_and_its_velocity_are_continuous_where_stance_and_swing_meet() {
        let (neutral, stride, lift, e) = (DVec3::new(0.1, 0.1, -0.07), 0.03, 0.02, 1e-9);
        for gait in [RoverGait::Wave, RoverGait::Ripple, RoverGait::Tripod] {
            let plan = GaitPlan::new(gait, 6).unwrap();
            let at = |i: usize, phase: f64| plan.foot(i, phase, neutral, stride, lift, 0.0);
            let stance_rate = -stride / plan.duty;
            for i in 0..6 {
                let (down, up) = (plan.offsets[i], plan.offsets[i] + plan.duty);
                for t in [down, up] {
                    let (a, b) = (at(i, t - e), at(i, t + e));
                    assert!((b - a).length() < 1e-6, "{gait:?} leg {i} at {t}: {a} -> {b}");
                    let h = 1e-6;
                    for v in [
                        (at(i, t - 0.5 * e) - at(i, t - h)) / h,
                        (at(i, t + h) - at(i, t + 0.5 * e)) / h,
                    ] {
                        assert!(
                            (v.x - stance_rate).abs() < 1e-3 * stride / plan.duty,
                            "{gait:?} leg {i} at {t}: {v}"
                        );
                        assert!(v.z.abs() < 1e-3, "{gait:?} leg {i} at {t}: {v}");
                    }
                }
                let mid = up + 0.5 * (1.0 - plan.duty);
                let (s0, s1) = (at(i, mid), at(i, mid + 0.01 * (1.0 - plan.duty)));
                assert!(
                    s1.x > s0.x && s0.z > neutral.z,
                    "{gait:?} leg {i}: swing {s0} -> {s1}"
                );
            }
        }
    }

    // The swing order: on each side the back leg first, then forward (wave and ripple).
    #[test]
    fn the_waves_run_back_to_front() {
        for gait in [RoverGait::Wave, RoverGait::Ripple] {
            let plan = GaitPlan::new(gait, 6).unwrap();
            let swing = |i: usize| (plan.offsets[i] + plan.duty).rem_euclid(1.0);
            for side in [0, 3] {
                let (front, middle, back) = (swing(side), swing(side + 1), swing(side + 2));
                // Cyclically: back, then middle, then front.
                let after = |a: f64, b: f64| (b - a).rem_euclid(1.0);
                assert!(
                    after(back, middle) < after(back, front),
                    "{gait:?} side {side}: {back} {middle} {front}"
                );
            }
        }
    }

    proptest! {
        // A foot in stance moves back at the body's speed (stride / stance time), in every gait.
        #[test]
        fn stance_moves_back_at_the_body_speed(leg in 0usize..6, phase in 0.0f64..1.0, g in 0usize..3) {
            let gait = [RoverGait::Wave, RoverGait::Ripple, RoverGait::Tripod][g];
            let plan = GaitPlan::new(gait, 6).unwrap();
            let (neutral, stride, lift) = (DVec3::new(0.1, 0.1, -0.07), 0.03, 0.02);
            let h = 1e-7;
            let (a, b) = (plan.foot(leg, phase, neutral, stride, lift, 0.0), plan.foot(leg, phase + h, neutral, stride, lift, 0.0));
            if plan.leg(leg, phase).0 && plan.leg(leg, phase + h).0 {
                // d x / d phase = −stride / duty: in time, −v.
                prop_assert!(((b.x - a.x) / h + stride / plan.duty).abs() < 1e-5);
                prop_assert!((b.z - a.z).abs() < 1e-12);
            }
        }
    }

    // Gated for issue 27: SAFER-1 at its nominal posture (femur level, tibia down), walking a
    // stride of a quarter of the leg's reach, keeps its centre inside the support polygon at
    // every instant of each gait, and more feet down give more margin: measured worst margins
    // wave 31.7 mm, ripple 26.1 mm, tripod 16.8 mm. Catches a ripple whose two sides swing half
    // a swing apart (both back legs up together: 3.2 mm, under the tripod's).
    #[test]
    fn the_wave_and_the_ripple_are_statically_stable() {
        let mut margins = Vec::new();
        for gait in [RoverGait::Wave, RoverGait::Ripple, RoverGait::Tripod] {
            let worst = worst_margin("safer-1", gait);
            eprintln!("{gait:?}: worst static stability margin {:.1} mm", worst * 1e3);
            assert!(worst > 0.0, "{gait:?}: margin {worst}");
            margins.push(worst);
        }
        assert!(margins[0] > margins[1] && margins[1] > margins[2], "{margins:?}");
    }

    /// The worst static stability margin [m] over one cycle of `gait` for vehicle `id` at its
    /// nominal posture (femur level, tibia down) and a stride of a quarter of the leg's reach.
    fn worst_margin(id: &str, gait: RoverGait) -> f64 {
        let rover = VehicleDb::builtin().get(id).unwrap().rover.clone().unwrap();
        let floor = crate::sim::rover::Floor::Rigid { friction: 0.8 };
        let sway = crate::sim::rover::RoverConfig::for_rover(&rover, gait, floor, 9.81).sway;
        let legs = rover.legs();
        let stride = 0.25 * (rover.links[1].length + rover.links[2].length);
        let neutral: Vec<DVec3> = (0..legs)
            .map(|i| forward(&rover, i, [0.0, 0.0, FRAC_PI_2]))
            .collect();
        let plan = GaitPlan::new(gait, legs).unwrap();
        let mut worst = f64::INFINITY;
        for k in 0..4000 {
            let phase = (k as f64 + 0.5) / 4000.0;
            let feet: Vec<[f64; 2]> = (0..legs)
                .filter(|&i| plan.leg(i, phase).0)
                .map(|i| {
                    let p = plan.foot(i, phase, neutral[i], stride, 0.01, sway);
                    [p.x, p.y]
                })
                .collect();
            worst = worst.min(stability_margin(&feet));
        }
        worst
    }

    // The octopod's wave and the quadruped's crawl keep the centre inside the support polygon
    // at every instant (gated, issue 27); the quadruped's wave does not: at β = 3/4 its margin
    // touches zero at the changeovers from one side to the other (McGhee & Frank 1968). The
    // crawl's β = 5/6 lifts it to 1.3 mm (the centre off the diagonal by about (β − 3/4) of
    // the stride), too little for legs that are a fifth of the mass: on a rigid floor the body
    // tipped onto its diagonal in a quarter of the steps (two feet loaded); the sway lifts it
    // to 7.3 mm. Measured: SCORPION wave 112 mm, tripod 83 mm; Asagumo wave 0.005 mm (the
    // sampling's distance from the instant), crawl 7.3 mm (1.3 mm without the sway).
    // Catches a crawl laid out with the wave's duty (0.02 mm) and a sway to the swinging side
    // (−7.1 mm); of the swing orders other than the wave's, most fail here (−7.1 mm or less),
    // one side's swapped gives +2.9 mm, but front to back on both sides +5.25 mm, which
    // passes: the_crawl_has_four_feet_down_a_third_of_the_time holds the order to the wave's.
    #[test]
    fn the_octopod_and_the_quadrupeds_crawl_are_statically_stable() {
        let scorpion = [RoverGait::Wave, RoverGait::Tripod].map(|g| worst_margin("dfki-scorpion", g));
        let asagumo = [RoverGait::Wave, RoverGait::Crawl].map(|g| worst_margin("spacebit-asagumo", g));
        eprintln!("worst margins: SCORPION wave, tripod {scorpion:?} m; Asagumo wave, crawl {asagumo:?} m");
        assert!(scorpion[0] > scorpion[1] && scorpion[1] > 0.0, "{scorpion:?}");
        assert!(asagumo[0].abs() < 1e-4, "the quadruped's wave: {}", asagumo[0]);
        assert!(asagumo[1] > 4e-3, "the crawl: {}", asagumo[1]);
    }

    // The crawl's sway: to the right (negative) while a left leg swings, to the left while a
    // right one does, crossing in the four-foot supports; none in the other gaits.
    #[test]
    fn the_crawl_sways_away_from_the_swinging_side() {
        let plan = GaitPlan::new(RoverGait::Crawl, 4).unwrap();
        for k in 0..1000 {
            let phase = (k as f64 + 0.5) / 1000.0;
            for i in (0..4).filter(|&i| !plan.leg(i, phase).0) {
                let left = i < 2;
                let s = plan.sway(phase);
                assert!(
                    if left { s < -0.45 } else { s > 0.45 },
                    "leg {i} swinging at {phase}: sway {s}"
                );
            }
            assert!(plan.sway(phase).abs() <= 1.0);
        }
        // Its amplitude is the configured sway: the flattened sine peaks at ±1 (a quarter
        // cycle from each crossing).
        let peak = (0..1000)
            .map(|k| plan.sway((k as f64 + 0.5) / 1000.0).abs())
            .fold(0.0, f64::max);
        assert!((peak - 1.0).abs() < 1e-4, "peak sway {peak}");
        for gait in [RoverGait::Wave, RoverGait::Ripple, RoverGait::Tripod] {
            assert_eq!(GaitPlan::new(gait, 6).unwrap().sway(0.3), 0.0);
        }
    }

    // The margin by hand: the unit square's centre is half a side from every edge; a point
    // outside is negative; two feet give no polygon.
    #[test]
    fn the_margin_by_hand() {
        let square = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]];
        assert!((stability_margin(&square) - 1.0).abs() < 1e-12);
        let shifted: Vec<[f64; 2]> = square.iter().map(|p| [p[0] + 1.5, p[1]]).collect();
        assert!((stability_margin(&shifted) + 0.5).abs() < 1e-12);
        assert_eq!(stability_margin(&square[..2]), f64::NEG_INFINITY);
    }
}
