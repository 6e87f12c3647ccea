//! The on-line soil estimator (paper §4: "an on-line estimator of slip and sinkage
//! parameters"), run inside the scenario loop as a rover's controller would run it: an
//! extended Kalman filter over the soil, fed only by the sensors (the F/T sensor, rotated by
//! the leg's kinematics, plus the foot's weight; the motion capture; the carriage encoder),
//! and a live GO/NO-GO of a vehicle on a slope from LPTPT at the estimate.
//!
//! State x = [ln p_ref, n, τ_max]: p_ref = k_eq z_refⁿ the static pressure at the prior's
//! sinkage z_ref under the leg load (k_eq = k_c/b + k_φ on this foot, stated at z = 1 m, is
//! nearly collinear with n over millimetres: the filter works with the pressure where the data
//! are), Bekker's n, and the shear strength τ_max = c + σ_ref tan φ at the leg load's normal
//! stress σ_ref [Pa]. The settle's update is an iterated EKF's (re-linearised at the updated
//! state); the push's is linear in τ_max.
//!
//! The settle is not quasi-static: part of the load is carried by the soil's rate resistance
//! c_r ż (in the simulation its normal damping, the regulariser the validation also subtracts
//! as a known difference). c_r is a known constant of the filter, not a state: over one
//! settle ż falls as z rises, so c_r ż and k zⁿ are nearly collinear, and a filter estimating
//! both from the motion capture's ż (σ ≈ 1 mm/s) trades the rate for n (n = 0.56 for 1.0).
//!
//! - **Settle** (before the carriage's release and the hip's sweep), once the whole leaning
//!   sole is in the soil: p = W/A = k_eq zⁿ + c_r ż, z the foot's sinkage and ż its speed from
//!   the last [`SPEED_FRAMES`] motion-capture frames.
//! - **Push**, while the leg is within [`STROKE_WINDOW_DEG`] of vertical: the horizontal soil force
//!   is LPTPT's Ho + Fd + Fa + Ff at the measured load, sinkage and slip (1 − V/Vt from the
//!   encoder and the motion capture since the window opened) with c = τ_max − σ_ref tan φ,
//!   φ, K, δ and c_a the prior soil's; only inside the validation's G3 domain (slip ≥ 0.7,
//!   δ = 0), where the two agree within 6 %: elsewhere τ_max keeps its settle-time value.
//!
//! Consecutive frames share their model error (a leaning sole, the face's vertical force):
//! the filter takes one update per [`DECORRELATION_S`], each with a relative model error
//! added to the sensors' noise, and the relative σ of p_ref and of τ_max is kept at least the
//! model error, so that it does not shrink as if those errors averaged out. The estimate is
//! conditional on the prior soil's φ, δ, c_a and K and on the rate coefficient.
//!
//! The F/T noise the filter assumes is the sensors stage's: a constant σ and a part
//! proportional to the force (`sensors.ft_force_noise_fraction`), in quadrature. Its
//! innovations are tested against the variance it predicted for them ([`consistency`]): when
//! they are too large for its model, the estimate is published with `lack_of_fit`, nothing is
//! called identified and the verdict is UNDECIDED, as `identify` refuses a record.

//!
//! - this file: the filter; [`spec`]: the `[estimator]` section and what it resolves to;
//!   [`observer`]: the filter in the run loop, through the simulator's `StepObserver`.

mod consistency;
mod observer;
mod spec;

use nalgebra::{SMatrix, SVector};

use super::{bekker_soil, shear_soil};
use crate::analysis::assess::{AssessSpec, Statistic};
use crate::readings::{RunningSlope, STROKE_WINDOW_DEG, Z95, in_force_domain, slope};
use crate::sim::math::DVec3;
use crate::sim::msgs::markers;
use crate::sim::scenario::ResolvedScenario;
use crate::sim::sensors::{Readings, foot_base_from_marker};
use crate::sim::testbed::Testbed;
use crate::terramech::{LegModel, ModelOptions, Soil};
pub use consistency::Innovations;
pub use observer::Online;
pub use spec::{EstimatorSection, EstimatorSpec, check_section};

/// The parameters, in state order, as the estimate names them.
pub const NAMES: [&str; 3] = ["k_eq", "n", "tau_max_pa"];

