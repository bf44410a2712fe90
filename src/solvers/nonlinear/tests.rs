//! Checks A10.1, A10.2 and the exact volume.

use super::field::Transform;
use super::potential::Shell;
use super::strain::{self, NP, P, p};
use crate::model::basis::BasisTables;
use crate::model::design::Design;
use crate::model::energy::{self, EnergyTerms, Scope};
use crate::model::geometry::MidlinePoint;
use crate::model::tire::Tire;
use std::f64::consts::PI;

type V3 = [f64; 3];

fn add(a: V3, b: V3, f: f64) -> V3 {
    [a[0] + f * b[0], a[1] + f * b[1], a[2] + f * b[2]]
}

fn dot3(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Frame (t, e_theta, n) and position at a point of the surface.
fn frame(g: &MidlinePoint, th: f64) -> (V3, V3, V3, V3) {
    let (sp, cp) = g.phi.sin_cos();
    let (st, ct) = th.sin_cos();
    let er = [ct, st, 0.0];
    let et = [-st, ct, 0.0];
    let ez = [0.0, 0.0, 1.0];
    let t = add([0.0; 3], add(add([0.0; 3], er, -sp), ez, cp), 1.0);
    let n = add(add([0.0; 3], er, cp), ez, sp);
    let x = add(add([0.0; 3], er, g.rho), ez, g.z);
    (t, et, n, x)
}

/// A torus meridian (tube radius a about the circle of radius c).
fn torus(s: f64) -> MidlinePoint {
    let (a, c) = (0.1, 0.3);
    let phi = s / a;
    MidlinePoint {
        s,
        rho: c + a * phi.cos(),
        z: a * phi.sin(),
        phi,
        k1: 1.0 / a,
        dk1: 0.0,
    }
}

/// A10.1: the Green strains from the grid transform equal the metric of the
/// deformed position x = X + u t + v e_theta + w n, by central differences,
/// for a field of several harmonics on a torus.
#[test]
fn green_strains_are_the_metric_of_the_deformed_surface() {
    let (n, kh, l) = (4, 3, 0.2);
    let x: Vec<f64> = (0..3 * n * (kh + 1))
        .map(|i| 0.01 * ((i as f64 * 0.77 + 0.3).sin()))
        .collect();
    let xi = [0.13, 0.41, 0.72];
    let theta = [0.2, 1.1, 2.5];
    let h = 2e-6;
    let make = |dxi: f64, dth: f64| {
        let xs: Vec<f64> = xi.iter().map(|v| v + dxi / l).collect();
        let pts: Vec<_> = xs.iter().map(|v| torus(v * l)).collect();
        let b = BasisTables::at(n, xs, vec![1.0; 3]);
        let th: Vec<f64> = theta.iter().map(|t| t + dth).collect();
        Transform::new(&b, &pts, l, kh, &th).forward(&x)
    };
    let position = |g: &Vec<Vec<f64>>, i: usize, j: usize, ds: f64, dth: f64| {
        let pt = torus(xi[i] * l + ds);
        let (t, e, nn, xx) = frame(&pt, theta[j] + dth);
        let at = i * 3 + j;
        add(
            add(add(xx, t, g[p::U][at]), e, g[p::V][at]),
            nn,
            g[p::W][at],
        )
    };
    let g0 = make(0.0, 0.0);
    let (gsp, gsm) = (make(h, 0.0), make(-h, 0.0));
    let (gtp, gtm) = (make(0.0, h), make(0.0, -h));
    let mut checked = 0;
    for i in 0..3 {
        for j in 0..3 {
            let at = i * 3 + j;
            let q: P = std::array::from_fn(|k| g0[k][at]);
            let e = strain::green(&q);
            let xs = add(
                position(&gsp, i, j, h, 0.0),
                position(&gsm, i, j, -h, 0.0),
                -1.0,
            );
            let xs = [xs[0] / (2.0 * h), xs[1] / (2.0 * h), xs[2] / (2.0 * h)];
            let xt = add(
                position(&gtp, i, j, 0.0, h),
                position(&gtm, i, j, 0.0, -h),
                -1.0,
            );
            let rho = torus(xi[i] * l).rho;
            let xt = [
                xt[0] / (2.0 * h * rho),
                xt[1] / (2.0 * h * rho),
                xt[2] / (2.0 * h * rho),
            ];
            let want = [
                0.5 * (dot3(xs, xs) - 1.0),
                0.5 * (dot3(xt, xt) - 1.0),
                dot3(xs, xt),
            ];
            for c in 0..3 {
                assert!(
                    (e[c] - want[c]).abs() < 1e-8,
                    "station {i} theta {j} strain {c}: {} vs {}",
                    e[c],
                    want[c]
                );
                assert!(want[c].abs() > 1e-4, "the test field strains the surface");
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 27);
}

/// The pointwise quantities of a displacement field given in global
/// coordinates, by central differences of its local components.
fn pointwise(
    g: &MidlinePoint,
    th: f64,
    disp: impl Fn(V3) -> V3,
    mid: &crate::model::geometry::Midline,
) -> P {
    let local = |s: f64, t: f64| {
        let pt = mid.point(s);
        let (tt, e, nn, xx) = frame(&pt, t);
        let d = disp(xx);
        [dot3(d, tt), dot3(d, e), dot3(d, nn)]
    };
    let h = 1e-5;
    let c = local(g.s, th);
    let (sp, sm) = (local(g.s + h, th), local(g.s - h, th));
    let (tp, tm) = (local(g.s, th + h), local(g.s, th - h));
    let d_s: V3 = std::array::from_fn(|i| (sp[i] - sm[i]) / (2.0 * h));
    let d_t: V3 = std::array::from_fn(|i| (tp[i] - tm[i]) / (2.0 * h));
    let (u, v, w) = (c[0], c[1], c[2]);
    let (sphi, cphi) = g.phi.sin_cos();
    let r = g.rho;
    let mut q = [0.0; NP];
    q[p::EPS_S] = d_s[0] + w * g.k1;
    q[p::EPS_TH] = (d_t[1] - u * sphi + w * cphi) / r;
    q[p::PSI_S] = -d_s[2] + u * g.k1;
    q[p::PSI_TH] = (-d_t[2] + v * cphi) / r;
    q[p::CHI_S] = d_s[1];
    q[p::CHI_TH] = (d_t[0] + v * sphi) / r;
    q[p::U] = u;
    q[p::V] = v;
    q[p::W] = w;
    q
}

/// A10.1: the Green strains vanish for 30 deg rigid rotations about the
/// wheel axis and about a lateral axis on the cooper meridian (curved,
/// non-circular); the linear A3 strains do not.
#[test]
fn green_strains_vanish_for_large_rigid_rotations() {
    let t = Tire::load("cooper-8.00-14").unwrap();
    let mid = crate::model::geometry::Midline::of_tire(&t).unwrap();
    let a = 30f64.to_radians();
    let (sa, ca) = a.sin_cos();
    // about the wheel axis (z) and about the x axis (in the midplane)
    let wheel = move |x: V3| {
        [
            ca * x[0] - sa * x[1] - x[0],
            sa * x[0] + ca * x[1] - x[1],
            0.0,
        ]
    };
    let lateral = move |x: V3| {
        [
            0.0,
            ca * x[1] - sa * x[2] - x[1],
            sa * x[1] + ca * x[2] - x[2],
        ]
    };
    let l = mid.half_length;
    for (name, rot) in [
        ("wheel axis", &wheel as &dyn Fn(V3) -> V3),
        ("lateral axis", &lateral),
    ] {
        let mut linear: f64 = 0.0;
        for s in [-0.7 * l, -0.2 * l, 0.1 * l, 0.5 * l, 0.85 * l] {
            for th in [0.3, 1.4, 2.9, 4.4] {
                let g = mid.point(s);
                let q = pointwise(&g, th, rot, &mid);
                let e = strain::green(&q);
                for (c, v) in e.iter().enumerate() {
                    assert!(
                        v.abs() < 1e-8,
                        "{name}: Green strain {c} = {v} at s {s}, theta {th}"
                    );
                }
                linear = linear
                    .max(q[p::EPS_S].abs())
                    .max(q[p::EPS_TH].abs())
                    .max((q[p::CHI_S] + q[p::CHI_TH]).abs());
            }
        }
        // the linear strains of a 30 deg rotation are of order 1 - cos 30 deg
        assert!(linear > 0.05, "{name}: largest linear strain {linear}");
    }
}

fn coarse_cooper(n: usize, k: usize, q: usize) -> (Tire, BasisTables, Design) {
    let mut t = Tire::load("cooper-8.00-14").unwrap();
    t.model.meridional_terms = n;
    t.model.harmonics = k;
    t.model.quadrature_points = q;
    t.model.theta_points = 2 * k + 1;
    let b = BasisTables::new(n, q);
    let d = Design::new(&t, &b).unwrap();
    (t, b, d)
}

/// A10.2: the Hessian at zero displacement of the nonlinear energy with a
/// prestress N0 is the A5 matrix U_e + U_sigma - p V2 of every harmonic,
/// with no coupling between harmonics.
#[test]
fn hessian_at_zero_is_the_linear_model() {
    let (t, b, d) = coarse_cooper(5, 4, 20);
    let n0: Vec<[f64; 2]> = (0..20)
        .map(|q| [1e4 + 100.0 * q as f64, 2e4 - 50.0 * q as f64])
        .collect();
    let m = energy::assemble(
        &b,
        &d.nodes,
        &EnergyTerms {
            prestress: Some(&n0),
            pressure_v2: t.pressure,
        },
        Scope::All,
    );
    let shell = Shell::new(&b, &d.nodes, t.pressure, 4, 9, Some(&n0));
    let nd = shell.t.dofs();
    let zero = shell.t.forward(&vec![0.0; nd]);
    let n3 = 15;
    for k in 0..=4usize {
        let block = if k == 0 { m.block0() } else { m.block(k) };
        let size = if k == 0 { 10 } else { n3 };
        let scale = (0..size).map(|i| block[(i, i)].abs()).fold(0.0, f64::max);
        for j in 0..size {
            let mut e = vec![0.0; nd];
            e[n3 * k + j] = 1.0;
            let col = shell.hessian_vec(&zero, &e);
            for (i, &v) in col.iter().enumerate() {
                let (ki, ii) = (i / n3, i % n3);
                let want = if ki == k && ii < size {
                    block[(ii, j)]
                } else {
                    0.0
                };
                assert!(
                    (v - want).abs() < 1e-10 * scale,
                    "k {k} ({i}, {j}): {v} vs {want}"
                );
            }
        }
    }
}

/// The enclosed volume is exact: for an axisymmetric field it equals the
/// volume of revolution of the deformed meridian (integrated finely), and
/// its first and second parts are V1 and V2 (A5.3).
#[test]
fn volume_is_the_volume_of_revolution() {
    let (t, b, d) = coarse_cooper(6, 0, 30);
    let mut shell = Shell::new(&b, &d.nodes, 1.0, 0, 1, None);
    let n = 6;
    let mut x = vec![0.0; 3 * n];
    for i in 0..2 * n {
        x[i] = 0.004 * ((i as f64 * 1.3 + 0.4).cos());
    }
    let mid = &d.midline;
    let l = mid.half_length;
    let rev = |x: &[f64]| {
        let (gx, gw) = crate::model::basis::gauss_legendre(400);
        let bt = BasisTables::at(n, gx.iter().map(|v| v.abs()).collect(), gw.clone());
        let zero = vec![0.0; n];
        (0..gx.len())
            .map(|q| {
                let s = gx[q] * l;
                let g = mid.point(s);
                let f =
                    crate::solvers::inflation::fields_at(&bt, q, l, &x[..n], &zero, &x[n..2 * n]);
                // u is odd in s: its sign flips with the half
                let (u, us) = if s < 0.0 { (-f.u, f.u_s) } else { (f.u, f.u_s) };
                let ws = if s < 0.0 { -f.w_s } else { f.w_s };
                let (sp, cp) = g.phi.sin_cos();
                let rho = g.rho - u * sp + f.w * cp;
                let dz = cp + us * cp - u * sp * g.k1 + ws * sp + f.w * cp * g.k1;
                gw[q] * l * PI * rho * rho * dz
            })
            .sum::<f64>()
    };
    let dv_rev = rev(&x) - rev(&vec![0.0; 3 * n]);
    let dv = shell.volume(&shell.t.forward(&x));
    assert!(
        (dv - dv_rev).abs() < 1e-9 * dv_rev.abs(),
        "{dv} vs {dv_rev}"
    );
    // the pressure work's linear part is V1 = int w rho ds dtheta (stage 1)
    shell.set_pressure(t.pressure);
    let g = shell.gradient(&shell.t.forward(&vec![0.0; 3 * n]));
    for j in 0..n {
        let v1: f64 = (0..b.points())
            .map(|q| 2.0 * b.weight[q] * l * d.nodes.points[q].rho * b.w[q * n + j])
            .sum::<f64>()
            * 2.0
            * PI;
        assert!((g[n + j] + t.pressure * v1).abs() < 1e-12 * t.pressure * v1.abs());
        assert!(
            g[j].abs() < 1e-12 * t.pressure * v1.abs(),
            "u_{j}: {}",
            g[j]
        );
    }
}

/// A10.5: inflation of the default cooper tire: the crown grows by about
/// half the linear growth (the finite-element peer: 0.064 in), and the
/// membrane forces, nearly statically determinate, stay within 2 % of the
/// linear ones.
#[test]
fn cooper_inflation_matches_the_nonlinear_peer() {
    let t = Tire::load("cooper-8.00-14").unwrap();
    let b = BasisTables::new(t.model.meridional_terms, t.model.quadrature_points);
    let d = Design::new(&t, &b).unwrap();
    let lin = crate::solvers::inflation::inflate(&d, &b).unwrap();
    let rl = crate::solvers::inflation::InflationReport::new(&d, &lin)
        .unwrap()
        .figures;
    let nl = super::solve::inflate(&d, &b).unwrap();
    let rep = super::figures::inflation_report(&d, &nl).unwrap();
    let rn = &rep.figures;
    // the peer's published figure (tests/data/fe-peer.toml), at 0.2 %
    let peer: toml::Table = include_str!("../../../tests/data/fe-peer.toml")
        .parse()
        .unwrap();
    let want = peer["inflation"]["crown_growth_nonlinear_in"]
        .as_float()
        .unwrap();
    let growth = rn.crown_growth_m / 0.0254;
    assert!(
        (growth / want - 1.0).abs() < 0.002,
        "crown growth {growth} in against {want} in"
    );
    assert!(
        rl.crown_growth_m / rn.crown_growth_m > 1.6,
        "linear {}",
        rl.crown_growth_m
    );
    for (a, b, name) in [
        (rn.crown_N_s_N_per_m, rl.crown_N_s_N_per_m, "crown N_s"),
        (
            rn.crown_N_theta_N_per_m,
            rl.crown_N_theta_N_per_m,
            "crown N_theta",
        ),
        (
            rn.crown_cord_tension_N,
            rl.crown_cord_tension_N,
            "crown cord tension",
        ),
    ] {
        assert!(
            (a / b - 1.0).abs() < 0.02,
            "{name}: nonlinear {a}, linear {b}"
        );
    }
    assert_eq!(rep.kinematics, "nonlinear");
    let c = rep.nonlinear.as_ref().unwrap();
    assert!(c.final_decrement_J <= c.tolerance_J && c.newton_iterations >= 4);
    // the decrement's scale (docs/model.md §11.4): the linear inflation's
    // pressure work p dV, dV = 2 pi int rho w ds over the whole meridian to
    // first order (midpoint rule; measured 0.2 % apart)
    let (l, m) = (d.midline.half_length, 400);
    let dv = 4.0 * PI * l / m as f64
        * (0..m)
            .map(|i| {
                let st = lin.station(&d, (i as f64 + 0.5) * l / m as f64).unwrap();
                st.point.rho * st.fields.w
            })
            .sum::<f64>();
    let work = t.pressure * dv;
    eprintln!("energy scale {} against p dV {work}", nl.energy_scale);
    assert!(
        (nl.energy_scale / work - 1.0).abs() < 0.01,
        "{} vs {work}",
        nl.energy_scale
    );
    assert!((c.tolerance_J / (1e-20 * nl.energy_scale) - 1.0).abs() < 1e-12);
}

fn nonlinear_cooper(n: usize, k: usize, steps: usize) -> (Tire, BasisTables, Design) {
    let mut t = Tire::load("cooper-8.00-14").unwrap();
    t.model.kinematics = crate::model::tire::Kinematics::Nonlinear;
    t.model.meridional_terms = n;
    t.model.harmonics = k;
    t.model.quadrature_points = crate::model::tire::ModelOptions::default_quadrature(n);
    t.model.theta_points = 2 * k + 1;
    t.model.load_steps = steps;
    let b = BasisTables::new(n, t.model.quadrature_points);
    let d = Design::new(&t, &b).unwrap();
    (t, b, d)
}

const INCH: f64 = 0.0254;

/// A10.3: the load is the derivative of the minimised potential with
/// respect to the deflection (central difference on one grid, to 1e-5) and
/// the integral of the contact pressure over the patch.
#[test]
fn load_is_the_derivative_of_the_potential() {
    let (_, b, d) = nonlinear_cooper(16, 32, 4);
    let nl = super::NonlinearSolver::new(&d, &b).unwrap();
    let h = 0.8 * INCH;
    let s = nl.at_deflection(h).unwrap();
    let dh = 1e-3 * h;
    let grid = s.contact.grid.clone();
    let at = |hh: f64| {
        nl.solve_grid_with(&grid, Some((&s.x, h)), hh, 1, false)
            .unwrap()
            .contact
    };
    let (hi, lo) = (at(h + dh), at(h - dh));
    let fd = (hi.energy - lo.energy) / (2.0 * dh);
    let f = s.contact.load;
    assert!((fd / f - 1.0).abs() < 1e-5, "dPi/dH {fd} vs load {f}");
    // the stiffness (a difference over 1e-4 h) against the secant over 1e-3 h
    let k_fd = (hi.load - lo.load) / (2.0 * dh);
    assert!(
        (s.contact.stiffness / k_fd - 1.0).abs() < 1e-3,
        "{} vs {k_fd}",
        s.contact.stiffness
    );
    // the load is the contact pressure integrated over the patch
    let r = nl.report(&s).unwrap();
    let integral: f64 = r
        .footprint
        .iter()
        .map(|c| c.pressure_Pa)
        .zip(s.contact.forces.iter().flat_map(|&(i, j, _)| {
            let a = s.contact.grid.area(i, j) / 4.0;
            [a; 4]
        }))
        .map(|(p, a)| p * a)
        .sum();
    assert!((integral / f - 1.0).abs() < 1e-12, "{integral} vs {f}");
    assert!((r.figures.load_N - f).abs() < 1e-9 * f);
}

/// A10.4 and the figure: at small deflection the nonlinear load
/// tends to the linear one (within 2 % at 0.05 in); at 1 in it is well below
/// the tangent model (the FE peer: 20-35 % below).
#[test]
fn nonlinear_load_tends_to_linear_at_small_deflection() {
    let (mut t, b, d) = nonlinear_cooper(16, 32, 4);
    let nl = super::NonlinearSolver::new(&d, &b).unwrap();
    t.model.kinematics = crate::model::tire::Kinematics::Linear;
    let dl = Design::new(&t, &b).unwrap();
    let lin = crate::solvers::loading::LoadSolver::new(&dl, &b).unwrap();
    let small = nl.at_deflection(0.05 * INCH).unwrap().contact.load
        / lin.at_deflection(0.05 * INCH).unwrap().load;
    // docs/model.md §11.6 item 4 quotes 1.016 (the limit: 2 %)
    assert!((small - 1.016).abs() <= 5e-4, "ratio at 0.05 in: {small}");
    let (sn, cl) = (
        nl.at_deflection(INCH).unwrap(),
        lin.at_deflection(INCH).unwrap(),
    );
    let big = sn.contact.load / cl.load;
    assert!((0.65..0.8).contains(&big), "ratio at 1 in: {big}");
    // the cord loads follow the Green strains: the most loaded cord carries
    // its share of a smaller load, not the spurious A3 strains of rotations
    let (rn, rl) = (
        nl.report(&sn).unwrap().figures,
        lin.report(&cl).unwrap().figures,
    );
    // (with the A3 strains of the total displacement the interply shear came
    // out 4x the linear mode's)
    for (a, b, name) in [
        (rn.max_cord_tension_N, rl.max_cord_tension_N, "cord tension"),
        (
            rn.max_interply_shear_Pa,
            rl.max_interply_shear_Pa,
            "interply shear",
        ),
    ] {
        assert!((0.6..1.0).contains(&(a / b)), "{name}: {a} vs linear {b}");
    }
}

/// A10.6: the energy is conservative: 4 and 16 deflection steps give the
/// same load at 1 in (docs/model.md §11.6 item 6: measured 3e-13, held
/// below 1e-10).
#[test]
fn load_does_not_depend_on_the_path() {
    let (_, b, d) = nonlinear_cooper(16, 32, 4);
    let mut nl = super::NonlinearSolver::new(&d, &b).unwrap();
    let f4 = nl.at_deflection(INCH).unwrap();
    nl.steps = 16;
    let f16 = nl.at_deflection(INCH).unwrap();
    assert!(f16.convergence.steps >= 16);
    let (a, c) = (f4.contact.load, f16.contact.load);
    eprintln!("4 vs 16 steps: {:.3e}", a / c - 1.0);
    assert!((a / c - 1.0).abs() < 1e-10, "{a} vs {c}");
}

/// A load step Newton cannot finish is halved (at most 4 times,
/// docs/model.md §11.4): allowed 6 iterations, one step to 1.5 in is split
/// (3 steps taken), and the halves end at the load of 16 steps (A10.6: the
/// path does not matter).
#[test]
fn a_step_newton_cannot_finish_is_halved() {
    let (_, b, d) = nonlinear_cooper(12, 16, 1);
    let mut nl = super::NonlinearSolver::new(&d, &b).unwrap();
    nl.newton_limit = 6;
    let halved = nl.at_deflection(1.5 * INCH).unwrap();
    nl.newton_limit = super::solve::MAX_NEWTON;
    nl.steps = 16;
    let many = nl.at_deflection(1.5 * INCH).unwrap();
    eprintln!("{:?}", halved.convergence);
    assert!(halved.convergence.steps > 1, "{:?}", halved.convergence);
    let (a, c) = (halved.contact.load, many.contact.load);
    assert!((a / c - 1.0).abs() < 1e-9, "{a} vs {c}");
    // the halving gives up (after 4): at 2 iterations a step cannot reach
    // 1.5 in, and the solve fails as not converged, not in a loop
    nl.newton_limit = 2;
    nl.steps = 1;
    assert!(matches!(
        nl.at_deflection(1.5 * INCH),
        Err(crate::model::design::ModelError::NotConverged(_))
    ));
}

/// A10.7 at a coarse base (N = 12, K = 16, M = 33, 2 steps; the default
/// discretisation is too slow for a debug test): doubling N, K, M or the
/// steps moves the load at 1 in by under 1 %, each by what docs/model.md
/// §11.6 item 7 quotes (N -0.53 %, K -0.43 %; M not at all and the steps
/// at 8e-13: the quadrature in theta and the path are exact).
#[test]
fn load_is_converged_in_the_discretisation() {
    let load = |n: usize, k: usize, m: usize, steps: usize| {
        let (_, b, mut d) = nonlinear_cooper(n, k, steps);
        d.tire.model.theta_points = m;
        super::NonlinearSolver::new(&d, &b)
            .unwrap()
            .at_deflection(INCH)
            .unwrap()
            .contact
            .load
    };
    let base = load(12, 16, 33, 2);
    // (name, the load, the change quoted, to within)
    for (name, f, quoted, within) in [
        ("N", load(24, 16, 33, 2), -0.53e-2, 0.005e-2),
        ("K", load(12, 32, 65, 2), -0.43e-2, 0.005e-2),
        ("M", load(12, 16, 66, 2), 0.0, 1e-12),
        ("steps", load(12, 16, 33, 4), 0.0, 1e-10),
    ] {
        let change = f / base - 1.0;
        eprintln!("{name}: {f} vs {base}: {change:.3e}");
        assert!(
            (change - quoted).abs() <= within,
            "doubling {name}: {f} vs {base} ({change:e}, quoted {quoted:e})"
        );
    }
}

/// The shipped tires converge over the working range, 0.25-1.5 in at
/// 10-36 psi (the corners, at a coarse discretisation N = 8, K = 12; the
/// full grid at the defaults is in the README), and the load behaves: it
/// rises with the deflection and with the pressure.
#[test]
fn shipped_tires_converge_over_the_working_range() {
    for (name, _) in crate::model::tire::EMBEDDED {
        let mut loads = vec![];
        for psi in [10.0, 36.0] {
            let mut t = Tire::load(name).unwrap();
            t.model.kinematics = crate::model::tire::Kinematics::Nonlinear;
            t.model.meridional_terms = 8;
            t.model.harmonics = 12;
            t.model.quadrature_points = crate::model::tire::ModelOptions::default_quadrature(8);
            t.model.theta_points = 25;
            t.pressure = psi * 6894.757293168;
            let b = BasisTables::new(8, t.model.quadrature_points);
            let d = Design::new(&t, &b).unwrap();
            let nl = super::NonlinearSolver::new(&d, &b).unwrap();
            let f: Vec<f64> = [0.25, 1.5]
                .iter()
                .map(|h| {
                    let s = nl
                        .at_deflection(h * INCH)
                        .unwrap_or_else(|e| panic!("{name} at {psi} psi, {h} in: {e}"));
                    assert!(s.convergence.final_decrement_J <= s.convergence.tolerance_J);
                    s.contact.load
                })
                .collect();
            assert!(
                f[0] > 0.0 && f[1] > 3.0 * f[0],
                "{name} at {psi} psi: {f:?}"
            );
            loads.push(f);
        }
        for h in 0..2 {
            assert!(
                loads[1][h] > loads[0][h],
                "{name}: pressure stiffening {loads:?}"
            );
        }
    }
}
