//! Smooth interpolation of a tabulated midline: a quintic B-spline through the
//! points (mirrored about the midplane so the crown is smooth), re-parametrised
//! by arc length.
//!
//! Why quintic and why by hand: the shell curvature change kap_s needs
//! d(1/r1)/ds, a third derivative of the midline. A cubic spline makes that
//! piecewise constant (kinked curvature); a quintic keeps it continuous. The
//! spline crates on crates.io (`splines`, `bspline`, `enterpolation`) evaluate
//! curves from given control points but do not solve the interpolation
//! problem with derivatives, so the ~100 lines of de Boor below are ours; the
//! collocation system is solved with faer.

use super::{GeometryError, MidlinePoint};
use faer::Mat;
use faer::prelude::*;

const DEGREE: usize = 5;

/// A planar B-spline curve (rho, z) of parameter t.
#[derive(Clone, Debug)]
struct BSpline {
    degree: usize,
    knots: Vec<f64>,
    coeffs: Vec<[f64; 2]>,
}

impl BSpline {
    /// Knot span index i with knots[i] <= t < knots[i+1] (clamped at the ends).
    fn span(&self, t: f64) -> usize {
        let p = self.degree;
        let n = self.coeffs.len();
        if t >= self.knots[n] {
            return n - 1;
        }
        if t <= self.knots[p] {
            return p;
        }
        // binary search in knots[p..=n]
        let k = &self.knots[p..=n];
        p + k.partition_point(|&u| u <= t) - 1
    }

    /// de Boor's algorithm.
    fn eval(&self, t: f64) -> [f64; 2] {
        let p = self.degree;
        let i = self.span(t);
        let mut d: Vec<[f64; 2]> = (0..=p).map(|j| self.coeffs[j + i - p]).collect();
        for r in 1..=p {
            for j in (r..=p).rev() {
                let a0 = self.knots[j + i - p];
                let a1 = self.knots[j + 1 + i - r];
                let alpha = if a1 > a0 { (t - a0) / (a1 - a0) } else { 0.0 };
                let prev = d[j - 1];
                for (c, pc) in d[j].iter_mut().zip(prev) {
                    *c = (1.0 - alpha) * pc + alpha * *c;
                }
            }
        }
        d[p]
    }

    /// The derivative curve, a B-spline of one degree less.
    fn derivative(&self) -> BSpline {
        let p = self.degree;
        let n = self.coeffs.len();
        let coeffs = (0..n - 1)
            .map(|i| {
                let du = self.knots[i + p + 1] - self.knots[i + 1];
                let f = if du > 0.0 { p as f64 / du } else { 0.0 };
                [
                    f * (self.coeffs[i + 1][0] - self.coeffs[i][0]),
                    f * (self.coeffs[i + 1][1] - self.coeffs[i][1]),
                ]
            })
            .collect();
        BSpline {
            degree: p - 1,
            knots: self.knots[1..self.knots.len() - 1].to_vec(),
            coeffs,
        }
    }

    /// Value of basis function j at t (for the collocation matrix).
    fn basis(knots: &[f64], p: usize, n: usize, j: usize, t: f64) -> f64 {
        let mut c = vec![[0.0; 2]; n];
        c[j] = [1.0, 0.0];
        BSpline {
            degree: p,
            knots: knots.to_vec(),
            coeffs: c,
        }
        .eval(t)[0]
    }

    /// Interpolate points at parameters t (increasing), knots by averaging
    /// (de Boor), which keeps the collocation matrix well conditioned.
    fn interpolate(t: &[f64], pts: &[[f64; 2]], p: usize) -> Result<BSpline, GeometryError> {
        let n = pts.len();
        let mut knots = vec![t[0]; p + 1];
        for j in 1..n - p {
            knots.push(t[j..j + p].iter().sum::<f64>() / p as f64);
        }
        knots.extend(std::iter::repeat_n(t[n - 1], p + 1));
        let a = Mat::from_fn(n, n, |i, j| Self::basis(&knots, p, n, j, t[i]));
        let b = Mat::from_fn(n, 2, |i, c| pts[i][c]);
        let x = a.partial_piv_lu().solve(&b);
        crate::simd::settle();
        let coeffs: Vec<[f64; 2]> = (0..n).map(|i| [x[(i, 0)], x[(i, 1)]]).collect();
        if coeffs.iter().flatten().any(|v| !v.is_finite()) {
            return Err(GeometryError::BadTable(
                "the points cannot be interpolated (repeated or out of order?)".into(),
            ));
        }
        Ok(BSpline {
            degree: p,
            knots,
            coeffs,
        })
    }
}

