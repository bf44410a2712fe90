//! `--units si|us`: names and values of every output in US customary units,
//! fixed per sweep directory, and floats written shortest round-trip.

use crate::common;
use common::{run, run_fails, run_ok};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use tiresweep::report::columns;
use tiresweep::report::columns::System;

const LBF: f64 = 4.448_221_615_260_5;

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(f64::MIN_POSITIVE)
}

fn json(args: &[&str]) -> serde_json::Value {
    serde_json::from_slice(&run_ok(args, &[]).stdout).unwrap()
}

/// A 3 x 2 grid over the coarse tire with two objectives and a load window
/// that leaves out some designs.
fn sweep_file(dir: &Path) -> PathBuf {
    let tire = common::coarse_tire(dir);
    let p = dir.join("s.toml");
    std::fs::write(
        &p,
        format!("tire = {:?}\n", tire.to_str().unwrap())
            + r#"[load]
deflection = "1.0 in"
[axes]
"plies.crown_angle" = { from = "32 deg", to = "44 deg", steps = 3 }
"inflation.pressure" = ["16 psi", "24 psi"]
[sampling]
method = "grid"
[objectives]
load_N = "max"
max_contact_pressure_Pa = "min"
[constraints]
load_N = { min = 4000.0 }
"#,
    )
    .unwrap();
    p
}

