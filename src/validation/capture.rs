//! The sensor readings of a run, decoded from the recorded messages themselves: validation
//! sees exactly what a user's MCAP holds, through the same CDR layouts.

use anyhow::Context;

use crate::sim::math::{DQuat, DVec3};
use crate::sim::msgs::{self, markers, topic};
use crate::sim::record::Recorder;
use crate::sim::scenario::ResolvedScenario;
use crate::sim::sensors::foot_base_from_marker;
use crate::sim::testbed::names;

/// One F/T reading rotated into the bin frame with the sensor link's pose of the same step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WrenchSample {
    /// Time [s].
    pub t: f64,
    /// Force the foot exerts on the sensor, in the bin frame [N].
    pub force: DVec3,
}

/// Everything the validation reads, as time series.
#[derive(Debug, Clone, Default)]
pub struct Capture {
    /// F/T readings in the bin frame.
    pub wrench: Vec<WrenchSample>,
    /// (t, encoder x [m]).
    pub encoder: Vec<(f64, f64)>,
    /// (t, load cell's tow force + the bearings' friction [N]): the carriage's resistance.
    pub load_cell: Vec<(f64, f64)>,
    /// (t, the load cell's reading: the brake's or drive's force on the carriage [N]).
    pub tow: Vec<(f64, f64)>,
    /// (t, foot base x − carriage marker x [m], foot base z [m]), the foot base from the foot
    /// marker, when both markers are visible.
    pub markers: Vec<(f64, f64, f64)>,
    /// The F/T sensor link's orientation (x, y, z, w) from the latest /tf.
    sensor_rotation: Option<DQuat>,
    /// F/T readings waiting for the /tf of their step.
    pending: Vec<(f64, DVec3)>,
}

/// A [`Recorder`] that keeps the decoded readings in memory.
#[derive(Debug, Default)]
pub struct CaptureRecorder {
    /// The readings so far.
    pub capture: Capture,
}

impl Capture {
    /// Adds one recorded message.
    pub fn decode(&mut self, topic: &str, payload: &[u8]) -> anyhow::Result<()> {
        match topic {
            topic::FT_SENSOR => {
                let m: msgs::WrenchStamped = msgs::decode(payload)?;
                // The run records the sensor before /tf in a step: rotate once the pose comes.
                self.pending.push((m.header.stamp.secs(), m.wrench.force));
            }
            topic::TF => {
                let m: msgs::TfMessage = msgs::decode(payload)?;
                for tf in m
                    .transforms
                    .iter()
                    .filter(|tf| tf.child_frame_id == names::FT_SENSOR)
                {
                    let (t, q) = (tf.header.stamp.secs(), tf.transform.rotation);
                    self.sensor_rotation = Some(q);
                    // Only a reading of this very step: rotating an older one with a later
                    // pose would be silently wrong (the suite records /tf at the F/T rate, so
                    // none is left over).
                    for (tf, f) in self.pending.drain(..) {
                        if (tf - t).abs() < 1e-9 {
                            self.wrench.push(WrenchSample { t: tf, force: q * f });
                        }
                    }
                }
            }
            topic::CARRIAGE => {
                let m: msgs::Carriage = msgs::decode(payload)?;
                self.encoder.push((m.header.stamp.secs(), m.encoder_position_m));
            }
            topic::LOAD_CELL => {
                let m: msgs::LoadCell = msgs::decode(payload)?;
                let total = m.tow_force_n + m.bearing_friction_n;
                self.load_cell.push((m.header.stamp.secs(), total));
                self.tow.push((m.header.stamp.secs(), m.tow_force_n));
            }
            topic::MOCAP => {
                let m: msgs::MocapMarkers = msgs::decode(payload)?;
                let seen = |name| {
                    m.markers
                        .iter()
                        .find(|k| k.name == name && !k.occluded)
                        .map(|k| k.position_m)
                };
                // The foot marker rides on the leg: less the lever arm along the foot's axis
                // (from the latest /tf, a step old) it gives the foot base.
                if let (Some(c), Some(f), Some(q)) =
                    (seen(markers::CARRIAGE), seen(markers::FOOT), self.sensor_rotation)
                {
                    let base = foot_base_from_marker(f, q);
                    self.markers.push((m.header.stamp.secs(), base.x - c.x, base.z));
                }
            }
            _ => {}
        }
        Ok(())
    }
}

impl Recorder for CaptureRecorder {
    fn record(&mut self, topic: &'static str, _t: f64, payload: &[u8]) -> anyhow::Result<()> {
        self.capture
            .decode(topic, payload)
            .with_context(|| format!("decoding a {topic} message"))
    }
    fn finish(&mut self) -> anyhow::Result<()> {
        Ok(())
    }
}

