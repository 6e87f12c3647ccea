//! Foot–soil contact: the soil as a height field of nodes fixed in the bin (after Chrono SCM,
//! Krenn & Hirzinger), each applying its element laws (Bekker, Mohr–Coulomb, Janosi–Hanamoto)
//! to what the foot does to it, and the soil around the foot's sides as surface elements
//! (trial wedges over the deformed surface, at-rest friction on the flanks) mobilised by one
//! elasto-plastic element. Nothing here is told the slip: the force/slip and slip/sinkage
//! curves come out of the motion. Soil the sole sweeps can be moved, not deleted
//! ([`bulldozing`]).
//!
//! - **Nodes** ([`node`]): under the sole, each node has its own sinkage z (the sole's depth
//!   below the node's reference: the undisturbed surface raised by any soil moved onto it), its own plastic sinkage (Bekker yield with
//!   SCM's elastic unloading, so footprints persist), its own Janosi–Hanamoto shear on an
//!   elasto-plastic bristle driven by the sole's displacement over it projected on the sole's
//!   own plane (its unit directions over the bin's X and across), reset when the node leaves
//!   contact. A sole moving along its own normal, as a leaning leg presses, therefore shears
//!   nothing: an assumption, the one that pairs with a pressure normal to the sole (relative
//!   to the soil's vertical columns such a sole still slides δ tan θ; a soil that followed
//!   the columns would shear, and excavate, by that). A sliding foot meets fresh nodes at its leading edge, so the shear
//!   displacement varies across the sole as the motion makes it. A node's share of the sole is
//!   the fraction of its cell the sole covers (analytic for the box and the disc), so the
//!   forces converge with the spacing instead of stepping as nodes enter; under an edge moving
//!   onto its cell a node records its yield from when the edge reaches its centre, the mean
//!   instant its cell's soil yields ([`NodeLaws::update_at_edge`]), which a sole pitched or
//!   rising as it slides, loading a strip a few millimetres behind its leading edge, needs
//!   (under a still edge, the sides of a sliding sole and a press, at once).
//! - **Slip sinkage by shear excavation**: Lyasko (J. Terramechanics 47, 2010) attributes slip
//!   sinkage to soil removed from under the contact by shearing. Each node loses
//!   Δe = κ_s (z − e) Δj_p of its compressed column per plastic slip Δj_p, κ_s [1/m] a
//!   property of the soil (the node knows nothing of the foot), and the Bekker yield acts on
//!   z − e. In steady sliding a node x behind the leading edge has e = z (1 − e^(−κ_s x)) and
//!   a flat rectangular foot of length l carries W at z / z₀ = [n κ / (1 − e^(−n κ))]^(1/n),
//!   κ = κ_s l (a disc: 1.81 at κ = 1.594, n = 1.1: 1.98). The default κ_s makes that ratio
//!   2, Lyasko's (1 + i)/(1 − 0.5 i) at i = 0.5, for n = 1 and SAFER-1's 10 mm foot
//!   ([`DEFAULT_EXCAVATION_RATE`]; an assumption, fitted to no measurement). Lyasko's factor is
//!   a wheel's and free of size; this mechanism's is not: a 20 mm foot slid steadily on the
//!   default sinks to 3.3 z₀ (κ = 3.19). What this mechanism cannot give is Lyasko's growth with slip:
//!   a translating foot shears each node by its own slip over it, min(x, i S) for a stroke S,
//!   so slip enters only through i S / l and z(i) saturates near that ratio once the foot has
//!   slid a foot length (i ≳ 0.2 in the default suite), where Lyasko keeps rising (3.45 at
//!   i = 0.9). The validation reports the emergent z(i) against Lyasko; it does not gate it.
//! - **Face** ([`face`]): the leading face strip by strip across its width, each strip's
//!   passive force from a trial-wedge search over the deformed surface ahead of it
//!   ([`wedge`]: Coulomb's wedge with McKyes' force balance), and the flanks' at-rest friction
//!   row by row at their own depth; one elasto-plastic element mobilises their sum. No
//!   leg-level closed form of `model/` is evaluated here: its Reece/McKyes, Rankine and side
//!   friction are what the tests compare with on a flat surface. For a dry cohesionless
//!   medium the face's element law may instead be RFT ([`rft_face`], `[soil] face_law =
//!   "rft"`): each strip a plate element loaded by `model/`'s RFT element stress
//!   σ = ζ α(β, γ) |z| (Li, Zhang & Goldman 2013) at its depth below the deformed surface,
//!   and no flank term.
//!
//! The wrench is the sum of the node forces where they act (the centre of pressure follows),
//! the foot-level normal damping at the foot base centre, and the face force one third of