fn sweep(file: &Path, out: &Path, extra: &[&str]) {
    let mut a = vec![
        "sweep",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    a.extend(extra);
    run_ok(&a, &[]);
}

fn table(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut rd = csv::Reader::from_path(path).unwrap();
    let h = rd.headers().unwrap().iter().map(String::from).collect();
    let rows = rd
        .records()
        .map(|r| r.unwrap().iter().map(String::from).collect())
        .collect();
    (h, rows)
}

/// Every file of a directory and its bytes.
fn snapshot(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().to_string(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect()
}

#[test]
fn us_load_json_is_the_si_run_in_lbf_in_psi_and_deg() {
    let d = tempfile::tempdir().unwrap();
    let tire = common::coarse_tire(d.path());
    let t = tire.to_str().unwrap();
    let base = [
        "load",
        "--tire",
        t,
        "--deflection",
        "1 in",
        "--format",
        "json",
    ];
    let si = json(&base);
    let us = json(&[&base[..], &["--units", "us"]].concat());
    assert!(close(
        us["load_lbf"].as_f64().unwrap(),
        si["load_N"].as_f64().unwrap() / 4.4482216152605,
        1e-12
    ));
    assert!(close(us["deflection_in"].as_f64().unwrap(), 1.0, 1e-12));
    assert!(close(
        us["max_contact_pressure_psi"].as_f64().unwrap(),
        si["max_contact_pressure_Pa"].as_f64().unwrap() * 0.0254 * 0.0254 / LBF,
        1e-12
    ));
    assert!(close(
        us["max_cord_tension_theta_deg"].as_f64().unwrap(),
        si["max_cord_tension_theta_rad"]
            .as_f64()
            .unwrap()
            .to_degrees(),
        1e-12
    ));
    assert!(close(
        us["vertical_stiffness_lbf_per_in"].as_f64().unwrap(),
        si["vertical_stiffness_N_per_m"].as_f64().unwrap() * 0.0254 / LBF,
        1e-12
    ));
    // key for key: the same report under the scheme's names, nothing left in SI
    let (s, u) = (si.as_object().unwrap(), us.as_object().unwrap());
    assert_eq!(s.len(), u.len());
    for ((k, v), (ku, vu)) in s.iter().zip(u) {
        let (name, want) = columns::convert(k, v.as_f64().unwrap_or(f64::NAN), System::Us);
        assert_eq!(&name, ku);
        if let Some(x) = vu.as_f64() {
            assert!(close(x, want, 1e-12), "{ku}: {x} vs {want}");
        }
        for si_end in ["_N", "_m", "_Pa", "_rad", "_m2", "_N_per_m"] {
            assert!(!ku.ends_with(si_end), "{ku} left in SI");
        }
    }
}

#[test]
fn us_tables_put_the_customary_unit_first_and_angles_in_degrees() {
    let d = tempfile::tempdir().unwrap();
    let tire = common::coarse_tire(d.path());
    let t = tire.to_str().unwrap();
    let out = run_ok(
        &["load", "--tire", t, "--deflection", "1 in", "--units", "us"],
        &[],
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let line = text.lines().find(|l| l.contains("deflection ")).unwrap();
    assert!(
        line.contains(" 1.00000 in ") && line.contains("(25.4000 mm)"),
        "{line}"
    );
    let line = text.lines().find(|l| l.contains("pressure  ")).unwrap();
    assert!(line.contains(" 20.0000 psi "), "{line}");
    assert!(text.contains("theta = ") && text.contains(" deg"), "{text}");
}

#[test]
fn bad_units_name_the_flag_and_the_two_choices() {
    for cmd in [
        &["load", "--deflection", "1 in", "--units", "metric"][..],
        &["inflate", "--units", "SI-ish"],
        &[
            "pareto",
            "x.csv",
            "--objective",
            "a=min",
            "--units",
            "imperial",
        ],
    ] {
        let out = run(cmd);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains("--units") && err.contains("si, us"), "{err}");
    }
}

#[test]
fn curve_and_footprint_csv_in_us_units_and_shortest_floats() {
    let d = tempfile::tempdir().unwrap();
    let tire = common::coarse_tire(d.path());
    let t = tire.to_str().unwrap();
    let (a, b) = (d.path().join("si.csv"), d.path().join("us.csv"));
    for (p, u) in [(&a, "si"), (&b, "us")] {
        run_ok(
            &[
                "curve",
                "--tire",
                t,
                "--from",
                "0.2 in",
                "--to",
                "1 in",
                "--steps",
                "3",
                "--out",
                p.to_str().unwrap(),
                "--plot",
                d.path().join(format!("{u}.svg")).to_str().unwrap(),
                "--units",
                u,
            ],
            &[],
        );
    }
    let (hs, rs) = table(&a);
    let (hu, ru) = table(&b);
    assert_eq!(hu[..2], ["deflection_in", "load_lbf"]);
    assert_eq!(hu.len(), hs.len());
    for (r, q) in rs.iter().zip(&ru) {
        for ((h, x), y) in hs.iter().zip(r).zip(q) {
            if h == "kinematics" {
                // the mode of the point, text in both systems
                assert_eq!((x.as_str(), y.as_str()), ("linear", "linear"));
                continue;
            }
            let (_, want) = columns::convert(h, x.parse().unwrap(), System::Us);
            let got: f64 = y.parse().unwrap();
            assert!(close(got, want, 1e-12), "{h}: {got} vs {want}");
            // written shortest: the text is what the value formats to
            assert_eq!(columns::shortest(got), *y);
            assert_eq!(columns::shortest(x.parse().unwrap()), *x);
        }
    }
    assert!(close(ru[0][0].parse().unwrap(), 0.2, 1e-12));
    // the footprint: x, y, s in inches, pressure in psi
    let fp = d.path().join("fp.csv");
    run_ok(
        &[
            "load",
            "--tire",
            t,
            "--deflection",
            "1 in",
            "--units",
            "us",
            "--footprint",
            fp.to_str().unwrap(),
        ],
        &[],
    );
    let (h, rows) = table(&fp);
    assert_eq!(h, ["x_in", "y_in", "s_in", "theta_deg", "pressure_psi"]);
    let max = rows
        .iter()
        .map(|r| r[4].parse::<f64>().unwrap())
        .fold(0.0, f64::max);
    let js = json(&[
        "load",
        "--tire",
        t,
        "--deflection",
        "1 in",
        "--format",
        "json",
        "--units",
        "us",
    ]);
    assert!(close(
        max,
        js["max_contact_pressure_psi"].as_f64().unwrap(),
        1e-12
    ));
}

#[test]
fn a_us_sweep_is_the_si_sweep_in_us_columns() {
    let d = tempfile::tempdir().unwrap();
    let file = sweep_file(d.path());
    let (si, us) = (d.path().join("si"), d.path().join("us"));
    sweep(&file, &si, &[]);
    sweep(&file, &us, &["--units", "us"]);
    let (hs, rs) = table(&si.join("results.csv"));
    let (hu, ru) = table(&us.join("results.csv"));
    assert_eq!(hu[1], "plies.crown_angle_deg");
    assert_eq!(hu[2], "inflation.pressure_psi");
    assert_eq!(hs[1], "plies.crown_angle");
    assert!(hu.contains(&"load_lbf".to_string()) && !hu.contains(&"load_N".to_string()));
    assert_eq!(rs.len(), 6);
    for (r, q) in rs.iter().zip(&ru) {
        let rad: f64 = r[1].parse().unwrap();
        let deg: f64 = q[1].parse().unwrap();
        assert!(close(deg, rad.to_degrees(), 1e-12), "{deg} vs {rad} rad");
        let psi: f64 = q[2].parse().unwrap();
        assert!(close(
            psi * LBF / 0.0254 / 0.0254,
            r[2].parse().unwrap(),
            1e-12
        ));
        // outputs: each the SI value converted by the one mapping
        for ((h, x), y) in hs.iter().zip(r).zip(q).skip(3) {
            // status, and figures the design lacks (empty in both)
            if h == "status" || x.is_empty() {
                assert_eq!(x, y);
                continue;
            }
            let (name, want) = columns::convert(h, x.parse().unwrap(), System::Us);
            assert_eq!(hu[hs.iter().position(|c| c == h).unwrap()], name);
            let got: f64 = y.parse().unwrap();
            assert!(close(got, want, 1e-12), "{h}: {got} vs {want}");
        }
        // every float written shortest round-trip (the grid's 32 deg as "32")
        for f in r.iter().chain(q).take(r.len() * 2 - 1) {
            if let Ok(v) = f.parse::<f64>() {
                assert_eq!(columns::shortest(v), *f);
            }
        }
    }
    assert_eq!(ru[0][1], "32");
    assert_eq!(ru[0][2], "16");
    // the constraint and the front are the same designs in either units
    let ids = |p: &Path| table(p).1.iter().map(|r| r[0].clone()).collect::<Vec<_>>();
    assert_eq!(ids(&si.join("pareto.csv")), ids(&us.join("pareto.csv")));
    let summary = |p: &Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(p.join("summary.json")).unwrap()).unwrap()
    };
    let (ss, su) = (summary(&si), summary(&us));
    assert_eq!(ss["designs_feasible"], su["designs_feasible"]);
    let feasible = ss["designs_feasible"].as_u64().unwrap();
    assert!(
        feasible > 0 && feasible < 6,
        "{feasible}: the window must cut"
    );
    assert_eq!(su["units"], "us");
    assert_eq!(ss["units"], "si");
    assert_eq!(su["objectives"][0], "load_lbf=max");
    assert_eq!(std::fs::read_to_string(us.join("units")).unwrap(), "us\n");
    // design --id prints in the units of that sweep
    let out = run_ok(&["design", us.to_str().unwrap(), "--id", "1"], &[]);
    let text = String::from_utf8(out.stdout).unwrap();
    let load = text
        .lines()
        .find(|l| l.trim_start().starts_with("load_lbf "))
        .unwrap();
    // as written, then read in the sweep's units
    let want = ru[1][hu.iter().position(|c| c == "load_lbf").unwrap()].as_str();
    assert_eq!(load.split_whitespace().nth(1), Some(want), "{load}");
    assert!(load.ends_with(" lbf)"), "{load}");
    assert!(text.contains("32 deg"), "{text}");
    // pareto on the us table by its own names, or by SI names with --units us
    let p1 = d.path().join("p1.csv");
    let p2 = d.path().join("p2.csv");
    let r = us.join("results.csv");
    let rs = r.to_str().unwrap();
    run_ok(
        &[
            "pareto",
            rs,
            "--objective",
            "load_lbf=max",
            "--objective",
            "max_contact_pressure_psi=min",
            "--out",
            p1.to_str().unwrap(),
        ],
        &[],
    );
    run_ok(
        &[
            "pareto",
            rs,
            "--units",
            "us",
            "--objective",
            "load_N=max",
            "--objective",
            "max_contact_pressure_Pa=min",
            "--out",
            p2.to_str().unwrap(),
        ],
        &[],
    );
    // no constraint here: the whole front of the six
    let all = ids(&p1);
    assert_eq!(all, ids(&p2));
    assert!(ids(&us.join("pareto.csv")).iter().all(|i| all.contains(i)));
    run_fails(
        &["pareto", rs, "--units", "si", "--objective", "load_N=max"],
        "holds us columns",
    );
}

