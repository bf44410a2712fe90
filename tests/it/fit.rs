//! Rig data, `curve --measured` and `fit` (README "Rig data"): synthetic
//! measurements of a tire with known, changed keys; the fit must find those
//! keys again, and its intervals must cover them as often as 95 % says.

use crate::common::*;
use tiresweep::model::basis::BasisTables;
use tiresweep::model::tire::Tire;
use tiresweep::study::rig::RigData;
use tiresweep::study::rig::compare;
use tiresweep::study::rig::fit::{Fit, FitReport, Fitted, Parameter};

/// The coarse cooper tire's table with `sets` applied (SI values).
fn table(dir: &std::path::Path, sets: &[(&str, f64)]) -> toml::Table {
    let text = std::fs::read_to_string(coarse_tire(dir)).unwrap();
    let mut t: toml::Table = text.parse().unwrap();
    for (key, v) in sets {
        let (s, k) = key.split_once('.').unwrap();
        t[s].as_table_mut().unwrap()[k] = toml::Value::Float(*v);
    }
    t
}

/// Rig rows at 20 and 28 psi, 0.3 to 1.1 in, load and bulge measured; the
/// values are the model's for the tire `truth`, each times (1 + noise).
fn synthetic(truth: &toml::Table, noise: &mut impl FnMut() -> f64) -> RigData {
    let mut text = String::from("pressure_psi,deflection_in,load_lbf,sidewall_bulge_in\n");
    for p in [20, 28] {
        for h in [0.3, 0.5, 0.7, 0.9, 1.1] {
            text += &format!("{p},{h},1,1\n");
        }
    }
    let mut rig = RigData::parse(&text, "synthetic.csv").unwrap();
    let t = Tire::from_table(truth.clone()).unwrap();
    let basis = BasisTables::new(t.model.meridional_terms, t.model.quadrature_points);
    let points = compare::points(&t, &basis, &rig).unwrap();
    for (row, p) in rig.rows.iter_mut().zip(points) {
        for (m, v) in row.measured.iter_mut().zip(p.model) {
            m.1 = v * (1.0 + noise());
        }
    }
    rig
}

const KEYS: [&str; 2] = ["plies.cord_modulus", "rubber.shear_modulus"];
const TRUTH: [f64; 2] = [4.5e9, 1.5e6];

fn fit(dir: &std::path::Path, rig: &RigData, ranges: &[&str]) -> FitReport {
    let start = table(dir, &[]);
    let tire = Tire::from_table(start.clone()).unwrap();
    let params = ranges
        .iter()
        .map(|r| Parameter::parse(r, &start, &tire).unwrap())
        .collect();
    Fit {
        table: start,
        params,
        rig,
    }
    .run()
    .unwrap()
}

fn fitted<'r>(r: &'r FitReport, key: &str) -> &'r Fitted {
    r.key(key).unwrap_or_else(|| panic!("{key} not fitted"))
}

#[test]
fn recovers_changed_keys_from_clean_data() {
    let dir = tempfile::tempdir().unwrap();
    let truth = table(dir.path(), &[(KEYS[0], TRUTH[0]), (KEYS[1], TRUTH[1])]);
    let rig = synthetic(&truth, &mut || 0.0);
    let r = fit(
        dir.path(),
        &rig,
        &[
            "plies.cord_modulus=1GPa:10GPa",
            "rubber.shear_modulus=0.3MPa:5MPa",
        ],
    );
    assert!(r.converged, "{}", r.termination);
    assert!(r.start_rms_relative_residual > 0.03);
    for (k, t) in KEYS.iter().zip(TRUTH) {
        let v = fitted(&r, k).value;
        assert!((v / t - 1.0).abs() < 0.01, "{k}: {v} against {t}");
    }
    assert!(
        r.rms_relative_residual < 1e-4,
        "{}",
        r.rms_relative_residual
    );
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
}

