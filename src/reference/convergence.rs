//! Convergence of the reference, measured: the per-pixel difference of two
//! independent estimates (largest of R, G, B), in 8-bit levels. The mean image
//! is off by about half of it.

use serde::Serialize;

/// How far two estimates of the same image are apart, in 8-bit levels.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Convergence {
    /// Largest difference.
    pub max: f64,
    /// 99.9th percentile.
    pub p999: f64,
    /// 99th percentile.
    pub p99: f64,
    /// Mean difference.
    pub mean: f64,
    /// Share of pixels differing by more than half a level.
    pub over_half: f64,
}

/// The `q`-quantile (`0..=1`) of sorted values (nearest rank).
#[must_use]
pub fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let k = ((q * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len()) - 1;
    sorted[k]
}

impl Convergence {
    /// Compares two estimates (linear RGBA in `[0, 1]`), over R, G and B.
    #[must_use]
    pub fn of(a: &[[f32; 4]], b: &[[f32; 4]]) -> Self {
        let mut d: Vec<f64> = a
            .iter()
            .zip(b)
            .map(|(p, q)| {
                (0..3)
                    .map(|c| (f64::from(p[c]) - f64::from(q[c])).abs() * 255.0)
                    .fold(0.0, f64::max)
            })
            .collect();
        if d.is_empty() {
            return Self::default();
        }
        d.sort_by(f64::total_cmp);
        let n = d.len() as f64;
        Self {
            max: d[d.len() - 1],
            p999: quantile(&d, 0.999),
            p99: quantile(&d, 0.99),
            mean: d.iter().sum::<f64>() / n,
            over_half: d.iter().filter(|&&x| x > 0.5).count() as f64 / n,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_and_levels() {
        let a = vec![[0.0f32; 4]; 1000];
        let mut b = a.clone();
        b[0] = [1.0, 0.0, 0.0, 0.0];
        b[1] = [0.0, 2.0 / 255.0, 0.0, 0.0];
        let c = Convergence::of(&a, &b);
        assert!((c.max - 255.0).abs() < 1e-3);
        // 1000 values: the 99.9th percentile is the 999th smallest = 2 levels.
        assert!((c.p999 - 2.0).abs() < 1e-3, "{c:?}");
        assert_eq!(c.p99, 0.0);
        assert!((c.over_half - 0.002).abs() < 1e-12);
    }
}
