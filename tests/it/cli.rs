//! The binary's contract: JSON keys, and every bad-input path exits non-zero
//! with a message naming the key or flag, never a panic.

use crate::common;

use common::{assert_finite_keys, run as tiresweep, run_fails, run_ok};
use tiresweep::model::tire::Tire;

/// Run `inflate` on the cooper tire file with one line replaced.
fn inflate_edited(from: &str, to: &str) -> (i32, String) {
    let text = Tire::source_text("cooper-8.00-14").unwrap();
    assert!(text.contains(from), "fixture line {from:?}");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("tire.toml");
    std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
    let out = tiresweep(&["inflate", "--tire", path.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(!err.contains("panicked"), "panic: {err}");
    (out.status.code().unwrap_or(-1), err)
}

#[test]
fn inflate_json_has_the_contract_keys() {
    let out = tiresweep(&["inflate", "--format", "json"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_finite_keys(
        &v,
        &[
            "pressure_Pa",
            "rho_max_width_m",
            "crown_radius_m",
            "crown_growth_m",
            "section_width_growth_m",
            "crown_N_s_N_per_m",
            "crown_N_theta_N_per_m",
            "bead_N_s_N_per_m",
            "bead_tension_N",
            "crown_cord_tension_N",
        ],
    );
    let prof = &v["profile"];
    let len = prof["s_m"].as_array().unwrap().len();
    assert!(len > 10);
    for key in [
        "s_m",
        "rho_m",
        "z_m",
        "phi_rad",
        "cord_angle_rad",
        "u_m",
        "w_m",
        "N_s_N_per_m",
        "N_theta_N_per_m",
        "cord_tension_N",
    ] {
        assert_eq!(prof[key].as_array().unwrap().len(), len, "{key}");
    }
    // the pressure flag overrides the file: 20 psi -> 30 psi
    let out = tiresweep(&["inflate", "--format", "json", "--pressure", "30 psi"]);
    let w: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let ratio = w["pressure_Pa"].as_f64().unwrap() / v["pressure_Pa"].as_f64().unwrap();
    assert!((ratio - 1.5).abs() < 1e-12);
    // linear membrane: the crown N_s scales with the pressure
    let ns = |x: &serde_json::Value| x["crown_N_s_N_per_m"].as_f64().unwrap();
    assert!((ns(&w) / ns(&v) - 1.5).abs() < 1e-9);
}

#[test]
fn tires_lists_both_embedded_tires() {
    let out = tiresweep(&["tires"]);
    let s = String::from_utf8_lossy(&out.stdout);
    assert!(s.contains("cooper-8.00-14") && s.contains("wes-9.00-14-2pr"));
    // and both of them inflate
    for t in ["cooper-8.00-14", "wes-9.00-14-2pr"] {
        assert!(tiresweep(&["inflate", "--tire", t]).status.success(), "{t}");
    }
}

#[test]
fn bad_tire_files_name_the_key() {
    let cases: &[(&str, &str, &[&str])] = &[
        (
            "cord_modulus = \"3.4 GPa\"",
            "cord_modulus = \"3.4 GPz\"",
            &["plies.cord_modulus", "\"3.4 GPz\" is not a pressure"],
        ),
        ("count = 4", "count = 3", &["plies.count", "even"]),
        (
            "gauge = \"1.0 mm\"",
            "gauge = \"0.3 mm\"",
            &["cord volume fraction"],
        ),
        (
            "land_ratio = 0.7",
            "land_ratio = 0.7\ncolour = 1",
            &["tread.colour: unknown key at line 32"],
        ),
        (
            "pressure = \"20 psi\"",
            "pressure = \"-20 psi\"",
            &["inflation.pressure", "positive"],
        ),
        ("pressure = \"20 psi\"", "", &["pressure"]),
        (
            "bead_half_width = \"2.5 in\"",
            "bead_half_width = \"9 in\"",
            &["bead_half_width", "reachable"],
        ),
        (
            "profile = \"netting\"",
            "profile = \"spline\"",
            &["carcass.profile", "netting"],
        ),
        (
            "angle_law = \"pantograph\"",
            "angle_law = \"radial\"",
            &["plies.angle_law"],
        ),
        (
            "crown_angle = \"36 deg\"",
            "crown_angle = \"95 deg\"",
            &["plies.crown_angle"],
        ),
        ("name = ", "name = 3 #", &["name"]),
    ];
    for (from, to, needles) in cases {
        let (code, err) = inflate_edited(from, to);
        assert_eq!(code, 2, "{to}: {err}");
        for n in *needles {
            assert!(err.contains(n), "{to}: expected {n:?} in {err:?}");
        }
    }
}

#[test]
fn bad_flags_and_names_are_clear_errors() {
    run_fails(&["inflate", "--pressure", "20 bar/s"], "--pressure");
    // an unknown tire lists the embedded ones
    run_fails(&["inflate", "--tire", "no-such-tire"], "no-such-tire");
    run_fails(&["inflate", "--tire", "no-such-tire"], "cooper-8.00-14");
    // a folder given for a results table
    let d = tempfile::tempdir().unwrap();
    run_fails(
        &[
            "pareto",
            d.path().to_str().unwrap(),
            "--objective",
            "load_N=max",
        ],
        "is a folder, not a results table (give its results.csv)",
    );
    // a missing file is said to be missing
    run_fails(
        &["inflate", "--tire", "tires/no-such.toml"],
        "tire file tires/no-such.toml not found",
    );
    let out = tiresweep(&["inflate", "--format", "xml"]);
    assert_ne!(out.status.code(), Some(0));
}

#[test]
fn load_json_has_the_contract_keys_and_writes_its_files() {
    let dir = tempfile::tempdir().unwrap();
    let (fp, svg) = (dir.path().join("fp.csv"), dir.path().join("fp.svg"));
    let out = run_ok(
        &[
            "load",
            "--deflection",
            "1.0 in",
            "--format",
            "json",
            "--footprint",
            fp.to_str().unwrap(),
            "--plot",
            svg.to_str().unwrap(),
        ],
        &[],
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_finite_keys(
        &v,
        &[
            "deflection_m",
            "load_N",
            "vertical_stiffness_N_per_m",
            "patch_half_length_m",
            "patch_length_m",
            "patch_width_m",
            "contact_area_m2",
            "mean_contact_pressure_Pa",
            "max_contact_pressure_Pa",
            "crown_deflection_m",
            "sidewall_bulge_m",
            "max_cord_tension_N",
            "max_cord_tension_ply",
            "max_cord_tension_s_m",
            "max_cord_tension_theta_rad",
            "max_interply_shear_Pa",
            "contact_iterations",
            "crown_growth_m",
            "pressure_Pa",
        ],
    );
    // of the order of 1000 lbf at 1 in, a patch a few inches long
    let lbf = v["load_N"].as_f64().unwrap() / 4.4482216152605;
    assert!((500.0..2000.0).contains(&lbf), "{lbf} lbf");
    let half_in = v["patch_half_length_m"].as_f64().unwrap() / 0.0254;
    assert!((2.0..6.0).contains(&half_in), "{half_in} in");
    // unilateral contact: no negative pressure in the footprint CSV; the plot
    // is an SVG with the footprint cells drawn
    let text = std::fs::read_to_string(&fp).unwrap();
    assert!(text.starts_with("x_m,y_m,s_m,theta_rad,pressure_Pa"));
    assert!(
        text.lines()
            .skip(1)
            .all(|l| l.split(',').nth(4).unwrap().parse::<f64>().unwrap() >= 0.0)
    );
    let svg_text = std::fs::read_to_string(&svg).unwrap();
    assert!(svg_text.starts_with("<svg") && svg_text.matches("<rect").count() > 100);
}

#[test]
fn bad_load_flags_are_clear_errors_and_clobber_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let fp = dir.path().join("fp.csv");
    std::fs::write(&fp, "keep me").unwrap();
    for (args, needle) in [
        (vec!["load", "--deflection", "1.0 psi"], "--deflection"),
        (vec!["load", "--deflection", "-1 in"], "--deflection"),
        (vec!["load", "--load", "100 in"], "--load"),
        (vec!["load", "--load", "0 lbf"], "--load"),
        (vec!["load", "--load", "1e9 N"], "--load"),
    ] {
        let mut a = args.clone();
        a.extend(["--footprint", fp.to_str().unwrap()]);
        run_fails(&a, needle);
    }
    assert_eq!(std::fs::read_to_string(&fp).unwrap(), "keep me");
    // --deflection and --load together, or neither
    assert_ne!(tiresweep(&["load"]).status.code(), Some(0));
    assert_ne!(
        tiresweep(&["load", "--deflection", "1in", "--load", "1000lbf"])
            .status
            .code(),
        Some(0)
    );
}

#[test]
fn curve_writes_a_rising_load_deflection_curve() {
    let dir = tempfile::tempdir().unwrap();
    let (csv, svg) = (dir.path().join("c.csv"), dir.path().join("c.svg"));
    run_ok(
        &[
            "curve",
            "--from",
            "0.2 in",
            "--to",
            "1.2 in",
            "--steps",
            "6",
            "--out",
            csv.to_str().unwrap(),
            "--plot",
            svg.to_str().unwrap(),
        ],
        &[],
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("deflection_m,load_N,vertical_stiffness_N_per_m"));
    // every column a number but `kinematics`, the mode of the point
    let head: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let mode = head.iter().position(|h| *h == "kinematics").unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            assert_eq!(cells[mode], "linear");
            let nums = cells.iter().enumerate().filter(|(i, _)| *i != mode);
            nums.map(|(_, v)| v.parse().unwrap()).collect()
        })
        .collect();
    assert_eq!(rows.len(), 6);
    for w in rows.windows(2) {
        assert!(
            w[1][0] > w[0][0] && w[1][1] > w[0][1],
            "load rises with deflection"
        );
        // the tangent stiffness agrees with the secant between neighbours
        let secant = (w[1][1] - w[0][1]) / (w[1][0] - w[0][0]);
        assert!(
            secant > w[0][2] * 0.8 && secant < w[1][2] * 1.2,
            "{secant} vs {} {}",
            w[0][2],
            w[1][2]
        );
    }
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
    run_fails(
        &["curve", "--from", "1 in", "--to", "0.5 in"],
        "--from/--to",
    );
}

#[test]
fn a_closed_pipe_ends_quietly_with_the_usual_status() {
    use std::process::{Command, Stdio};
    for args in [
        vec!["load", "--deflection", "1 in"],
        vec!["inflate", "--format", "json"],
        vec!["bench", "--repeat", "1"],
    ] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_tiresweep"))
            .args(&args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // the reader goes away before the command prints (`| head -0`)
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{args:?}: {err}");
        assert!(err.is_empty(), "{args:?}: {err}");
    }
    // standard error closed too (`2>&1 | head -0`): the status stays 0 or 2
    let dir = tempfile::tempdir().unwrap();
    let (c, p) = (dir.path().join("c.csv"), dir.path().join("c.svg"));
    let (c, p) = (c.to_str().unwrap(), p.to_str().unwrap());
    for (args, code) in [
        (vec!["curve", "--steps", "2", "--out", c, "--plot", p], 0),
        (vec!["curve", "--steps", "1e9"], 2),
    ] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_tiresweep"))
            .args(&args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        drop(child.stderr.take());
        assert_eq!(child.wait().unwrap().code(), Some(code), "{args:?}");
    }
}

#[test]
fn numeric_flags_have_ranges_in_the_users_unit() {
    for (args, needle) in [
        (
            vec!["inflate", "--pressure", "-5 psi"],
            "--pressure: -5 psi is outside the plausible range [1, 290.08] psi",
        ),
        (
            vec!["load", "--pressure", "1e30 psi", "--deflection", "1 in"],
            "--pressure: 1e30 psi is outside the plausible range",
        ),
        (
            vec!["load", "--deflection", "1e30 in"],
            "--deflection: 1e30 in is outside the plausible range [0.003937, 98.425] in",
        ),
        (
            vec!["load", "--deflection", "1e-300", "--footprint", "fp.csv"],
            "--deflection: 1e-300 is outside the plausible range [0.0001, 2.5] m",
        ),
        (
            vec!["load", "--load", "-5 lbf"],
            "--load: -5 lbf is outside the plausible range [0.22481, 2248100] lbf",
        ),
        (
            vec!["curve", "--steps", "-1"],
            "--steps: -1 is outside the plausible range [2, 1000]",
        ),
        (
            vec!["curve", "--steps", "1e7"],
            "--steps: 1e7 is outside the plausible range [2, 1000]",
        ),
        (
            vec!["curve", "--steps", "2.5"],
            "--steps: \"2.5\" is not a whole number",
        ),
        (
            vec!["curve", "--from", "-1 in"],
            "--from: -1 in is outside the plausible range [0.003937, 98.425] in",
        ),
        (
            vec!["curve", "--to", "5in"],
            "--to: 5in is beyond half the section height of this tire",
        ),
        (
            vec!["bench", "--repeat", "0"],
            "--repeat: 0 is outside the plausible range [1, 1000]",
        ),
        (
            vec!["bench", "--deflection", "-1 mm"],
            "--deflection: -1 mm is outside the plausible range [0.1, 2500] mm",
        ),
        (
            vec!["sweep", "x.toml", "--shard-count", "-3"],
            "--shard-count: -3 is outside the plausible range [1, 1000000]",
        ),
    ] {
        run_fails(&args, needle);
    }
    // a unit is read whatever its case when that is unambiguous
    let p = |text: &str| {
        let out = tiresweep(&["inflate", "--format", "json", "--pressure", text]);
        assert!(out.status.success(), "{text}");
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        v["pressure_Pa"].as_f64().unwrap()
    };
    assert_eq!(p("20 PSI"), p("20 psi"));
    run_fails(
        &["inflate", "--pressure", "0.2 mpa"],
        "m (milli) and M (mega)",
    );
}

#[test]
fn failing_commands_leave_every_output_as_it_was() {
    let dir = tempfile::tempdir().unwrap();
    let path = |n: &str| dir.path().join(n).to_str().unwrap().to_string();
    let keep = |n: &str| std::fs::write(dir.path().join(n), format!("keep {n}")).unwrap();
    let kept = |n: &str| {
        assert_eq!(
            std::fs::read_to_string(dir.path().join(n)).unwrap(),
            format!("keep {n}"),
            "{n}"
        )
    };
    for n in ["fp.csv", "c.csv", "c.svg", "h.csv"] {
        keep(n);
    }
    let nodir = path("nodir/x.svg");
    let missing = format!("the folder {} does not exist", path("nodir"));
    run_fails(
        &[
            "load",
            "--deflection",
            "1 in",
            "--footprint",
            &path("fp.csv"),
            "--plot",
            &nodir,
        ],
        &missing,
    );
    run_fails(
        &["curve", "--out", &path("c.csv"), "--plot", &nodir],
        &missing,
    );
    run_fails(
        &["obstacle", "--out", &path("h.csv"), "--plot", &nodir],
        &missing,
    );
    // a deflection the tire cannot take, found once the model is built
    run_fails(
        &[
            "curve",
            "--to",
            "5 in",
            "--out",
            &path("c.csv"),
            "--plot",
            &path("c.svg"),
        ],
        "--to",
    );
    for n in ["fp.csv", "c.csv", "c.svg", "h.csv"] {
        kept(n);
    }
    // an output naming a directory: refused, and no temporary left behind
    std::fs::create_dir(dir.path().join("adir")).unwrap();
    run_fails(
        &["curve", "--out", &path("adir"), "--plot", &path("c.svg")],
        "adir: is a directory",
    );
    let mut names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    names.sort();
    assert_eq!(names, ["adir", "c.csv", "c.svg", "fp.csv", "h.csv"]);
}

fn json_of(args: &[&str]) -> serde_json::Value {
    let out = tiresweep(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// `[model] kinematics = "nonlinear"`: the same A7 keys as the linear mode,
/// the kinematics stated, a convergence report, and the load at 1 in well
/// below the linear tangent's (this model: 25 % below; the FE peer: 20-35 %).
#[test]
fn nonlinear_load_has_every_linear_key_and_carries_less() {
    let args = ["load", "--deflection", "1 in", "--format", "json"];
    let lin = json_of(&args);
    let nl = json_of(&[&args[..], &["--set", "model.kinematics=nonlinear"]].concat());
    assert_eq!(lin["kinematics"], "linear");
    assert_eq!(nl["kinematics"], "nonlinear");
    assert!(lin.get("nonlinear").is_none());
    let (lk, nk) = (lin.as_object().unwrap(), nl.as_object().unwrap());
    for k in lk.keys() {
        assert!(nk.contains_key(k), "nonlinear JSON lacks {k}");
    }
    assert_eq!(nk.len(), lk.len() + 1);
    let c = &nl["nonlinear"];
    for k in ["steps", "newton_iterations", "krylov_iterations"] {
        assert!(c[k].as_u64().unwrap() >= 1, "{k}");
    }
    assert!(c["final_decrement_J"].as_f64().unwrap() <= c["tolerance_J"].as_f64().unwrap());
    // inside the finite-element peer's band (tests/data/fe-peer.toml) at
    // 1 in, and at the README's 25 % below (measured 25.4 %)
    let ratio = nl["load_N"].as_f64().unwrap() / lin["load_N"].as_f64().unwrap();
    let band = common::peer("loading", "nonlinear_load_below_tangent");
    let below = |k: usize| band[k].as_float().unwrap();
    assert!(
        (1.0 - below(1)..1.0 - below(0)).contains(&ratio),
        "nonlinear / linear load {ratio}"
    );
    assert_eq!(((1.0 - ratio) * 100.0).round(), 25.0, "{ratio}");
    // the deflection is the one asked for, the patch is longer than the
    // linear one's (a softer tire)
    assert!((nl["deflection_m"].as_f64().unwrap() - 0.0254).abs() < 1e-12);
    assert!(
        nl["patch_half_length_m"].as_f64().unwrap() > lin["patch_half_length_m"].as_f64().unwrap()
    );
    // load control returns to the deflection
    let f = format!("{} N", nl["load_N"].as_f64().unwrap());
    let back = json_of(&[
        "load",
        "--load",
        &f,
        "--format",
        "json",
        "--set",
        "model.kinematics=nonlinear",
    ]);
    let h = back["deflection_m"].as_f64().unwrap();
    assert!((h / 0.0254 - 1.0).abs() < 1e-6, "deflection {h}");
}

/// Nonlinear inflation through the CLI: the crown grows as the
/// finite-element peer's (tests/data/fe-peer.toml), within the README's
/// 0.2 %, and the linear tangent's within 2 % of the peer's linear figure.
#[test]
fn nonlinear_inflate_reports_the_nonlinear_growth() {
    let v = json_of(&[
        "inflate",
        "--format",
        "json",
        "--set",
        "model.kinematics=nonlinear",
    ]);
    assert_eq!(v["kinematics"], "nonlinear");
    let g = v["crown_growth_m"].as_f64().unwrap() / 0.0254;
    let peer = |k: &str| common::peer("inflation", k).as_float().unwrap();
    let want = peer("crown_growth_nonlinear_in");
    assert!((g / want - 1.0).abs() < 0.002, "{g} in against {want} in");
    let lin = json_of(&["inflate", "--format", "json"]);
    let g = lin["crown_growth_m"].as_f64().unwrap() / 0.0254;
    let want = peer("crown_growth_linear_in");
    assert!((g / want - 1.0).abs() < 0.02, "{g} in against {want} in");
    assert!(v["nonlinear"]["newton_iterations"].as_u64().unwrap() >= 4);
}

#[test]
fn kinematics_key_errors_name_the_key() {
    run_fails(
        &["inflate", "--set", "model.kinematics=geometric"],
        "model.kinematics",
    );
    run_fails(
        &["inflate", "--set", "model.kinematics=geometric"],
        "is not one of \"linear\", \"nonlinear\"",
    );
    run_fails(
        &[
            "load",
            "--deflection",
            "1 in",
            "--set",
            "model.kinematics=nonlinear",
            "--set",
            "model.contact=seed",
        ],
        "linear-only",
    );
    run_fails(
        &["inflate", "--set", "model.theta_points=3"],
        "model.theta_points",
    );
}

/// A misspelt tire-file key gets the key it is closest to (within two
/// edits); a key far from every one does not; a float for a count says a
/// whole number is expected, not a Rust type.
#[test]
fn misspelt_keys_get_the_nearest_key_and_counts_ask_for_whole_numbers() {
    let d = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(common::coarse_tire(d.path())).unwrap();
    let write = |name: &str, text: String| {
        let p = d.path().join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let line = |key: &str| {
        text.lines()
            .find(|l| l.trim_start().starts_with(key))
            .unwrap()
            .to_string()
    };
    let typo = write(
        "typo.toml",
        text.replace(&line("crown_thickness"), "crown_thicknes = \"12 mm\""),
    );
    run_fails(
        &["inflate", "--tire", typo.to_str().unwrap()],
        "tread.crown_thicknes: unknown key at line",
    );
    run_fails(
        &["inflate", "--tire", typo.to_str().unwrap()],
        "; did you mean tread.crown_thickness?",
    );
    // a misspelt section is a section, not a key of itself
    let section = write("section.toml", text.replace("[tread]", "[Tread]"));
    run_fails(
        &["inflate", "--tire", section.to_str().unwrap()],
        "[Tread]: unknown section at line",
    );
    run_fails(
        &["inflate", "--tire", section.to_str().unwrap()],
        "; did you mean [tread]?",
    );
    let far = write(
        "far.toml",
        text.replace(
            &line("crown_thickness"),
            &format!("{}\ncolour = 1", line("crown_thickness")),
        ),
    );
    let o = common::run(&["inflate", "--tire", far.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("tread.colour: unknown key") && !err.contains("did you mean"),
        "{err}"
    );
    let float = write("float.toml", text.replace(&line("count"), "count = 4.5"));
    run_fails(
        &["inflate", "--tire", float.to_str().unwrap()],
        "plies.count: invalid type: floating point `4.5`, expected a whole number at line",
    );
}

/// No CSV a command writes holds a NaN or an infinity (issue 25: JSON was
/// scanned, tables were not), except `crowding_distance`, infinite at the
/// ends of each objective by definition (docs/model.md §14.1).
#[test]
fn every_csv_holds_finite_numbers() {
    let d = tempfile::tempdir().unwrap();
    let dir = d.path();
    let tire = common::coarse_tire(dir);
    let t = tire.to_str().unwrap();
    let p = |n: &str| dir.join(n).to_str().unwrap().to_string();
    run_ok(
        &[
            "curve",
            "--tire",
            t,
            "--steps",
            "4",
            "--compare",
            "--out",
            &p("curve.csv"),
            "--plot",
            &p("c.svg"),
        ],
        &[],
    );
    run_ok(
        &[
            "load",
            "--tire",
            t,
            "--deflection",
            "1 in",
            "--footprint",
            &p("footprint.csv"),
        ],
        &[],
    );
    run_ok(
        &[
            "obstacle",
            "--segments",
            "4",
            "--out",
            &p("history.csv"),
            "--plot",
            &p("h.svg"),
        ],
        &[],
    );
    std::fs::write(
        dir.join("rig.csv"),
        "pressure_psi,deflection_in,load_lbf,sidewall_bulge_in\n20,0.5,400,0.03\n24,1.0,1100,0.1\n",
    )
    .unwrap();
    run_ok(
        &[
            "curve",
            "--tire",
            t,
            "--measured",
            &p("rig.csv"),
            "--residuals",
            &p("residuals.csv"),
            "--out",
            &p("curve2.csv"),
            "--plot",
            &p("c2.svg"),
            "--units",
            "us",
        ],
        &[],
    );
    let sweep = crate::sweep::fixture(dir, crate::sweep::GRID);
    let out = dir.join("out");
    run_ok(
        &[
            "sweep",
            sweep.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &[],
    );
    let mut scanned = 0;
    let mut files: Vec<std::path::PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .chain(std::fs::read_dir(&out).unwrap())
        .map(|e| e.unwrap().path())
        .filter(|f| f.extension().is_some_and(|e| e == "csv") && !f.ends_with("rig.csv"))
        .collect();
    files.sort();
    for f in &files {
        for row in common::csv_file(f) {
            for (col, v) in &row {
                let x: Option<f64> = v.parse().ok();
                let bad = v.eq_ignore_ascii_case("nan")
                    || x.is_some_and(|x| !x.is_finite())
                        && !(col == "crowding_distance" && x == Some(f64::INFINITY));
                assert!(!bad, "{}: {col} = {v}", f.display());
                scanned += 1;
            }
        }
    }
    assert!(files.len() >= 8, "{files:?}");
    assert!(scanned > 1000, "{scanned}");
}
