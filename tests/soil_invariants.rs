//! G1, the invariants of the emergent soil (issue 14): passivity, the carriage's momentum
//! balance along the rails with the load cell, and convergence in the time step and the node
//! spacing. Each runs the scenario files of `scenarios/` through the same path as
//! `testbed-sim run`. What each would catch is named beside it; the passivity gate is shown to
//! fail on the active-shear mutation.

use testbed_sim::data::{SoilDb, VehicleDb};
use testbed_sim::sim::math::{DQuat, DVec3};
use testbed_sim::sim::run::{CarriageControl, build};
use testbed_sim::sim::scenario::{ResolvedScenario, Scenario};
use testbed_sim::sim::soil_contact::{self, ContactInput, ContactLaws, FootId, LawEdits, SoilState};
use testbed_sim::sim::testbed::{CarriageMode, Testbed, names};
use testbed_sim::terramech::FootShape;
use testbed_sim::validation::SimMutation;
use testbed_sim::validation::sole_law::SoleLine;

const URDF: &str = include_str!("../urdf/testbed.urdf");

/// A scenario file with some keys replaced (`("soil.node_spacing_mm", 0.75.into())`).
fn scenario(file: &str, edits: &[(&str, toml::Value)]) -> ResolvedScenario {
    let text = std::fs::read_to_string(file).unwrap();
    let mut table: toml::Table = toml::from_str(&text).unwrap();
    for (key, value) in edits {
        let (section, name) = key.split_once('.').unwrap_or(("", key));
        let t = if section.is_empty() {
            &mut table
        } else {
            table[section].as_table_mut().unwrap()
        };
        t.insert(name.to_string(), value.clone());
    }
    let s = Scenario::parse(file, &toml::to_string(&table).unwrap()).unwrap();
    s.resolve(&SoilDb::builtin(), &VehicleDb::builtin()).unwrap()
}

const SCENARIOS: [&str; 5] = [
    "scenarios/gait_braked_level.toml",
    "scenarios/braked_slope.toml",
    "scenarios/braked_level.toml",
    "scenarios/driven_level.toml",
    "scenarios/free_level.toml",
];

/// What the energy checks saw over a run.
#[derive(Debug, Default)]
struct Energy {
    /// The most negative dissipation + ε of a step [J] (≥ 0 for a passive soil), and when.
    worst_step: f64,
    worst_at: String,

    /// The most negative balance of the sole's shear alone in a step, its dissipation + bound
    /// [J] (≥ 0 for a passive shear law, whatever the compaction and the face dissipate, up to
    /// the terms `soil_contact`'s docs name as not booked).
    worst_shear_step: f64,
    /// The largest work of the soil on the foot beyond E_el + Σ ε [J] (≤ 0 when passive).
    worst_total: f64,
    /// Σ dissipation and Σ ε [J].
    dissipation: f64,
    slack: f64,
    /// The largest difference between the soil's work and F·Δp + M·Δθ from the foot's poses [J].
    bookkeeping: f64,
}

fn passivity(resolved: &ResolvedScenario, extra: impl Fn(&mut Testbed, f64)) -> Energy {
    let mut tb = build(resolved, URDF).unwrap();
    let foot = tb.model().link_id(names::FOOT).unwrap();
    let mut control = CarriageControl::new(resolved, &tb);
    let steps = (resolved.scenario.duration_s / resolved.scenario.dt_s).round() as u64;
    let mut e = Energy::default();
    let mut last: Option<(DVec3, DQuat, DVec3, DVec3)> = None;
    let mut outside = 0.0;
    for _ in 0..steps {
        control.apply(&mut tb);
        let t = tb.time;
        extra(&mut tb, t);
        // The foot's rotation when the soil reads it, at the start of the step.
        let q = tb.link_pose(foot).1;
        let w = tb.step();
        // A consistency check of the soil's bookkeeping (the same formula, from the poses the
        // testbed reports): the work of the wrench applied over the last step, on the foot
        // base's displacement and the foot's rotation.

        if let Some((p0, q0, f0, m0)) = last {
            outside += f0.dot(w.point - p0) + m0.dot((q * q0.inverse()).to_scaled_axis());
        }
        last = Some((w.point, q, w.force, w.moment));
        let (c, totals) = (w.contact, tb.soil_state.feet[0].totals);
        if c.dissipation + c.slack < e.worst_step {
            e.worst_at = format!("t {:.3} s: {c:?}", tb.time);
        }
        e.worst_step = e.worst_step.min(c.dissipation + c.slack);
        e.worst_shear_step = e.worst_shear_step.min(c.shear_dissipation + c.shear_slack);
        e.worst_total = e.worst_total.max(totals.work + c.elastic_energy - totals.slack);
        (e.dissipation, e.slack) = (totals.dissipation, totals.slack);
    }
    e.bookkeeping = (outside - tb.soil_state.feet[0].totals.work).abs();
    e
}

// Passivity over each scenario: no step creates more energy than the explicit coupling's
// bound ε, and the soil never returns more work than it stores. Σ ε stays a small part of the
// dissipation (braked_slope: 12 %, mostly the bristles' G Δx²/2; gait_braked_level 18 %, from
// its pushes at slip ≈ 1, where the sole slides 62 µm a step: ε is first order in dt and
// halves to 9.4 % at dt = 0.5 ms), so the bound is not what makes it pass.