//! the face depth above the sole's leading edge (Reece's γ term is triangular; the cohesion
//! and surcharge terms would act at half depth: an assumption).
//!
//! **Energy.** The soil's elastic store E_el is summed over the nodes and the face. The work
//! the soil does on the foot over a step is that of the wrench applied during it on the foot's
//! actual rigid displacement; the dissipation −W − ΔE_el is ≥ −ε, where ε is the explicit
//! coupling's bound (the force is computed before rapier moves the foot): (K_e Δz² + G Δx²)/2
//! per unit area of node (in contact or leaving it; Δx the node's slide in the sole's plane), k_f Δx²/2 for the face, c_n A dt Δż²/4 for
//! the damper. Three further terms are **not** coupling errors and do not vanish with dt; they are
//! booked in ε so that the gate tests the rest, and named here because they are the model's own
//! energy sources: the elastic energy of the soil the sole's edge slides onto (a node's energy
//! per area times the growth of its share of the sole; the leading edge's compaction is work
//! the vertical columns do not see — about k/K_e ≈ 2 % of the compaction energy), the work
//! a node under a moving edge not yet recording its yield can give back as the sole rises
//! (σ_y Δz per unit area: it holds the yield stress with no plastic strain, a store σ²/2K_e
//! does not count), and the work of the face's vertical reaction over a step in which the
//! foot's vertical motion turned (first order in Δz: a foot chattering vertically could pump
//! energy through it unseen).
//! The nodes' shear is also booked alone ([`ContactForce::shear_dissipation`]: its G Δx²/2 per
//! unit of the sole's area, a shrinking node's bound on the share its last force acted on).
//! **Not booked**, in either book: the change of a node's sole area with the sole's tilt
//! (share × h² × Δ(1/n_z), a store growing as the sole tilts: E tan θ Δθ), and a share a step
//! ago read along the sole's normal where the node's column is vertical (off by tan θ of the
//! sole's normal motion, so a tilted, sheared sole pressed along its normal shifts its edges
//! over the columns with no slide to bound it: about 1e-9 J a step, estimated, not run); and
//! the wrench's work on a finite rotation, second order. The scenarios' slide and the
//! compaction cover them; a per-pose previous share (the coverage at the last pose) and the
//! work of Σ F_i ⊗ r_i on R − I would book them.

//!
//! The rig is planar (rail X, hip pitch, leg axis): its sole's shear acts along the sole's
//! direction over X. A walking rover's sole nodes shear across too
//! ([`ContactLaws::with_shear_across`]); the face
//! and flanks act along X only, and soil the sole excavates or sweeps is carried along X only
//! (by the sign of the node's X motion: excavated by a purely sideways slip it stays where it
//! is, compacted).
//!
//! Bekker's b and Godbole–Alcock's K are the whole foot's, not the contact patch's as in
//! Chrono SCM (b = 2 A / P of the patch). On the full sole SCM's b is L W / (L + W), 5.6 mm
//! for SAFER-1's 10 × 12.5 mm foot where Bekker's plate convention, which LPTPT's eq. 8 and
//! the database's k_c use, takes min(L, W) = 10 mm: k_c / b would differ from the model's by
//! construction, not by a mechanism. A partial patch (touch-down, a pitched sole's edge)
//! would have its own b and K, but its perimeter counted over nodes is a staircase (4/π
//! too long on a disc's arc, at any spacing), so neither would converge with the spacing.

