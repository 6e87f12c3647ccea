//! A rover's recording (`testbed-sim rover run`) in Rerun, on the `sim_time` timeline:
//! - `world`: the bin frame (tilted by the run's tilt); `world/links/<link>`: each URDF link's
//!   pose from `/tf` with its visual primitives; `world/soil_surface`: the footprints;
//! - `world/foot_forces`: at each sole, the floor's force on it, green for a loaded foot in
//!   stance, orange for a loaded foot in swing (dragging through the soil), grey unloaded;
//!   `world/tether`: the tether's pull on the body;
//! - `plots/...`: the feet's X forces summed against the tether (and, on a slope, the tether
//!   plus m g sin θ, which is what they carry), each foot's X and normal force (with the equal
//!   share m g cos θ / n and LPTPT's stance share m g cos θ / n_stance) and sinkage, the body's
//!   slip, loaded feet and stability margin, body height, speed and attitude, and each joint's
//!   angle, laid out by a blueprint (the 3-D view and eleven plots, one unit each).
//!
//! The arrows are scaled to the vehicle: an equal load share m g cos θ / n is
//! [`SHARE_LENGTH`] long, whatever the rover's size.

use crate::sim::math::DVec3;
use crate::sim::msgs::rover::{self as m, topic};
use crate::sim::msgs::{self, topic as testbed_topic};
use crate::terramech::Gait;

use super::{RecordingFile, SCENE_PERIOD, f, log_link_poses, log_links, log_world, soil_surface};

/// Length of an arrow of one equal load share [m].
const SHARE_LENGTH: f64 = 0.05;

/// The rover's time-varying scene.
pub(super) struct RoverScene {
    /// When the links and the arrows were last drawn [s].
    last_poses: f64,
    last_feet: f64,
    /// The body's origin in the bin frame, from the latest `/tf` [m].
    body: Option<DVec3>,
    /// Metres of arrow per newton, from the first `/rover/feet`.
    arrow_scale: Option<f64>,
    /// The floor's tilt [rad] and the gait (metadata), for the slope's pull m g sin θ and
    /// LPTPT's stance share.
    tilt: f64,
    gait: Option<Gait>,
    /// m g sin θ [N], from the first `/rover/feet` (n × the share m g cos θ / n, × tan θ).
    slope_n: Option<f64>,
}

impl RoverScene {
    /// The layout and the static scene sent; nothing drawn yet.
    pub(super) fn start(
        rec: &rerun::RecordingStream,
        file: &RecordingFile,
        robot: Option<&urdf_rs::Robot>,
    ) -> anyhow::Result<RoverScene> {
        send_layout(rec)?;
        log_world(rec, file)?;
        log_links(rec, robot)?;
        Ok(RoverScene {
            last_poses: f64::NEG_INFINITY,
            last_feet: f64::NEG_INFINITY,
            body: None,
            arrow_scale: None,
            tilt: file.num("run", "tilt_deg", 0.0).to_radians(),
            gait: file
                .meta
                .get("rover")
                .and_then(|r| r.get("gait"))
                .and_then(|g| g.parse().ok()),
            slope_n: None,
        })
    }

    pub(super) fn message(
        &mut self,
        rec: &rerun::RecordingStream,
        topic: &str,
        t: f64,
        data: &[u8],
    ) -> anyhow::Result<()> {
        match topic {
            testbed_topic::TF => self.tf(rec, t, msgs::decode(data)?),
            topic::FEET => self.feet(rec, t, msgs::decode(data)?),
            topic::TETHER => self.tether(rec, msgs::decode(data)?),
            topic::STATUS => status(rec, msgs::decode(data)?),
            topic::JOINT_STATES => joints(rec, msgs::decode(data)?),
            topic::HEIGHT_FIELD => soil_surface(rec, msgs::decode(data)?),
            _ => Ok(()),
        }
    }

    /// The links, every [`SCENE_PERIOD`]; the body's origin for the tether's arrow.
    fn tf(&mut self, rec: &rerun::RecordingStream, t: f64, tf: msgs::TfMessage) -> anyhow::Result<()> {
        if let Some(base) = tf.transforms.iter().find(|x| x.child_frame_id == "base_link") {
            self.body = Some(base.transform.translation);
        }
        if t - self.last_poses >= SCENE_PERIOD - 1e-9 {
            self.last_poses = t;
            log_link_poses(rec, &tf)?;
        }
        Ok(())
    }

    /// Each foot's plots; the force arrows every [`SCENE_PERIOD`].
    fn feet(&mut self, rec: &rerun::RecordingStream, t: f64, m: m::RoverFeet) -> anyhow::Result<()> {
        let scale = *self
            .arrow_scale
            .get_or_insert(SHARE_LENGTH / m.equal_share_n.max(1e-9));
        let mut sum = 0.0;
        for foot in &m.feet {
            let name = foot.name;
            rec.log(
                format!("plots/feet/force_x_n/{name}"),
                &rerun::Scalars::single(foot.force_n.x),
            )?;
            rec.log(
                format!("plots/feet/normal_n/{name}"),
                &rerun::Scalars::single(foot.force_n.z),
            )?;
            rec.log(
                format!("plots/feet/sinkage_mm/{name}"),
                &rerun::Scalars::single(foot.sinkage_m * 1e3),
            )?;
            sum += foot.force_n.x;
        }
        rec.log("plots/drawbar_n/feet_sum", &rerun::Scalars::single(sum))?;
        let n = m.feet.len() as u32;
        let weight = m.equal_share_n * f64::from(n);
        self.slope_n.get_or_insert(weight * self.tilt.tan());
        rec.log(
            "plots/feet/normal_n/equal_share",
            &rerun::Scalars::single(m.equal_share_n),
        )?;
        if let Some(stance) = self.gait.map(|g| g.legs_in_stance(n)).filter(|&k| k > 0) {
            let share = weight / f64::from(stance);
            rec.log(
                "plots/feet/normal_n/lptpt_stance_share",
                &rerun::Scalars::single(share),
            )?;
        }
        if t - self.last_feet < SCENE_PERIOD - 1e-9 {
            return Ok(());
        }
        self.last_feet = t;
        let colour = |foot: &m::RoverFoot| match (foot.loaded, foot.planned_stance) {
            (true, true) => rerun::Color::from_rgb(60, 170, 60),
            (true, false) => rerun::Color::from_rgb(230, 140, 30),
            (false, _) => rerun::Color::from_rgb(150, 150, 150),
        };
        rec.log(
            "world/foot_forces",
            &rerun::Arrows3D::from_vectors(m.feet.iter().map(|x| f(x.force_n * scale)))
                .with_origins(m.feet.iter().map(|x| f(x.position_m)))
                .with_colors(m.feet.iter().map(colour))
                .with_labels(m.feet.iter().map(|x| x.name)),
        )?;
        Ok(())
    }

