//! Synthetic plate and shear campaigns from known parameters: the data of the coverage tests
//! and of the shipped sample dataset (marked synthetic). The messiness the identification must
//! survive is optional: zero offsets, unloading and reloading, holds (stepped sinkage),
//! outliers. Noise is Gaussian in the force (plate) and the shear stress (shear).

use std::fmt::Write;

use crate::sim::sensors::Noise;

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
    /// unload–reload cycle half way, and 2 % outliers of ±20 noise σ.
    pub messy: bool,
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
    /// Messy data: a zero offset per trial, a short reversal half way, 2 % outliers.
    pub messy: bool,
}

/// The campaign's CSV (`trial,plate_diameter_m,sinkage_m,force_n`), from `seed`.
pub fn plate_csv(c: &PlateCampaign, seed: u64) -> String {
    let mut noise = Noise::new(seed, 15);
    let mut out = String::from("trial,plate_diameter_m,sinkage_m,force_n\n");
    let mut trial = 0;
    for &d in &c.diameters_m {
        let (b, a) = (d / 2.0, std::f64::consts::PI * d * d / 4.0);
        let force = |z: f64| a * (c.kc / b + c.kphi) * z.max(0.0).powf(c.n);
        for _ in 0..c.trials_per_plate {
            trial += 1;
            let (tare, zero) = if c.messy {
                (3.0 * noise.standard(), 0.05 + 0.01 * noise.standard())
            } else {
                (0.0, 0.0)
            };
            let mut zs: Vec<f64> = (0..=c.points)
                .map(|k| c.z_max_m * k as f64 / c.points as f64)
                .collect();
            if c.messy {
                messy_path(&mut zs);
            }
            for z in zs {
                let mut f = force(z) + tare + c.noise_n * noise.standard();
                if c.messy && noise.standard().abs() > 2.33 {
                    f += 20.0 * c.noise_n * noise.standard().signum();
                }
                let _ = writeln!(out, "p{trial},{d},{:.7},{f:.4}", z + zero);
            }
        }
    }
    out
}

/// Adds to a rising path a hold every fifth row and an unload–reload at half way (the
/// unloading rows are recorded; the reload stays below the maximum until it passes it).
fn messy_path(zs: &mut Vec<f64>) {
    let half = zs.len() / 2;
    let (top, back) = (zs[half], zs[half] * 0.8);
    let mut path: Vec<f64> = Vec::new();
    for (k, &z) in zs.iter().enumerate() {
        path.push(z);
        if k % 5 == 4 {
            path.push(z); // a hold
        }
        if k == half {
            path.extend([0.5 * (top + back), back, 0.5 * (top + back)]);
        }
    }
    *zs = path;
}

/// The campaign's CSV (`trial,normal_stress_pa,shear_displacement_m,shear_stress_pa`).
pub fn shear_csv(c: &ShearCampaign, seed: u64) -> String {
    let mut noise = Noise::new(seed, 16);
    let mut out = String::from("trial,normal_stress_pa,shear_displacement_m,shear_stress_pa\n");
    let tan = c.phi_deg.to_radians().tan();
    let mut trial = 0;
    for &s in &c.normal_stresses_pa {
        let tmax = c.c_pa + s * tan;
        for _ in 0..c.trials_per_stress {
            trial += 1;
            let zero = if c.messy {
                2.0 * c.noise_pa * noise.standard()
            } else {
                0.0
            };
            let mut js: Vec<f64> = (0..=c.points)
                .map(|k| c.j_max_m * k as f64 / c.points as f64)
                .collect();
            if c.messy {
                let h = js.len() / 2;
                let back = js[h] - 0.5 * (js[h] - js[h - 1]);
                js.insert(h + 1, back);
            }
            for j in js {
                let mut t = tmax * (1.0 - (-j / c.k_m).exp()) + zero + c.noise_pa * noise.standard();
                if c.messy && noise.standard().abs() > 2.33 {
                    t += 20.0 * c.noise_pa * noise.standard().signum();
                }
                let _ = writeln!(out, "s{trial},{s},{j:.7},{t:.3}");
            }
        }
    }
    out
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
         # with Gaussian noise, a zero offset per trial, holds, an unload-reload cycle and 2 % outliers.\n"
    )
}