mod bulldozing;
mod face;
mod face_element;
mod height_field;
mod model;
mod node;
mod rft_face;
mod sole;
mod state;
mod wedge;

use crate::terramech::FootShape;

use super::math::{DMat3, DQuat, DVec3};
pub use bulldozing::{EROSION_EVERY, Sweep};
pub use face::{FaceLaw, FaceLaws, MIN_PUSH_SPEED, MIN_WEDGE_DEG, Passive, SolePose, follow_rise};
pub use face_element::FaceState;
pub use height_field::{HeightField, Node, Volumes};
pub use model::{ContactLaws, ContactModel, LawEdits, check_ratio_and_rate, defaults, static_sinkage};
pub use node::{NodeLaws, NodeStress, reset_shear};
use sole::{SoleMap, coverage, footprint, footprint_half_extents};
pub use state::{EnergyTotals, FootContact, FootId, SoilState};

/// κ = κ_s l of the shear excavation that gives a flat rectangular foot z / z₀ = 2 in steady
/// sliding (n = 1): the root of κ / (1 − e^(−κ)) = 2 (see the module docs).
pub const DEFAULT_EXCAVATION: f64 = 1.593_624_260_040_040_6;

/// The foot length [m] the default excavation rate is set on: SAFER-1's 10 mm, the rig's foot.
pub const EXCAVATION_REFERENCE_LENGTH: f64 = 0.010;

/// The default shear excavation rate κ_s [1/m]: [`DEFAULT_EXCAVATION`] on
/// [`EXCAVATION_REFERENCE_LENGTH`], 159.4 /m (an assumption: see the module docs).
pub const DEFAULT_EXCAVATION_RATE: f64 = DEFAULT_EXCAVATION / EXCAVATION_REFERENCE_LENGTH;

/// The largest excavation rate a run accepts [1/m] (10 /mm: a 10 mm foot's κ = 100).
pub const MAX_EXCAVATION_RATE: f64 = 1e4;

/// The foot this step, in the bin frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactInput {
    /// The foot base centre [m].
    pub base: DVec3,
    /// The foot's orientation (sole normal = rotation · Z, length along rotation · X).
    pub rotation: DQuat,
    /// Unit vector along the leg from the foot towards the hip.
    pub leg_axis: DVec3,
    /// Time step [s].
    pub dt: f64,
}

/// What the soil does to the foot this step. Components along X are signed (forward +).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactForce {
    /// Force on the foot, bin frame [N].
    pub force: DVec3,
    /// Moment on the foot about the foot base centre [N·m].
    pub moment: DVec3,
    /// Ho: the nodes' shear along X [N] (the force's Y part carries their shear across).
    pub shear_ho: f64,
    /// The horizontal part of the sole's pressure when the sole is tilted [N] (with Ho, Fd,
    /// Fa and Ff it makes the horizontal force).
    pub sole_tilt: f64,
    /// The sole's nodes' vertical force [N] (the normal force less the damper's and the
    /// face's).
    pub sole_normal: f64,
    /// Fd, mobilised [N].
    pub draught_fd: f64,
    /// Fa, mobilised [N].
    pub active_fa: f64,
    /// Ff, mobilised [N].
    pub friction_ff: f64,
    /// Sinkage of the foot base centre below the undisturbed surface [m].
    pub sinkage: f64,
    /// Deepest plastic sinkage under the foot [m].
    pub plastic_sinkage: f64,
    /// Rake angle of the face the soil acts on [rad] (0 out of contact).
    pub rake: f64,
    /// Depth of the leading face below the surface ahead [m].
    pub face_depth: f64,
    /// Area of the sole in contact [m²] and the nodes carrying it.
    pub contact_area: f64,
    /// Nodes in contact.
    pub nodes: u32,
    /// Centre of pressure of the nodes' vertical forces, X in the bin frame [m].
    pub pressure_centre_x: f64,
    /// Elastic store E_el [J].
    pub elastic_energy: f64,
    /// Work of the soil on the foot over the last step [J], and its dissipation −W − ΔE_el.
    pub work: f64,
    /// See `work`.
    pub dissipation: f64,
    /// ε of this step [J].
    pub slack: f64,
    /// The face's part of `slack` [J]: its element's explicit coupling along the rails, and
    /// its vertical reaction's work over a step the foot's vertical motion turned.
    pub face_slack: f64,
    /// The vertical reaction's part of `face_slack` [J].
    pub face_vertical_slack: f64,
    /// The sole's shear alone this step [J]: −W_s − ΔE_s, W_s the work of the shear forces
    /// the nodes applied last step on the foot's displacement since and E_s the bristles'
    /// store, as `dissipation` is of the whole wrench. Its bound `shear_slack` is the
    /// bristles' part of ε: G |Δx|²/2 on the sole's area in contact, leaving it and shrinking
    /// (on the share last step's force acted on), and the store of the share slid onto. A
    /// passive shear, applied as its law states, keeps `shear_dissipation + shear_slack ≥ 0`
    /// on every step up to the terms the module docs name as not booked, which the foot's
    /// total cannot show in steps where the compaction and the face dissipate more.
    pub shear_dissipation: f64,
    /// See `shear_dissipation`.
    pub shear_slack: f64,
    /// The foot's slip displacement during this stance [m].
    pub stance_shear_displacement: f64,
}