#[test]
fn the_soil_is_passive_in_every_scenario() {
    for file in SCENARIOS {
        let e = passivity(&scenario(file, &[]), |_, _| {});
        eprintln!("{file}: {e:?}");
        assert!(
            e.worst_step >= -1e-12,
            "{file}: a step created {} J beyond ε",
            -e.worst_step
        );
        assert!(
            e.worst_total <= 1e-12,
            "{file}: the soil returned {} J more than it stored",
            e.worst_total
        );
        assert!(
            e.worst_shear_step >= -1e-12,
            "{file}: the sole's shear created {} J in a step beyond its bound",
            -e.worst_shear_step
        );
        assert!(
            e.slack < 0.2 * e.dissipation,
            "{file}: Σ ε {} vs dissipation {}",
            e.slack,
            e.dissipation
        );
        assert!(
            e.bookkeeping < 1e-6 * e.dissipation,
            "{file}: the soil's work and F·Δp + M·Δθ differ by {}",
            e.bookkeeping
        );
    }
}

// Passivity over reversals, holds and coasting: after braked_slope's stroke the carriage is
// driven forward, then back (the foot's slip over the soil reverses twice), held by a brake,
// then let coast free.
#[test]
fn the_soil_is_passive_over_reversals_holds_and_coasting() {
    let r = scenario("scenarios/braked_slope.toml", &[("duration_s", 4.2.into())]);
    let e = passivity(&r, |tb, t| {
        let mode = match t {
            t if t < 3.0 => return,
            t if t < 3.3 => CarriageMode::Driven {
                speed: 0.02,
                max_force: 20.0,
            },
            t if t < 3.6 => CarriageMode::Driven {
                speed: -0.02,
                max_force: 20.0,
            },
            t if t < 3.9 => CarriageMode::Braked { force: 5.0 },
            _ => CarriageMode::Free,
        };
        tb.set_carriage(mode);
    });
    eprintln!("reversals: {e:?}");
    assert!(
        e.worst_step >= -1e-12,
        "a step created {} J beyond ε",
        -e.worst_step
    );
    assert!(
        e.worst_total <= 1e-12,
        "the soil returned {} J more than it stored",
        e.worst_total
    );
}

// The check fails for the reason it names: with the nodes' shear pushing the sole along its
// motion (SimMutation::ShearAlongMotion, the flaw of the soil before issue 14), the sole's
// shear creates energy well beyond its bound in a step. The foot's total may not show it:
// the Bekker compaction and the face dissipate more in the same steps (and over the run), so
// the mutation is gated on the shear's own balance.
#[test]
fn the_passivity_check_catches_a_shear_along_the_motion() {
    let mut r = scenario("scenarios/braked_slope.toml", &[]);
    r.contact.edits = SimMutation::ShearAlongMotion.edits();
    let e = passivity(&r, |_, _| {});
    eprintln!("mutated: {e:?}");
    assert!(e.worst_shear_step < -1e-6, "the mutation went unseen: {e:?}");
}

// The momentum balance of the moving assembly along the rails: Σ m a_x from the links'
// velocities equals the soil's force on the foot plus the load cell's (brake, drive and
// bearings) minus M g sin θ, within 1 % of the peak soil force, every step of braked_slope,
// driven_level and the four strokes of gait_braked_level. The load cell is the force the
// carriage module applies, not a residual, so a load cell that left out the bearing friction
// (0.05 N, 4 % of the peak) would fail.

#[test]
fn the_rail_momentum_balances_the_soil_and_the_load_cell() {
    for file in [
        "scenarios/braked_slope.toml",
        "scenarios/driven_level.toml",
        "scenarios/gait_braked_level.toml",
    ] {
        let r = scenario(file, &[]);
        let mut tb = build(&r, URDF).unwrap();
        let mut control = CarriageControl::new(&r, &tb);
        let steps = (r.scenario.duration_s / r.scenario.dt_s).round() as u64;
        let (dt, m) = (r.scenario.dt_s, tb.moving_mass());
        let gx = tb.world.gravity.x as f64;
        let (mut worst, mut peak) = (0.0f64, 0.0f64);
        // The rigid bodies' velocities that rapier reports after a step lag the multibody's
        // by one step: the change over step k answers the forces applied in step k − 1.
        let (mut p0, mut applied) = (tb.rail_momentum(), None::<f64>);
        for _ in 0..steps {
            control.apply(&mut tb);
            let w = tb.step();
            let p1 = tb.rail_momentum();
            if let Some(f) = applied {
                worst = worst.max(((p1 - p0) / dt - f).abs());
            }
            applied = Some(w.force.x + tb.load_cell().total() + m * gx);
            peak = peak.max(w.force.x.abs());
            p0 = p1;
        }

        eprintln!("{file}: largest |Σ m a − ΣF| {worst:.3e} N, peak soil force {peak:.3} N");
        assert!(
            worst < 0.01 * peak,
            "{file}: momentum residual {worst} N vs peak soil force {peak} N"
        );
    }
}

/// The peak horizontal soil force of a scenario run with some keys replaced [N].
fn peak_force(file: &str, edits: &[(&str, toml::Value)]) -> f64 {
    let r = scenario(file, edits);
    let s = testbed_sim::sim::run::run(
        &r,
        URDF,
        1,
        &mut testbed_sim::sim::record::NullRecorder,
        &|_| {},
        &|| false,
    )
    .unwrap();
    s.peak_horizontal_n
}

// Convergence in the time step: braked_slope's peak soil force at dt = 1, 0.5 and 0.25 ms
// agrees within 1 % of the peak.
#[test]
fn the_peak_force_converges_in_dt() {
    let f: Vec<f64> = [1e-3, 5e-4, 2.5e-4]
        .iter()
        .map(|&dt| peak_force("scenarios/braked_slope.toml", &[("dt_s", dt.into())]))
        .collect();
    eprintln!("peak force at dt 1, 0.5, 0.25 ms: {f:?}");
    for w in f.windows(2) {
        assert!((w[0] - w[1]).abs() < 0.01 * w[1], "{f:?}");
    }
}

