//! Model B (Lessem & Green): static equilibrium, calibration, the segment
//! load-deflection curve, the 2 x 8 in block, point contact, step convergence.

use crate::common;

use common::{assert_finite_keys, run_fails, run_ok};
use tiresweep::solvers::obstacle::profile::Obstacle;
use tiresweep::solvers::obstacle::{Carriage, Names, Segments, SweepObstacle, Traversal};

const IN: f64 = 0.0254;
const LBF: f64 = 4.4482216152605;

fn seed_case(segments: usize, half_angle_deg: f64, dt: f64) -> Traversal {
    let seg = Segments::new(14.2 * IN, segments, half_angle_deg.to_radians());
    let k = seg.calibrate(1000.0 * LBF, IN).unwrap();
    Traversal {
        k,
        segments: seg,
        carriage: Carriage::default(),
        load: 1000.0 * LBF,
        speed: 2.0 * 0.3048,
        obstacle: Obstacle::parse("rect:2in:8in").unwrap(),
        dt,
    }
}

#[test]
fn static_equilibrium_on_flat_ground() {
    let mut t = seed_case(10, 40.0, 2.5e-4);
    t.obstacle = Obstacle::Table {
        x: vec![0.0, 1.0],
        y: vec![0.0, 0.0],
    };
    let r = t.run().unwrap();
    let w = t.load;
    for s in &r.history {
        assert!(
            (s.fz / w - 1.0).abs() < 1e-3,
            "fz {} vs weight + F0 {w} at t = {}",
            s.fz,
            s.t
        );
        assert!(s.fx.abs() < 1e-6 * w);
    }
    // the segments are symmetric about the vertical: no horizontal force
    assert!((r.history[0].z + r.static_deflection).abs() < 1e-12);
}

#[test]
fn calibration_reproduces_its_point_and_the_curve_is_concave_upward() {
    let seg = Segments::new(14.2 * IN, 10, 40f64.to_radians());
    let (f1, d) = (1000.0 * LBF, IN);
    let k = seg.calibrate(f1, d).unwrap();
    assert!((seg.static_load(k, d) / f1 - 1.0).abs() < 1e-12);
    let f: Vec<f64> = (0..=40)
        .map(|i| seg.static_load(k, 3.0 * IN * i as f64 / 40.0))
        .collect();
    for w in f.windows(3) {
        assert!(w[2] - 2.0 * w[1] + w[0] >= -1e-9 * f1, "not concave upward");
    }
    // strictly stiffer at 2 in than at 0.5 in
    let slope = |i: usize| f[i + 1] - f[i];
    assert!(slope(26) > 1.5 * slope(6));
    // and the static deflection under F1 is the calibration deflection
    assert!((seg.static_deflection(k, f1).unwrap() / d - 1.0).abs() < 1e-9);
}

#[test]
fn block_force_restrains_then_propels_and_outlasts_the_obstacle() {
    let t = seed_case(10, 40.0, 2.5e-4);
    let r = t.run().unwrap();
    let h = &r.history;
    let (i_min, _) = h
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.fx.total_cmp(&b.1.fx))
        .unwrap();
    let (i_max, _) = h
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.fx.total_cmp(&b.1.fx))
        .unwrap();
    assert!(h[i_min].fx < -0.05 * t.load && h[i_max].fx > 0.05 * t.load);
    assert!(
        h[i_min].t < h[i_max].t,
        "restraining first, then propelling"
    );
    let first = h.iter().find(|s| s.fx.abs() > 0.02 * t.load).unwrap();
    assert!(first.fx < 0.0);
    // the axle climbs by about the obstacle height, and the run ends at rest
    assert!(r.summary.peak_z_m - r.history[0].z > 1.5 * IN);
    let last = h.last().unwrap();
    assert!((last.z - h[0].z).abs() < 0.02 * IN);
    let s = &r.summary;
    // the obstacle passes under the moving axle (x oscillates on the towing
    // spring) in about L / V
    let pass = 8.0 * IN / t.speed;
    assert!((s.obstacle_duration_s - pass).abs() < 0.1 * pass, "{s:?}");
    assert!(s.response_duration_s > 1.5 * s.obstacle_duration_s, "{s:?}");
}

