//! `testbed-sim view`: a testbed or rover recording (MCAP) as a rich Rerun recording (.rrd).
//!
//! A rover's recording (`testbed-sim rover run`, told by its `rover` metadata) has a layout of
//! its own ([`rover`]). A testbed's:
//!
//! The MCAP is read with the mcap crate and its messages decoded by [`crate::sim::msgs`];
//! what Rerun gets, on the `sim_time` timeline:
//! - `world`: the soil bin frame (tilted by the bin's tilt about Y), the bin as a box;
//! - `world/links/<link>`: each URDF link's pose from `/tf`, with its visual primitives from the
//!   URDF attached to the recording;
//! - `world/foot_forces`: arrows at the foot base for the soil force (total) and Ho, Fd, Fa, Ff;
//! - `world/mocap`: the visible markers; `world/soil_surface`: the footprints, one point per
//!   deformed node of the soil's height field, coloured by depth;
//! - `plots/...`: forces, slip, sinkage, leg load, carriage speed and the load cell, and with
//!   an `[estimator]` the on-line estimate over the simulated soil's value with its ±1σ band
//!   and the live GO/NO-GO, laid out by a blueprint (one large 3-D view and four plots).

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Context;

use crate::sim::math::DVec3;
use crate::sim::msgs::{self, topic};
use crate::sim::replay::Replay;
use crate::sim::testbed::{foot_base_offset, names};

mod rover;

/// Arrow length per newton of force [m/N].
const ARROW_SCALE: f64 = 0.05;
/// 3-D scene updates every this many simulated seconds (time series get every sample).
const SCENE_PERIOD: f64 = 0.01;

/// What the conversion wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewSummary {
    /// Messages read from the MCAP.
    pub messages: u64,
    /// Simulated span [s].
    pub duration_s: f64,
    /// For a truncated recording, what was recovered and why it ends.
    pub recovered: Option<String>,
}

fn f(v: DVec3) -> [f32; 3] {
    v.as_vec3().to_array()
}

/// What a recording carries besides its messages.
struct RecordingFile {
    /// The URDF attached to it, if any (`testbed.urdf`, or a rover's `<vehicle>.urdf`).
    urdf: Option<String>,
    /// Metadata name → key/value pairs.
    meta: BTreeMap<String, BTreeMap<String, String>>,
}

impl RecordingFile {
    fn of(replay: &Replay) -> RecordingFile {
        let meta = replay.metadata.clone();
        let urdf = match meta.get("rover").and_then(|r| r.get("vehicle")) {
            Some(vehicle) => replay.attachment_text(&format!("{vehicle}.urdf")),
            None => replay.attachment_text("testbed.urdf"),
        };
        RecordingFile { urdf, meta }
    }

    /// A rover's recording (its `rover` metadata, written by `rover run`).
    fn is_rover(&self) -> bool {
        self.meta.contains_key("rover")
    }

    /// A numeric metadata value, or `default`.
    fn num(&self, section: &str, key: &str, default: f64) -> f64 {
        self.meta
            .get(section)
            .and_then(|m| m.get(key))
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(default)
    }
}