/// Motion-capture frames the sinking speed is fitted over.
pub const SPEED_FRAMES: usize = 10;

/// Time between the filter's updates [s]: about the time over which the model's errors
/// change (the settle's sinkage changes by a tenth of itself).
pub const DECORRELATION_S: f64 = 0.1;

/// Linearisations per update of the iterated EKF.
const ITERATIONS: usize = 4;

type V3 = SVector<f64, 3>;
type M3 = SMatrix<f64, 3, 3>;

/// One published estimate.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Estimate {
    /// The values, in [`NAMES`] order.
    pub values: [f64; 3],
    /// Their 1σ.
    pub sigmas: [f64; 3],
    /// Whether the data identify each: estimated, its 95 % interval narrower than its value
    /// (as `identify`), its σ at most half the prior's, and the innovations not rejecting
    /// the filter's model.
    pub identified: [bool; 3],
    /// The innovations so far and whether they have rejected the filter's model
    /// ([`consistency`]'s test at 95 %; `innovations.rejected` is the lack of fit).
    pub innovations: Innovations,
    /// σ_ref of τ_max [Pa] and the foot's Bekker b [m].
    pub sigma_ref: f64,
    /// See `sigma_ref`.
    pub bekker_b: f64,
    /// `GO` (the 95 % interval of the available thrust above the required), `NO-GO` (below
    /// it) or `UNDECIDED`.
    pub verdict: &'static str,
    /// Available thrust at the estimate, its 95 % interval (delta method), and the required
    /// thrust [N].
    pub available: f64,
    /// See `available`.
    pub available_low: f64,
    /// See `available`.
    pub available_high: f64,
    /// See `available`.
    pub required: f64,
}

/// The constants the filter needs from the run.
#[derive(Debug, Clone)]
pub struct Rig {
    /// Foot area [m²], Bekker b [m], length [m].
    pub area: f64,
    /// See `area`.
    pub b: f64,
    /// Depth below which the whole leaning sole is in the soil [m].
    pub whole_sole: f64,
    /// The settle's end [s]; the push window [s].
    pub settle_end: f64,
    /// See `settle_end`.
    pub window: (f64, f64),
    /// The foot's weight along the bin's normal [N].
    pub foot_weight: f64,
    /// σ of the F/T force [N], its part proportional to the force (a fraction), and σ of the
    /// motion capture [m].
    pub ft_noise: f64,
    /// See `ft_noise`.
    pub ft_noise_fraction: f64,
    /// See `ft_noise`.
    pub mocap_noise: f64,
    /// The leg model of the push (the prior's soil; c replaced per evaluation).
    pub leg: crate::terramech::LegGeometry,
    /// Gravity [m/s²] and the stepping angle [rad].
    pub gravity: f64,
    /// See `gravity`.
    pub stepping_angle: f64,
    /// σ_ref [Pa]: the leg load's set-point over the foot's area.
    pub sigma_ref: f64,
}

impl Rig {
    /// The constants of `resolved`'s run on the testbed `tb` built from it.
    pub fn of(resolved: &ResolvedScenario, tb: &Testbed) -> Rig {
        let c = &resolved.contact;
        let foot = &c.leg.foot;
        let release = resolved.scenario.carriage.release_s;
        Rig {
            area: foot.area(),
            b: foot.bekker_b(),
            whole_sole: resolved.whole_sole_depth(),
            settle_end: resolved.settle_end(),
            // The window only after release, and only if the sweep passes vertical.
            window: resolved
                .vertical_window(STROKE_WINDOW_DEG.to_radians())
                .map_or((f64::INFINITY, f64::INFINITY), |(a, b)| (a.max(release), b)),
            foot_weight: resolved.foot_weight(tb.foot_mass()),
            ft_noise: resolved.sensors.ft_force_noise,
            ft_noise_fraction: resolved.sensors.ft_force_noise_fraction,
            mocap_noise: resolved.sensors.mocap_noise,
            leg: c.leg,
            gravity: c.gravity,
            stepping_angle: c.stepping_angle,
            // A scenario's leg always has its load servo (leg.load_n).
            sigma_ref: resolved
                .spring
                .load_setpoint
                .unwrap_or(resolved.scenario.leg.load_n)
                / foot.area(),
        }
    }
}

