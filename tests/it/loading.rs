//! Model A, stage 2 (the loaded tire): the public checks A9.4-A9.6 of docs/model.md §13.3,
//! contact consistency, symmetry and the seed's rectangle.

use tiresweep::model::basis::BasisTables;
use tiresweep::model::design::Design;
use tiresweep::model::tire::{ContactMode, Tire};
use tiresweep::solvers::contact::{self, Mode};
use tiresweep::solvers::loading::{LoadReport, LoadSolver};

const IN: f64 = 0.0254;
const PSI: f64 = 6894.757293168361;

fn cooper() -> Tire {
    Tire::load("cooper-8.00-14").unwrap()
}

/// Run `f` on the load solver of tire `t`.
fn with_solver<R>(t: &Tire, f: impl FnOnce(&LoadSolver) -> R) -> R {
    let basis = BasisTables::new(t.model.meridional_terms, t.model.quadrature_points);
    let d = Design::new(t, &basis).unwrap();
    let s = LoadSolver::new(&d, &basis).unwrap();
    f(&s)
}

fn report(t: &Tire, h: f64) -> LoadReport {
    with_solver(t, |s| s.report(&s.at_deflection(h).unwrap()).unwrap())
}

/// A9.4: F = dPi*/dH (central difference) and F = integral of the contact
/// pressure. In seed mode the patch half-angle follows the edge-pressure rule,
/// not the energy, so there the identity holds at the fixed rectangle.
#[test]
fn load_is_the_derivative_of_the_minimised_potential() {
    for contact in [ContactMode::Unilateral, ContactMode::Seed] {
        let mut t = cooper();
        t.model.contact = contact;
        with_solver(&t, |s| {
            for h in [0.5 * IN, 1.0 * IN] {
                let c = s.at_deflection(h).unwrap();
                let dh = 1e-5 * h;
                let energy = |hh: f64| match contact {
                    ContactMode::Unilateral => s.at_deflection(hh).unwrap().energy,
                    ContactMode::Seed => {
                        contact::solve(
                            &s.compliance,
                            &s.surface,
                            c.grid.clone(),
                            hh,
                            Mode::Rectangle,
                        )
                        .unwrap()
                        .energy
                    }
                };
                let de = (energy(h + dh) - energy(h - dh)) / (2.0 * dh);
                assert!(
                    (de / c.load - 1.0).abs() < 1e-6,
                    "{contact:?} at {h}: dPi/dH = {de}, F = {}",
                    c.load
                );
                // the footprint's pressure times the cell areas
                let r = s.report(&c).unwrap();
                let integral: f64 = c
                    .forces
                    .iter()
                    .map(|&(i, j, _)| {
                        let p = r
                            .footprint
                            .iter()
                            .find(|x| {
                                x.s_m == c.grid.stations[i].s && x.theta_rad == c.grid.theta[j]
                            })
                            .map_or(0.0, |x| x.pressure_Pa);
                        p * c.grid.area(i, j)
                    })
                    .sum();
                assert!((integral / c.load - 1.0).abs() < 1e-12);
            }
        });
    }
}

/// A9.5: with prestress the load at a fixed deflection rises markedly with
/// pressure; with prestress and V2 off it barely changes.
#[test]
fn pressure_stiffening() {
    let load = |p: f64, prestress: bool| {
        let mut t = cooper();
        t.pressure = p * PSI;
        t.model.prestress = prestress;
        report(&t, IN).figures
    };
    let (a, b) = (load(10.0, true), load(30.0, true));
    assert!(b.load_N / a.load_N > 1.5, "{} -> {}", a.load_N, b.load_N);
    let (c, d) = (load(10.0, false), load(30.0, false));
    // the figures of docs/model.md §13.5 (A9.5) to the lbf they are quoted
    // in: this program's own earlier values, a regression guard
    let lbf =
        |f: &tiresweep::solvers::loading::LoadFigures| (f.load_N / 4.448_221_615_260_5).round();
    let middle = |prestress| lbf(&load(20.0, prestress));
    assert_eq!(
        [
            lbf(&a),
            middle(true),
            lbf(&b),
            lbf(&c),
            middle(false),
            lbf(&d)
        ],
        [751.0, 1098.0, 1393.0, 304.0, 297.0, 290.0]
    );
    assert!(
        (d.load_N / c.load_N - 1.0).abs() < 0.1,
        "{} -> {}",
        c.load_N,
        d.load_N
    );
    // F / (p A) is of order one
    for f in [a, b] {
        assert!(
            (0.5..3.0).contains(&f.load_over_pressure_area),
            "{}",
            f.load_over_pressure_area
        );
    }
}

