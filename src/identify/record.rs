//! The identification as a soil-database record (`assets/soils.toml` format) and as JSON.
//!
//! A value the data identify is written with its 95 % interval as its `range`. A value they
//! do not is taken from the analogue soil and named under `[soil.analogue]` with the reason;
//! where the data pin a combination (k_eq = k_c/b + k_φ, τ_max = c + σ tan φ), the analogue
//! supplies only the split and the record keeps the combination. A fit that needs a negative
//! modulus or cohesion is not a soil and is not written.

use std::fmt::Write;

use anyhow::bail;
use serde::Serialize;

use super::plate::PlateResult;
use super::shear::ShearResult;
use super::{Estimate, short};
use crate::data::SoilRecord;

/// Everything identified from one set of files.
#[derive(Debug, Clone, Serialize)]
pub struct Identified {
    /// The input files.
    pub files: Vec<String>,
    /// From the plate tests.
    pub plate: Option<PlateResult>,
    /// From the shear tests.
    pub shear: Option<ShearResult>,
}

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
}

/// One field of the record: its value, range and where it comes from.
struct Field {
    key: &'static str,
    value: f64,
    range: Option<[f64; 2]>,
    analogue: Option<String>,
}

impl Identified {
    fn estimate(&self, name: &str) -> Option<&Estimate> {
        let p = self.plate.iter().flat_map(|r| &r.parameters);
        let s = self.shear.iter().flat_map(|r| &r.parameters);
        p.chain(s).find(|e| e.name == name)
    }
}

/// The record as `soils.toml` text, checked by parsing it back.
pub fn soil_record(ident: &Identified, meta: &RecordMeta) -> anyhow::Result<String> {
    let negative: Vec<String> = ident
        .plate
        .iter()
        .flat_map(|r| &r.parameters)
        .chain(ident.shear.iter().flat_map(|r| &r.parameters))
        .filter(|e| e.reason.contains(super::NOT_A_SOIL))
        .map(|e| format!("{}: {}", e.name, e.reason))
        .collect();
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
    let text = verdicts(ident) + &render(&fields, meta, &files)?;
    crate::data::SoilDb::parse("identified record", &text)
        .map_err(|e| anyhow::anyhow!("the identified record does not validate: {e}"))?;
    Ok(text)
}

/// Every estimate as a comment line: value, 95 % interval, verdict and reason.
fn verdicts(ident: &Identified) -> String {
    let mut t =
        String::from("# What the data identify (value +/- 95 % interval half-width: verdict, reason):\n");
    let all = ident.plate.iter().flat_map(|r| &r.parameters);
    for e in all.chain(ident.shear.iter().flat_map(|r| &r.parameters)) {
        let value = match (e.value, e.interval()) {
            (Some(v), Some([lo, hi])) => format!("{} +/- {} {}", short(v), short(0.5 * (hi - lo)), e.unit),
            (Some(v), None) => format!("{} {}", short(v), e.unit),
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
    }
}

/// kc, kphi, n: one group, since the moduli's units depend on n. All three from the data
/// when they identify them; else, with n and k_eq identified, k_eq split at b_ref in the
/// analogue's proportion (the measured stiffness kept); else all three from the analogue.
fn bekker_fields(ident: &Identified, meta: &RecordMeta, files: &str) -> anyhow::Result<Vec<Field>> {
    let est = |name: &str| ident.estimate(name).filter(|e| e.identifiable);
    if let (Some(kc), Some(kphi), Some(n)) = (est("kc"), est("kphi"), est("n")) {
        return Ok(vec![
            identified("kc", kc),
            identified("kphi", kphi),
            identified("n", n),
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
        };
        return Ok(vec![
            split("kc", f * k * b, "kc/b share"),
            split("kphi", (1.0 - f) * k, "kphi share"),
            identified("n", n),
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
    let get = |key: &'static str, a_value: Option<f64>| -> anyhow::Result<Field> {
        match ident.estimate(key) {
            Some(e) if e.identifiable => Ok(identified(key, e)),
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
    let s_ref = ident.shear.as_ref().map_or(0.0, |s| s.sigma_ref_pa);
    if let (Some(s), Some(e), Some(an)) = (&ident.shear, ident.estimate("tau_max_pa"), a)
        && c.analogue.is_some()
        && phi.analogue.is_some()
        && e.identifiable
    {
        let rest = e.value.unwrap_or(0.0) - s.sigma_ref_pa * phi.value.to_radians().tan();
        if rest >= 0.0 {
            c = Field {
                key: "cohesion_pa",
                value: rest,
                range: None,
                analogue: Some(format!(
                    "tau_max - sigma tan(phi): the data pin tau_max = {} Pa at sigma = {:.0} Pa; phi from analogue {}",
                    short(e.value.unwrap_or(0.0)),
                    s.sigma_ref_pa,
                    an.id
                )),
            };
        } else {
            c.analogue = c.analogue.map(|s| {
                format!("{s}; the measured tau_max = {} Pa at sigma = {:.0} Pa is below sigma tan(phi) of the analogue, so c is the analogue's too", short(e.value.unwrap_or(0.0)), s_ref)
            });
        }
    }
    let area = match (&ident.shear, k.analogue.is_none()) {
        (Some(s), true) => Field {
            key: "k_ref_plate_area_m2",
            value: s.plate_area_m2,
            range: None,
            analogue: None,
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

/// The record's text.
fn render(fields: &[Field], meta: &RecordMeta, files: &str) -> anyhow::Result<String> {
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
    writeln!(
        t,
        "source = {}",
        q(&format!(
            "identified from {files} (testbed-sim identify: Huber fit, sandwich 95 % intervals)"
        ))
    )?;
    writeln!(
        t,
        "notes = {}",
        q(
            "soil_tool_friction_deg and adhesion_pa are not measured by plate or shear tests: the model's defaults apply (delta = 2 phi / 3, c_a = 0.5 c)"
        )
    )?;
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