#[test]
fn resume_or_merge_in_other_units_is_refused_and_leaves_the_files() {
    let d = tempfile::tempdir().unwrap();
    let file = sweep_file(d.path());
    let f = file.to_str().unwrap();
    let us = d.path().join("us");
    sweep(&file, &us, &["--units", "us"]);
    let before = snapshot(&us);
    let o = us.to_str().unwrap();
    run_fails(
        &["sweep", f, "--out", o, "--resume", "--units", "si"],
        "holds a sweep in us units",
    );
    assert_eq!(snapshot(&us), before);
    let m = d.path().join("m");
    run_fails(
        &["merge", o, "--out", m.to_str().unwrap(), "--units", "si"],
        "holds a sweep in us units",
    );
    assert!(!m.exists());
    // resumed without --units: the directory's own, nothing to add
    run_ok(&["sweep", f, "--out", o, "--resume"], &[]);
    assert_eq!(
        std::fs::read(us.join("results.csv")).unwrap(),
        before["results.csv"]
    );
    run_ok(&["merge", o, "--out", m.to_str().unwrap()], &[]);
    assert_eq!(std::fs::read_to_string(m.join("units")).unwrap(), "us\n");
    assert_eq!(
        table(&m.join("results.csv")),
        table(&us.join("results.csv"))
    );
    // an si directory refuses us in turn
    let si = d.path().join("si");
    sweep(&file, &si, &[]);
    let before = snapshot(&si);
    run_fails(
        &[
            "sweep",
            f,
            "--out",
            si.to_str().unwrap(),
            "--resume",
            "--units",
            "us",
        ],
        "holds a sweep in si units",
    );
    assert_eq!(snapshot(&si), before);
}