/// Unilateral contact: no tension anywhere, compression exactly where there
/// is pressure (a consistent contact set), and load control hits its target.
#[test]
fn unilateral_contact_is_consistent() {
    let t = cooper();
    with_solver(&t, |s| {
        let c = s.at_deflection(IN).unwrap();
        let mt = c.grid.nt() + 2;
        let mut touching = 0;
        for &(i, j, f) in &c.forces {
            let delta = c.delta[i * mt + j];
            assert!(f >= 0.0, "tension {f} at ({i}, {j})");
            if f > 0.0 {
                touching += 1;
                assert!(delta > 0.0);
                assert!((f / (c.grid.spring(&s.surface, i, j) * delta) - 1.0).abs() < 1e-9);
            } else {
                assert!(
                    delta <= 1e-12,
                    "gap closed without pressure at ({i}, {j}): {delta}"
                );
            }
        }
        assert!(touching > 20);
        // Maxwell-Betti reciprocity of the tread compliance
        let t = s.compliance.theta_matrix(&[&c.grid.tf[3], &c.grid.tf[17]]);
        let (b27, b72) = (
            s.compliance.block(2, 7, &t, &t),
            s.compliance.block(7, 2, &t, &t),
        );
        let (c12, c21) = (b27[(0, 1)], b72[(1, 0)]);
        assert!((c12 / c21 - 1.0).abs() < 1e-9 && c12 > 0.0);
        // C over the cells from harmonic sums at angle differences equals
        // the direct sums over every angle pair
        let (ns, nt) = (c.grid.ns(), c.grid.nt());
        let cells = s.compliance.cells(ns, nt, c.grid.dtheta);
        let tc = s
            .compliance
            .theta_matrix(&c.grid.tf[1..=nt].iter().collect::<Vec<_>>());
        let scale = cells[(0, 0)];
        for (i, i2) in [(1, 1), (2, 7), (7, 2), (ns, 1)] {
            let b = s.compliance.block(i, i2, &tc, &tc);
            for m in 0..nt {
                for n in 0..nt {
                    let fast = cells[((i - 1) * nt + m, (i2 - 1) * nt + n)];
                    assert!(
                        (fast - b[(m, n)]).abs() < 1e-12 * scale,
                        "({i}, {m}) - ({i2}, {n}): {fast} against {}",
                        b[(m, n)]
                    );
                }
            }
        }
        // load control
        let target = 1000.0 * 4.4482216152605;
        let by_load = s.at_load(target).unwrap();
        // the search stops within 1e-9 of the target (README: `--load`)
        assert!((by_load.load / target - 1.0).abs() < 1e-9);
        assert!(by_load.height > 0.5 * IN && by_load.height < 2.0 * IN);
    });
}

/// The footprint map is symmetric fore-aft and left-right, and the deformed
/// midline at theta = 0 is symmetric about the midplane.
#[test]
fn footprint_and_midline_are_symmetric() {
    let r = report(&cooper(), IN);
    let key = |x: f64, y: f64| ((x * 1e6).round() as i64, (y * 1e6).round() as i64);
    let map: std::collections::HashMap<_, _> = r
        .footprint
        .iter()
        .map(|c| (key(c.x_m, c.y_m), c.pressure_Pa))
        .collect();
    for c in &r.footprint {
        for (sx, sy) in [(-1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)] {
            assert_eq!(map[&key(sx * c.x_m, sy * c.y_m)], c.pressure_Pa);
        }
    }
    let m = &r.midline;
    let n = m.s_m.len();
    for i in 0..n {
        let j = n - 1 - i;
        assert!((m.rho_deformed_m[i] - m.rho_deformed_m[j]).abs() < 1e-12);
        assert!((m.z_deformed_m[i] + m.z_deformed_m[j]).abs() < 1e-12);
    }
    // and the patch is longer than wide at 1 in, the tire pressed flat at the crown
    let f = &r.figures;
    assert!(f.crown_deflection_m > 0.8 * IN && f.crown_deflection_m < IN);
    assert!(f.sidewall_bulge_m > 0.0);
}

