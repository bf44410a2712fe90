//! The tabulated midline: a quintic B-spline fitted to the points (mirrored
//! about the midplane so the crown is smooth), re-parametrised by arc length.
//!
//! Why quintic and why by hand: the shell curvature change kap_s needs
//! d(1/r1)/ds, a third derivative of the midline. A cubic spline makes that
//! piecewise constant (kinked curvature); a quintic keeps it continuous. The
//! spline crates on crates.io (`splines`, `bspline`, `enterpolation`) evaluate
//! curves from given control points, and `csaps` smooths with cubics only, so
//! the fit below is ours.
//!
//! Why smoothing: digitised points carry rounding noise, and interpolating
//! them turns the noise into curvature (a midline rounded to 0.01 in at 41
//! points gave 5x the load). The fit minimises
//! `sum |C(t_i) - P_i|^2 + lambda int |d3C/dt3|^2 dt` (a penalised
//! least-squares, or smoothing, spline) with lambda set by Reinsch's
//! criterion: the residuals are as large as the stated point precision, no
//! larger. Points stated exact (precision 0) are interpolated. The normal
//! equations are banded (half bandwidth 5) and factored by a banded Cholesky
//! in O(n) (thousands of points in milliseconds): faer has dense and general
//! sparse factorisations but no banded one, and a band this narrow needs no
//! symbolic analysis.

use super::point::{GeometryError, MidlinePoint};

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
        span_of(&self.knots, self.degree, self.coeffs.len(), t)
    }

    /// de Boor's algorithm.
    fn eval(&self, t: f64) -> [f64; 2] {
        let p = self.degree;
        let i = self.span(t);
        let mut d = [[0.0; 2]; DEGREE + 1];
        d[..=p].copy_from_slice(&self.coeffs[i - p..=i]);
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

    /// Fit points at parameters t (increasing), knots by averaging (de Boor,
    /// which keeps the collocation matrix well conditioned), smoothing to a
    /// point precision `precision` (per coordinate, the half-width of a
    /// uniform rounding error); 0 interpolates. `free` is the number of
    /// coordinates per point whose noise the residual sees: 2 with chord-length
    /// parameters, 1 (the normal) with foot-point parameters.
    fn fit(
        t: &[f64],
        pts: &[[f64; 2]],
        p: usize,
        precision: f64,
        free: f64,
    ) -> Result<BSpline, GeometryError> {
        let n = pts.len();
        let mut knots = vec![t[0]; p + 1];
        for j in 1..n - p {
            knots.push(t[j..j + p].iter().sum::<f64>() / p as f64);
        }
        knots.extend(std::iter::repeat_n(t[n - 1], p + 1));
        let sys = Normal::new(&knots, t, pts, p);
        let bad = || {
            GeometryError::BadTable(
                "the points cannot be fitted by a smooth curve (repeated or out of order?)".into(),
            )
        };
        let spline = |lambda: f64| -> Result<(BSpline, f64), GeometryError> {
            let coeffs = sys.solve(lambda).ok_or_else(bad)?;
            let b = BSpline {
                degree: p,
                knots: knots.clone(),
                coeffs,
            };
            let r2: f64 = t
                .iter()
                .zip(pts)
                .map(|(&ti, pi)| {
                    let c = b.eval(ti);
                    (c[0] - pi[0]).powi(2) + (c[1] - pi[1]).powi(2)
                })
                .sum();
            Ok((b, r2))
        };
        if precision == 0.0 {
            return Ok(spline(0.0)?.0);
        }
        // Reinsch: the smoothest curve whose residuals are those of points
        // rounded within +-precision (variance precision^2/3 per coordinate)
        let target = free * n as f64 * precision * precision / 3.0;
        // the residual grows with lambda: bisect on log10 lambda, scaled so
        // the two terms of the normal matrix compare at 0
        let scale = sys.trace_ratio();
        let (mut lo, mut hi) = (-14.0_f64, 14.0_f64);
        if spline(scale * 10f64.powf(hi))?.1 <= target {
            return Err(GeometryError::TooCoarse(format!(
                "{} in is as large as the shape of the {} points: even the smoothest curve \
                 (a parabola) fits them within it; give the precision the points were \
                 measured to",
                precision / 0.0254,
                n.div_ceil(2)
            )));
        }
        while hi - lo > 1e-3 {
            let mid = 0.5 * (lo + hi);
            if spline(scale * 10f64.powf(mid))?.1 > target {
                hi = mid
            } else {
                lo = mid
            }
        }
        Ok(spline(scale * 10f64.powf(lo))?.0)
    }
}

