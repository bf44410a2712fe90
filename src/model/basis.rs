//! Ritz basis (docs/model.md §5) tabulated at Gauss nodes on the half meridian.
//!
//! The tables depend only on N and the quadrature, not on the design: one
//! table serves every design of a sweep. Derivatives are in xi = s/L; the
//! design's L scales them.

use std::f64::consts::PI;

/// Gauss-Legendre nodes and weights on [-1, 1] (Newton on the three-term
/// recurrence, to machine precision). Written here rather than taken from
/// `gauss-quad`, which computes the same rule through nalgebra's symmetric
/// eigensolver: one 20-line routine against a second linear-algebra stack.
pub(crate) fn gauss_legendre(q: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; q];
    let mut w = vec![0.0; q];
    for i in 0..q.div_ceil(2) {
        // Tricomi's initial guess, then Newton
        let mut t = (PI * (i as f64 + 0.75) / (q as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, t);
            for k in 2..=q {
                let p2 = ((2 * k - 1) as f64 * t * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            let pq = if q == 1 { t } else { p1 };
            let pq1 = if q == 1 { 1.0 } else { p0 };
            dp = q as f64 * (t * pq - pq1) / (t * t - 1.0);
            let dt = pq / dp;
            t -= dt;
            if dt.abs() < 1e-16 {
                break;
            }
        }
        x[i] = -t;
        x[q - 1 - i] = t;
        let wi = 2.0 / ((1.0 - t * t) * dp * dp);
        w[i] = wi;
        w[q - 1 - i] = wi;
    }
    (x, w)
}

/// cos(k theta) and sin(k theta) for k = 0..nk-1 by the Chebyshev recurrence
/// (one sincos instead of nk; stable for the few hundred harmonics used).
pub(crate) fn harmonic_trig(theta: f64, nk: usize) -> (Vec<f64>, Vec<f64>) {
    let (s1, c1) = theta.sin_cos();
    let mut c = Vec::with_capacity(nk);
    let mut s = Vec::with_capacity(nk);
    for k in 0..nk {
        match k {
            0 => {
                c.push(1.0);
                s.push(0.0);
            }
            1 => {
                c.push(c1);
                s.push(s1);
            }
            _ => {
                c.push(2.0 * c1 * c[k - 1] - c[k - 2]);
                s.push(2.0 * c1 * s[k - 1] - s[k - 2]);
            }
        }
    }
    (c, s)
}

/// Basis function values and xi-derivatives at the Gauss nodes of the half
/// meridian xi in (0, 1) (the integrands are even in xi, docs/model.md §5).
/// Arrays are node-major: `u[q * n + j]` is U_j at node q.
#[derive(Clone, Debug)]
pub struct BasisTables {
    pub terms: usize,
    /// Nodes xi_q in (0, 1) and weights (summing to 1).
    pub xi: Vec<f64>,
    pub weight: Vec<f64>,
    /// u: sin(n pi xi)
    pub u: Vec<f64>,
    pub u_x: Vec<f64>,
    /// v: cos((2n-1) pi xi / 2)
    pub v: Vec<f64>,
    pub v_x: Vec<f64>,
    /// w: 1 - (-1)^n cos(n pi xi)
    pub w: Vec<f64>,
    pub w_x: Vec<f64>,
    pub w_xx: Vec<f64>,
}

impl BasisTables {
    /// Tables for N terms on a Q-point rule over the half meridian.
    pub fn new(terms: usize, points: usize) -> BasisTables {
        let (x, wt) = gauss_legendre(points);
        let xi: Vec<f64> = x.iter().map(|x| 0.5 * (x + 1.0)).collect();
        let weight: Vec<f64> = wt.iter().map(|w| 0.5 * w).collect();
        Self::at(terms, xi, weight)
    }

    /// Tables at given points xi (weights only matter for integration).
    pub fn at(terms: usize, xi: Vec<f64>, weight: Vec<f64>) -> BasisTables {
        let size = xi.len() * terms;
        let table = || Vec::with_capacity(size);
        let mut t = BasisTables {
            terms,
            xi: xi.clone(),
            weight,
            u: table(),
            u_x: table(),
            v: table(),
            v_x: table(),
            w: table(),
            w_x: table(),
            w_xx: table(),
        };
        for &x in &xi {
            // sin/cos of j pi x and (j - 1/2) pi x by the Chebyshev recurrence
            // (two sincos per point instead of 2N: these tables are built per
            // design at the report and tread stations)
            let (s1, c1) = (PI * x).sin_cos();
            let (sh, ch) = (0.5 * PI * x).sin_cos();
            let (mut sa0, mut ca0, mut sa, mut ca) = (0.0, 1.0, s1, c1);
            let (mut sb0, mut cb0, mut sb, mut cb) = (-sh, ch, sh, ch);
            for j in 1..=terms {
                if j > 1 {
                    (sa0, ca0, sa, ca) = (sa, ca, 2.0 * c1 * sa - sa0, 2.0 * c1 * ca - ca0);
                    (sb0, cb0, sb, cb) = (sb, cb, 2.0 * c1 * sb - sb0, 2.0 * c1 * cb - cb0);
                }
                let (a, sg) = (j as f64 * PI, if j % 2 == 0 { 1.0 } else { -1.0 });
                let b = (2 * j - 1) as f64 * PI / 2.0;
                t.u.push(sa);
                t.u_x.push(a * ca);
                t.v.push(cb);
                t.v_x.push(-b * sb);
                t.w.push(1.0 - sg * ca);
                t.w_x.push(sg * a * sa);
                t.w_xx.push(sg * a * a * ca);
            }
        }
        t
    }

    pub fn points(&self) -> usize {
        self.xi.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_legendre_integrates_polynomials_exactly() {
        for q in [1, 2, 5, 16, 97] {
            let (x, w) = gauss_legendre(q);
            for deg in 0..(2 * q).min(40) {
                let num: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(deg as i32)).sum();
                let exact = if deg % 2 == 1 {
                    0.0
                } else {
                    2.0 / (deg as f64 + 1.0)
                };
                assert!((num - exact).abs() < 1e-14 * q as f64, "q {q} deg {deg}");
            }
        }
    }

    #[test]
    fn harmonic_recurrence_matches_direct_evaluation() {
        for theta in [0.0, 0.3, 1.7, 3.1] {
            let (c, s) = harmonic_trig(theta, 200);
            for k in 0..200 {
                let (sk, ck) = (k as f64 * theta).sin_cos();
                assert!(
                    (c[k] - ck).abs() < 1e-12 && (s[k] - sk).abs() < 1e-12,
                    "k {k}"
                );
            }
        }
    }

    #[test]
    fn basis_meets_the_bead_conditions() {
        // u = v = w = 0 and w_s = 0 at xi = 1 (clamped bead)
        let n = 7;
        for j in 1..=n {
            let (a, sg) = (j as f64 * PI, if j % 2 == 0 { 1.0 } else { -1.0 });
            let b = (2 * j - 1) as f64 * PI / 2.0;
            assert!(a.sin().abs() < 1e-12);
            assert!(b.cos().abs() < 1e-12);
            assert!((1.0 - sg * a.cos()).abs() < 1e-12);
            assert!((sg * a * a.sin()).abs() < 1e-11);
        }
        let t = BasisTables::new(n, 40);
        assert_eq!(t.u.len(), 40 * n);
        assert!((t.weight.iter().sum::<f64>() - 1.0).abs() < 1e-14);
    }

    #[test]
    fn basis_tables_by_recurrence_match_direct_evaluation() {
        let n = 60;
        let xi: Vec<f64> = (0..=40).map(|i| i as f64 / 40.0).collect();
        let t = BasisTables::at(n, xi.clone(), vec![1.0; xi.len()]);
        for (q, &x) in xi.iter().enumerate() {
            for j in 1..=n {
                let (a, sg) = (j as f64 * PI, if j % 2 == 0 { 1.0 } else { -1.0 });
                let b = (2 * j - 1) as f64 * PI / 2.0;
                let i = q * n + j - 1;
                let close = |got: f64, want: f64, scale: f64| {
                    assert!(
                        (got - want).abs() < 1e-12 * scale,
                        "xi {x} j {j}: {got} vs {want}"
                    )
                };
                close(t.u[i], (a * x).sin(), 1.0);
                close(t.u_x[i], a * (a * x).cos(), a);
                close(t.v[i], (b * x).cos(), 1.0);
                close(t.v_x[i], -b * (b * x).sin(), b);
                close(t.w[i], 1.0 - sg * (a * x).cos(), 1.0);
                close(t.w_x[i], sg * a * (a * x).sin(), a);
                close(t.w_xx[i], sg * a * a * (a * x).cos(), a * a);
            }
        }
    }
}