// Convergence in the node spacing: halving the default 1.5 mm changes braked_slope's and
// driven_level's peak soil force by < 1 % of the peak.
#[test]
fn the_peak_force_converges_in_node_spacing() {
    for file in ["scenarios/braked_slope.toml", "scenarios/driven_level.toml"] {
        let f: Vec<f64> = [1.5, 0.75]
            .iter()
            .map(|&h| peak_force(file, &[("soil.node_spacing_mm", h.into())]))
            .collect();
        eprintln!("{file}: peak force at h 1.5, 0.75 mm: {f:?}");
        assert!((f[0] - f[1]).abs() < 0.01 * f[1], "{file}: {f:?}");
    }
}

/// The peak horizontal soil force of a scenario run with some keys replaced [N], while the
/// hip sweeps and over the whole run.
fn sweep_and_run_peaks(file: &str, edits: &[(&str, toml::Value)]) -> (f64, f64) {
    let r = scenario(file, edits);
    let hip = r.hip;
    let end = hip.hold + (hip.end - hip.start) / hip.rate;
    let mut tb = build(&r, URDF).unwrap();
    let mut control = CarriageControl::new(&r, &tb);
    let steps = (r.scenario.duration_s / r.scenario.dt_s).round() as u64;
    let (mut sweep, mut run) = (0.0f64, 0.0f64);
    for _ in 0..steps {
        control.apply(&mut tb);
        let f = tb.step().contact.force.x.abs();
        run = run.max(f);
        if tb.time >= hip.hold && tb.time <= end {
            sweep = sweep.max(f);
        }
    }
    (sweep, run)
}

// The bristle's stiffness ratio (its unloading stiffness over Janosi–Hanamoto's initial
// slope) is a regularisation of the loading: halving and doubling the default changes the
// peak soil force of braked_slope's and driven_level's sweeps by < 2 %. It is not one of a
// reversal: after braked_slope's sweep stops (t > 2.55 s) the braked carriage stick-slips and
// the foot's slip reverses (the force swings to −0.6 N), each node unloading along G, and the
// overshoot that follows is G's (at r_s = 10 it peaks at 1.375 N, 5.1 % over the sweep's
// 1.308 N; before the sole sheared in its own plane it stayed under the sweep's peak, for
// a reason not found). The run's peak is held within 10 %: a guard against a ratio that
// changes the transient's character, not a claim that it is a regularisation.
#[test]
fn the_shear_stiffness_ratio_matters_little() {
    for file in ["scenarios/braked_slope.toml", "scenarios/driven_level.toml"] {
        let d = scenario(file, &[]).contact.shear_stiffness_ratio;
        let f: Vec<(f64, f64)> = [0.5 * d, d, 2.0 * d]
            .iter()
            .map(|&r| sweep_and_run_peaks(file, &[("soil.shear_stiffness_ratio", r.into())]))
            .collect();
        eprintln!(
            "{file}: (sweep, run) peak force at r_s {}, {d}, {}: {f:?}",
            0.5 * d,
            2.0 * d
        );
        let (low, mid, high) = (f[0].0, f[1].0, f[2].0);
        assert!(
            (low - mid).abs() < 0.02 * mid && (high - mid).abs() < 0.02 * mid,
            "{file}: {f:?}"
        );
        let (low, mid, high) = (f[0].1, f[1].1, f[2].1);
        assert!(
            (low - mid).abs() < 0.1 * mid && (high - mid).abs() < 0.1 * mid,
            "{file}, the run's peak: {f:?}"
        );
    }
}

/// A flat sole pressed to `depth` [m] below the undisturbed surface at `x` [m] and held: the
/// poses of `steps` steps (down at 10 mm/s from 2 mm above).
fn press(x: f64, depth: f64, dt: f64) -> Vec<ContactInput> {
    let start = 2e-3;
    let n = ((start + depth) / (0.01 * dt)).ceil() as usize;
    (0..=n + 50)
        .map(|k| ContactInput {
            base: DVec3::new(x, 0.0, start - (k.min(n) as f64 / n as f64) * (start + depth)),
            rotation: DQuat::IDENTITY,
            leg_axis: DVec3::Z,
            dt,
        })
        .collect()
}

/// The normal forces of foot `foot` of `soil` over the poses (a tick of the bin per step).
fn normals(laws: &ContactLaws, soil: &mut SoilState, foot: FootId, poses: &[ContactInput]) -> Vec<f64> {
    poses
        .iter()
        .map(|p| {
            soil.tick();
            soil_contact::step(laws, soil, foot, p).normal()
        })
        .collect()
}

// A press leaves its footprint in every node its sole covered, the edge rows' too: under a
// still edge a node records its yield at once (only an edge moving onto a cell defers it to
// the cell's centre). SAFER-1's sole pressed 5 mm into VL1 at y = h/3, so that its side
// edges cross cells whose centres lie outside it, and lifted: each node whose cell the sole
// covered keeps a plastic sinkage, those of the side rows included. Fails if the still edge's
// nodes defer their yield too (they would spring back: no footprint there, and a store that
// gave back the yield stress through the lift).
#[test]
fn a_press_leaves_its_footprint_under_its_edges() {
    let r = scenario(
        "scenarios/braked_level.toml",
        &[("soil.bulldozing_flow", 0.0.into())],
    );
    let laws = r.contact.laws().unwrap();
    let FootShape::Rectangle { length, width } = r.contact.leg.foot else {
        panic!("SAFER-1's foot is a rectangle");
    };
    let h = r.contact.node_spacing;
    let y0 = h / 3.0;
    let mut soil = SoilState::new(h, 1);
    let down = press(0.0, 5e-3, r.scenario.dt_s);
    let up: Vec<ContactInput> = down.iter().rev().cloned().collect();
    for p in down.iter().chain(&up) {
        let p = ContactInput {
            base: p.base + DVec3::Y * y0,
            ..*p
        };
        soil.tick();
        soil_contact::step(&laws, &mut soil, FootId(0), &p);
    }
    let (mut covered, mut edge_rows) = (0, 0);
    for (x, y, n) in soil.field.nodes() {
        let (du, dv) = (0.5 * length - x.abs(), 0.5 * width - (y - y0).abs());
        if du > -0.5 * h + 1e-9 && dv > -0.5 * h + 1e-9 {
            covered += 1;
            edge_rows += usize::from(dv < 0.0);
            assert!(n.plastic > 1e-3, "({x}, {y}): {n:?}");
        }
    }
    assert!(covered > 40 && edge_rows >= 7, "{covered} {edge_rows}");
}

