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
mod soils;
pub mod table1;
mod vehicles;

pub use error::DataError;
pub use lookup::{LookupError, close_matches};
pub use soils::{SoilDb, SoilRecord};
pub use vehicles::{VehicleDb, VehicleRecord};

/// The built-in soil database text (`assets/soils.toml`).
pub const BUILTIN_SOILS: &str = include_str!("../../assets/soils.toml");
/// The built-in vehicle database text (`assets/vehicles.toml`).
pub const BUILTIN_VEHICLES: &str = include_str!("../../assets/vehicles.toml");

/// 1-based line number of byte `offset` in `text`.
pub(crate) fn line_of(text: &str, offset: usize) -> usize {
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
