//! G2, regression: the simulator's own curves, committed next to the suite
//! (`baseline/<suite>.json`) and changed only by `validate --bless`, which prints what moved.
//! It catches change, not error: a law that was wrong when blessed stays wrong (G3 and G4 are
//! what see errors).

use std::path::{Path, PathBuf};

use anyhow::Context;
use serde::{Deserialize, Serialize};

use super::SuiteResult;

/// Relative change of a measured point that counts as a regression. The simulation is
/// deterministic for a given binary; this leaves room for another compiler or CPU rounding
/// differently, nothing more.
pub const TOLERANCE: f64 = 1e-3;

/// A suite's measured curves.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Baseline {
    /// Suite name.
    pub suite: String,
    /// Per curve (`soil / foot / kind`): (slip, measured) of every point.
    pub curves: Vec<(String, Vec<(f64, f64)>)>,
}

/// One measured value that moved.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Change {
    /// The curve, and the point's slip (`None`: a curve added or removed).
    pub curve: String,
    /// See `curve`.
    pub slip: Option<f64>,
    /// Before and after.
    pub old: f64,
    /// See `old`.
    pub new: f64,
}

impl Baseline {
    /// The measured curves of a suite's result.
    pub fn of(r: &SuiteResult) -> Baseline {
        Baseline {
            suite: r.suite.clone(),
            curves: r
                .curves
                .iter()
                .map(|c| (c.label(), c.points.iter().map(|p| (p.slip, p.measured)).collect()))
                .collect(),
        }
    }

    /// Where the baseline of the suite in `suite_file` lives.
    pub fn path(suite_file: &Path, suite: &str) -> PathBuf {
        let dir = suite_file.parent().unwrap_or(Path::new("."));
        dir.join("baseline").join(format!("{suite}.json"))
    }

    /// Reads a baseline; `None` when there is none.
    pub fn read(path: &Path) -> anyhow::Result<Option<Baseline>> {
        if !path.exists() {
            return Ok(None);
        }
        let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        let b =
            serde_json::from_str(&text).with_context(|| format!("parsing baseline {}", path.display()))?;
        Ok(Some(b))
    }

    /// Writes the baseline (to a temporary file renamed over the old one).
    pub fn write(&self, path: &Path) -> anyhow::Result<()> {
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
        crate::output::write(path, serde_json::to_string_pretty(self)? + "\n")
    }

    /// What moved from `self` to `new` by more than [`TOLERANCE`] (relative), and the curves
    /// added or removed.
    pub fn changes(&self, new: &Baseline) -> Vec<Change> {
        let mut out = Vec::new();
        for (label, pts) in &new.curves {
            let Some((_, old)) = self.curves.iter().find(|(l, _)| l == label) else {
                out.push(Change {
                    curve: label.clone(),
                    slip: None,
                    old: f64::NAN,
                    new: pts.len() as f64,
                });
                continue;
            };
            if old.len() != pts.len() {
                out.push(Change {
                    curve: label.clone(),
                    slip: None,
                    old: old.len() as f64,
                    new: pts.len() as f64,
                });
                continue;
            }
            for (&(_, a), &(slip, b)) in old.iter().zip(pts) {
                if !((b - a).abs() <= TOLERANCE * a.abs().max(1e-12)) {
                    out.push(Change {
                        curve: label.clone(),
                        slip: Some(slip),
                        old: a,
                        new: b,
                    });
                }
            }
        }
        for (label, pts) in &self.curves {
            if !new.curves.iter().any(|(l, _)| l == label) {
                out.push(Change {
                    curve: label.clone(),
                    slip: None,
                    old: pts.len() as f64,
                    new: f64::NAN,
                });
            }
        }
        out
    }
}

/// The changes as text, one line each.
pub fn diff_text(changes: &[Change]) -> String {
    let mut s = String::new();
    for c in changes {
        let line = match c.slip {
            Some(i) => format!(
                "  {} at slip {i:.3}: {:.6e} -> {:.6e} ({:+.3} %)\n",
                c.curve,
                c.old,
                c.new,
                100.0 * (c.new / c.old - 1.0)
            ),
            None => format!("  {}: {} points -> {} points\n", c.curve, c.old, c.new),
        };
        s.push_str(&line);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn base(v: f64) -> Baseline {
        Baseline {
            suite: "s".into(),
            curves: vec![("a / b / force-slip".into(), vec![(0.5, 1.0), (0.9, v)])],
        }
    }

    // A point that moves by more than the tolerance is a change, named with its slip; one
    // within it is not; a curve that appears is.
    #[test]
    fn changes_name_what_moved() {
        assert!(base(2.0).changes(&base(2.0 * (1.0 + 0.5 * TOLERANCE))).is_empty());
        let c = base(2.0).changes(&base(2.1));
        assert_eq!(
            c,
            vec![Change {
                curve: "a / b / force-slip".into(),
                slip: Some(0.9),
                old: 2.0,
                new: 2.1
            }]
        );
        let mut more = base(2.0);
        more.curves
            .push(("c / d / static-sinkage".into(), vec![(0.0, 1.0)]));
        assert_eq!(base(2.0).changes(&more).len(), 1);
        assert_eq!(more.changes(&base(2.0)).len(), 1);
        assert!(
            diff_text(&c).contains("slip 0.900: 2.000000e0 -> 2.100000e0 (+5.000 %)"),
            "{}",
            diff_text(&c)
        );
    }
}
