//! Resistive force theory as a second model (`--model rft` of predict, sweep and grid): the
//! domain it refuses, the numbers it reports against the law integrated by hand, and LPTPT at
//! the same sinkage beside it.

use std::process::Output;

mod common;
use common::cli;

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn json(args: &[&str]) -> serde_json::Value {
    let o = cli(args);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_slice(&o.stdout).expect("valid JSON")
}

const POPPY: [&str; 12] = [
    "predict",
    "--vehicle",
    "safer-1",
    "--soil",
    "poppy-seeds-lp",
    "--slip",
    "0.5",
    "--gravity",
    "earth",
    "--model",
    "rft",
    "--format",
];

fn poppy(extra: &[&str]) -> serde_json::Value {
    let mut a = POPPY.to_vec();
    a.push("json");
    a.extend_from_slice(extra);
    json(&a)
}

#[test]
fn a_vertical_leg_in_poppy_seeds_is_the_law_integrated_by_hand() {
    // SAFER-1's 10 × 12.5 mm foot (along × across) at 20 mm, α = 90°: sole α(0, 0) = (0.136, 0.375), face
    // α(π/2, 0) = (0.370, 0.037) of Li et al.'s generic fit (terramechanics.md (f)), ζ = 0.254
    // N/cm³ (the loose poppy seeds' own fit). Thrust = ζ (0.136 z A + 0.370 w z²/2).
    let j = poppy(&["--sinkage-mm", "20"]);
    let (zeta, z, a, w) = (2.54e5, 0.020, 0.0125 * 0.010, 0.0125);
    let f = &j["forces_n"];
    let close = |got: &serde_json::Value, want: f64| (got.as_f64().unwrap() - want).abs() < 2e-3 * want;
    assert!(close(&f["sole_thrust"], zeta * 0.136 * z * a), "{f}");
    assert!(close(&f["face_thrust"], zeta * 0.370 * w * z * z / 2.0), "{f}");
    assert!(close(&f["sole_lift"], zeta * 0.375 * z * a), "{f}");
    assert!(close(&f["face_lift"], zeta * 0.037 * w * z * z / 2.0), "{f}");
    assert_eq!(j["sinkage_source"], "given");
    assert_eq!(j["cohesion_share"], 0.0);
    let legs = j["legs_in_stance"].as_f64().unwrap();
    let dp = j["drawbar_pull_n"].as_f64().unwrap();
    assert!((dp - legs * f["thrust_per_leg"].as_f64().unwrap()).abs() < 1e-12);
}

#[test]
fn the_3d_leg_in_poppy_seeds_is_its_elements_integrated_by_hand() {
    // 3-D RFT (rft3d.rs): ξ_n = ρ g (894 μ³ − 386 μ² + 89 μ) from the record's 638 kg/m³ and
    // φ = 30° (μ = tan φ); the leg's surface friction tan δ, δ = 2φ/3 (the record's default).
    // The element values (hand-computed from the coefficient table): a vertical plate dragged
    // 0.22945 along its normal, a sole dragged edgewise 0.11029 up with at most μ_s of it as
    // drag (0.04193 uncapped), the flanks' normal 0.00212.
    let j = poppy(&["--sinkage-mm", "20"]);
    let r = &j["rft_3d"];
    let mu = 30f64.to_radians().tan();
    let xi = 638.0 * 9.81 * (894.0 * mu.powi(3) - 386.0 * mu * mu + 89.0 * mu);
    let get = |k: &str| r[k].as_f64().unwrap();
    assert!((get("xi_n_n_m3") / xi - 1.0).abs() < 1e-12, "{r}");
    assert!(
        (get("pressed_plate_over_zeta") - 0.87574 * xi / 2.54e5).abs() < 1e-9,
        "{r}"
    );
    let (z, l, w, mu_s) = (0.020, 0.010, 0.0125, 20f64.to_radians().tan());
    let face = 0.22945 * xi * (z / 2.0) * w * z;
    let sole = (mu_s * 0.11029f64).min(0.04193) * xi * z * l * w;
    let k = (mu_s * 0.00212 / f64::hypot(0.06796, 0.02634)).min(1.0);
    let flanks = k * 0.06796 * xi * (z / 2.0) * 2.0 * l * z;
    for (key, want) in [
        ("face_thrust", face),
        ("sole_thrust", sole),
        ("flank_thrust", flanks),
    ] {
        assert!((get(key) / want - 1.0).abs() < 1e-9, "{key}: {r}");
    }
    assert!(
        (get("thrust_per_leg") / (face + sole + flanks) - 1.0).abs() < 1e-9,
        "{r}"
    );
    let legs = j["legs_in_stance"].as_f64().unwrap();
    assert!((get("drawbar_pull_n") - legs * get("thrust_per_leg")).abs() < 1e-12);
}