#[test]
fn point_contact_response_lasts_no_longer_than_the_obstacle() {
    let t = seed_case(1, 40.0, 2.5e-4);
    let r = t.run().unwrap();
    let s = &r.summary;
    assert!(
        s.response_duration_s <= s.obstacle_duration_s + 2.0 * t.dt,
        "{s:?}"
    );
    assert!(s.response_duration_s > 0.5 * s.obstacle_duration_s);
    // and a point contact makes no horizontal force at all
    assert!(s.peak_fx_N.abs() < 1e-9 && s.min_fx_N.abs() < 1e-9);
}

#[test]
fn peaks_converge_as_the_step_halves() {
    let peaks = |dt: f64| {
        let s = seed_case(10, 40.0, dt).run().unwrap().summary;
        [s.peak_fx_N, s.min_fx_N, s.peak_z_m, s.peak_fz_N]
    };
    let runs: Vec<[f64; 4]> = [2e-3, 1e-3, 5e-4, 2.5e-4, 1.25e-4]
        .iter()
        .map(|&dt| peaks(dt))
        .collect();
    for q in 0..4 {
        let diff: Vec<f64> = runs.windows(2).map(|w| (w[1][q] - w[0][q]).abs()).collect();
        let scale = runs[4][q].abs();
        // 0.25 ms (about twice the default) is within 0.5 % of the half step
        assert!(diff[3] < 5e-3 * scale, "quantity {q}: {diff:?}");
        // and the changes shrink as the step halves
        assert!(diff[3] < diff[0], "quantity {q}: {diff:?}");
    }
}