/// Knot span index i with knots[i] <= t < knots[i+1], for n coefficients.
fn span_of(knots: &[f64], p: usize, n: usize, t: f64) -> usize {
    if t >= knots[n] {
        return n - 1;
    }
    if t <= knots[p] {
        return p;
    }
    p + knots[p..=n].partition_point(|&u| u <= t) - 1
}

/// The p + 1 basis functions nonzero on span i, and their derivatives up to
/// order 3, at t (The NURBS Book, algorithm A2.3). `ders[k][j]` is the k-th
/// derivative of basis function i - p + j.
fn basis_derivatives(knots: &[f64], p: usize, i: usize, t: f64) -> [[f64; DEGREE + 1]; 4] {
    const M: usize = DEGREE + 1;
    let mut ndu = [[0.0; M]; M];
    let (mut left, mut right) = ([0.0; M], [0.0; M]);
    ndu[0][0] = 1.0;
    for j in 1..=p {
        left[j] = t - knots[i + 1 - j];
        right[j] = knots[i + j] - t;
        let mut saved = 0.0;
        for r in 0..j {
            ndu[j][r] = right[r + 1] + left[j - r];
            let temp = ndu[r][j - 1] / ndu[j][r];
            ndu[r][j] = saved + right[r + 1] * temp;
            saved = left[j - r] * temp;
        }
        ndu[j][j] = saved;
    }
    let mut ders = [[0.0; M]; 4];
    for j in 0..=p {
        ders[0][j] = ndu[j][p];
    }
    let nd = 3.min(p);
    for r in 0..=p {
        let mut a = [[0.0; M]; 2];
        let (mut s1, mut s2) = (0, 1);
        a[0][0] = 1.0;
        for k in 1..=nd {
            let mut d = 0.0;
            let rk = r as isize - k as isize;
            let pk = p - k;
            if rk >= 0 {
                a[s2][0] = a[s1][0] / ndu[pk + 1][rk as usize];
                d = a[s2][0] * ndu[rk as usize][pk];
            }
            let j1 = if rk >= -1 { 1 } else { (-rk) as usize };
            let j2 = if r as isize - 1 <= pk as isize {
                k - 1
            } else {
                p - r
            };
            for j in j1..=j2 {
                let c = (rk + j as isize) as usize;
                a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[pk + 1][c];
                d += a[s2][j] * ndu[c][pk];
            }
            if r <= pk {
                a[s2][k] = -a[s1][k - 1] / ndu[pk + 1][r];
                d += a[s2][k] * ndu[r][pk];
            }
            ders[k][r] = d;
            std::mem::swap(&mut s1, &mut s2);
        }
    }
    let mut f = p as f64;
    for (k, row) in ders.iter_mut().enumerate().skip(1).take(nd) {
        row.iter_mut().for_each(|v| *v *= f);
        f *= (p - k) as f64;
    }
    ders
}

/// The banded normal equations `(B^T B + lambda R) c = B^T P` of the fit:
/// B the collocation matrix, R the Gram matrix of the basis' third
/// derivatives. Band storage: `[i][d]` holds row i, column i - d.
struct Normal {
    p: usize,
    btb: Vec<Band>,
    r: Vec<Band>,
    btp: Vec<[f64; 2]>,
}

type Band = [f64; DEGREE + 1];

/// 3-point Gauss-Legendre on [-1, 1]: exact for the quartic products of
/// the quintic basis' third derivatives.
const GL3: [(f64, f64); 3] = [
    (0.0, 8.0 / 9.0),
    (-0.774_596_669_241_483_4, 5.0 / 9.0),
    (0.774_596_669_241_483_4, 5.0 / 9.0),
];

impl Normal {
    fn new(knots: &[f64], t: &[f64], pts: &[[f64; 2]], p: usize) -> Normal {
        let n = pts.len();
        let mut me = Normal {
            p,
            btb: vec![[0.0; DEGREE + 1]; n],
            r: vec![[0.0; DEGREE + 1]; n],
            btp: vec![[0.0; 2]; n],
        };
        let add = |band: &mut [Band], i: usize, v: &Band, w: f64| {
            for a in 0..=p {
                for b in 0..=a {
                    band[i - p + a][a - b] += w * v[a] * v[b];
                }
            }
        };
        for (&ti, pi) in t.iter().zip(pts) {
            let i = span_of(knots, p, n, ti);
            let v = basis_derivatives(knots, p, i, ti)[0];
            add(&mut me.btb, i, &v, 1.0);
            for (row, va) in me.btp[i - p..=i].iter_mut().zip(v) {
                row[0] += va * pi[0];
                row[1] += va * pi[1];
            }
        }
        if p >= 3 {
            for i in p..n {
                let (a, b) = (knots[i], knots[i + 1]);
                if b <= a {
                    continue;
                }
                let (c, h) = (0.5 * (a + b), 0.5 * (b - a));
                for (x, w) in GL3 {
                    let v = basis_derivatives(knots, p, i, c + h * x)[3];
                    add(&mut me.r, i, &v, w * h);
                }
            }
        }
        me
    }