#[test]
fn lptpt_beside_rft_is_lptpt_at_the_same_sinkage() {
    // Consistency: the LPTPT column is `predict` (LPTPT) at RFT's sinkage, field for field.
    let j = poppy(&[]);
    let z_mm = j["sinkage_m"].as_f64().unwrap() * 1e3;
    assert_eq!(j["sinkage_source"], "RFT static sinkage");
    let l = json(&[
        "predict",
        "--vehicle",
        "safer-1",
        "--soil",
        "poppy-seeds-lp",
        "--slip",
        "0.5",
        "--gravity",
        "earth",
        "--sinkage-mm",
        &format!("{z_mm:?}"),
        "--format",
        "json",
    ]);
    let beside = &j["lptpt_at_same_sinkage_n"];
    for (k, p) in [
        ("shear_ho", "shear_ho"),
        ("draught_fd", "draught_fd"),
        ("soil_force_per_leg", "soil_force_per_leg"),
    ] {
        let (a, b) = (beside[k].as_f64().unwrap(), l["forces_n"][p].as_f64().unwrap());
        assert!((a - b).abs() <= 1e-12 * b.abs(), "{k}: {a} vs {b}");
    }
    // RFT's static sinkage carries the load on the sole pressed down: W = ζ z A.
    let w = j["leg_load_n"].as_f64().unwrap();
    assert!((2.54e5 * z_mm * 1e-3 * 0.0125 * 0.010 - w).abs() < 1e-9 * w);
}

#[test]
fn rft_does_not_depend_on_slip_and_scales_zeta_with_gravity() {
    let a = poppy(&["--sinkage-mm", "10"]);
    let mut args = POPPY.to_vec();
    args[6] = "0.05";
    args.extend(["json", "--sinkage-mm", "10"]);
    let b = json(&args);
    assert_eq!(a["forces_n"], b["forces_n"], "fully yielded: no slip in RFT");
    let mut moon = POPPY.to_vec();
    moon[8] = "moon";
    moon.extend(["json", "--sinkage-mm", "10"]);
    let m = json(&moon);
    let ratio =
        m["forces_n"]["thrust_per_leg"].as_f64().unwrap() / a["forces_n"]["thrust_per_leg"].as_f64().unwrap();
    assert!((ratio - 1.62 / 9.81).abs() < 1e-12, "{ratio}");
    assert!(m["notes"].to_string().contains("assumption"), "{}", m["notes"]);
}

