//! The filter's lack-of-fit test: its innovations against the variance it predicted for them
//! (the normalised innovation squared, Bar-Shalom, Li & Kirubarajan, *Estimation with
//! Applications to Tracking and Navigation*, 2001, §5.4).
//!
//! At an update the innovation ν = y − h(x⁻), the measurement less its prediction at the
//! state before it, has variance S = H P⁻ Hᵀ + R when the filter's model (the law, its
//! noise, its model error and its prior) describes the data. The updates are a
//! decorrelation time apart, so Σ ν²/S over m updates is then χ²(m), and a sum beyond its
//! 95 % point says the law, the error model or the prior does not describe what the sensors
//! saw: the estimate is then not called identified and the GO/NO-GO waits.
//!
//! **The sum is not χ²(m) here, and the test is conservative.** The filter counts its model
//! error twice, in R at every update and in the floor it keeps under P (the model error is
//! shared by consecutive updates and must not average out), so S runs above the innovations'
//! variance: on `scenarios/estimator_driven.toml` Σ ν²/S / m is 0.2 (0.4 with 10 % proportional
//! noise). It fired in none of 400 runs of a filter whose model is right, and it catches misfits
//! larger than the model error (tests/estimator.rs): it is a guard against a gross misfit, not
//! a calibrated 5 % test. Once it rejects it stays rejected for the run: the data seen contain
//! the misfit whatever comes after, and a later GO would rest on it.

use statrs::distribution::{ChiSquared, ContinuousCDF};

/// The level of the test.
pub const ALPHA: f64 = 0.05;

/// The innovations of the updates so far.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct Innovations {
    /// Σ ν²/S.
    pub chi2: f64,
    /// The updates summed.
    pub count: u32,
    /// Whether the test has rejected at any update so far.
    pub rejected: bool,
}

impl Innovations {
    /// Adds an update's innovation `nu` of predicted variance `s` (> 0).
    pub fn add(&mut self, nu: f64, s: f64) {
        self.chi2 += nu * nu / s;
        self.count += 1;
        self.rejected |= self.rejects();
    }

    /// P(χ²(m) ≥ Σ ν²/S); 1 before any update.
    pub fn p_value(&self) -> f64 {
        match ChiSquared::new(self.count as f64) {
            Ok(d) if self.count > 0 => d.sf(self.chi2),
            _ => 1.0,
        }
    }

    /// Whether the innovations are too large for the filter's model at level [`ALPHA`].
    pub fn rejects(&self) -> bool {
        self.p_value() < ALPHA
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // χ²(1)'s 95 % point is 3.841 and χ²(10)'s 18.307 (NIST/SEMATECH e-Handbook, table
    // 1.3.6.7.4): a sum just under is kept, just over rejected.
    #[test]
    fn the_test_rejects_beyond_the_chi_square_point() {
        let at = |chi2: f64, count: u32| Innovations {
            chi2,
            count,
            rejected: false,
        };
        assert!(!at(3.83, 1).rejects() && at(3.85, 1).rejects());
        assert!(!at(18.29, 10).rejects() && at(18.33, 10).rejects());
        assert_eq!(Innovations::default().p_value(), 1.0);
        let mut i = Innovations::default();
        i.add(2.0, 4.0);
        i.add(-3.0, 1.0);
        assert_eq!((i.chi2, i.count, i.rejected), (10.0, 2, true));
        // Latched: small innovations after a rejection do not clear it.
        for _ in 0..20 {
            i.add(0.0, 1.0);
        }
        assert!(!i.rejects() && i.rejected);
    }
}
