//! The identification as a soil-database record (`assets/soils.toml` format) and as JSON.
//!
//! A value the data identify is written with its 95 % interval as its `range`. A value they
//! do not is taken from the analogue soil and named under `[soil.analogue]` with the reason;
//! where the data pin a combination (k_eq = k_c/b + k_φ, τ_max = c + σ tan φ), the analogue
//! supplies only the split and the record keeps the combination. A fit that needs a negative
//! modulus or cohesion is not a soil and is not written.

use std::fmt::Write;

use anyhow::bail;
use nalgebra::DMatrix;

use super::{Estimate, Identified, short};
use crate::data::SoilRecord;

/// What the record says about itself (flags of `identify`).
#[derive(Debug, Clone)]
pub struct RecordMeta<'a> {
    /// Record id, name, body, kind, class, confidence.
    pub id: String,
    /// Human-readable name.
    pub name: String,
    /// `mars`, `moon`, `earth`, …
    pub body: String,
    /// `real`, `simulant` or `terrestrial`.
    pub kind: String,
    /// Soil class; default the analogue's.
    pub class: Option<String>,
    /// Confidence tag.
    pub confidence: String,
    /// Bulk density [kg/m³], when measured.
    pub density: Option<f64>,
    /// The soil that supplies what the data do not identify.
    pub analogue: Option<&'a SoilRecord>,
    /// Write the record even when the law does not describe the data (`--accept-lack-of-fit`):
    /// its verdict then heads the record.
    pub accept_lack_of_fit: bool,
}

/// One field of the record: its value, range and where it comes from.
struct Field {
    key: &'static str,
    value: f64,
    range: Option<[f64; 2]>,
    analogue: Option<String>,
    /// How the value follows the fit's parameters, for samples of their joint distribution
    /// (`None`: held fixed).
    draw: Option<Draw>,
}

/// A field as a function of a fit's parameters θ: coefficients · θ + a constant, or atan of
/// one θ in degrees (φ from tan φ).
#[derive(Debug, Clone, PartialEq)]
enum Draw {
    Plate(Vec<f64>, f64),
    Shear(Vec<f64>, f64),
    PhiDeg(usize),
}

impl Field {
    fn drawn(mut self, d: Draw) -> Field {
        self.draw = Some(d);
        self
    }
}

/// The unit vector k of length `len` (a field equal to θ_k).
fn unit(len: usize, k: usize) -> Vec<f64> {
    (0..len).map(|i| if i == k { 1.0 } else { 0.0 }).collect()
}

/// The record as `soils.toml` text, checked by parsing it back.
pub fn soil_record(ident: &Identified, meta: &RecordMeta) -> anyhow::Result<String> {
    let fields = record_fields(ident, meta)?;
    let profile = ident.estimates().any(|e| e.profile_interval.is_some());
    let text = verdicts(ident) + &render(&fields, meta, &ident.files.join(", "), profile)?;
    crate::data::SoilDb::parse("identified record", &text)
        .map_err(|e| anyhow::anyhow!("the identified record does not validate: {e}"))?;
    Ok(text)
}

