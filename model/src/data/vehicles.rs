//! `vehicles.toml`: the reference vehicles.
//!
//! One `[[vehicle]]` table each. Lengths in metres, angles in degrees, mass in kg. Unknown keys
//! are rejected; dimensions not taken from the `source` are named in `[vehicle.analogue]`.

use std::collections::BTreeMap;

use serde::Deserialize;
use toml::Spanned;

use super::FileText;
use super::error::DataError;
use super::lookup::{LookupError, close_matches};
use crate::terramech::{FootShape, Gait, LegGeometry, Vehicle};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    #[serde(default)]
    vehicle: Vec<RawVehicle>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFoot {
    shape: Spanned<String>,
    length_m: Option<Spanned<f64>>,
    width_m: Option<Spanned<f64>>,
    radius_m: Option<Spanned<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawVehicle {
    id: Spanned<String>,
    name: String,
    mass_kg: Spanned<f64>,
    legs: Spanned<i64>,
    foot: Spanned<RawFoot>,
    leg_width_m: Spanned<f64>,
    stepping_angle_deg: Spanned<f64>,
    gaits: Spanned<Vec<String>>,
    confidence: Spanned<String>,
    source: String,
    #[serde(default)]
    notes: String,
    #[serde(default)]
    analogue: BTreeMap<String, String>,
    #[serde(default)]
    rover: Option<super::rover::RawRover>,
}

/// Fields a `[vehicle.analogue]` table may name (and [`super::rover::ROVER_ANALOGUE_FIELDS`]).
const ANALOGUE_FIELDS: [&str; 5] = ["mass_kg", "legs", "foot", "leg_width_m", "stepping_angle_deg"];

/// One reference vehicle: the model constants and where they come from.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleRecord {
    /// Unique id (e.g. `safer-1`).
    pub id: String,
    /// Human-readable name.
    pub name: String,
    /// Confidence tag.
    pub confidence: String,
    /// Source of the record's own values.
    pub source: String,
    /// Free notes.
    pub notes: String,
    /// Field → the analogue or assumption the value comes from.
    pub analogue: BTreeMap<String, String>,
    /// The model constants.
    pub vehicle: Vehicle,
    /// The walking body, for the rover commands (`None`: they refuse the vehicle).
    pub rover: Option<super::rover::Rover>,
}

/// The vehicles of one file, in file order.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleDb {
    /// Where the records came from.
    pub file: String,
    /// The records.
    pub records: Vec<VehicleRecord>,
}

impl VehicleDb {
    /// The compiled-in database.
    pub fn builtin() -> VehicleDb {
        VehicleDb::parse("<built-in assets/vehicles.toml>", super::BUILTIN_VEHICLES)
            .expect("the built-in vehicle database is checked by the test suite")
    }

    /// Reads a vehicle file from disk.
    pub fn load(path: &std::path::Path) -> Result<VehicleDb, DataError> {
        FileText::load(path, "vehicle", VehicleDb::parse)
    }

    /// Parses and validates vehicle-file text; `file` names it in errors.
    pub fn parse(file: &str, text: &str) -> Result<VehicleDb, DataError> {
        let src = FileText { file, text };
        let raw: RawFile = src.parse()?;
        if raw.vehicle.is_empty() {
            return Err(src.whole("no [[vehicle]] records".into()));
        }
        let mut records: Vec<VehicleRecord> = Vec::new();
        for r in raw.vehicle {
            let seen = records.iter().map(|v| v.id.as_str());
            let id = src.check_record("vehicle", &r.id, &r.confidence, seen)?;
            let record = vehicle_record(&src, id, r)?;
            records.push(record);
        }
        Ok(VehicleDb {
            file: file.to_string(),
            records,
        })
    }

    /// The record with `id`, or an error listing close matches.
    pub fn get(&self, id: &str) -> Result<&VehicleRecord, LookupError> {
        self.records
            .iter()
            .find(|r| r.id == id)
            .ok_or_else(|| LookupError {
                kind: "vehicle",
                id: id.to_string(),
                suggestions: close_matches(id, self.records.iter().map(|r| r.id.as_str())),
            })
    }
}

