//! The testbed's sensors: F/T sensor, leg potentiometer, motion capture, carriage encoder.
//!
//! Each reads the simulation's true state at its own rate and adds Gaussian noise (and, for the
//! F/T sensor, a bias) from its own seeded stream, so the same scenario and seed give the same
//! readings, and switching one sensor off or on leaves the others' noise unchanged.

use super::math::{DQuat, DVec3};

use super::msgs::markers;
use super::testbed::Testbed;
pub use crate::rng::Noise;

/// Height of the foot's motion-capture marker above the foot base along the leg [m] (on the
/// lower leg, so that it stays visible at sinkages below this). It is fixed to the leg: when
/// the leg leans it moves with it, as a real marker does.
pub const FOOT_MARKER_HEIGHT: f64 = 0.03;

/// The foot base centre [m] from the foot marker's position `marker` [m] and the foot's
/// orientation `rotation` (the marker is [`FOOT_MARKER_HEIGHT`] along the foot's Z).
pub fn foot_base_from_marker(marker: DVec3, rotation: DQuat) -> DVec3 {
    marker - rotation * (FOOT_MARKER_HEIGHT * DVec3::Z)
}

/// Three independent noise samples at once (the F/T sensor's and motion capture's axes).
trait Noise3 {
    /// Each component of `v` plus independent noise of `sigma`.
    fn add3(&mut self, v: DVec3, sigma: f64) -> DVec3;
}

impl Noise3 for Noise {
    fn add3(&mut self, v: DVec3, sigma: f64) -> DVec3 {
        let x = self.add(v.x, sigma);
        let y = self.add(v.y, sigma);
        DVec3::new(x, y, self.add(v.z, sigma))
    }
}

/// A sensor's sampling: every `period` steps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rate {
    /// Steps between samples, ≥ 1.
    pub period: u64,
}

impl Rate {
    /// The rate closest to `hz` at time step `dt`.
    pub fn new(hz: f64, dt: f64) -> Rate {
        Rate {
            period: ((1.0 / (hz * dt)).round() as u64).max(1),
        }
    }

    /// Whether step `k` is a sampling step.
    pub fn due(&self, k: u64) -> bool {
        k.is_multiple_of(self.period)
    }
}

/// A motion-capture marker reading: position, or occluded (below the soil surface).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Marker {
    /// Marker name ([`markers`]).
    pub name: &'static str,
    /// Measured position [m], `None` when occluded.
    pub position: Option<DVec3>,
}

/// Quantises `x` to the encoder's `resolution` [m].
pub fn encoder(x: f64, resolution: f64) -> f64 {
    (x / resolution).round() * resolution
}

/// The sensors of a run, in SI: rates [Hz], noise (1σ) and bias.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorSpec {
    /// F/T sensor rate [Hz].
    pub ft_rate_hz: f64,
    /// F/T force noise [N].
    pub ft_force_noise: f64,
    /// F/T force noise proportional to the reading: 1σ per axis as a fraction of that axis's
    /// force, in quadrature with `ft_force_noise`.
    pub ft_force_noise_fraction: f64,
    /// F/T torque noise [N·m].
    pub ft_torque_noise: f64,
    /// F/T force bias in the sensor frame [N].
    pub ft_force_bias: DVec3,
    /// Load cell noise [N] (sampled at the F/T rate).
    pub load_cell_noise: f64,
    /// Potentiometer rate [Hz].
    pub pot_rate_hz: f64,
    /// Potentiometer noise, as length [m].
    pub pot_noise: f64,
    /// Motion-capture frame rate [Hz].
    pub mocap_rate_hz: f64,
    /// Motion-capture noise per axis [m].
    pub mocap_noise: f64,
    /// Rate of the ground-truth link poses on `/tf` [Hz].
    pub tf_rate_hz: f64,
    /// Carriage encoder resolution [m].
    pub encoder_resolution: f64,
}

/// The leg's orientation this step, as a rig's joint encoders give it through the leg's
/// kinematics (noise-free: the encoders' resolution is far below the other sensors' noise).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kinematics {
    /// The foot link's orientation in the bin frame.
    pub foot_rotation: DQuat,
    /// The F/T sensor link's orientation in the bin frame.
    pub ft_rotation: DQuat,
}