/// The filter's state over a run.
#[derive(Debug, Clone)]
pub struct Estimator {
    spec: EstimatorSpec,
    rig: Rig,
    x: V3,
    p: M3,
    /// The prior's σ of ln k_eq, of n and of ln τ_max (0: held).
    prior_sd: [f64; 3],
    /// z_ref [m] and its logarithm.
    z_ref: f64,
    ln_z_ref: f64,
    /// The last motion-capture frames: (t, sinkage z, normal load).
    recent: Vec<(f64, f64, f64)>,
    /// Running sums of the push window: (t, encoder x) and (t, foot − carriage x).
    encoder: RunningSlope,
    relative: RunningSlope,
    last_update: f64,
    innovations: Innovations,
    /// The last estimate published.
    last: Option<Estimate>,
}

impl Estimator {
    /// The filter at its prior.
    pub fn new(spec: EstimatorSpec, rig: Rig) -> Estimator {
        let s = &spec.prior;
        let [k_eq, n, tau] = spec.prior_mean;
        let k_eq = k_eq.unwrap_or(s.k_c / rig.b + s.k_phi);
        let n = n.unwrap_or(s.n);
        let tau = tau.unwrap_or(s.cohesion + rig.sigma_ref * s.friction_angle.tan());
        let z_ref = (rig.sigma_ref / k_eq).powf(1.0 / n);
        let ln_z_ref = z_ref.ln();
        let x = V3::new(k_eq.ln() + n * ln_z_ref, n, tau);
        let sd = spec.prior_sigma;
        // ln p_ref = ln k_eq + n ln z_ref: its prior variance carries n's.
        let var0 = sd[0] * sd[0] + (sd[1] * ln_z_ref).powi(2);
        let mut p = M3::from_diagonal(&V3::new(var0, sd[1] * sd[1], (sd[2] * tau).powi(2)));
        p[(0, 1)] = sd[1] * sd[1] * ln_z_ref;
        p[(1, 0)] = p[(0, 1)];
        let prior_sd = sd;
        Estimator {
            spec,
            rig,
            x,
            p,
            prior_sd,
            z_ref,
            ln_z_ref,
            recent: Vec::with_capacity(SPEED_FRAMES + 1),
            encoder: RunningSlope::default(),
            relative: RunningSlope::default(),
            last_update: f64::NEG_INFINITY,
            innovations: Innovations::default(),
            last: None,
        }
    }

    /// What the filter was configured with.
    pub fn spec(&self) -> &EstimatorSpec {
        &self.spec
    }

    /// The filter of `spec` at its prior, for a run of `resolved` on the testbed `tb` built
    /// from it.
    pub fn for_run(spec: EstimatorSpec, resolved: &ResolvedScenario, tb: &Testbed) -> Estimator {
        Estimator::new(spec, Rig::of(resolved, tb))
    }

    /// The last estimate published, if the filter has updated.
    pub fn last(&self) -> Option<&Estimate> {
        self.last.as_ref()
    }

    /// Takes the step's readings; returns the estimate when the filter updated.
    pub fn update(&mut self, r: &Readings) -> Option<Estimate> {
        let t = r.t;
        let (Some([carriage, foot]), Some((force, _)), Some(kin)) = (r.mocap, r.ft, r.kinematics) else {
            return None;
        };
        debug_assert_eq!((carriage.name, foot.name), (markers::CARRIAGE, markers::FOOT));
        let (Some(c), Some(f)) = (carriage.position, foot.position) else {
            return None;
        };
        // The leg's kinematics give the sensor's and the foot's orientation (here the links'
        // poses, as a rig's joint encoders would); the motion capture the foot's position.
        let base = foot_base_from_marker(f, kin.foot_rotation);
        let bin = kin.ft_rotation * force;
        let z = -base.z;
        let load = bin.z + self.rig.foot_weight;
        self.recent.push((t, z, load));
        if self.recent.len() > SPEED_FRAMES {
            self.recent.remove(0);
        }
        let (w0, w1) = self.rig.window;
        if (w0..=w1).contains(&t) {
            self.encoder.add(t, r.encoder);
            self.relative.add(t, base.x - c.x);
        }
        // An update's frames are all after the last update's (none counted twice).
        let fresh = self.recent.first().is_some_and(|p| p.0 > self.last_update);
        if t - self.last_update < DECORRELATION_S || !fresh {
            return None;
        }
        let updated = if t < self.rig.settle_end {
            self.settle()
        } else if (w0..=w1).contains(&t) {
            self.push(bin, load, z)
        } else {
            false
        };
        updated.then(|| {
            self.last_update = t;
            self.estimate()
        })
    }

