//! The laws one soil node applies to the part of the sole above it, per unit area.
//!
//! ```text
//! normal   σ_y = (k_c/b + k_φ) (z − e)ⁿ                  Bekker on the column left under the sole
//!          σ   = σ_y, s_p ← z − σ_y/K_e                  if K_e (z − s_p) ≥ σ_y (plastic loading)
//!              = K_e (z − s_p)                           otherwise (SCM elastic unloading/reloading)
//! shear    τ_max = c + σ tan φ                           Mohr–Coulomb
//!          G     = r_s τ_max / K                         bristle stiffness, r_s × JH's initial slope
//!          τ*    = τ − G Δx                              elastic trial (Δx: sole over node, in its plane)
//!          |τ|  ≤ τ_max (1 − e^(−p/K)),  p = ∫|dx|       Janosi–Hanamoto cap on the path p
//! excavate Δe    = κ_s (z − e) Δj_p                      Δj_p: the bristle's plastic slip
//! ```
//! The bristle is a vector in the sole's plane (along its direction over the bin's X, and
//! across), its cap on its magnitude (an isotropic Mohr–Coulomb): on the single-leg rig, which
//! moves the sole in the X–Z plane only, it is the scalar law along the sole; a walking
//! rover's feet are held across travel by it too.
//! Under monotonic shearing the cap grows no faster than the bristle (r_s ≥ 1), so τ follows
//! Janosi–Hanamoto exactly in the node's own displacement; on reversal τ unloads along G and
//! re-mobilises at the cap in the other direction. The stored energy is σ²/(2K_e) per unit
//! bin-plane area plus τ²/(2G) per unit sole area; plastic loading, bristle slip and a shrinking cap only remove energy; a
//! bristle whose stiffness falls (σ falling) keeps its elastic displacement τ/G, and one whose
//! stiffness rises keeps τ, so neither gains energy: the node never returns more work than it
//! stored (the passivity tests check the sum), but for a node of the grid under a moving
//! edge that has not yet recorded its yield ([`NodeLaws::update_at_edge`]), whose bound on
//! what it can give back is booked in its slack.

use super::height_field::Node;

/// The constants of the node laws, prepared once per run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NodeLaws {
    /// k_c/b + k_φ [Pa/mⁿ].
    pub bekker_k: f64,
    /// Bekker exponent n.
    pub bekker_n: f64,
    /// Elastic unloading modulus K_e [Pa/m].
    pub elastic_modulus: f64,
    /// Cohesion c [Pa].
    pub cohesion: f64,
    /// tan φ.
    pub tan_phi: f64,
    /// Shear deformation modulus K [m] (scaled to the foot, Godbole–Alcock).
    pub shear_k: f64,
    /// Bristle stiffness over Janosi–Hanamoto's initial slope, r_s ≥ 1.
    pub stiffness_ratio: f64,
    /// Excavation per unit plastic slip and compressed depth, κ_s [1/m].
    pub excavation: f64,
    /// The G4 self-test's excavation of the whole depth z rather than the column z − e left.
    pub whole_depth: bool,
    /// The G4 self-test's linear ramp in place of the exponential (a wrong shear law).
    pub linear_shear: bool,
    /// 1; −1 for the G1 self-test's active shear (the bristle pushing along the motion).
    pub shear_sign: f64,
}

/// What a node carries this step, per unit area: of the sole (σ and τ are stresses on it),
/// and, for the column's store and slack, of the bin plane, in which the column's
/// compression Δz is vertical (σ A / n_z on n over the sole's normal motion n·Δp is σ A Δz).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NodeStress {
    /// Normal stress σ [Pa], ≥ 0.
    pub sigma: f64,
    /// Shear stress on the sole along its direction over X [Pa].
    pub tau: f64,
    /// Across it [Pa].
    pub tau_y: f64,
    /// The column's elastic store σ²/2K_e [J/m², of the bin plane].
    pub energy: f64,
    /// The bristle's store |τ|²/2G [J/m², of the sole].
    pub shear_energy: f64,
    /// The explicit coupling's bound on what the column created this step, K_e Δz²/2
    /// [J/m², of the bin plane].
    pub slack: f64,
    /// The same of the bristle, G |Δx|²/2 [J/m², of the sole].
    pub shear_slack: f64,
}