// More than one foot on the one height field (the soil keyed by foot): a second foot that
// presses into the first one's footprint, shallower than the first went, finds no soil there
// (its nodes were sunk by the first), while on untouched soil the same press carries load;
// two feet pressing apart at the same time feel exactly what each would alone on a bin of its
// own. A soil state per foot (each its own field) fails the first check; a shared per-foot
// state (one face, one last pose) fails the second.
#[test]
fn feet_share_the_height_field_and_keep_their_own_contact() {
    let r = scenario("scenarios/braked_level.toml", &[]);
    let laws = r.contact.laws().unwrap();
    let dt = r.scenario.dt_s;
    let spacing = r.contact.node_spacing;
    let deep = press(0.0, 4e-3, dt);
    let shallow = press(0.0, 2e-3, dt);
    let mut two = SoilState::new(spacing, 2);
    let first = normals(&laws, &mut two, FootId(0), &deep);
    assert!(
        *first.last().unwrap() > 0.1,
        "the first foot carries nothing: {:?}",
        first.last()
    );
    let into = normals(&laws, &mut two, FootId(1), &shallow);
    let fresh = normals(&laws, &mut SoilState::new(spacing, 1), FootId(0), &shallow);
    assert!(*fresh.last().unwrap() > 0.05, "{:?}", fresh.last());
    assert_eq!(
        *into.last().unwrap(),
        0.0,
        "the footprint was not seen: {:?}",
        into.last()
    );
    // Apart, at once: foot 0 at x = 0, foot 1 at x = 0.1 m, one tick a step for both.
    let (a, b) = (press(0.0, 3e-3, dt), press(0.1, 2e-3, dt));
    let mut both = SoilState::new(spacing, 2);
    let mut together = Vec::new();
    for (pa, pb) in a.iter().zip(&b) {
        both.tick();
        let fa = soil_contact::step(&laws, &mut both, FootId(0), pa);
        let fb = soil_contact::step(&laws, &mut both, FootId(1), pb);
        together.push((fa.normal(), fb.normal(), fa.elastic_energy, fb.elastic_energy));
    }
    let alone_a = normals(&laws, &mut SoilState::new(spacing, 1), FootId(0), &a);
    let alone_b = normals(&laws, &mut SoilState::new(spacing, 1), FootId(0), &b);
    for (k, t) in together.iter().enumerate() {
        assert_eq!((t.0, t.1), (alone_a[k], alone_b[k]), "step {k}");
    }
    assert_ne!(both.foot(FootId(0)).totals, both.foot(FootId(1)).totals);
}

// Soil is moved, not deleted (issue 26): over a press, a stroke and the gait scenario, every
// scenario moving its swept soil on (the default flow 1), the field's change of volume
// Σ (pile − s_p) h² is minus the volume compacted Σ (s_p − displaced) h², to 1e-9 of the soil
// moved: what the sole and the face take from one node goes onto another, and erosion only
// passes it between nodes. Would catch a deposit lost or doubled, an erosion step that takes
// more than it gives, a moved volume booked to the wrong node. At flow 0 nothing is moved.
#[test]
fn the_soil_moved_is_the_soil_taken_and_only_compaction_changes_the_volume() {
    for (file, seconds) in [
        ("scenarios/braked_level.toml", 1.0),
        ("scenarios/braked_slope.toml", 4.0),
        ("scenarios/gait_braked_level.toml", 6.0),
    ] {
        for flow in [1.0, 0.4, 0.0] {
            let r = scenario(file, &[("soil.bulldozing_flow", flow.into())]);
            let mut tb = build(&r, URDF).unwrap();
            let steps = (seconds / r.scenario.dt_s).round() as usize;
            for _ in 0..steps {
                tb.step();
            }
            let v = tb.soil_state.field.volumes();
            let tag = format!("{file}, flow {flow}");
            if flow == 0.0 {
                assert_eq!((v.deposited, v.removed, v.moved_abs), (0.0, 0.0, 0.0), "{tag}");
                assert!(v.compacted() > 0.0, "{tag}: {v:?}");
                continue;
            }
            assert!(v.removed > 1e-9, "{tag}: nothing moved: {v:?}");
            assert!(v.compacted() > 0.0, "{tag}: {v:?}");
            let scale = v.moved_abs.max(v.removed);
            assert!(
                (v.change + v.compacted()).abs() <= 1e-9 * scale,
                "{tag}: ΔV {} vs −compacted {} (scale {scale})",
                v.change,
                -v.compacted()
            );
        }
    }
}