/// The record's fields, in the order of assets/soils.toml; an error if the fit is not a soil
/// or a field has no source.
fn record_fields(ident: &Identified, meta: &RecordMeta) -> anyhow::Result<Vec<Field>> {
    let (unfit, negative) = (ident.lack_of_fit(), ident.not_a_soil());
    if !unfit.is_empty() && !meta.accept_lack_of_fit {
        // The fit's own verdicts follow the evidence: a contradicted law is usually fitted
        // with a negative modulus.
        let also = match negative.is_empty() {
            true => String::new(),
            false => format!("\nand the fit is not a soil:\n  {}", negative.join("\n  ")),
        };
        bail!(
            "the fitted law does not describe these tests, so no record is written (--accept-lack-of-fit writes it with this verdict when the fit is a soil):\n  {}{also}",
            unfit.join("\n  ")
        );
    }
    if !negative.is_empty() {
        bail!(
            "the fit is not a soil, so no record is written:\n  {}",
            negative.join("\n  ")
        );
    }
    let files = ident.files.join(", ");
    let bekker = bekker_fields(ident, meta, &files)?;
    let mut shear = shear_fields(ident, meta, &files)?.into_iter();
    let density = match (meta.density, meta.analogue) {
        (Some(d), _) => Field {
            key: "bulk_density_kg_m3",
            value: d,
            range: None,
            analogue: None,
            draw: None,
        },
        (None, Some(a)) => from_analogue(
            "bulk_density_kg_m3",
            a.soil.bulk_density,
            a,
            "not measured by plate or shear tests (pass --density-kg-m3)",
        ),
        (None, None) => bail!(
            "bulk_density_kg_m3: plate and shear tests do not measure it; pass --density-kg-m3 or --analogue ID"
        ),
    };
    // The order of assets/soils.toml: c, phi, rho, kc, kphi, n, K, its plate.
    let mut fields: Vec<Field> = shear.by_ref().take(2).collect();
    fields.push(density);
    fields.extend(bekker);
    fields.extend(shear);
    if let (Some(_), Some(a)) = (&ident.rig, meta.analogue) {
        fields.extend(interface_fields(&fields, a));
    }
    Ok(fields)
}

/// `count` samples of the identified fields' joint distribution, as CSV in the database's
/// units: the Laplace approximation (θ ~ N(θ̂, sandwich covariance) for each fit, plate and
/// shear independent), mapped to the fields as the record maps θ̂; a draw that is not a soil
/// (a negative modulus, φ outside (0°, 90°), …) is redrawn, so the distribution is the normal
/// truncated to soils, and the header says how many were. Fields the data do not identify
/// are held at the record's value and are not columns.
pub fn samples(ident: &Identified, meta: &RecordMeta, count: usize, seed: u64) -> anyhow::Result<String> {
    let fields = record_fields(ident, meta)?;
    let drawn: Vec<&Field> = fields.iter().filter(|f| f.draw.is_some()).collect();
    if drawn.is_empty() {
        bail!("the data identify no field of the record, so there is nothing to sample");
    }
    let uses = |plate: bool| {
        drawn.iter().any(|f| {
            matches!(
                (&f.draw, plate),
                (Some(Draw::Plate(..)), true) | (Some(Draw::Shear(..) | Draw::PhiDeg(_)), false)
            )
        })
    };
    // Only a fit some field is drawn from is factored (the other may have no covariance).
    let factor =
        |fit: Option<&super::fit::Fit>, used: bool| -> anyhow::Result<Option<(Vec<f64>, DMatrix<f64>)>> {
            let Some(f) = fit.filter(|_| used) else {
                return Ok(None);
            };
            let l = f.cov.clone().and_then(|c| c.cholesky()).map(|c| c.l());
            let l = l.ok_or_else(|| {
                anyhow::anyhow!("the fit's covariance is not positive definite: no joint samples")
            })?;
            Ok(Some((f.theta.clone(), l)))
        };
    let plate = factor(ident.plate.as_ref().map(|p| &p.fit), uses(true))?;
    let shear = factor(ident.shear.as_ref().map(|s| &s.fit), uses(false))?;
    let mut noise = crate::rng::Noise::new(seed, 17);
    let mut draw = |m: &Option<(Vec<f64>, DMatrix<f64>)>| {
        m.as_ref().map(|(th, l)| {
            let z = nalgebra::DVector::from_fn(th.len(), |_, _| noise.standard());
            (nalgebra::DVector::from_column_slice(th) + l * z)
                .iter()
                .copied()
                .collect::<Vec<f64>>()
        })
    };
    let mut rows = Vec::with_capacity(count);
    let mut rejected = 0usize;
    while rows.len() < count {
        let (p, s) = (draw(&plate), draw(&shear));
        let v: Vec<f64> = drawn
            .iter()
            .map(|f| evaluate(f, p.as_deref(), s.as_deref()))
            .collect();
        if drawn.iter().zip(&v).all(|(f, &x)| a_soil(f.key, x)) {
            rows.push(v);
        } else {
            rejected += 1;
            if rejected > 100 * count.max(10) {
                bail!("fewer than 1 in 100 draws of the identified distribution is a soil: no joint samples");
            }
        }
    }
    let mut t = format!(
        "# Joint samples of {} from testbed-sim identify (Laplace approximation, seed {seed}): {count} soils; {rejected} draws that were not soils redrawn\n",
        meta.id
    );
    let keys: Vec<&str> = drawn.iter().map(|f| f.key).collect();
    t.push_str(&format!("soil,{}\n", keys.join(",")));
    for r in rows {
        let values: Vec<String> = r.iter().map(|x| format!("{x:?}")).collect();
        t.push_str(&format!("{},{}\n", meta.id, values.join(",")));
    }
    Ok(t)
}

