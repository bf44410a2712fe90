//! The figures the README quotes, each held at the precision it is quoted
//! (a quote of 4,884 N holds the load to within half a newton). Source of
//! every expected value: the program's own, as the README states it, so
//! these are regression guards, not validation; the checks against closed
//! forms, the seed and the finite-element peer are in inflation.rs,
//! loading.rs and the nonlinear unit tests (docs/model.md §11.5, §13.5).

use crate::common::{csv_file, run_ok};
use std::path::Path;

const IN: f64 = 0.0254;
const LBF: f64 = 4.448_221_615_260_5;

/// `got`, rounded as the README rounds it (to a multiple of `unit`), is
/// `quoted`.
fn as_quoted(what: &str, got: f64, quoted: f64, unit: f64) {
    assert!(
        (got - quoted).abs() <= 0.5 * unit * (1.0 + 1e-9),
        "{what}: {got} is not quoted {quoted} (to {unit})"
    );
}

fn json(args: &[&str]) -> serde_json::Value {
    let o = run_ok(args, &[]);
    serde_json::from_slice(&o.stdout).unwrap()
}

// the unit factors against their definitions: units::tests in src/model/units.rs

/// README "A worked session": the main sweep's printed ending and design
/// 107's figures; "Kinematics": the default tire at 1 in in both modes.
#[test]
fn the_worked_session_and_the_kinematics_figures_are_as_quoted() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("o");
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/sweeps/cord-angle-plies.toml");
    let o = run_ok(
        &[
            "sweep",
            file,
            "--out",
            out.to_str().unwrap(),
            "--threads",
            "2",
            "--no-report",
        ],
        &[],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    for line in [
        "216 designs (216 this run, 216 ok, 0 failed) in ",
        "; 115 on the Pareto front; in ",
        "removed by constraints: 0 designs (by each: load_N 0)",
        "best max_cord_tension_crown_N: 11.133021727696626 (design 192)",
        "best load_N: 12844.851961553917 (design 215)",
        "best max_contact_pressure_Pa: 223047.9869439253 (design 1)",
        "front_rank 1 (nearest the ideal point): design 107",
    ] {
        assert!(err.contains(line), "{line:?} not in {err}");
    }
    let rows = csv_file(&out.join("results.csv"));
    // "Outputs", cord tension by zone: the bead zone holds the overall
    // maximum in 202 of the 216 designs, the crown band in the other 14
    let holds = |zone: &str| {
        rows.iter()
            .filter(|r| r[&format!("max_cord_tension_{zone}_N")] == r["max_cord_tension_N"])
            .count()
    };
    assert_eq!(
        (holds("bead"), holds("crown"), holds("sidewall")),
        (202, 14, 0)
    );
    let r = &rows[107];
    let num = |k: &str| r[k].parse::<f64>().unwrap();
    // 38 deg, 4 plies, 36 psi; 15.7 N, 7,235 N, 484 kPa (70 psi)
    as_quoted(
        "crown angle",
        num("plies.crown_angle").to_degrees(),
        38.0,
        1e-9,
    );
    assert_eq!(r["plies.count"], "4");
    as_quoted(
        "pressure",
        num("inflation.pressure") / (LBF / IN / IN),
        36.0,
        1e-9,
    );
    as_quoted(
        "crown-band cord tension",
        num("max_cord_tension_crown_N"),
        15.7,
        0.1,
    );
    as_quoted("load", num("load_N"), 7235.0, 1.0);
    as_quoted(
        "peak pressure",
        num("max_contact_pressure_Pa") / 1e3,
        484.0,
        1.0,
    );
    as_quoted(
        "peak pressure",
        num("max_contact_pressure_Pa") / (LBF / IN / IN),
        70.0,
        1.0,
    );
    // "Kinematics": 4,884 N against 3,642 N; crown growth 0.1125 / 0.0641 in
    let lin = json(&["load", "--deflection", "1.0 in", "--format", "json"]);
    let nl = json(&[
        "load",
        "--deflection",
        "1.0 in",
        "--set",
        "model.kinematics=nonlinear",
        "--format",
        "json",
    ]);
    let f = |v: &serde_json::Value, k: &str| v[k].as_f64().unwrap();
    as_quoted("linear load", f(&lin, "load_N"), 4884.0, 1.0);
    as_quoted("nonlinear load", f(&nl, "load_N"), 3642.0, 1.0);
    as_quoted(
        "linear crown growth",
        f(&lin, "crown_growth_m") / IN,
        0.1125,
        1e-4,
    );
    as_quoted(
        "nonlinear crown growth",
        f(&nl, "crown_growth_m") / IN,
        0.0641,
        1e-4,
    );
    // "Kinematics": the nonlinear load 10 % (0.5 in), 25 % (1 in) and 40 %
    // (1.5 in) below the tangent's; at 1 in inside the finite-element peer's
    // 20-35 % (tests/data/fe-peer.toml; at 0.5 in this model is stiffer)
    for (h, below) in [("0.5 in", 10.0), ("1.0 in", 25.0), ("1.5 in", 40.0)] {
        let load = |extra: &[&str]| {
            let args = [&["load", "--deflection", h, "--format", "json"][..], extra].concat();
            f(&json(&args), "load_N")
        };
        let (l, n) = (load(&[]), load(&["--set", "model.kinematics=nonlinear"]));
        as_quoted(
            &format!("nonlinear shortfall at {h}"),
            100.0 * (1.0 - n / l),
            below,
            1.0,
        );
    }
    refined_as_quoted(&out);
}