/// braked_slope on `soil` at `dt` [s]: the face's Σ ε, its vertical reaction's part, and the
/// soil's Σ dissipation [J].
fn face_epsilon(soil: &str, dt: f64) -> (f64, f64, f64) {
    let r = scenario(
        "scenarios/braked_slope.toml",
        &[("soil.id", soil.into()), ("dt_s", dt.into())],
    );
    let mut tb = build(&r, URDF).unwrap();
    let mut control = CarriageControl::new(&r, &tb);
    let (mut face, mut vertical) = (0.0, 0.0);
    for _ in 0..(r.scenario.duration_s / dt).round() as u64 {
        control.apply(&mut tb);
        let c = tb.step().contact;
        (face, vertical) = (face + c.face_slack, vertical + c.face_vertical_slack);
    }
    (face, vertical, tb.soil_state.feet[0].totals.dissipation)
}

// Passivity per mechanism, the face's share of ε: first order in dt on the soils whose face
// carries a vertical reaction (δ > 0: the dry sand under Earth's gravity, the lunar soil), so
// it halves when dt halves (dry sand 0.161, 0.081, 0.040 J at dt = 1, 0.5, 0.25 ms, of 0.62 J
// dissipated; lunar 8.0e-4, 4.0e-4, 2.0e-4 J of 0.032 J), and the dissipation it bounds
// converges (dry sand 4.6e-4 relative from 1 to 0.5 ms). Almost all of it is the rails'
// element, k Δx²/2: the vertical reaction's part (its work over a step the foot's vertical
// motion turned) is 6.1e-7 J on the dry sand at 1 ms and 1.0e-7 J at 0.5 ms, none on the
// lunar soil; it must not shrink slower than the step. Catches a term of the face's coupling
// that does not shrink with the step (the vertical reaction, applied or not by the sign of
// the last step's motion, if that sign flipped every step).
#[test]
fn the_faces_epsilon_halves_with_the_step() {
    for soil in ["wong-dry-sand-lll", "lunar-lrv-soil"] {
        let (coarse, v0, d0) = face_epsilon(soil, 1e-3);
        let (fine, v1, d1) = face_epsilon(soil, 5e-4);
        eprintln!(
            "{soil}: face ε {coarse:.4e} → {fine:.4e} J (vertical {v0:.4e} → {v1:.4e}), dissipation {d0:.5e} → {d1:.5e} J"
        );
        assert!(coarse > 1e-3 * d0, "{soil}: the face books no ε: {coarse}");
        assert!(v1 <= 0.6 * v0, "{soil}: the vertical reaction's ε {v0} → {v1}");
        assert!((fine / coarse - 0.5).abs() < 0.03, "{soil}: {coarse} → {fine}");
        assert!((d1 / d0 - 1.0).abs() < 1e-3, "{soil}: dissipation {d0} → {d1}");
    }
}

/// Where a sole is pressed and slid: its centre's offset across travel [m] from a row of
/// nodes and its yaw [rad].
#[derive(Debug, Clone, Copy)]
struct Place {
    across: f64,
    yaw: f64,
}

/// The sole on a row of nodes, square to travel.
const ON_A_ROW: Place = Place {
    across: 0.0,
    yaw: 0.0,
};

/// The sole's thrust Ho and the soil's normal force [N] of `laws` on fresh soil: pressed flat
/// to `depth` [m] at dt [s] at `place`, held, then slid back along the rails at 5 mm/s, read
/// when it has slid each of `slides` [m].
fn sole_after_slides(
    laws: &ContactLaws,
    spacing: f64,
    dt: f64,
    depth: f64,
    slides: &[f64],
    place: Place,
) -> Vec<(f64, f64)> {
    let mut soil = SoilState::new(spacing, 1);
    let poses: Vec<ContactInput> = press(0.0, depth, dt)
        .into_iter()
        .map(|p| ContactInput {
            base: p.base + DVec3::new(0.0, place.across, 0.0),
            rotation: DQuat::from_rotation_z(place.yaw) * p.rotation,
            ..p
        })
        .collect();
    normals(laws, &mut soil, FootId(0), &poses);
    let step = 5e-3 * dt;
    let mut out = Vec::new();
    let (mut slid, mut k) = (0.0, 0);
    for &target in slides {
        let mut read = (0.0, 0.0);
        while slid < target - 0.5 * step {
            k += 1;
            slid = k as f64 * step;
            soil.tick();
            let pose = ContactInput {
                base: DVec3::new(-slid, place.across, -depth),
                ..poses[poses.len() - 1]
            };
            let f = soil_contact::step(laws, &mut soil, FootId(0), &pose);
            read = (f.shear_ho, f.normal());
        }
        out.push(read);
    }
    out
}

/// The largest |simulated / kinematic − 1| of `rows` (slide [m], simulated, kinematic), each
/// row printed under `label`.
fn worst_of(label: &str, rows: &[(f64, f64, f64)]) -> f64 {
    let err = rows.iter().map(|r| (r.1 / r.2 - 1.0).abs()).fold(0.0, f64::max);
    eprintln!("{label}: worst {:.3} %", 100.0 * err);
    for (d, got, want) in rows {
        eprintln!(
            "  d {:.3} mm: {got:.5} N vs {want:.5} N ({:+.3} %)",
            d * 1e3,
            100.0 * (got / want - 1.0)
        );
    }
    err
}

/// ∫ₐᵇ f by Simpson's rule over `intervals` (even) intervals.
fn simpson(a: f64, b: f64, intervals: usize, f: impl Fn(f64) -> f64) -> f64 {
    let h = (b - a) / intervals as f64;
    let weight = |i: usize| match i {
        0 => 1.0,
        i if i == intervals => 1.0,
        i if i % 2 == 1 => 4.0,
        _ => 2.0,
    };
    (0..=intervals)
        .map(|i| weight(i) * f(a + i as f64 * h))
        .sum::<f64>()
        * h
        / 3.0
}

