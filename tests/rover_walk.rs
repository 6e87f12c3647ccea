//! The rover in rapier (issue 27): built from its URDF, standing on the soil, walking on a
//! rigid floor.

use std::sync::Arc;

use testbed_sim::data::{SoilDb, VehicleDb};
use testbed_sim::sim::rover::gait::RoverGait;
use testbed_sim::sim::rover::{Floor, RoverConfig, RoverModel, RoverRun};
use testbed_sim::sim::soil_contact::ContactModel;

const MARS: f64 = 3.71;

fn config(id: &str, gait: RoverGait, floor: Floor, g: f64) -> RoverConfig {
    let db = VehicleDb::builtin();
    RoverConfig::for_rover(db.get(id).unwrap().rover.as_ref().unwrap(), gait, floor, g)
}

fn start(id: &str, c: RoverConfig) -> RoverRun {
    let db = VehicleDb::builtin();
    RoverRun::new(Arc::new(RoverModel::new(db.get(id).unwrap(), c).unwrap()))
}

fn soil(vehicle: &str, soil: &str, g: f64) -> Floor {
    let db = VehicleDb::builtin();
    let record = db.get(vehicle).unwrap();
    let soils = SoilDb::builtin();
    let s = soils.get(soil).unwrap().soil.clone();
    Floor::Soil(ContactModel::with_defaults(
        s,
        record.vehicle.leg,
        g,
        record.vehicle.stepping_angle,
    ))
}

// The built rover stands where the kinematics put it: every sole at its first target below
// the body (rapier's forward kinematics of the URDF's rotated frames against
// `rover::forward`), the soles on z = 0, the masses the vehicle's. Catches a joint frame
// turned the wrong way, a coordinate of the wrong sign, a leg mounted on the wrong side.
#[test]
fn the_built_rover_stands_where_the_kinematics_put_it() {
    for id in [
        "safer-1",
        "lptpt-hexapod-20kg",
        "dfki-scorpion",
        "spacebit-asagumo",
    ] {
        let c = config(id, RoverGait::Tripod, Floor::Rigid { friction: 0.8 }, MARS);
        let h = c.body_height;
        let run = start(id, c);
        let model = run.model();
        let (com, _) = run.centre_of_mass();
        assert!(com.z > 0.0 && com.z < h, "{id}: {com}");
        let mass = run.mass();
        assert!(
            (mass - model.mass).abs() < 1e-5 * model.mass,
            "{id}: rapier carries {mass} kg of {}",
            model.mass
        );
        for i in 0..run.feet.len() {
            let want = model.foot_target(i, 0.0, 0.0) + testbed_sim::sim::math::DVec3::new(0.0, 0.0, h);
            let got = run.foot_position(i);
            assert!((got - want).length() < 2e-6, "{id} leg {i}: {got} against {want}");
            assert!(got.z.abs() < 2e-6, "{id} leg {i}: sole at {got}");
        }
    }
}