    /// The pull, plotted and drawn at the body's origin (along −X of the bin).
    fn tether(&mut self, rec: &rerun::RecordingStream, m: m::TetherLoadCell) -> anyhow::Result<()> {
        rec.log("plots/drawbar_n/tether", &rerun::Scalars::single(m.pull_n))?;
        // On a slope the feet carry the tether and the weight's component down it.
        if let Some(slope) = self.slope_n.filter(|s| *s != 0.0) {
            let total = m.pull_n + slope;
            rec.log(
                "plots/drawbar_n/tether_plus_slope",
                &rerun::Scalars::single(total),
            )?;
        }
        if let (Some(body), Some(scale)) = (self.body, self.arrow_scale) {
            rec.log(
                "world/tether",
                &rerun::Arrows3D::from_vectors([f(DVec3::new(-m.pull_n * scale, 0.0, 0.0))])
                    .with_origins([f(body)])
                    .with_labels([format!("tether {:.2} W", m.fraction_of_weight)]),
            )?;
        }
        Ok(())
    }
}

/// The body and the gait.
fn status(rec: &rerun::RecordingStream, m: m::RoverStatus) -> anyhow::Result<()> {
    let v = m.body_velocity_m_s;
    for (path, value) in [
        ("plots/slip", m.slip),
        ("plots/loaded_feet", f64::from(m.loaded_feet)),
        ("plots/stability_margin_mm", m.stability_margin_m * 1e3),
        ("plots/body/height_mm", m.body_height_m * 1e3),
        ("plots/body/speed_x_mm_s", v.x * 1e3),
        ("plots/body/speed_y_mm_s", v.y * 1e3),
        ("plots/body/pitch_deg", m.pitch_rad.to_degrees()),
        ("plots/body/roll_deg", m.roll_rad.to_degrees()),
    ] {
        // Slip is NaN while standing: no point rather than a gap-filling zero.
        if value.is_finite() {
            rec.log(path, &rerun::Scalars::single(value))?;
        }
    }
    Ok(())
}

/// Each joint's angle [rad].
fn joints(rec: &rerun::RecordingStream, m: m::JointState) -> anyhow::Result<()> {
    for (name, q) in m.name.iter().zip(&m.position) {
        rec.log(format!("plots/joints_rad/{name}"), &rerun::Scalars::single(*q))?;
    }
    Ok(())
}

/// The rover's layout: the 3-D view; beside it the drawbar (the feet's X force summed against
/// the tether, and on a slope the tether plus m g sin θ), each foot's X force, normal force
/// (the equal share and LPTPT's stance share) and sinkage; then the slip, loaded feet,
/// stability margin, the body's height, speed and attitude, and the joints, one unit a plot.
fn send_layout(rec: &rerun::RecordingStream) -> anyhow::Result<()> {
    use rerun::blueprint::{
        Blueprint, BlueprintActivation, Horizontal, Spatial3DView, TimeSeriesView, Vertical,
    };
    let plot =
        |title: &str, contents: &[&str]| TimeSeriesView::new(title).with_contents(contents.to_vec()).into();
    let feet = Vertical::new([
        plot(
            "the feet's X force summed; the tether (+ m g sin θ on a slope) [N]",
            &["plots/drawbar_n/**"],
        ),
        plot("each foot's X force [N]", &["plots/feet/force_x_n/**"]),
        plot(
            "each foot's normal force; m g cos θ / n and / n_stance [N]",
            &["plots/feet/normal_n/**"],
        ),
        plot("each foot's sinkage [mm]", &["plots/feet/sinkage_mm/**"]),
    ]);
    let body = Vertical::new([
        plot("slip 1 − v / v*", &["plots/slip"]),
        plot("loaded feet", &["plots/loaded_feet"]),
        plot("static stability margin [mm]", &["plots/stability_margin_mm"]),
        plot("body height [mm]", &["plots/body/height_mm"]),
        plot(
            "body speed [mm/s]",
            &["plots/body/speed_x_mm_s", "plots/body/speed_y_mm_s"],
        ),
        plot(
            "body pitch and roll [deg]",
            &["plots/body/pitch_deg", "plots/body/roll_deg"],
        ),
        plot("joint angles [rad]", &["plots/joints_rad/**"]),
    ]);
    let world = Spatial3DView::new("rover").with_origin("world");
    let layout =
        Horizontal::new([world.into(), feet.into(), body.into()]).with_column_shares([2.0, 1.0, 1.0]);
    let activation = BlueprintActivation {
        make_active: true,
        make_default: true,
    };
    Ok(Blueprint::new(layout)
        .with_auto_views(false)
        .send(rec, activation)?)
}