impl ContactForce {
    /// Normal force (up) [N].
    pub fn normal(&self) -> f64 {
        self.force.z
    }

    /// Horizontal force along the rails [N].
    pub fn horizontal(&self) -> f64 {
        self.force.x
    }
}

/// The foot's rigid displacement since the last step: the material point now at p was at
/// `m · p + t`; `base` is the base centre's displacement [m], `rotation` the rotation vector [rad].
struct Motion {
    m: DMat3,
    t: DVec3,
    base: DVec3,
    rotation: DVec3,
}

impl Motion {
    fn new(state: &FootContact, input: &ContactInput) -> Motion {
        let (p0, q0) = state.last_pose.unwrap_or((input.base, input.rotation));
        let m = DMat3::from_quat(q0 * input.rotation.inverse());
        Motion {
            t: p0 - m * input.base,
            m,
            base: input.base - p0,
            rotation: (input.rotation * q0.inverse()).to_scaled_axis(),
        }
    }
}

/// The sum over the nodes under the sole.
#[derive(Default)]
struct NodeSum {
    force: DVec3,
    moment: DVec3,
    tilt: f64,
    normal: f64,
    area: f64,
    nodes: u32,
    moment_x: f64,
    plastic: f64,
    energy: f64,
    slack: f64,
    /// The nodes' shear alone: its force and moment about the base, store and bound.
    shear_force: DVec3,
    shear_moment: DVec3,
    shear_energy: f64,
    shear_slack: f64,
}