    /// trace(B^T B) / trace(R): the lambda at which the two terms compare.
    fn trace_ratio(&self) -> f64 {
        let tr = |b: &[Band]| b.iter().map(|r| r[0]).sum::<f64>();
        let r = tr(&self.r);
        if r > 0.0 { tr(&self.btb) / r } else { 1.0 }
    }

    /// Coefficients for smoothing `lambda`, by banded Cholesky; None when
    /// the matrix is not positive definite.
    fn solve(&self, lambda: f64) -> Option<Vec<[f64; 2]>> {
        let (n, p) = (self.btb.len(), self.p);
        let mut l: Vec<Band> = self
            .btb
            .iter()
            .zip(&self.r)
            .map(|(b, r)| std::array::from_fn(|d| b[d] + lambda * r[d]))
            .collect();
        for i in 0..n {
            for d in (0..=p.min(i)).rev() {
                let j = i - d;
                let mut sum = l[i][d];
                for k in i.saturating_sub(p)..j {
                    sum -= l[i][i - k] * l[j][j - k];
                }
                if d == 0 {
                    if sum.is_nan() || sum <= 0.0 {
                        return None;
                    }
                    l[i][0] = sum.sqrt();
                } else {
                    l[i][d] = sum / l[j][0];
                }
            }
        }
        let mut x = self.btp.clone();
        for i in 0..n {
            for k in i.saturating_sub(p)..i {
                let xk = x[k];
                for (c, v) in x[i].iter_mut().enumerate() {
                    *v -= l[i][i - k] * xk[c];
                }
            }
            x[i].iter_mut().for_each(|v| *v /= l[i][0]);
        }
        for i in (0..n).rev() {
            for k in i + 1..(i + p + 1).min(n) {
                let xk = x[k];
                for (c, v) in x[i].iter_mut().enumerate() {
                    *v -= l[k][k - i] * xk[c];
                }
            }
            x[i].iter_mut().for_each(|v| *v /= l[i][0]);
        }
        x.iter().flatten().all(|v| v.is_finite()).then_some(x)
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
    /// Spline fitted to a half profile (crown first), mirrored about z = 0,
    /// to within `precision` of the points (0: through them).
    pub(super) fn through_half_profile(
        rho: &[f64],
        z: &[f64],
        precision: f64,
    ) -> Result<ArcSpline, GeometryError> {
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
        let mut c0 = BSpline::fit(&t, &pts, p, precision, 2.0)?;
        if precision > 0.0 {
            // chord lengths of noisy points overstate the arc (every zig-zag
            // adds length), so the parameters drift along the curve and the
            // ends overshoot: re-parametrise by the foot points on the
            // fitted curve (kept symmetric about the crown) and fit again
            for _ in 0..2 {
                let (d1, d2) = (c0.derivative(), c0.derivative().derivative());
                let (t_lo, t_hi) = (t[0], t[t.len() - 1]);
                let foot: Vec<f64> = t
                    .iter()
                    .zip(&pts)
                    .map(|(&ti, pi)| {
                        let mut u = ti;
                        for _ in 0..6 {
                            let (c, c1, c2) = (c0.eval(u), d1.eval(u), d2.eval(u));
                            let e = [c[0] - pi[0], c[1] - pi[1]];
                            let g = c1[0] * e[0] + c1[1] * e[1];
                            let h = c1[0] * c1[0] + c1[1] * c1[1] + c2[0] * e[0] + c2[1] * e[1];
                            if h > 0.0 {
                                u = (u - g / h).clamp(t_lo, t_hi);
                            }
                        }
                        u
                    })
                    .collect();
                let k = foot.len();
                let sym: Vec<f64> = (0..k).map(|i| 0.5 * (foot[i] - foot[k - 1 - i])).collect();
                if sym.windows(2).any(|w| w[1] <= w[0]) {
                    break;
                }
                t = sym;
                c0 = BSpline::fit(&t, &pts, p, precision, 1.0)?;
            }
        }
        let c1 = c0.derivative();
        let c2 = c1.derivative();
        let c3 = c2.derivative();
        let mut me = ArcSpline {
            d: [c0, c1, c2, c3],
            t: vec![],
            s: vec![],
        };
        let t_end = *t.last().expect("points");
        // arc-length table: 64 nodes per point interval, at most 10^5 in all
        let nodes = (64 * m).min(100_000);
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
