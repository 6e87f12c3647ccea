//! The statistics the readings are reduced with: least-squares slopes (one of points in hand,
//! one kept as points come) and accelerations, and the normal quantile of a 95 % interval.

/// The standard normal's 97.5 % quantile: a 95 % two-sided interval is ± this many σ.
pub const Z95: f64 = 1.959_963_984_540_054;

/// Least-squares slope of (t, y) pairs [y per s]; `None` with fewer than two distinct times.
pub fn slope(points: impl Iterator<Item = (f64, f64)>) -> Option<f64> {
    let mut s = RunningSlope::default();
    points.for_each(|(t, y)| s.add(t, y));
    s.value()
}

/// The sums of a least-squares slope of (t, y), kept as the points come (the on-line
/// estimator's stroke window).
#[derive(Debug, Clone, Copy, Default)]
pub struct RunningSlope {
    n: f64,
    st: f64,
    sy: f64,
    stt: f64,
    sty: f64,
}

impl RunningSlope {
    /// Adds a point.
    pub fn add(&mut self, t: f64, y: f64) {
        self.n += 1.0;
        self.st += t;
        self.sy += y;
        self.stt += t * t;
        self.sty += t * y;
    }

    /// Points added.
    pub fn count(&self) -> usize {
        self.n as usize
    }

    /// The slope [y per s]; `None` with fewer than two distinct times.
    pub fn value(&self) -> Option<f64> {
        let d = self.n * self.stt - self.st * self.st;
        (self.n >= 2.0 && d > 0.0).then(|| (self.n * self.sty - self.st * self.sy) / d)
    }
}

/// Least-squares fit of y = y₀ + v t + ½ a t²; returns a [y per s²].
pub fn acceleration(points: &[(f64, f64)]) -> Option<f64> {
    if points.len() < 3 {
        return None;
    }
    // Normal equations of the basis (1, t, t²/2), centred in t for conditioning.
    let tm = points.iter().map(|p| p.0).sum::<f64>() / points.len() as f64;
    let mut m = [[0.0f64; 3]; 3];
    let mut b = [0.0f64; 3];
    for &(t, y) in points {
        let s = t - tm;
        let phi = [1.0, s, 0.5 * s * s];
        for i in 0..3 {
            b[i] += phi[i] * y;
            for j in 0..3 {
                m[i][j] += phi[i] * phi[j];
            }
        }
    }
    // y(t) about tm has the same second derivative, so a is the t²/2 coefficient.
    solve3(m, b).map(|x| x[2])
}

/// Gaussian elimination with partial pivoting on a 3 × 3 system.
fn solve3(mut m: [[f64; 3]; 3], mut b: [f64; 3]) -> Option<[f64; 3]> {
    for c in 0..3 {
        let p = (c..3).max_by(|&i, &j| m[i][c].abs().total_cmp(&m[j][c].abs()))?;
        if m[p][c].abs() < 1e-300 {
            return None;
        }
        m.swap(c, p);
        b.swap(c, p);
        for r in c + 1..3 {
            let f = m[r][c] / m[c][c];
            let pivot_row = m[c];
            for (e, p) in m[r].iter_mut().zip(pivot_row).skip(c) {
                *e -= f * p;
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = [0.0; 3];
    for r in (0..3).rev() {
        let s: f64 = (r + 1..3).map(|k| m[r][k] * x[k]).sum();
        x[r] = (b[r] - s) / m[r][r];
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    // Fits recover the coefficients of exact polynomials.
    #[test]
    fn fits_are_exact_on_polynomials() {
        let p: Vec<(f64, f64)> = (0..50)
            .map(|k| {
                let t = 1.0 + 0.01 * k as f64;
                (t, 0.3 - 0.2 * t + 0.5 * 1.7 * t * t)
            })
            .collect();
        assert!((acceleration(&p).unwrap() - 1.7).abs() < 1e-9);
        let q = p.iter().map(|&(t, _)| (t, 2.0 - 0.4 * t));
        assert!((slope(q).unwrap() + 0.4).abs() < 1e-12);
    }
}