/// A seeded standard normal (splitmix64 and Box-Muller).
fn normal(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut uniform = move || {
        s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = s;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    move || {
        let (u, v) = (uniform().max(1e-300), uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

#[test]
fn noisy_fits_land_near_the_truth_and_their_intervals_cover_it() {
    let dir = tempfile::tempdir().unwrap();
    let truth = table(dir.path(), &[(KEYS[0], TRUTH[0]), (KEYS[1], TRUTH[1])]);
    let seeds = 20;
    let mut covered = [0; 2];
    for seed in 0..seeds {
        let mut n = normal(seed);
        let rig = synthetic(&truth, &mut || 0.01 * n());
        let r = fit(
            dir.path(),
            &rig,
            &[
                "plies.cord_modulus=1GPa:10GPa",
                "rubber.shear_modulus=0.3MPa:5MPa",
            ],
        );
        assert!(r.converged, "seed {seed}: {}", r.termination);
        for (k, (key, t)) in KEYS.iter().zip(TRUTH).enumerate() {
            let v = fitted(&r, key).value;
            assert!((v / t - 1.0).abs() < 0.05, "seed {seed}, {key}: {v}");
            let [lo, hi] = fitted(&r, key)
                .ci95
                .expect("an interior fit has an interval");
            assert!(lo < v && v < hi, "seed {seed}, {key}: {lo} {v} {hi}");
            covered[k] += usize::from(lo <= t && t <= hi);
        }
        // 1 % noise: the residuals are of its size
        assert!(
            (0.004..0.02).contains(&r.rms_relative_residual),
            "{}",
            r.rms_relative_residual
        );
    }
    eprintln!("covered {covered:?} of {seeds}");
    // 95 % intervals over 20 seeds: fewer than 15 hits has probability
    // 3e-4 (binomial), so a miss here is a wrong interval, not bad luck
    for (key, c) in KEYS.iter().zip(covered) {
        assert!(
            c >= 15,
            "{key}: the 95 % interval covered the truth in {c} of {seeds}"
        );
    }
}

#[test]
fn keys_the_data_cannot_separate_or_do_not_move_are_warned_of() {
    let dir = tempfile::tempdir().unwrap();
    let truth = table(dir.path(), &[(KEYS[0], TRUTH[0])]);
    let rig = synthetic(&truth, &mut || 0.0);
    // the cords act through their volume fraction, n_c d^2 (docs/model.md §3.2)
    let r = fit(
        dir.path(),
        &rig,
        &[
            "plies.end_count=10/in:40/in",
            "plies.cord_diameter=0.3mm:1.2mm",
        ],
    );
    let pair = r
        .warnings
        .iter()
        .find(|w| w.contains("plies.end_count and plies.cord_diameter"));
    assert!(
        pair.is_some_and(|w| w.contains("cannot separate")),
        "{:?}",
        r.warnings
    );
    let c = r.correlation.matrix[0][1].unwrap();
    assert!(c.abs() > 0.95, "{c}");
    // the breaking strength moves safety factors only
    let mut start = table(dir.path(), &[]);
    start["plies"]
        .as_table_mut()
        .unwrap()
        .insert("breaking_strength".into(), "150 N".into());
    let tire = Tire::from_table(start.clone()).unwrap();
    let params = [
        "plies.cord_modulus=1GPa:10GPa",
        "plies.breaking_strength=50N:500N",
    ]
    .iter()
    .map(|s| Parameter::parse(s, &start, &tire).unwrap())
    .collect();
    let r = Fit {
        table: start,
        params,
        rig: &rig,
    }
    .run()
    .unwrap();
    assert!(
        r.warnings
            .iter()
            .any(|w| w.contains("do not move plies.breaking_strength")),
        "{:?}",
        r.warnings
    );
    assert!(fitted(&r, "plies.breaking_strength").std_error.is_none());
    let v = fitted(&r, KEYS[0]).value;
    assert!((v / TRUTH[0] - 1.0).abs() < 0.01, "{v}");
}

/// The synthetic rows as a rig-data file in `dir`.
fn rig_file(dir: &std::path::Path) -> std::path::PathBuf {
    let truth = table(dir, &[(KEYS[0], TRUTH[0]), (KEYS[1], TRUTH[1])]);
    let rig = synthetic(&truth, &mut || 0.0);
    let mut text = String::from("label,pressure_Pa,deflection_m,load_N,sidewall_bulge_mm\n");
    for r in &rig.rows {
        let tiresweep::study::rig::Given::Deflection(h) = r.given else {
            unreachable!()
        };
        text += &format!(
            "run {},{},{h},{},{}\n",
            r.line,
            r.pressure,
            r.measured[0].1,
            r.measured[1].1 * 1e3
        );
    }
    let path = dir.join("rig.csv");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn the_fitted_tire_file_reproduces_the_rig_rows() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let data = rig_file(d);
    let tire = coarse_tire(d);
    let (out, report, plot) = (d.join("fitted.toml"), d.join("fit.json"), d.join("fit.svg"));
    let o = run_ok(
        &[
            "fit",
            "--tire",
            tire.to_str().unwrap(),
            "--data",
            data.to_str().unwrap(),
            "--fit",
            "plies.cord_modulus=1GPa:10GPa",
            "--fit",
            "rubber.shear_modulus=0.3MPa:5MPa",
            "--out",
            out.to_str().unwrap(),
            "--report",
            report.to_str().unwrap(),
            "--plot",
            plot.to_str().unwrap(),
        ],
        &[],
    );
    let printed = String::from_utf8_lossy(&o.stdout);
    assert!(
        printed.contains("converged") && printed.contains("sidewall_bulge_m"),
        "{printed}"
    );
    let toml_text = std::fs::read_to_string(&out).unwrap();
    assert!(
        toml_text.contains(" GPa\"") && toml_text.contains(" MPa\""),
        "{toml_text}"
    );
    let fitted = Tire::load(out.to_str().unwrap()).unwrap();
    assert!((fitted.plies.cord_modulus / TRUTH[0] - 1.0).abs() < 1e-6);
    assert!((fitted.rubber.shear_modulus / TRUTH[1] - 1.0).abs() < 1e-6);
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    for key in [
        "fitted",
        "correlation",
        "residuals",
        "rms_relative_residual",
        "iterations",
        "evaluations",
        "converged",
        "kinematics",
        "warnings",
    ] {
        assert!(j.get(key).is_some(), "fit.json lacks {key}");
    }
    assert_eq!(j["residuals"].as_array().unwrap().len(), 20);
    // `fitted`: an object by key, in --fit order, SI values
    let keys: Vec<&String> = j["fitted"].as_object().unwrap().keys().collect();
    assert_eq!(keys, KEYS);
    for (k, t) in KEYS.iter().zip(TRUTH) {
        let f = &j["fitted"][k];
        assert!((f["value"].as_f64().unwrap() / t - 1.0).abs() < 1e-6, "{f}");
        assert!(f["std_error"].is_number() && f["ci95"].as_array().is_some_and(|c| c.len() == 2));
    }
    assert!(std::fs::read_to_string(&plot).unwrap().contains("<svg"));
    // `load` on the fitted tire gives each row's model value again
    for r in j["residuals"].as_array().unwrap().iter().step_by(3) {
        let h = format!("{} m", r["deflection_m"]);
        let p = format!("{} Pa", r["pressure_Pa"]);
        let o = run_ok(
            &[
                "load",
                "--tire",
                out.to_str().unwrap(),
                "--pressure",
                &p,
                "--deflection",
                &h,
                "--format",
                "json",
            ],
            &[],
        );
        let l: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let q = r["quantity"].as_str().unwrap();
        let got = l[q].as_f64().unwrap();
        let want = r["model"].as_f64().unwrap();
        assert!(
            (got / want - 1.0).abs() < 1e-9,
            "{q}: load {got}, fit.json {want}"
        );
    }
}

#[test]
fn curve_draws_the_measured_points_and_writes_their_residuals() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let data = rig_file(d);
    let tire = coarse_tire(d);
    let res = d.join("res.csv");
    let o = run_ok(
        &[
            "curve",
            "--tire",
            tire.to_str().unwrap(),
            "--measured",
            data.to_str().unwrap(),
            "--residuals",
            res.to_str().unwrap(),
            "--out",
            d.join("c.csv").to_str().unwrap(),
            "--plot",
            d.join("c.svg").to_str().unwrap(),
            "--units",
            "us",
            "--steps",
            "4",
            "--to",
            "1.2 in",
        ],
        &[],
    );
    assert!(String::from_utf8_lossy(&o.stdout).contains("load_lbf"));
    let svg = std::fs::read_to_string(d.join("c.svg")).unwrap();
    assert!(svg.contains("measured, 20.0 psi") && svg.contains("measured, 28.0 psi"));
    let curve = std::fs::read_to_string(d.join("c.csv")).unwrap();
    // one curve per pressure of the data
    assert_eq!(curve.lines().count(), 1 + 2 * 4, "{curve}");
    let mut rd = csv::Reader::from_path(&res).unwrap();
    let head = rd.headers().unwrap().clone();
    let col = |n: &str| {
        head.iter()
            .position(|h| h == n)
            .unwrap_or_else(|| panic!("{n}"))
    };
    let (q, m, model, r, rel) = (
        col("quantity"),
        col("measured"),
        col("model"),
        col("residual"),
        col("relative_residual"),
    );
    col("pressure_psi");
    let rows: Vec<csv::StringRecord> = rd.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 20);
    for row in &rows {
        let f = |i: usize| row[i].parse::<f64>().unwrap();
        assert!(
            ["load_lbf", "sidewall_bulge_in"].contains(&&row[q]),
            "{}",
            &row[q]
        );
        assert!((f(model) - f(m) - f(r)).abs() <= 1e-9 * f(m).abs());
        assert!((f(r) / f(m) - f(rel)).abs() < 1e-9);
        // the data are the start tire's changed keys: the start misses them
        assert!(f(rel).abs() > 1e-4);
    }
}

#[test]
fn bad_rig_files_name_the_file_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cases = [
        (
            "pressure_psi,deflection_in,lod_lbf\n20,1,600\n",
            "column 3 (\"lod_lbf\"): not a rig-data column",
        ),
        ("deflection_in,load_lbf\n1,600\n", "no pressure column"),
        (
            "pressure_psi,deflection_in,load_lbf\n20,1,six hundred\n",
            ":2, column 3 (load_lbf): \"six hundred\" is not a number",
        ),
        (
            "pressure_Pa,deflection_in,load_lbf\n20,1,600\n",
            "did you mean \"20 psi\"",
        ),
        (
            "pressure_psi,sidewall_bulge_in\n20,0.3\n",
            "needs the deflection or the load",
        ),
        (
            "pressure_psi,deflection_in,load_lbf\n20,1,0\n",
            "must be above 0",
        ),
        (
            "pressure_psi,deflection_in,load_lbf,load_N\n20,1,600,2000\n",
            "give the same quantity",
        ),
        ("pressure_psi,deflection_in\n20,1\n", "nothing to compare"),
        ("pressure_psi,deflection_in,load_lbf\n", "no data rows"),
    ];
    for (i, (text, needle)) in cases.iter().enumerate() {
        let path = d.join(format!("bad{i}.csv"));
        std::fs::write(&path, text).unwrap();
        let p = path.to_str().unwrap();
        run_fails(
            &[
                "fit",
                "--data",
                p,
                "--fit",
                "plies.cord_modulus",
                "--out",
                d.join("f.toml").to_str().unwrap(),
            ],
            needle,
        );
        assert!(!d.join("f.toml").exists(), "a failed fit wrote its output");
        assert!(run(&["curve", "--measured", p]).status.code() == Some(2));
    }
    let good = rig_file(d);
    let g = good.to_str().unwrap();
    run_fails(
        &["fit", "--data", g, "--fit", "plies.count"],
        "not a quantity",
    );
    run_fails(
        &["fit", "--data", g, "--fit", "plies.cord_modulus=6GPa:2GPa"],
        "need MIN < MAX",
    );
    run_fails(
        &["fit", "--data", g, "--fit", "plies.cord_modulus=2:6"],
        "did you mean \"2 GPa\"",
    );
    run_fails(
        &["fit", "--data", g, "--fit", "inflation.pressure"],
        "sets its own pressure",
    );
    run_fails(
        &["fit", "--data", g, "--fit", "plies.cord_modulos"],
        "not a tire-file key",
    );
}
