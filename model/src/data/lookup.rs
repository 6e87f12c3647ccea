//! Look-up by id with "did you mean" suggestions.

use std::fmt;

/// An id that is not in a database.
#[derive(Debug, Clone, PartialEq)]
pub struct LookupError {
    /// `soil` or `vehicle`.
    pub kind: &'static str,
    /// The id asked for.
    pub id: String,
    /// The closest known ids, best first (may be empty).
    pub suggestions: Vec<String>,
}

impl fmt::Display for LookupError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "unknown {} '{}'", self.kind, self.id)?;
        if self.suggestions.is_empty() {
            write!(f, " (run `testbed-sim {}s` for the list)", self.kind)
        } else {
            write!(f, "; did you mean: {}?", self.suggestions.join(", "))
        }
    }
}

impl std::error::Error for LookupError {}

/// Up to five known ids close to `id`: containing it, or similar by Jaro–Winkler ≥ 0.75.
pub fn close_matches<'a>(id: &str, known: impl Iterator<Item = &'a str>) -> Vec<String> {
    let needle = id.to_lowercase();
    let mut scored: Vec<(f64, &str)> = known
        .map(|k| {
            let kl = k.to_lowercase();
            let contains = !needle.is_empty() && (kl.contains(&needle) || needle.contains(&kl));
            let s = strsim::jaro_winkler(&needle, &kl) + if contains { 1.0 } else { 0.0 };
            (s, k)
        })
        .filter(|(s, _)| *s >= 0.75)
        .collect();
    scored.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(b.1)));
    scored.into_iter().take(5).map(|(_, k)| k.to_string()).collect()
}