/// What the sensors read at one step; a sensor that is not due this step reads `None`.
#[derive(Debug, Clone, PartialEq)]
pub struct Readings {
    /// Simulated time after the step [s].
    pub t: f64,
    /// The encoder's carriage position [m] (every step).
    pub encoder: f64,
    /// The carriage and foot markers (in that order), with noise; occluded below the surface.
    pub mocap: Option<[Marker; 2]>,
    /// Force [N] and torque [N·m] on the F/T sensor in its frame, with noise and bias.
    pub ft: Option<(DVec3, DVec3)>,
    /// Spring compression from the potentiometer [m], with noise.
    pub pot_compression: Option<f64>,
    /// The carriage's load cell: the tow force [N] with noise, at the F/T rate.
    pub load_cell: Option<f64>,
    /// Whether the ground-truth poses are due.
    pub tf_due: bool,
    /// The leg's kinematics (every step when all sensors are read).
    pub kinematics: Option<Kinematics>,
}

/// The sampling state of a run's sensors: their rates and noise streams.
#[derive(Debug, Clone)]
pub struct Sensors {
    spec: SensorSpec,
    ft: Rate,
    pot: Rate,
    mocap: Rate,
    tf: Rate,
    ft_noise: Noise,
    pot_noise: Noise,
    mocap_noise: Noise,
    load_cell_noise: Noise,
}

impl Sensors {
    /// The sensors of `spec` at time step `dt` [s], their noise from `seed`.
    pub fn new(spec: &SensorSpec, dt: f64, seed: u64) -> Sensors {
        Sensors {
            ft: Rate::new(spec.ft_rate_hz, dt),
            pot: Rate::new(spec.pot_rate_hz, dt),
            mocap: Rate::new(spec.mocap_rate_hz, dt),
            tf: Rate::new(spec.tf_rate_hz, dt),
            ft_noise: Noise::new(seed, 1),
            pot_noise: Noise::new(seed, 2),
            mocap_noise: Noise::new(seed, 3),
            load_cell_noise: Noise::new(seed, 4),
            spec: spec.clone(),
        }
    }

    /// Reads the testbed after step `k`. With `all` false only the encoder and the motion
    /// capture are read (what the run's summary needs when nothing is recorded); the F/T and
    /// potentiometer streams are then not drawn from.
    pub fn sample(&mut self, tb: &Testbed, k: u64, all: bool) -> Readings {
        let encoder = encoder(tb.carriage_position(), self.spec.encoder_resolution);
        let mocap = self.mocap.due(k).then(|| self.markers(tb));
        let ft = (all && self.ft.due(k)).then(|| {
            let (f, t) = tb.ft_sensor();
            let force = self.ft_force(f + self.spec.ft_force_bias);
            (force, self.ft_noise.add3(t, self.spec.ft_torque_noise))
        });
        let pot_compression =
            (all && self.pot.due(k)).then(|| self.pot_noise.add(tb.leg_compression(), self.spec.pot_noise));
        let load_cell = (all && self.ft.due(k)).then(|| {
            self.load_cell_noise
                .add(tb.load_cell().tow, self.spec.load_cell_noise)
        });
        let kinematics = all.then(|| Kinematics {
            foot_rotation: tb.foot_rotation(),
            ft_rotation: tb.ft_sensor_rotation(),
        });
        Readings {
            t: tb.time,
            encoder,
            mocap,
            ft,
            pot_compression,
            load_cell,
            tf_due: all && self.tf.due(k),
            kinematics,
        }
    }

    /// The F/T force reading of the force `f` [N]: each axis with noise of its own σ, the
    /// constant part and the part proportional to that axis's force in quadrature.
    fn ft_force(&mut self, f: DVec3) -> DVec3 {
        let (a, r) = (self.spec.ft_force_noise, self.spec.ft_force_noise_fraction);
        if r == 0.0 {
            return self.ft_noise.add3(f, a);
        }
        let sigma = |v: f64| a.hypot(r * v);
        let x = self.ft_noise.add(f.x, sigma(f.x));
        let y = self.ft_noise.add(f.y, sigma(f.y));
        DVec3::new(x, y, self.ft_noise.add(f.z, sigma(f.z)))
    }