/// A field's value at drawn parameters, clamped as the record clamps it (k_c, k_φ and c
/// below zero are written as 0), so that the samples' median is the record's value.
fn evaluate(f: &Field, plate: Option<&[f64]>, shear: Option<&[f64]>) -> f64 {
    let dot = |c: &[f64], th: Option<&[f64]>| {
        th.filter(|th| th.len() == c.len())
            .map_or(f64::NAN, |th| c.iter().zip(th).map(|(a, b)| a * b).sum::<f64>())
    };
    let v = match &f.draw {
        Some(Draw::Plate(c, k)) => dot(c, plate) + k,
        Some(Draw::Shear(c, k)) => dot(c, shear) + k,
        Some(Draw::PhiDeg(i)) => shear
            .and_then(|th| th.get(*i))
            .map_or(f64::NAN, |t| t.atan().to_degrees()),
        None => f64::NAN,
    };
    if matches!(f.key, "kc" | "kphi" | "cohesion_pa") {
        v.max(0.0)
    } else {
        v
    }
}

/// Whether `v` is a value field `key` may take (k_c, k_φ and c arrive clamped at 0).
fn a_soil(key: &str, v: f64) -> bool {
    match key {
        "friction_angle_deg" => v > 0.0 && v < 90.0,
        _ => v >= 0.0 && (v > 0.0 || matches!(key, "kc" | "kphi" | "cohesion_pa")),
    }
}

/// Every estimate as a comment line: value, 95 % interval, verdict and reason.
fn verdicts(ident: &Identified) -> String {
    let mut t = String::new();
    for line in ident.lack_of_fit() {
        t.push_str(&format!(
            "# LACK OF FIT, accepted: the fitted law does not describe these data: {line}\n"
        ));
    }
    for line in ident.offset_warnings() {
        let _ = writeln!(t, "# WARNING: {line}");
    }
    let profile = ident.estimates().any(|e| e.profile_interval.is_some());
    t.push_str(match profile {
        true => "# What the data identify (value and 95 % profile interval: verdict, reason):\n",
        false => "# What the data identify (value +/- 95 % interval half-width: verdict, reason):\n",
    });
    for e in ident.estimates() {
        let value = match (e.value, e.interval(), e.profile_interval) {
            (Some(v), _, Some([lo, hi])) => {
                format!(
                    "{} {} (95 % profile interval {} to {})",
                    short(v),
                    e.unit,
                    short(lo),
                    short(hi)
                )
            }
            (Some(v), Some([lo, hi]), None) => {
                format!("{} +/- {} {}", short(v), short(0.5 * (hi - lo)), e.unit)
            }
            (Some(v), None, None) => format!("{} {}", short(v), e.unit),
            _ => "-".into(),
        };
        let verdict = if e.identifiable {
            "identified"
        } else {
            "NOT identified"
        };
        let _ = writeln!(t, "#   {} = {value}: {verdict}, {}", e.name, e.reason);
    }
    t + "\n"
}

