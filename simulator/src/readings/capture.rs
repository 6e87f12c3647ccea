//! The sensor readings of a run, decoded from the recorded messages themselves: validation
//! sees exactly what a user's MCAP holds, through the same CDR layouts.

use anyhow::Context;

use crate::sim::math::{DQuat, DVec3};
use crate::sim::msgs::{self, markers, topic};
use crate::sim::record::Recorder;
use crate::sim::run::{RunSummary, run};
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
    /// (t, the simulated soil's own split of its force: Ho, Fd, Fa, Ff [N], and the face's
    /// depth [m]), from /testbed/soil/contact: ground truth no rig has, for the side-by-side.
    pub soil: Vec<(f64, [f64; 5])>,
    /// (t, the sole's pose as the soil took it: base centre [m] and orientation, and the
    /// sole's own vertical force [N]), from /testbed/soil/contact, every step it was recorded.
    pub sole: Vec<(f64, DVec3, DQuat, f64)>,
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
            topic::SOIL_CONTACT => {
                let m: msgs::SoilContact = msgs::decode(payload)?;
                let parts = [
                    m.shear_ho_n,
                    m.draught_fd_n,
                    m.active_fa_n,
                    m.friction_ff_n,
                    m.face_depth_m,
                ];
                let t = m.header.stamp.secs();
                self.soil.push((t, parts));
                self.sole
                    .push((t, m.sole_position_m, m.sole_orientation, m.sole_normal_n));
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

/// Runs `resolved` (seed `seed`, no progress, never stopped) into memory: its summary and
/// its sensors' readings, decoded from the recorded messages.
pub fn capture_run(
    resolved: &ResolvedScenario,
    urdf: &str,
    seed: u64,
) -> anyhow::Result<(RunSummary, Capture)> {
    let mut rec = CaptureRecorder::default();
    let summary = run(resolved, urdf, seed, &mut rec, &|_| {}, &|| false)?;
    Ok((summary, rec.capture))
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
}
