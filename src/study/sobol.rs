//! Variance-based (Sobol) sensitivity indices from a Saltelli design.
//!
//! The design (Saltelli 2002, 2010): two independent base samples A and B of
//! `n` points in the unit cube of the d axes, and for each axis i the matrix
//! AB_i, which is A with column i taken from B. A sweep with
//! `[sampling] method = "saltelli"` evaluates the `n (d + 2)` points in blocks
//! of `d + 2` per base row j: design id `j (d + 2)` is A_j, `+ 1` is B_j,
//! `+ 2 + i` is (AB_i)_j. The estimators, with V the variance of f over A and
//! B together:
//! - first order, Saltelli et al. (2010) eq. (b): `S_i = mean(f(B) (f(AB_i) - f(A))) / V`;
//! - total, Jansen (1999): `ST_i = mean((f(A) - f(AB_i))^2) / (2 V)`.
//!
//! Confidence intervals by bootstrap over the base rows (percentile, rows
//! resampled with replacement, ChaCha8 from a fixed seed so reruns agree).

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Which point of the design a design id is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Point {
    A,
    B,
    /// A with axis i from B.
    AB(usize),
}

/// The base row and kind of design `id` in a design over `axes` axes.
pub(crate) fn locate(id: usize, axes: usize) -> (usize, Point) {
    let block = axes + 2;
    let (row, k) = (id / block, id % block);
    let p = match k {
        0 => Point::A,
        1 => Point::B,
        i => Point::AB(i - 2),
    };
    (row, p)
}

/// Number of designs for `rows` base rows over `axes` axes, or None on
/// overflow.
pub fn designs(rows: usize, axes: usize) -> Option<usize> {
    rows.checked_mul(axes.checked_add(2)?)
}

/// The unit-cube coordinates of design `id`, given the base samples
/// `base(row, dim)` over `2 axes` dimensions (A in `0..axes`, B in
/// `axes..2 axes`; one quasi-random sequence of dimension 2d keeps A and B
/// independent).
pub(crate) fn fractions(id: usize, axes: usize, base: impl Fn(usize, usize) -> f64) -> Vec<f64> {
    let (row, p) = locate(id, axes);
    (0..axes)
        .map(|i| match p {
            Point::A => base(row, i),
            Point::B => base(row, axes + i),
            Point::AB(k) if k == i => base(row, axes + i),
            Point::AB(_) => base(row, i),
        })
        .collect()
}

/// One index with its bootstrap interval.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    pub value: f64,
    pub low: f64,
    pub high: f64,
    /// SALib's `_conf`: the half-width `z sd` of the normal interval at the
    /// confidence, sd the standard deviation of the bootstrap estimates.
    pub conf: f64,
}

/// The standard normal quantile of `p` in (0, 1): Acklam's rational
/// approximation, relative error below 1.2e-9 (plenty for an interval).
pub(crate) fn normal_quantile(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969683028665376e1,
        2.209460984245205e2,
        -2.759285104469687e2,
        1.38357751867269e2,
        -3.066479806614716e1,
        2.506628277459239,
    ];
    const B: [f64; 5] = [
        -5.447609879822406e1,
        1.615858368580409e2,
        -1.556989798598866e2,
        6.680131188771972e1,
        -1.328068155288572e1,
    ];
    const C: [f64; 6] = [
        -7.784894002430293e-3,
        -3.223964580411365e-1,
        -2.400758277161838,
        -2.549732539343734,
        4.374664141464968,
        2.938163982698783,
    ];
    const D: [f64; 4] = [
        7.784695709041462e-3,
        3.224671290700398e-1,
        2.445134137142996,
        3.754408661907416,
    ];
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    if p < 0.02425 {
        tail((-2.0 * p.ln()).sqrt())
    } else if p > 1.0 - 0.02425 {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    }
}