/// A field taken from the analogue, saying why.
fn from_analogue(key: &'static str, value: f64, a: &SoilRecord, why: &str) -> Field {
    Field {
        key,
        value,
        range: None,
        analogue: Some(format!("analogue {} ({}): {why}", a.id, a.name)),
        draw: None,
    }
}

/// An identified estimate as a field (negative values consistent with zero written as 0).
fn identified(key: &'static str, e: &Estimate) -> Field {
    let v = e.value.unwrap_or(0.0).max(0.0);
    // Marginal 95 % intervals, clamped to the field's domain (φ below 90°).
    let top = if key == "friction_angle_deg" {
        89.9
    } else {
        f64::INFINITY
    };
    let range = e.interval().map(|[lo, hi]| [lo.max(0.0), hi.max(v).min(top)]);
    Field {
        key,
        value: v,
        range,
        analogue: None,
        draw: None,
    }
}

/// kc, kphi, n: one group, since the moduli's units depend on n. All three from the data
/// when they identify them; else, with n and k_eq identified, k_eq split at b_ref in the
/// analogue's proportion (the measured stiffness kept); else all three from the analogue.
fn bekker_fields(ident: &Identified, meta: &RecordMeta, files: &str) -> anyhow::Result<Vec<Field>> {
    let est = |name: &str| ident.estimate(name).filter(|e| e.identifiable);
    if let (Some(kc), Some(kphi), Some(n)) = (est("kc"), est("kphi"), est("n")) {
        // θ = (k_eq, kc, n): kc = θ₁, kphi = θ₀ − θ₁/b_ref, n = θ₂ (plate/estimates.rs).
        let b = ident.plate.as_ref().map_or(1.0, |p| p.b_ref_m);
        return Ok(vec![
            identified("kc", kc).drawn(Draw::Plate(unit(3, 1), 0.0)),
            identified("kphi", kphi).drawn(Draw::Plate(vec![1.0, -1.0 / b, 0.0], 0.0)),
            identified("n", n).drawn(Draw::Plate(unit(3, 2), 0.0)),
        ]);
    }
    let why = ["kc", "kphi", "n"]
        .iter()
        .filter_map(|k| {
            ident
                .estimate(k)
                .filter(|e| !e.identifiable)
                .map(|e| format!("{k}: {}", e.reason))
        })
        .next()
        .unwrap_or_else(|| "no plate tests given".into());
    let Some(a) = meta.analogue else {
        bail!(
            "kc, kphi and n are not all identified from {files} ({why}); pass --analogue ID to take what is missing from a database soil"
        );
    };
    let (kc_a, kphi_a) = (a.soil.k_c, a.soil.k_phi);
    if let (Some(p), Some(k_eq), Some(n)) = (&ident.plate, est("k_eq"), est("n")) {
        let (k, b) = (k_eq.value.unwrap_or(0.0), p.b_ref_m);
        let f = (kc_a / b) / (kc_a / b + kphi_a);
        let note = |part: &str| {
            format!(
                "{part} of the measured k_eq = kc/b + kphi = {} at b = {:.1} mm, split as in analogue {} ({}): {why}",
                short(k),
                b * 1e3,
                a.id,
                a.name
            )
        };
        let split = |key, value, part: &str| Field {
            key,
            value,
            range: None,
            analogue: Some(note(part)),
            draw: None,
        };
        // k_eq = θ₀ and n = θ_last, whether the fit split the moduli or not.
        let len = p.fit.theta.len();
        let share = |w: f64| Draw::Plate((0..len).map(|i| if i == 0 { w } else { 0.0 }).collect(), 0.0);
        return Ok(vec![
            split("kc", f * k * b, "kc/b share").drawn(share(f * b)),
            split("kphi", (1.0 - f) * k, "kphi share").drawn(share(1.0 - f)),
            identified("n", n).drawn(Draw::Plate(unit(len, len - 1), 0.0)),
        ]);
    }
    let why = format!(
        "not identified from {files}: {why}; kc, kphi and n are taken together (their units depend on n)"
    );
    Ok(vec![
        from_analogue("kc", kc_a, a, &why),
        from_analogue("kphi", kphi_a, a, &why),
        from_analogue("n", a.soil.n, a, &why),
    ])
}