/// The exact kinematic integral of the nodes' own law over a sole of shape `foot` slid back
/// by `d` [m] over soil of uniform strength `tau_max` [Pa]: along each chord of the sole (of
/// length L across its width), a node under the sole since the press has slid d, one met
/// since by the edge that runs onto fresh soil (the rear one, leading the slide back) has
/// slid its distance x from that edge (the sole is convex), so
/// Ho = ∫ τ_max ∫₀ᴸ (1 − e^(−min(x, d)/K)) dx dy [N]. A disc by Simpson's rule on y = R sin θ.
fn kinematic_thrust(foot: FootShape, tau_max: f64, k: f64, d: f64) -> f64 {
    let m = |p: f64| -(-p / k).exp_m1();
    let chord = |length: f64| {
        let run = d.min(length);
        run - k * m(run) + (length - run) * m(d)
    };
    match foot {
        FootShape::Rectangle { length, width } => width * tau_max * chord(length),
        FootShape::Circle { radius } => {
            let half = std::f64::consts::FRAC_PI_2;
            tau_max
                * simpson(-half, half, 4000, |theta| {
                    chord(2.0 * radius * theta.cos()) * radius * theta.cos()
                })
        }
    }
}

/// The sole's Ho against [`kinematic_thrust`] at slides of 0.25 to 4 K and past the sole's
/// length, on VL1 under SAFER-1's foot, pressed to 5 mm; excavation and bulldozing off, so
/// that every node carries the same Bekker stress (the check is of the shear's discretisation:
/// the node grid, the coverage of its edges, the path each node starts and accumulates, the
/// bristle and its cap). Returns (slide [m], simulated, kinematic) per slide.
fn sole_against_its_kinematics(
    spacing_mm: f64,
    edits: LawEdits,
    disc: bool,
    place: Place,
) -> Vec<(f64, f64, f64)> {
    let mut keys = vec![
        ("soil.node_spacing_mm", spacing_mm.into()),
        ("soil.excavation_rate_per_mm", 0.0.into()),
        ("soil.bulldozing_flow", 0.0.into()),
    ];
    if disc {
        // A 6 mm disc (113 mm², SAFER-1's sole is 125 mm²) on SAFER-1's shank.
        let foot: toml::Table = toml::from_str(
            "shape = \"circle\"\nradius_mm = 6.0\nleg_width_mm = 2.0\nstepping_angle_deg = 90.0",
        )
        .unwrap();
        keys.push(("foot", foot.into()));
    }
    let mut r = scenario("scenarios/braked_level.toml", &keys);
    // The reference is the soil's own law, whatever edit the simulated soil carries.
    let laws = r.contact.laws().unwrap();
    r.contact.edits = edits;
    let simulated_laws = r.contact.laws().unwrap();
    let foot = r.contact.leg.foot;
    let length = match foot {
        FootShape::Rectangle { length, .. } => length,
        FootShape::Circle { radius } => 2.0 * radius,
    };
    let (depth, n) = (5e-3f64, &laws.nodes);
    let tau_max = n.cohesion + n.bekker_k * depth.powf(n.bekker_n) * n.tan_phi;
    let k = n.shear_k;
    let slides: Vec<f64> = [0.25 * k, 0.5 * k, k, 2.0 * k, 4.0 * k, 1.5 * length]
        .into_iter()
        .collect();
    let got = sole_after_slides(
        &simulated_laws,
        r.contact.node_spacing,
        r.scenario.dt_s,
        depth,
        &slides,
        place,
    );
    slides
        .iter()
        .zip(got)
        .map(|(&d, (ho, _))| (d, ho, kinematic_thrust(foot, tau_max, k, d)))
        .collect()
}

// The sole's force at low slip against the exact kinematic integral of its own law (issue 26:
// a consistency check of the simulation with the law it was built from, named so): over
// slides of a quarter of K to past the sole's length, the nodes' Ho is ∫ τ_max
// (1 − e^(−min(x, d)/K)) dx dy, two-sided, for SAFER-1's rectangle within 4 % at the default
// spacing of 1.5 mm and 0.5 % at 0.375 mm, for a 6 mm disc within 3 % and 0.5 %, the error
// falling by a third or more each time the spacing halves: converging to the law. (Before a
// disc's node started its path at its distance along the sole's length to the edge, the
// chord's, it started at the radial distance, shorter where the arc meets the soil
// obliquely: 2.24, 1.27, 0.79 %, a saturated excess that halved only over a fourfold
// refinement; this test's fine tolerance catches that.) The force–slip
// curve below slip 0.5 rises through
// exactly these slides, which G3 does not gate. Catches (asserted below) the G4 linear shear
// ramp (55 % off at worst) and K not scaled to the foot (Godbole–Alcock left out, 88 %); a
// node that starts its path where the sole's edge meets its cell rather than its centre, and
// a path counted twice, fail it too (mutations of the simulator's code, tried by hand).
#[test]
fn the_soles_shear_is_the_kinematic_integral_of_its_law() {
    for disc in [false, true] {
        let mut worst = Vec::new();
        for spacing in [1.5, 0.75, 0.375] {
            let rows = sole_against_its_kinematics(spacing, LawEdits::NONE, disc, ON_A_ROW);
            worst.push(worst_of(&format!("spacing {spacing} mm"), &rows));
        }
        eprintln!("disc {disc}: {worst:?}");
        // Measured 2026-12-25 at spacings 1.5, 0.75, 0.375 mm: SAFER-1's rectangle 3.07, 0.80,
        // 0.32 %; the 6 mm disc 2.24, 0.50, 0.30 %.
        let (coarse, fine) = if disc { (0.03, 0.005) } else { (0.04, 0.005) };
        assert!(worst[0] < coarse && worst[2] < fine, "disc {disc}: {worst:?}");
        assert!(
            worst[1] < 0.67 * worst[0] && worst[2] < 0.67 * worst[1],
            "the error does not shrink with the spacing: {worst:?}"
        );
    }
    for (name, edits) in [
        (
            "linear shear",
            LawEdits {
                linear_shear: true,
                ..LawEdits::NONE
            },
        ),
        (
            "K unscaled",
            LawEdits {
                unscaled_shear_modulus: true,
                ..LawEdits::NONE
            },
        ),
    ] {
        let rows = sole_against_its_kinematics(1.5, edits, false, ON_A_ROW);
        let err = worst_of(name, &rows);
        assert!(err > 0.1, "{name} went unseen: {rows:?}");
    }
}

