//! Model B (Lessem & Green): static equilibrium, calibration, the segment
//! load-deflection curve, the 2 x 8 in block, point contact, step convergence.

mod common;

use common::{assert_finite_keys, run_fails, run_ok};
use tiresweep::obstacle::profile::Obstacle;
use tiresweep::obstacle::{Carriage, Segments, Traversal};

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
    let t = seed_case(1, 0.0, 2.5e-4);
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
        // the default step (0.25 ms) is within 0.5 % of the half step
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