/// Advances foot `foot`'s contact one step (after [`SoilState::tick`]) and returns the soil's
/// wrench on it; `laws` are that foot's.
pub fn step(laws: &ContactLaws, soil: &mut SoilState, foot: FootId, input: &ContactInput) -> ContactForce {
    let (field, stamp, state) = (&mut soil.field, soil.step, &mut soil.feet[foot.0]);
    debug_assert_eq!(
        laws.spacing,
        field.spacing(),
        "a foot's laws are for another field"
    );
    let motion = Motion::new(state, input);
    let (f0, m0) = state.last_wrench;
    let work = f0.dot(motion.base) + m0.dot(motion.rotation);
    let mut sum = nodes_under_sole(laws, field, (stamp, foot.0), input, &motion, &mut state.sweep);
    move_soil(laws, field, stamp, input, &state.sweep, sum.nodes > 0);
    let dt = input.dt;
    let sinking = -motion.base.z / dt;
    let damper = (laws.damping * sum.area * sinking).max(-sum.normal);
    let cop = if sum.normal > 0.0 {
        sum.moment_x / sum.normal
    } else {
        input.base.x
    };
    // The damper regularises the sinking; at the base centre its work is exactly that of the
    // base's speed, which its bound c A dt Δż²/4 needs.
    // The damper's force of last step acted on last step's area.
    let d_speed = sinking - state.last_sinking_speed;
    let damped_area = sum.area.max(state.last_contact_area);
    sum.slack += 0.25 * laws.damping * damped_area * dt * d_speed * d_speed;
    sum.force += DVec3::Z * damper;

    let face = face_force(laws, field, state, input, &motion);
    add_force(&mut sum, input.base, face.point, face.force);

    let energy = sum.energy + face.energy;
    let dissipation = -work - (energy - state.elastic_energy);
    let slack = sum.slack + face.slack;
    let t = &mut state.totals;
    t.work += work;
    t.dissipation += dissipation;
    t.slack += slack;
    count_stance(state, sum.nodes > 0 || face.depth > 0.0, motion.base.x);
    state.elastic_energy = energy;
    state.last_pose = Some((input.base, input.rotation));
    state.last_wrench = (sum.force, sum.moment);
    let shear_dissipation = shear_balance(state, &sum, &motion);
    state.last_sinking_speed = sinking;
    state.last_contact_area = sum.area;
    ContactForce {
        force: sum.force,
        moment: sum.moment,
        shear_ho: sum.shear_force.x,
        sole_tilt: sum.tilt,
        sole_normal: sum.normal,

        draught_fd: face.passive.fd,
        active_fa: face.passive.fa,
        friction_ff: face.passive.ff,
        sinkage: (-input.base.z).max(0.0),
        plastic_sinkage: sum.plastic,
        rake: face.passive.rake,
        face_depth: face.depth,
        contact_area: sum.area,
        nodes: sum.nodes,
        pressure_centre_x: cop,
        elastic_energy: energy,
        work,
        dissipation,
        slack,
        face_slack: face.slack,
        face_vertical_slack: face.vertical_slack,
        shear_dissipation,
        shear_slack: sum.shear_slack,
        stance_shear_displacement: state.stance_shear_displacement,
    }
}

/// Counts a stance begun when the foot touches again, and the slip `dx` [m] along X in it.
fn count_stance(state: &mut FootContact, touching: bool, dx: f64) {
    if touching && !state.in_contact {
        state.stances += 1;
        state.stance_shear_displacement = 0.0;
    }
    if touching {
        state.stance_shear_displacement += dx;
    }
    state.in_contact = touching;
}

/// The sole's shear alone this step ([`ContactForce::shear_dissipation`]): −W_s − ΔE_s, W_s the
/// work of the shear wrench the nodes applied last step on the foot's displacement since and
/// E_s the bristles' store; keeps this step's for the next.
fn shear_balance(state: &mut FootContact, sum: &NodeSum, motion: &Motion) -> f64 {
    let (f0, m0) = state.last_shear_wrench;
    let work = f0.dot(motion.base) + m0.dot(motion.rotation);
    let dissipation = -work - (sum.shear_energy - state.shear_energy);
    state.last_shear_wrench = (sum.shear_force, sum.shear_moment);
    state.shear_energy = sum.shear_energy;
    dissipation
}

/// Puts down what the sole swept this step and erodes the foot's neighbourhood (every step
/// while it sweeps, one step in [`EROSION_EVERY`] while it only touches).
fn move_soil(
    laws: &ContactLaws,
    field: &mut HeightField,
    stamp: u64,
    input: &ContactInput,
    sweep: &Sweep,
    touching: bool,
) {
    let p = input.base;
    let hx = footprint_half_extents(laws, input).0;
    if laws.lose_moved {
        return;
    }
    sweep.deposit(field, stamp, p.x, |y| match laws.foot {
        FootShape::Rectangle { .. } => hx,
        // Clear of a disc's radial ramp (half a spacing wide).
        FootShape::Circle { radius } => ((radius + laws.spacing).powi(2) - (y - p.y).powi(2))
            .max(0.0)
            .sqrt(),
    });
    // While soil is being put down the pile is relaxed every step (a deposit is one node's
    // worth, a spike the face would read as depth); then one step in EROSION_EVERY.
    // Without a flow nothing is ever put down, and only moved soil erodes.
    if laws.flow > 0.0 && touching && (sweep.total() > 0.0 || stamp % EROSION_EVERY == 0) {
        let (is, js) = footprint(laws, input);
        bulldozing::erode(field, stamp, &is, &js, laws.tan_repose);
    }
}

