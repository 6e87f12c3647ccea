//! The step's messages, built from the testbed and the readings and handed to the recorder,
//! and the recording's metadata.

use std::collections::BTreeMap;

use crate::sim::cdr::Cdr;
use crate::sim::math::DVec3;
use crate::sim::msgs::{self, Header, Message, SOIL_BIN_FRAME};
use crate::sim::record::Recorder;
use crate::sim::scenario::ResolvedScenario;
use crate::sim::sensors::Readings;
use crate::sim::soil_contact::HeightField;
use crate::sim::testbed::{SoilWrench, Testbed, names};

/// Builds each step's messages from the readings and hands them to the recorder, in one
/// reused buffer (each is recorded before the next is built).
#[derive(Default)]
pub(super) struct Publisher {
    pub(super) buf: Cdr,
}

impl Publisher {
    fn send<'a, M: Message<'a>>(&mut self, rec: &mut dyn Recorder, t: f64, msg: &M) -> anyhow::Result<()> {
        rec.record(M::TOPIC, t, msgs::encode(msg, &mut self.buf))
    }

    pub(super) fn step(
        &mut self,
        rec: &mut dyn Recorder,
        tb: &Testbed,
        w: &SoilWrench,
        r: &Readings,
    ) -> anyhow::Result<()> {
        let t = tb.time;
        let header = |frame| Header::new(t, frame);
        self.sensors(rec, tb, r)?;
        let msg = msgs::Carriage {
            header: header(SOIL_BIN_FRAME),
            mode: tb.carriage_mode().name(),
            position_m: tb.carriage_position(),
            velocity_m_s: tb.carriage_velocity(),
            encoder_position_m: r.encoder,
        };
        self.send(rec, t, &msg)?;
        self.send(rec, t, &soil_contact_msg(header(names::FOOT), tb, w))?;
        let every = (HEIGHT_FIELD_PERIOD / tb.config().dt).round().max(1.0) as u64;
        if tb.steps % every == 0 {
            self.send(
                rec,
                t,
                &height_field_msg(header(SOIL_BIN_FRAME), &tb.soil_state.field),
            )?;
        }
        if r.tf_due {
            let transforms = tb.link_poses().map(|(n, (p, q))| msgs::TransformStamped {
                header: header(SOIL_BIN_FRAME),
                child_frame_id: n,
                transform: msgs::Transform {
                    translation: p,
                    rotation: q,
                },
            });
            let msg = msgs::TfMessage {
                transforms: transforms.collect(),
            };
            self.send(rec, t, &msg)?;
        }
        Ok(())
    }

    /// The sensors' messages of the readings `r` taken now.
    fn sensors(&mut self, rec: &mut dyn Recorder, tb: &Testbed, r: &Readings) -> anyhow::Result<()> {
        let t = tb.time;
        let header = |frame| Header::new(t, frame);
        if let Some(markers) = &r.mocap {
            let markers = markers.iter().map(|m| msgs::MocapMarker {
                name: m.name,
                occluded: m.position.is_none(),
                position_m: m.position.unwrap_or(DVec3::NAN),
            });
            let msg = msgs::MocapMarkers {
                header: header(SOIL_BIN_FRAME),
                markers: markers.collect(),
            };
            self.send(rec, t, &msg)?;
        }
        if let Some((force, torque)) = r.ft {
            let wrench = msgs::Wrench { force, torque };
            let msg = msgs::WrenchStamped {
                header: header(names::FT_SENSOR),
                wrench,
            };
            self.send(rec, t, &msg)?;
        }
        if let Some(c) = r.pot_compression {
            let spring = tb.config().spring;
            let msg = msgs::Potentiometer {
                header: header(names::LOWER_LEG),
                compression_m: c,
                load_n: spring.preload + spring.stiffness * c,
                setpoint_n: spring.load_setpoint.unwrap_or(f64::NAN),
            };
            self.send(rec, t, &msg)?;
        }
        if let Some(tow) = r.load_cell {
            let msg = msgs::LoadCell {
                header: header(SOIL_BIN_FRAME),
                tow_force_n: tow,
                bearing_friction_n: tb.load_cell().bearing,
            };
            self.send(rec, t, &msg)?;
        }
        Ok(())
    }
}

/// Simulated time between height-field messages [s]: footprints change at a stroke's pace.
pub const HEIGHT_FIELD_PERIOD: f64 = 0.1;

/// The nodes off the undisturbed surface (footprints and piles), sorted by position (the field's storage order is
/// a hash map's, and a recording must not depend on it).
pub fn height_field_msg<'a>(header: Header<'a>, field: &HeightField) -> msgs::SoilHeightField<'a> {
    let mut nodes: Vec<DVec3> = field
        .nodes()
        .filter(|(_, _, n)| n.plastic > 0.0 || n.pile != 0.0)
        .map(|(x, y, n)| DVec3::new(x, y, n.surface()))
        .collect();
    nodes.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    msgs::SoilHeightField {
        header,
        node_spacing_m: field.spacing(),
        nodes_m: nodes,
    }
}