/// The default layout, sent as a Rerun blueprint: one large 3-D view; beside it Ho, Fd, Fa,
/// Ff and their sum in one plot, slip and sinkage in another, carriage speed and the load cell
/// in a third; the on-line estimate in a fourth only when the run recorded one.
fn send_layout(rec: &rerun::RecordingStream, estimate: bool) -> anyhow::Result<()> {
    use rerun::blueprint::{
        Blueprint, BlueprintActivation, Horizontal, Spatial3DView, TimeSeriesView, Vertical,
    };
    let forces = ["ho", "fd", "fa", "ff", "horizontal"].map(|c| format!("plots/soil_force_n/{c}"));
    let mut plots = vec![
        TimeSeriesView::new("soil forces along the rails [N]")
            .with_contents(forces)
            .into(),
        TimeSeriesView::new("slip and sinkage [mm]")
            .with_contents(["plots/slip", "plots/sinkage_mm"])
            .into(),
        TimeSeriesView::new("carriage speed [m/s] and load cell [N]")
            .with_contents(["plots/carriage_speed_m_s", "plots/load_cell_n/**"])
            .into(),
    ];
    if estimate {
        plots.push(
            TimeSeriesView::new("on-line estimate / truth, ±1σ")
                .with_contents(["plots/estimate_over_truth/**"])
                .into(),
        );
    }
    let plots = Vertical::new(plots);
    let world = Spatial3DView::new("testbed").with_origin("world");
    let layout = Horizontal::new([world.into(), plots.into()]).with_column_shares([2.0, 1.0]);
    let activation = BlueprintActivation {
        make_active: true,
        make_default: true,
    };
    Ok(Blueprint::new(layout)
        .with_auto_views(false)
        .send(rec, activation)?)
}

/// Converts `mcap` (finished, or truncated by a killed run) into a Rerun recording at `rrd`.
pub fn mcap_to_rrd(mcap_path: &Path, rrd_path: &Path) -> anyhow::Result<ViewSummary> {
    let bytes = std::fs::read(mcap_path).with_context(|| format!("reading {}", mcap_path.display()))?;
    let replay = Replay::read(&bytes, mcap_path)?;
    let partial = crate::output::partial_path(rrd_path);
    let (messages, t_end) = crate::output::write_via(&partial, rrd_path, || write_rrd(&replay, &partial))?;
    Ok(ViewSummary {
        messages,
        duration_s: t_end,
        recovered: replay.recovered_note(),
    })
}

/// The Rerun recording of `replay`, written to `partial`: (messages, last time [s]).
fn write_rrd(replay: &Replay, partial: &Path) -> anyhow::Result<(u64, f64)> {
    let file = RecordingFile::of(replay);
    let rec = rerun::RecordingStreamBuilder::new("testbed_sim")
        .save(partial)
        .with_context(|| format!("creating {}", partial.display()))?;
    let robot = match &file.urdf {
        Some(text) => Some(urdf_rs::read_from_string(text).context("the attached URDF")?),
        None => None,
    };
    if file.is_rover() {
        let mut scene = rover::RoverScene::start(&rec, &file, robot.as_ref())?;
        return send_messages(rec, replay, |rec, topic, t, data| {
            scene.message(rec, topic, t, data)
        });
    }
    send_layout(&rec, replay.topics.contains(topic::ESTIMATE))?;
    log_static_scene(&rec, &file, robot.as_ref())?;
    let mut scene = Scene {
        foot_base: robot.as_ref().map_or(DVec3::ZERO, foot_base_offset),
        last_scene: f64::NEG_INFINITY,
        foot_world: DVec3::ZERO,
        forces: None,
        truth: Truth::of(&file),
    };
    send_messages(rec, replay, |rec, topic, t, data| {
        scene.message(rec, topic, t, data)
    })
}

/// Every message of `replay` through `scene`, on the `sim_time` timeline; the stream flushed
/// and closed: (messages, last time [s]).
fn send_messages(
    rec: rerun::RecordingStream,
    replay: &Replay,
    mut scene: impl FnMut(&rerun::RecordingStream, &str, f64, &[u8]) -> anyhow::Result<()>,
) -> anyhow::Result<(u64, f64)> {
    let (mut messages, mut t_end) = (0u64, 0.0f64);
    for m in replay.messages() {
        let m = m?;
        messages += 1;
        let t = m.log_time as f64 * 1e-9;
        t_end = t_end.max(t);
        rec.set_duration_secs("sim_time", t);
        scene(&rec, m.channel.topic.as_str(), t, &m.data)
            .with_context(|| format!("a {} message at t = {t:.4} s", m.channel.topic))?;
    }
    rec.flush_blocking()?;
    drop(rec);
    Ok((messages, t_end))
}

