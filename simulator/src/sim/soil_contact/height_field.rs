//! The soil's memory: a grid of nodes fixed in the bin, stored in tiles that exist only where
//! the foot has touched (Chrono SCM's "active domains").

use std::collections::HashMap;

/// The tiles' hasher: fast and with a fixed seed (a run must not depend on a random one).
type Tiles = HashMap<(i64, i64), Box<[Node]>, foldhash::fast::FixedState>;

/// Nodes per tile side.
const TILE: i64 = 16;

/// One soil node: a vertical column of the bin at a grid point.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Node {
    /// Plastic sinkage s_p: depth of the node's surface below its reference [m], ≥ 0.
    pub plastic: f64,
    /// Soil moved onto the node (bulldozed, eroded; negative: moved off) [m]: it raises the
    /// node's reference, from which its sinkage counts, as Chrono SCM's bulldozing raises a
    /// node's initial level. The surface is at `pile − plastic`.
    pub pile: f64,
    /// The part of `plastic` moved to other nodes, not compacted: swept by the face or
    /// excavated by shearing, times the flow factor [m].
    pub displaced: f64,
    /// Soil removed from under the contact by shearing, e [m], ≥ 0: the Bekker yield acts on
    /// the column z − e.
    pub excavated: f64,
    /// Shear stress of the node's bristle on the foot along X [Pa].
    pub tau: f64,
    /// Along Y [Pa] (the bristle is a vector in the bin plane).
    pub tau_y: f64,
    /// Shear path ∫|dj| since the sole's edge passed the node's centre [m] (< 0 before).
    pub path: f64,
    /// The elastic shear stiffness the bristle had last step [Pa/m] (0: none yet).
    pub stiffness: f64,
    /// The bin's step at the node's last contact (0: never touched); a node whose stamp is
    /// not the previous step's has left contact since, and its shear state restarts.
    pub stamp: u64,
    /// The foot ([`FootId`](super::FootId)'s index) whose sole the node carried at its last
    /// contact: a node one foot leaves and another takes restarts its shear, and in one step a
    /// node carries one foot (the first to reach it).
    pub foot: usize,
}

impl Node {
    /// The height of the node's surface above the undisturbed one [m]: `pile − plastic`.
    pub fn surface(&self) -> f64 {
        self.pile - self.plastic
    }
}

/// The field's volume balance [m³] ([`HeightField::volumes`]).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct Volumes {
    /// Σ (pile − s_p) h²: the field's change of volume.
    pub change: f64,
    /// Σ pile h²: the soil moved onto nodes, net.
    pub deposited: f64,
    /// Σ displaced h²: the soil taken from under the sole to be moved.
    pub removed: f64,
    /// Σ |pile| h², a scale for the balance's rounding.
    pub moved_abs: f64,
}

impl Volumes {
    /// The volume compacted: the plastic sinkage not moved, Σ (s_p − displaced) h².
    pub fn compacted(&self) -> f64 {
        self.deposited - self.change - self.removed
    }

    /// The soil moved onto nodes less the soil taken to move it, over the larger of the
    /// moved volumes (0 when none moved): what the bulldozing lost (< 0) or created, which
    /// a field that only compacts and moves keeps to rounding.
    pub fn imbalance(&self) -> f64 {
        let scale = self.moved_abs.max(self.removed);
        if scale > 0.0 {
            (self.deposited - self.removed) / scale
        } else {
            0.0
        }
    }
}

/// The grid: node (i, j) sits at (i h, j h) in the bin frame.
#[derive(Debug, Clone, PartialEq)]
pub struct HeightField {
    spacing: f64,
    tiles: Tiles,
}

impl HeightField {
    /// An untouched bin with node spacing `spacing` [m] > 0.
    pub fn new(spacing: f64) -> HeightField {
        HeightField {
            spacing,
            tiles: Tiles::default(),
        }
    }

    /// The node spacing h [m].
    pub fn spacing(&self) -> f64 {
        self.spacing
    }

    /// Nodes stored (touched tiles × nodes per tile).
    pub fn stored_nodes(&self) -> usize {
        self.tiles.len() * (TILE * TILE) as usize
    }

    /// The node at (i, j), if its tile exists.
    pub fn get(&self, i: i64, j: i64) -> Option<&Node> {
        let t = self.tiles.get(&(i.div_euclid(TILE), j.div_euclid(TILE)))?;
        Some(&t[index(i, j)])
    }

    /// The node at (i, j), its tile created if need be.
    pub fn get_mut(&mut self, i: i64, j: i64) -> &mut Node {
        let t = self
            .tiles
            .entry((i.div_euclid(TILE), j.div_euclid(TILE)))
            .or_insert_with(|| vec![Node::default(); (TILE * TILE) as usize].into());
        &mut t[index(i, j)]
    }