#[test]
fn obstacle_json_and_history_in_us_units() {
    let d = tempfile::tempdir().unwrap();
    let tire = common::coarse_tire(d.path());
    let t = tire.to_str().unwrap();
    let mut reports = vec![];
    for u in ["si", "us"] {
        let h = d.path().join(format!("{u}.csv"));
        let p = d.path().join(format!("{u}.svg"));
        reports.push(json(&[
            "obstacle",
            "--tire",
            t,
            "--format",
            "json",
            "--units",
            u,
            "--out",
            h.to_str().unwrap(),
            "--plot",
            p.to_str().unwrap(),
        ]));
    }
    let (si, us) = (&reports[0], &reports[1]);
    assert!(close(
        us["static_load_lbf"].as_f64().unwrap(),
        1000.0,
        1e-12
    ));
    assert!(close(us["speed_in_per_s"].as_f64().unwrap(), 24.0, 1e-12));
    assert!(close(
        us["active_half_angle_deg"].as_f64().unwrap(),
        40.0,
        1e-12
    ));
    assert!(close(
        us["K_lbf_per_in"].as_f64().unwrap(),
        si["K_N_per_m"].as_f64().unwrap() * 0.0254 / LBF,
        1e-12
    ));
    let (hs, rs) = table(&d.path().join("si.csv"));
    let (hu, ru) = table(&d.path().join("us.csv"));
    assert_eq!(
        hu[..7],
        [
            "t_s",
            "x_in",
            "z_in",
            "z_acc_in_per_s2",
            "fx_lbf",
            "fz_lbf",
            "obstacle_height_in"
        ]
    );
    assert_eq!(rs.len(), ru.len());
    for (r, q) in rs.iter().zip(&ru) {
        for ((h, x), y) in hs.iter().zip(r).zip(q) {
            if h == "kinematics" {
                // the mode of the point, text in both systems
                assert_eq!((x.as_str(), y.as_str()), ("linear", "linear"));
                continue;
            }
            let (_, want) = columns::convert(h, x.parse().unwrap(), System::Us);
            let got: f64 = y.parse().unwrap();
            assert!(
                close(got, want, 1e-12) || (got - want).abs() < 1e-300,
                "{h}: {got} vs {want}"
            );
            assert_eq!(columns::shortest(got), *y);
        }
    }
}

