//! Closed-form identities and computed check values of the analytic model.
//!
//! References: McKyes 1985 (N-factors), Rankine/Terzaghi (active pressure), Bekker 1969 and
//! Wong, *Theory of Ground Vehicles* (sinkage, shear), the LPTPT paper (eqs. 7–10). The
//! section letters below are those of the project's terramechanics notes: (a) draught, (b)
//! active force, (c) side friction, (d) sinkage and shear, (e) numerical checks.
//! Tolerances are absolute unless named `REL`; those from printed tables are half a unit in
//! the last printed digit plus rounding.

use std::f64::consts::FRAC_PI_2;

use testbed_sim::terramech::reece::{DraughtInput, DraughtModel, draught, optimal_failure_angle};
use testbed_sim::terramech::{
    FootShape, bekker, godbole_alcock, janosi_hanamoto, lyasko, mckyes, mohr_coulomb, rankine, side_friction,
};

fn deg(x: f64) -> f64 {
    x.to_radians()
}

/// A draught input that weights only N_γ (McKyes' rule: β* minimises N_γ).
fn gamma_only(rake_deg: f64, phi_deg: f64, delta_deg: f64) -> DraughtInput {
    DraughtInput {
        rake: deg(rake_deg),
        phi: deg(phi_deg),
        delta: deg(delta_deg),
        unit_weight: 1.0,
        cohesion: 0.0,
        adhesion: 0.0,
        surcharge: 0.0,
        depth: 1.0,
        width: 1.0,
    }
}

// Rankine passive wedge as the α = 90°, δ = 0 case of McKyes' factors (terramechanics.md (a),
// "exact identity"): β* = 45° − φ/2, N_γ = N_φ/2, N_c = 2√N_φ, N_q = N_φ, N_φ = tan²(45° + φ/2).
#[test]
fn mckyes_reduces_to_rankine_for_a_smooth_vertical_wall() {
    const TOL: f64 = 1e-9;
    for phi_deg in [5.0, 18.0, 25.0, 30.0, 34.5, 40.0, 50.0] {
        let phi = deg(phi_deg);
        let n_phi = (FRAC_PI_2 / 2.0 + phi / 2.0).tan().powi(2);
        // With cohesion, weight and surcharge all weighted the optimum is still 45° − φ/2
        // (each factor is minimised there when α = 90°, δ = 0); adhesion would move it.
        let input = DraughtInput {
            cohesion: 1500.0,
            surcharge: 200.0,
            unit_weight: 4000.0,
            depth: 0.01,
            ..gamma_only(90.0, phi_deg, 0.0)
        };
        let beta = optimal_failure_angle(DraughtModel::Planar2d, &input);
        assert!(
            (beta - (FRAC_PI_2 / 2.0 - phi / 2.0)).abs() < TOL,
            "φ = {phi_deg}: β* = {}°",
            beta.to_degrees()
        );
        let f = mckyes::planar_factors(FRAC_PI_2, beta, phi, 0.0).unwrap();
        assert!((f.n_gamma - n_phi / 2.0).abs() < TOL, "N_γ at φ = {phi_deg}");
        assert!((f.n_c - 2.0 * n_phi.sqrt()).abs() < TOL, "N_c at φ = {phi_deg}");
        assert!((f.n_q - n_phi).abs() < TOL, "N_q at φ = {phi_deg}");
        // And the Rankine passive force per unit width: ½γz²N_φ + 2cz√N_φ + qzN_φ.
        let d = draught(DraughtModel::Planar2d, &input).unwrap();
        let rankine = 0.5 * 4000.0 * 1e-4 * n_phi + 2.0 * 1500.0 * 0.01 * n_phi.sqrt() + 200.0 * 0.01 * n_phi;
        assert!(
            (d.resultant - rankine).abs() < 1e-12 * rankine.max(1.0),
            "Rankine passive force at φ = {phi_deg}"
        );
        assert!(
            (d.horizontal - d.resultant).abs() < 1e-12,
            "α + δ = 90°: the resultant is horizontal"
        );
    }
}