#[test]
fn cli_writes_history_and_summary_and_rejects_bad_input() {
    let d = tempfile::tempdir().unwrap();
    let (csv, svg) = (d.path().join("h.csv"), d.path().join("h.svg"));
    let files = [
        "--out",
        csv.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
    ];
    let mut args = vec![
        "obstacle",
        "--format",
        "json",
        "--calibrate",
        "point:1000lbf@1in",
    ];
    args.extend(files);
    let out = run_ok(&args, &[]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_finite_keys(
        &v,
        &[
            "K_N_per_m",
            "mass_kg",
            "B_V_N_s_per_m",
            "B_H_N_s_per_m",
            "K_H_N_per_m",
            "F0_N",
            "radius_m",
            "speed_m_per_s",
            "static_deflection_m",
            "peak_fx_N",
            "min_fx_N",
            "peak_z_m",
            "min_z_m",
            "response_duration_s",
            "obstacle_duration_s",
        ],
    );
    assert_eq!(v["segment_angles_rad"].as_array().unwrap().len(), 10);
    // calibrated at 1000 lbf / 1 in and loaded with 1000 lbf: 1 in static
    assert!((v["static_deflection_m"].as_f64().unwrap() / IN - 1.0).abs() < 1e-6);
    let text = std::fs::read_to_string(&csv).unwrap();
    let header = text.lines().next().unwrap();
    assert!(header.starts_with("t_s,x_m,z_m,z_acc_m_per_s2,fx_N,fz_N,obstacle_height_m,delta_1_m"));
    assert!(header.ends_with("delta_10_m"));
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
    std::fs::write(&csv, "keep").unwrap();
    let carriage = d.path().join("c.toml");
    std::fs::write(&carriage, "[carriage]\nmass = \"300 lbm\"\nwheels = 2\n").unwrap();
    for (args, needle) in [
        (vec!["--obstacle", "rect:2in"], "--obstacle"),
        (vec!["--obstacle", "cone:3in"], "--obstacle"),
        (vec!["--calibrate", "point:1000lbf"], "--calibrate"),
        (vec!["--speed", "-2 ft/s"], "--speed"),
        (vec!["--speed", "2 psi"], "--speed"),
        (vec!["--segments", "0"], "--segments"),
        (
            vec!["--carriage", carriage.to_str().unwrap()],
            "carriage.wheels",
        ),
        (vec!["--load", "0 lbf"], "--load"),
        (vec!["--time-step", "50 ms"], "--time-step"),
    ] {
        let mut a = vec!["obstacle"];
        a.extend(&args);
        a.extend(files);
        run_fails(&a, needle);
    }
    assert_eq!(std::fs::read_to_string(&csv).unwrap(), "keep");
}

#[test]
fn csv_profiles_and_segment_dashpots() {
    let d = tempfile::tempdir().unwrap();
    let path = d.path().join("bump.csv");
    // the 2 x 8 in block as a table in inches (vertical faces as steep ramps)
    std::fs::write(&path, "x_in,height_in\n0,0\n0.01,2\n7.99,2\n8,0\n").unwrap();
    let table = Obstacle::parse(path.to_str().unwrap()).unwrap();
    assert!((table.height(4.0 * IN) - 2.0 * IN).abs() < 1e-12);
    assert!((table.length() - 8.0 * IN).abs() < 1e-12);
    let mut t = seed_case(10, 40.0, 2.5e-4);
    let block = t.run().unwrap().summary;
    t.obstacle = table;
    let from_csv = t.run().unwrap().summary;
    // nearly the same obstacle, nearly the same response
    assert!((from_csv.peak_z_m - block.peak_z_m).abs() < 0.02 * IN);
    assert!((from_csv.min_fx_N / block.min_fx_N - 1.0).abs() < 0.05);
    // dashpots in the segments leave the static state alone and damp the response
    let mut damped = seed_case(10, 40.0, 2.5e-4);
    damped.carriage.segment_damping_N_s_per_m = 2000.0;
    let r = damped.run().unwrap();
    assert!(
        (r.static_deflection - t.segments.static_deflection(t.k, t.load).unwrap()).abs() < 1e-12
    );
    assert!(
        r.summary.peak_fz_N > block.peak_fz_N,
        "dashpots add force on impact"
    );
    // bad CSV files are errors
    std::fs::write(&path, "0,0\n1,-2\n").unwrap();
    assert!(Obstacle::parse(path.to_str().unwrap()).is_err());
    std::fs::write(&path, "0,0\n0,1\n").unwrap();
    assert!(Obstacle::parse(path.to_str().unwrap()).is_err());
}

/// The error message of a library call that must fail.
fn err<T: std::fmt::Debug>(r: tiresweep::model::error::Result<T>) -> String {
    r.unwrap_err().to_string()
}

#[test]
fn default_step_is_converged_with_and_without_segment_dashpots() {
    let peaks = |c: f64, half: bool| {
        let mut t = seed_case(10, 40.0, 1.0);
        t.carriage.segment_damping_N_s_per_m = c;
        t.dt = t.default_dt() * if half { 0.5 } else { 1.0 };
        let s = t.run().unwrap().summary;
        (t.dt, [s.min_fx_N, s.peak_fx_N, s.peak_fz_N, s.peak_z_m])
    };
    let dashpot = 10.0 * LBF / IN;
    let mut defaults = vec![];
    for c in [0.0, dashpot] {
        let ((dt, a), (_, b)) = (peaks(c, false), peaks(c, true));
        for q in 0..4 {
            assert!(
                (a[q] - b[q]).abs() < 5e-3 * b[q].abs(),
                "c = {c}: quantity {q}: {a:?} at {dt} s vs {b:?} at half"
            );
        }
        defaults.push((dt, a));
    }
    // the default follows the fastest time scale: the seed's vertical mode,
    // underdamped, |s| = sqrt(K sum cos(phi_i) / m), over 128; shorter with
    // the dashpots (an overdamped, faster root)
    let t = seed_case(10, 40.0, 1.0);
    assert!((t.default_dt() - t.fastest_time_scale() / 128.0).abs() < 1e-15);
    let cos: f64 = t.segments.angles.iter().map(|p| p.cos()).sum();
    let s = (t.k * cos / t.carriage.mass_kg).sqrt();
    assert!(
        (defaults[0].0 * 128.0 * s - 1.0).abs() < 1e-9,
        "{defaults:?}"
    );
    assert!(defaults[1].0 < 0.6 * defaults[0].0, "{defaults:?}");
    // a dashpot loads the block's face over a segment width, not as a spike:
    // the restraining peak grows by a fraction, not 100-fold
    let ratio = defaults[1].1[0] / defaults[0].1[0];
    assert!(ratio > 1.05 && ratio < 1.5, "{defaults:?}");
}

#[test]
fn stable_step_is_the_rk4_limit_and_refused_beyond_it() {
    // undamped towing spring alone: RK4 is stable to h omega = 2 sqrt 2
    let mut c = Carriage {
        B_V_N_s_per_m: 0.0,
        B_H_N_s_per_m: 0.0,
        ..Carriage::default()
    };
    let omega = (c.K_H_N_per_m / c.mass_kg).sqrt();
    assert!((c.stable_dt() * omega / 8f64.sqrt() - 1.0).abs() < 1e-9);
    // a dashpot alone: to h C / m = 2.785293563 (the real-axis limit)
    c.K_H_N_per_m = 0.0;
    c.B_V_N_s_per_m = 1000.0;
    assert!((c.stable_dt() * 1000.0 / c.mass_kg / 2.785_293_563 - 1.0).abs() < 1e-8);
    // the traversal's limit includes the segment springs and the carriage
    let mut t = seed_case(10, 40.0, 1.0);
    t.carriage.K_H_N_per_m = 1e8;
    let stable = t.stable_dt();
    assert!(stable < Carriage::default().stable_dt() / 10.0);
    t.dt = 1.01 * stable;
    let e = err(t.run());
    assert!(
        e.starts_with("--time-step: ") && e.contains("longer than the largest stable step"),
        "{e}"
    );
    assert!(err(t.check(Names::Sweep)).starts_with("obstacle.time_step: "));
    // just inside the limit: stable, finite, no divergence
    t.dt = 0.99 * stable;
    let s = t.run().unwrap().summary;
    assert!(s.peak_fz_N.is_finite() && s.min_fx_N.is_finite());
}

#[test]
fn obstacles_taller_than_the_active_region_are_refused() {
    let seg = Segments::new(14.2 * IN, 10, 40f64.to_radians());
    // R (1 - cos 40 deg)
    assert!((seg.max_obstacle_height() / IN - 3.322_18).abs() < 1e-4);
    let mut t = seed_case(10, 40.0, 2.5e-4);
    t.obstacle = Obstacle::parse("rect:3.4in:8in").unwrap();
    let e = err(t.run());
    assert!(
        e.starts_with("--obstacle: the obstacle is 0.0864 m (3.40 in) tall, taller than the active region reaches, R (1 - cos phi_a) = 0.0844 m (3.32 in)"),
        "{e}"
    );
    t.obstacle = Obstacle::parse("rect:3.3in:8in").unwrap();
    assert!(t.run().is_ok());
    // a wider active region takes it
    let mut wide = seed_case(10, 60.0, 2.5e-4);
    wide.obstacle = Obstacle::parse("rect:3.4in:8in").unwrap();
    assert!(wide.run().unwrap().summary.peak_z_m - wide.run().unwrap().history[0].z > 3.0 * IN);
    // the CLI refuses before any solve, a wall in a CSV as well
    let d = tempfile::tempdir().unwrap();
    let wall = d.path().join("wall.csv");
    std::fs::write(&wall, "x_in,height_in\n0,0\n0.01,20\n8,20\n8.01,0\n").unwrap();
    for (ob, needle) in [
        (
            "rect:100in:8in",
            "--obstacle height: 100in is outside the plausible range (0, 39.37] in",
        ),
        (
            "rect:4in:8in",
            "--obstacle: the obstacle is 0.1016 m (4.00 in) tall, taller than the active region reaches",
        ),
        (
            wall.to_str().unwrap(),
            "--obstacle: the obstacle is 0.5080 m (20.00 in) tall",
        ),
    ] {
        run_fails(
            &[
                "obstacle",
                "--obstacle",
                ob,
                "--out",
                d.path().join("h.csv").to_str().unwrap(),
            ],
            needle,
        );
    }
    assert!(!d.path().join("h.csv").exists());
}

#[test]
fn csv_profiles_are_checked_line_by_line() {
    let d = tempfile::tempdir().unwrap();
    let path = d.path().join("p.csv");
    let p = path.to_str().unwrap();
    for (text, needle) in [
        (
            "x_m,height_m\n0,0\nnan,0.01\n0.2,0\n",
            "line 3: x and height must be finite numbers, got nan, 0.01",
        ),
        (
            "0,0\n0.1,inf\n0.2,0\n",
            "line 2: x and height must be finite numbers, got 0.1, inf",
        ),
        (
            "x_in,height_in\n0,0\n4,2\n3,2\n8,0\n",
            "line 4: x = 3 in does not increase past the line before (4 in)",
        ),
        ("0,0\n0.1,-0.01\n", "line 2: height -0.01 is negative"),
        (
            "x_in,height_in\n0,0\n",
            "needs at least two points (x, height), found 1",
        ),
        (
            "0,0\n0.1,5\n0.2,0\n",
            "line 2: height: 5 m is outside the plausible range (0, 1] m",
        ),
        (
            "0,0\n0.1\n",
            "line 2: expected two fields, x and height, found 1",
        ),
        (
            "0,0\n0.1,0.02,7\n0.2,0\n",
            "line 2: expected two fields, x and height, found 3",
        ),
    ] {
        std::fs::write(&path, text).unwrap();
        let e = err(Obstacle::parse(p));
        assert!(e.starts_with(&format!("--obstacle {p}: ")), "{e}");
        assert!(e.contains(needle), "{text:?}: {e}");
    }
}

#[test]
fn flags_outside_their_ranges_are_refused_before_any_solve() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("h.csv");
    std::fs::write(&out, "keep").unwrap();
    let carriage = d.path().join("c.toml");
    std::fs::write(&carriage, "[carriage]\nmass = inf\n").unwrap();
    let stiff = d.path().join("stiff.toml");
    std::fs::write(&stiff, "[carriage]\nhorizontal_stiffness = \"1e8 N/m\"\n").unwrap();
    for (args, needle) in [
        (
            vec!["--speed", "1e6 m/s"],
            "--speed: 1e6 m/s is outside the plausible range [0.01, 50] m/s",
        ),
        (
            vec!["--speed", "1e-6 m/s"],
            "--speed: 1e-6 m/s is outside the plausible range [0.01, 50] m/s",
        ),
        (
            vec!["--speed", "-2 ft/s"],
            "--speed: -2 ft/s is outside the plausible range [0.032808, 164.04] ft/s",
        ),
        (
            vec!["--carriage", carriage.to_str().unwrap()],
            "carriage.mass: inf is outside the plausible range [1, 100000] kg",
        ),
        (
            vec!["--segments", "4611686018427387904"],
            "--segments: 4611686018427387904 is outside the plausible range [1, 1000]",
        ),
        (
            vec!["--segments", "100000"],
            "--segments: 100000 is outside the plausible range [1, 1000]",
        ),
        (
            vec!["--segments", "-3"],
            "--segments: expected a whole number, got \"-3\"",
        ),
        (
            vec!["--active-angle", "89 deg"],
            "--active-angle: 89 deg is outside the plausible range (0, 85] deg",
        ),
        (
            vec!["--obstacle", "rect:2in:1e6in"],
            "--obstacle length: 1e6in is outside the plausible range [0.03937, 787.4] in",
        ),
        (
            vec!["--time-step", "-1 ms"],
            "--time-step: -1 ms is outside the plausible range (0, 10] ms",
        ),
        (
            vec!["--time-step", "1 s"],
            "--time-step: 1 s is outside the plausible range (0, 0.01] s",
        ),
        (
            vec!["--calibrate", "point:1000lbf@1e6in"],
            "--calibrate deflection: 1e6in is outside the plausible range (0, 19.685] in",
        ),
        (
            vec!["--load", "-5 lbf"],
            "--load: -5 lbf is outside the plausible range (0, 224810] lbf",
        ),
        (
            vec!["--carriage", stiff.to_str().unwrap(), "--time-step", "5 ms"],
            // 2 sqrt 2 / omega = 3.30 ms for the towing spring, a little more with B_H
            "--time-step: 0.005 s is longer than the largest stable step of the carriage alone, 0.0033",
        ),
    ] {
        let mut a = vec!["obstacle", "--out", out.to_str().unwrap()];
        a.extend(&args);
        run_fails(&a, needle);
    }
    // the number of RK4 steps is bounded (simulated time / time step)
    run_fails(
        &[
            "obstacle",
            "--calibrate",
            "point:1000lbf@1in",
            "--time-step",
            "1e-9 s",
            "--out",
            out.to_str().unwrap(),
        ],
        "s simulated at 1e-9 s) of 10 segments, more than the limit of 5e6 steps",
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "keep");
}

