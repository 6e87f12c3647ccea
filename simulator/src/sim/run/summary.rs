//! What a run did: ground truth during each push and each stroke measured from the sensors,
//! gathered step by step into the [`RunSummary`].

use serde::Serialize;

use super::control::CarriageControl;
use crate::sim::sensors::{Readings, foot_base_from_marker};
use crate::sim::testbed::{GaitState, Phase, SoilWrench, Testbed};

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
    /// Mean slip ratio while the foot was in the soil during the pushes (ground truth).
    pub mean_slip: f64,
    /// Slip ratio of the first stroke from the sensors: 1 − V/Vt (encoder V, mocap Vt).
    pub stroke_slip: Option<f64>,
    /// Largest sinkage [m] (ground truth).
    pub max_sinkage_m: f64,
    /// Sinkage at the end of the first stroke from motion capture [m].
    pub stroke_sinkage_m: Option<f64>,
    /// Largest |horizontal soil force| on the foot [N].
    pub peak_horizontal_n: f64,
    /// Carriage travel over the run [m].
    pub carriage_travel_m: f64,
    /// The carriage speed [m/s]: the set speed, or for a run driven by slip (1 − i) h θ̇,
    /// its speed with the hip vertical.
    pub carriage_speed_m_s: Option<f64>,
    /// The stroke speed Vt = hip rate × hip height above the foot at release (a driven gait:
    /// at its last push's start) [m/s].
    pub stroke_speed_m_s: f64,
    /// Each push that happened, in order.
    pub strokes: Vec<StrokeSummary>,
    /// Steps of a gait's swings in which the lifted foot touched the soil (0: it cleared).
    pub swing_contact_steps: u64,
    /// The soil's volume balance at the end of the run [m³].
    pub soil_volumes: crate::sim::soil_contact::Volumes,
}

/// One push of the run.
#[derive(Debug, Clone, Serialize)]
pub struct StrokeSummary {
    /// The gait cycle, from 0.
    pub cycle: u32,
    /// Slip 1 − V/Vt from the sensors (encoder V, mocap Vt) over the push.
    pub slip: Option<f64>,
    /// Sinkage at the push's end from motion capture [m].
    pub sinkage_m: Option<f64>,
    /// Mean slip ratio while the foot was in the soil (ground truth).
    pub mean_slip: f64,
    /// Largest sinkage during the push [m] (ground truth).
    pub max_sinkage_m: f64,
    /// Largest |horizontal soil force| during the push [N].
    pub peak_horizontal_n: f64,
    /// Carriage travel during the push [m].
    pub carriage_travel_m: f64,
}

/// The run's statistics: ground truth during each push, and each stroke measured from the
/// sensors (encoder and motion capture at the start and end of its sweep).
pub(super) struct StrokeStats {
    x0: f64,
    pub(super) x_foot0: f64,
    max_sinkage: f64,
    peak_horizontal: f64,
    strokes: Vec<Stroke>,
    swing_contacts: u64,
}

/// One push, as it is measured.
struct Stroke {
    cycle: u32,
    slip_sum: f64,
    slip_n: u64,
    max_sinkage: f64,
    peak_horizontal: f64,
    /// Carriage position at the push's first step [m].
    x0: f64,
    x1: f64,
    /// (t, encoder x, foot marker x − carriage marker x) at the sweep's first visible frame.
    start: Option<(f64, f64, f64)>,
    /// The same at its last, with the foot marker's sinkage.
    end: Option<(f64, f64, f64, f64)>,
}

impl Stroke {
    fn new(cycle: u32, x0: f64) -> Stroke {
        Stroke {
            cycle,
            slip_sum: 0.0,
            slip_n: 0,
            max_sinkage: 0.0,
            peak_horizontal: 0.0,
            x0,
            x1: x0,
            start: None,
            end: None,
        }
    }

