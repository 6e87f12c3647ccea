//! The strokes of recordings: each one's window as a point, and LPTPT's leg force fitted over
//! the points for τ_max (and c, φ apart).

use super::*;

/// One stroke window as the fit sees it.
#[derive(Debug, Clone, Serialize)]
pub struct StrokePoint {
    /// The recording.
    pub file: String,
    /// Its index in the recordings given.
    #[serde(skip)]
    pub rig: usize,
    /// Slip 1 − V/Vt (encoder, motion capture).
    pub slip: f64,
    /// Normal load [N].
    pub normal_n: f64,
    /// Sinkage [m].
    pub sinkage_m: f64,
    /// Horizontal soil force on the foot [N].
    pub force_n: f64,
    /// Inside the validation's G3 domain (slip ≥ 0.7, δ = 0), where the closed form and the
    /// emergent soil agree within 6 %.
    pub validated_domain: bool,
}

/// LPTPT's leg force at each stroke point, as a function of θ = [τ_ref, tan φ] (or [τ_max]
/// with the analogue's φ); K held at the analogue's, on the first recording's foot.
pub(super) struct StrokeCurve<'a> {
    pub(super) points: &'a [StrokePoint],
    /// Each recording's scenario (its foot, gravity, stepping angle).
    pub(super) rigs: &'a [&'a ResolvedScenario],
    pub(super) analogue: &'a Soil,
    /// The area K is stated at: the first recording's foot [m²].
    pub(super) area: f64,
    /// K at `area`, held (the analogue's) [m].
    pub(super) k: f64,
    pub(super) sigma_ref: f64,
    pub(super) split: bool,
}

impl StrokeCurve<'_> {
    /// The soil of θ ([τ_max] or [τ_ref, tan φ]; K held).
    fn soil(&self, th: &[f64]) -> Soil {
        let mut s = self.analogue.clone();
        let mut full = th.to_vec();
        full.push(self.k);
        crate::identify::shear_soil(&mut s, &full, self.sigma_ref, self.area);
        s
    }

    fn force(&self, th: &[f64], i: usize) -> f64 {
        let p = &self.points[i];
        let c = &self.rigs[p.rig].contact;
        let Ok(m) = LegModel::new(&self.soil(th), &c.leg, c.gravity, c.stepping_angle, &c.options) else {
            return f64::NAN;
        };
        m.forces(p.normal_n, p.slip.clamp(0.0, 1.0), p.sinkage_m.max(0.0), 0.0)
            .total()
    }
}

impl Curve for StrokeCurve<'_> {
    fn dim(&self) -> usize {
        if self.split { 2 } else { 1 }
    }
    fn count(&self) -> usize {
        self.points.len()
    }
    fn trials(&self) -> usize {
        1
    }
    fn trial(&self, _: usize) -> usize {
        0
    }
    fn observed(&self, i: usize) -> f64 {
        self.points[i].force_n
    }
    fn model(&self, theta: &[f64], i: usize, grad: &mut [f64]) -> f64 {
        // Central differences: the leg force's closed forms (wedge optimum, K scaling) are
        // smooth in θ away from the wedge's limit.
        let mut th = theta.to_vec();
        for k in 0..theta.len() {
            let h = 1e-6 * theta[k].abs().max(1e-9);
            th[k] = theta[k] + h;
            let up = self.force(&th, i);
            th[k] = theta[k] - h;
            let down = self.force(&th, i);
            th[k] = theta[k];
            grad[k] = (up - down) / (2.0 * h);
        }
        self.force(theta, i)
    }
}

