//! One scenario run: build the testbed, settle the foot, release the carriage, step, read the
//! sensors at their rates, record, and summarise.

use std::collections::BTreeMap;
use std::time::Instant;

use anyhow::{Context, bail};
use serde::Serialize;

use super::cdr::Cdr;
use super::record::Recorder;
use super::scenario::ResolvedScenario;
use super::sensors::{Marker, Noise, Rate, encoder};
use super::testbed::{CarriageMode, Testbed, names};

/// The world frame's name in the recording.
pub const SOIL_BIN_FRAME: &str = "soil_bin";

/// Height of the foot's motion-capture marker above the foot base [m] (on the lower leg, so
/// that it stays visible at sinkages below this).
pub const FOOT_MARKER_HEIGHT: f64 = 0.03;

/// What a run did, for the summary line and the tests.
#[derive(Debug, Clone, Serialize)]
pub struct RunSummary {
    /// Simulated time [s].
    pub simulated_s: f64,
    /// Steps taken.
    pub steps: u64,
    /// Wall-clock time of the step loop [s].
    pub wall_s: f64,
    /// Simulated seconds per wall-clock second.
    pub real_time_factor: f64,
    /// Mean slip ratio while the foot was in the soil and the hip sweeping (ground truth).
    pub mean_slip: f64,
    /// Slip ratio of the stroke from the sensors: 1 − V/Vt (encoder V, mocap Vt).
    pub stroke_slip: Option<f64>,
    /// Largest sinkage [m] (ground truth).
    pub max_sinkage_m: f64,
    /// Sinkage at the end of the stroke from motion capture [m].
    pub stroke_sinkage_m: Option<f64>,
    /// Largest |horizontal soil force| on the foot [N].
    pub peak_horizontal_n: f64,
    /// Carriage travel over the run [m].
    pub carriage_travel_m: f64,
    /// The carriage speed [m/s]: the set speed, or for a run driven by slip (1 − i) h θ̇,
    /// its speed with the hip vertical.
    pub carriage_speed_m_s: Option<f64>,
    /// The stroke speed Vt = hip rate × hip height above the foot at release [m/s].
    pub stroke_speed_m_s: f64,
}

/// A run stopped by the user (Ctrl-C) at simulated time `t` [s]; the recording is finished.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interrupted {
    /// Simulated time of the stop [s].
    pub t: f64,
}

impl std::fmt::Display for Interrupted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "interrupted at t = {:.4} s; the recording up to then is kept",
            self.t
        )
    }
}

impl std::error::Error for Interrupted {}