#[test]
fn a_cohesive_soil_is_refused_with_its_share() {
    for soil in ["viking-vl1", "lunar-lrv-soil", "wong-dry-sand-lll"] {
        let o = cli(&[
            "predict",
            "--vehicle",
            "safer-1",
            "--soil",
            soil,
            "--slip",
            "0.5",
            "--model",
            "rft",
        ]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(
            err.contains("cohesion_share") && err.contains("% of Reece's passive force"),
            "{err}"
        );
        assert!(err.contains(soil) && !err.contains("panicked"), "{err}");
    }
    let o = cli(&[
        "sweep",
        "--vehicle",
        "safer-1",
        "--soil",
        "viking-vl1",
        "--axis",
        "slip",
        "--steps",
        "3",
        "--model",
        "rft",
        "--out",
        "/nonexistent/x",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("cohesion_share"), "{}", stderr(&o));
}

#[test]
fn a_cohesionless_soil_without_zeta_is_refused_naming_the_field() {
    let tmp = common::temp_dir();
    let path = tmp.path().join("soils.toml");
    let text = "[[soil]]\nid = \"dry\"\nname = \"Dry\"\nbody = \"earth\"\nkind = \"terrestrial\"\nclass = \"dry-sand\"\n\
                confidence = \"assumption\"\nsource = \"test\"\ncohesion_pa = 0.0\nfriction_angle_deg = 30.0\n\
                bulk_density_kg_m3 = 1600.0\nkc = 0.0\nkphi = 1e6\nn = 1.0\nshear_modulus_k_m = 0.01\n\
                k_ref_plate_area_m2 = 0.01\n";
    std::fs::write(&path, text).unwrap();
    let p = path.to_str().unwrap();
    let o = cli(&[
        "predict",
        "--vehicle",
        "safer-1",
        "--soil",
        "dry",
        "--slip",
        "0.5",
        "--model",
        "rft",
        "--soils",
        p,
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("rft_zeta_n_m3") && stderr(&o).contains("'dry'"),
        "{}",
        stderr(&o)
    );
    std::fs::write(&path, format!("{text}rft_zeta_n_m3 = -3.0\n")).unwrap();
    let o = cli(&[
        "predict",
        "--vehicle",
        "safer-1",
        "--soil",
        "dry",
        "--slip",
        "0.5",
        "--model",
        "rft",
        "--soils",
        p,
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("rft_zeta_n_m3 = -3"), "{}", stderr(&o));
    std::fs::write(&path, format!("{text}rft_zeta_n_m3 = 3e5\n")).unwrap();
    let o = cli(&[
        "predict",
        "--vehicle",
        "safer-1",
        "--soil",
        "dry",
        "--slip",
        "0.5",
        "--model",
        "rft",
        "--soils",
        p,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn an_rft_sweep_and_grid_carry_rft_beside_lptpt_and_lptpts_own_are_unchanged() {
    let tmp = common::temp_dir();
    let dir = tmp.path().to_str().unwrap();
    let base = [
        "sweep",
        "--vehicle",
        "safer-1",
        "--soil",
        "poppy-seeds-cp",
        "--axis",
        "sinkage",
        "--from",
        "0",
        "--to",
        "30",
        "--steps",
        "4",
        "--slip",
        "0.5",
        "--gravity",
        "earth",
        "--gait",
        "wave",
        "--out",
        dir,
        "--no-plot",
    ];
    let mut rft = base.to_vec();
    rft.extend(["--model", "rft", "--name", "r"]);
    let o = cli(&rft);
    assert!(o.status.success(), "{}", stderr(&o));
    let mut lptpt = base.to_vec();
    lptpt.extend(["--name", "l"]);
    assert!(cli(&lptpt).status.success());
    let r = std::fs::read_to_string(tmp.path().join("r.csv")).unwrap();
    let l = std::fs::read_to_string(tmp.path().join("l.csv")).unwrap();
    assert!(r.lines().next().unwrap().contains("rft_drawbar_pull_n"));
    assert!(!l.contains("rft_"), "an LPTPT sweep's columns are as they were");
    // At the same sinkage LPTPT's columns of the two sweeps agree (the sweep's axis fixes it).
    let col = |csv: &str, name: &str| -> Vec<String> {
        let head: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
        let k = head.iter().position(|h| *h == name).unwrap();
        csv.lines()
            .skip(1)
            .map(|line| line.split(',').nth(k).unwrap().to_string())
            .collect()
    };
    assert_eq!(col(&r, "drawbar_pull_n"), col(&l, "drawbar_pull_n"));
    // The grid at the sweep's sinkages equals the sweep's RFT drawbar pull.
    let g = tmp.path().join("g.csv");
    let o = cli(&[
        "grid",
        "--soil",
        "poppy-seeds-cp",
        "--vehicle",
        "safer-1",
        "--gravity",
        "earth",
        "--slip-steps",
        "2",
        "--sinkage-max-mm",
        "30",
        "--sinkage-steps",
        "4",
        "--model",
        "rft",
        "--out",
        g.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let grid = std::fs::read_to_string(&g).unwrap();
    let dp = col(&grid, "drawbar_pull_n");
    let sweep_dp = col(&r, "rft_drawbar_pull_n");
    for (k, s) in sweep_dp.iter().enumerate() {
        let (a, b): (f64, f64) = (dp[k].parse().unwrap(), s.parse().unwrap());
        assert!((a - b).abs() <= 1e-12 * b.abs().max(1e-12), "{a} {b}");
    }
}

// The simulated face on RFT's element law (`[soil] face_law = "rft"`,
// simulator/src/sim/soil_contact/rft_face.rs).
mod simulated_face {
    use std::f64::consts::FRAC_PI_2;
    use testbed_sim::data::{SoilDb, VehicleDb};
    use testbed_sim::sim::math::DVec3;
    use testbed_sim::sim::soil_contact::{FaceLaw, FaceLaws, HeightField, SolePose};
    use testbed_sim::terramech::{LegGeometry, Soil, gravity};

    fn level(leg: &LegGeometry, depth: f64) -> SolePose {
        SolePose {
            base: DVec3::new(0.0123, -0.0041, -depth),
            slope: [0.0, 0.0],
            half_length: 0.5 * leg.foot.length(),
        }
    }

    fn poppy() -> (Soil, f64) {
        let r = SoilDb::builtin().get("poppy-seeds-lp").unwrap().clone();
        (r.soil, r.rft_zeta.unwrap())
    }

    // Consistency check (the same law integrated over the same geometry, not a validation):
    // on a flat surface under a level sole the strips are `model/`'s analytic RFT face, at
    // α = 90° and 60°, box and disc feet, moving level, sinking and rising as they push, and
    // the flanks carry nothing.
    #[test]
    fn on_a_flat_surface_the_rft_face_is_the_analytic_rft_face() {
        let (s, zeta_e) = poppy();
        let box_leg = VehicleDb::builtin().get("safer-1").unwrap().vehicle.leg;
        let disc = LegGeometry {
            foot: testbed_sim::terramech::FootShape::Circle { radius: 0.02 },
            ..box_leg
        };
        let g = gravity::EARTH;
        let zeta = testbed_sim::terramech::rft_leg::zeta_at(zeta_e, g);
        for l in [box_leg, disc] {
            let laws = FaceLaws::new(&s, &l, g)
                .unwrap()
                .with_law(FaceLaw::rft_or_wedge(Some(zeta_e), g));
            // The face moving level, sinking 15° as it pushes, rising 8°.
            for ((deg, z), rise) in [(90.0f64, 0.01), (60.0, 0.004), (75.0, 0.03)]
                .into_iter()
                .flat_map(|c| [0.0, -0.268, 0.141].map(|r| (c, r)))
            {
                let want = testbed_sim::terramech::rft_leg::leg_forces_moving(
                    &testbed_sim::terramech::rft::GENERIC,
                    zeta,
                    &l,
                    z,
                    deg.to_radians(),
                    rise,
                );
                let got = laws.passive(
                    &HeightField::new(1e-3),
                    &level(&l, z),
                    1.0,
                    deg.to_radians(),
                    rise,
                );
                let tag = format!("{}, {deg}°, z {z}, rise {rise}", l.foot.name());
                assert!(
                    (got.fd / want.face_thrust - 1.0).abs() < 1e-9,
                    "{tag}: {} vs {}",
                    got.fd,
                    want.face_thrust
                );
                assert!(
                    (got.vertical / want.face_lift - 1.0).abs() < 1e-9,
                    "{tag}: vertical"
                );
                assert_eq!(got.ff, 0.0, "{tag}: no flank term");
                assert!((got.depth - z).abs() < 1e-12, "{tag}: depth {}", got.depth);
            }
        }
        // ζ is Earth's, scaled to the run's gravity: on Mars the face carries 3.71 / 9.81 of it.
        let l = box_leg;
        let face_at = |g: f64| {
            let laws = FaceLaws::new(&s, &l, g)
                .unwrap()
                .with_law(FaceLaw::rft_or_wedge(Some(zeta_e), g));
            laws.passive(&HeightField::new(1e-3), &level(&l, 0.01), 1.0, FRAC_PI_2, 0.0)
                .fd
        };
        let ratio = face_at(gravity::MARS) / face_at(gravity::EARTH);
        assert!((ratio - gravity::MARS / gravity::EARTH).abs() < 1e-12, "{ratio}");
    }

    // Consistency check, 3-D: on a flat surface under a level sole the face's strips and the
    // flanks' rows are `model/`'s analytic 3-D leg's face and flanks (face_law = "rft3d"),
    // moving level, sinking and rising as they push.
    #[test]
    fn on_a_flat_surface_the_rft3d_face_and_flanks_are_the_analytic_3d_leg() {
        let (s, _) = poppy();
        let box_leg = VehicleDb::builtin().get("safer-1").unwrap().vehicle.leg;
        let g = gravity::EARTH;
        let xi = testbed_sim::terramech::rft3d::xi_n(s.bulk_density, s.friction_angle.tan(), g);
        let mu_s = s.soil_tool_friction.tan();
        let law = FaceLaw::rft3d(&s, g);
        assert_eq!(law, FaceLaw::Rft3d { xi, mu_s });
        let laws = FaceLaws::new(&s, &box_leg, g).unwrap().with_law(law);
        for ((deg, z), rise) in [(90.0f64, 0.01), (60.0, 0.004), (75.0, 0.03)]
            .into_iter()
            .flat_map(|c| [0.0, -0.268, 0.141].map(|r| (c, r)))
        {
            let want = testbed_sim::terramech::rft_leg::leg_forces_3d_moving(
                xi,
                mu_s,
                &box_leg,
                z,
                deg.to_radians(),
                rise,
            );
            for side in [1.0, -1.0] {
                let got = laws.passive(
                    &HeightField::new(1e-3),
                    &level(&box_leg, z),
                    side,
                    deg.to_radians(),
                    rise,
                );
                let tag = format!("{deg}°, z {z}, side {side}, rise {rise}");
                assert!(
                    (got.fd / want.face_thrust - 1.0).abs() < 1e-9,
                    "{tag}: {} vs {}",
                    got.fd,
                    want.face_thrust
                );
                assert!(
                    (got.ff / want.flank_thrust - 1.0).abs() < 1e-9,
                    "{tag}: {} vs {}",
                    got.ff,
                    want.flank_thrust
                );
                let lift = want.face_lift + want.flank_lift;
                assert!(
                    (got.vertical / lift - 1.0).abs() < 1e-9,
                    "{tag}: {} vs {lift}",
                    got.vertical
                );
            }
        }
    }

    // The face takes the direction it moves in through the soil, at the contact itself: a
    // level SAFER-1 sole pressed 10 mm into the poppy seeds and pushed back 6 mm (twelve
    // mobilisation lengths) at 10 mm/s while sinking at 2 mm/s carries, at the end, the 3-D
    // face's capacity (face + flanks) at the rise −0.2 over the field as it stands, the element
    // fully mobilised: not the level motion's (8.6 % less), nor the rise's of the other sign
    // (11 % less).
    // Catches the rise's sign turned where the soil takes it from the foot's displacement
    // (the planar plate at 90° is even in it to first order: its suite's gate cannot).
    #[test]
    fn a_face_sinking_as_it_pushes_takes_its_motion() {
        use testbed_sim::sim::math::DQuat;
        use testbed_sim::sim::soil_contact::{self, ContactInput, ContactModel, FootId, SoilState};
        let (s, _) = poppy();
        let leg = VehicleDb::builtin().get("safer-1").unwrap().vehicle.leg;
        let g = gravity::EARTH;
        let mut model = ContactModel::with_defaults(s.clone(), leg, g, FRAC_PI_2);
        model.face_law = FaceLaw::rft3d(&s, g);
        model.bulldozing_flow = 0.0;
        let laws = model.laws().unwrap();
        let mut soil = SoilState::new(model.node_spacing, 1);
        let dt = 1e-3;
        let pose = |x: f64, z: f64| ContactInput {
            base: DVec3::new(x, 0.0, z),
            rotation: DQuat::IDENTITY,
            leg_axis: DVec3::Z,
            dt,
        };
        // Pressed at 10 mm/s from 2 mm above the surface, held, then pushed back and down.
        let mut poses: Vec<ContactInput> = (0..=1200)
            .map(|k| pose(0.0, 2e-3 - (k.min(1200) as f64) * 1e-5))
            .collect();
        poses.extend((0..200).map(|_| pose(0.0, -0.010)));
        poses.extend((1..=600).map(|k| pose(-1e-5 * k as f64, -0.010 - 2e-6 * k as f64)));
        let mut last = None;
        for p in &poses {
            soil.tick();
            last = Some(soil_contact::step(&laws, &mut soil, FootId(0), p));
        }
        let c = last.unwrap();
        let got = c.draught_fd + c.friction_ff;
        let end = poses.last().unwrap().base;
        let sole = SolePose {
            base: end,
            slope: [0.0, 0.0],
            half_length: 0.5 * leg.foot.length(),
        };
        let at = |rise: f64| {
            let p = laws.faces.passive(&soil.field, &sole, 1.0, FRAC_PI_2, rise);
            p.fd + p.ff
        };
        let (sinking, level, rising) = (at(-0.2), at(0.0), at(0.2));
        eprintln!(
            "face + flanks {got:.5} N: the law sinking {sinking:.5}, level {level:.5}, rising {rising:.5}"
        );
        assert!((got / sinking - 1.0).abs() < 2e-3, "{got} against {sinking}");
        assert!((sinking / level - 1.0).abs() > 0.05, "{sinking} against {level}");
        assert!(
            (sinking / rising - 1.0).abs() > 0.05,
            "{sinking} against {rising}"
        );
    }

    // The face feels the surface beside it: a 4 mm trench under half the width takes the
    // square of the depth lost from that half; a pile beyond the first node changes nothing
    // (RFT is local, where the wedge reaches ahead).
    #[test]
    fn a_trench_beside_half_the_face_takes_its_share_away() {
        let (s, zeta_e) = poppy();
        let l = VehicleDb::builtin().get("safer-1").unwrap().vehicle.leg;
        let g = gravity::EARTH;
        let laws = FaceLaws::new(&s, &l, g)
            .unwrap()
            .with_law(FaceLaw::rft_or_wedge(Some(zeta_e), g));
        let (z, h) = (0.01, 0.5e-3);
        let sole = level(&l, z);
        let x_edge = sole.base.x - sole.half_length;
        let flat = laws.passive(&HeightField::new(h), &sole, 1.0, FRAC_PI_2, 0.0).fd;
        let mut trench = HeightField::new(h);
        let i = |x: f64| (x / h).round() as i64;
        trench.for_each_mut(i(-0.2)..=i(x_edge), i(-0.1)..=i(0.1), |nx, ny, n| {
            if nx < x_edge && ny > sole.base.y {
                n.plastic = 0.004;
            }
        });
        let got = laws.passive(&trench, &sole, 1.0, FRAC_PI_2, 0.0).fd;
        let want = flat * 0.5 * (1.0 + (0.006f64 / z).powi(2));
        assert!((got / want - 1.0).abs() < 0.05, "{got} vs {want} (flat {flat})");
        let mut far = HeightField::new(h);
        far.for_each_mut(i(-0.2)..=i(x_edge - 0.01), i(-0.1)..=i(0.1), |nx, _, n| {
            if nx < x_edge - 0.005 {
                n.plastic = -0.003;
            }
        });
        assert_eq!(laws.passive(&far, &sole, 1.0, FRAC_PI_2, 0.0).fd, flat);
    }
}
