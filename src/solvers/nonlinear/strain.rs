//! Green-Lagrange membrane strains, the energy density of the nonlinear mode
//! and its exact first and second derivatives (docs/model.md §11), pointwise.
//!
//! The density is a polynomial in twelve linear quantities of the
//! displacement at a point (the A3 quantities, the in-plane rotations chi
//! and the displacements themselves, [`P`]), so the gradient and the
//! Hessian-vector product below are closed forms, not differences.

use crate::model::laminate::Ortho;

/// Indices of the pointwise quantities. 0..COS multiply cos(k theta) in a
/// harmonic of the A4 basis, COS..NP multiply sin(k theta).
pub mod p {
    pub(crate) const EPS_S: usize = 0;
    pub(crate) const EPS_TH: usize = 1;
    pub(crate) const PSI_S: usize = 2;
    pub(crate) const KAP_S: usize = 3;
    pub(crate) const KAP_TH: usize = 4;
    pub const U: usize = 5;
    pub const W: usize = 6;
    pub(crate) const PSI_TH: usize = 7;
    pub(crate) const CHI_S: usize = 8;
    pub(crate) const CHI_TH: usize = 9;
    pub(crate) const KAP_STH2: usize = 10;
    pub const V: usize = 11;
}
/// Number of pointwise quantities.
pub(crate) const NP: usize = 12;
/// The first `COS` quantities are of the cos class.
pub(crate) const COS: usize = 7;

/// The quantities at a point.
pub(crate) type P = [f64; NP];

/// The quantities the Green strains are made of: eps_s, eps_th, psi_s,
/// psi_th, chi_s, chi_th.
fn membrane(q: &P) -> [f64; 6] {
    [
        q[p::EPS_S],
        q[p::EPS_TH],
        q[p::PSI_S],
        q[p::PSI_TH],
        q[p::CHI_S],
        q[p::CHI_TH],
    ]
}

/// Green-Lagrange membrane strains (E_s, E_th, G_sth) of A10.
pub(crate) fn green(q: &P) -> [f64; 3] {
    let [es, et, ps, pt, cs, ct] = membrane(q);
    [
        es + 0.5 * (es * es + ps * ps + cs * cs),
        et + 0.5 * (et * et + pt * pt + ct * ct),
        cs + ct + es * ct + et * cs + ps * pt,
    ]
}

/// Directional derivative of the Green strains along dq at q.
fn green_dir(q: &P, d: &P) -> [f64; 3] {
    let [es, et, ps, pt, cs, ct] = membrane(q);
    [
        (1.0 + es) * d[p::EPS_S] + ps * d[p::PSI_S] + cs * d[p::CHI_S],
        (1.0 + et) * d[p::EPS_TH] + pt * d[p::PSI_TH] + ct * d[p::CHI_TH],
        (1.0 + et) * d[p::CHI_S]
            + (1.0 + es) * d[p::CHI_TH]
            + ct * d[p::EPS_S]
            + cs * d[p::EPS_TH]
            + pt * d[p::PSI_S]
            + ps * d[p::PSI_TH],
    ]
}

/// `sum_a s_a grad E_a` at q.
fn green_adjoint(q: &P, s: [f64; 3], out: &mut P) {
    let [es, et, ps, pt, cs, ct] = membrane(q);
    out[p::EPS_S] += s[0] * (1.0 + es) + s[2] * ct;
    out[p::PSI_S] += s[0] * ps + s[2] * pt;
    out[p::CHI_S] += s[0] * cs + s[2] * (1.0 + et);
    out[p::EPS_TH] += s[1] * (1.0 + et) + s[2] * cs;
    out[p::PSI_TH] += s[1] * pt + s[2] * ps;
    out[p::CHI_TH] += s[1] * ct + s[2] * (1.0 + es);
}