// The computed N-factor table of terramechanics.md (a) (β* minimises N_γ; 0.01° grid).
#[test]
fn mckyes_factor_table_of_the_reference_notes() {
    // (α, φ, δ, β*, Nγ, Nc, Nq, Nca)
    let table = [
        (90.0, 18.0, 0.0, 36.00, 0.947, 2.753, 1.894, 1.376),
        (90.0, 18.0, 9.0, 28.25, 1.179, 3.525, 2.359, 1.267),
        (90.0, 18.0, 12.0, 26.23, 1.273, 3.871, 2.547, 1.255),
        (90.0, 30.0, 0.0, 30.00, 1.500, 3.464, 3.000, 1.732),
        (90.0, 30.0, 15.0, 20.65, 2.488, 5.956, 4.977, 1.876),
        (90.0, 30.0, 20.0, 18.11, 3.053, 7.473, 6.105, 1.997),
        (90.0, 34.5, 0.0, 27.75, 1.806, 3.801, 3.613, 1.901),
        (90.0, 34.5, 17.25, 17.73, 3.527, 7.720, 7.053, 2.255),
        (90.0, 34.5, 23.0, 14.94, 4.719, 10.595, 9.437, 2.518),
        (90.0, 35.0, 17.5, 17.41, 3.678, 7.970, 7.357, 2.307),
        (60.0, 30.0, 15.0, 32.52, 1.409, 2.385, 2.819, 0.919),
        (45.0, 30.0, 15.0, 37.23, 1.341, 1.798, 2.682, 0.672),
        (45.0, 35.0, 17.5, 34.40, 1.547, 1.948, 3.094, 0.785),
    ];
    // β* printed on a 0.01° grid; factors to 3 decimals, evaluated at the grid β (second-order
    // sensitive at the optimum, so the exact optimum agrees to well under a digit).
    const BETA_TOL_DEG: f64 = 0.006;
    const N_TOL: f64 = 0.0015;
    for (a, phi, delta, beta_ref, ng, nc, nq, nca) in table {
        let beta = optimal_failure_angle(DraughtModel::Planar2d, &gamma_only(a, phi, delta));
        assert!(
            (beta.to_degrees() - beta_ref).abs() < BETA_TOL_DEG,
            "β* for α={a} φ={phi} δ={delta}: {}",
            beta.to_degrees()
        );
        let f = mckyes::planar_factors(deg(a), beta, deg(phi), deg(delta)).unwrap();
        for (name, got, want) in [
            ("Nγ", f.n_gamma, ng),
            ("Nc", f.n_c, nc),
            ("Nq", f.n_q, nq),
            ("Nca", f.n_ca, nca),
        ] {
            assert!(
                (got - want).abs() < N_TOL,
                "{name} for α={a} φ={phi} δ={delta}: {got} vs {want}"
            );
        }
    }
}

// β* from the analytic-derivative bisection agrees with a fine grid (0.001°) for weighted
// objectives, including adhesion, which moves the optimum away from the Rankine angle.
#[test]
fn failure_angle_agrees_with_a_fine_grid_search() {
    for (rake, phi, delta, c, ca, gz) in [
        (90.0, 18.0, 0.0, 1600.0, 1600.0, 42.7),
        (90.0, 34.5, 17.25, 1100.0, 550.0, 51.9),
        (60.0, 30.0, 20.0, 0.0, 0.0, 150.0),
        (45.0, 40.0, 10.0, 500.0, 100.0, 10.0),
    ] {
        let input = DraughtInput {
            cohesion: c,
            adhesion: ca,
            unit_weight: gz / 0.01,
            depth: 0.01,
            ..gamma_only(rake, phi, delta)
        };
        let beta = optimal_failure_angle(DraughtModel::Planar2d, &input);
        let objective = |b: f64| {
            mckyes::planar_factors(input.rake, b, input.phi, input.delta)
                .map(|f| gz * f.n_gamma + c * f.n_c + ca * f.n_ca)
                .unwrap_or(f64::INFINITY)
        };
        let (mut best_b, mut best_v) = (0.0, f64::INFINITY);
        for k in 1..90_000 {
            let b = deg(k as f64 * 0.001);
            let v = objective(b);
            if v < best_v {
                (best_b, best_v) = (b, v);
            }
        }
        assert!(
            (beta - best_b).abs() < deg(0.0015),
            "β* {} vs grid {}",
            beta.to_degrees(),
            best_b.to_degrees()
        );
        assert!(
            objective(beta) <= best_v * (1.0 + 1e-12),
            "the solved β* is at least as good as the grid's"
        );
    }
}