    fn add(&mut self, tb: &Testbed, w: &SoilWrench, r: &Readings) {
        let t = tb.time;
        if w.contact.normal() > 0.0 {
            self.slip_sum += w.slip;
            self.slip_n += 1;
        }
        self.max_sinkage = self.max_sinkage.max(w.contact.sinkage);
        self.peak_horizontal = self.peak_horizontal.max(w.force.x.abs());
        self.x1 = tb.carriage_position();
        if let Some([c, f]) = r.mocap
            && let (Some(c), Some(f)) = (c.position, f.position)
        {
            let base = foot_base_from_marker(f, tb.foot_rotation());
            let rel = base.x - c.x;
            self.start.get_or_insert((t, r.encoder, rel));
            self.end = Some((t, r.encoder, rel, -base.z));
        }
    }

    /// The stroke's slip 1 − V/Vt from the sensors, and the foot's sinkage at its end.
    fn measured(&self) -> (Option<f64>, Option<f64>) {
        match (self.start, self.end) {
            (Some((t0, e0, r0)), Some((t1, e1, r1, z))) if t1 > t0 => {
                let v = (e1 - e0) / (t1 - t0);
                let vt = -(r1 - r0) / (t1 - t0);
                (Some(1.0 - v / vt), Some(z))
            }
            _ => (None, None),
        }
    }

    fn summary(&self) -> StrokeSummary {
        let (slip, sinkage) = self.measured();
        StrokeSummary {
            cycle: self.cycle,
            slip,
            sinkage_m: sinkage,
            mean_slip: self.slip_sum / (self.slip_n.max(1) as f64),
            max_sinkage_m: self.max_sinkage,
            peak_horizontal_n: self.peak_horizontal,
            carriage_travel_m: self.x1 - self.x0,
        }
    }
}

impl StrokeStats {
    pub(super) fn new(tb: &Testbed) -> StrokeStats {
        StrokeStats {
            x0: tb.carriage_position(),
            x_foot0: tb.foot_base_world().x,
            max_sinkage: 0.0,
            peak_horizontal: 0.0,
            strokes: Vec::new(),
            swing_contacts: 0,
        }
    }

    /// Adds the step just taken, which `phase` commanded.
    pub(super) fn add(&mut self, phase: Option<GaitState>, tb: &Testbed, w: &SoilWrench, r: &Readings) {
        self.max_sinkage = self.max_sinkage.max(w.contact.sinkage);
        self.peak_horizontal = self.peak_horizontal.max(w.force.x.abs());
        let touching = w.contact.nodes > 0 || w.contact.face_depth > 0.0;
        if touching && phase.is_some_and(|g| g.phase == Phase::Swing) {
            self.swing_contacts += 1;
        }
        let Some(g) = phase.filter(|g| g.phase == Phase::Push) else {
            return;
        };
        if self.strokes.last().is_none_or(|s| s.cycle != g.cycle) {
            self.strokes.push(Stroke::new(g.cycle, tb.carriage_position()));
        }
        if let Some(s) = self.strokes.last_mut() {
            s.add(tb, w, r);
        }
    }

    pub(super) fn summary(
        &self,
        tb: &Testbed,
        control: &CarriageControl,
        hip_rate: f64,
        wall: f64,
    ) -> RunSummary {
        let strokes: Vec<StrokeSummary> = self.strokes.iter().map(Stroke::summary).collect();
        let (slip_sum, slip_n) = self
            .strokes
            .iter()
            .fold((0.0, 0), |(a, n), s| (a + s.slip_sum, n + s.slip_n));
        let first = strokes.first();
        RunSummary {
            simulated_s: tb.time,
            steps: tb.steps,
            wall_s: wall,
            real_time_factor: tb.time / wall.max(1e-9),
            mean_slip: if slip_n > 0 { slip_sum / slip_n as f64 } else { 0.0 },
            stroke_slip: first.and_then(|s| s.slip),
            max_sinkage_m: self.max_sinkage,
            stroke_sinkage_m: first.and_then(|s| s.sinkage_m),
            peak_horizontal_n: self.peak_horizontal,
            carriage_travel_m: tb.carriage_position() - self.x0,
            carriage_speed_m_s: control.speed,
            stroke_speed_m_s: control.height * hip_rate,
            strokes,
            swing_contact_steps: self.swing_contacts,
            soil_volumes: tb.soil_state.field.volumes(),
        }
    }
}