/// `sum_a s_a (hess E_a) d` (the Hessians of E are constant).
fn green_curvature(s: [f64; 3], d: &P, out: &mut P) {
    out[p::EPS_S] += s[0] * d[p::EPS_S] + s[2] * d[p::CHI_TH];
    out[p::PSI_S] += s[0] * d[p::PSI_S] + s[2] * d[p::PSI_TH];
    out[p::CHI_S] += s[0] * d[p::CHI_S] + s[2] * d[p::EPS_TH];
    out[p::EPS_TH] += s[1] * d[p::EPS_TH] + s[2] * d[p::CHI_S];
    out[p::PSI_TH] += s[1] * d[p::PSI_TH] + s[2] * d[p::PSI_S];
    out[p::CHI_TH] += s[1] * d[p::CHI_TH] + s[2] * d[p::EPS_S];
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The displacement d, the displacement gradients d_theta / rho and d_s in
/// the frame (t, e_theta, n) (A10: `x_s = t + d_s`, `x_theta = rho (e_theta + d_theta / rho)`).
fn vectors(q: &P) -> ([f64; 3], [f64; 3], [f64; 3]) {
    (
        [q[p::U], q[p::V], q[p::W]],
        [q[p::CHI_TH], q[p::EPS_TH], -q[p::PSI_TH]],
        [q[p::EPS_S], q[p::CHI_S], -q[p::PSI_S]],
    )
}

/// Scatter gradients with respect to d, b = d_theta / rho and a = d_s
/// back onto the quantities.
fn scatter(gd: [f64; 3], gb: [f64; 3], ga: [f64; 3], f: f64, out: &mut P) {
    out[p::U] += f * gd[0];
    out[p::V] += f * gd[1];
    out[p::W] += f * gd[2];
    out[p::CHI_TH] += f * gb[0];
    out[p::EPS_TH] += f * gb[1];
    out[p::PSI_TH] -= f * gb[2];
    out[p::EPS_S] += f * ga[0];
    out[p::CHI_S] += f * ga[1];
    out[p::PSI_S] -= f * ga[2];
}

/// The constants of the density at one point of the midsurface.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Point {
    pub a: Ortho,
    pub d: Ortho,
    /// 1/r1, 1/r2
    pub k1: f64,
    pub k2: f64,
    /// Pressure of the follower load.
    pub pressure: f64,
    /// A prestress (N0_s, N0_th) working on the Green strains (A10.2 only;
    /// the model's total-Lagrangian energy has none).
    pub n0: [f64; 2],
}

impl Point {
    fn stress(&self, e: [f64; 3]) -> [f64; 3] {
        let a = &self.a;
        [
            a.ss * e[0] + a.st * e[1] + self.n0[0],
            a.st * e[0] + a.tt * e[1] + self.n0[1],
            a.shear * e[2],
        ]
    }

    fn moment(&self, q: &P) -> [f64; 3] {
        let d = &self.d;
        [
            d.ss * q[p::KAP_S] + d.st * q[p::KAP_TH],
            d.st * q[p::KAP_S] + d.tt * q[p::KAP_TH],
            d.shear * q[p::KAP_STH2],
        ]
    }

    /// Quadratic part of the enclosed volume per unit reference area
    /// (A5.3 integrand, with w_s = u/r1 - psi_s and w_th/rho = v/r2 - psi_th).
    fn volume2(&self, q: &P) -> f64 {
        let (u, v, w) = (q[p::U], q[p::V], q[p::W]);
        0.5 * (w * w * (self.k1 + self.k2) - u * u * self.k1 - v * v * self.k2
            + 2.0 * u * q[p::PSI_S]
            + 2.0 * v * q[p::PSI_TH])
    }

    /// Enclosed volume per unit reference area (rho ds dtheta), up to a
    /// constant: `w + V2 + d . (d_theta x d_s) / (3 rho)` (A10), the cubic
    /// term from integrating `dV = dx . (x_theta x x_s)` along the straight
    /// path to the displacement. The frame (t, e_theta, n) is left-handed:
    /// a physical cross product is minus the component one.
    pub fn volume(&self, q: &P) -> f64 {
        let (d, b, a) = vectors(q);
        q[p::W] + self.volume2(q) - dot(d, cross(b, a)) / 3.0
    }

    /// Energy density per unit reference area:
    /// `1/2 E^T A E + N0 . E + 1/2 kap^T D kap - p V`.
    pub fn energy(&self, q: &P) -> f64 {
        let e = green(q);
        let a = &self.a;
        let um = 0.5
            * (a.ss * e[0] * e[0]
                + 2.0 * a.st * e[0] * e[1]
                + a.tt * e[1] * e[1]
                + a.shear * e[2] * e[2])
            + self.n0[0] * e[0]
            + self.n0[1] * e[1];
        let m = self.moment(q);
        let ub = 0.5 * (m[0] * q[p::KAP_S] + m[1] * q[p::KAP_TH] + m[2] * q[p::KAP_STH2]);
        um + ub - self.pressure * self.volume(q)
    }

    /// Membrane stress resultants (second Piola-Kirchhoff) at q.
    pub fn membrane(&self, q: &P) -> [f64; 3] {
        self.stress(green(q))
    }

    /// Gradient of [`Point::energy`] with respect to the quantities.
    pub(crate) fn gradient(&self, q: &P) -> P {
        let mut g = [0.0; NP];
        green_adjoint(q, self.membrane(q), &mut g);
        let m = self.moment(q);
        g[p::KAP_S] += m[0];
        g[p::KAP_TH] += m[1];
        g[p::KAP_STH2] += m[2];
        self.volume_gradient(q, -self.pressure, &mut g);
        g
    }