/// README "Re-check the front in the nonlinear mode", on the worked
/// session's folder.
fn refined_as_quoted(out: &Path) {
    run_ok(&["refine", out.to_str().unwrap(), "--threads", "2"], &[]);
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("refine/summary.json")).unwrap())
            .unwrap();
    let n = |k: &str| s[k].as_u64().unwrap();
    // 115 front designs, 82 within the margin, 19 more in the second round
    assert_eq!(
        (n("linear_front"), n("candidates"), n("added_by_shifts")),
        (115, 216, 19)
    );
    assert_eq!(
        (
            n("nonlinear_front"),
            n("kept_on_front"),
            n("new_on_front"),
            n("front_rank_1_design_id")
        ),
        (128, 106, 22, 83)
    );
    let rows = csv_file(&out.join("pareto-nonlinear.csv"));
    let rank_of =
        |id: &str| rows.iter().find(|r| r["design_id"] == id).unwrap()["front_rank"].clone();
    assert_eq!(rank_of("107"), "2");
    // every candidate loses load, 9-29 %; the cord tension moves -3 to +24 %,
    // the peak pressure -6 to +43 %
    let shifts = |o: &str| -> (f64, f64) {
        let v: Vec<f64> = rows
            .iter()
            .map(|r| {
                let a: f64 = r[&format!("{o}_linear")].parse().unwrap();
                let b: f64 = r[&format!("{o}_nonlinear")].parse().unwrap();
                100.0 * (b / a - 1.0)
            })
            .collect();
        (
            v.iter().cloned().fold(f64::INFINITY, f64::min),
            v.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
        )
    };
    let (lo, hi) = shifts("load_N");
    as_quoted("largest load loss", -lo, 29.0, 1.0);
    as_quoted("smallest load loss", -hi, 9.0, 1.0);
    // median 25 % (216 candidates: the mean of the middle two)
    let mut loss: Vec<f64> = rows
        .iter()
        .map(|r| {
            let a: f64 = r["load_N_linear"].parse().unwrap();
            let b: f64 = r["load_N_nonlinear"].parse().unwrap();
            100.0 * (1.0 - b / a)
        })
        .collect();
    loss.sort_by(f64::total_cmp);
    let m = loss.len() / 2;
    as_quoted("median load loss", 0.5 * (loss[m - 1] + loss[m]), 25.0, 1.0);
    let (lo, hi) = shifts("max_cord_tension_crown_N");
    as_quoted("tension shift, low", lo, -3.0, 1.0);
    as_quoted("tension shift, high", hi, 24.0, 1.0);
    let (lo, hi) = shifts("max_contact_pressure_Pa");
    as_quoted("pressure shift, low", lo, -6.0, 1.0);
    as_quoted("pressure shift, high", hi, 43.0, 1.0);
}