fn add_force(sum: &mut NodeSum, base: DVec3, point: DVec3, f: DVec3) {
    sum.force += f;
    sum.moment += (point - base).cross(f);
}

/// What every node of one foot's step needs.
struct SoleStep<'a> {
    laws: &'a ContactLaws,
    stamp: u64,
    foot: usize,
    p: DVec3,
    frame: [DVec3; 3],
    cell: (f64, f64),
    map: SoleMap,
}

fn nodes_under_sole(
    laws: &ContactLaws,
    field: &mut HeightField,
    (stamp, foot): (u64, usize),
    input: &ContactInput,
    motion: &Motion,
    sweep: &mut Sweep,
) -> NodeSum {
    let q = input.rotation;
    let (ex, ey, n) = (q * DVec3::X, q * DVec3::Y, q * DVec3::Z);
    let h = laws.spacing;
    let ctx = SoleStep {
        laws,
        stamp,
        foot,
        p: input.base,
        frame: [ex, ey, n],
        cell: match laws.foot {
            FootShape::Rectangle { .. } => (h / ex.x.abs().max(0.1), h / ey.y.abs().max(0.1)),
            // A disc's ramp is radial: the cell foreshortened by the sole's tilt, whatever
            // its yaw (the same as the rectangle's along a sole pitched only).
            FootShape::Circle { .. } => {
                let c = h / n.z.abs().max(0.1);
                (c, c)
            }
        },
        map: SoleMap::new(input, motion),
    };
    let (is, js) = footprint(laws, input);
    sweep.start(&js);
    let mut sum = NodeSum::default();
    // (x, y) as `HeightField::for_each_mut` gives them; the row j itself, not (y / h) rounded.
    field.for_each_node_mut(is, js, |i, j, node| {
        node_step(&ctx, (i as f64 * h, j as f64 * h, j), node, &mut sum, sweep)
    });
    sum
}

/// One node under (or leaving) the sole this step (inlined into the field's loop, as the
/// closure it replaced was: a call per node costs a quarter of the nodes' instructions).
#[inline(always)]
fn node_step(
    c: &SoleStep,
    (x, y, row): (f64, f64, i64),
    node: &mut Node,
    sum: &mut NodeSum,
    sweep: &mut Sweep,
) {
    let (laws, map, p, [ex, ey, n]) = (c.laws, &c.map, c.p, c.frame);
    let ((hu, hv), h) = (c.cell, laws.spacing);
    let (dx, dy) = (x - p.x, y - p.y);
    let zs = p.z + map.z[0] * dx + map.z[1] * dy;
    let u = map.u[0] * dx + map.u[1] * dy;
    let v = map.v[0] * dx + map.v[1] * dy;
    let (share, inside) = coverage(laws.foot, u, v, hu, hv);
    if node.stamp == c.stamp && node.foot != c.foot {
        // Another foot carries this node this step.
        return;
    }
    let dp = map.d0 + map.d[0] * dx + map.d[1] * dy;
    // The node's share a step ago, the sole then being `dp` back from where it is (read along
    // the sole's normal: exact for a level sole; see the module docs' "not booked").
    let (u0, v0) = (u + dp.dot(ex), v + dp.dot(ey));
    let grown = || share - coverage(laws.foot, u0, v0, hu, hv).0;
    let above = node.pile.min(node.surface() - zs);
    if above > 0.0 && share > 0.0 && grown() > 0.0 {
        // The moving edge meets soil moved here before, above the sole: loose, it is pushed
        // on, not pressed.
        node.pile -= sweep.add(row, dp.x, above);
    }
    // The node's sinkage counts from its reference, raised by the soil moved onto it.
    let z = node.pile - zs;
    if share <= 0.0 || z <= node.plastic {
        if node.stamp + 1 == c.stamp && node.foot == c.foot {
            let before = coverage(laws.foot, u0, v0, hu, hv).0;
            leaving(c, node.stiffness, dp, before * h * h, sum);
        }
        return;
    }
    if node.stamp + 1 != c.stamp || node.foot != c.foot {
        // A node the edge is still short of starts its path when the edge reaches its centre
        // (to the step), as the soil there does: second-order in h at a rectangle's edge, a
        // disc's measured along the node's motion (sole::path_start; tests/soil_invariants.rs).
        let start = sole::path_start(laws.foot, (u, v), (u - u0, v - v0), inside, h);
        node::reset_shear(node, start.min(0.0));
    }
    node.stamp = c.stamp;
    node.foot = c.foot;
    let grown = grown();
    let (plastic, excavated) = (node.plastic, node.excavated);
    // The node's compression changes by the sole's motion along its normal (a point
    // sliding along a tilted sole moves up or down with it), its shear by the motion in the
    // sole's plane.
    // The yield is recorded once the edge moving onto the cell reaches its centre.
    let record = inside >= 0.0 || grown <= 0.0 || laws.yield_at_touch;
    let s = laws
        .nodes
        .update_at_edge(node, z, slide(laws, map, dp), dp.dot(n) / n.z, record);
    // Entering under the moving edge, the node's yield is the face pushing its soil on;
    // what shearing excavates is carried along the sole's slip.
    let swept = if grown > 0.0 {
        (node.plastic - plastic).max(0.0)
    } else {
        0.0
    };
    let moved = laws.flow * (swept + node.excavated - excavated);
    node.displaced += sweep.add(row, dp.x, moved.min(node.plastic - node.displaced));
    let area = share * h * h;
    book_energy(sum, &s, map.area_ratio, area, grown * h * h);
    add_node_force(c, DVec3::new(x, y, zs), &s, area, sum);
    sum.plastic = sum.plastic.max(node.plastic - node.pile);
}