/// The bin frame, tilted by the run's `tilt_deg` about Y.
fn log_world(rec: &rerun::RecordingStream, file: &RecordingFile) -> anyhow::Result<()> {
    let tilt = file.num("run", "tilt_deg", 0.0).to_radians() as f32;
    rec.log_static(
        "world",
        &rerun::Transform3D::from_rotation(rerun::RotationAxisAngle::new(
            [0.0, 1.0, 0.0],
            rerun::Angle::from_radians(-tilt),
        )),
    )?;
    Ok(())
}

/// The tilted bin frame, the bin, and each URDF link's visual primitives.
fn log_static_scene(
    rec: &rerun::RecordingStream,
    file: &RecordingFile,
    robot: Option<&urdf_rs::Robot>,
) -> anyhow::Result<()> {
    log_world(rec, file)?;
    let (bl, bw, bd) = (
        file.num("run", "bin_length_m", 1.0),
        file.num("run", "bin_width_m", 0.3),
        file.num("run", "bin_depth_m", 0.15),
    );
    rec.log_static(
        "world/bin",
        &rerun::Boxes3D::from_centers_and_half_sizes(
            [[0.0, 0.0, -(bd / 2.0) as f32]],
            [[(bl / 2.0) as f32, (bw / 2.0) as f32, (bd / 2.0) as f32]],
        )
        .with_colors([rerun::Color::from_unmultiplied_rgba(194, 154, 108, 90)]),
    )?;
    log_links(rec, robot)
}

/// Each URDF link's visual boxes and cylinders, static, under `world/links/<link>`, at their
/// origin's position and roll-pitch-yaw (a rover's rods are cylinders turned onto X).
fn log_links(rec: &rerun::RecordingStream, robot: Option<&urdf_rs::Robot>) -> anyhow::Result<()> {
    for link in robot.iter().flat_map(|r| &r.links) {
        for (k, v) in link.visual.iter().enumerate() {
            let o = DVec3::from_array(v.origin.xyz.0);
            let q = rerun::Quaternion::from_xyzw(urdf_rotation(v.origin.rpy.0).as_quat().to_array());
            let path = format!("world/links/{}/visual{k}", link.name);
            match &v.geometry {
                urdf_rs::Geometry::Box { size } => rec.log_static(
                    path,
                    &rerun::Boxes3D::from_centers_and_half_sizes(
                        [f(o)],
                        [f(DVec3::from_array(size.0) / 2.0)],
                    )
                    .with_quaternions([q]),
                )?,
                urdf_rs::Geometry::Cylinder { radius, length } => rec.log_static(
                    path,
                    &rerun::Cylinders3D::from_lengths_and_radii([*length as f32], [*radius as f32])
                        .with_centers([f(o)])
                        .with_quaternions([q]),
                )?,
                _ => {}
            }
        }
    }
    Ok(())
}

/// URDF's fixed-axis roll, pitch, yaw as a rotation: Rz(yaw) Ry(pitch) Rx(roll).
fn urdf_rotation([roll, pitch, yaw]: [f64; 3]) -> crate::sim::math::DQuat {
    use crate::sim::math::DQuat;
    DQuat::from_rotation_z(yaw) * DQuat::from_rotation_y(pitch) * DQuat::from_rotation_x(roll)
}

/// The time-varying part of the scene, one function per topic.
struct Scene {
    /// The foot base in the foot link's frame [m].
    foot_base: DVec3,
    /// When the 3-D scene was last updated [s].
    last_scene: f64,
    /// The foot base in the bin frame, from the latest /tf [m].
    foot_world: DVec3,
    /// The latest soil forces [N]: horizontal, normal, Ho, Fd, Fa, Ff. A step records its soil
    /// contact before its poses, so the arrows are drawn with the poses of the same step.
    forces: Option<[f64; 6]>,
    /// The simulated soil from the metadata (what the on-line estimate is plotted against).
    truth: Option<Truth>,
}