// The 3-D factors reduce to the 2-D ones for a very wide tool (w ≫ z): the crescent terms vanish.
#[test]
fn side_crescent_factors_tend_to_planar_for_wide_tools() {
    let (a, b, phi, d) = (deg(90.0), deg(30.0), deg(30.0), deg(10.0));
    let flat = mckyes::planar_factors(a, b, phi, d).unwrap();
    let wide = mckyes::side_crescent_factors(a, b, phi, d, 0.01, 1e12).unwrap();
    for (x, y) in [
        (flat.n_gamma, wide.n_gamma),
        (flat.n_c, wide.n_c),
        (flat.n_q, wide.n_q),
        (flat.n_ca, wide.n_ca),
    ] {
        assert!((x - y).abs() < 1e-9 * x.abs().max(1.0));
    }
    let narrow = mckyes::side_crescent_factors(a, b, phi, d, 0.01, 0.01).unwrap();
    assert!(
        narrow.n_c > flat.n_c && narrow.n_gamma > flat.n_gamma,
        "narrow tools resist more"
    );
}

// Eq. 7's limits (terramechanics.md (d)): the bracket → x/2 as x → 0 and → 1 as x → ∞,
// with the printed bracket values for il/K = 0.1 … 10.
#[test]
fn janosi_hanamoto_bracket_limits_and_values() {
    use janosi_hanamoto::mobilised_fraction as f;
    for x in [1e-12, 1e-9, 1e-6, 1e-5] {
        assert!(
            (f(x) / (x / 2.0) - 1.0).abs() < 1e-5 * (1.0 + x * 1e5),
            "linear limit at x = {x}"
        );
    }
    assert!((f(1e-9) / 5e-10 - 1.0).abs() < 1e-9, "linear limit to 1e-9");
    // The series and the closed form agree where they meet.
    let (below, above) = (f(1e-4 * (1.0 - 1e-12)), f(1e-4));
    assert!((below - above).abs() < 1e-15);
    assert!((f(1e9) - 1.0).abs() < 1e-8, "saturated limit");
    assert_eq!(f(0.0), 0.0, "no slip, no thrust");
    for (x, want) in [
        (0.1, 0.0484),
        (0.5, 0.2131),
        (1.0, 0.3679),
        (2.0, 0.5677),
        (5.0, 0.8013),
        (10.0, 0.9000),
    ] {
        assert!((f(x) - want).abs() < 6e-5, "bracket({x}) = {}", f(x));
    }
}

// Check case 1 of terramechanics.md (e): 20 kg hexapod on the Moon, tripod, 5 cm square foot,
// LRV soil, K = 0.018 m used unscaled.
#[test]
fn reference_check_case_lunar_hexapod() {
    let (w, a, b): (f64, f64, f64) = (20.0 * 1.62 / 3.0, 0.05 * 0.05, 0.05);
    assert!((w - 10.80).abs() < 0.005);
    assert!((w / a - 4320.0).abs() < 0.5);
    let z0 = bekker::static_sinkage(w, a, b, 1400.0, 8.2e5, 1.0);
    assert!((z0 * 1e3 - 5.094).abs() < 5e-4, "z0 = {} mm", z0 * 1e3);
    for (i, want_mm) in [(0.1, 5.899), (0.2, 6.792), (0.5, 10.189)] {
        let z = lyasko::slip_sinkage(z0, i);
        assert!(
            (z * 1e3 - want_mm).abs() < 6e-4,
            "slip sinkage at i = {i}: {} mm",
            z * 1e3
        );
    }
    let foot = FootShape::Rectangle {
        length: 0.05,
        width: 0.05,
    };
    let max = mohr_coulomb::max_thrust(a, 170.0, w, deg(35.0));
    assert!((max - 7.987).abs() < 6e-4);
    for (i, want) in [
        (0.05, 0.530),
        (0.1, 1.013),
        (0.2, 1.859),
        (0.5, 3.670),
        (1.0, 5.291),
    ] {
        let h = janosi_hanamoto::foot_thrust(&foot, 170.0, deg(35.0), w, i, 0.018);
        assert!((h - want).abs() < 6e-4, "H at i = {i}: {h}");
    }
    // Godbole–Alcock: 0.018 m on a 0.1 m square plate → 0.009 m for this 5 cm foot (notes (d)).
    assert!((godbole_alcock::scaled_shear_modulus(0.018, 0.01, a) - 0.009).abs() < 1e-15);
}

