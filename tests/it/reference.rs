//! An independent Ritz reference: stage 1 and the stage-2 harmonic blocks of
//! model A written again from docs/model.md §4-§7, not from `src/`, as
//! dense matrices over the same basis and the same Gauss rule (its own nodes,
//! its own Cholesky). The program's midline and laminate are its inputs, as
//! the tire data are; everything from the basis functions to the solution is
//! this file's. It holds the assembly (`energy`), the inflation solve and the
//! README's linear crown growth.

use tiresweep::model::basis::BasisTables;
use tiresweep::model::design::Design;
use tiresweep::model::energy::{self, EnergyTerms, Scope};
use tiresweep::model::geometry::Midline;
use tiresweep::model::laminate::Laminate;
use tiresweep::model::tire::Tire;
use tiresweep::solvers::inflation;

const PI: f64 = std::f64::consts::PI;
const IN: f64 = 0.0254;

/// Gauss-Legendre on (0, 1), weights summing to 1 (docs/model.md §5.2):
/// Newton on the Legendre recurrence from the Chebyshev guesses.
fn gauss(q: usize) -> Vec<(f64, f64)> {
    (0..q)
        .map(|i| {
            let mut x = (PI * (i as f64 + 0.75) / (q as f64 + 0.5)).cos();
            let mut dp = 0.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for j in 2..=q {
                    let j = j as f64;
                    (p0, p1) = (p1, ((2.0 * j - 1.0) * x * p1 - (j - 1.0) * p0) / j);
                }
                dp = q as f64 * (x * p1 - p0) / (x * x - 1.0);
                let step = p1 / dp;
                x -= step;
                if step.abs() < 1e-16 {
                    break;
                }
            }
            let w = 2.0 / ((1.0 - x * x) * dp * dp);
            ((x + 1.0) / 2.0, w / 2.0)
        })
        .collect()
}

/// Basis functions of §5.1 and their xi-derivatives: (f, f', f'').
fn u_fn(n: usize, xi: f64) -> [f64; 3] {
    let a = n as f64 * PI;
    [(a * xi).sin(), a * (a * xi).cos(), -a * a * (a * xi).sin()]
}
fn v_fn(n: usize, xi: f64) -> [f64; 3] {
    let a = (2 * n - 1) as f64 * PI / 2.0;
    [(a * xi).cos(), -a * (a * xi).sin(), -a * a * (a * xi).cos()]
}
fn w_fn(n: usize, xi: f64) -> [f64; 3] {
    let a = n as f64 * PI;
    let sign = if n.is_multiple_of(2) { 1.0 } else { -1.0 };
    [
        1.0 - sign * (a * xi).cos(),
        sign * a * (a * xi).sin(),
        sign * a * a * (a * xi).cos(),
    ]
}

/// One node of the meridian: position, geometry and laminate.
struct Node {
    xi: f64,
    weight: f64,
    rho: f64,
    sp: f64,
    cp: f64,
    k1: f64,
    dk1: f64,
    lam: Laminate,
}

fn nodes(t: &Tire, q: usize) -> (Vec<Node>, f64) {
    let m = Midline::of_tire(t).unwrap();
    let l = m.half_length;
    let rho_c = m.point(0.0).rho;
    let nodes = gauss(q)
        .into_iter()
        .map(|(xi, weight)| {
            let p = m.point(xi * l);
            Node {
                xi,
                weight,
                rho: p.rho,
                sp: p.phi.sin(),
                cp: p.phi.cos(),
                k1: p.k1,
                dk1: p.dk1,
                lam: Laminate::at(p.rho, p.s, rho_c, &t.plies, &t.rubber).unwrap(),
            }
        })
        .collect();
    (nodes, l)
}

/// The 14 generalized quantities of §6.4 of one basis function (u, w or v
/// family, term n) in harmonic k at a node: cos class
/// [eps_s, eps_th, kap_s, kap_th, psi_s, u, w, w_s], sin class
/// [gam, 2 kap_sth, psi_th, omega, v, w_th/rho], from the amplitudes of §4.2.
fn quantities(family: usize, n: usize, k: f64, x: &Node, l: f64) -> [f64; 14] {
    let zero = [0.0; 3];
    let (uf, wf, vf) = match family {
        0 => (u_fn(n, x.xi), zero, zero),
        1 => (zero, w_fn(n, x.xi), zero),
        _ => (zero, zero, v_fn(n, x.xi)),
    };
    let (u, u1) = (uf[0], uf[1] / l);
    let (w, w1, w2) = (wf[0], wf[1] / l, wf[2] / (l * l));
    let (v, v1) = (vf[0], vf[1] / l);
    let Node {
        rho,
        sp,
        cp,
        k1,
        dk1,
        ..
    } = *x;
    let k2 = cp / rho;
    let eps_s = u1 + w * k1;
    let eps_th = (k * v - u * sp + w * cp) / rho;
    let gam = -k * u / rho + v1 + v * sp / rho;
    let psi_s = -w1 + u * k1;
    let psi_th = (k * w + v * cp) / rho;
    let omega = (v1 - v * sp / rho + k * u / rho) / 2.0;
    let kap_s = -w2 + u1 * k1 + u * dk1;
    let kap_th = (k * psi_th - psi_s * sp) / rho;
    let psi_th1 = (k * w1 + v1 * cp - v * sp * k1) / rho + psi_th * sp / rho;
    // rho (psi_th / rho)_s of §4.1 is psi_th' + psi_th sp / rho
    let kap_sth2 = psi_th1 + psi_th * sp / rho - k * psi_s / rho + (k2 - k1) * omega;
    [
        eps_s,
        eps_th,
        kap_s,
        kap_th,
        psi_s,
        u,
        w,
        w1,
        gam,
        kap_sth2,
        psi_th,
        omega,
        v,
        -k * w / rho,
    ]
}