/// First-order and total indices of each axis.
#[derive(Clone, Debug, PartialEq)]
pub struct Indices {
    pub first: Vec<Estimate>,
    pub total: Vec<Estimate>,
    /// Base rows used (rows with a non-finite value anywhere are dropped).
    pub rows: usize,
    pub variance: f64,
}

/// The model values of one base row: f(A), f(B), f(AB_i) for each axis.
#[derive(Clone, Debug)]
pub struct Row {
    pub a: f64,
    pub b: f64,
    pub ab: Vec<f64>,
}

impl Row {
    fn finite(&self) -> bool {
        self.a.is_finite() && self.b.is_finite() && self.ab.iter().all(|v| v.is_finite())
    }
}

/// Point estimates over the rows selected by `pick` (indices into `rows`).
fn point(rows: &[Row], pick: &[usize], axes: usize) -> (Vec<f64>, Vec<f64>, f64) {
    let n = pick.len() as f64;
    let mean = pick.iter().map(|&j| rows[j].a + rows[j].b).sum::<f64>() / (2.0 * n);
    let var = pick
        .iter()
        .map(|&j| (rows[j].a - mean).powi(2) + (rows[j].b - mean).powi(2))
        .sum::<f64>()
        / (2.0 * n - 1.0);
    let mut first = vec![0.0; axes];
    let mut total = vec![0.0; axes];
    for &j in pick {
        let r = &rows[j];
        for i in 0..axes {
            first[i] += r.b * (r.ab[i] - r.a);
            total[i] += (r.a - r.ab[i]).powi(2);
        }
    }
    for i in 0..axes {
        first[i] /= n * var;
        total[i] /= 2.0 * n * var;
    }
    (first, total, var)
}