    /// The volume balance of the field [m³]: its change of volume Σ (pile − s_p) h², the soil
    /// moved onto nodes Σ pile h² and the soil taken to move it, Σ displaced h² (equal, but for
    /// rounding, when nothing is lost or created).
    pub fn volumes(&self) -> Volumes {
        let a = self.spacing * self.spacing;
        let mut v = Volumes::default();
        for (_, _, n) in self.nodes() {
            v.change += n.surface() * a;
            v.deposited += n.pile * a;
            v.removed += n.displaced * a;
            v.moved_abs += n.pile.abs() * a;
        }
        v
    }

    /// The height of the soil's surface at node (i, j) above the undisturbed one [m].
    pub fn surface(&self, i: i64, j: i64) -> f64 {
        self.get(i, j).map_or(0.0, Node::surface)
    }

    /// The surface heights of `out.len()` nodes of row j from node `i` on, `step` (±1) apart:
    /// a run of them at a time through each tile they cross (one lookup per tile).
    pub fn surface_row(&self, j: i64, i: i64, step: i64, out: &mut [f64]) {
        self.surface_row_memo(&mut TileMemo::default(), j, i, step, out);
    }

    /// [`HeightField::surface_row`], the tiles it finds kept in `memo` for the next rows
    /// (neighbouring rows cross the same tiles).
    pub fn surface_row_memo<'a>(
        &'a self,
        memo: &mut TileMemo<'a>,
        j: i64,
        i: i64,
        step: i64,
        out: &mut [f64],
    ) {
        debug_assert!(step == 1 || step == -1, "step {step}");
        let (tj, jj) = (j.div_euclid(TILE), j.rem_euclid(TILE));
        let (mut k, len) = (0, out.len());
        while k < len {
            let ik = i + step * k as i64;
            let ii = ik.rem_euclid(TILE);
            // The nodes left in this tile the way the row goes.
            let left = if step > 0 { TILE - ii } else { ii + 1 } as usize;
            let run = &mut out[k..(k + left).min(len)];
            match memo.get(&self.tiles, (ik.div_euclid(TILE), tj)) {
                Some(t) => {
                    for (m, v) in run.iter_mut().enumerate() {
                        *v = t[((ii + step * m as i64) * TILE + jj) as usize].surface();
                    }
                }
                None => run.fill(0.0),
            }
            k += run.len();
        }
    }

    /// The grid indices nearest to (x, y).
    pub fn nearest(&self, x: f64, y: f64) -> (i64, i64) {
        (
            (x / self.spacing).round() as i64,
            (y / self.spacing).round() as i64,
        )
    }

    /// Calls `f(x, y, node)` for every node with i in `is`, j in `js`, creating tiles as needed.
    pub fn for_each_mut(
        &mut self,
        is: std::ops::RangeInclusive<i64>,
        js: std::ops::RangeInclusive<i64>,
        mut f: impl FnMut(f64, f64, &mut Node),
    ) {
        let h = self.spacing;
        self.for_each_node_mut(is, js, |i, j, n| f(i as f64 * h, j as f64 * h, n));
    }

    /// Calls `f(i, j, node)` for every node with i in `is`, j in `js`, creating tiles as needed.
    pub fn for_each_node_mut(
        &mut self,
        is: std::ops::RangeInclusive<i64>,
        js: std::ops::RangeInclusive<i64>,
        mut f: impl FnMut(i64, i64, &mut Node),
    ) {
        let (i0, i1, j0, j1) = (*is.start(), *is.end(), *js.start(), *js.end());
        for ti in i0.div_euclid(TILE)..=i1.div_euclid(TILE) {
            for tj in j0.div_euclid(TILE)..=j1.div_euclid(TILE) {
                let tile = self
                    .tiles
                    .entry((ti, tj))
                    .or_insert_with(|| vec![Node::default(); (TILE * TILE) as usize].into());
                let (ilo, ihi) = ((ti * TILE).max(i0), (ti * TILE + TILE - 1).min(i1));
                let (jlo, jhi) = ((tj * TILE).max(j0), (tj * TILE + TILE - 1).min(j1));
                for i in ilo..=ihi {
                    for j in jlo..=jhi {
                        f(i, j, &mut tile[index(i, j)]);
                    }
                }
            }
        }
    }

    /// Every stored node with its position (x, y) [m], for the viewer and tests.
    pub fn nodes(&self) -> impl Iterator<Item = (f64, f64, &Node)> {
        let h = self.spacing;
        self.tiles.iter().flat_map(move |(&(ti, tj), t)| {
            t.iter().enumerate().map(move |(k, n)| {
                let (i, j) = (ti * TILE + k as i64 / TILE, tj * TILE + k as i64 % TILE);
                (i as f64 * h, j as f64 * h, n)
            })
        })
    }
}