/// Least-squares slope of (t, y) pairs [y per s]; `None` with fewer than two distinct times.
pub fn slope(points: impl Iterator<Item = (f64, f64)>) -> Option<f64> {
    let mut s = RunningSlope::default();
    points.for_each(|(t, y)| s.add(t, y));
    s.value()
}

/// The sums of a least-squares slope of (t, y), kept as the points come (the on-line
/// estimator's stroke window).
#[derive(Debug, Clone, Copy, Default)]
pub struct RunningSlope {
    n: f64,
    st: f64,
    sy: f64,
    stt: f64,
    sty: f64,
}

impl RunningSlope {
    /// Adds a point.
    pub fn add(&mut self, t: f64, y: f64) {
        self.n += 1.0;
        self.st += t;
        self.sy += y;
        self.stt += t * t;
        self.sty += t * y;
    }

    /// Points added.
    pub fn count(&self) -> usize {
        self.n as usize
    }

    /// The slope [y per s]; `None` with fewer than two distinct times.
    pub fn value(&self) -> Option<f64> {
        let d = self.n * self.stt - self.st * self.st;
        (self.n >= 2.0 && d > 0.0).then(|| (self.n * self.sty - self.st * self.sy) / d)
    }
}

/// Least-squares fit of y = y₀ + v t + ½ a t²; returns a [y per s²].
pub fn acceleration(points: &[(f64, f64)]) -> Option<f64> {
    if points.len() < 3 {
        return None;
    }
    // Normal equations of the basis (1, t, t²/2), centred in t for conditioning.
    let tm = points.iter().map(|p| p.0).sum::<f64>() / points.len() as f64;
    let mut m = [[0.0f64; 3]; 3];
    let mut b = [0.0f64; 3];
    for &(t, y) in points {
        let s = t - tm;
        let phi = [1.0, s, 0.5 * s * s];
        for i in 0..3 {
            b[i] += phi[i] * y;
            for j in 0..3 {
                m[i][j] += phi[i] * phi[j];
            }
        }
    }
    // y(t) about tm has the same second derivative, so a is the t²/2 coefficient.
    solve3(m, b).map(|x| x[2])
}