/// cohesion_pa, friction_angle_deg (first), shear_modulus_k_m, k_ref_plate_area_m2 (last).
fn shear_fields(ident: &Identified, meta: &RecordMeta, files: &str) -> anyhow::Result<Vec<Field>> {
    let need = |key: &str, why: &str| {
        anyhow::anyhow!(
            "{key} is not identified from {files} ({why}); pass --analogue ID to take it from a database soil"
        )
    };
    let a = meta.analogue;
    // θ = (τ_ref, tan φ, K), or (τ_ref, K): c = θ₀ − σ_ref θ₁, φ = atan θ₁, K = θ_last.
    let (len, s_ref) = ident
        .shear
        .as_ref()
        .map_or((0, 0.0), |s| (s.fit.theta.len(), s.sigma_ref_pa));
    let draw = |key: &str| match key {
        "cohesion_pa" => Draw::Shear(vec![1.0, -s_ref, 0.0], 0.0),
        "friction_angle_deg" => Draw::PhiDeg(1),
        _ => Draw::Shear(unit(len, len.saturating_sub(1)), 0.0),
    };
    let get = |key: &'static str, a_value: Option<f64>| -> anyhow::Result<Field> {
        match ident.estimate(key) {
            Some(e) if e.identifiable => Ok(identified(key, e).drawn(draw(key))),
            other => {
                let why = other.map_or("no shear tests given".to_string(), |e| e.reason.clone());
                let an = a.ok_or_else(|| need(key, &why))?;
                Ok(from_analogue(
                    key,
                    a_value.unwrap_or(0.0),
                    an,
                    &format!("not identified from {files}: {why}"),
                ))
            }
        }
    };
    let mut c = get("cohesion_pa", a.map(|s| s.soil.cohesion))?;
    let phi = get(
        "friction_angle_deg",
        a.map(|s| s.soil.friction_angle.to_degrees()),
    )?;
    let k = get("shear_modulus_k_m", a.map(|s| s.soil.shear_modulus_ref))?;
    // One normal stress: φ from the analogue, c from the τ_max the data pin.
    if let (Some(an), true) = (a, c.analogue.is_some() && phi.analogue.is_some()) {
        c = cohesion_from_tau_max(ident, c, phi.value, an, len);
    }
    let area = match (&ident.shear, k.analogue.is_none()) {
        (Some(s), true) => Field {
            key: "k_ref_plate_area_m2",
            value: s.plate_area_m2,
            range: None,
            analogue: None,
            draw: None,
        },
        _ => {
            let an = a.ok_or_else(|| need("k_ref_plate_area_m2", "K is not identified"))?;
            from_analogue(
                "k_ref_plate_area_m2",
                an.soil.shear_ref_area,
                an,
                "the plate of the analogue's K",
            )
        }
    };
    Ok(vec![c, phi, k, area])
}

/// With φ from the analogue `an` and a measured τ_max(σ_ref): c = τ_max − σ_ref tan φ (drawn
/// from θ₀ of a fit of `len` parameters), or `c` (the analogue's) with a note if that is < 0.
fn cohesion_from_tau_max(
    ident: &Identified,
    mut c: Field,
    phi_deg: f64,
    an: &SoilRecord,
    len: usize,
) -> Field {
    let (Some(s), Some(e)) = (
        &ident.shear,
        ident.estimate("tau_max_pa").filter(|e| e.identifiable),
    ) else {
        return c;
    };
    let tau = e.value.unwrap_or(0.0);
    let sigma_tan = s.sigma_ref_pa * phi_deg.to_radians().tan();
    if tau - sigma_tan >= 0.0 {
        return Field {
            key: "cohesion_pa",
            value: tau - sigma_tan,
            range: None,
            analogue: Some(format!(
                "tau_max - sigma tan(phi): the data pin tau_max = {} Pa at sigma = {:.0} Pa; phi from analogue {}",
                short(tau),
                s.sigma_ref_pa,
                an.id
            )),
            draw: Some(Draw::Shear(unit(len, 0), -sigma_tan)),
        };
    }
    c.analogue = c.analogue.map(|note| {
        format!(
            "{note}; the measured tau_max = {} Pa at sigma = {:.0} Pa is below sigma tan(phi) of the analogue, so c is the analogue's too",
            short(tau),
            s.sigma_ref_pa
        )
    });
    c
}