// A disc is round: turned about its axis, its sole's thrust is the same, and off a row of
// nodes by a fraction of the spacing it stays as close to its law's integral as on one, at
// every spacing (a disc's node starts its path where the edge reaches it along its motion,
// whatever the foot's yaw). Measured 2026-12-25: turned by 0.5 rad, the thrust the same to
// 1.3e-8 (gated at 1e-6); off a row by h/3, within 0.86, 0.40, 0.38 % of the law at 1.5,
// 0.75, 0.375 mm (on a row 2.24, 0.50, 0.30 %). Catches the path's start measured along the
// sole's length instead of along the motion (turned: 0.11 % apart, tried by hand); the
// radial start fails the fine tolerance of the test above (0.79 % at 0.375 mm).
#[test]
fn a_discs_sole_is_the_same_turned_or_off_a_row() {
    let mut worst = Vec::new();
    for spacing in [1.5, 0.75, 0.375] {
        let h = spacing * 1e-3;
        let on = sole_against_its_kinematics(spacing, LawEdits::NONE, true, ON_A_ROW);
        let turned = Place {
            across: 0.0,
            yaw: 0.5,
        };
        let turned = sole_against_its_kinematics(spacing, LawEdits::NONE, true, turned);
        for (a, b) in on.iter().zip(&turned) {
            assert!(
                (a.1 / b.1 - 1.0).abs() < 1e-6,
                "spacing {spacing} mm, slide {}: {a:?} turned {b:?}",
                a.0
            );
        }
        let off = Place {
            across: h / 3.0,
            yaw: 0.0,
        };
        let off = sole_against_its_kinematics(spacing, LawEdits::NONE, true, off);
        worst.push(worst_of(&format!("disc off a row, spacing {spacing} mm"), &off));
    }
    eprintln!("disc off a row by h/3: {worst:?}");
    assert!(worst[0] < 0.04 && worst[2] < 0.005, "{worst:?}");
    assert!(worst[2] < 0.5 * worst[0], "{worst:?}");
}

/// The excavation's exact kinematic integral: the normal force [N] (all of it on the sole
/// where, as on VL1 under a vertical face, δ = 0 and the face carries no vertical reaction,
/// and at fixed depth the damper none) a rectangular sole of
/// `width` × `length` [m] held at sinkage `z` [m] still carries after sliding back by `d` [m],
/// each node's column z − e excavated at Δe = κ_s (z − e) Δj_p, so e = z (1 − e^(−κ_s j_p)),
/// with j_p = p − K m(p)/r_s its plastic slip (the path p = min(x, d) less the bristle's
/// elastic part τ/G at the cap), and σ = k (z − e)ⁿ.
fn kinematic_normal(laws: &ContactLaws, width: f64, length: f64, z: f64, d: f64) -> f64 {
    let n = &laws.nodes;
    let m = |p: f64| -(-p / n.shear_k).exp_m1();
    let sigma = |p: f64| {
        let plastic = (p - n.shear_k * m(p) / n.stiffness_ratio).max(0.0);
        n.bekker_k * (z * (-n.excavation * plastic).exp()).powf(n.bekker_n)
    };
    let run = d.min(length);
    width * (simpson(0.0, run, 2000, sigma) + (length - run) * sigma(d))
}

// The slip sinkage's process against its own kinematics (issue 26: a consistency check of
// the excavation with the law it was built from): SAFER-1's sole held 5 mm deep in VL1 and
// slid back, the soil moving nothing on (flow 0), loses the normal force that the excavated
// columns no longer carry, as `kinematic_normal` integrates it, within 1.5 % at the default
// spacing and 0.5 % at 0.375 mm (two-sided), over slides of K/4 to past the sole's length.
// In a stroke the leg's servo holds the load, so the foot sinks to recover this loss: the
// slip sinkage. Measured 2026-12-24: 0.58, 0.13 and 0.095 % at 1.5, 0.75 and 0.375 mm. Fails
// with no excavation (98 %, asserted); tried by hand on the simulator's code: the whole depth z
// excavated rather than the column left (37 %), the stress not reduced by the excavated
// column (98 %), and the excavation driven by the path rather than the plastic slip (1.2 %,
// caught by the 0.5 % bound at the finest spacing only).
#[test]
fn the_soles_excavation_is_the_kinematic_integral_of_its_law() {
    let run = |spacing: f64, rate_per_mm: Option<f64>| {
        let mut keys = vec![
            ("soil.node_spacing_mm", spacing.into()),
            ("soil.bulldozing_flow", 0.0.into()),
        ];
        if let Some(rate) = rate_per_mm {
            keys.push(("soil.excavation_rate_per_mm", rate.into()));
        }
        let reference = scenario("scenarios/braked_level.toml", &keys[..2]);
        let laws = reference.contact.laws().unwrap();
        // The reference is the soil's own excavation rate, whatever the run's.
        let r = scenario("scenarios/braked_level.toml", &keys);
        let FootShape::Rectangle { length, width } = r.contact.leg.foot else {
            panic!("SAFER-1's foot is a rectangle");
        };
        let (depth, k) = (5e-3, laws.nodes.shear_k);
        let slides = [0.25 * k, k, 4.0 * k, length, 1.5 * length];
        let got = sole_after_slides(
            &r.contact.laws().unwrap(),
            r.contact.node_spacing,
            r.scenario.dt_s,
            depth,
            &slides,
            ON_A_ROW,
        );
        let rows: Vec<(f64, f64, f64)> = slides
            .iter()
            .zip(got)
            .map(|(&d, (_, normal))| (d, normal, kinematic_normal(&laws, width, length, depth, d)))
            .collect();
        rows
    };
    let worst: Vec<f64> = [1.5, 0.75, 0.375]
        .iter()
        .map(|&spacing| worst_of(&format!("spacing {spacing} mm"), &run(spacing, None)))
        .collect();
    assert!(worst[0] < 0.015 && worst[2] < 0.005, "{worst:?}");
    let rows = run(1.5, Some(0.0));
    assert!(
        worst_of("no excavation", &rows) > 0.1,
        "no excavation went unseen: {rows:?}"
    );
}