/// The density matrix C of §6.4 at a node (prestress `n0`, pressure `p`
/// of -p V2; zeros for the bare carcass).
fn density(x: &Node, n0: [f64; 2], p: f64) -> [[f64; 14]; 14] {
    let mut c = [[0.0; 14]; 14];
    let mut put = |i: usize, j: usize, v: f64| {
        c[i][j] += v;
        if i != j {
            c[j][i] += v;
        }
    };
    let (a, d) = (&x.lam.a, &x.lam.d);
    // U_e: eps (0, 1, 8) with A, kap (2, 3, 9) with D
    for (e, m) in [([0, 1, 8], a), ([2, 3, 9], d)] {
        put(e[0], e[0], m.ss);
        put(e[0], e[1], m.st);
        put(e[1], e[1], m.tt);
        put(e[2], e[2], m.shear);
    }
    let [ns, nt] = n0;
    put(0, 0, ns);
    put(4, 4, ns);
    put(1, 1, nt);
    put(10, 10, nt);
    put(8, 8, (ns + nt) / 4.0);
    put(11, 11, ns + nt);
    put(8, 11, (ns - nt) / 2.0);
    let k2 = x.cp / x.rho;
    put(6, 6, -p * (x.k1 + k2));
    put(5, 5, -p * x.k1);
    put(12, 12, -p * k2);
    put(5, 7, p);
    put(12, 13, p);
    c
}

/// K_k = pi int B^T C B rho ds (k >= 1; 3N dofs u, w, v) or
/// K_0 = 2 pi int B^T C B rho ds on the cos class (2N dofs u, w), §6.5.
fn block(nodes: &[Node], l: f64, n: usize, k: usize, n0: &[[f64; 2]], p: f64) -> Vec<Vec<f64>> {
    let families = if k == 0 { 2 } else { 3 };
    let dofs = families * n;
    let theta = if k == 0 { 2.0 * PI } else { PI };
    let mut m = vec![vec![0.0; dofs]; dofs];
    for (x, &n0) in nodes.iter().zip(n0) {
        let c = density(x, n0, p);
        let b: Vec<[f64; 14]> = (0..dofs)
            .map(|i| {
                let mut g = quantities(i / n, i % n + 1, k as f64, x, l);
                if k == 0 {
                    g[8..].fill(0.0); // int sin^2 = 0 at k = 0
                }
                g
            })
            .collect();
        let dv = theta * 2.0 * x.weight * l * x.rho; // both halves of the meridian
        for i in 0..dofs {
            let cb: Vec<f64> = (0..14)
                .map(|r| (0..14).map(|s| c[r][s] * b[i][s]).sum())
                .collect();
            for j in 0..dofs {
                m[i][j] += dv * (0..14).map(|r| b[j][r] * cb[r]).sum::<f64>();
            }
        }
    }
    m
}

/// Dense Cholesky solve.
fn cholesky_solve(a: &[Vec<f64>], f: &[f64]) -> Vec<f64> {
    let n = f.len();
    let mut l = vec![vec![0.0; n]; n];
    for i in 0..n {
        for j in 0..=i {
            let s: f64 = a[i][j] - (0..j).map(|k| l[i][k] * l[j][k]).sum::<f64>();
            l[i][j] = if i == j {
                assert!(s > 0.0, "not positive definite at {i}");
                s.sqrt()
            } else {
                s / l[j][j]
            };
        }
    }
    let mut y = vec![0.0; n];
    for i in 0..n {
        y[i] = (f[i] - (0..i).map(|k| l[i][k] * y[k]).sum::<f64>()) / l[i][i];
    }
    for i in (0..n).rev() {
        y[i] = (y[i] - (i + 1..n).map(|k| l[k][i] * y[k]).sum::<f64>()) / l[i][i];
    }
    y
}

