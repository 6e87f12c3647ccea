//! The soil and vehicle databases.
//!
//! Both are TOML files a user can copy and extend (`assets/soils.toml`, `assets/vehicles.toml`;
//! the built-in copies are compiled into the binary). Values are SI, angles in degrees; this is
//! the edge where degrees become radians. Every number carries a source, or is listed in the
//! record's `analogue` table with the analogue or assumption it comes from.
//!
//! Errors name the file, the line and the field ([`DataError`]).

mod error;
mod lookup;
mod rover;
mod soils;
pub mod table1;
mod vehicles;

pub use error::DataError;
pub use lookup::{LookupError, close_matches};
pub use rover::{ROVER_ANALOGUE_FIELDS, Rover, RoverJoint, RoverLink};
pub use soils::{DEFAULT_ADHESION_OVER_COHESION, DEFAULT_DELTA_OVER_PHI, NUMERIC_FIELDS, SoilDb, SoilRecord};
pub use vehicles::{VehicleDb, VehicleRecord};

/// The built-in soil database text (`assets/soils.toml`).
pub const BUILTIN_SOILS: &str = include_str!("../../../assets/soils.toml");
/// The built-in vehicle database text (`assets/vehicles.toml`).
pub const BUILTIN_VEHICLES: &str = include_str!("../../../assets/vehicles.toml");

/// A database file's name and text: errors that point at its lines, and the checks every
/// record shares. The soil and vehicle loaders are built on it.
pub struct FileText<'a> {
    /// The file, as errors name it.
    pub file: &'a str,
    /// Its text.
    pub text: &'a str,
}

impl<'a> FileText<'a> {
    /// Reads `path` (a `kind` file, e.g. "soil"); the text is returned for `FileText`.
    pub fn read(path: &std::path::Path, kind: &str) -> Result<(String, String), DataError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| DataError {
            file: file.clone(),
            line: None,
            message: format!("cannot read {kind} file: {e}"),
        })?;
        Ok((file, text))
    }

    /// Reads the `kind` file at `path` and parses it with `parse`, which takes the file's name
    /// and text (what every database's `load` does).
    pub fn load<T>(
        path: &std::path::Path,
        kind: &str,
        parse: impl FnOnce(&str, &str) -> Result<T, DataError>,
    ) -> Result<T, DataError> {
        let (file, text) = FileText::read(path, kind)?;
        parse(&file, &text)
    }

    /// Deserialises the whole file; a TOML error names its line and key.
    pub fn parse<T: serde::de::DeserializeOwned>(&self) -> Result<T, DataError> {
        toml::from_str(self.text).map_err(|e| DataError::from_toml(self.file, self.text, &e))
    }

    /// An error at the line where `span` starts.
    pub fn err(&self, span: std::ops::Range<usize>, message: String) -> DataError {
        DataError {
            file: self.file.to_string(),
            line: Some(line_of(self.text, span.start)),
            message,
        }
    }

    /// An error about the whole file.
    pub fn whole(&self, message: String) -> DataError {
        DataError {
            file: self.file.to_string(),
            line: None,
            message,
        }
    }

    /// The checks every `kind` record shares: an id that is not empty and not among `seen`,
    /// and a known confidence tag. Returns the id.
    pub fn check_record<'s>(
        &self,
        kind: &str,
        id: &toml::Spanned<String>,
        confidence: &toml::Spanned<String>,
        mut seen: impl Iterator<Item = &'s str>,
    ) -> Result<String, DataError> {
        let name = id.get_ref();
        if name.is_empty() {
            return Err(self.err(id.span(), format!("{kind} id must not be empty")));
        }
        if seen.any(|s| s == name) {
            return Err(self.err(id.span(), format!("duplicate {kind} id '{name}'")));
        }
        if !CONFIDENCE_TAGS.contains(&confidence.get_ref().as_str()) {
            let message = format!(
                "{kind} '{name}' field confidence = '{}': allowed {}",
                confidence.get_ref(),
                CONFIDENCE_TAGS.join(", ")
            );
            return Err(self.err(confidence.span(), message));
        }
        Ok(name.clone())
    }
}

/// Confidence tags of a record: how far its values were checked against their source.
pub const CONFIDENCE_TAGS: [&str; 4] = ["verified", "secondary", "unverified", "assumption"];

/// 1-based line number of byte `offset` in `text`.
pub fn line_of(text: &str, offset: usize) -> usize {
    text.as_bytes()[..offset.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// Gravity of a soil's `body` (`earth`, `mars`, `moon`) [m/s²], if it has a preset.
pub fn body_gravity(body: &str) -> Option<f64> {
    use crate::terramech::gravity;
    match body {
        "earth" => Some(gravity::EARTH),
        "mars" => Some(gravity::MARS),
        "moon" => Some(gravity::MOON),
        _ => None,
    }
}

/// Parses `earth | mars | moon | <m/s²>`; the value must be in (0, 1000].
pub fn parse_gravity(s: &str) -> Result<f64, crate::terramech::ParamError> {
    let g = match body_gravity(s) {
        Some(g) => g,
        None => s.parse::<f64>().map_err(|_| {
            crate::terramech::ParamError::new(
                "gravity",
                f64::NAN,
                format!("earth, mars, moon or a number in m/s² (> 0), not '{s}'"),
            )
        })?,
    };
    crate::terramech::error::check_range("gravity_m_s2", g, 0.0, true, 1000.0, false)?;
    Ok(g)
}