/// The sole's own vertical force, and its laws' along the same motion on lines of nodes
/// 0.05 mm apart ([`SoleLine`]), as SAFER-1's sole on VL1 (nothing moved on) is pressed 8 mm
/// deep pitched by `pitch_deg` (positive: down towards the leading edge, −X) and slid back
/// 40 mm at 54 mm/s, turning by `turn_deg` and rising by `rise` [m] as it slides: (slide [m],
/// simulated, law) every 5 mm.
fn sole_along_a_motion(
    spacing_mm: f64,
    edits: LawEdits,
    (pitch_deg, turn_deg, rise): (f64, f64, f64),
) -> Vec<(f64, f64, f64)> {
    let mut r = scenario(
        "scenarios/braked_level.toml",
        &[
            ("soil.node_spacing_mm", spacing_mm.into()),
            ("soil.bulldozing_flow", 0.0.into()),
        ],
    );
    let reference = r.contact.laws().unwrap();
    r.contact.edits = edits;
    let laws = r.contact.laws().unwrap();
    let dt = r.scenario.dt_s;
    let mut line = SoleLine::new(reference.nodes, r.contact.leg.foot);
    let mut soil = SoilState::new(r.contact.node_spacing, 1);
    let depth = 8e-3;
    let pose = |slid: f64| {
        let angle = pitch_deg + turn_deg * slid / 0.04;
        let rotation = DQuat::from_rotation_y(-angle.to_radians());
        (DVec3::new(-slid, 0.0, -depth + rise * slid / 0.04), rotation)
    };
    let mut step = |base: DVec3, rotation: DQuat| {
        soil.tick();
        let input = ContactInput {
            base,
            rotation,
            leg_axis: DVec3::Z,
            dt,
        };
        let f = soil_contact::step(&laws, &mut soil, FootId(0), &input);
        (f.sole_normal, line.step(base, rotation))
    };
    for p in press(0.0, depth, dt) {
        step(p.base, pose(0.0).1);
    }
    let (per_step, mut out) = (54e-3 * dt, Vec::new());
    for k in 1..=(0.04 / per_step).round() as usize {
        let slid = k as f64 * per_step;
        let (base, rotation) = pose(slid);
        let (got, want) = step(base, rotation);
        if k % (5e-3 / per_step).round() as usize == 0 {
            out.push((slid, got, want));
        }
    }
    out
}

// The sole's force against its laws' along the motion it makes, as a stroke's sole pitches
// and rises (issue 26: a consistency check of the grid with the law it applies, at a
// resolution the grid cannot reach). A sole pitched down towards its leading edge, or rising
// as it slides, carries on a strip about σ/K_e / tan θ behind that edge (0.1 mm / tan 2° =
// 3 mm), and a node of the 1.5 mm grid used to record its yield when the edge first touched
// its cell, deeper than the sole went by the time the edge passed its centre: 26-30 % short
// under a 2° pitch (G4's `yield_at_first_touch` here, asserted over 20 %), 24 % on a stroke's
// recorded motion, halving with the spacing. Recorded at the centre's passing (a midpoint
// rule), measured 2026-12-24, worst at 1.5 / 0.375 mm: pitched 2°, 1.8 / 1.9 %; turning from
// 4° to −2°, 5.7 / 1.7 % (at 0.11 N, the strip narrowest); level and rising 0.3 mm, 1.0 /
// 0.8 %. Both sides count the shear's vertical part on the tilted sole (τ t_z / n_z, 1.4 %
// at 2° on VL1: left out of the reference, it was the residual that did not shrink).
#[test]
fn a_pitched_or_rising_soles_force_converges_to_its_laws_along_the_motion() {
    let motions = [(2.0, 0.0, 0.0), (4.0, -6.0, 0.0), (0.0, 0.0, 0.3e-3)];
    let mut worst = Vec::new();
    for motion in motions {
        for spacing in [1.5, 0.375] {
            let rows = sole_along_a_motion(spacing, LawEdits::NONE, motion);
            worst.push(worst_of(&format!("{motion:?} at {spacing} mm"), &rows));
        }
    }
    // (1.5 mm, 0.375 mm) per motion.
    for pair in worst.chunks(2) {
        assert!(pair[0] < 0.06 && pair[1] < 0.025, "{worst:?}");
    }
    let first_touch = LawEdits {
        yield_at_first_touch: true,
        ..LawEdits::NONE
    };
    let rows = sole_along_a_motion(1.5, first_touch, motions[0]);
    let first = worst_of("recorded at the first touch", &rows);
    assert!(first > 0.20, "{first}");
}