// Standing on the soil, the feet carry the rover: their normal forces sum to m g cos θ
// within 1 % at every step of the last half second, on a level bin and tilted 10°; over that
// half second the momentum balance closes (the impulse of the feet's forces and of gravity
// against the change of the rover's momentum, within 0.5 % of m g cos θ times the time: the
// soil's shear holds the downhill pull m g sin θ); and the height hold keeps the hips within
// 0.1 mm of their height as the feet sink, and the body within 0.1 mm of its place across
// travel (before the sole's shear acted across travel it drifted 6 mm in 7 s). Measured on viking-vl1 at Mars gravity: 4.4 mm of
// sinkage level, 3.1 to 5.7 mm tilted (the downhill feet deeper). Catches the soil's force
// applied with the wrong sign or not at all, gravity not turned with the bin, a height hold
// that pushes the wrong way. (The point the force acts at is not tested here.)
#[test]
fn standing_on_the_soil_the_feet_carry_the_weight() {
    use testbed_sim::sim::math::DVec3;
    for tilt_deg in [0.0f64, 10.0] {
        let theta = tilt_deg.to_radians();
        let mut c = config(
            "safer-1",
            RoverGait::Wave,
            soil("safer-1", "viking-vl1", MARS),
            MARS,
        );
        c.speed = 0.0;
        c.tilt = theta;
        let (h, dt) = (c.body_height, c.dt);
        let mut run = start("safer-1", c);
        let m = run.model().mass;
        let (w, gravity) = (
            m * MARS,
            DVec3::new(-MARS * theta.sin(), 0.0, -MARS * theta.cos()),
        );
        let (mut impulse, mut p0) = (DVec3::ZERO, DVec3::ZERO);
        for k in 0..2500 {
            if k == 2000 {
                p0 = run.centre_of_mass().1;
            }
            run.step();
            if k < 2000 {
                continue;
            }
            let f: DVec3 = run.feet.iter().map(|f| f.force).sum();
            impulse += (f + m * gravity) * dt;
            let normal = f.z / (w * theta.cos());
            assert!(
                (normal - 1.0).abs() < 0.01,
                "tilt {tilt_deg}: Σ Fz / (m g cos θ) = {normal} at {}",
                run.time
            );
            let (p, _) = run.body_pose();
            assert!(
                (p.z - h).abs() < 1e-4,
                "tilt {tilt_deg}: hips at {} against {h}",
                p.z
            );
            assert!(
                p.y.abs() < 1e-4,
                "tilt {tilt_deg}: the body drifted across travel to {}",
                p.y
            );
        }
        let gap = (impulse - (run.centre_of_mass().1 - p0)) / (w * theta.cos() * 500.0 * dt);
        let sinkage: Vec<f64> = run.feet.iter().map(|f| f.sinkage).collect();
        eprintln!(
            "tilt {tilt_deg}°: sinkage {sinkage:.4?} m, momentum balance gap {:.2e} of m g cos θ T",
            gap.length()
        );
        assert!(gap.length() < 5e-3, "tilt {tilt_deg}: {gap}");
        assert!(sinkage.iter().all(|&z| z > 1e-3), "{sinkage:?}");
    }
}

// Standing on the rigid floor the feet's normal forces, read from rapier's contact impulses,
// sum to m g within 1 % over the last half second (mean; step to step they scatter by a few
// percent). Catches an impulse not divided by the step, or read with the wrong sign.
#[test]
fn standing_on_a_rigid_floor_the_contacts_carry_the_weight() {
    let mut c = config("safer-1", RoverGait::Wave, Floor::Rigid { friction: 0.8 }, MARS);
    c.speed = 0.0;
    let mut run = start("safer-1", c);
    let w = run.model().mass * MARS;
    let mut sum = 0.0;
    for k in 0..2500 {
        run.step();
        if k >= 2000 {
            sum += run.feet.iter().map(|f| f.force.z).sum::<f64>() / 500.0;
        }
    }
    eprintln!("rigid floor, standing: mean Σ Fz / (m g) = {:.5}", sum / w);
    assert!((sum / w - 1.0).abs() < 0.01, "{}", sum / w);
}

// On a rigid floor the wave walks at its commanded speed (SAFER-1, μ = 0.8, Mars gravity):
// over four whole cycles after a standing start, slip 1 − v / v* = −0.35 % (gated at ±6 %),
// heading drift −0.06° (gated at 2°). Its n − 1 planned stance feet are not all loaded: with
// each foot's load averaged over 10 ms, 5 feet carry the rover in 59 % of the steps, 4 in
// 24 %, 3 in 2.4 %, 6 (touch-down overlapping lift-off) in 14 %. Five stiff position servos
// on a rigid floor share the load indeterminately and one foot is often left unloaded;
// touch-down by load and force-controlled stance (issue 27) are not built. Gated: at least 4
// feet loaded in 95 % of the steps, never fewer than 3. Catches feet that slide back (the
// pad feet tried first, scuffing round with the coxa's yaw, lost 11 % at μ = 0.8; with the
// cycloid swing also tried first) and a gait that drops the body.
#[test]
fn on_a_rigid_floor_the_wave_walks_at_its_speed() {
    let w = rigid_walk("safer-1", RoverGait::Wave);
    let legs = w.count.len() - 1;
    assert!(w.slip.abs() < 0.06, "slip {}", w.slip);
    assert!(w.drift_deg.abs() < 2.0, "drift {}°", w.drift_deg);
    assert!(w.share(legs - 2) >= 0.95, "{:?}", w.count);
    assert!(w.count[..legs - 3].iter().all(|&n| n == 0), "{:?}", w.count);
}