fn soil_contact_msg<'a>(header: Header<'a>, tb: &Testbed, w: &SoilWrench) -> msgs::SoilContact<'a> {
    let c = &w.contact;
    // The rig's foot: the first (a run without soil has no foot on it, and zero totals).
    let totals = tb
        .soil_state
        .feet
        .first()
        .map_or_else(Default::default, |f| f.totals);
    msgs::SoilContact {
        header,
        sinkage_m: c.sinkage,
        plastic_sinkage_m: c.plastic_sinkage,
        slip: w.slip,
        shear_displacement_m: c.stance_shear_displacement,
        normal_n: c.normal(),
        horizontal_n: c.horizontal(),
        shear_ho_n: c.shear_ho,
        draught_fd_n: c.draught_fd,
        active_fa_n: c.active_fa,
        friction_ff_n: c.friction_ff,
        rake_rad: c.rake,
        face_depth_m: c.face_depth,
        pressure_centre_x_m: c.pressure_centre_x,
        contact_area_m2: c.contact_area,
        moment_y_n_m: c.moment.y,
        elastic_energy_j: c.elastic_energy,
        work_j: totals.work,
        dissipation_j: totals.dissipation,
        slack_j: totals.slack,
        sole_normal_n: c.sole_normal,
        sole_position_m: w.point,
        sole_orientation: w.rotation,
    }
}

/// Metadata for the recording: the soil, foot and run parameters.
pub fn metadata(resolved: &ResolvedScenario, seed: u64) -> BTreeMap<String, BTreeMap<String, String>> {
    let mut m = BTreeMap::new();
    let c = &resolved.contact;
    let soil = &c.soil;
    let pairs = |v: &[(&str, String)]| {
        v.iter()
            .map(|(k, x)| (k.to_string(), x.clone()))
            .collect::<BTreeMap<_, _>>()
    };
    m.insert(
        "run".into(),
        pairs(&[
            (
                "tool",
                concat!("testbed-sim ", env!("CARGO_PKG_VERSION")).to_string(),
            ),
            ("scenario", resolved.scenario.name.clone()),
            ("seed", seed.to_string()),
            ("dt_s", resolved.scenario.dt_s.to_string()),
            ("gravity_m_s2", c.gravity.to_string()),
            ("tilt_deg", resolved.scenario.soil.tilt_deg.to_string()),
            ("bin_length_m", resolved.scenario.soil.bin_length_m.to_string()),
            ("bin_width_m", resolved.scenario.soil.bin_width_m.to_string()),
            ("bin_depth_m", resolved.scenario.soil.bin_depth_m.to_string()),
        ]),
    );
    m.insert("soil".into(), soil_metadata(&resolved.soil_id, soil));
    let f = &c.leg.foot;
    m.insert(
        "foot".into(),
        pairs(&[
            ("vehicle", resolved.vehicle_id.clone().unwrap_or_default()),
            ("shape", f.name().to_string()),
            ("length_m", f.length().to_string()),
            ("width_m", f.width().to_string()),
            ("area_m2", f.area().to_string()),
            ("leg_width_m", c.leg.leg_width.to_string()),
            ("stepping_angle_deg", c.stepping_angle.to_degrees().to_string()),
        ]),
    );
    m
}

/// The soil's parameters as recording metadata (`.ci/check_recording.py` reads them).
pub fn soil_metadata(id: &str, soil: &crate::terramech::Soil) -> BTreeMap<String, String> {
    let pairs = |v: &[(&str, String)]| {
        v.iter()
            .map(|(k, x)| (k.to_string(), x.clone()))
            .collect::<BTreeMap<_, _>>()
    };
    pairs(&[
        ("id", id.to_string()),
        ("cohesion_pa", soil.cohesion.to_string()),
        ("friction_angle_deg", soil.friction_angle.to_degrees().to_string()),
        ("bulk_density_kg_m3", soil.bulk_density.to_string()),
        ("kc", soil.k_c.to_string()),
        ("kphi", soil.k_phi.to_string()),
        ("n", soil.n.to_string()),
        ("shear_modulus_k_m", soil.shear_modulus_ref.to_string()),
        ("k_ref_plate_area_m2", soil.shear_ref_area.to_string()),
        (
            "soil_tool_friction_deg",
            soil.soil_tool_friction.to_degrees().to_string(),
        ),
        ("adhesion_pa", soil.adhesion.to_string()),
    ])
}