/// Seed mode: a rectangle of the full tread width over |theta| <= theta_c,
/// with the mean column pressure across the width at its edge vanishing.
#[test]
fn seed_mode_gives_a_rectangular_patch() {
    let mut t = cooper();
    t.model.contact = ContactMode::Seed;
    with_solver(&t, |s| {
        let c = s.at_deflection(IN).unwrap();
        let (ns, nt) = (c.grid.ns(), c.grid.nt());
        assert_eq!(c.forces.len(), ns * nt);
        let r = s.report(&c).unwrap();
        assert!((r.figures.patch_width_m / t.tread.width - 1.0).abs() < 1e-9);
        let tc = c.grid.theta[nt + 1];
        assert!((r.figures.patch_half_length_m / (s.surface.r0 * tc.sin()) - 1.0).abs() < 1e-12);
        let mt = nt + 2;
        let edge: f64 = (1..=ns)
            .map(|i| c.delta[i * mt + nt + 1] / c.grid.stations[i].q)
            .sum();
        let centre: f64 = (1..=ns)
            .map(|i| c.delta[i * mt] / c.grid.stations[i].q)
            .sum();
        assert!(
            edge.abs() < 1e-6 * centre.abs(),
            "edge {edge} centre {centre}"
        );
        assert!(c.iterations >= 2);
    });
}

/// A9.6: doubling N and K moves the load and the patch length by under 1 %
/// (the limit), by the 0.07 % and 0.55 % docs/model.md §13.5 and the README
/// quote (to their last digit: a regression guard of the convergence).
#[test]
fn load_and_patch_converge_under_doubling() {
    let t = cooper();
    let base = report(&t, IN).figures;
    let mut fine = t.clone();
    fine.model.meridional_terms *= 2;
    fine.model.quadrature_points *= 2;
    fine.model.harmonics *= 2;
    let f = report(&fine, IN).figures;
    assert!(
        (f.load_N / base.load_N - 1.0).abs() < 0.01,
        "{} {}",
        base.load_N,
        f.load_N
    );
    assert!(
        (f.patch_length_m / base.patch_length_m - 1.0).abs() < 0.01,
        "{} {}",
        base.patch_length_m,
        f.patch_length_m
    );
    let pct = |a: f64, b: f64| (100.0 * (a / b - 1.0).abs() * 100.0).round() / 100.0;
    assert_eq!(
        [
            pct(f.load_N, base.load_N),
            pct(f.patch_length_m, base.patch_length_m)
        ],
        [0.07, 0.55]
    );
}