/// A node's force, its stress `s` on `area` [m²] of the bin plane, at `at`, into the sum.
#[inline(always)]
fn add_node_force(c: &SoleStep, at: DVec3, s: &NodeStress, area: f64, sum: &mut NodeSum) {
    let (map, p, n) = (&c.map, c.p, c.frame[2]);
    // The pressure acts normal to the sole (σ over the projected area vertically), so that
    // its work is the node's change of compression; the shear acts in the sole's plane,
    // conjugate to the node's slide, on the sole's area over the node.
    let pressure = s.sigma * area / n.z * n;
    let shear = (s.tau * area) * map.t_force[0] + (s.tau_y * area) * map.t_force[1];
    let f = shear + pressure;
    add_force(sum, p, at, f);
    sum.shear_force += shear;
    sum.shear_moment += (at - p).cross(shear);
    sum.tilt += pressure.x;
    sum.normal += f.z;
    sum.moment_x += at.x * f.z;
    sum.area += area;
    sum.nodes += 1;
}

/// A node leaving contact this step: its last force, on `area` [m²] of the bin plane, worked
/// on a displacement that took it past separation, at most (K_e Δz² + G Δx²)/2 per unit area
/// beyond what it stored (the shear's on the sole's area).
#[inline(always)]
fn leaving(c: &SoleStep, stiffness: f64, dp: DVec3, area: f64, sum: &mut NodeSum) {
    let (laws, map, n) = (c.laws, &c.map, c.frame[2]);
    let dzn = dp.dot(n) / n.z;
    let [dx, dy] = slide(laws, map, dp);
    let shear = 0.5 * stiffness * (dx * dx + dy * dy) * map.area_ratio;
    sum.slack += area * (0.5 * laws.nodes.elastic_modulus * dzn * dzn + shear);
    sum.shear_slack += area * shear;
}

