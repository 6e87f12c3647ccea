//! Synthetic plate and shear campaigns from known parameters: the data of the coverage tests
//! and of the shipped sample dataset (marked synthetic). The messiness the identification must
//! survive is optional: zero offsets, unloading and reloading, holds (stepped sinkage),
//! outliers. Noise is Gaussian in the force (plate) and the shear stress (shear).

use std::fmt::Write;

use crate::rng::Noise;
use crate::terramech::{bekker, janosi_hanamoto, mohr_coulomb};

/// A plate-sinkage campaign on circular plates.
#[derive(Debug, Clone, PartialEq)]
pub struct PlateCampaign {
    /// True k_c [N/m^(n+1)], k_φ [N/m^(n+2)], n [-].
    pub kc: f64,
    /// True k_φ.
    pub kphi: f64,
    /// True n.
    pub n: f64,
    /// Plate diameters [m], each tested `trials_per_plate` times.
    pub diameters_m: Vec<f64>,
    /// Trials per plate.
    pub trials_per_plate: usize,
    /// Final sinkage of a trial [m].
    pub z_max_m: f64,
    /// Rows per trial on the loading branch.
    pub points: usize,
    /// Standard deviation of the force noise [N].
    pub noise_n: f64,
    /// Messy data: a tare and a transducer zero per trial, a hold every fifth row, an
    /// unload–reload cycle half way, and 2 % one-sided outliers of +20 noise σ.
    pub messy: bool,
    /// The first row's sinkage below the undisturbed surface [m]: 0, a trial starts with the
    /// plate resting on it; more, it is logged from its first load step (the sinkages are
    /// depths below the surface, `--sinkage-datum as-given`).
    pub z_min_m: f64,
    /// Force noise proportional to the force, as a fraction of it (a load cell's calibration
    /// scatter, the soil's), on top of `noise_n`.
    pub relative_noise: f64,
    /// The load cell's gain error: every force reads (1 + this) × the true one.
    pub gain_error: f64,
    /// Rows of an unloading tail after the deepest sinkage, on the elastic rebound line down
    /// to zero force at 90 % of it (rows the loading branch leaves out).
    pub unload_rows: usize,
    /// The sinkages' reading error, 1σ [m] (a digitized figure's, a transducer's): each row's
    /// sinkage as written is its true one plus this times a standard normal.
    pub sinkage_noise_m: f64,
}

/// A shear campaign at several normal stresses.
#[derive(Debug, Clone, PartialEq)]
pub struct ShearCampaign {
    /// True c [Pa], φ [deg], K [m].
    pub c_pa: f64,
    /// True φ [deg].
    pub phi_deg: f64,
    /// True K [m].
    pub k_m: f64,
    /// Normal stresses [Pa], each tested `trials_per_stress` times.
    pub normal_stresses_pa: Vec<f64>,
    /// Trials per normal stress.
    pub trials_per_stress: usize,
    /// Final shear displacement of a trial [m].
    pub j_max_m: f64,
    /// Rows per trial.
    pub points: usize,
    /// Standard deviation of the shear-stress noise [Pa].
    pub noise_pa: f64,
    /// Messy data: a zero offset per trial, a short reversal half way, 2 % one-sided outliers.
    pub messy: bool,
}

/// The campaign's CSV (`trial,plate_diameter_m,sinkage_m,force_n`), from `seed`.
pub fn plate_csv(c: &PlateCampaign, seed: u64) -> String {
    let mut noise = Noise::new(seed, 15);
    let mut out = String::from("trial,plate_diameter_m,sinkage_m,force_n\n");
    let mut trial = 0;
    for &d in &c.diameters_m {
        let (b, a) = (d / 2.0, std::f64::consts::PI * d * d / 4.0);
        let force = |z: f64| a * bekker::pressure(c.kc, c.kphi, c.n, b, z.max(0.0));
        for _ in 0..c.trials_per_plate {
            trial += 1;
            let (tare, zero) = if c.messy {
                (3.0 * noise.standard(), 0.05 + 0.01 * noise.standard())
            } else {
                (0.0, 0.0)
            };
            for (z, f) in plate_path(c, &force) {
                // The relative noise draws its own sample only when asked for, so campaigns
                // without it keep their noise stream (and the shipped samples their bytes).
                let scatter = match c.relative_noise {
                    0.0 => 0.0,
                    r => r * f * noise.standard(),
                };
                let f = f * (1.0 + c.gain_error)
                    + scatter
                    + tare
                    + c.noise_n * noise.standard()
                    + outlier(c.messy, c.noise_n, &mut noise);
                // Drawn only when asked for, as the relative noise.
                let read = match c.sinkage_noise_m {
                    0.0 => 0.0,
                    sd => sd * noise.standard(),
                };
                let _ = writeln!(out, "p{trial},{d},{:.7},{f:.4}", z + zero + read);
            }
        }
    }
    out
}

/// A one-sided outlier (+20 σ, 2 % of rows) when `messy`: a least-squares fit is biased by it.
fn outlier(messy: bool, sigma: f64, noise: &mut Noise) -> f64 {
    if messy && noise.standard().abs() > 2.326 {
        20.0 * sigma
    } else {
        0.0
    }
}