#[test]
fn stiff_carriage_runs_at_its_default_step_and_calibration_errors_name_the_flag() {
    let d = tempfile::tempdir().unwrap();
    let stiff = d.path().join("stiff.toml");
    std::fs::write(&stiff, "[carriage]\nhorizontal_stiffness = \"1e7 N/m\"\n").unwrap();
    let (csv, svg) = (d.path().join("h.csv"), d.path().join("h.svg"));
    let out = run_ok(
        &[
            "obstacle",
            "--format",
            "json",
            "--calibrate",
            "point:1000lbf@1in",
            "--carriage",
            stiff.to_str().unwrap(),
            "--out",
            csv.to_str().unwrap(),
            "--plot",
            svg.to_str().unwrap(),
        ],
        &[],
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_finite_keys(&v, &["peak_fx_N", "min_fx_N", "peak_fz_N", "time_step_s"]);
    // 1 / sqrt(K_H / m) / 128, the horizontal mode being the fastest
    let m = 300.0 * 0.453_592_37;
    let dt = v["time_step_s"].as_f64().unwrap();
    assert!(
        (dt * 128.0 * (1e7f64 / m).sqrt() - 1.0).abs() < 0.01,
        "{dt}"
    );
    assert!(!std::fs::read_to_string(&csv).unwrap().contains("NaN"));
    // calibration through model A names the flag the user gave
    run_fails(
        &["obstacle", "--calibrate", "shell@5in"],
        "error: --calibrate: ",
    );
}

#[test]
fn sweep_obstacle_section_is_checked_up_front() {
    let table = |s: &str| -> toml::Table { s.parse().unwrap() };
    for (text, needle) in [
        (
            "time_step = \"1 s\"",
            "obstacle.time_step: 1 s is outside the plausible range (0, 0.01] s",
        ),
        (
            "time_step = \"8 ms\"\nhorizontal_stiffness = \"1e8 N/m\"",
            "obstacle.time_step: 0.008 s is longer than the largest stable step of the carriage alone",
        ),
        (
            "speed = \"1e6 m/s\"",
            "obstacle.speed: 1e6 m/s is outside the plausible range [0.01, 50] m/s",
        ),
        (
            "mass = inf",
            "obstacle.mass: inf is outside the plausible range [1, 100000] kg",
        ),
        (
            "segments = 100000",
            "obstacle.segments: 100000 is outside the plausible range [1, 1000]",
        ),
        (
            "segments = -1",
            "obstacle.segments: -1 is outside the plausible range [1, 1000]",
        ),
        (
            "active_angle = \"90 deg\"",
            "obstacle.active_angle: 90 deg is outside the plausible range (0, 85] deg",
        ),
        (
            "obstacle = \"rect:2in:1e6in\"",
            "obstacle.obstacle length: 1e6in is outside the plausible range",
        ),
        (
            "calibration_deflection = \"-1 in\"",
            "obstacle.calibration_deflection: -1 in is outside the plausible range",
        ),
        (
            "segment_damping = nan",
            "obstacle.segment_damping: nan is outside the plausible range [0, 1000000] N*s/m",
        ),
    ] {
        let e = err(SweepObstacle::from_table(&table(text)));
        assert!(e.starts_with(needle), "{text}: {e}");
    }
    let ok =
        SweepObstacle::from_table(&table("time_step = \"0.1 ms\"\nspeed = \"3 ft/s\"")).unwrap();
    assert_eq!(ok.dt, Some(1e-4));
    assert!((ok.speed - 0.9144).abs() < 1e-12);
    assert_eq!(SweepObstacle::from_table(&table("")).unwrap().dt, None);
}

#[test]
fn sweep_refuses_unusable_obstacle_values_up_front_and_tall_obstacles_per_design() {
    let d = tempfile::tempdir().unwrap();
    common::coarse_tire(d.path());
    let sweep = |obstacle: &str| {
        format!(
            "tire = \"{}\"\n[load]\ndeflection = \"1.0 in\"\n[axes]\n\"inflation.pressure\" = [\"20 psi\", \"28 psi\"]\n[sampling]\nmethod = \"grid\"\n[objectives]\nmax_cord_tension_N = \"min\"\n[obstacle]\n{obstacle}\n",
            d.path().join("coarse.toml").display()
        )
    };
    let path = d.path().join("s.toml");
    let out = d.path().join("o");
    let args = [
        "sweep",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    for (ob, needle) in [
        (
            "time_step = \"1 s\"",
            "obstacle.time_step: 1 s is outside the plausible range (0, 0.01] s",
        ),
        (
            "speed = \"-2 ft/s\"",
            "obstacle.speed: -2 ft/s is outside the plausible range [0.032808, 164.04] ft/s",
        ),
    ] {
        std::fs::write(&path, sweep(ob)).unwrap();
        run_fails(&args, needle);
        assert!(!out.exists());
    }
    // the height limit depends on each design's free radius: per design
    // (here both designs fail, so the sweep exits 2 with its rows kept)
    std::fs::write(&path, sweep("obstacle = \"rect:4in:8in\"")).unwrap();
    run_fails(&args, "every one of the 2 designs failed");
    let r = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let rows: Vec<&str> = r.lines().skip(1).collect();
    assert_eq!(rows.len(), 2);
    assert!(
        rows.iter().all(|l| l.contains(
            "obstacle.obstacle: the obstacle is 0.1016 m (4.00 in) tall, taller than the active region reaches"
        ) && l.contains("obstacle.active_angle = 40.0 deg")),
        "{r}"
    );
}

/// `--calibrate shell` honours `[model] kinematics`: the nonlinear shell is
/// softer at the calibration deflection (3,642 N against 4,884 N at 1 in),
/// so the segment stiffness K is smaller, and the report says which shell.
#[test]
fn shell_calibration_follows_the_kinematics() {
    let tmp = tempfile::tempdir().unwrap();
    let (csv, svg) = (tmp.path().join("h.csv"), tmp.path().join("h.svg"));
    let k = |extra: &[&str]| {
        let mut args = vec![
            "obstacle",
            "--format",
            "json",
            "--calibrate",
            "shell@1in",
            "--out",
            csv.to_str().unwrap(),
            "--plot",
            svg.to_str().unwrap(),
        ];
        args.extend(extra);
        let out = run_ok(&args, &[]);
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        (
            v["K_N_per_m"].as_f64().unwrap(),
            v["calibration"].as_str().unwrap().to_string(),
        )
    };
    let (kl, cl) = k(&[]);
    let (kn, cn) = k(&["--set", "model.kinematics=nonlinear"]);
    assert_eq!(cl, "shell (model A)");
    assert_eq!(cn, "shell (model A, nonlinear)");
    // measured 0.783 (K is not proportional to F1: the segments engaged at
    // 1 in share the load)
    assert!((0.7..0.85).contains(&(kn / kl)), "{kn} / {kl}");
}

/// The default step resolves the obstacle's shortest feature: a short, fast
/// obstacle's time scale is its feature over the speed (README: 1/128 of the
/// fastest time scale), and a step or table leaves the carriage's modes.
#[test]
fn the_time_scale_resolves_the_shortest_feature() {
    let mut t = seed_case(10, 40.0, 1.0);
    let modes = t.fastest_time_scale();
    t.speed = 20.0;
    for (spec, feature) in [
        ("rect:0.5in:2mm", 0.002),
        ("ramp:0.5in:2mm", 0.002),
        ("trap:0.5in:3mm:2mm", 0.002),
        ("trap:0.5in:2mm:3mm", 0.002),
        ("halfround:1mm", 0.002),
    ] {
        t.obstacle = Obstacle::parse(spec).unwrap();
        assert!(feature / t.speed < modes / 10.0);
        let scale = t.fastest_time_scale();
        assert!(
            (scale * t.speed / feature - 1.0).abs() < 1e-12,
            "{spec}: {scale}"
        );
        assert_eq!(t.default_dt(), scale / 128.0);
    }
    t.obstacle = Obstacle::parse("step:0.5in").unwrap();
    assert_eq!(t.fastest_time_scale(), modes);
}