/// README "Obstacle traversal": the seed's conditions.
#[test]
fn model_b_at_the_seeds_conditions_is_as_quoted() {
    let r = json(&["obstacle", "--format", "json"]);
    let f = |k: &str| r[k].as_f64().unwrap();
    // K = 302 lbf/in, 0.96 in static, -380 lbf then +343 lbf, 1.03 s against 0.31 s
    as_quoted("K", f("K_N_per_m") / (LBF / IN), 302.0, 1.0);
    as_quoted(
        "static deflection",
        f("static_deflection_m") / IN,
        0.96,
        0.01,
    );
    as_quoted("restraining peak", f("min_fx_N") / LBF, -380.0, 1.0);
    as_quoted("propelling peak", f("peak_fx_N") / LBF, 343.0, 1.0);
    as_quoted("response", f("response_duration_s"), 1.03, 0.01);
    as_quoted(
        "obstacle under the axle",
        f("obstacle_duration_s"),
        0.31,
        0.01,
    );
}

/// README "Rig data and fitting": the seed's Cooper bulge fitted by the
/// crown angle (30-45 deg, linear): it ends at the bound, 45 deg, with a
/// bulge of 0.079 / 0.298 in and 1273 lbf at 1 in (this program's earlier
/// figures: a regression guard; the measured bulge is the seed's).
#[test]
fn the_seed_bulge_fit_is_as_quoted() {
    let d = tempfile::tempdir().unwrap();
    let p = |n: &str| d.path().join(n).to_str().unwrap().to_string();
    std::fs::write(
        p("bulge.csv"),
        "pressure_psi,deflection_in,sidewall_bulge_in\n20,0.5,0.16\n20,1.0,0.33\n",
    )
    .unwrap();
    run_ok(
        &[
            "fit",
            "--data",
            &p("bulge.csv"),
            "--fit",
            "plies.crown_angle=30 deg:45 deg",
            "--out",
            &p("fitted.toml"),
            "--report",
            &p("fit.json"),
            "--plot",
            &p("fit.svg"),
        ],
        &[],
    );
    let j = json(&[
        "load",
        "--tire",
        &p("fitted.toml"),
        "--deflection",
        "1 in",
        "--format",
        "json",
    ]);
    as_quoted(
        "fitted load",
        j["load_N"].as_f64().unwrap() / LBF,
        1273.0,
        1.0,
    );
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(p("fit.json")).unwrap()).unwrap();
    let angle = r["fitted"]["plies.crown_angle"]["value"]
        .as_f64()
        .unwrap()
        .to_degrees();
    as_quoted("fitted crown angle", angle, 45.0, 0.1);
    let bulge: Vec<f64> = r["residuals"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x["model"].as_f64().unwrap() / IN)
        .collect();
    assert_eq!(bulge.len(), 2);
    as_quoted("bulge at 0.5 in", bulge[0], 0.079, 1e-3);
    as_quoted("bulge at 1.0 in", bulge[1], 0.298, 1e-3);
}