    /// The settle's update over the last [`SPEED_FRAMES`] frames: their mean sinkage and load
    /// and their sinkage's slope, at the window's centre (a mean and a slope over evenly
    /// spaced frames have independent noise: the speed's error does not follow the sinkage's);
    /// false when the sole is not all in the soil yet.
    fn settle(&mut self) -> bool {
        let frames = self.recent.len() as f64;
        let mean = |f: fn(&(f64, f64, f64)) -> f64| self.recent.iter().map(f).sum::<f64>() / frames;
        let (z, load, tc) = (mean(|p| p.1), mean(|p| p.2), mean(|p| p.0));
        let speed = slope(self.recent.iter().map(|&(t, z, _)| (t, z)));
        let rig = &self.rig;
        let deep = z > rig.whole_sole + 3.0 * rig.mocap_noise;
        let (Some(zdot), true) = (speed, self.recent.len() == SPEED_FRAMES && deep && load > 0.0) else {
            return false;
        };
        let span: f64 = self.recent.iter().map(|p| (p.0 - tc).powi(2)).sum();
        let (area, ft_noise, fraction) = (rig.area, rig.ft_noise, rig.ft_noise_fraction);
        let foot_weight = rig.foot_weight;
        let (mocap_noise, model_error) = (rig.mocap_noise, self.spec.model_error);
        let y = load / area;
        let sd_speed = mocap_noise / span.sqrt();
        let mocap_noise = mocap_noise / frames.sqrt();
        let lz = (z / self.z_ref).ln();
        let rate = self.spec.rate;
        let model = |x: &V3| {
            let ps = (x[0] + x[1] * lz).exp();
            let predicted = ps + rate * zdot;
            // Noise: the F/T reading's (its proportional part at the predicted force: at the
            // reading it would weigh low readings up, a bias), the sinkage's (through dp/dz),
            // the speed's and the model's.
            let ft = ft_noise.hypot(fraction * (predicted * area - foot_weight));
            let var = (ft / area).powi(2) / frames
                + (x[1] * ps / z * mocap_noise).powi(2)
                + (rate * sd_speed).powi(2)
                + (model_error * predicted).powi(2);
            (predicted, V3::new(ps, ps * lz, 0.0), var)
        };
        self.iterated(y, model);
        self.floor_variance(0, model_error * model_error);
        true
    }

    /// Keeps state `k`'s variance at least `min` (scaling its row and column): a model error
    /// shared by every update does not average out, so the data cannot pin p_ref or τ_max
    /// closer than it.
    fn floor_variance(&mut self, k: usize, min: f64) {
        let v = self.p[(k, k)];
        if v > 0.0 && v < min {
            let f = (min / v).sqrt();
            for i in 0..3 {
                self.p[(k, i)] *= f;
                self.p[(i, k)] *= f;
            }
        }
    }

    /// The iterated EKF's update for measurement `y` of `model` (value, Jacobian, variance
    /// at a state): Gauss–Newton on the prior and the measurement, re-linearised
    /// [`ITERATIONS`] times.
    fn iterated(&mut self, y: f64, model: impl Fn(&V3) -> (f64, V3, f64)) {
        let (x0, p0) = (self.x, self.p);
        let mut x = x0;
        let mut gain = (V3::zeros(), V3::zeros(), 0.0);
        for i in 0..ITERATIONS {
            let (h, jac, var) = model(&x);
            let ph = p0 * jac;
            let s = jac.dot(&ph) + var;
            if !(s > 0.0 && s.is_finite()) {
                // Nothing to learn (a held parameter, noise-free and model-error-free).
                return;
            }
            if i == 0 {
                // At x = x⁻: the innovation and the variance the model predicts for it.
                self.innovations.add(y - h, s);
            }
            let k = ph / s;
            x = x0 + k * (y - h - jac.dot(&(x0 - x)));
            gain = (k, jac, var);
        }
        let (k, jac, var) = gain;
        // Joseph form: stays symmetric and positive.
        let a = M3::identity() - k * jac.transpose();
        self.x = x;
        self.p = a * p0 * a.transpose() + k * k.transpose() * var;
    }