/// What the strokes of a set of recordings identify (K held at the analogue's, on the first
/// recording's foot).
pub fn strokes(
    points: &[StrokePoint],
    rigs: &[&ResolvedScenario],
    analogue: &Soil,
    opt: &Options,
) -> anyhow::Result<ShearResult> {
    let slips = distinct(points.iter().map(|p| p.slip), 0.02);
    if slips.len() < 2 || points.len() < 3 {
        bail!(
            "{} stroke(s) at {} distinct slip(s): tau_max needs strokes at three or more recordings with two or more clearly different slips (as drawbar pull alone leaves cohesion unidentified, Hutangkabodee et al. 2006)",
            points.len(),
            slips.len()
        );
    }
    let area = rigs[0].contact.leg.foot.area();
    let sigmas: Vec<f64> = points
        .iter()
        .map(|p| p.normal_n / rigs[p.rig].contact.leg.foot.area())
        .collect();
    let stresses = distinct(sigmas.iter().copied(), 0.02);
    let sigma_ref = sigmas.iter().sum::<f64>() / sigmas.len() as f64;
    // Loads too close to separate c from φ are not fitted apart: their split would be
    // noise, and so would its bias correction.
    let span = stresses[stresses.len() - 1] / stresses[0];
    let mut curve = StrokeCurve {
        points,
        rigs,
        analogue,
        area,
        sigma_ref,
        k: analogue.shear_modulus_at(area),
        split: span >= opt.min_span,
    };
    let start = |c: &StrokeCurve| {
        let tau = analogue.cohesion + sigma_ref * analogue.friction_angle.tan();
        if c.split {
            vec![tau, analogue.friction_angle.tan()]
        } else {
            vec![tau]
        }
    };
    let mut fit = crate::identify::fit::huber_fit_noise(&curve, &start(&curve), false, opt.noise)?;
    if curve.split && fit.cov.is_none() {
        curve.split = false;
        fit = crate::identify::fit::huber_fit_noise(&curve, &start(&curve), false, opt.noise)?;
    }
    Ok(stroke_result(fit, &curve, stresses, opt))
}

/// Why the strokes' windows do not give K.
pub(super) const K_NOT_SEEN: &str = "eq. 7 mobilises Ho over j = i x along the foot, the testbed's soil over each node's own slip, i times the stroke so far, so by the window the thrust is nearly saturated at any slip: when K was fitted there (commit 91b31b3), its binding function's sensitivity was -0.12 on SAFER-1 in viking-vl1, the fit not following the soil's K; K needs the force against shear displacement at the stroke's start";

/// Refuses K among a stroke fit's `parameters`: its zero variance is the hold's, not data.
pub(super) fn hold_k(parameters: &mut [Estimate]) {
    for e in parameters.iter_mut().filter(|e| e.name == "shear_modulus_k_m") {
        *e = e.clone().refuse(format!(
            "not identified from the strokes' windows, held at the analogue's on this foot: {K_NOT_SEEN}"
        ));
    }
}

/// The stroke fit as a shear result: θ with the held K appended (zero variance), K's
/// estimate refused with the reason.
pub(super) fn stroke_result(
    mut fit: Fit,
    curve: &StrokeCurve,
    stresses: Vec<f64>,
    opt: &Options,
) -> ShearResult {
    let d = fit.theta.len();
    fit.theta.push(curve.k);
    fit.cov = fit.cov.map(|c| c.resize(d + 1, d + 1, 0.0));
    let (mut parameters, correlation) =
        crate::identify::shear::estimates(&fit, &stresses, curve.sigma_ref, curve.split, opt, &[]);
    hold_k(&mut parameters);
    ShearResult {
        // A recording gives one stroke point: no trial has the rows a trial-level test needs.
        lack_of_fit: None,
        parameters,
        sigma_ref_pa: curve.sigma_ref,
        normal_stresses_pa: stresses,
        plate_area_m2: curve.area,
        correlation,
        residuals: ResidualStats::of(&fit, "N"),
        offsets_pa: Vec::new(),
        offset_warnings: Vec::new(),
        points: curve
            .points
            .iter()
            .map(|p| {
                (
                    0,
                    p.normal_n / curve.rigs[p.rig].contact.leg.foot.area(),
                    p.slip,
                    p.force_n,
                )
            })
            .collect(),
        fit,
    }
}

/// The stroke point of `rig`, the `index`th recording, with `analogue`'s δ deciding the
/// validated domain.
pub fn stroke_point(rig: &Rig, index: usize, analogue: &Soil) -> anyhow::Result<StrokePoint> {
    let w = rig.window()?;
    Ok(StrokePoint {
        file: rig.file.clone(),
        rig: index,
        slip: w.slip,
        normal_n: w.normal,
        sinkage_m: w.sinkage,
        force_n: w.fx,
        validated_domain: in_force_domain(w.slip, analogue),
    })
}

/// Keeps one of each set of identical settles (recordings of one scenario at different slips
/// share their settle: counting it once per file would shrink its standard errors by a lie).
pub fn distinct_settles(trials: Vec<PlateTrial>) -> (Vec<PlateTrial>, usize) {
    let mut kept: Vec<PlateTrial> = Vec::new();
    let mut dropped = 0;
    for t in trials {
        if kept
            .iter()
            .any(|k| k.sinkage == t.sinkage && k.force == t.force && k.b == t.b)
        {
            dropped += 1;
        } else {
            kept.push(t);
        }
    }
    (kept, dropped)
}