/// The simulated soil's k_c, k_φ, n, c [Pa] and φ [deg], from the recording's metadata.
struct Truth {
    kc: f64,
    kphi: f64,
    n: f64,
    cohesion: f64,
    phi_deg: f64,
}

impl Truth {
    fn of(file: &RecordingFile) -> Option<Truth> {
        let get = |k: &str| file.num("soil", k, f64::NAN);
        let t = Truth {
            kc: get("kc"),
            kphi: get("kphi"),
            n: get("n"),
            cohesion: get("cohesion_pa"),
            phi_deg: get("friction_angle_deg"),
        };
        [t.kc, t.kphi, t.n, t.cohesion, t.phi_deg]
            .iter()
            .all(|v| v.is_finite())
            .then_some(t)
    }

    /// The true value of the estimate's parameter `name` (`k_eq` at b, `tau_max_pa` at σ_ref).
    fn value(&self, name: &str, b: f64, sigma_ref: f64) -> Option<f64> {
        match name {
            "k_eq" => Some(self.kc / b + self.kphi),
            "n" => Some(self.n),
            "tau_max_pa" => Some(self.cohesion + sigma_ref * self.phi_deg.to_radians().tan()),
            _ => None,
        }
    }
}

/// The on-line estimate: each parameter over its true value, with its ±1σ band (1 is the
/// truth), the available and required thrust, and the verdict as text.
fn estimate(
    rec: &rerun::RecordingStream,
    truth: Option<&Truth>,
    m: msgs::SoilEstimate,
) -> anyhow::Result<()> {
    for ((name, &v), &sd) in m.names.iter().zip(&m.values).zip(&m.sigmas) {
        let scale = truth
            .and_then(|t| t.value(name, m.bekker_b_m, m.sigma_ref_pa))
            .unwrap_or(1.0);
        let path = format!("plots/estimate_over_truth/{name}");
        rec.log(path.clone(), &rerun::Scalars::single(v / scale))?;
        rec.log(
            format!("{path}/plus_sigma"),
            &rerun::Scalars::single((v + sd) / scale),
        )?;
        rec.log(
            format!("{path}/minus_sigma"),
            &rerun::Scalars::single((v - sd) / scale),
        )?;
    }
    rec.log("plots/estimate_over_truth/truth", &rerun::Scalars::single(1.0))?;
    rec.log(
        "plots/go_no_go_n/available",
        &rerun::Scalars::single(m.available_n),
    )?;
    rec.log(
        "plots/go_no_go_n/available_low",
        &rerun::Scalars::single(m.available_low_n),
    )?;
    rec.log(
        "plots/go_no_go_n/available_high",
        &rerun::Scalars::single(m.available_high_n),
    )?;
    rec.log("plots/go_no_go_n/required", &rerun::Scalars::single(m.required_n))?;
    let text = format!(
        "{}: {} on {:.1} deg, available {:.3} N (95 %: {:.3} to {:.3} N), required {:.3} N",
        m.verdict, m.vehicle, m.slope_deg, m.available_n, m.available_low_n, m.available_high_n, m.required_n
    );
    Ok(rec.log("plots/go_no_go", &rerun::TextLog::new(text))?)
}