    /// The markers with noise, occluded below the soil surface.
    fn markers(&mut self, tb: &Testbed) -> [Marker; 2] {
        let foot_base = tb.foot_base_world();
        let foot = foot_base + tb.foot_rotation() * (FOOT_MARKER_HEIGHT * DVec3::Z);
        [(markers::CARRIAGE, tb.carriage_origin()), (markers::FOOT, foot)].map(|(name, p)| {
            let p = self.mocap_noise.add3(p, self.spec.mocap_noise);
            Marker {
                name,
                position: (!(p.z < 0.0)).then_some(p),
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // The Box–Muller samples have the standard normal's mean 0, variance 1 and a symmetric
    // tail: P(|x| > 1.96) = 5 % (100 000 samples: the standard errors are 0.003, 0.0045 and
    // 0.0007).
    #[test]
    fn noise_is_standard_normal() {
        let mut n = Noise::new(7, 1);
        let xs: Vec<f64> = (0..100_000).map(|_| n.standard()).collect();
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64;
        let tail = xs.iter().filter(|x| x.abs() > 1.96).count() as f64 / xs.len() as f64;
        assert!(mean.abs() < 0.015, "mean {mean}");
        assert!((var - 1.0).abs() < 0.02, "variance {var}");
        assert!((tail - 0.05).abs() < 0.0035, "tail {tail}");
    }

    // Zero noise is exact; the same seed and stream repeat, another stream does not.
    #[test]
    fn noise_streams_are_seeded() {
        let mut a = Noise::new(3, 1);
        assert_eq!(a.add(0.25, 0.0), 0.25);
        let (mut b, mut c, mut d) = (Noise::new(3, 1), Noise::new(3, 1), Noise::new(3, 2));
        let (x, y, z) = (b.add(0.0, 1.0), c.add(0.0, 1.0), d.add(0.0, 1.0));
        assert_eq!(x, y);
        assert_ne!(x, z);
    }

    // A reading is the value plus σ times the stream's next standard normal, exactly (the
    // recordings' noise, and so their hashes, depend on it), and a vector takes x, y, z in turn.
    #[test]
    fn noise_adds_sigma_times_the_streams_sample() {
        let (mut a, mut twin) = (Noise::new(5, 1), Noise::new(5, 1));
        for v in [2.0, -0.25] {
            let want = v + 0.5 * twin.standard();
            assert_eq!(a.add(v, 0.5), want);
        }
        let v = DVec3::new(1.0, -2.0, 3.0);
        let want = DVec3::new(
            1.0 + 0.1 * twin.standard(),
            -2.0 + 0.1 * twin.standard(),
            3.0 + 0.1 * twin.standard(),
        );
        assert_eq!(a.add3(v, 0.1), want);
    }

    // The F/T force's noise: each axis's σ is hypot(σ_a, r |f|) from the F/T stream, so an
    // axis at zero force has σ_a only, and a reading 10 × larger has 10 × the proportional
    // part; with r = 0 the reading is the additive one, sample for sample.
    #[test]
    fn the_proportional_noise_scales_with_each_axis() {
        let spec = |r: f64| SensorSpec {
            ft_rate_hz: 1000.0,
            ft_force_noise: 0.01,
            ft_force_noise_fraction: r,
            ft_torque_noise: 0.0,
            ft_force_bias: DVec3::ZERO,
            load_cell_noise: 0.0,
            pot_rate_hz: 1000.0,
            pot_noise: 0.0,
            mocap_rate_hz: 200.0,
            mocap_noise: 0.0,
            tf_rate_hz: 200.0,
            encoder_resolution: 1e-5,
        };
        let mut s = Sensors::new(&spec(0.1), 1e-3, 7);
        let mut twin = Noise::new(7, 1);
        let f = DVec3::new(0.0, 1.0, -10.0);
        let want = DVec3::new(
            0.01 * twin.standard(),
            1.0 + 0.01f64.hypot(0.1) * twin.standard(),
            -10.0 + 0.01f64.hypot(1.0) * twin.standard(),
        );
        assert_eq!(s.ft_force(f), want);
        let (mut plain, mut twin) = (Sensors::new(&spec(0.0), 1e-3, 7), Noise::new(7, 1));
        assert_eq!(plain.ft_force(f), twin.add3(f, 0.01));
    }

    // 1 kHz at 1 ms is every step, 200 Hz every fifth, and a rate above 1/dt every step.
    #[test]
    fn rates_pick_their_steps() {
        let every = Rate::new(1000.0, 1e-3);
        let fifth = Rate::new(200.0, 1e-3);
        assert_eq!((every.period, fifth.period), (1, 5));
        let due: Vec<u64> = (0..12).filter(|&k| fifth.due(k)).collect();
        assert_eq!(due, vec![0, 5, 10]);
        assert_eq!(Rate::new(5000.0, 1e-3).period, 1);
    }

    // The encoder rounds to its resolution, symmetrically about zero.
    #[test]
    fn encoder_quantises() {
        let r = 1e-5;
        assert!((encoder(0.123_456_7, r) - 0.12346).abs() < 1e-12);
        assert!((encoder(-0.123_456_7, r) + 0.12346).abs() < 1e-12);
        assert_eq!(encoder(0.4e-5, r), 0.0);
    }
}