/// A node's store and bound, on its `area` [m²] of the bin plane, whose share changed by
/// `grown` [m²] this step (the change of 1 / n_z is not booked); the bristle's are per unit
/// of the sole's area (× `area_ratio`, 1 / n_z).
/// The soil the sole's edge slides onto brings its store in (booked in ε), and last step's
/// force acted on the share the node had then, so a shrinking node's bound is on that share
/// (the store it loses with its share can be less than the bound it sheds).
#[inline(always)]
fn book_energy(sum: &mut NodeSum, s: &NodeStress, area_ratio: f64, area: f64, grown: f64) {
    let (shear_energy, shear_slack) = (s.shear_energy * area_ratio, s.shear_slack * area_ratio);
    sum.slack += grown.max(0.0) * (s.energy + shear_energy);
    sum.shear_slack += grown.max(0.0) * shear_energy;
    let shrunk = (-grown).max(0.0);
    sum.slack += shrunk * (s.slack + shear_slack);
    sum.shear_slack += shrunk * shear_slack;
    sum.energy += (s.energy + shear_energy) * area;
    sum.slack += (s.slack + shear_slack) * area;
    sum.shear_energy += shear_energy * area;
    sum.shear_slack += shear_slack * area;
}

/// The sole's displacement `dp` over a node as the node's shear sees it: its components along
/// the sole's unit directions [`SoleMap::t`] (over X, and across under a rover), so that a
/// sole moving along its own normal (a leaning leg's press) does not shear the soil it
/// presses. For a level sole it is the displacement in the bin plane.
fn slide(laws: &ContactLaws, map: &SoleMap, dp: DVec3) -> [f64; 2] {
    [map.t[0].dot(dp), if laws.across { map.t[1].dot(dp) } else { 0.0 }]
}

/// The face element's force and where it acts.
struct Face {
    force: DVec3,
    point: DVec3,
    passive: Passive,
    depth: f64,
    energy: f64,
    slack: f64,
    vertical_slack: f64,
}

fn face_force(
    laws: &ContactLaws,
    field: &HeightField,
    state: &mut FootContact,
    input: &ContactInput,
    motion: &Motion,
) -> Face {
    let p = input.base;
    let q = input.rotation;
    let (ex, n) = (q * DVec3::X, q * DVec3::Z);
    let sole = SolePose {
        base: p,
        slope: [-n.x / n.z, -n.y / n.z],
        half_length: match laws.foot {
            FootShape::Rectangle { length, .. } => 0.5 * length * ex.x.abs(),
            FootShape::Circle { radius } => radius,
        },
    };
    let d = input.leg_axis;
    // The rear face (s > 0) pushes the foot forward; its leading edge under the foot's centre.
    let edge = |s: f64| {
        let x = p.x - s * sole.half_length;
        (x, sole.z(x, p.y))
    };
    // The element moves with the point its force acts at, on the face it loads.
    let s0 = state.face.loaded_side(motion.base.x);
    let (x0, z0) = edge(s0);
    let p0 = DVec3::new(x0, p.y, z0 + state.face_depth / 3.0);
    let dp = p0 - (motion.m * p0 + motion.t);
    // Its direction of motion into the soil, while it has one (face.rs's docs).
    if state.face_depth == 0.0 {
        state.face_rise = 0.0;
    }
    let push = -s0 * dp.x;
    if push > MIN_PUSH_SPEED * input.dt && !laws.level_face_motion {
        state.face_rise = follow_rise(state.face_rise, push, dp.z, laws.mobilisation);
    }
    let rise = state.face_rise;
    let capacity = |s: f64| {
        laws.faces
            .passive(field, &sole, s, d.z.atan2(s * d.x) + laws.rake_offset, rise)
    };
    let out = state.face.update((dp.x, dp.z), laws.mobilisation, capacity);
    let side = if out.x != 0.0 { out.x.signum() } else { 1.0 };
    let (x, z) = edge(side);
    let depth = out.passive.depth;
    state.face_depth = depth;
    Face {
        force: DVec3::new(out.x, 0.0, out.z),
        point: DVec3::new(x, p.y, z + depth / 3.0),
        passive: Passive {
            fd: side * out.passive.fd,
            fa: side * out.passive.fa,
            ff: side * out.passive.ff,
            rake: if depth > 0.0 { out.passive.rake } else { 0.0 },
            ..out.passive
        },
        depth,
        energy: out.energy,
        slack: out.slack,
        vertical_slack: out.vertical_slack,
    }
}
