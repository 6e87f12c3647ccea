//! `testbed-sim view`: a testbed recording (MCAP) as a rich Rerun recording (.rrd).
//!
//! The MCAP is read with the mcap crate and its CDR decoded by [`crate::sim::cdr::CdrReader`];
//! what Rerun gets, on the `sim_time` timeline:
//! - `world`: the soil bin frame (tilted by the bin's tilt about Y), the bin as a box;
//! - `world/links/<link>`: each URDF link's pose from `/tf`, with its visual primitives from the
//!   URDF attached to the recording;
//! - `world/foot_forces`: arrows at the foot base for the soil force (total) and Ho, Fd, Fa, Ff;
//! - `world/mocap`: the visible markers; `world/trench`: the plastic sinkage left along the rails;
//! - `plots/...`: forces, slip, sinkage, leg load and carriage speed.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{Context, bail};

use crate::sim::cdr::CdrReader;
use crate::sim::math::rotate;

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
}

fn f(v: [f64; 3]) -> [f32; 3] {
    [v[0] as f32, v[1] as f32, v[2] as f32]
}

/// Converts `mcap` into a Rerun recording at `rrd`.
pub fn mcap_to_rrd(mcap_path: &Path, rrd_path: &Path) -> anyhow::Result<ViewSummary> {
    let bytes = std::fs::read(mcap_path).with_context(|| format!("reading {}", mcap_path.display()))?;
    let summary = mcap::Summary::read(&bytes)
        .with_context(|| format!("{} is not a readable MCAP file", mcap_path.display()))?
        .with_context(|| format!("{} has no summary section", mcap_path.display()))?;
    if !summary
        .channels
        .values()
        .any(|c| c.topic == "/testbed/soil/contact")
    {
        bail!(
            "{} is not a testbed-sim recording (no /testbed/soil/contact channel)",
            mcap_path.display()
        );
    }

    // The URDF and the metadata travel in the file.
    let mut urdf_text = None;
    for a in &summary.attachment_indexes {
        if a.name == "testbed.urdf" {
            let att = mcap::read::attachment(&bytes, a)?;
            urdf_text = Some(String::from_utf8_lossy(&att.data).into_owned());
        }
    }
    let mut meta: BTreeMap<String, BTreeMap<String, String>> = BTreeMap::new();
    for m in &summary.metadata_indexes {
        let md = mcap::read::metadata(&bytes, m)?;
        meta.insert(md.name, md.metadata);
    }
    let num = |sec: &str, key: &str, default: f64| {
        meta.get(sec)
            .and_then(|m| m.get(key))
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(default)
    };

    let rec = rerun::RecordingStreamBuilder::new("testbed_sim")
        .save(rrd_path)
        .with_context(|| format!("creating {}", rrd_path.display()))?;

    // Static scene: the tilted bin frame, the bin, the link geometry.
    let tilt = num("run", "tilt_deg", 0.0).to_radians() as f32;
    rec.log_static(
        "world",
        &rerun::Transform3D::from_rotation(rerun::RotationAxisAngle::new(
            [0.0, 1.0, 0.0],
            rerun::Angle::from_radians(-tilt),
        )),
    )?;
    let (bl, bw, bd) = (
        num("run", "bin_length_m", 1.0),
        num("run", "bin_width_m", 0.3),
        num("run", "bin_depth_m", 0.15),
    );
    rec.log_static(
        "world/bin",
        &rerun::Boxes3D::from_centers_and_half_sizes(
            [[0.0, 0.0, -(bd / 2.0) as f32]],
            [[(bl / 2.0) as f32, (bw / 2.0) as f32, (bd / 2.0) as f32]],
        )
        .with_colors([rerun::Color::from_unmultiplied_rgba(194, 154, 108, 90)]),
    )?;
    let mut foot_base = [0.0f64; 3];
    if let Some(text) = &urdf_text {
        let robot = urdf_rs::read_from_string(text).context("the attached URDF")?;
        for link in &robot.links {
            for (k, v) in link.visual.iter().enumerate() {
                let o = v.origin.xyz.0;
                let path = format!("world/links/{}/visual{k}", link.name);
                match &v.geometry {
                    urdf_rs::Geometry::Box { size } => rec.log_static(
                        path,
                        &rerun::Boxes3D::from_centers_and_half_sizes(
                            [f(o)],
                            [[
                                (size.0[0] / 2.0) as f32,
                                (size.0[1] / 2.0) as f32,
                                (size.0[2] / 2.0) as f32,
                            ]],
                        ),
                    )?,
                    urdf_rs::Geometry::Cylinder { radius, length } => rec.log_static(
                        path,
                        &rerun::Cylinders3D::from_lengths_and_radii([*length as f32], [*radius as f32])
                            .with_centers([f(o)]),
                    )?,
                    _ => {}
                }
                if link.name == "foot"
                    && k == 0
                    && let urdf_rs::Geometry::Box { size } = &v.geometry
                {
                    foot_base = [o[0], o[1], o[2] - size.0[2] / 2.0];
                }
            }
        }
    }

    // The time-varying part.
    let mut messages = 0u64;
    let mut last_scene = f64::NEG_INFINITY;
    let mut foot_world = [0.0f64; 3];
    let mut trench: BTreeMap<i64, f64> = BTreeMap::new();
    let mut t_end = 0.0f64;
    for m in mcap::MessageStream::new(&bytes)? {
        let m = m?;
        messages += 1;
        let mut r = CdrReader::new(&m.data)?;
        let topic = m.channel.topic.as_str();
        let t = m.log_time as f64 * 1e-9;
        t_end = t_end.max(t);
        rec.set_duration_secs("sim_time", t);
        match topic {
            "/tf" => {
                let n = r.u32()?;
                let scene = t - last_scene >= SCENE_PERIOD - 1e-9;
                for _ in 0..n {
                    r.header()?;
                    let child = r.string()?;
                    let p = r.vec3()?;
                    let q = [r.f64()? as f32, r.f64()? as f32, r.f64()? as f32, r.f64()? as f32];
                    if child == "foot" {
                        // The foot base in the bin frame: the foot origin plus the rotated base offset.
                        let qv = rotate(q.map(f64::from), foot_base);
                        foot_world = [p[0] + qv[0], p[1] + qv[1], p[2] + qv[2]];
                    }
                    if scene {
                        rec.log(
                            format!("world/links/{child}"),
                            &rerun::Transform3D::from_translation_rotation(
                                f(p),
                                rerun::Quaternion::from_xyzw(q),
                            ),
                        )?;
                    }
                }
                if scene {
                    last_scene = t;
                }
            }
            "/testbed/soil/contact" => {
                r.header()?;
                let (sinkage, plastic, slip, _shear) = (r.f64()?, r.f64()?, r.f64()?, r.f64()?);
                let (normal, horizontal, ho, fd, fa, ff) =
                    (r.f64()?, r.f64()?, r.f64()?, r.f64()?, r.f64()?, r.f64()?);
                for (name, v) in [
                    ("ho", ho),
                    ("fd", fd),
                    ("fa", fa),
                    ("ff", ff),
                    ("horizontal", horizontal),
                    ("normal", normal),
                ] {
                    rec.log(format!("plots/soil_force_n/{name}"), &rerun::Scalars::single(v))?;
                }
                rec.log("plots/slip", &rerun::Scalars::single(slip))?;
                rec.log("plots/sinkage_mm", &rerun::Scalars::single(sinkage * 1e3))?;
                if plastic > 0.0 {
                    let cell = (foot_world[0] * 1e3).round() as i64;
                    let e = trench.entry(cell).or_insert(0.0);
                    *e = e.max(plastic);
                }
                if t - last_scene < 1e-9 {
                    let o = f(foot_world);
                    let s = ARROW_SCALE;
                    let dir = horizontal.signum();
                    let arrows = [
                        [(horizontal * s) as f32, 0.0, (normal * s) as f32],
                        [(dir * ho * s) as f32, 0.0, 0.0],
                        [(dir * fd * s) as f32, 0.0, 0.0],
                        [(dir * fa * s) as f32, 0.0, 0.0],
                        [(dir * ff * s) as f32, 0.0, 0.0],
                    ];
                    let origins = [
                        o,
                        [o[0], o[1], o[2] - 0.004],
                        [o[0], o[1], o[2] - 0.008],
                        [o[0], o[1], o[2] - 0.012],
                        [o[0], o[1], o[2] - 0.016],
                    ];
                    rec.log(
                        "world/foot_forces",
                        &rerun::Arrows3D::from_vectors(arrows)
                            .with_origins(origins)
                            .with_labels(["soil force", "Ho", "Fd", "Fa", "Ff"]),
                    )?;
                    let profile: Vec<[f32; 3]> = trench
                        .iter()
                        .map(|(c, d)| [*c as f32 * 1e-3, 0.0, -(*d as f32)])
                        .collect();
                    if profile.len() >= 2 {
                        rec.log("world/trench", &rerun::LineStrips3D::new([profile]))?;
                    }
                }
            }
            "/testbed/ft_sensor" => {
                r.header()?;
                let (force, torque) = (r.vec3()?, r.vec3()?);
                for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                    rec.log(
                        format!("plots/ft_force_n/{axis}"),
                        &rerun::Scalars::single(force[k]),
                    )?;
                    rec.log(
                        format!("plots/ft_torque_n_m/{axis}"),
                        &rerun::Scalars::single(torque[k]),
                    )?;
                }
            }
            "/testbed/leg/potentiometer" => {
                r.header()?;
                let (_c, load) = (r.f64()?, r.f64()?);
                rec.log("plots/leg_load_n", &rerun::Scalars::single(load))?;
            }
            "/testbed/carriage" => {
                r.header()?;
                let _mode = r.string()?;
                let (_x, v) = (r.f64()?, r.f64()?);
                rec.log("plots/carriage_speed_m_s", &rerun::Scalars::single(v))?;
            }
            "/testbed/mocap/markers" => {
                r.header()?;
                let n = r.u32()?;
                let mut pts = Vec::new();
                for _ in 0..n {
                    let _name = r.string()?;
                    let occluded = r.bool()?;
                    let p = r.vec3()?;
                    if !occluded {
                        pts.push(f(p));
                    }
                }
                rec.log("world/mocap", &rerun::Points3D::new(pts).with_radii([0.004f32]))?;
            }
            _ => {}
        }
    }
    rec.flush_blocking()?;
    Ok(ViewSummary {
        messages,
        duration_s: t_end,
    })
}
