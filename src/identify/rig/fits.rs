//! The recordings' uncorrected fits: the settles as plate trials, the strokes' points.

use super::strokes::{distinct_settles, stroke_point, strokes};
use super::*;

/// The uncorrected fits of a set of recordings.
pub(super) struct Fits {
    pub(super) plate: PlateResult,
    pub(super) shear: Option<ShearResult>,
    pub(super) report: RigReport,
}

pub(super) fn fit_all(rigs: &[Rig], analogue: &Soil, opt: &Options) -> anyhow::Result<Fits> {
    let (settles, duplicate_settles) = distinct_settles(rigs.iter().map(Rig::settle).collect());
    // The F/T sensor with the foot's weight added reads the load itself: no zero offset.
    let tared = Options {
        offsets: false,
        ..*opt
    };
    let plate = crate::identify::plate::identify(&settles, &tared)
        .context("the settles (a plate test with the foot)")?;
    let mut notes = Vec::new();
    let mut points = Vec::new();
    for (k, r) in rigs.iter().enumerate() {
        match stroke_point(r, k, analogue) {
            Ok(p) => points.push(p),
            Err(e) => notes.push(format!("no stroke: {e:#}")),
        }
    }
    let scenarios: Vec<&ResolvedScenario> = rigs.iter().map(|r| &r.resolved).collect();
    let shear = match strokes(&points, &scenarios, analogue, opt) {
        Ok(s) => Some(s),
        Err(e) => {
            notes.push(format!("the strokes identify nothing: {e:#}"));
            None
        }
    };
    let report = RigReport {
        strokes: points,
        duplicate_settles,
        notes,
        bias: Vec::new(),
        sensitivity: Vec::new(),
        binding_misfit: None,
    };
    Ok(Fits { plate, shear, report })
}