impl NodeLaws {
    /// The Janosi–Hanamoto mobilisation at path `p` [m] (or the G4 linear ramp).
    pub fn mobilisation(&self, p: f64) -> f64 {
        let x = p / self.shear_k;
        if self.linear_shear {
            x.min(1.0)
        } else if x > 40.0 {
            // e^(−40) is below half an ulp of 1: the exponential is spent.
            1.0
        } else {
            -(-x).exp_m1()
        }
    }

    /// Advances `node` with the sole at sinkage `z` [m] (below the undisturbed surface, above
    /// the node's plastic surface) having slid `d` = (Δx, Δy) over it (along the sole's unit
    /// directions over the bin's X and across) and `dz` up [m]
    /// since last step. A node whose shear state is stale (it left contact) must be reset by
    /// the caller.
    pub fn update(&self, node: &mut Node, z: f64, d: [f64; 2], dz: f64) -> NodeStress {
        self.update_at_edge(node, z, d, dz, true)
    }

    /// [`NodeLaws::update`] for a node of the grid, whose cell the sole's edge may be
    /// moving onto: while it does and has not reached the node's centre (`record_yield`
    /// false) the node carries the yield stress without recording the yield as its plastic
    /// sinkage, which it records from then on. The cell's soil yields as the edge passes each
    /// part of it; the node's one state takes the depth the sole had at its centre's passing,
    /// the mean of those instants (a midpoint rule), where recording it at the first touch of
    /// the cell left a sole rising as it slid 24 % short of its law's load at 1.5 mm (first
    /// order in the spacing; tests/soil_invariants.rs). Unrecorded, the node holds the yield
    /// stress as the sole rises, and gives back up to σ_y Δz of work that its store σ²/2K_e
    /// does not hold: that bound is booked in its slack.
    pub fn update_at_edge(
        &self,
        node: &mut Node,
        z: f64,
        d: [f64; 2],
        dz: f64,
        record_yield: bool,
    ) -> NodeStress {
        let column = (z - node.excavated).max(0.0);
        let yield_stress = self.bekker_k * power(column, self.bekker_n);
        let trial = self.elastic_modulus * (z - node.plastic);
        let mut unrecorded = 0.0;
        let sigma = if trial >= yield_stress {
            if record_yield {
                node.plastic = z - yield_stress / self.elastic_modulus;
            } else {
                unrecorded = yield_stress * dz.max(0.0);
            }
            yield_stress
        } else {
            trial.max(0.0)
        };
        let tau_max = self.cohesion + sigma * self.tan_phi;
        let g = self.stiffness_ratio * tau_max / self.shear_k;
        // The step's displacement loads the bristle at the stiffness it had (a fresh one at
        // this step's), so the explicit coupling's error is G |d|²/2 at that stiffness.
        let g_step = if node.stiffness > 0.0 { node.stiffness } else { g };
        // |d| without a square root where the sole moves along X only; a plain root elsewhere
        // (`hypot`'s overflow care is for lengths of another scale than micrometres).
        let step = if d[1] == 0.0 {
            d[0].abs()
        } else {
            (d[0] * d[0] + d[1] * d[1]).sqrt()
        };
        node.path += step;
        let cap = tau_max * self.mobilisation(node.path.max(0.0));
        let trial = [
            node.tau - self.shear_sign * g_step * d[0],
            node.tau_y - self.shear_sign * g_step * d[1],
        ];
        let size = if trial[1] == 0.0 {
            trial[0].abs()
        } else {
            (trial[0] * trial[0] + trial[1] * trial[1]).sqrt()
        };
        let mut plastic_slip = 0.0;
        [node.tau, node.tau_y] = if size > cap {
            // Slip is at most the step's displacement (a cap that shrinks is not sliding).
            let over = if g_step > 0.0 { (size - cap) / g_step } else { step };
            plastic_slip = over.min(step);
            if d[1] == 0.0 && trial[1] == 0.0 {
                [cap.copysign(trial[0]), 0.0]
            } else {
                [trial[0] * cap / size, trial[1] * cap / size]
            }
        } else {
            trial
        };
        if g < g_step {
            // The bristle keeps its elastic displacement τ/G as it softens, so its energy
            // G (τ/G)²/2 falls with G: a softer bristle cannot give back more than it took.
            node.tau *= g / g_step;
            node.tau_y *= g / g_step;
        }
        node.stiffness = g;
        if node.path > 0.0 {
            let depth = if self.whole_depth { z } else { column };
            node.excavated += self.excavation * depth * plastic_slip.min(node.path);
        }
        let tau2 = node.tau * node.tau + node.tau_y * node.tau_y;
        NodeStress {
            sigma,
            tau: node.tau,
            tau_y: node.tau_y,
            energy: sigma * sigma / (2.0 * self.elastic_modulus),
            shear_energy: if g > 0.0 { tau2 / (2.0 * g) } else { 0.0 },
            slack: 0.5 * self.elastic_modulus * dz * dz + unrecorded,
            shear_slack: 0.5 * g_step * step * step,
        }
    }
}