// Check case 2 of terramechanics.md (e): Earth, LLL dry sand, 50 N on a 0.1 m square plate.
#[test]
fn reference_check_case_dry_sand_plate() {
    let z0 = bekker::static_sinkage(50.0, 0.01, 0.1, 990.0, 1_528_430.0, 1.1);
    assert!((z0 * 1e3 - 5.472).abs() < 5e-4, "z0 = {} mm", z0 * 1e3);
    // Round trip: the pressure at z0 is the applied pressure.
    assert!((bekker::pressure(990.0, 1_528_430.0, 1.1, 0.1, z0) - 5000.0).abs() < 1e-9);
}

// Lyasko factor values of terramechanics.md (d), and its end points 1 and 4.
#[test]
fn lyasko_factor_values() {
    for (i, want) in [
        (0.0, 1.0),
        (0.1, 1.158),
        (0.2, 1.333),
        (0.3, 1.529),
        (0.5, 2.000),
        (0.8, 3.000),
        (0.9, 3.455),
        (1.0, 4.0),
    ] {
        assert!((lyasko::slip_sinkage_factor(i) - want).abs() < 6e-4, "K_ss({i})");
    }
}

// Rankine active coefficients and the Fa check of terramechanics.md (b).
#[test]
fn rankine_active_values() {
    for (phi, ka) in [(18.0, 0.528), (30.0, 1.0 / 3.0), (34.5, 0.277), (35.0, 0.271)] {
        assert!(
            (rankine::active_coefficient(deg(phi)) - ka).abs() < 6e-4,
            "K_a({phi})"
        );
    }
    // K_a = tan²(45° − φ/2) exactly.
    let phi = deg(27.0);
    assert!((rankine::active_coefficient(phi) - (FRAC_PI_2 / 2.0 - phi / 2.0).tan().powi(2)).abs() < 1e-15);
    // c = 1.6 kPa, φ = 18°, ρ = 1150 on Mars, H = 10 mm, w = 11.7 mm → P_a ≈ −0.27 N (tension allowed).
    let gamma = 1150.0 * 3.71;
    let a = rankine::active_force(gamma, 1600.0, deg(18.0), 0.0, 0.01, 0.0117, true);
    assert!((a.force + 0.27).abs() < 0.005, "P_a = {}", a.force);
    // Without tension: the crack is ≈ 1 m deep (γ = 4.3 kN/m³), so nothing acts at 10 mm.
    let nt = rankine::active_force(4300.0, 1600.0, deg(18.0), 0.0, 0.01, 0.0117, false);
    assert_eq!(nt.force, 0.0);
    let crack = 2.0 * 1600.0 / (4300.0 * rankine::active_coefficient(deg(18.0)).sqrt());
    assert!((crack - 1.02).abs() < 0.01, "tension crack depth {crack} m");
    // Below the crack the no-tension force is ½γK_a(H − z_c)².
    let deep = rankine::active_force(4300.0, 1600.0, deg(18.0), 0.0, 2.0, 1.0, false);
    let ka = rankine::active_coefficient(deg(18.0));
    assert!((deep.force - 0.5 * 4300.0 * ka * (2.0 - crack).powi(2)).abs() < 1e-9 * deep.force);
    // Cohesionless: both forms agree and equal ½γH²K_a w.
    let t = rankine::active_force(4300.0, 0.0, deg(30.0), 0.0, 0.1, 0.5, true);
    let n = rankine::active_force(4300.0, 0.0, deg(30.0), 0.0, 0.1, 0.5, false);
    assert!((t.force - n.force).abs() < 1e-12 && (t.force - 0.5 * 4300.0 * 0.01 / 3.0 * 0.5).abs() < 1e-9);
}

