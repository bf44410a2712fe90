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
    // docs/model.md §9.3: the sidewall's maximum above the crown band's in 92
    let num =
        |r: &std::collections::BTreeMap<String, String>, k: &str| r[k].parse::<f64>().unwrap();
    let above = rows
        .iter()
        .filter(|r| num(r, "max_cord_tension_sidewall_N") > num(r, "max_cord_tension_crown_N"))
        .count();
    assert_eq!(above, 92);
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
    let d = tempfile::tempdir().unwrap();
    let path = |n: &str| d.path().join(n).to_str().unwrap().to_string();
    let (csv, svg) = (path("history.csv"), path("history.svg"));
    let tow = |extra: &[&str]| {
        let mut args = vec![
            "obstacle", "--format", "json", "--out", &csv, "--plot", &svg,
        ];
        args.extend(extra);
        json(&args)
    };
    let r = tow(&[]);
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
    // docs/model.md §10.5: the default step 0.131 ms; with 10 lbf s/in
    // segment dashpots 0.076 ms and a restraining peak of -441 lbf
    as_quoted("default step, ms", 1e3 * f("time_step_s"), 0.131, 1e-3);
    // §10.4: the WES tire's free radius, crown radius plus tread
    as_quoted("free radius", f("radius_m") / IN, 14.19, 0.01);
    let carriage = path("carriage.toml");
    std::fs::write(&carriage, "[carriage]\nsegment_damping = \"10 lbf s/in\"\n").unwrap();
    let r = tow(&["--carriage", &carriage]);
    let f = |k: &str| r[k].as_f64().unwrap();
    as_quoted(
        "step with dashpots, ms",
        1e3 * f("time_step_s"),
        0.076,
        1e-3,
    );
    as_quoted(
        "restraining peak with dashpots",
        f("min_fx_N") / LBF,
        -441.0,
        1.0,
    );
}

/// One row of the README's "Rig data and fitting" table: the seed's
/// Cooper bulge fitted by `fits`, in `kinematics`; the fitted tire's bulge
/// at 0.5 / 1.0 in and load at 1 in, and each fitted value.
struct FitRow {
    kinematics: &'static str,
    fits: &'static [&'static str],
    bulge_in: [f64; 2],
    load_lbf: f64,
    /// key, quoted value, its unit in SI, the step it is quoted to
    values: &'static [(&'static str, f64, f64, f64)],
}

const DEG: f64 = std::f64::consts::PI / 180.0;
const MPA: f64 = 1e6;

/// The table's fitted rows (README "Rig data and fitting"; docs/model.md
/// §15.3), to the digits printed. Source: this program's earlier figures (a
/// regression guard); the measured bulge is the seed's. The row without a
/// fit is §11.5's (`both_modes_compared_as_documented`).
const FIT_ROWS: [FitRow; 5] = [
    FitRow {
        kinematics: "linear",
        fits: &["plies.crown_angle=30 deg:45 deg"],
        bulge_in: [0.079, 0.298],
        load_lbf: 1273.0,
        values: &[("plies.crown_angle", 45.0, DEG, 0.1)],
    },
    FitRow {
        kinematics: "nonlinear",
        fits: &["plies.crown_angle=30 deg:45 deg"],
        bulge_in: [0.076, 0.249],
        load_lbf: 909.0,
        values: &[("plies.crown_angle", 45.0, DEG, 0.1)],
    },
    FitRow {
        kinematics: "linear",
        fits: &[
            "plies.crown_angle=30 deg:45 deg",
            "rubber.shear_modulus=0.3 MPa:3 MPa",
        ],
        bulge_in: [0.092, 0.322],
        load_lbf: 1430.0,
        values: &[
            ("plies.crown_angle", 45.0, DEG, 0.1),
            ("rubber.shear_modulus", 3.0, MPA, 0.01),
        ],
    },
    FitRow {
        kinematics: "nonlinear",
        fits: &[
            "plies.crown_angle=30 deg:45 deg",
            "rubber.shear_modulus=0.3 MPa:3 MPa",
        ],
        bulge_in: [0.086, 0.243],
        load_lbf: 984.0,
        values: &[
            ("plies.crown_angle", 45.0, DEG, 0.1),
            ("rubber.shear_modulus", 3.0, MPA, 0.01),
        ],
    },
    FitRow {
        kinematics: "linear",
        fits: &["plies.crown_angle=30 deg:55 deg"],
        bulge_in: [0.119, 0.403],
        load_lbf: 1326.0,
        values: &[("plies.crown_angle", 51.0, DEG, 0.1)],
    },
];

