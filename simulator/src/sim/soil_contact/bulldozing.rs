//! Soil moved, not deleted: what the sole's leading edge sweeps and what shearing excavates is
//! put back into the height field beyond the foot, then eroded to the angle of repose (after
//! Chrono SCM's bulldozing: a flow factor, then erosion between neighbouring nodes).
//!
//! ```text
//! moved       Δd = f (Δs_p + Δe)   Δs_p: a node's plastic sinkage while it enters under the
//!                                  moving edge (its share of the sole growing: the face pushing
//!                                  on what it meets); Δe: the node law's shear excavation; f the
//!                                  flow factor; the rest, (1 − f)(…), is compacted; at most
//!                                  the node's plastic sinkage not yet moved (excavation
//!                                  lowers a surface only as the sole sinks after it, and a
//!                                  node must not give more than its surface lost)
//! deposit     pile += Δd           on the first node beyond the sole, in the node's row, along
//!                                  the sole's motion there (the face pushes its soil ahead)
//! erosion     between free neighbours whose surfaces differ by more than h tan θ_r, a quarter
//!             of the excess moves down (Gauss–Seidel passes over the foot's neighbourhood), at
//!             most the higher node's loose soil (its positive pile): moved soil flows to its
//!             angle of repose, the bin's own soil keeps the walls of a footprint (its cohesion
//!             holds them; SCM erodes both, which a cohesive soil's footprint contradicts)
//! ```
//! Every transfer adds to one node exactly what it takes from another, so the field's volume
//! changes only by compaction: Σ (pile − s_p) h² = −Σ (s_p − d) h² (the tests check it to
//! 1e-9). f = 0 deletes what is swept (all compacted): the surface beyond the foot stays flat,
//! the limit in which the face must agree with LPTPT. Nodes carrying a sole this step neither
//! give nor take (their stored energy would change under them). A node's pile raises its
//! reference, so deposited soil is fresh soil whose sinkage counts from its new top, as in SCM.

use super::height_field::HeightField;

/// Erosion runs on one step in this many when nothing is put down.
pub const EROSION_EVERY: u64 = 4;
/// Gauss–Seidel passes of an erosion.
const EROSION_PASSES: usize = 4;
/// Nodes around the footprint that erosion reaches.
const EROSION_MARGIN: i64 = 6;

/// The soil one foot moves this step: per node row of its footprint, the volume per node
/// area [m] to put down ahead along −X and along +X.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Sweep {
    j0: i64,
    rows: Vec<[f64; 2]>,
}

impl Sweep {
    /// Clears the sweep for the footprint's rows `js`.
    pub fn start(&mut self, js: &std::ops::RangeInclusive<i64>) {
        self.j0 = *js.start();
        self.rows.clear();
        self.rows
            .resize((js.end() - js.start() + 1).max(0) as usize, [0.0; 2]);
    }

    /// Moves `volume` [m of node height] from a node of row `j` along the sole's motion `dx`,
    /// and returns what it took (nothing when the sole did not move along X).
    pub fn add(&mut self, j: i64, dx: f64, volume: f64) -> f64 {
        if volume > 0.0 && dx != 0.0 {
            self.rows[(j - self.j0) as usize][usize::from(dx > 0.0)] += volume;
            volume
        } else {
            0.0
        }
    }

    /// The total swept [m of node height].
    pub fn total(&self) -> f64 {
        self.rows.iter().map(|r| r[0] + r[1]).sum()
    }

    /// Puts each row's soil on the first node beyond the sole's reach `reach(y)` [m] from the
    /// foot's centre x `cx` that carries no sole this step (`stamp`).
    pub fn deposit(&self, field: &mut HeightField, stamp: u64, cx: f64, reach: impl Fn(f64) -> f64) {
        let h = field.spacing();
        for (k, row) in self.rows.iter().enumerate() {
            let j = self.j0 + k as i64;
            for (side, &v) in [-1.0f64, 1.0].iter().zip(row) {
                if v == 0.0 {
                    continue;
                }
                let mut i = ((cx + side * (reach(j as f64 * h) + h)) / h).round() as i64;
                // Not onto a node a sole carries or carried last step.
                while field
                    .get(i, j)
                    .is_some_and(|n| n.stamp != 0 && n.stamp + 1 >= stamp)
                {
                    i += *side as i64;
                }
                field.get_mut(i, j).pile += v;
            }
        }
    }
}