// The octopod's wave and the quadruped's crawl on the same rigid floor (μ = 0.8, Mars
// gravity), over four cycles after one: DFKI SCORPION's wave slips −1.04 % with a heading
// drift of −0.04°, the Asagumo's crawl −0.53 % and 0.18° (gated as SAFER-1's: ±6 %, 2°). The
// octopod's feet: seven loaded in 70 % of the steps, all eight in 30 % (gated: at least five
// in 95 %, never fewer than four). The crawl's: three in 57 %, four in 43 %, two in 0.5 %
// (gated: at least three in 95 %, never fewer than two). The static stability margin of the
// loaded feet about the centre of mass (the legs' masses counted) is positive in 97.6 % and
// 96.3 % of the steps (gated at 90 %; SAFER-1's wave 95.8 %: a foot just landed or about to
// lift carries less than the threshold). Catches the crawl without its sway:
// the body then tips onto the diagonal of its support (1.3 mm of margin, legs a fifth of the
// mass), two feet loaded in 23 % of the steps, slip 1.6 %.
#[test]
fn on_a_rigid_floor_the_octopod_and_the_quadruped_walk_at_their_speed() {
    for (id, gait, at_least) in [
        ("dfki-scorpion", RoverGait::Wave, 5),
        ("spacebit-asagumo", RoverGait::Crawl, 3),
    ] {
        let w = rigid_walk(id, gait);
        assert!(w.slip.abs() < 0.06, "{id}: slip {}", w.slip);
        assert!(w.drift_deg.abs() < 2.0, "{id}: drift {}°", w.drift_deg);
        assert!(w.share(at_least) >= 0.95, "{id}: {:?}", w.count);
        assert!(
            w.count[..at_least - 1].iter().all(|&n| n == 0),
            "{id}: {:?}",
            w.count
        );
        assert!(w.stable >= 0.9, "{id}: margin > 0 in {} of the steps", w.stable);
    }
}

/// A walk on the rigid floor: its slip, heading drift and how many steps had each count of
/// loaded feet.
struct RigidWalk {
    slip: f64,
    drift_deg: f64,
    count: Vec<u64>,
    /// The share of the steps whose static stability margin, from the centre of mass and the
    /// loaded feet, was positive.
    stable: f64,
}

impl RigidWalk {
    /// The share of the steps with `n` or more feet loaded.
    fn share(&self, n: usize) -> f64 {
        self.count[n..].iter().sum::<u64>() as f64 / self.count.iter().sum::<u64>() as f64
    }
}

/// `id` walking `gait` on a rigid floor (μ = 0.8, Mars gravity) for four cycles after a
/// standing start and one cycle.
fn rigid_walk(id: &str, gait: RoverGait) -> RigidWalk {
    let c = config(id, gait, Floor::Rigid { friction: 0.8 }, MARS);
    let (speed, stand) = (c.speed, c.stand);
    let mut run = start(id, c);
    let period = run.model().config().period(run.model().plan.duty);
    let legs = run.feet.len();
    let w = run.model().mass * MARS;
    let (t0, t1) = (stand + period, stand + 5.0 * period);
    let (mut x0, mut yaw0) = (0.0, 0.0);
    let mut count = vec![0u64; legs + 1];
    let mut mean = vec![0.0; legs];
    let mut stable = 0u64;
    while run.time < t1 {
        run.step();
        if run.time >= t0 && x0 == 0.0 {
            x0 = run.body_pose().0.x;
            yaw0 = run.body_attitude()[0];
        }
        // Each foot's load over the last 10 ms: rapier's contacts between the ball feet and
        // the floor chatter step to step (a stance of stiff legs on a rigid floor shares its
        // load indeterminately).
        for (m, f) in mean.iter_mut().zip(&run.feet) {
            *m += (f.force.z - *m) / 10.0;
        }
        if run.time >= t0 {
            count[mean.iter().filter(|&&m| m > 0.02 * w / legs as f64).count()] += 1;
            stable += u64::from(run.stability_margin(0.02 * w / legs as f64) > 0.0);
        }
    }
    let v = (run.body_pose().0.x - x0) / (t1 - t0);
    let w = RigidWalk {
        slip: 1.0 - v / speed,
        drift_deg: (run.body_attitude()[0] - yaw0).to_degrees(),
        stable: stable as f64 / count.iter().sum::<u64>() as f64,
        count,
    };
    eprintln!(
        "{id} {gait:?} on a rigid floor: slip {:.2} %, heading drift {:.2}°, loaded feet {:?}, margin > 0 in {:.1} % of the steps",
        100.0 * w.slip,
        w.drift_deg,
        w.count,
        100.0 * w.stable
    );
    w
}