/// The spline and its first three derivative curves, with an arc-length table.
#[derive(Clone, Debug)]
pub(super) struct ArcSpline {
    d: [BSpline; 4],
    /// Parameter and arc length at the table nodes, crown (t = 0) to bead.
    t: Vec<f64>,
    s: Vec<f64>,
}

/// 5-point Gauss-Legendre on [-1, 1], for the arc-length integral.
const GL5: [(f64, f64); 5] = [
    (0.0, 0.568_888_888_888_888_9),
    (-0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
    (0.906_179_845_938_664, 0.236_926_885_056_189_1),
];

impl ArcSpline {
    /// Spline through a half profile (crown first), mirrored about z = 0.
    pub(super) fn through_half_profile(rho: &[f64], z: &[f64]) -> Result<ArcSpline, GeometryError> {
        let m = rho.len();
        let mut pts: Vec<[f64; 2]> = (1..m).rev().map(|i| [rho[i], -z[i]]).collect();
        pts.extend((0..m).map(|i| [rho[i], z[i]]));
        // chord-length parameter, t = 0 at the crown
        let mut t = vec![0.0; pts.len()];
        for i in 1..pts.len() {
            t[i] = t[i - 1] + (pts[i][0] - pts[i - 1][0]).hypot(pts[i][1] - pts[i - 1][1]);
        }
        let t0 = t[m - 1];
        t.iter_mut().for_each(|v| *v -= t0);
        let p = DEGREE.min(pts.len() - 1);
        let c0 = BSpline::interpolate(&t, &pts, p)?;
        let c1 = c0.derivative();
        let c2 = c1.derivative();
        let c3 = c2.derivative();
        let mut me = ArcSpline {
            d: [c0, c1, c2, c3],
            t: vec![],
            s: vec![],
        };
        let t_end = *t.last().expect("points");
        let nodes = 64 * m;
        me.t = (0..=nodes)
            .map(|i| t_end * i as f64 / nodes as f64)
            .collect();
        me.s = vec![0.0];
        for i in 1..me.t.len() {
            let ds = me.arc(me.t[i - 1], me.t[i]);
            me.s.push(me.s[i - 1] + ds);
        }
        // the curve must move away from the crown monotonically in arc length
        // and not cross the wheel axis
        for i in 0..=nodes {
            let r = me.d[0].eval(me.t[i])[0];
            if r <= 0.0 {
                return Err(GeometryError::BadTable(
                    "the spline through the points crosses the wheel axis".into(),
                ));
            }
        }
        Ok(me)
    }

    fn speed(&self, t: f64) -> f64 {
        let d = self.d[1].eval(t);
        d[0].hypot(d[1])
    }

    fn arc(&self, a: f64, b: f64) -> f64 {
        let (c, h) = (0.5 * (a + b), 0.5 * (b - a));
        GL5.iter().map(|(x, w)| w * h * self.speed(c + h * x)).sum()
    }

    pub(super) fn half_length(&self) -> f64 {
        *self.s.last().expect("table")
    }

    /// Parameter t at arc length s (table lookup, then Newton).
    fn param(&self, s: f64) -> f64 {
        let i = self
            .s
            .partition_point(|&v| v <= s)
            .clamp(1, self.s.len() - 1)
            - 1;
        let (t0, s0) = (self.t[i], self.s[i]);
        let mut t = t0 + (s - s0) / (self.s[i + 1] - s0) * (self.t[i + 1] - t0);
        for _ in 0..4 {
            t -= (s0 + self.arc(t0, t) - s) / self.speed(t);
        }
        t
    }

    pub(super) fn point(&self, s: f64) -> MidlinePoint {
        let t = self.param(s);
        let [x, y] = self.d[0].eval(t);
        let [x1, y1] = self.d[1].eval(t);
        let [x2, y2] = self.d[2].eval(t);
        let [x3, y3] = self.d[3].eval(t);
        let sp = x1.hypot(y1);
        let cross = x1 * y2 - x2 * y1;
        let k1 = cross / sp.powi(3);
        let dk1 = ((x1 * y3 - x3 * y1) / sp.powi(3)
            - 3.0 * cross * (x1 * x2 + y1 * y2) / sp.powi(5))
            / sp;
        MidlinePoint {
            s,
            rho: x,
            z: y,
            phi: (-x1).atan2(y1),
            k1,
            dk1,
        }
    }
}