impl Scene {
    fn message(
        &mut self,
        rec: &rerun::RecordingStream,
        topic: &str,
        t: f64,
        data: &[u8],
    ) -> anyhow::Result<()> {
        match topic {
            topic::TF => self.tf(rec, t, msgs::decode(data)?),
            topic::SOIL_CONTACT => self.soil_contact(rec, msgs::decode(data)?),
            topic::FT_SENSOR => ft_sensor(rec, msgs::decode(data)?),
            topic::POTENTIOMETER => {
                let m: msgs::Potentiometer = msgs::decode(data)?;
                Ok(rec.log("plots/leg_load_n", &rerun::Scalars::single(m.load_n))?)
            }
            topic::CARRIAGE => {
                let m: msgs::Carriage = msgs::decode(data)?;
                Ok(rec.log(
                    "plots/carriage_speed_m_s",
                    &rerun::Scalars::single(m.velocity_m_s),
                )?)
            }
            topic::MOCAP => mocap(rec, msgs::decode(data)?),
            topic::SOIL_HEIGHT_FIELD => soil_surface(rec, msgs::decode(data)?),
            topic::ESTIMATE => estimate(rec, self.truth.as_ref(), msgs::decode(data)?),
            topic::LOAD_CELL => {
                let m: msgs::LoadCell = msgs::decode(data)?;
                rec.log("plots/load_cell_n/tow", &rerun::Scalars::single(m.tow_force_n))?;
                Ok(rec.log(
                    "plots/load_cell_n/bearing",
                    &rerun::Scalars::single(m.bearing_friction_n),
                )?)
            }
            _ => Ok(()),
        }
    }

    /// Link poses, every [`SCENE_PERIOD`]; the foot base for the force arrows.
    fn tf(&mut self, rec: &rerun::RecordingStream, t: f64, m: msgs::TfMessage) -> anyhow::Result<()> {
        if let Some(tf) = m.transforms.iter().find(|tf| tf.child_frame_id == names::FOOT) {
            let (p, q) = (tf.transform.translation, tf.transform.rotation);
            self.foot_world = p + q * self.foot_base;
        }
        if t - self.last_scene >= SCENE_PERIOD - 1e-9 {
            log_link_poses(rec, &m)?;
            self.last_scene = t;
            self.draw_forces(rec)?;
        }
        Ok(())
    }

    /// Force plots; the forces kept for the arrows.
    fn soil_contact(&mut self, rec: &rerun::RecordingStream, c: msgs::SoilContact) -> anyhow::Result<()> {
        for (name, v) in [
            ("ho", c.shear_ho_n),
            ("fd", c.draught_fd_n),
            ("fa", c.active_fa_n),
            ("ff", c.friction_ff_n),
            ("horizontal", c.horizontal_n),
            ("normal", c.normal_n),
        ] {
            rec.log(format!("plots/soil_force_n/{name}"), &rerun::Scalars::single(v))?;
        }
        rec.log("plots/slip", &rerun::Scalars::single(c.slip))?;
        rec.log("plots/sinkage_mm", &rerun::Scalars::single(c.sinkage_m * 1e3))?;
        self.forces = Some([
            c.horizontal_n,
            c.normal_n,
            c.shear_ho_n,
            c.draught_fd_n,
            c.active_fa_n,
            c.friction_ff_n,
        ]);
        Ok(())
    }

    /// The force arrows at the foot base.
    fn draw_forces(&self, rec: &rerun::RecordingStream) -> anyhow::Result<()> {
        let Some([horizontal, normal, ho, fd, fa, ff]) = self.forces else {
            return Ok(());
        };
        let (o, s, dir) = (f(self.foot_world), ARROW_SCALE, horizontal.signum());
        let along = |v: f64| [(dir * v * s) as f32, 0.0, 0.0];
        let arrows = [
            [(horizontal * s) as f32, 0.0, (normal * s) as f32],
            along(ho),
            along(fd),
            along(fa),
            along(ff),
        ];
        // The components stacked 4 mm apart below the total, so that they do not overlap.
        let origins: [[f32; 3]; 5] = std::array::from_fn(|k| [o[0], o[1], o[2] - 0.004 * k as f32]);
        rec.log(
            "world/foot_forces",
            &rerun::Arrows3D::from_vectors(arrows)
                .with_origins(origins)
                .with_labels(["soil force", "Ho", "Fd", "Fa", "Ff"]),
        )?;
        Ok(())
    }
}