// Side friction: the adhesion term alone when δ = 0 (2 l z c_a), and Jáky's K₀.
#[test]
fn side_friction_closed_forms() {
    let f = side_friction::side_friction(1600.0, 0.0, deg(18.0), 4266.5, 0.0, 0.01, 0.01);
    assert!((f.force - 2.0 * 0.01 * 0.01 * 1600.0).abs() < 1e-15);
    assert!((f.k0 - (1.0 - deg(18.0).sin())).abs() < 1e-15);
    let g = side_friction::side_friction(0.0, deg(20.0), deg(30.0), 15000.0, 0.0, 0.1, 0.2);
    assert!((g.force - 2.0 * 0.2 * 0.5 * 20f64.to_radians().tan() * 0.5 * 15000.0 * 0.01).abs() < 1e-12);
}

// The Gauss–Legendre rule integrates polynomials up to degree 2N − 1 exactly.
#[test]
fn gauss_legendre_rule_is_exact_for_polynomials() {
    let rule = janosi_hanamoto::gauss_legendre();
    let n = janosi_hanamoto::DISC_QUADRATURE_POINTS;
    for k in 0..(2 * n) {
        let got: f64 = rule.iter().map(|&(x, w)| w * x.powi(k as i32)).sum();
        let want = if k % 2 == 1 { 0.0 } else { 2.0 / (k as f64 + 1.0) };
        assert!((got - want).abs() < 1e-13, "∫x^{k} = {got} vs {want}");
    }
}

// Disc thrust (eq. 6 integrated numerically) against its closed-form limits, against eq. 7 in
// the limit the two share (saturation: both → A c + W tan φ), and against a brute-force 2-D
// midpoint integration at an intermediate slip.
#[test]
fn disc_thrust_matches_its_limits_and_a_brute_force_integral() {
    let r: f64 = 0.02;
    let k = 0.01;
    // Small slip: ∫∫ (i x / K) dA → (i / 2K) ∫ L(y)² dy = (i / 2K)(16/3) r³.
    let i = 1e-12; // the next term of the bracket is i L / 3K relative: 1e-12 here
    let small = janosi_hanamoto::disc_integral(r, i, k);
    let want = i / (2.0 * k) * 16.0 / 3.0 * r.powi(3);
    assert!(
        (small / want - 1.0).abs() < 1e-9,
        "linear limit: {small} vs {want}"
    );
    // Saturation: the disc and the rectangle of eq. 7 both tend to the Mohr–Coulomb bound.
    let (c, phi, w) = (800.0, deg(30.0), 12.0);
    let disc = FootShape::Circle { radius: r };
    let rect = FootShape::Rectangle {
        length: 2.0 * r,
        width: std::f64::consts::PI * r / 2.0,
    };
    let bound = mohr_coulomb::max_thrust(disc.area(), c, w, phi);
    for foot in [disc, rect] {
        let h = janosi_hanamoto::foot_thrust(&foot, c, phi, w, 1.0, 1e-9);
        assert!(
            (h / bound - 1.0).abs() < 1e-6,
            "{} saturates to A c + W tan φ",
            foot.name()
        );
    }
    // Intermediate slip: brute-force midpoint rule on a 2000 × 2000 grid over the bounding square.
    let (i, n) = (0.4, 2000);
    let h = 2.0 * r / n as f64;
    let mut brute = 0.0;
    for iy in 0..n {
        let y = -r + (iy as f64 + 0.5) * h;
        let half = (r * r - y * y).max(0.0).sqrt();
        for ix in 0..n {
            let x = -r + (ix as f64 + 0.5) * h;
            if x.abs() <= half {
                // distance behind the chord's leading edge at x = −half
                brute += (1.0 - (-(i * (x + half)) / k).exp()) * h * h;
            }
        }
    }
    let gl = janosi_hanamoto::disc_integral(r, i, k);
    assert!((gl / brute - 1.0).abs() < 2e-3, "GL {gl} vs brute force {brute}");
}