/// δ and c_a of a record from recordings: the analogue's, which the strokes' LPTPT force
/// assumed (c_a in the analogue's proportion to c, as the fit's soil has it).
fn interface_fields(fields: &[Field], a: &SoilRecord) -> Vec<Field> {
    let why = "the strokes' LPTPT force was fitted with the analogue's soil-leg interface";
    let c = fields
        .iter()
        .find(|f| f.key == "cohesion_pa")
        .map_or(a.soil.cohesion, |f| f.value.max(0.0));
    let adhesion = if a.soil.cohesion > 0.0 {
        a.soil.adhesion * c / a.soil.cohesion
    } else {
        a.soil.adhesion
    };
    vec![
        from_analogue(
            "soil_tool_friction_deg",
            a.soil.soil_tool_friction.to_degrees(),
            a,
            why,
        ),
        from_analogue(
            "adhesion_pa",
            adhesion,
            a,
            &format!("{why} (c_a / c as the analogue's)"),
        ),
    ]
}

/// The record's text.
/// `profile`: the intervals are profile-likelihood ones.
fn render(fields: &[Field], meta: &RecordMeta, files: &str, profile: bool) -> anyhow::Result<String> {
    let class = match (&meta.class, meta.analogue) {
        (Some(c), _) => c.clone(),
        (None, Some(a)) => a.class.clone(),
        (None, None) => "identified".into(),
    };
    let mut t =
        String::from("# Written by `testbed-sim identify`: pass this file with --soils.\n\n[[soil]]\n");
    let q = |s: &str| toml::Value::String(s.to_string()).to_string();
    for (k, v) in [
        ("id", &meta.id),
        ("name", &meta.name),
        ("body", &meta.body),
        ("kind", &meta.kind),
        ("class", &class),
        ("confidence", &meta.confidence),
    ] {
        writeln!(t, "{k} = {}", q(v))?;
    }
    let interface = fields.iter().any(|f| f.key == "soil_tool_friction_deg");
    let how = if interface {
        "Huber fits of the recordings, bias-corrected by re-simulating them (indirect inference)"
    } else if profile {
        "Huber fit, profile-likelihood 95 % intervals"
    } else {
        "Huber fit, sandwich 95 % intervals"
    };
    writeln!(
        t,
        "source = {}",
        q(&format!("identified from {files} (testbed-sim identify: {how})"))
    )?;
    let notes = if interface {
        "soil_tool_friction_deg and adhesion_pa are the analogue's, as the strokes' fit assumed"
    } else {
        "soil_tool_friction_deg and adhesion_pa are not measured by plate or shear tests: the model's defaults apply (delta = 2 phi / 3, c_a = 0.5 c)"
    };
    writeln!(t, "notes = {}", q(notes))?;
    for f in fields {
        writeln!(t, "{} = {:?}", f.key, f.value)?;
    }
    let ranges: Vec<String> = fields
        .iter()
        .filter_map(|f| f.range.map(|[lo, hi]| format!("{} = [{lo:?}, {hi:?}]", f.key)))
        .collect();
    if !ranges.is_empty() {
        writeln!(t, "range = {{ {} }}", ranges.join(", "))?;
    }
    let analogues: Vec<&Field> = fields.iter().filter(|f| f.analogue.is_some()).collect();
    if !analogues.is_empty() {
        t.push_str("\n[soil.analogue]\n");
        for f in analogues {
            writeln!(t, "{} = {}", f.key, q(f.analogue.as_deref().unwrap_or("")))?;
        }
    }
    Ok(t)
}