    /// f times the gradient of the volume density, added to out.
    fn volume_gradient(&self, q: &P, f: f64, out: &mut P) {
        let (u, v, w) = (q[p::U], q[p::V], q[p::W]);
        out[p::W] += f * (1.0 + w * (self.k1 + self.k2));
        out[p::U] += f * (q[p::PSI_S] - u * self.k1);
        out[p::V] += f * (q[p::PSI_TH] - v * self.k2);
        out[p::PSI_S] += f * u;
        out[p::PSI_TH] += f * v;
        // C = -d . (b x a): grad_d = -(b x a), grad_b = -(a x d), grad_a = -(d x b)
        let (d, b, a) = vectors(q);
        scatter(cross(b, a), cross(a, d), cross(d, b), -f / 3.0, out);
    }

    /// Hessian of [`Point::energy`] at q applied to dq.
    pub(crate) fn hessian_vec(&self, q: &P, dq: &P) -> P {
        let mut h = [0.0; NP];
        let de = green_dir(q, dq);
        let a = &self.a;
        let ds = [
            a.ss * de[0] + a.st * de[1],
            a.st * de[0] + a.tt * de[1],
            a.shear * de[2],
        ];
        green_adjoint(q, ds, &mut h);
        green_curvature(self.membrane(q), dq, &mut h);
        let m = self.moment(dq);
        h[p::KAP_S] += m[0];
        h[p::KAP_TH] += m[1];
        h[p::KAP_STH2] += m[2];
        // pressure: quadratic part (constant Hessian) and the cubic's
        let f = -self.pressure;
        h[p::W] += f * dq[p::W] * (self.k1 + self.k2);
        h[p::U] += f * (dq[p::PSI_S] - dq[p::U] * self.k1);
        h[p::V] += f * (dq[p::PSI_TH] - dq[p::V] * self.k2);
        h[p::PSI_S] += f * dq[p::U];
        h[p::PSI_TH] += f * dq[p::V];
        let (d, b, a) = vectors(q);
        let (dd, db, da) = vectors(dq);
        let add = |x: [f64; 3], y: [f64; 3]| [x[0] + y[0], x[1] + y[1], x[2] + y[2]];
        scatter(
            add(cross(db, a), cross(b, da)),
            add(cross(da, d), cross(a, dd)),
            add(cross(dd, b), cross(d, db)),
            -f / 3.0,
            &mut h,
        );
        h
    }
}

/// The tread point `x + q n_hat` (A10) at a point of the midsurface: its
/// downward coordinate (toward the ground at theta = 0) relative to the
/// undeformed carcass point, `rho cos(theta)` excluded, and the gradient of
/// that coordinate with respect to the quantities. `down` is the downward
/// unit vector in the frame (t, e_theta, n).
pub(crate) fn tread_drop(q: &P, thickness: f64, down: [f64; 3]) -> (f64, P) {
    let (d, b, a) = vectors(q);
    let b = [b[0], 1.0 + b[1], b[2]];
    let a = [1.0 + a[0], a[1], a[2]];
    // outward normal: minus the component cross product (left-handed frame)
    let mc = cross(b, a);
    let m = [-mc[0], -mc[1], -mc[2]];
    let len = dot(m, m).sqrt();
    let nh = [m[0] / len, m[1] / len, m[2] / len];
    let nd = dot(nh, down);
    let value = dot(d, down) + thickness * nd;
    // d(n_hat . e) = ge . dm, ge = (e - n_hat (n_hat . e)) / |m|; dm = -(db x a + b x da)
    let ge = [
        (down[0] - nh[0] * nd) / len,
        (down[1] - nh[1] * nd) / len,
        (down[2] - nh[2] * nd) / len,
    ];
    let gb = cross(a, ge);
    let ga = cross(ge, b);
    let mut g = [0.0; NP];
    scatter(
        down,
        [-gb[0], -gb[1], -gb[2]],
        [-ga[0], -ga[1], -ga[2]],
        1.0,
        &mut g,
    );
    // scatter put `down` on (u, v, w) with weight 1 and the normal parts with 1: scale them by q
    for i in [
        p::CHI_TH,
        p::EPS_TH,
        p::PSI_TH,
        p::EPS_S,
        p::CHI_S,
        p::PSI_S,
    ] {
        g[i] *= thickness;
    }
    (value, g)
}