/// README "Rig data and fitting": every fitted row of the table, and the
/// sentence under it, which follows from the rows and §11.5's unfitted one
/// (0.027 / 0.127 in, 1098 lbf; nonlinear 0.024 / 0.097 in, 819 lbf): the
/// fits stiffen the tire 11-30 % at 1 in, 51 deg misses the measured
/// 0.16 / 0.33 in by -26 % and +22 %, the bulge grows 3.4-4.7x from 0.5 to
/// 1.0 in (nonlinear 2.8-4.0x).
#[test]
fn the_seed_bulge_fits_are_as_quoted() {
    let d = tempfile::tempdir().unwrap();
    let p = |n: &str| d.path().join(n).to_str().unwrap().to_string();
    std::fs::write(
        p("bulge.csv"),
        "pressure_psi,deflection_in,sidewall_bulge_in\n20,0.5,0.16\n20,1.0,0.33\n",
    )
    .unwrap();
    // each row: the load at 1 in, the fitted values, the bulge (in the
    // table's units); the rows fitted side by side
    let solve = |i: usize, row: &FitRow| {
        let (fitted, report, plot) = (
            p(&format!("fitted{i}.toml")),
            p(&format!("fit{i}.json")),
            p(&format!("fit{i}.svg")),
        );
        let (data, kinematics) = (
            p("bulge.csv"),
            format!("model.kinematics={}", row.kinematics),
        );
        let mut args = vec!["fit", "--data", &data];
        args.extend(row.fits.iter().flat_map(|&f| ["--fit", f]));
        args.extend(["--set", &kinematics, "--out", &fitted, "--report", &report]);
        args.extend(["--plot", &plot]);
        run_ok(&args, &[]);
        let j = json(&[
            "load",
            "--tire",
            &fitted,
            "--set",
            &kinematics,
            "--deflection",
            "1 in",
            "--format",
            "json",
        ]);
        let r: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
        let values: Vec<f64> = row
            .values
            .iter()
            .map(|&(key, _, unit, _)| r["fitted"][key]["value"].as_f64().unwrap() / unit)
            .collect();
        let bulge: Vec<f64> = r["residuals"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x["model"].as_f64().unwrap() / IN)
            .collect();
        (j["load_N"].as_f64().unwrap() / LBF, values, bulge)
    };
    let solved: Vec<_> = std::thread::scope(|scope| {
        let rows: Vec<_> = FIT_ROWS
            .iter()
            .enumerate()
            .map(|(i, row)| scope.spawn(move || solve(i, row)))
            .collect();
        rows.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let (mut stiffening, mut growth): (Vec<f64>, [Vec<f64>; 2]) = (vec![], [vec![], vec![]]);
    for (i, (row, (load, values, bulge))) in FIT_ROWS.iter().zip(solved).enumerate() {
        let what = |x: &str| format!("row {i} ({}, {:?}): {x}", row.kinematics, row.fits);
        as_quoted(&what("load at 1 in"), load, row.load_lbf, 1.0);
        for (v, &(key, quoted, _, step)) in values.iter().zip(row.values) {
            as_quoted(&what(key), *v, quoted, step);
        }
        assert_eq!(bulge.len(), 2);
        for (b, q) in bulge.iter().zip(row.bulge_in) {
            as_quoted(&what("bulge"), *b, q, 1e-3);
        }
        let unfitted = if row.kinematics == "linear" {
            1098.0
        } else {
            819.0
        };
        stiffening.push(row.load_lbf / unfitted - 1.0);
        growth[usize::from(row.kinematics != "linear")].push(row.bulge_in[1] / row.bulge_in[0]);
    }
    // the sentence under the table, from the quoted digits
    let range = |v: &[f64]| {
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        (lo, v.iter().copied().fold(lo, f64::max))
    };
    let (lo, hi) = range(&stiffening);
    as_quoted("least stiffening", 100.0 * lo, 11.0, 1.0);
    as_quoted("most stiffening", 100.0 * hi, 30.0, 1.0);
    let b51 = FIT_ROWS[4].bulge_in;
    as_quoted(
        "51 deg at 0.5 in",
        100.0 * (b51[0] / 0.16 - 1.0),
        -26.0,
        1.0,
    );
    as_quoted("51 deg at 1.0 in", 100.0 * (b51[1] / 0.33 - 1.0), 22.0, 1.0);
    growth[0].push(0.127 / 0.027);
    growth[1].push(0.097 / 0.024);
    for (g, quoted) in growth.iter().zip([(3.4, 4.7), (2.8, 4.0)]) {
        let (lo, hi) = range(g);
        as_quoted("least growth", lo, quoted.0, 0.1);
        as_quoted("most growth", hi, quoted.1, 0.1);
    }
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
    // §9.3: at 1 in the bead zone's 23.9 N against 12.4 N in the crown band
    // and 13.7 N in the sidewall
    for (key, quoted) in [
        ("max_cord_tension_crown_N", 12.4),
        ("max_cord_tension_sidewall_N", 13.7),
        ("max_cord_tension_bead_N", 23.9),
    ] {
        check(key, f(&runs[2], key), quoted, 0.1);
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