/// A trial's rows as (sinkage, true force): virgin loading, and when messy a hold every fifth
/// row and, half way, an unload–reload on the elastic rebound line (the force falls to zero
/// at 90 % of the deepest sinkage), rows a fit of the loading branch must leave out.
fn plate_path(c: &PlateCampaign, force: &dyn Fn(f64) -> f64) -> Vec<(f64, f64)> {
    let mut path = Vec::new();
    for k in 0..=c.points {
        let z = c.z_min_m + (c.z_max_m - c.z_min_m) * k as f64 / c.points as f64;
        path.push((z, force(z)));
        if !c.messy {
            continue;
        }
        if k % 5 == 4 {
            path.push((z, force(z)));
        }
        if k == c.points / 2 {
            let (back, top) = (0.9 * z, force(z));
            let rebound = |y: f64| top * (y - back) / (z - back);
            let mid = 0.5 * (z + back);
            path.extend([(mid, rebound(mid)), (back, 0.0), (mid, rebound(mid))]);
        }
    }
    let (z, top) = (c.z_max_m, force(c.z_max_m));
    for k in 1..=c.unload_rows {
        let y = z - 0.1 * z * k as f64 / c.unload_rows as f64;
        path.push((y, top * (y - 0.9 * z) / (0.1 * z)));
    }
    path
}

/// The campaign's CSV (`trial,normal_stress_pa,shear_displacement_m,shear_stress_pa`).
pub fn shear_csv(c: &ShearCampaign, seed: u64) -> String {
    let mut noise = Noise::new(seed, 16);
    let mut out = String::from("trial,normal_stress_pa,shear_displacement_m,shear_stress_pa\n");
    let mut trial = 0;
    for &s in &c.normal_stresses_pa {
        let tmax = mohr_coulomb::shear_strength(c.c_pa, s, c.phi_deg.to_radians());
        for _ in 0..c.trials_per_stress {
            trial += 1;
            let zero = if c.messy {
                2.0 * c.noise_pa * noise.standard()
            } else {
                0.0
            };
            for (j, t) in shear_path(c, tmax) {
                let t = t + zero + c.noise_pa * noise.standard() + outlier(c.messy, c.noise_pa, &mut noise);
                let _ = writeln!(out, "s{trial},{s},{j:.7},{t:.3}");
            }
        }
    }
    out
}

/// A trial's rows as (displacement, true shear stress); when messy, half way, a short
/// reversal on which the stress falls to 30 % (unloading, not mobilisation).
fn shear_path(c: &ShearCampaign, tmax: f64) -> Vec<(f64, f64)> {
    let mut path = Vec::new();
    for k in 0..=c.points {
        let j = c.j_max_m * k as f64 / c.points as f64;
        let t = janosi_hanamoto::shear_stress(tmax, j, c.k_m);
        path.push((j, t));
        if c.messy && k == c.points / 2 {
            path.push((j - 0.5 * c.j_max_m / c.points as f64, 0.3 * t));
        }
    }
    path
}

/// The shipped sample plate campaign (`assets/samples/plate_synthetic.csv`): the lunar LRV
/// analogue soil (k_c 1400, k_φ 820 000, n 1; Lunar Sourcebook Table 9.14 via
/// assets/soils.toml), 30 messy trials on five disc sizes.
pub fn sample_plate() -> (PlateCampaign, u64) {
    let c = PlateCampaign {
        kc: 1400.0,
        kphi: 820_000.0,
        n: 1.0,
        diameters_m: vec![0.05, 0.075, 0.10, 0.125, 0.15],
        trials_per_plate: 6,
        z_max_m: 0.03,
        points: 24,
        noise_n: 2.0,
        messy: true,
        z_min_m: 0.0,
        relative_noise: 0.0,
        gain_error: 0.0,
        unload_rows: 0,
        sinkage_noise_m: 0.0,
    };
    (c, 2026)
}

/// The shipped sample shear campaign (`assets/samples/shear_synthetic.csv`): c 170 Pa,
/// φ 35°, K 18 mm (the LRV soil's values in assets/soils.toml), 3 normal stresses × 3 trials.
pub fn sample_shear() -> (ShearCampaign, u64) {
    let c = ShearCampaign {
        c_pa: 170.0,
        phi_deg: 35.0,
        k_m: 0.018,
        normal_stresses_pa: vec![2000.0, 5000.0, 10000.0],
        trials_per_stress: 3,
        j_max_m: 0.08,
        points: 40,
        noise_pa: 30.0,
        messy: true,
    };
    (c, 2026)
}

/// The comment lines that head a shipped sample: it is synthetic, and from what.
pub fn sample_header(truth: &str) -> String {
    format!(
        "# SYNTHETIC DATA, not a measurement: written by testbed-sim's identify::synthetic from {truth}\n\
         # with Gaussian noise, a zero offset per trial, holds, an unload-reload cycle and 2 % one-sided outliers.\n"
    )
}