/// Hessian of [`tread_drop`]'s value at q applied to dq (the rotation of
/// n_hat: `n_hat . e = m . e / |m|` with `m = -(b x a)` bilinear).
pub(crate) fn tread_drop_hessian_vec(q: &P, thickness: f64, down: [f64; 3], dq: &P) -> P {
    let (_, b, a) = vectors(q);
    let b = [b[0], 1.0 + b[1], b[2]];
    let a = [1.0 + a[0], a[1], a[2]];
    let (_, db, da) = vectors(dq);
    let mc = cross(b, a);
    let m = [-mc[0], -mc[1], -mc[2]];
    let len2 = dot(m, m);
    let len = len2.sqrt();
    let nh = [m[0] / len, m[1] / len, m[2] / len];
    let nd = dot(nh, down);
    let ge: [f64; 3] = std::array::from_fn(|i| (down[i] - nh[i] * nd) / len);
    // J d = -(db x a + b x da), the direction of m
    let jd = {
        let (x, y) = (cross(db, a), cross(b, da));
        [-(x[0] + y[0]), -(x[1] + y[1]), -(x[2] + y[2])]
    };
    // Hessian of f(m) = m . e / |m| along jd
    let (me, mj, ej) = (dot(m, down), dot(m, jd), dot(down, jd));
    let l3 = len2 * len;
    let hf: [f64; 3] = std::array::from_fn(|i| {
        (-down[i] * mj - m[i] * ej - me * jd[i]) / l3 + 3.0 * me * m[i] * mj / (l3 * len2)
    });
    // J^T hf, plus the bilinear part of m with ge fixed
    let (jb, ja) = (cross(a, hf), cross(hf, b));
    let (bb, ba) = (cross(da, ge), cross(ge, db));
    let gb = [-(jb[0] + bb[0]), -(jb[1] + bb[1]), -(jb[2] + bb[2])];
    let ga = [-(ja[0] + ba[0]), -(ja[1] + ba[1]), -(ja[2] + ba[2])];
    let mut g = [0.0; NP];
    scatter([0.0; 3], gb, ga, thickness, &mut g);
    g
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point() -> Point {
        Point {
            a: Ortho {
                ss: 3.0e5,
                tt: 7.0e5,
                st: 2.0e5,
                shear: 1.5e4,
            },
            d: Ortho {
                ss: 0.02,
                tt: 0.05,
                st: 0.01,
                shear: 0.004,
            },
            k1: 1.0 / 0.08,
            k2: 1.0 / 0.3,
            pressure: 2.0e5,
            n0: [1.0e4, 2.5e4],
        }
    }

    fn sample(seed: f64) -> P {
        std::array::from_fn(|i| 0.05 * ((i as f64 + 1.3) * seed).sin())
    }

    /// Gradient and Hessian-vector product against central differences of
    /// the energy and of the gradient (the closed forms are exact).
    #[test]
    fn derivatives_match_differences() {
        let pt = point();
        let q = sample(1.7);
        let dq = sample(2.9);
        let g = pt.gradient(&q);
        let h = pt.hessian_vec(&q, &dq);
        let eps = 1e-6;
        let shift = |t: f64| -> P { std::array::from_fn(|i| q[i] + t * dq[i]) };
        let fd = (pt.energy(&shift(eps)) - pt.energy(&shift(-eps))) / (2.0 * eps);
        let dir: f64 = (0..NP).map(|i| g[i] * dq[i]).sum();
        assert!(
            (fd - dir).abs() < 1e-7 * dir.abs().max(1.0),
            "{fd} vs {dir}"
        );
        let (gp, gm) = (pt.gradient(&shift(eps)), pt.gradient(&shift(-eps)));
        for i in 0..NP {
            let fd = (gp[i] - gm[i]) / (2.0 * eps);
            let scale = h.iter().map(|v| v.abs()).fold(0.0, f64::max);
            assert!((fd - h[i]).abs() < 1e-7 * scale, "{i}: {fd} vs {}", h[i]);
        }
    }

    #[test]
    fn tread_drop_gradient_matches_differences() {
        let q = sample(0.7);
        let down = [-0.3, -0.2, 0.93];
        let (_, g) = tread_drop(&q, 0.011, down);
        for i in 0..NP {
            let mut a = q;
            let mut b = q;
            a[i] += 1e-6;
            b[i] -= 1e-6;
            let fd = (tread_drop(&a, 0.011, down).0 - tread_drop(&b, 0.011, down).0) / 2e-6;
            assert!((fd - g[i]).abs() < 1e-9, "{i}: {fd} vs {}", g[i]);
        }
        // the Hessian-vector product against differences of the gradient
        let dq = sample(1.9);
        let hv = tread_drop_hessian_vec(&q, 0.011, down, &dq);
        let sh = |t: f64| -> P { std::array::from_fn(|i| q[i] + t * dq[i]) };
        let (gp, gm) = (
            tread_drop(&sh(1e-6), 0.011, down).1,
            tread_drop(&sh(-1e-6), 0.011, down).1,
        );
        for i in 0..NP {
            let fd = (gp[i] - gm[i]) / 2e-6;
            assert!((fd - hv[i]).abs() < 1e-8, "{i}: {fd} vs {}", hv[i]);
        }
        // undeformed: the tread point is q along n
        let (v, _) = tread_drop(&[0.0; NP], 0.011, down);
        assert!((v - 0.011 * 0.93).abs() < 1e-15);
    }
}