/// Each link's pose in the bin frame, as `/tf` gives it, on `world/links/<link>`.
fn log_link_poses(rec: &rerun::RecordingStream, m: &msgs::TfMessage) -> anyhow::Result<()> {
    for tf in &m.transforms {
        let (p, q) = (tf.transform.translation, tf.transform.rotation);
        let q = q.as_quat().to_array();
        rec.log(
            format!("world/links/{}", tf.child_frame_id),
            &rerun::Transform3D::from_translation_rotation(f(p), rerun::Quaternion::from_xyzw(q)),
        )?;
    }
    Ok(())
}

/// Depth at which the footprint colour saturates [m].
const DEPTH_SCALE: f64 = 0.02;

/// The footprints: each deformed node as a point of the node spacing's size, from the soil's
/// colour at the surface to dark at [`DEPTH_SCALE`] and below.
fn soil_surface(rec: &rerun::RecordingStream, m: msgs::SoilHeightField) -> anyhow::Result<()> {
    let shade = |z: f64| {
        let s = 1.0 - 0.7 * (-z / DEPTH_SCALE).clamp(0.0, 1.0);
        let c = |v: f64| (v * s) as u8;
        rerun::Color::from_rgb(c(194.0), c(154.0), c(108.0))
    };
    let points = m.nodes_m.iter().map(|&p| f(p));
    rec.log(
        "world/soil_surface",
        &rerun::Points3D::new(points)
            .with_radii([(0.5 * m.node_spacing_m) as f32])
            .with_colors(m.nodes_m.iter().map(|p| shade(p.z))),
    )?;
    Ok(())
}

fn ft_sensor(rec: &rerun::RecordingStream, m: msgs::WrenchStamped) -> anyhow::Result<()> {
    for (k, axis) in ["x", "y", "z"].iter().enumerate() {
        rec.log(
            format!("plots/ft_force_n/{axis}"),
            &rerun::Scalars::single(m.wrench.force[k]),
        )?;
        rec.log(
            format!("plots/ft_torque_n_m/{axis}"),
            &rerun::Scalars::single(m.wrench.torque[k]),
        )?;
    }
    Ok(())
}

fn mocap(rec: &rerun::RecordingStream, m: msgs::MocapMarkers) -> anyhow::Result<()> {
    let pts: Vec<[f32; 3]> = m
        .markers
        .iter()
        .filter(|k| !k.occluded)
        .map(|k| f(k.position_m))
        .collect();
    Ok(rec.log("world/mocap", &rerun::Points3D::new(pts).with_radii([0.004f32]))?)
}

#[cfg(test)]
mod tests {
    use crate::sim::math::{DQuat, DVec3};
    use crate::sim::rover::urdf::rpy;
    use crate::viewer::urdf_rotation;

    // A rover's rod is a cylinder (along Z) turned by rpy = (0, π/2, 0): drawn along +X.
    #[test]
    fn a_rods_rpy_turns_the_cylinder_onto_x() {
        let axis = urdf_rotation([0.0, std::f64::consts::FRAC_PI_2, 0.0]) * DVec3::Z;
        assert!((axis - DVec3::X).length() < 1e-12, "{axis}");
    }

    // The viewer's reading of rpy inverts the URDF writer's (`rover::urdf::rpy`), so a rotated
    // visual is drawn as it was written; a swapped order (Rx Ry Rz) fails this.
    #[test]
    fn the_viewers_rpy_inverts_the_urdf_writers() {
        for q in [
            DQuat::from_rotation_z(0.7) * DQuat::from_rotation_y(-0.4) * DQuat::from_rotation_x(1.1),
            DQuat::from_axis_angle(DVec3::new(1.0, 2.0, -0.5).normalize(), 0.9),
        ] {
            let back = urdf_rotation(rpy(q));
            // |q·q'| = cos(angle / 2): 1 − 1e-12 is a turn of 3 µrad (acos loses digits there).
            assert!(1.0 - back.dot(q).abs() < 1e-12, "{q} -> {back}");
        }
    }
}