    /// The push window's update; false until the slip is measured.
    fn push(&mut self, force: DVec3, load: f64, z: f64) -> bool {
        // The slip wants five frames of the window at least.
        if self.encoder.count() < 5 {
            return false;
        }
        let (Some(v), Some(vt)) = (self.encoder.value(), self.relative.value().map(|v| -v)) else {
            return false;
        };
        if vt <= 0.0 || load <= 0.0 {
            return false;
        }
        let slip = (1.0 - v / vt).clamp(0.0, 1.0);
        // Only where the validation shows LPTPT and the emergent soil agree; elsewhere the
        // closed form is misspecified (10–26 % off at lower slips) and would bias τ_max.
        if !in_force_domain(slip, &self.spec.prior) {
            return false;
        }
        let tau = self.x[2];
        let h = self.leg_force(tau, load, slip, z);
        let dt = 1e-4 * tau.abs().max(1.0);
        let dh =
            (self.leg_force(tau + dt, load, slip, z) - self.leg_force(tau - dt, load, slip, z)) / (2.0 * dt);
        if !(h.is_finite() && dh.is_finite()) {
            return false;
        }
        // The inputs are measured too: the load through the same F/T sensor, the sinkage
        // through the motion capture.
        let (dw, dz) = (1e-3 * load, 1e-5);
        let dh_dw =
            (self.leg_force(tau, load + dw, slip, z) - self.leg_force(tau, load - dw, slip, z)) / (2.0 * dw);
        let dh_dz =
            (self.leg_force(tau, load, slip, z + dz) - self.leg_force(tau, load, slip, z - dz)) / (2.0 * dz);
        if !(dh_dw.is_finite() && dh_dz.is_finite()) {
            return false;
        }
        let rig = &self.rig;
        // The proportional part at the predicted force, as in the settle.
        let sd_x = rig.ft_noise.hypot(rig.ft_noise_fraction * h);
        // The load's noise at the servo's set-point, not at this frame's reading.
        let set_point = rig.sigma_ref * rig.area - rig.foot_weight;
        let sd_load = rig.ft_noise.hypot(rig.ft_noise_fraction * set_point);
        let var = sd_x.powi(2)
            + (dh_dw * sd_load).powi(2)
            + (dh_dz * rig.mocap_noise).powi(2)
            + (self.spec.model_error * h).powi(2);
        // Linear in τ_max (h's slope at the prior τ): one step is the update.
        self.iterated(force.x, |x| (h + dh * (x[2] - tau), V3::new(0.0, 0.0, dh), var));
        let floor = self.spec.model_error * self.x[2];
        self.floor_variance(2, floor * floor);
        true
    }

    /// LPTPT's leg force [N] at shear strength `tau`.
    fn leg_force(&self, tau: f64, load: f64, slip: f64, z: f64) -> f64 {
        let rig = &self.rig;
        let mut s = self.spec.prior.clone();
        let k = s.shear_modulus_at(rig.area);
        shear_soil(&mut s, &[tau, k], rig.sigma_ref, rig.area);
        match LegModel::new(
            &s,
            &rig.leg,
            rig.gravity,
            rig.stepping_angle,
            &ModelOptions::default(),
        ) {
            Ok(m) => m.forces(load, slip, z.max(0.0), 0.0).total(),
            Err(_) => f64::NAN,
        }
    }