/// docs/model.md §11.5, "Both modes compared": the table for the default
/// tire at 0.5 and 1 in in each kinematics, to the digits printed, the
/// inflated crown forces and the loads at 0.25 and 1.5 in (this program's
/// own figures: a regression guard of both modes; the peer's are in
/// tests/data/fe-peer.toml).
#[test]
fn both_modes_compared_as_documented() {
    let psi = LBF / IN / IN;
    let solve = |h: &str, nonlinear: bool| {
        let mut args = vec!["load", "--deflection", h, "--format", "json"];
        if nonlinear {
            args.extend(["--set", "model.kinematics=nonlinear"]);
        }
        json(&args)
    };
    // (figure, key, unit, digits unit; linear 0.5, nonlinear 0.5, linear 1, nonlinear 1)
    let rows: [(&str, f64, f64, [f64; 4]); 12] = [
        ("load_N", 1.0, 1.0, [1525.0, 1373.0, 4884.0, 3642.0]),
        (
            "vertical_stiffness_N_per_m",
            LBF / IN,
            1.0,
            [1128.0, 959.0, 1804.0, 995.0],
        ),
        ("patch_half_length_m", IN, 0.01, [2.54, 2.59, 3.89, 4.05]),
        ("patch_width_m", IN, 0.01, [4.20, 4.91, 5.00, 5.00]),
        ("contact_area_m2", IN * IN, 0.1, [17.5, 20.6, 34.6, 38.2]),
        (
            "max_contact_pressure_Pa",
            psi,
            0.1,
            [26.2, 20.4, 60.3, 61.1],
        ),
        (
            "mean_contact_pressure_Pa",
            psi,
            0.1,
            [19.6, 15.0, 31.7, 21.4],
        ),
        (
            "crown_deflection_m",
            IN,
            0.001,
            [0.484, 0.490, 0.979, 0.987],
        ),
        ("sidewall_bulge_m", IN, 0.001, [0.027, 0.024, 0.127, 0.097]),
        ("max_cord_tension_N", 1.0, 0.1, [11.6, 11.7, 23.9, 18.6]),
        (
            "max_interply_shear_Pa",
            1e3,
            1.0,
            [331.0, 352.0, 992.0, 813.0],
        ),
        (
            "crown_N_s_N_per_m",
            1.0,
            1.0,
            [10414.0, 10393.0, 10414.0, 10393.0],
        ),
    ];
    let runs = [
        solve("0.5 in", false),
        solve("0.5 in", true),
        solve("1.0 in", false),
        solve("1.0 in", true),
    ];
    let f = |v: &serde_json::Value, k: &str| v[k].as_f64().unwrap();
    // every figure against its quote, then one report of all that differ
    let wrong = std::cell::RefCell::new(vec![]);
    let check = |what: &str, got: f64, quoted: f64, unit: f64| {
        if (got - quoted).abs() > 0.5 * unit * (1.0 + 1e-9) {
            wrong
                .borrow_mut()
                .push(format!("{what}: {got} is not quoted {quoted} (to {unit})"));
        }
    };
    for (key, unit, digits, quoted) in rows {
        for (c, run) in runs.iter().enumerate() {
            check(
                &format!("{key} (column {c})"),
                f(run, key) / unit,
                quoted[c],
                digits,
            );
        }
    }
    for (c, quoted) in [(2, 19574.0), (3, 19262.0)] {
        check(
            "crown N_theta",
            f(&runs[c], "crown_N_theta_N_per_m"),
            quoted,
            1.0,
        );
    }
    // the interply shear to six digits: its two components enter squared
    // (regression guard)
    check(
        "interply shear",
        f(&runs[2], "max_interply_shear_Pa"),
        992398.0,
        1.0,
    );
    // 0.25 and 1.5 in: 504 against 528 N, 5,638 against 9,451 N; at 1.5 in the
    // nonlinear patch's centre line lifts off mid width (2.5 in across)
    for (h, nonlinear, load) in [
        ("0.25 in", true, 504.0),
        ("0.25 in", false, 528.0),
        ("1.5 in", true, 5638.0),
        ("1.5 in", false, 9451.0),
    ] {
        let r = solve(h, nonlinear);
        check(&format!("load at {h}"), f(&r, "load_N"), load, 1.0);
        if nonlinear && h == "1.5 in" {
            check(
                "patch width at 1.5 in",
                f(&r, "patch_width_m") / IN,
                2.5,
                0.1,
            );
        }
    }
    let wrong = wrong.into_inner();
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}