/// One record, checked: analogue fields, leg count, foot, gaits and the model's domain.
fn vehicle_record(src: &FileText, id: String, r: RawVehicle) -> Result<VehicleRecord, DataError> {
    let known = |k: &str| ANALOGUE_FIELDS.contains(&k) || super::rover::ROVER_ANALOGUE_FIELDS.contains(&k);
    if let Some(k) = r.analogue.keys().find(|k| !known(k)) {
        let message = format!(
            "vehicle '{id}' analogue names unknown field '{k}': allowed {}, {}",
            ANALOGUE_FIELDS.join(", "),
            super::rover::ROVER_ANALOGUE_FIELDS.join(", ")
        );
        return Err(src.err(r.id.span(), message));
    }
    let legs = *r.legs.get_ref();
    if !(2..=64).contains(&legs) {
        let message = format!("vehicle '{id}' field legs = {legs}: allowed an integer in [2, 64]");
        return Err(src.err(r.legs.span(), message));
    }
    let foot_span = r.foot.span();
    let f = r.foot.get_ref();
    let vehicle = Vehicle {
        mass: *r.mass_kg.get_ref(),
        legs: legs as u32,
        leg: LegGeometry {
            foot: foot(src, &id, f, &foot_span)?,
            leg_width: *r.leg_width_m.get_ref(),
        },
        stepping_angle: r.stepping_angle_deg.get_ref().to_radians(),
        gaits: gaits(src, &id, &r.gaits, legs as u32)?,
    };
    if let Err(e) = vehicle.validate() {
        let span = match e.field.as_str() {
            "mass_kg" => r.mass_kg.span(),
            "leg_width_m" => r.leg_width_m.span(),
            "stepping_angle_deg" => r.stepping_angle_deg.span(),
            "foot_length_m" => f.length_m.as_ref().map_or(foot_span.clone(), |v| v.span()),
            "foot_width_m" => f.width_m.as_ref().map_or(foot_span.clone(), |v| v.span()),
            "foot_radius_m" => f.radius_m.as_ref().map_or(foot_span.clone(), |v| v.span()),
            _ => r.id.span(),
        };
        return Err(src.err(span, format!("vehicle '{id}' field {e}")));
    }
    let rover = match r.rover {
        Some(raw) => Some(super::rover::rover(
            src,
            &id,
            raw,
            vehicle.legs,
            vehicle.mass,
            &r.analogue,
        )?),
        None => None,
    };
    Ok(VehicleRecord {
        id,
        name: r.name,
        confidence: r.confidence.into_inner(),
        source: r.source,
        notes: r.notes,
        analogue: r.analogue,
        vehicle,
        rover,
    })
}

/// The foot: a rectangle or a circle, with the sizes its shape needs.
fn foot(
    src: &FileText,
    id: &str,
    f: &RawFoot,
    span: &std::ops::Range<usize>,
) -> Result<FootShape, DataError> {
    let need = |v: &Option<Spanned<f64>>, name: &str| -> Result<f64, DataError> {
        v.as_ref().map(|s| *s.get_ref()).ok_or_else(|| {
            let message = format!(
                "vehicle '{id}' foot: missing field {name} for shape '{}'",
                f.shape.get_ref()
            );
            src.err(span.clone(), message)
        })
    };
    match f.shape.get_ref().as_str() {
        "rectangle" => Ok(FootShape::Rectangle {
            length: need(&f.length_m, "length_m")?,
            width: need(&f.width_m, "width_m")?,
        }),
        "circle" => Ok(FootShape::Circle {
            radius: need(&f.radius_m, "radius_m")?,
        }),
        other => {
            let message = format!("vehicle '{id}' field foot.shape = '{other}': allowed rectangle, circle");
            Err(src.err(f.shape.span(), message))
        }
    }
}

/// The gaits: at least one, each leaving a leg in stance with `legs` legs.
fn gaits(src: &FileText, id: &str, raw: &Spanned<Vec<String>>, legs: u32) -> Result<Vec<Gait>, DataError> {
    let mut gaits = Vec::new();
    for g in raw.get_ref() {
        let gait: Gait = g
            .parse()
            .map_err(|e: String| src.err(raw.span(), format!("vehicle '{id}' field gaits: {e}")))?;
        if gait.legs_in_stance(legs) == 0 {
            let message = format!("vehicle '{id}': gait {gait} leaves no leg in stance with {legs} legs");
            return Err(src.err(raw.span(), message));
        }
        gaits.push(gait);
    }
    if gaits.is_empty() {
        let message = format!("vehicle '{id}' field gaits: list at least one of wave, ripple, tripod");
        return Err(src.err(raw.span(), message));
    }
    Ok(gaits)
}