/// Sobol indices with `resamples` bootstrap resamples for the intervals at
/// `confidence` (e.g. 0.95). None when fewer than two usable rows remain or
/// the output does not vary.
pub fn indices(rows: &[Row], axes: usize, resamples: usize, confidence: f64) -> Option<Indices> {
    let usable: Vec<usize> = (0..rows.len()).filter(|&j| rows[j].finite()).collect();
    if usable.len() < 2 {
        return None;
    }
    let (first, total, var) = point(rows, &usable, axes);
    if var.is_nan() || var <= 0.0 {
        return None;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(0x5a17e111);
    let mut boot_first = vec![Vec::with_capacity(resamples); axes];
    let mut boot_total = vec![Vec::with_capacity(resamples); axes];
    let mut pick = vec![0usize; usable.len()];
    for _ in 0..resamples {
        for p in pick.iter_mut() {
            *p = usable[rng.random_range(0..usable.len())];
        }
        let (f, t, v) = point(rows, &pick, axes);
        if v > 0.0 {
            for i in 0..axes {
                boot_first[i].push(f[i]);
                boot_total[i].push(t[i]);
            }
        }
    }
    let z = normal_quantile(0.5 + 0.5 * confidence);
    let interval = |value: f64, mut s: Vec<f64>| -> Estimate {
        if s.is_empty() {
            return Estimate {
                value,
                low: value,
                high: value,
                conf: 0.0,
            };
        }
        let n = s.len() as f64;
        let mean = s.iter().sum::<f64>() / n;
        let sd = (s.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0)).sqrt();
        s.sort_by(f64::total_cmp);
        let q = |p: f64| s[((p * (s.len() - 1) as f64).round() as usize).min(s.len() - 1)];
        let tail = 0.5 * (1.0 - confidence);
        Estimate {
            value,
            low: q(tail),
            high: q(1.0 - tail),
            conf: z * sd,
        }
    };
    Some(Indices {
        first: first
            .iter()
            .zip(boot_first)
            .map(|(&v, s)| interval(v, s))
            .collect(),
        total: total
            .iter()
            .zip(boot_total)
            .map(|(&v, s)| interval(v, s))
            .collect(),
        rows: usable.len(),
        variance: var,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Ishigami (a = 7, b = 0.1) on [-pi, pi]^3, with the known indices
    /// (Ishigami & Homma 1990; Sobol & Levitan 1999).
    fn ishigami(x: &[f64]) -> f64 {
        let x: Vec<f64> = x.iter().map(|u| PI * (2.0 * u - 1.0)).collect();
        x[0].sin() + 7.0 * x[1].sin().powi(2) + 0.1 * x[2].powi(4) * x[0].sin()
    }

    #[test]
    fn the_normal_quantile_has_its_tabled_values() {
        // Abramowitz & Stegun table 26.5
        for (p, z) in [
            (0.975, 1.959963984540054),
            (0.5, 0.0),
            (0.9, 1.2815515655446004),
            (0.001, -3.090232306167814),
            (0.99999, 4.264890793922825),
        ] {
            assert!(
                (normal_quantile(p) - z).abs() < 1e-8,
                "{p}: {}",
                normal_quantile(p)
            );
        }
    }

    #[test]
    fn ishigami_indices_are_recovered() {
        let (axes, n) = (3, 8192);
        let base =
            |row: usize, dim: usize| f64::from(sobol_burley::sample(row as u32, dim as u32, 7));
        let rows: Vec<Row> = (0..n)
            .map(|j| {
                let f = |k: usize| ishigami(&fractions(j * (axes + 2) + k, axes, base));
                Row {
                    a: f(0),
                    b: f(1),
                    ab: (0..axes).map(|i| f(2 + i)).collect(),
                }
            })
            .collect();
        let ix = indices(&rows, axes, 200, 0.95).unwrap();
        // analytic: V = a^2/8 + b pi^4/5 + b^2 pi^8/18 + 1/2
        let (a, b) = (7.0, 0.1);
        let v = a * a / 8.0 + b * PI.powi(4) / 5.0 + b * b * PI.powi(8) / 18.0 + 0.5;
        let v1 = 0.5 * (1.0 + b * PI.powi(4) / 5.0).powi(2);
        let v2 = a * a / 8.0;
        let v13 = b * b * PI.powi(8) * (1.0 / 18.0 - 1.0 / 50.0);
        let s = [v1 / v, v2 / v, 0.0];
        let st = [(v1 + v13) / v, v2 / v, v13 / v];
        assert!(
            (ix.variance - v).abs() < 0.02 * v,
            "V {} vs {v}",
            ix.variance
        );
        for i in 0..axes {
            assert!(
                (ix.first[i].value - s[i]).abs() < 0.02,
                "S{} = {} vs {}",
                i + 1,
                ix.first[i].value,
                s[i]
            );
            assert!(
                (ix.total[i].value - st[i]).abs() < 0.02,
                "ST{} = {} vs {}",
                i + 1,
                ix.total[i].value,
                st[i]
            );
            // the interval brackets the estimate and is narrow at this n
            for e in [ix.first[i], ix.total[i]] {
                assert!(e.low <= e.value && e.value <= e.high, "{e:?}");
                assert!(e.high - e.low < 0.1, "{e:?}");
                // the bootstrap spread is near normal here: SALib's
                // half-width is within a fifth of the percentile one
                let half = 0.5 * (e.high - e.low);
                assert!((e.conf / half - 1.0).abs() < 0.2, "{e:?}");
            }
        }
    }

    #[test]
    fn layout_round_trips() {
        assert_eq!(locate(0, 3), (0, Point::A));
        assert_eq!(locate(1, 3), (0, Point::B));
        assert_eq!(locate(4, 3), (0, Point::AB(2)));
        assert_eq!(locate(5, 3), (1, Point::A));
        assert_eq!(designs(10, 3), Some(50));
        assert_eq!(designs(usize::MAX, 3), None);
        let base = |row: usize, dim: usize| (row * 10 + dim) as f64;
        assert_eq!(fractions(2 + 1, 2, base), vec![0.0, 3.0]);
    }
}
