//! Names that become file names — a scenario's, a validation suite's and its runs' — are plain
//! file stems, so that a file someone sends you cannot choose where outputs are written
//! (`name = "../../x"` or `"/tmp/x"`), nor write a hidden or empty one (`""` gave `out/.mcap`).

/// The longest name admitted [characters].
pub const MAX_LEN: usize = 64;

/// A name that is not a plain file stem.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "{field} = {value:?} is not a plain file name: allowed 1 to {MAX_LEN} characters from \
     A-Z, a-z, 0-9, '_', '-' and '.', not starting with '.' nor ending in '.partial' (the \
     temporary names of outputs)"
)]
pub struct NameError {
    /// The field, as the user wrote it.
    pub field: String,
    /// The rejected name.
    pub value: String,
}

/// Checks that `value` is a plain file stem (see [`NameError`]).
pub fn check_file_stem(field: &str, value: &str) -> Result<(), NameError> {
    let allowed = |c: char| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.');
    let ok = !value.is_empty()
        && value.chars().count() <= MAX_LEN
        && !value.starts_with('.')
        && !value.ends_with(".partial")
        && value.chars().all(allowed);
    if ok {
        Ok(())
    } else {
        Err(NameError {
            field: field.to_string(),
            value: value.to_string(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // Traversals, absolute paths, separators, hidden and empty names are refused; ordinary
    // names (the shipped scenarios' and suites') pass.
    #[test]
    fn only_plain_stems_pass() {
        for bad in [
            "",
            ".",
            "..",
            "../x",
            "../../../tmp/x",
            "/tmp/x",
            "a/b",
            "a\\b",
            ".hidden",
            "a b",
            "x\0",
            "é",
        ] {
            assert!(check_file_stem("name", bad).is_err(), "{bad:?}");
        }
        assert!(check_file_stem("name", &"a".repeat(MAX_LEN + 1)).is_err());
        assert!(
            check_file_stem("name", "run.partial").is_err(),
            "an output's temporary name"
        );

        for good in [
            "braked_slope",
            "gait_braked_level",
            "default",
            "free_5deg",
            "v1.2-run",
            &"a".repeat(MAX_LEN),
        ] {
            assert!(check_file_stem("name", good).is_ok(), "{good:?}");
        }
    }
}
