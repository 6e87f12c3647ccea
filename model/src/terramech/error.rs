//! Parameter validation errors of the analytic model.
//!
//! The model never panics on bad input: every public entry point that takes user-supplied
//! numbers validates them first and reports the field, the value and what is allowed.

use std::fmt;

/// An input outside the domain of a soil law.
///
/// `field` names the parameter as the user wrote it (e.g. `friction_angle_deg`), `value` is the
/// value in the units the user gave it, and `allowed` describes the admissible range.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamError {
    /// Name of the offending field, in user-facing units (e.g. `slip`, `sinkage_mm`).
    pub field: String,
    /// The rejected value, in the units of `field`.
    pub value: f64,
    /// The admissible range, in words (e.g. "a number in [0, 1]").
    pub allowed: String,
}

impl ParamError {
    /// Builds an error for `field = value`, admissible range `allowed`.
    pub fn new(field: impl Into<String>, value: f64, allowed: impl Into<String>) -> Self {
        ParamError {
            field: field.into(),
            value,
            allowed: allowed.into(),
        }
    }
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} = {} is out of range: allowed {}",
            self.field,
            fmt_value(self.value),
            self.allowed
        )
    }
}

impl std::error::Error for ParamError {}

/// Formats a value so NaN and infinities read as such rather than as Rust debug text.
fn fmt_value(v: f64) -> String {
    if v.is_nan() {
        "NaN".to_string()
    } else if v.is_infinite() {
        if v > 0.0 { "inf".into() } else { "-inf".into() }
    } else {
        format!("{v}")
    }
}

/// Checks that `value` is finite and lies in `[lo, hi]` (either bound may be open).
pub fn check_range(
    field: &str,
    value: f64,
    lo: f64,
    lo_open: bool,
    hi: f64,
    hi_open: bool,
) -> Result<(), ParamError> {
    let above = if lo_open { value > lo } else { value >= lo };
    let below = if hi_open { value < hi } else { value <= hi };
    if value.is_finite() && above && below {
        return Ok(());
    }
    let lb = if lo_open { '(' } else { '[' };
    let rb = if hi_open { ')' } else { ']' };
    let hi_txt = if hi.is_infinite() {
        "inf".to_string()
    } else {
        format!("{hi}")
    };
    Err(ParamError::new(
        field,
        value,
        format!("a finite number in {lb}{lo}, {hi_txt}{rb}"),
    ))
}

/// Checks that `value` is finite and strictly positive.
pub fn check_positive(field: &str, value: f64) -> Result<(), ParamError> {
    check_range(field, value, 0.0, true, f64::INFINITY, true)
}

/// Checks that `value` is finite and non-negative.
pub fn check_non_negative(field: &str, value: f64) -> Result<(), ParamError> {
    check_range(field, value, 0.0, false, f64::INFINITY, true)
}