// Determinism: two runs of one model give the same bits, on the soil and walking.
#[test]
fn a_rover_run_is_deterministic() {
    let c = config(
        "safer-1",
        RoverGait::Tripod,
        soil("safer-1", "viking-vl1", MARS),
        MARS,
    );
    let db = VehicleDb::builtin();
    let model = Arc::new(RoverModel::new(db.get("safer-1").unwrap(), c).unwrap());
    let trace = |model: &Arc<RoverModel>| {
        let mut run = RoverRun::new(model.clone());
        let mut out = Vec::new();
        for _ in 0..1500 {
            run.step();
            let (p, q) = run.body_pose();
            out.extend([p.x, p.y, p.z, q.x, q.y, q.z, q.w].map(f64::to_bits));
            out.extend(run.feet.iter().map(|f| f.force.z.to_bits()));
        }
        out
    };
    assert_eq!(trace(&model), trace(&model));
}

// Bad settings are errors naming the field, the value and what is allowed; a servo too fast
// for the step names dt.
#[test]
fn bad_rover_settings_are_clear_errors() {
    let db = VehicleDb::builtin();
    let record = db.get("safer-1").unwrap();
    let base = config("safer-1", RoverGait::Wave, Floor::Rigid { friction: 0.8 }, MARS);
    let cases: [(fn(&mut RoverConfig), &str); 6] = [
        (|c| c.speed = -0.01, "speed_m_s = -0.01"),
        (|c| c.body_height = 0.5, "body_height_m = 0.5"),
        (|c| c.floor = Floor::Rigid { friction: 0.0 }, "floor.friction = 0"),
        (|c| c.dt = 0.02, "dt_s = 0.02"),
        (|c| c.servo_saturation = 0.001, "dt_s = 0.001: the"),
        (
            |c| c.reach = 0.026 + 0.0325 + 0.9 * 0.068,
            "first foot target is out of reach",
        ),
    ];
    for (edit, want) in cases {
        let mut c = base.clone();
        edit(&mut c);
        let err = RoverModel::new(record, c).err().expect(want).to_string();
        assert!(err.contains(want), "{err} (want {want})");
    }
    let no_rover = db.records.iter().find(|r| r.rover.is_none()).unwrap();
    let err = RoverModel::new(no_rover, base).err().unwrap().to_string();
    assert!(err.contains("has no [vehicle.rover]"), "{err}");
}