fn index(i: i64, j: i64) -> usize {
    (i.rem_euclid(TILE) * TILE + j.rem_euclid(TILE)) as usize
}

/// The last tiles a run of row reads looked up (or found missing), by key.
#[derive(Debug, Clone, Copy, Default)]
pub struct TileMemo<'a> {
    found: [((i64, i64), Option<&'a [Node]>); 4],
    len: usize,
    next: usize,
}

impl<'a> TileMemo<'a> {
    /// The tile at `key`, from the memo or looked up (and kept, in place of the oldest).
    fn get(&mut self, tiles: &'a Tiles, key: (i64, i64)) -> Option<&'a [Node]> {
        if let Some(&(_, tile)) = self.found[..self.len].iter().find(|(k, _)| *k == key) {
            return tile;
        }
        let tile = tiles.get(&key).map(|t| &t[..]);
        self.found[self.next] = (key, tile);
        self.next = (self.next + 1) % self.found.len();
        self.len = (self.len + 1).min(self.found.len());
        tile
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // The balance's measure: none moved is kept; all taken and none put down is −1; twice
    // what was taken put down is +0.5 (over the larger of the two); a kept balance is 0.
    #[test]
    fn the_volume_imbalance_is_the_lost_share_of_the_moved_soil() {
        let v = |deposited: f64, removed: f64, moved_abs: f64| Volumes {
            change: 0.0,
            deposited,
            removed,
            moved_abs,
        };
        assert_eq!(v(0.0, 0.0, 0.0).imbalance(), 0.0);
        assert_eq!(v(0.0, 2e-9, 0.0).imbalance(), -1.0);
        assert_eq!(v(4e-9, 2e-9, 4e-9).imbalance(), 0.5);
        assert_eq!(v(2e-9, 2e-9, 3e-9).imbalance(), 0.0);
        assert_eq!(v(-1e-9, 1e-9, 1e-9).imbalance(), -2.0);
    }

    proptest::proptest! {
        // The row read a tile's run at a time is the nodes read one by one, either way along
        // the row, across tiles, through tiles never created (0) and from negative indices.
        #[test]
        fn a_row_of_surfaces_is_its_nodes_one_by_one(
            marks in proptest::collection::vec((-40i64..40, -20i64..20, -0.01f64..0.01), 0..60),
            (j, i, forward, len) in (-20i64..20, -40i64..40, proptest::bool::ANY, 0usize..70),
        ) {
            let mut f = HeightField::new(1e-3);
            for (mi, mj, v) in marks {
                f.for_each_node_mut(mi..=mi, mj..=mj, |_, _, n| n.plastic = v);
            }
            let step = if forward { 1 } else { -1 };
            let mut out = vec![f64::NAN; len];
            f.surface_row(j, i, step, &mut out);
            for (k, v) in out.iter().enumerate() {
                proptest::prop_assert_eq!(*v, f.surface(i + step * k as i64, j), "k {}", k);
            }
            // Neighbouring rows through one memo of the tiles (more tiles than it keeps).
            let mut memo = TileMemo::default();
            for row in j - 20..j + 20 {
                f.surface_row_memo(&mut memo, row, i, step, &mut out);
                for (k, v) in out.iter().enumerate() {
                    proptest::prop_assert_eq!(*v, f.surface(i + step * k as i64, row), "row {} k {}", row, k);
                }
            }
        }
    }

    // Nodes keep their state at their place in the bin, on both sides of the origin, and only
    // touched tiles are stored.
    #[test]
    fn nodes_stay_where_they_were_touched() {
        let mut f = HeightField::new(1e-3);
        f.for_each_mut(-20..=-18, 3..=4, |_, _, n| n.plastic = 0.002);
        assert_eq!(f.stored_nodes(), 256, "one tile");
        f.for_each_mut(30..=31, 3..=4, |_, _, n| n.plastic += 0.001);
        let at = |x: f64, y: f64| {
            let (i, j) = f.nearest(x, y);
            -f.surface(i, j)
        };
        assert_eq!(at(-0.019, 0.004), 0.002);
        assert_eq!(at(0.031, 0.003), 0.001);
        assert_eq!(at(0.0, 0.0), 0.0, "untouched");
        let touched: Vec<_> = f.nodes().filter(|(_, _, n)| n.plastic > 0.0).collect();
        assert_eq!(touched.len(), 10);
        for (x, y, n) in touched {
            let (i, j) = f.nearest(x, y);
            assert_eq!(f.get(i, j), Some(n));
        }
    }
}