/// A low-section tire: a circular carcass 8 mm across on a 2 mm tread,
/// half the section height about 4.8 mm, below the 2 % of the tread radius
/// (5.2 mm) that the load search used to start from.
fn low_section() -> Tire {
    let t: Vec<f64> = (0..12).map(|i| 2.4 * i as f64 / 11.0).collect();
    let list = |f: &dyn Fn(f64) -> f64| {
        t.iter()
            .map(|&t| format!("{}", f(t)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let text = Tire::source_text("cooper-8.00-14")
        .unwrap()
        .replace(
            "profile = \"netting\"",
            &format!(
                "profile = \"table\"\nrho = [{}]\nz = [{}]\npoint_precision = 0",
                list(&|t| 0.25 + 0.004 * t.cos()),
                list(&|t| 0.004 * t.sin())
            ),
        )
        .replace("crown_thickness = \"11 mm\"", "crown_thickness = \"2 mm\"")
        .replace("width = \"5.0 in\"", "width = \"5 mm\"")
        .replace("surface_radius = \"10 in\"", "surface_radius = \"10 mm\"")
        .lines()
        .filter(|l| !l.starts_with("crown_radius") && !l.starts_with("bead_"))
        .collect::<Vec<_>>()
        .join("\n");
    Tire::from_toml_str(&text).unwrap()
}

#[test]
fn load_control_works_on_a_low_section_tire() {
    with_solver(&low_section(), |s| {
        let h_max = s.max_deflection();
        assert!(h_max < 0.02 * s.surface.r0, "{h_max}");
        let want = s.at_deflection(0.2 * h_max).unwrap().load;
        let c = s.at_load(want).unwrap();
        assert!((c.load / want - 1.0).abs() < 1e-6, "{} vs {want}", c.load);
        assert!(
            (c.height / (0.2 * h_max) - 1.0).abs() < 1e-3,
            "{}",
            c.height
        );
    });
}

#[test]
fn deflection_errors_name_no_flag_and_tiny_deflections_are_refused() {
    with_solver(&cooper(), |s| {
        let e = s.at_deflection(5.0 * IN).unwrap_err().to_string();
        assert!(
            e.contains("deflection 0.1270 m (5.0000 in) must be positive and at most half the section height"),
            "{e}"
        );
        assert!(!e.contains("--"), "{e}");
        let e = s.at_deflection(1e-300).unwrap_err().to_string();
        assert!(
            e.contains("deflection 1.000e-300 m (3.937e-299 in) is below the smallest solved"),
            "{e}"
        );
        // the smallest deflection solved gives finite figures and a load near 0
        let c = s.at_deflection(s.min_deflection()).unwrap();
        assert!(
            c.load.is_finite() && c.load >= 0.0 && c.load < 1.0,
            "{}",
            c.load
        );
        let r = s.report(&c).unwrap();
        let json = serde_json::to_value(&r).unwrap();
        for (k, v) in json.as_object().unwrap() {
            assert!(
                !v.is_null() && v.as_f64().is_none_or(f64::is_finite),
                "{k}: {v}"
            );
        }
        assert!(!r.footprint.is_empty());
        for cell in &r.footprint {
            let v = [
                cell.x_m,
                cell.y_m,
                cell.s_m,
                cell.theta_rad,
                cell.pressure_Pa,
            ];
            assert!(v.iter().all(|x| x.is_finite()), "{v:?}");
        }
        let e = s.at_load(-1.0).unwrap_err().to_string();
        assert!(
            e.contains("load -1 N must be positive") && !e.contains("--"),
            "{e}"
        );
    });
}

/// The contact systems a load solver keeps per grid (compliance over the
/// cells, factors of settled active sets) change no answer: a second load
/// solve on the same solver, which reuses them, and a solve on a fresh
/// solver agree bit for bit, and so does a deflection solve after them.
#[test]
fn kept_contact_systems_change_no_answer() {
    let t = cooper();
    let basis = BasisTables::new(t.model.meridional_terms, t.model.quadrature_points);
    let d = Design::new(&t, &basis).unwrap();
    let reused = LoadSolver::new(&d, &basis).unwrap();
    let first = reused.at_load(4000.0).unwrap();
    let again = reused.at_load(4000.0).unwrap();
    let after = reused.at_deflection(first.height).unwrap();
    let fresh = LoadSolver::new(&d, &basis).unwrap();
    let cold = fresh.at_load(4000.0).unwrap();
    for c in [&again, &cold] {
        assert_eq!(c.height.to_bits(), first.height.to_bits());
        assert_eq!(c.load.to_bits(), first.load.to_bits());
        assert_eq!(c.stiffness.to_bits(), first.stiffness.to_bits());
        assert_eq!(c.iterations, first.iterations);
        assert_eq!(c.forces, first.forces);
    }
    let cold_h = LoadSolver::new(&d, &basis)
        .unwrap()
        .at_deflection(first.height)
        .unwrap();
    assert_eq!(after.forces, cold_h.forces);
    assert_eq!(after.delta.len(), cold_h.delta.len());
    for (a, b) in after.delta.iter().zip(&cold_h.delta) {
        assert_eq!(a.to_bits(), b.to_bits());
    }
}

/// A sweep row's report (figures only) has the figures of the full report.
#[test]
fn report_figures_are_those_of_the_full_report() {
    with_solver(&cooper(), |s| {
        let c = s.at_deflection(1.0 * IN).unwrap();
        let (full, row) = (s.report(&c).unwrap(), s.report_figures(&c).unwrap());
        assert_eq!(
            serde_json::to_string(&full.figures).unwrap(),
            serde_json::to_string(&row.figures).unwrap()
        );
        assert_eq!(
            serde_json::to_string(&full.inflation).unwrap(),
            serde_json::to_string(&row.inflation).unwrap()
        );
        assert!(!full.footprint.is_empty() && row.footprint.is_empty());
        assert_eq!(full.midline.s_m.len(), 81);
    });
}

/// The carcass coefficients of a contact state solve the harmonic blocks
/// directly: `K_k x_k = -G_k F` for every k, and `Compliance::solve_blocks`
/// inverts every block, to round-off. With 11 harmonics the blocks k >= 1
/// fill one batch of eight lanes and one of three (five lanes padded), so
/// the lanes past a batch's end are covered too.
#[test]
fn coefficients_and_block_solves_satisfy_each_harmonic_block() {
    use tiresweep::model::energy::{self, Scope};
    let mut t = cooper();
    t.model.harmonics = 11;
    let basis = BasisTables::new(t.model.meridional_terms, t.model.quadrature_points);
    let d = Design::new(&t, &basis).unwrap();
    let s = LoadSolver::new(&d, &basis).unwrap();
    let m = energy::assemble(
        &basis,
        &d.nodes,
        &tiresweep::solvers::loading::stage2_terms(&d, &s.inflation),
        Scope::All,
    );
    let c = s.at_deflection(IN).unwrap();
    assert!(c.forces.iter().filter(|f| f.2 > 0.0).count() > 10);
    let x = s.coefficients(&c);
    let (n, nk) = (t.model.meridional_terms, t.model.harmonics + 1);
    assert_eq!(x.len(), nk);
    let comp = &s.compliance;
    let block = |k: usize| if k == 0 { m.block0() } else { m.block(k) };
    let rows = |k: usize| if k == 0 { 2 * n } else { 3 * n };
    let residual = |k: usize, xk: &[f64], rhs: &[f64]| {
        let a = block(k);
        let scale = rhs.iter().fold(0.0f64, |s, v| s.max(v.abs()));
        (0..rows(k))
            .map(|i| ((0..rows(k)).map(|j| a[(i, j)] * xk[j]).sum::<f64>() - rhs[i]).abs())
            .fold(0.0f64, f64::max)
            / scale
    };
    for k in 0..nk {
        // -G_k F: the tread forces through the load vectors and theta factors
        let mut rhs = vec![0.0; rows(k)];
        for &(i, j, f) in &c.forces {
            let (tc, ts) = &c.grid.tf[j];
            for (r, v) in rhs.iter_mut().enumerate() {
                *v -= f * (tc[k] * comp.load[(r, i)] + ts[k] * comp.load[(r, comp.ms + i)]);
            }
        }
        let worst = residual(k, &x[k], &rhs);
        assert!(worst < 1e-10, "coefficients, k = {k}: residual {worst:e}");
        assert!(x[k][rows(k)..].iter().all(|&v| v == 0.0), "k = {k} padding");
    }
    // K_k^-1 of an arbitrary right-hand side, every harmonic at once
    let r: Vec<f64> = (0..3 * n * nk)
        .map(|e| {
            if e % (3 * n) < rows(e / (3 * n)) {
                ((e * 7) % 13) as f64 - 6.0
            } else {
                0.0
            }
        })
        .collect();
    let y = comp.solve_blocks(&r);
    for k in 0..nk {
        let span = 3 * n * k..3 * n * k + rows(k);
        let worst = residual(k, &y[span.clone()], &r[span]);
        assert!(worst < 1e-10, "solve_blocks, k = {k}: residual {worst:e}");
    }
}

/// The solvers' work on the default tire stays what it is (issue 25: a
/// broken preconditioner or active set would still converge, only slower).
/// The bounds are 1.25x (Newton, active set) and 1.5x (Krylov) the counts of
/// today's solver: regression guards on efficiency, not validation.
#[test]
fn iteration_counts_stay_bounded() {
    // (deflection in, linear active-set passes, nonlinear Newton, Krylov), today
    // 4/5/5, 25/26/27 Newton (17 of them inflation), 72/145/294 Krylov
    for (h, active, newton, krylov) in [(0.5, 5, 31, 108), (1.0, 6, 33, 218), (1.5, 6, 34, 441)] {
        let mut t = cooper();
        let r = report(&t, h * 0.0254);
        let passes = r.figures.contact_iterations;
        assert!(
            (1..=active).contains(&passes),
            "{h} in: {passes} active-set passes"
        );
        t.model.kinematics = tiresweep::model::tire::Kinematics::Nonlinear;
        let b = BasisTables::new(t.model.meridional_terms, t.model.quadrature_points);
        let d = Design::new(&t, &b).unwrap();
        let s = tiresweep::solvers::nonlinear::NonlinearSolver::new(&d, &b).unwrap();
        let r = s.report(&s.at_deflection(h * 0.0254).unwrap()).unwrap();
        let c = r
            .nonlinear
            .expect("the nonlinear report carries its convergence");
        assert!(
            c.newton_iterations >= c.steps && c.newton_iterations <= newton,
            "{h} in: {} Newton iterations over {} steps",
            c.newton_iterations,
            c.steps
        );
        assert!(
            (1..=krylov).contains(&c.krylov_iterations),
            "{h} in: {} Krylov iterations",
            c.krylov_iterations
        );
        assert!(
            c.final_decrement_J <= c.tolerance_J,
            "{h} in: not converged: {c:?}"
        );
    }
}

/// A shell in hoop compression after inflation (a constant angle law at a
/// low crown angle) is unstable under its prestress: the error names the
/// crown angle and the law, and without the prestress term it solves.
#[test]
fn an_unstable_inflated_shell_names_the_crown_angle_and_the_law() {
    for (angle, shown) in [("1e-6 deg", "1.0e-6"), ("10 deg", "10.00")] {
        let a = format!("plies.crown_angle={angle}");
        let args = [
            "load",
            "--deflection",
            "1 in",
            "--set",
            &a,
            "--set",
            "plies.angle_law=constant",
        ];
        for needle in [
            "the inflated shell is in compression (a membrane force of -".to_string(),
            format!(
                "with plies.angle_law = \"constant\" at plies.crown_angle = {shown} deg: raise plies.crown_angle or use the pantograph law"
            ),
        ] {
            crate::common::run_fails(&args, &needle);
        }
    }
    crate::common::run_ok(
        &[
            "load",
            "--deflection",
            "1 in",
            "--set",
            "plies.crown_angle=10 deg",
            "--set",
            "plies.angle_law=constant",
            "--set",
            "model.prestress=false",
        ],
        &[],
    );
}

/// A8, the seed's comparison (docs/model.md §13.5): the table's figures for
/// both contact modes at 0.5 and 1 in, to the digits the table gives. These
/// are this program's own earlier values (a regression guard, not a
/// validation: the seed's own columns are computed with 3 terms and assumed
/// properties, and the table's point is how far the converged shell lies from
/// them). With them, the seed mode's failure of A9.4 overall: the slope of
/// its minimised potential is 6.5 % above its load at 0.5 in, 0.8 % at 1 in.
#[test]
fn a8_the_seeds_comparison_is_as_documented() {
    let lbf = 4.4482216152605;
    let round = |x: f64, unit: f64, digits: i32| {
        let f = 10f64.powi(digits);
        (x / unit * f).round() / f
    };
    // (mode, H in): patch half-length, crown deflection, bulge (in), load (lbf), F/(p A)
    let table = [
        (
            ContactMode::Unilateral,
            0.5,
            [2.54, 0.484, 0.027, 343.0, 0.98],
        ),
        (
            ContactMode::Seed,
            0.5,
            [2.03, 0.485, 0.019, 312.0, f64::NAN],
        ),
        (
            ContactMode::Unilateral,
            1.0,
            [3.89, 0.979, 0.127, 1098.0, 1.59],
        ),
        (
            ContactMode::Seed,
            1.0,
            [3.57, 0.979, 0.124, 1088.0, f64::NAN],
        ),
    ];
    for (mode, h, quoted) in table {
        let mut t = cooper();
        t.model.contact = mode;
        assert!((t.pressure / (20.0 * PSI) - 1.0).abs() < 1e-12);
        let f = report(&t, h * IN).figures;
        let got = [
            round(f.patch_half_length_m, IN, 2),
            round(f.crown_deflection_m, IN, 3),
            round(f.sidewall_bulge_m, IN, 3),
            round(f.load_N, lbf, 0),
            round(f.load_over_pressure_area, 1.0, 2),
        ];
        for (k, (g, q)) in got.iter().zip(quoted).enumerate() {
            assert!(
                q.is_nan() || *g == q,
                "{mode:?} at {h} in, figure {k}: {g}, quoted {q}"
            );
        }
    }
    // seed mode: dPi*/dH of the whole solution (the rectangle moving with H)
    let mut t = cooper();
    t.model.contact = ContactMode::Seed;
    with_solver(&t, |s| {
        let e = |h: f64| s.at_deflection(h).unwrap().energy;
        for (h, quoted) in [(0.5 * IN, 6.5), (IN, 0.8)] {
            let dh = 1e-4 * h; // the slope is converged to 1e-5 % at this step
            let slope = (e(h + dh) - e(h - dh)) / (2.0 * dh);
            let load = s.at_deflection(h).unwrap().load;
            let off = round(100.0 * (slope / load - 1.0), 1.0, 1);
            assert_eq!(off, quoted, "at {h}: dPi/dH {slope}, F {load}");
        }
    });
}