/// Gaussian elimination with partial pivoting on a 3 × 3 system.
fn solve3(mut m: [[f64; 3]; 3], mut b: [f64; 3]) -> Option<[f64; 3]> {
    for c in 0..3 {
        let p = (c..3).max_by(|&i, &j| m[i][c].abs().total_cmp(&m[j][c].abs()))?;
        if m[p][c].abs() < 1e-300 {
            return None;
        }
        m.swap(c, p);
        b.swap(c, p);
        for r in c + 1..3 {
            let f = m[r][c] / m[c][c];
            let pivot_row = m[c];
            for (e, p) in m[r].iter_mut().zip(pivot_row).skip(c) {
                *e -= f * p;
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = [0.0; 3];
    for r in (0..3).rev() {
        let s: f64 = (r + 1..3).map(|k| m[r][k] * x[k]).sum();
        x[r] = (b[r] - s) / m[r][r];
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    // /tf's quaternions are (x, y, z, w): a quarter turn about y, (0, √½, 0, √½), takes x to
    // −z (right-handed), as the capture turns F/T readings into the bin frame.
    #[test]
    fn quaternion_convention() {
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let v = DQuat::from_xyzw(0.0, h, 0.0, h) * DVec3::X;
        assert!(v.x.abs() < 1e-12 && (v.z + 1.0).abs() < 1e-12, "{v:?}");
    }

    // Fits recover the coefficients of exact polynomials.
    #[test]
    fn fits_are_exact_on_polynomials() {
        let p: Vec<(f64, f64)> = (0..50)
            .map(|k| {
                let t = 1.0 + 0.01 * k as f64;
                (t, 0.3 - 0.2 * t + 0.5 * 1.7 * t * t)
            })
            .collect();
        assert!((acceleration(&p).unwrap() - 1.7).abs() < 1e-9);
        let q = p.iter().map(|&(t, _)| (t, 2.0 - 0.4 * t));
        assert!((slope(q).unwrap() + 0.4).abs() < 1e-12);
    }
}

/// Link masses the closed forms need, read from the URDF.
#[derive(Debug, Clone, Copy)]
pub struct Masses {
    /// The foot link (below the F/T sensor) [kg].
    pub foot: f64,
    /// Everything below the leg spring [kg].
    pub lower_leg: f64,
    /// Everything on the rails [kg].
    pub moving: f64,
    /// Bearing friction of the rail [N].
    pub bearing_friction: f64,
}

/// The link masses of `urdf`'s testbed.
pub fn masses(urdf: &str) -> anyhow::Result<Masses> {
    let robot = urdf_rs::read_from_string(urdf).context("reading the URDF")?;
    let mass = |link: &str| {
        robot
            .links
            .iter()
            .find(|l| l.name == link)
            .map(|l| l.inertial.mass.value)
            .unwrap_or(0.0)
    };
    // Links below a joint: its child and, recursively, theirs.
    let below = |joint: &str| -> f64 {
        let mut stack: Vec<String> = robot
            .joints
            .iter()
            .filter(|j| j.name == joint)
            .map(|j| j.child.link.clone())
            .collect();
        let mut total = 0.0;
        while let Some(l) = stack.pop() {
            total += mass(&l);
            stack.extend(
                robot
                    .joints
                    .iter()
                    .filter(|j| j.parent.link == l)
                    .map(|j| j.child.link.clone()),
            );
        }
        total
    };
    let rail = robot.joints.iter().find(|j| j.name == "rail");
    Ok(Masses {
        foot: mass("foot"),
        lower_leg: below("leg_spring"),
        moving: below("rail"),
        bearing_friction: rail.and_then(|j| j.dynamics.as_ref()).map_or(0.0, |d| d.friction),
    })
}

/// Mean of `f` over the samples with time in [t0, t1].
pub fn window_mean<T>(
    samples: &[T],
    t: impl Fn(&T) -> f64,
    f: impl Fn(&T) -> f64,
    t0: f64,
    t1: f64,
) -> (f64, usize) {
    let (mut s, mut n) = (0.0, 0usize);
    for x in samples.iter().filter(|x| (t0..=t1).contains(&t(x))) {
        s += f(x);
        n += 1;
    }
    (s / n.max(1) as f64, n)
}

/// A stroke's state over a window of time, from its sensors.
#[derive(Debug, Clone, Copy)]
pub struct Window {
    /// The window's start [s].
    pub t0: f64,
    /// Its end [s].
    pub t1: f64,
    /// Slip 1 − V/Vt.
    pub slip: f64,
    /// Carriage speed V [m/s].
    pub v: f64,
    /// Stroke speed Vt: the foot's speed relative to the carriage [m/s].
    pub vt: f64,
    /// Horizontal force on the foot [N].
    pub fx: f64,
    /// Normal load on the foot [N].
    pub normal: f64,
    /// Sinkage [m].
    pub sinkage: f64,
    /// Samples averaged (F/T, motion capture).
    pub samples: [usize; 2],
}

impl Window {
    /// The first stroke's window of a run of `r`: the hip within
    /// [`super::STROKE_WINDOW_DEG`] of vertical, after the carriage's release.
    pub fn stroke(c: &Capture, r: &ResolvedScenario, foot_weight: f64) -> anyhow::Result<Window> {
        let deg = super::STROKE_WINDOW_DEG;
        let h = &r.hip;
        let Some((t0, t1)) = r.vertical_window(deg.to_radians()) else {
            anyhow::bail!(
                "the hip sweeps {:.1} to {:.1} deg, so the leg is never within ±{deg} deg of vertical (where the stroke is measured)",
                h.start.to_degrees(),
                h.end.to_degrees()
            );
        };
        let release = r.scenario.carriage.release_s;
        if t0 < release {
            anyhow::bail!(
                "the leg passes vertical at {t0:.3} s, before the carriage's release at {release} s"
            );
        }
        Window::between(c, t0, t1, foot_weight)
    }

    /// The window [t0, t1] [s] of `c`: the F/T sensor's mean force (the normal with the
    /// foot's weight along the bin's normal, `foot_weight` [N]), the encoder's and the
    /// markers' slopes, the markers' mean sinkage.
    pub fn between(c: &Capture, t0: f64, t1: f64, foot_weight: f64) -> anyhow::Result<Window> {
        let (fx, n_ft) = window_mean(&c.wrench, |w| w.t, |w| w.force[0], t0, t1);
        let (fz, _) = window_mean(&c.wrench, |w| w.t, |w| w.force[2], t0, t1);
        let (marker_z, n_mocap) = window_mean(&c.markers, |p| p.0, |p| p.2, t0, t1);
        let inside = |t: f64| (t0..=t1).contains(&t);
        let v = slope(c.encoder.iter().copied().filter(|p| inside(p.0)));
        let vt = slope(c.markers.iter().filter(|p| inside(p.0)).map(|p| (p.0, -p.1)));
        let (Some(v), Some(vt)) = (v, vt) else {
            anyhow::bail!("the window [{t0:.3}, {t1:.3}] s holds too few encoder or motion-capture samples");
        };
        if n_ft == 0 || vt <= 0.0 {
            anyhow::bail!("no F/T samples or no stroke in the window [{t0:.3}, {t1:.3}] s");
        }
        Ok(Window {
            t0,
            t1,
            slip: 1.0 - v / vt,
            v,
            vt,
            fx,
            normal: fz + foot_weight,
            sinkage: -marker_z,
            samples: [n_ft, n_mocap],
        })
    }
}