#[test]
fn sensitivity_of_a_us_sweep_names_its_columns_and_gives_the_same_indices() {
    let d = tempfile::tempdir().unwrap();
    let tire = common::coarse_tire(d.path());
    let file = d.path().join("s.toml");
    std::fs::write(
        &file,
        format!("tire = {:?}\n", tire.to_str().unwrap())
            + r#"[load]
deflection = "1 in"
[axes]
"plies.crown_angle" = { from = "30 deg", to = "42 deg" }
"inflation.pressure" = { from = "16 psi", to = "32 psi" }
[sampling]
method = "saltelli"
samples = 16
seed = 1
"#,
    )
    .unwrap();
    let mut tables = vec![];
    for u in ["si", "us"] {
        let out = d.path().join(u);
        sweep(&file, &out, &["--units", u]);
        // the SI name picks the us column too
        run_ok(
            &[
                "sensitivity",
                out.to_str().unwrap(),
                "--output",
                "load_N",
                "--resamples",
                "100",
            ],
            &[],
        );
        tables.push(table(&out.join("sensitivity.csv")));
    }
    let ((h, si), (_, us)) = (&tables[0], &tables[1]);
    assert_eq!(h[..2], ["output", "axis"]);
    assert_eq!(si.len(), 2);
    for (a, b) in si.iter().zip(us) {
        assert_eq!(a[0], "load_N");
        assert_eq!(b[0], "load_lbf");
        assert_eq!(
            format!(
                "{}_{}",
                a[1],
                if a[1].ends_with("angle") {
                    "deg"
                } else {
                    "psi"
                }
            ),
            b[1]
        );
        // Sobol indices do not depend on the unit of the output
        for k in [2, 5] {
            let (x, y): (f64, f64) = (a[k].parse().unwrap(), b[k].parse().unwrap());
            assert!((x - y).abs() < 1e-9, "{}: {x} vs {y}", h[k]);
        }
    }
}

/// A bare number is SI; one that is implausible in SI but plausible in the
/// unit a tire engineer most likely meant is refused, naming that unit, on
/// a flag, in a tire file and on a sweep axis, and nothing is written.
#[test]
fn a_bare_pressure_of_20_is_refused_as_20_pa_and_20_psi_is_suggested() {
    let d = tempfile::tempdir().unwrap();
    // the flag
    run_fails(
        &["inflate", "--units", "us", "--pressure", "20"],
        "--pressure: 20 is outside the plausible range [6894.8, 2000000] Pa; a bare number is SI: did you mean \"20 psi\"?",
    );
    // the tire file
    let text = std::fs::read_to_string(common::coarse_tire(d.path())).unwrap();
    let bare = d.path().join("bare.toml");
    let line = text
        .lines()
        .find(|l| l.trim_start().starts_with("pressure"))
        .unwrap();
    std::fs::write(&bare, text.replace(line, "pressure = 20")).unwrap();
    run_fails(
        &["inflate", "--tire", bare.to_str().unwrap()],
        "did you mean \"20 psi\"?",
    );
    // a sweep axis: refused before any design runs, and no folder made
    let sweep = d.path().join("s.toml");
    std::fs::write(
        &sweep,
        format!(
            "tire = {:?}\n",
            common::coarse_tire(d.path()).to_str().unwrap()
        ) + r#"[load]
deflection = "1.0 in"
[axes]
"inflation.pressure" = { from = 18, to = 30, steps = 7 }
[sampling]
method = "grid"
[objectives]
load_N = "max"
"#,
    )
    .unwrap();
    let out = d.path().join("out");
    run_fails(
        &[
            "sweep",
            sweep.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        "inflation.pressure",
    );
    let e = common::run(&[
        "sweep",
        sweep.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&e.stderr);
    assert!(err.contains("did you mean \"18 psi\"?"), "{err}");
    assert!(!out.exists());
    // written with its unit, the same numbers run
    run_ok(&["inflate", "--units", "us", "--pressure", "20 psi"], &[]);
}