/// Erodes the loose soil of the nodes in `is` × `js` widened by the margin towards the angle
/// of repose whose tangent is `tan_repose`, leaving the nodes in contact this step (`stamp`)
/// as they are.
pub fn erode(
    field: &mut HeightField,
    stamp: u64,
    is: &std::ops::RangeInclusive<i64>,
    js: &std::ops::RangeInclusive<i64>,
    tan_repose: f64,
) {
    let (i0, j0) = (is.start() - EROSION_MARGIN, js.start() - EROSION_MARGIN);
    let (i1, j1) = (is.end() + EROSION_MARGIN, js.end() + EROSION_MARGIN);
    let (nx, ny) = ((i1 - i0 + 1) as usize, (j1 - j0 + 1) as usize);
    let (mut surface, mut free) = (vec![0.0; nx * ny], vec![false; nx * ny]);
    let mut loose = vec![0.0; nx * ny];
    let at = |i: i64, j: i64| (i - i0) as usize * ny + (j - j0) as usize;
    let h = field.spacing();
    field.for_each_node_mut(i0..=i1, j0..=j1, |i, j, n| {
        let k = at(i, j);
        surface[k] = n.surface();
        // Not a node a sole carries or carried last step (its stored energy would change).
        free[k] = n.stamp == 0 || n.stamp + 1 < stamp;
        loose[k] = n.pile.max(0.0);
    });
    if loose.iter().all(|&l| l == 0.0) {
        return;
    }
    let mut moved = vec![0.0; nx * ny];
    let limit = h * tan_repose;
    for _ in 0..EROSION_PASSES {
        for a in 0..nx * ny {
            if !free[a] {
                continue;
            }
            let (ia, ja) = (a / ny, a % ny);
            for b in [(ia + 1 < nx).then(|| a + ny), (ja + 1 < ny).then(|| a + 1)]
                .into_iter()
                .flatten()
            {
                if loose[a] == 0.0 && loose[b] == 0.0 {
                    // Neither has moved soil to give.
                    continue;
                }
                let d = surface[a] - surface[b];
                let (high, low) = if d > 0.0 { (a, b) } else { (b, a) };
                if free[b] && d.abs() > limit && loose[high] > 0.0 {
                    let m = (0.25 * (d.abs() - limit)).min(loose[high]);
                    surface[high] -= m;
                    surface[low] += m;
                    moved[high] -= m;
                    moved[low] += m;
                    loose[high] -= m;
                    loose[low] += m;
                }
            }
        }
    }
    field.for_each_node_mut(i0..=i1, j0..=j1, |i, j, n| n.pile += moved[at(i, j)]);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A field of untouched nodes around the origin at 1 mm.
    fn field() -> HeightField {
        let mut f = HeightField::new(1e-3);
        f.for_each_mut(-20..=20, -20..=20, |_, _, _| {});
        f
    }

    fn total_pile(f: &HeightField) -> f64 {
        f.nodes().map(|(_, _, n)| n.pile).sum()
    }

    // A row's soil goes onto the first node beyond the sole along the motion, never onto a
    // node a sole carries this step or carried the last (it is carried on past them).
    #[test]
    fn soil_lands_beyond_the_sole_along_the_motion() {
        let mut f = field();
        let mut s = Sweep::default();
        s.start(&(0..=1));
        assert_eq!(s.add(0, -1e-4, 0.002), 0.002);
        assert_eq!(s.add(1, 2e-4, 0.001), 0.001);
        assert_eq!(s.add(1, 0.0, 0.5), 0.0, "no motion along X, nothing moved");
        // Row 1's first node beyond +5.3 mm (at 6 mm) is busy (stamped last step): the next
        // takes it.
        f.get_mut(6, 1).stamp = 9;
        s.deposit(&mut f, 10, 0.0, |_| 0.0053);
        assert_eq!(f.get(-6, 0).unwrap().pile, 0.002);
        assert_eq!(
            (f.get(6, 1).unwrap().pile, f.get(7, 1).unwrap().pile),
            (0.0, 0.001)
        );
        assert!((total_pile(&f) - 0.003).abs() < 1e-18);
        // A node a sole left long ago is free again; the reach is the sole's at the row's y.
        let mut s = Sweep::default();
        s.start(&(3..=3));
        s.add(3, 1e-4, 0.004);
        f.get_mut(6, 3).stamp = 2;
        s.deposit(&mut f, 10, 0.0, |y| {
            if (y - 0.003).abs() < 1e-12 { 0.0053 } else { 0.0 }
        });
        assert_eq!(
            f.get(6, 3).unwrap().pile,
            0.004,
            "stamped at step 2, free at step 10"
        );
    }

    // Erosion passes loose soil between free nodes and nothing else: Σ pile is kept to
    // rounding, a column of moved soil spreads until no free neighbours differ by much more
    // than the angle of repose allows, the bin's own soil (a footprint's wall, no pile) stays,
    // and a node a sole carries neither gives nor takes.
    #[test]
    fn erosion_moves_only_loose_soil_and_keeps_its_volume() {
        let mut f = field();
        f.get_mut(0, 0).pile = 0.01;
        f.get_mut(5, 0).plastic = 0.01; // a footprint: native soil, 10 mm down
        f.get_mut(0, 3).stamp = 50; // under a sole this step
        for step in 0..200 {
            erode(&mut f, 50 + step, &(0..=0), &(0..=0), 0.6);
            f.get_mut(0, 3).stamp = 51 + step;
        }
        assert!((total_pile(&f) - 0.01).abs() < 1e-15, "{}", total_pile(&f));
        assert_eq!(f.get(0, 3).unwrap().pile, 0.0, "a carried node takes nothing");
        let surface = |i: i64, j: i64| f.surface(i, j);
        assert!(surface(0, 0) < 0.004, "the column spread: {}", surface(0, 0));
        for i in -6..=6 {
            for j in -6..=6 {
                for (a, b) in [((i, j), (i + 1, j)), ((i, j), (i, j + 1))] {
                    let free = |(x, y): (i64, i64)| (x, y) != (0, 3) && (x, y) != (5, 0);
                    if free(a) && free(b) {
                        let d = (surface(a.0, a.1) - surface(b.0, b.1)).abs();
                        assert!(d < 1e-3 * 0.6 * 1.5, "{a:?}-{b:?}: {d}");
                    }
                }
            }
        }
        // The footprint's wall stands: its node gave nothing (it had no loose soil) and only
        // moved soil has flowed into it.
        assert!(f.get(5, 0).unwrap().pile >= 0.0);
        assert_eq!(f.get(5, 0).unwrap().plastic, 0.01);
    }
}
