//! `tiresweep bench`: phase timings of one load solve, for the README's
//! performance figures (benchmarks, not tests: these machines are noisy).

use crate::model::basis::BasisTables;
use crate::model::design::Design;
use crate::model::error::Result;
use crate::model::tire::Tire;
use crate::solvers::loading::LoadSolver;
use std::fmt::Write;
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// One run's phase durations (ms), from the instants between them.
fn record(times: &mut [Vec<f64>], marks: &[Instant]) {
    for (v, w) in times.iter_mut().zip(marks.windows(2)) {
        v.push((w[1] - w[0]).as_secs_f64() * 1e3);
    }
}

/// A line per phase (its median), then the sum of phases `solve` as the
/// single load solve.
fn phase_lines(
    out: &mut String,
    names: &[&str],
    times: &[Vec<f64>],
    solve: std::ops::Range<usize>,
    solve_name: &str,
) {
    let med: Vec<f64> = times.iter().map(|v| median(v.clone())).collect();
    let w = names.iter().map(|n| n.len()).max().unwrap_or(0).max(45);
    for (n, t) in names.iter().zip(&med) {
        let _ = writeln!(out, "  {n:<w$} {t:>9.3} ms");
    }
    let total: f64 = med[solve].iter().sum();
    let _ = writeln!(out, "  {solve_name:<w$} {total:>9.3} ms");
}

/// Median wall time of each phase over `repeat` runs.
pub(crate) fn load_solve(t: &Tire, h: f64, repeat: usize) -> Result<String> {
    if t.model.kinematics == crate::model::tire::Kinematics::Nonlinear {
        return nonlinear_solve(t, h, repeat);
    }
    let m = &t.model;
    let mut times: [Vec<f64>; 5] = Default::default();
    let mut last = None;
    for _ in 0..repeat {
        let t0 = Instant::now();
        let basis = BasisTables::new(m.meridional_terms, m.quadrature_points);
        let t1 = Instant::now();
        let d = Design::new(t, &basis)?;
        let t2 = Instant::now();
        let s = LoadSolver::new(&d, &basis)?;
        let t3 = Instant::now();
        let c = s.at_deflection(h)?;
        let t4 = Instant::now();
        let r = s.report(&c)?;
        let t5 = Instant::now();
        record(&mut times, &[t0, t1, t2, t3, t4, t5]);
        last = Some((
            r.figures.load_N,
            c.forces.iter().filter(|f| f.2 > 0.0).count(),
            c.iterations,
        ));
    }
    let (load, active, iterations) = last.expect("repeat >= 1");
    let names = [
        "basis tables (once per sweep)",
        "geometry + laminate at nodes",
        "inflate + assemble + factor + compliance",
        "contact solve",
        "report (cord loads, interply shear)",
    ];
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{} at {:.4} m: N = {}, K = {}, Q = {}, tread cells {} x {}; load {:.1} N, {} cells in contact, {} iterations",
        t.name,
        h,
        m.meridional_terms,
        m.harmonics,
        m.quadrature_points,
        m.tread_cells_s,
        m.tread_cells_theta,
        load,
        active,
        iterations
    );
    phase_lines(
        &mut out,
        &names,
        &times,
        1..4,
        "single load solve (geometry .. contact)",
    );
    Ok(out)
}

/// The nonlinear mode's phases (docs/model.md §11): stage-1 Newton, the
/// linearised model about the inflated state (the preconditioner), stage-2
/// Newton-Krylov with contact, report.
fn nonlinear_solve(t: &Tire, h: f64, repeat: usize) -> Result<String> {
    use crate::solvers::nonlinear::{NonlinearSolver, solve};
    let m = &t.model;
    let mut times: [Vec<f64>; 6] = Default::default();
    let mut last = None;
    for _ in 0..repeat {
        let t0 = Instant::now();
        let basis = BasisTables::new(m.meridional_terms, m.quadrature_points);
        let t1 = Instant::now();
        let d = Design::new(t, &basis)?;
        let t2 = Instant::now();
        let inf = solve::inflate(&d, &basis)?;
        let t3 = Instant::now();
        let s = NonlinearSolver::inflated(&d, &basis, inf)?;
        let t4 = Instant::now();
        let c = s.at_deflection(h)?;
        let t5 = Instant::now();
        let r = s.report(&c)?;
        let t6 = Instant::now();
        record(&mut times, &[t0, t1, t2, t3, t4, t5, t6]);
        last = Some((r.figures.load_N, c.convergence.clone()));
    }
    let (load, conv) = last.expect("repeat >= 1");
    let names = [
        "basis tables (once per sweep)",
        "geometry + laminate at nodes",
        "stage 1: Newton at k = 0",
        "linearised model: assemble + factor + compliance",
        "stage 2: Newton-Krylov with contact",
        "report (cord loads, interply shear)",
    ];
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{} at {:.4} m, nonlinear: N = {}, K = {}, Q = {}, M = {}, tread cells {} x {}; load {:.1} N; \
         {} steps, {} Newton and {} Krylov iterations",
        t.name,
        h,
        m.meridional_terms,
        m.harmonics,
        m.quadrature_points,
        m.theta_points,
        m.tread_cells_s,
        m.tread_cells_theta,
        load,
        conv.steps,
        conv.newton_iterations,
        conv.krylov_iterations
    );
    phase_lines(
        &mut out,
        &names,
        &times,
        1..5,
        "single load solve (geometry .. stage 2)",
    );
    Ok(out)
}
