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

/// One staged sweep (all of `spec`'s designs, into `opts.out`), timed by
/// stage as summary.json's `stage_seconds` has it: where a backend spends
/// a sweep, the device stages included (`bench --backend`).
pub(crate) fn sweep_stages(
    spec: &crate::study::sweep::spec::SweepSpec,
    name: &str,
    opts: &crate::study::sweep::run::RunOptions,
) -> Result<String> {
    let s = crate::study::sweep::run::run(spec, opts)?;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "sweep {name}: {} designs ({} ok) on backend {} ({}), {} threads, batches of {}",
        s.designs_evaluated_this_run, s.designs_ok, s.backend, s.adapter, s.threads, s.batch_size
    );
    let _ = writeln!(
        out,
        "  {:.1} designs/s ({:.3} s wall)",
        s.designs_per_second, s.seconds
    );
    let seconds = |st: &str, on: &str| s.stage_seconds[st][on].as_f64();
    let host = |st: &str| seconds(st, "host").unwrap_or(0.0);
    let names = [
        "prepare",
        "assemble",
        "inflate",
        "factor",
        "compliance",
        "contact",
        "solve",
    ];
    let total: f64 = names.iter().map(|n| host(n)).sum();
    let _ = writeln!(out, "  stage       host s  share  device s");
    // the stages that only a device runs, shown where one ran them
    let shown =
        |n: &str| !matches!(n, "factor" | "compliance" | "contact") || s.device_stages.contains(&n);
    for n in names.into_iter().filter(|&n| shown(n)) {
        let what = match n {
            "prepare" => "tire, midline, laminate, node tables",
            "assemble" => "the assemblies of what is not factored on a device",
            "inflate" => "stage 1 (inflation)",
            "factor" => "stage 2 assembled and factored on the device, and its tread",
            "compliance" => "C over the first grid's cells, on the device (host: under factor)",
            "contact" => "the first contact at a deflection, on the device (host: under factor)",
            _ => "stage 2 (compliance, contact, report)",
        };
        let device = match seconds(n, "device") {
            Some(d) => format!("{d:>9.3}"),
            None => format!("{:>9}", "-"),
        };
        let _ = writeln!(
            out,
            "  {n:<9} {:>9.3} {:>5.1} % {device}  {what}",
            host(n),
            100.0 * host(n) / total.max(1e-12)
        );
    }
    let stages = match s.device_stages.is_empty() {
        true => "none".to_string(),
        false => s.device_stages.join(", "),
    };
    let _ = writeln!(
        out,
        "  on the device: {stages}; designs finished on the CPU: {}",
        s.designs_finished_on_cpu
    );
    Ok(out)
}