/// Stage 1 (§7): K_0 x = f with f_j = p 2 pi int w_j rho ds; the Ritz
/// coefficients (u, w) and the prestress (N0_s, N0_th) at the nodes.
fn inflate(t: &Tire, nodes: &[Node], l: f64, n: usize) -> (Vec<f64>, Vec<[f64; 2]>) {
    let k0 = block(nodes, l, n, 0, &vec![[0.0; 2]; nodes.len()], 0.0);
    // the u rows carry no load; 2 pi for theta, 2 for both halves
    let f: Vec<f64> = (0..2 * n)
        .map(|i| {
            let j = i.checked_sub(n)?;
            let work = |x: &Node| 4.0 * PI * x.weight * l * x.rho * w_fn(j + 1, x.xi)[0];
            Some(t.pressure * nodes.iter().map(work).sum::<f64>())
        })
        .map(|f| f.unwrap_or(0.0))
        .collect();
    let c = cholesky_solve(&k0, &f);
    let n0 = nodes
        .iter()
        .map(|x| {
            let g = (0..2 * n).fold([0.0; 14], |mut g, i| {
                let q = quantities(i / n, i % n + 1, 0.0, x, l);
                g.iter_mut().zip(q).for_each(|(a, b)| *a += c[i] * b);
                g
            });
            let a = &x.lam.a;
            [a.ss * g[0] + a.st * g[1], a.st * g[0] + a.tt * g[1]]
        })
        .collect();
    (c, n0)
}

/// Largest difference over the largest entry of `a`.
fn relative(a: &[f64], b: &[f64]) -> f64 {
    let norm = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / norm
}

/// Stage 1: the program's Ritz coefficients and crown growth against the
/// reference's (measured 2.2e-13 and 2e-15), and the README's linear crown
/// growth (0.1125 in, "Rig data and fitting") from the reference alone.
#[test]
fn inflation_matches_an_independent_ritz_solve() {
    let t = Tire::load("cooper-8.00-14").unwrap();
    let (n, q) = (t.model.meridional_terms, t.model.quadrature_points);
    let (nodes, l) = nodes(&t, q);
    let (c, _) = inflate(&t, &nodes, l, n);
    let basis = BasisTables::new(n, q);
    let d = Design::new(&t, &basis).unwrap();
    let inf = inflation::inflate(&d, &basis).unwrap();
    let program: Vec<f64> = inf.u.iter().chain(&inf.w).copied().collect();
    let coefficients = relative(&c, &program);
    // crown growth: w(0) = sum b_n (1 - (-1)^n)
    let growth: f64 = (1..=n).map(|j| c[n + j - 1] * w_fn(j, 0.0)[0]).sum();
    let crown = inf.station(&d, 0.0).unwrap();
    assert!(
        coefficients < 1e-12,
        "coefficients differ by {coefficients:e}"
    );
    assert!((growth / crown.fields.w - 1.0).abs() < 1e-12);
    assert_eq!((growth / IN * 1e4).round() / 1e4, 0.1125);
}

/// Stage 2: the harmonic blocks, bare, with each of prestress and -p V2 and
/// with both (the default), for harmonics that weigh every power of k,
/// against the program's `energy::assemble`. Measured: 2.6e-15 of the
/// largest entry (a wrong coefficient in a strain shows at 1e-7).
#[test]
fn harmonic_blocks_match_an_independent_assembly() {
    let t = Tire::load("cooper-8.00-14").unwrap();
    let (n, q) = (t.model.meridional_terms, t.model.quadrature_points);
    let (nodes, l) = nodes(&t, q);
    let (_, n0) = inflate(&t, &nodes, l, n);
    let basis = BasisTables::new(n, q);
    let d = Design::new(&t, &basis).unwrap();
    let inf = inflation::inflate(&d, &basis).unwrap();
    let none = vec![[0.0; 2]; n0.len()];
    for (prestress, p) in [
        (false, 0.0),
        (true, 0.0),
        (false, t.pressure),
        (true, t.pressure),
    ] {
        let terms = EnergyTerms {
            prestress: prestress.then_some(&inf.n0[..]),
            pressure_v2: p,
        };
        let m = energy::assemble(&basis, &d.nodes, &terms, Scope::All);
        for k in [0, 1, 2, 7, 32] {
            let reference = block(&nodes, l, n, k, if prestress { &n0 } else { &none }, p);
            let program = if k == 0 { m.block0() } else { m.block(k) };
            let dofs = reference.len();
            assert_eq!((program.nrows(), program.ncols()), (dofs, dofs));
            let b: Vec<f64> = (0..dofs * dofs)
                .map(|x| program[(x / dofs, x % dofs)])
                .collect();
            let diff = relative(&reference.concat(), &b);
            assert!(
                diff < 1e-14,
                "prestress {prestress}, p {p}, k = {k}: {diff:e}"
            );
        }
    }
}