/// Runs the scenario, recording through `recorder`; `progress(n)` is called every n steps and
/// `stop()` every step: when it returns true the recording is finished and the run returns
/// [`Interrupted`].
pub fn run(
    resolved: &ResolvedScenario,
    urdf: &str,
    seed: u64,
    recorder: &mut dyn Recorder,
    progress: &dyn Fn(u64),
    stop: &dyn Fn() -> bool,
) -> anyhow::Result<RunSummary> {
    // Carriage height from the URDF: the foot's drop below the rail joint at zero joint angles.
    let mut probe_cfg = resolved.config.clone();
    probe_cfg.carriage_height = 1.0;
    let source = "urdf/testbed.urdf";
    let robot = urdf_rs::read_from_string(urdf).with_context(|| format!("reading URDF {source}"))?;
    let probe = Testbed::from_robot(source, &robot, probe_cfg)?;
    let drop = 1.0 - probe.foot_base_world()[2];
    let mut cfg = resolved.config.clone();
    let hip = cfg.hip.expect("scenarios always have a hip sweep");
    // The probe stands with the hip at its start angle, so the clearance is the foot's there.
    cfg.carriage_height = drop + resolved.clearance;
    let mut tb = Testbed::from_robot(source, &robot, cfg)?;
    // The load servo keeps the foot at its height h below the hip (a flat stroke), so the
    // foot moves along the rails at Vt(θ) = h θ̇ / cos² θ; h is taken at release from the leg
    // as it stands (extended by the servo, sunk into the soil), as an operator would measure
    // it. A carriage driven by slip follows V = (1 − i) Vt(θ) through the whole stroke, so
    // the slip is i at every hip angle; the summary reports Vt at the vertical, h θ̇.
    let hip_to_foot = |tb: &Testbed| tb.body_position(names::HIP_LINK)[2] - tb.foot_base_world()[2];
    let mut height = hip_to_foot(&tb);
    let slip_speed = |height: f64, (a, rate): (f64, f64)| -> Option<CarriageMode> {
        match (resolved.mode, resolved.slip) {
            (CarriageMode::Driven { max_force, .. }, Some(i)) => Some(CarriageMode::Driven {
                speed: (1.0 - i) * height * rate / a.cos().powi(2),
                max_force,
            }),
            _ => None,
        }
    };
    let mut carriage_speed = None;

    let sc = &resolved.scenario;
    let s = &sc.sensors;
    let dt = sc.dt_s;
    let (ft_rate, pot_rate, mocap_rate, tf_rate) = (
        Rate::new(s.ft_rate_hz, dt),
        Rate::new(s.pot_rate_hz, dt),
        Rate::new(s.mocap_rate_hz, dt),
        Rate::new(s.tf_rate_hz, dt),
    );
    let (mut ft_noise, mut pot_noise, mut mocap_noise) =
        (Noise::new(seed, 1), Noise::new(seed, 2), Noise::new(seed, 3));
    let link_count = tb.link_names().count();
    let sweep_end = hip.hold + (hip.end - hip.start) / hip.rate;
    let steps = (sc.duration_s / dt).round() as u64;
    let x0 = tb.carriage_position();
    let x_foot0 = tb.foot_base_world()[0];

    let mut released = false;
    let (mut slip_sum, mut slip_n, mut max_sinkage, mut peak_h) = (0.0, 0u64, 0.0f64, 0.0f64);
    // Stroke measurement from the sensors: encoder and mocap at the start and end of the sweep.
    let mut stroke_start: Option<(f64, f64, f64)> = None; // (t, encoder x, foot marker x − carriage marker x)
    let mut stroke_end: Option<(f64, f64, f64, f64)> = None; // (+ foot-marker sinkage)
    // Building messages costs more than the physics; skip it when nothing is kept.
    let recording = recorder.enabled();
    // One buffer for every message (each is recorded before the next is built).
    let mut m = Cdr::new();
    let start = Instant::now();
    for k in 0..steps {
        if !released && tb.time >= sc.carriage.release_s {
            height = hip_to_foot(&tb);
            tb.set_carriage(resolved.mode);
            carriage_speed = match (resolved.mode, resolved.slip) {
                (CarriageMode::Driven { .. }, Some(i)) => Some((1.0 - i) * height * hip.rate),
                (CarriageMode::Driven { speed, .. }, None) => Some(speed),
                _ => None,
            };
            released = true;
        }
        if released && let Some(mode) = slip_speed(height, tb.hip_target()) {
            tb.set_carriage(mode);
        }
        if stop() {
            recorder.finish()?;
            return Err(Interrupted { t: tb.time }.into());
        }
        let w = tb.step();
        let t = tb.time;
        if let Some(bad) = tb.non_finite_body() {
            recorder.finish()?;
            bail!(
                "the simulation went non-finite at t = {t:.4} s in body '{bad}'; the recording up to then is kept"
            );
        }

        // The soil bin: the foot must stay over it and above its floor.
        let p = tb.foot_base_world();
        let bin = &sc.soil;
        if (p[0] - x_foot0).abs() > 0.5 * bin.bin_length_m
            || p[1].abs() > 0.5 * bin.bin_width_m
            || -p[2] >= bin.bin_depth_m
        {
            recorder.finish()?;
            bail!(
                "the foot left the soil bin at t = {t:.4} s (x {:+.3} m from the start, y {:+.3} m, sinkage {:.3} m; \
                 bin {} × {} × {} m); the recording up to then is kept",
                p[0] - x_foot0,
                p[1],
                -p[2],
                bin.bin_length_m,
                bin.bin_width_m,
                bin.bin_depth_m
            );
        }

        // Ground truth for the summary.
        let sweeping = t > hip.hold && t <= sweep_end;
        if w.contact.normal > 0.0 && sweeping {
            slip_sum += w.contact.slip;
            slip_n += 1;
        }
        max_sinkage = max_sinkage.max(w.contact.sinkage);
        peak_h = peak_h.max(w.force[0].abs());

        // Sensors.
        let enc = encoder(tb.carriage_position(), s.encoder_resolution_mm * 1e-3);
        let carriage_marker = tb.carriage_origin();
        let foot_base = tb.foot_base_world();
        let foot_marker = [foot_base[0], foot_base[1], foot_base[2] + FOOT_MARKER_HEIGHT];
        let mut markers = [
            Marker {
                name: "carriage",
                position: Some(carriage_marker),
            },
            Marker {
                name: "foot",
                position: Some(foot_marker),
            },
        ];
        if mocap_rate.due(k) {
            let sigma = s.mocap_noise_mm * 1e-3;
            for m in &mut markers {
                m.position = m.position.map(|p| {
                    [
                        mocap_noise.add(p[0], sigma),
                        mocap_noise.add(p[1], sigma),
                        mocap_noise.add(p[2], sigma),
                    ]
                });
                // A marker below the soil surface is occluded.
                if m.position.is_some_and(|p| p[2] < 0.0) {
                    m.position = None;
                }
            }
            if let (Some(c), Some(f)) = (markers[0].position, markers[1].position) {
                let rel = f[0] - c[0];
                if sweeping && stroke_start.is_none() {
                    stroke_start = Some((t, enc, rel));
                }
                if sweeping {
                    stroke_end = Some((t, enc, rel, FOOT_MARKER_HEIGHT - f[2]));
                }
            }
            if recording {
                m.clear();
                m.header(t, SOIL_BIN_FRAME).sequence(markers.len());
                for marker in &markers {
                    m.string(marker.name)
                        .bool(marker.position.is_none())
                        .vec3(marker.position.unwrap_or([f64::NAN; 3]));
                }
                recorder.record("/testbed/mocap/markers", t, m.bytes())?;
            }
        }
        if !recording {
            if k % 100 == 99 {
                progress(100);
            }
            continue;
        }
        if ft_rate.due(k) {
            let (f, tq) = tb.ft_sensor();
            let (sf, st) = (s.ft_force_noise_n, s.ft_torque_noise_n_m);
            let b = s.ft_force_bias_n;
            let force = [
                ft_noise.add(f[0] + b[0], sf),
                ft_noise.add(f[1] + b[1], sf),
                ft_noise.add(f[2] + b[2], sf),
            ];
            let torque = [
                ft_noise.add(tq[0], st),
                ft_noise.add(tq[1], st),
                ft_noise.add(tq[2], st),
            ];
            m.clear();
            m.header(t, "ft_sensor").vec3(force).vec3(torque);
            recorder.record("/testbed/ft_sensor", t, m.bytes())?;
        }
        if pot_rate.due(k) {
            let c = pot_noise.add(tb.leg_compression(), s.pot_noise_mm * 1e-3);
            let spring = tb.config().spring;
            m.clear();
            m.header(t, "lower_leg")
                .f64(c)
                .f64(spring.preload + spring.stiffness * c)
                .f64(spring.load_setpoint.unwrap_or(f64::NAN));
            recorder.record("/testbed/leg/potentiometer", t, m.bytes())?;
        }
        let mode_name = match tb.config().carriage {
            CarriageMode::Free => "free",
            CarriageMode::Driven { .. } => "driven",
            CarriageMode::Braked { .. } => "braked",
        };
        m.clear();
        m.header(t, SOIL_BIN_FRAME)
            .string(mode_name)
            .f64(tb.carriage_position())
            .f64(tb.carriage_velocity())
            .f64(enc);
        recorder.record("/testbed/carriage", t, m.bytes())?;
        let c = w.contact;
        m.clear();
        m.header(t, "foot")
            .f64(c.sinkage)
            .f64(c.plastic_sinkage)
            .f64(c.slip)
            .f64(tb.soil_state.shear_displacement)
            .f64(c.normal)
            .f64(c.horizontal)
            .f64(c.shear_ho)
            .f64(c.draught_fd)
            .f64(c.active_fa)
            .f64(c.friction_ff);
        recorder.record("/testbed/soil/contact", t, m.bytes())?;
        if tf_rate.due(k) {
            m.clear();
            m.sequence(link_count);
            for (n, (p, q)) in tb.link_poses() {
                m.header(t, SOIL_BIN_FRAME)
                    .string(n)
                    .vec3(p)
                    .f64(q[0])
                    .f64(q[1])
                    .f64(q[2])
                    .f64(q[3]);
            }
            recorder.record("/tf", t, m.bytes())?;
        }
        if k % 100 == 99 {
            progress(100);
        }
    }
    let wall = start.elapsed().as_secs_f64();
    recorder.finish()?;

    let (stroke_slip, stroke_sinkage) = match (stroke_start, stroke_end) {
        (Some((t0, e0, r0)), Some((t1, e1, r1, z))) if t1 > t0 => {
            let v = (e1 - e0) / (t1 - t0);
            let vt = -(r1 - r0) / (t1 - t0);
            (Some(1.0 - v / vt), Some(z))
        }
        _ => (None, None),
    };
    Ok(RunSummary {
        simulated_s: tb.time,
        steps: tb.steps,
        wall_s: wall,
        real_time_factor: tb.time / wall.max(1e-9),
        mean_slip: if slip_n > 0 { slip_sum / slip_n as f64 } else { 0.0 },
        stroke_slip,
        max_sinkage_m: max_sinkage,
        stroke_sinkage_m: stroke_sinkage,
        peak_horizontal_n: peak_h,
        carriage_travel_m: tb.carriage_position() - x0,
        carriage_speed_m_s: carriage_speed,
        stroke_speed_m_s: height * hip.rate,
    })
}

/// Metadata for the recording: the soil, foot and run parameters.
pub fn metadata(resolved: &ResolvedScenario, seed: u64) -> BTreeMap<String, BTreeMap<String, String>> {
    let mut m = BTreeMap::new();
    let c = resolved.config.contact.as_ref().expect("scenarios have soil");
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
    m.insert(
        "soil".into(),
        pairs(&[
            ("id", resolved.soil_id.clone()),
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
        ]),
    );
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