    /// The estimate now, with the GO/NO-GO.
    pub fn estimate(&self) -> Estimate {
        let (x, p) = (&self.x, &self.p);
        let sd = |k: usize| p[(k, k)].max(0.0).sqrt();
        // ln k_eq = ln p_ref − n ln z_ref.
        let l = self.ln_z_ref;
        let k_eq = (x[0] - x[1] * l).exp();
        let var_ln_k = p[(0, 0)] - 2.0 * l * p[(0, 1)] + l * l * p[(1, 1)];
        let sd_ln_k = var_ln_k.max(0.0).sqrt();
        let values = [k_eq, x[1], x[2]];
        let sigmas = [k_eq * sd_ln_k, sd(1), sd(2)];
        // Identified by the data: estimated, its 95 % interval narrower than its value, and
        // its σ at most half the prior's (relative for k_eq and τ_max, as the prior's is).
        let relative = [sd_ln_k, sd(1), sd(2) / x[2].abs()];
        let lack_of_fit = self.innovations.rejected;
        let identified = [0, 1, 2].map(|k| {
            let sd0 = self.prior_sd[k];
            sd0 > 0.0 && Z95 * sigmas[k] < values[k].abs() && relative[k] <= 0.5 * sd0 && !lack_of_fit
        });
        let (available, sd_available, required) = self.go_no_go();
        let (low, high) = (available - Z95 * sd_available, available + Z95 * sd_available);
        let verdict = if lack_of_fit {
            // The model the interval comes from does not describe the data.
            "UNDECIDED"
        } else if low >= required {
            "GO"
        } else if high < required {
            "NO-GO"
        } else {
            // Also where LPTPT refuses the soil (NaN), e.g. a cohesion below zero.
            "UNDECIDED"
        };
        Estimate {
            values,
            sigmas,
            identified,
            innovations: self.innovations,
            sigma_ref: self.rig.sigma_ref,
            bekker_b: self.rig.b,
            verdict,
            available,
            available_low: low,
            available_high: high,
            required,
        }
    }

    /// The soil at state `x` ([ln p_ref, n, τ_max]).
    fn soil(&self, x: &V3) -> Soil {
        let mut s = self.spec.prior.clone();
        let k_eq = (x[0] - x[1] * self.ln_z_ref).exp();
        bekker_soil(&mut s, &[k_eq, x[1]], self.rig.b);
        let k = s.shear_modulus_at(self.rig.area);
        shear_soil(&mut s, &[x[2], k], self.rig.sigma_ref, self.rig.area);
        // A τ_max below σ_ref tan φ is a cohesionless soil of that φ (as the record writes it).
        s.cohesion = s.cohesion.max(0.0);
        s
    }

    /// Available thrust at the estimate, its standard deviation by the delta method in the
    /// state's coordinates, √(gᵀ P g) with g = ∂A/∂x by central differences (a parameter not
    /// yet identified carries its prior's σ, so the verdict waits for the data), and the
    /// required thrust [N]. NaN where LPTPT refuses the soil.
    fn go_no_go(&self) -> (f64, f64, f64) {
        let spec = AssessSpec {
            vehicle: &self.spec.vehicle,
            soils: Vec::new(),
            statistic: Statistic::LowerBound,
            gaits: vec![self.spec.gait],
            slope: self.spec.slope,
            margin: self.spec.margin,
            max_slip: self.spec.max_slip,
            max_sinkage: None,
            gravity: self.rig.gravity,
            stepping_angle: self.spec.vehicle.stepping_angle,
            options: ModelOptions::default(),
        };
        let at = |x: &V3| {
            let soil = self.soil(x);
            if soil.validate().is_err() {
                return f64::NAN;
            }
            let s = AssessSpec {
                soils: vec![(String::new(), soil)],
                ..spec.clone()
            };
            s.available(self.spec.gait, self.spec.slope)
                .map_or(f64::NAN, |a| a.0)
        };
        let a = at(&self.x);
        let steps = [1e-3, 1e-3, 1e-3 * self.x[2].abs().max(1.0)];
        let g = V3::from_fn(|k, _| {
            let mut e = V3::zeros();
            e[k] = steps[k];
            (at(&(self.x + e)) - at(&(self.x - e))) / (2.0 * steps[k])
        });
        (
            a,
            // A refused soil on either side leaves the thrust's spread unknown: UNDECIDED.
            if g.iter().all(|v| v.is_finite()) {
                g.dot(&(self.p * g)).max(0.0).sqrt()
            } else {
                f64::INFINITY
            },
            spec.required(self.spec.slope),
        )
    }
}