// The drawbar protocol on the soil (SAFER-1, tripod, viking-vl1, Mars gravity): each level's
// pull is its fraction of the weight; at each forward level the soil's mean thrust on the feet
// balances the tether within 1 % of the weight (Newton over whole cycles at a near-steady
// speed: the tether and the feet are the only horizontal forces; measured within 1 mN), the
// body stays out of the soil, and the rover walks straight (sideways speed under 5 % of its
// forward speed, measured 1.2, 2.8 and 0.15 %: the sole's shear holds the feet across
// travel); the protocol stops after the first level at which the rover goes backwards or its
// body meets the soil (the body has no soil contact: such a point is not a measurement).
// Measured: forward at 0, 0.1 and 0.2 W (slip 0.43, 0.33, 0.33, sinkage 12 to 14 mm);
// at 0.3 W the feet dig to 30 mm, the body reaches the soil and the rover goes back. LPTPT's
// gait-summed pull at the forward points is printed (1.6 W), not gated; its gap to the tether,
// term by term (`drawbar::gap`), closes on every foot once, its first term is LPTPT's own pull,
// and the footprints lower it (the stance faces in the soil at least 3 mm shallower than their
// soles sink). Catches a tether
// pulling the wrong way, doubled or not at all, a soil that gives no shear across travel (the
// rover ran sideways at up to 6 m/s before the bristle was made two-dimensional), a protocol
// that does not stop.
#[test]
fn the_drawbar_protocol_on_the_soil() {
    use testbed_sim::sim::rover::drawbar::{self, DrawbarProtocol};
    let db = VehicleDb::builtin();
    let record = db.get("safer-1").unwrap();
    let c = config(
        "safer-1",
        RoverGait::Tripod,
        soil("safer-1", "viking-vl1", MARS),
        MARS,
    );
    let model = Arc::new(RoverModel::new(record, c).unwrap());
    let levels = vec![0.0, 0.1, 0.2, 0.3, 0.4, 0.5];
    let protocol = DrawbarProtocol {
        levels: levels.clone(),
        settle_cycles: 1,
        measure_cycles: 2,
    };
    let points = drawbar::measure(&model, &protocol).unwrap();
    let w = model.mass * MARS;
    let gaps = drawbar::gaps(&model, record, &points).unwrap().unwrap();
    for ((p, l), g) in points.iter().zip(&levels).zip(&gaps) {
        eprintln!("  gap {g:?}");
        // LPTPT's pull taken apart: its first term is LPTPT's own gait-summed pull (the prepared
        // leg model against `predict`), the loaded stance feet, the unloaded and the swing feet
        // are every foot once (the soil's thrust), and the stance faces stand shallower below
        // the deformed surface than the soles sink below the undisturbed one (the feet walk in
        // footprints: the trench term takes LPTPT's pull down).
        let lptpt = drawbar::lptpt(&model, record, p.slip, p.sinkage, record.vehicle.stepping_angle)
            .unwrap()
            .unwrap();
        assert!(
            (g.lptpt - lptpt.drawbar_pull).abs() < 1e-9 * lptpt.drawbar_pull,
            "{g:?}"
        );
        let stance = g.lptpt + g.sinkage + g.trench + g.load + g.overlap + g.mobilised;
        assert!(
            (stance + g.unloaded + g.swing - p.soil_thrust).abs() < 1e-9 * w,
            "{g:?} {p:?}"
        );
        assert!(g.slope == 0.0 && (g.momentum - (p.pull - p.soil_thrust)).abs() < 1e-12 * w);
        // The faces in the soil stand at least 3 mm shallower than their soles sink.
        let in_soil = p.stance_face_depth / p.face_in_soil;
        assert!(in_soil < p.stance_sinkage - 3e-3 && g.trench < 0.0, "{g:?} {p:?}");
        let at_rake = drawbar::lptpt(&model, record, p.slip, p.sinkage, p.stance_rake);
        eprintln!(
            "  stance rake {:.1} deg: LPTPT there {:?}",
            p.stance_rake.to_degrees(),
            at_rake.map(|l| l.map(|l| (l.drawbar_pull, l.leg)))
        );
        // The face a stance foot pushes with is in the soil (a rake, not NaN), within the
        // simulated face's range.
        assert!(
            (20f64.to_radians()..=160f64.to_radians()).contains(&p.stance_rake),
            "{p:?}"
        );
        let dp = lptpt.drawbar_pull;
        eprintln!(
            "  terms per stance foot {:?} against LPTPT's leg {:?}",
            p.terms, lptpt.leg
        );
        eprintln!(
            "pull/W {:.2}: v {:.2} mm/s, slip {:.3}, sinkage {:.1} mm, soil thrust {:.3} N, sideways {:.3} mm/s | LPTPT {:.2} N",
            p.fraction,
            p.speed * 1e3,
            p.slip,
            p.sinkage * 1e3,
            p.soil_thrust,
            p.sideways_speed * 1e3,
            dp
        );
        assert!((p.pull - l * w).abs() < 1e-12, "{p:?}");
        if p.speed > 0.0 && p.body_contact_steps == 0 {
            assert!((p.soil_thrust - p.pull).abs() < 0.01 * w, "{p:?}");
            assert!(p.sideways_speed.abs() < 0.05 * p.speed, "{p:?}");
        }
    }
    let last = points.last().unwrap();
    assert!(last.speed < 0.0 || last.body_contact_steps > 0, "{last:?}");
    let forward = &points[..points.len() - 1];
    assert!(forward.len() >= 2, "{points:?}");
    assert!(
        forward.iter().all(|p| p.speed > 0.0 && p.body_contact_steps == 0),
        "{points:?}"
    );
    assert!(
        points.len() < levels.len(),
        "the protocol went on after the rover went back"
    );
}