/// zⁿ, without a `powf` for the common n = 1.
fn power(z: f64, n: f64) -> f64 {
    if n == 1.0 { z } else { z.powf(n) }
}

/// Restarts a node's shear state: it has come into contact (again), its path starting at
/// `path` ≤ 0 [m] (minus the distance the sole's edge still has to go to the node's centre).
pub fn reset_shear(node: &mut Node, path: f64) {
    node.tau = 0.0;
    node.tau_y = 0.0;
    node.path = path;
    node.stiffness = 0.0;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::terramech::janosi_hanamoto;
    use proptest::prelude::*;

    fn laws() -> NodeLaws {
        NodeLaws {
            bekker_k: 2e6,
            bekker_n: 1.0,
            elastic_modulus: 5e7,
            cohesion: 1000.0,
            tan_phi: 0.5,
            shear_k: 1e-3,
            stiffness_ratio: 10.0,
            excavation: 0.0,
            whole_depth: false,
            linear_shear: false,
            shear_sign: 1.0,
        }
    }

    // Pressed monotonically, a node carries Bekker's σ = k zⁿ (Bekker 1969, the plate law).
    #[test]
    fn pressed_node_carries_bekker_pressure() {
        let (l, mut n) = (laws(), Node::default());
        for k in 1..=100 {
            let z = k as f64 * 1e-4;
            let s = l.update(&mut n, z, [0.0, 0.0], -1e-4);
            assert!((s.sigma - 2e6 * z).abs() < 1e-9 * s.sigma, "{z}: {}", s.sigma);
        }
        // Unloading is elastic along K_e: 10 µm up drops σ by K_e × 10 µm.
        let s = l.update(&mut n, 0.01 - 1e-5, [0.0, 0.0], 1e-5);
        assert!((s.sigma - (2e4 - 5e7 * 1e-5)).abs() < 1e-6, "{}", s.sigma);
    }

    // Sheared one way at constant load, τ is Janosi–Hanamoto's τ_max (1 − e^(−j/K)) at the
    // node's own displacement j (eq. 3), to rounding.
    #[test]
    fn monotonic_shear_follows_janosi_hanamoto() {
        let (l, mut n) = (laws(), Node::default());
        l.update(&mut n, 0.005, [0.0, 0.0], 0.0);
        let tau_max = 1000.0 + 1e4 * 0.5;
        for k in 1..=400 {
            let s = l.update(&mut n, 0.005, [1e-5, 0.0], 0.0);
            let jh = janosi_hanamoto::shear_stress(tau_max, k as f64 * 1e-5, 1e-3);
            assert!(
                (-s.tau - jh).abs() < 1e-9 * tau_max,
                "j = {}e-5: {} vs {jh}",
                k,
                -s.tau
            );
        }
    }

    // The bristle is isotropic in its plane: sheared along any direction at constant
    // load, |τ| follows Janosi–Hanamoto in the path as along X, and τ points against the
    // motion. Catches a Y component left out, or capped apart from X (|τ| up to √2 τ_max).
    #[test]
    fn shear_is_the_same_in_every_direction() {
        let tau_max = 1000.0 + 1e4 * 0.5;
        for angle in [0.0f64, 0.4, std::f64::consts::FRAC_PI_2, 2.5] {
            let (l, mut n) = (laws(), Node::default());
            l.update(&mut n, 0.005, [0.0, 0.0], 0.0);
            let d = [1e-5 * angle.cos(), 1e-5 * angle.sin()];
            for k in 1..=400 {
                let s = l.update(&mut n, 0.005, d, 0.0);
                let jh = janosi_hanamoto::shear_stress(tau_max, k as f64 * 1e-5, 1e-3);
                let size = s.tau.hypot(s.tau_y);
                assert!((size - jh).abs() < 1e-9 * tau_max, "{angle}: {size} vs {jh}");
                let along = (s.tau * d[0] + s.tau_y * d[1]) / (size * 1e-5);
                assert!(
                    (along + 1.0).abs() < 1e-9,
                    "{angle}: τ not against the motion: {along}"
                );
            }
        }
    }

    // A bristle at its cap along X, then moved a little along Y, turns gradually: it loads
    // elastically across (|τ_y| = G dy, capped with τ_x on the magnitude) instead of swinging
    // to point against the new motion. Catches τ = −cap d̂ (passive, and isotropic along
    // straight lines, but with no memory of the bristle's direction).
    #[test]
    fn a_bristle_turns_gradually() {
        let (l, mut n) = (laws(), Node::default());
        l.update(&mut n, 0.005, [0.0, 0.0], 0.0);
        for _ in 0..500 {
            l.update(&mut n, 0.005, [1e-5, 0.0], 0.0);
        }
        let (tx, g) = (n.tau, n.stiffness);
        let s = l.update(&mut n, 0.005, [0.0, 1e-6], 0.0);
        let cap = 6000.0 * l.mobilisation(n.path);
        assert!(
            (s.tau.hypot(s.tau_y) - cap).abs() < 1e-9 * cap,
            "on the cap: {s:?}"
        );
        let want = [tx, -g * 1e-6];
        let scale = cap / want[0].hypot(want[1]);
        assert!(
            (s.tau_y - want[1] * scale).abs() < 1e-9 * cap,
            "τ_y = {} against {}",
            s.tau_y,
            want[1] * scale
        );
        assert!(s.tau_y.abs() < 0.2 * cap && s.tau.abs() > 0.9 * cap, "{s:?}");
    }

    // A step that takes the bristle past its cap slips by the rest of the step only: a fresh
    // node's bristle would carry G dx, the cap holds it at τ_max (1 − e^(−dx/K)), so it slips
    // dx − cap / G, and the excavation removes κ_s (z − e) times that. Catches a plastic slip
    // of the whole step (a guard or a division mutated: steady sliding, where the two agree,
    // cannot tell them apart).
    #[test]
    fn a_step_past_the_cap_slips_by_the_rest() {
        let l = NodeLaws {
            excavation: 100.0,
            ..laws()
        };
        let (mut n, z, dx) = (Node::default(), 0.005, 1e-5);
        l.update(&mut n, z, [0.0, 0.0], 0.0);
        l.update(&mut n, z, [dx, 0.0], 0.0);
        let tau_max = 1000.0 + 1e4 * 0.5;
        let (g, cap) = (10.0 * tau_max / 1e-3, tau_max * l.mobilisation(dx));
        let slip = dx - cap / g;
        assert!(slip > 0.5 * dx && slip < dx, "{slip}");
        let want = 100.0 * z * slip;
        assert!(
            (n.excavated - want).abs() < 1e-9 * want,
            "{} against {want}",
            n.excavated
        );
    }

    // A reversal unloads along G, then re-mobilises at the cap in the other direction.
    #[test]
    fn reversed_shear_unloads_elastically_then_remobilises() {
        let (l, mut n) = (laws(), Node::default());
        l.update(&mut n, 0.005, [0.0, 0.0], 0.0);
        for _ in 0..500 {
            l.update(&mut n, 0.005, [1e-5, 0.0], 0.0);
        }
        let (tau0, g) = (n.tau, n.stiffness);
        assert!(
            (g - 10.0 * 6000.0 / 1e-3).abs() < 1e-6 * g,
            "G = r_s τ_max / K: {g}"
        );
        let s = l.update(&mut n, 0.005, [-1e-5, 0.0], 0.0);
        assert!(
            (s.tau - (tau0 + g * 1e-5)).abs() < 1e-9 * tau0.abs(),
            "elastic step back"
        );
        for _ in 0..500 {
            l.update(&mut n, 0.005, [-1e-5, 0.0], 0.0);
        }
        let cap = 6000.0 * l.mobilisation(n.path);
        assert!((n.tau - cap).abs() < 1e-9 * cap, "{} vs {cap}", n.tau);
    }

    // The passivity check above can fail for the reason it names: with the bristle pushing
    // the sole along its motion (G1's mutation), a steady slide gives back far more than ε.
    #[test]
    fn a_shear_along_the_motion_fails_the_passivity_check() {
        let l = NodeLaws {
            shear_sign: -1.0,
            ..laws()
        };
        // Along X, and along Y (the sideways bristle's part of the same check).
        for d in [[1e-5, 0.0], [0.0, 1e-5]] {
            let (mut n, mut work, mut slack) = (Node::default(), 0.0, 0.0);
            let mut prev = l.update(&mut n, 0.005, [0.0, 0.0], 0.0);
            for _ in 0..300 {
                work += prev.tau * d[0] + prev.tau_y * d[1];
                prev = l.update(&mut n, 0.005, d, 0.0);
                slack += prev.slack + prev.shear_slack;
            }
            let stored = prev.energy + prev.shear_energy;
            assert!(
                work + stored > 10.0 * slack,
                "{d:?}: {work} + {stored} vs {slack}"
            );
        }
    }

    // A node not yet recording its yield (an edge moving onto its cell, short of its centre)
    // carries the yield stress and keeps no plastic sinkage; as the sole rises it still holds
    // the yield stress, and its slack bounds the work it gives back, σ_y Δz per unit area, which
    // its store σ²/2K_e does not hold. Recording, the same rise unloads it elastically.
    #[test]
    fn an_unrecorded_node_books_what_it_can_give_back() {
        let l = laws();
        let mut n = Node::default();
        let s = l.update_at_edge(&mut n, 0.005, [0.0, 0.0], -1e-5, false);
        assert_eq!((s.sigma, n.plastic), (2e6 * 0.005, 0.0));
        let rise = 2e-6;
        let s = l.update_at_edge(&mut n, 0.005 - rise, [0.0, 0.0], rise, false);
        let sigma = 2e6 * (0.005 - rise);
        assert_eq!(s.sigma, sigma);
        let given = sigma * rise;
        assert!(
            s.slack >= given && s.slack < given + 0.5 * 5e7 * rise * rise + 1e-12,
            "{}",
            s.slack
        );
        let mut m = Node::default();
        l.update_at_edge(&mut m, 0.005, [0.0, 0.0], -1e-5, true);
        let s = l.update_at_edge(&mut m, 0.005 - rise, [0.0, 0.0], rise, true);
        assert!((s.sigma - (2e6 * 0.005 - 5e7 * rise)).abs() < 1e-6, "{}", s.sigma);
        assert_eq!(s.slack, 0.5 * 5e7 * rise * rise);
    }

    // Excavated soil is gone from under the sole: a node with e removed carries Bekker's
    // pressure on the column z − e that is left.
    #[test]
    fn an_excavated_node_carries_bekker_on_what_is_left() {
        let (l, mut n) = (laws(), Node::default());
        n.excavated = 0.002;
        let s = l.update(&mut n, 0.006, [0.0, 0.0], -1e-4);
        assert!((s.sigma - 2e6 * 0.004).abs() < 1e-9, "{}", s.sigma);
    }

    // A fresh node's first displacement loads its bristle at this step's stiffness: the sole
    // moved 0.1 µm, so the bristle would carry G dx = 10 × 6000 / 1e-3 × 1e-7 = 6 Pa, and the
    // cap, τ_max (1 − e^(−1e-4)) = 0.6 Pa, holds it there against the motion.
    #[test]
    fn a_fresh_node_loads_at_its_first_stiffness() {
        let (l, mut n) = (laws(), Node::default());
        let s = l.update(&mut n, 0.005, [1e-7, 0.0], 0.0);
        let cap = 6000.0 * l.mobilisation(1e-7);
        assert!(
            (s.tau + cap.min(10.0 * 6000.0 / 1e-3 * 1e-7)).abs() < 1e-9,
            "{}",
            s.tau
        );
        assert!(s.tau < 0.0, "the soil resists the sole's motion: {}", s.tau);
    }

    // Shear excavation in steady sliding at a fixed sinkage: Δe = κ_s (z − e) Δj_p, so
    // e = z (1 − e^(−κ_s j_p)); j_p is the slide less the bristle's elastic travel before
    // the cap binds (under 0.1 K), so 400 × 10 µm at κ_s = 100 /m gives e within 3 % of
    // z (1 − e^(−0.4)).
    #[test]
    fn excavation_follows_its_law_in_steady_sliding() {
        let l = NodeLaws {
            excavation: 100.0,
            ..laws()
        };
        let (mut n, z) = (Node::default(), 0.005);
        l.update(&mut n, z, [0.0, 0.0], 0.0);
        for _ in 0..400 {
            l.update(&mut n, z, [1e-5, 0.0], 0.0);
        }
        let want = z * -(-0.4f64).exp_m1();
        assert!(
            (n.excavated / want - 1.0).abs() < 0.03,
            "{} vs {want}",
            n.excavated
        );
    }

    proptest! {
        // Passivity of one node under any motion: the work the soil does on the sole, summed
        // with the force of the previous step (the explicit coupling), never exceeds the energy
        // the node stores plus the coupling's bound Σ slack.
        #[test]
        fn a_node_never_returns_more_than_it_stored(
            moves in proptest::collection::vec((-2e-4f64..2e-4, -2e-4f64..2e-4, -1e-4f64..0.7e-4), 1..300),
            excavation in 0.0f64..200.0,
        ) {
            let l = NodeLaws { excavation, ..laws() };
            let mut n = Node::default();
            let (mut z, mut prev, mut work, mut slack) = (0.0, NodeStress::default(), 0.0, 0.0);
            for (dx, dy, dz) in moves {
                let up = z - (z - dz).max(0.0);
                // The force applied over this displacement is last step's.
                let shear_work = prev.tau * dx + prev.tau_y * dy;
                work += shear_work + prev.sigma * up;
                z -= up;
                if z <= n.plastic {
                    // Leaving contact: the bound the contact step books for it.
                    slack += 0.5 * (l.elastic_modulus * up * up + n.stiffness * (dx * dx + dy * dy));
                    reset_shear(&mut n, 0.0);
                    prev = NodeStress::default();
                    prop_assert!(work <= slack + 1e-12, "after lift-off: {work} > {slack}");
                    continue;
                }
                let stored = prev.shear_energy;
                prev = l.update(&mut n, z, [dx, dy], up);
                slack += prev.slack + prev.shear_slack;
                // From an unloaded start, what the soil gave back plus what it still holds
                // is at most the coupling's bound (Σ work ≤ −E_el + Σ ε).
                let held = prev.energy + prev.shear_energy;
                prop_assert!(work + held <= slack + 1e-12, "{work} + {held} > {slack}");
                // The bristle alone, step by step, whatever the column did: its dissipation
                // −τ₀·Δx − Δ(|τ|²/2G) is at least −G |Δx|²/2.
                let balance = -shear_work - (prev.shear_energy - stored) + prev.shear_slack;
                prop_assert!(balance >= -1e-12, "the bristle created {} J/m²", -balance);
            }
        }
    }

    // The bristle's balance step by step: −τ₀·Δx − Δ(|τ|²/2G) + G |Δx|²/2 (≥ 0, as the
    // proptest above checks for any motion).
    fn bristle_balance(l: &NodeLaws, n: &mut Node, d: f64) -> f64 {
        let (tau0, stored) = (n.tau, bristle_store(n));
        let s = l.update(n, 0.005, [d, 0.0], 0.0);
        -tau0 * d - (s.shear_energy - stored) + s.shear_slack
    }

    fn bristle_store(n: &Node) -> f64 {
        if n.stiffness > 0.0 {
            (n.tau * n.tau + n.tau_y * n.tau_y) / (2.0 * n.stiffness)
        } else {
            0.0
        }
    }

    // What a node reports as stored and as the coupling's bound are its laws' own: σ²/2K_e
    // and |τ|²/2G, K_e Δz²/2 and G |Δx|²/2 (the passivity gates add them up; a store too
    // small or a bound too large would only loosen them).
    #[test]
    fn a_node_reports_its_store_and_bound() {
        let (l, mut n) = (laws(), Node::default());
        l.update(&mut n, 0.005, [0.0, 0.0], 0.0);
        for _ in 0..50 {
            l.update(&mut n, 0.005, [1e-6, 0.0], 0.0);
        }
        let (dz, dx) = (-1e-7, -1e-8);
        let g = n.stiffness;
        let s = l.update(&mut n, 0.005 + 1e-7, [dx, 0.0], dz);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
        assert!(close(s.energy, s.sigma * s.sigma / (2.0 * 5e7)), "{s:?}");
        assert!(
            close(s.shear_energy, s.tau * s.tau / (2.0 * n.stiffness)),
            "{s:?}"
        );
        assert!(close(s.slack, 0.5 * 5e7 * dz * dz), "{s:?}");
        assert!(close(s.shear_slack, 0.5 * g * dx * dx), "{s:?}");
    }

    // The balance is exact where the bristle is elastic (a step back from the cap), zero to
    // rounding; G1's mutation (the bristle pushing along the motion) drives it below zero by
    // about τ₀·Δx at the cap.
    #[test]
    fn the_bristle_balance_is_exact_elastically_and_fails_for_an_active_shear() {
        let (l, mut n) = (laws(), Node::default());
        l.update(&mut n, 0.005, [0.0, 0.0], 0.0);
        for _ in 0..50 {
            l.update(&mut n, 0.005, [1e-6, 0.0], 0.0);
        }
        let b = bristle_balance(&l, &mut n, -1e-8);
        assert!(b.abs() < 1e-15, "{b}");
        let active = NodeLaws {
            shear_sign: -1.0,
            ..laws()
        };
        let mut n = Node::default();
        active.update(&mut n, 0.005, [0.0, 0.0], 0.0);
        for _ in 0..50 {
            active.update(&mut n, 0.005, [1e-6, 0.0], 0.0);
        }
        let b = bristle_balance(&active, &mut n, 1e-6);
        assert!(b < -0.5 * n.tau.abs() * 1e-6, "{b}, τ {}", n.tau);
    }
}