// The soil stays passive under every foot of a walking rover (wave on viking-vl1, with the
// sole's shear across travel): over the run, each foot's soil dissipates at least minus the
// explicit coupling's bound, −W − ΔE_el ≥ −Σ ε, as on the single-leg rig, and dissipates
// (measured: 0.02 to 0.05 J a foot over 4 s against bounds of 4 to 10 mJ). A check of the
// bookkeeping on a real gait; which mutations of the sideways bristle it catches has not been
// tried (the node-level proptest moves the sole in X and Y and is the sharper test). And the
// sole's shear alone on every step of every foot (`ContactForce::shear_dissipation`).
#[test]
fn the_soil_stays_passive_under_every_foot() {
    use testbed_sim::sim::soil_contact::FootId;
    let c = config(
        "safer-1",
        RoverGait::Wave,
        soil("safer-1", "viking-vl1", MARS),
        MARS,
    );
    let mut run = start("safer-1", c);
    let mut worst_shear = 0.0f64;
    for _ in 0..4000 {
        run.step();
        for f in &run.feet {
            worst_shear = worst_shear.min(f.contact.shear_dissipation + f.contact.shear_slack);
        }
    }
    // The sole's shear alone, every step of every foot: here the feet yaw and the sideways
    // bristle works, so the shear's moment about the foot base does work too.
    assert!(
        worst_shear >= -1e-12,
        "a foot's shear created {} J in a step beyond its bound",
        -worst_shear
    );
    for k in 0..run.feet.len() {
        let t = run.soil.foot(FootId(k)).totals;
        eprintln!(
            "foot {k}: work {:.3e} J, dissipation {:.3e} J, slack {:.3e} J",
            t.work, t.dissipation, t.slack
        );
        assert!(t.dissipation > 0.0, "foot {k}: {t:?}");
        assert!(t.dissipation >= -t.slack, "foot {k}: {t:?}");
    }
}

// The rover's soil reads its feet from the URDF's collisions, never the visuals (issue 26):
// every foot of each walking vehicle reads back as the database's foot and shank; a foot drawn
// larger reads as its collision; a leg whose collision differs from the others', a foot with
// no collision and a soil model for another foot are refused, naming the leg, the link or both
// geometries. Catches the soil sampling the visual, one leg's foot taken for all when they
// differ, and a contact model built for another foot than the URDF's.
#[test]
fn the_rovers_soil_reads_the_feet_from_the_urdfs_collisions() {
    use testbed_sim::sim::rover::{contact_geometry, urdf::rover_urdf};
    let db = VehicleDb::builtin();
    for id in [
        "safer-1",
        "lptpt-hexapod-20kg",
        "dfki-scorpion",
        "spacebit-asagumo",
    ] {
        let record = db.get(id).unwrap();
        let robot = urdf_rs::read_from_string(&rover_urdf(record).unwrap()).unwrap();
        let legs = record.rover.as_ref().unwrap().legs();
        assert_eq!(
            contact_geometry(id, &robot, legs).unwrap(),
            record.vehicle.leg,
            "{id}"
        );
    }
    let record = db.get("safer-1").unwrap();
    let robot = urdf_rs::read_from_string(&rover_urdf(record).unwrap()).unwrap();
    fn link<'a>(r: &'a mut urdf_rs::Robot, name: &str) -> &'a mut urdf_rs::Link {
        r.links.iter_mut().find(|l| l.name == name).unwrap()
    }
    let big = urdf_rs::Geometry::Box {
        size: urdf_rs::Vec3([0.05, 0.05, 0.003]),
    };
    let mut drawn = robot.clone();
    link(&mut drawn, "l1_foot").visual[0].geometry = big.clone();
    assert_eq!(contact_geometry("t", &drawn, 6).unwrap(), record.vehicle.leg);
    let mut odd = robot.clone();
    link(&mut odd, "r2_foot").collision[0].geometry = big;
    let err = contact_geometry("t", &odd, 6).unwrap_err().to_string();
    assert!(err.contains("leg 'r2'") && err.contains("length: 0.05"), "{err}");
    let mut bare = robot.clone();
    link(&mut bare, "l3_tibia").collision.clear();
    let err = contact_geometry("t", &bare, 6).unwrap_err().to_string();
    assert!(err.contains("link 'l3_tibia' has no <collision>"), "{err}");

    let Floor::Soil(mut model) = soil("safer-1", "viking-vl1", MARS) else {
        unreachable!()
    };
    model.leg.leg_width = 0.004;
    let c = config("safer-1", RoverGait::Wave, Floor::Soil(model), MARS);
    let err = RoverModel::new(record, c).err().expect("refused").to_string();
    assert!(
        err.contains("shank 0.004 m") && err.contains("shank 0.002 m"),
        "{err}"
    );
}
