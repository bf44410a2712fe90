//! The design engineer's outputs: cord tension by zone of the meridian and the
//! cord safety factors (README "Outputs and units").

use tiresweep::model::basis::BasisTables;
use tiresweep::model::design::Design;
use tiresweep::model::tire::Tire;
use tiresweep::solvers::inflation::InflationReport;
use tiresweep::solvers::loading::{LoadReport, LoadSolver};

use crate::common;
use common::{run_fails, run_ok};

const IN: f64 = 0.0254;

fn with_solver<R>(t: &Tire, f: impl FnOnce(&LoadSolver) -> R) -> R {
    let basis = BasisTables::new(t.model.meridional_terms, t.model.quadrature_points);
    let d = Design::new(t, &basis).unwrap();
    let s = LoadSolver::new(&d, &basis).unwrap();
    f(&s)
}

fn report(t: &Tire, h: f64) -> LoadReport {
    with_solver(t, |s| s.report(&s.at_deflection(h).unwrap()).unwrap())
}

fn cooper() -> Tire {
    Tire::load("cooper-8.00-14").unwrap()
}

#[test]
fn zone_maxima_split_the_overall_maximum_and_the_bead_clamp_holds_it_at_1_in() {
    let r = report(&cooper(), 1.0 * IN).figures;
    let zones = [
        r.max_cord_tension_crown_N,
        r.max_cord_tension_sidewall_N,
        r.max_cord_tension_bead_N,
    ];
    for z in zones {
        assert!(z > 0.0 && z <= r.max_cord_tension_N, "{zones:?}");
    }
    assert_eq!(
        zones.iter().copied().fold(0.0, f64::max),
        r.max_cord_tension_N
    );
    // the clamp artefact: the bead zone holds the maximum, nearly twice the
    // crown band's (measured 23.95 N against 12.45 N)
    assert_eq!(r.max_cord_tension_bead_N, r.max_cord_tension_N);
    assert!(
        r.max_cord_tension_bead_N > 1.5 * r.max_cord_tension_crown_N,
        "{zones:?}"
    );
    // the overall peak lies in the bead zone of the meridian
    with_solver(&cooper(), |s| {
        assert_eq!(s.zone_of(r.max_cord_tension_s_m), 2);
        let (crown, bead) = s.zone_bounds();
        let l = s.design.midline.half_length;
        assert!((bead / l - 0.85).abs() < 1e-12);
        assert_eq!(crown, s.surface.shoulder_s);
        assert!(crown > 0.2 * l && crown < bead, "{crown} {bead} {l}");
    });
}

#[test]
fn crown_band_maximum_is_the_inflated_crown_cord_tension_at_a_small_deflection() {
    let t = cooper();
    let inflated = {
        let basis = BasisTables::new(t.model.meridional_terms, t.model.quadrature_points);
        let d = Design::new(&t, &basis).unwrap();
        let inf = tiresweep::solvers::inflation::inflate(&d, &basis).unwrap();
        InflationReport::new(&d, &inf).unwrap().figures
    };
    // against netting theory, written out here (docs/model.md §2.2): at the
    // crown the meridional force is p (rho_c^2 - rho_m^2) / (2 rho_c) and
    // the P plies' cords, e per width at angle beta, carry it as
    // N_s = P e t sin^2 beta; the shell's rubber takes a little of it
    // (measured: mean cord tension 8.209 N against 8.313 N, 1.3 %)
    let p = 20.0 * 0.453_592_37 * 9.806_65 / (IN * IN);
    let (rho_c, rho_m) = (13.6 * IN, inflated.rho_max_width_m);
    let n_s = p * (rho_c * rho_c - rho_m * rho_m) / (2.0 * rho_c);
    let netting = n_s / (4.0 * (23.0 / IN) * 36f64.to_radians().sin().powi(2));
    let mean = inflated.crown_cord_tension_N;
    assert!(
        mean < netting && mean > 0.98 * netting,
        "{mean} N against netting {netting} N"
    );
    assert!((inflated.crown_N_s_N_per_m / n_s - 1.0).abs() < 2e-3);
    // 0.01 in: the loading adds next to nothing: 8.644 N against 8.629 N
    // (docs/model.md §9.3's digits, this program's: a regression guard)
    let r = report(&t, 0.01 * IN).figures;
    let ratio = r.max_cord_tension_crown_N / inflated.crown_cord_tension_max_N;
    assert!((ratio - 1.0).abs() < 5e-3, "{ratio}");
    for (got, quoted) in [
        (r.max_cord_tension_crown_N, 8.644),
        (inflated.crown_cord_tension_max_N, 8.629),
    ] {
        assert!((got - quoted).abs() <= 5e-4, "{got} is not quoted {quoted}");
    }
    // there the crown band, as netting theory says, carries the most
    assert_eq!(r.max_cord_tension_crown_N, r.max_cord_tension_N);
    // pressed 1 in, the crown band carries more than inflation alone (12.45 N)
    let r1 = report(&t, 1.0 * IN).figures;
    assert!(
        r1.max_cord_tension_crown_N > 1.3 * inflated.crown_cord_tension_max_N,
        "{}",
        r1.max_cord_tension_crown_N
    );
}

#[test]
fn safety_factor_is_the_breaking_strength_over_the_zone_tension() {
    let plain = report(&cooper(), 1.0 * IN).figures;
    assert_eq!(
        [
            plain.cord_safety_factor_crown,
            plain.cord_safety_factor_sidewall,
            plain.cord_safety_factor_bead
        ],
        [None; 3]
    );
    // absent from the JSON report, not a 0 that reads as "failed"
    let json = serde_json::to_value(&plain).unwrap();
    assert!(json.get("cord_safety_factor_crown").is_none(), "{json}");
    assert!(json.get("max_cord_tension_crown_N").is_some());
    let text = tiresweep::model::tire::Tire::source_text("cooper-8.00-14")
        .unwrap()
        .replace("[plies]\n", "[plies]\nbreaking_strength = \"250 N\"\n");
    let t = Tire::from_toml_str(&text).unwrap();
    assert_eq!(t.plies.breaking_strength, Some(250.0));
    let r = report(&t, 1.0 * IN).figures;
    // the strength changes no tension
    assert_eq!(r.max_cord_tension_crown_N, plain.max_cord_tension_crown_N);
    assert_eq!(r.max_cord_tension_bead_N, plain.max_cord_tension_bead_N);
    assert_eq!(
        r.cord_safety_factor_crown,
        Some(250.0 / r.max_cord_tension_crown_N)
    );
    assert_eq!(
        r.cord_safety_factor_sidewall,
        Some(250.0 / r.max_cord_tension_sidewall_N)
    );
    assert_eq!(
        r.cord_safety_factor_bead,
        Some(250.0 / r.max_cord_tension_bead_N)
    );
    // lbf is a force too
    let t = Tire::from_toml_str(&text.replace("\"250 N\"", "\"50 lbf\"")).unwrap();
    assert!((t.plies.breaking_strength.unwrap() - 50.0 * 4.4482216152605).abs() < 1e-9);
    // bad values name the key
    for (bad, msg) in [
        ("\"250 psi\"", "plies.breaking_strength:"),
        ("\"-5 N\"", "plies.breaking_strength: must be positive"),
        (
            "\"1e9 N\"",
            "plies.breaking_strength: 1e9 N is outside the plausible range",
        ),
    ] {
        let e = Tire::from_toml_str(&text.replace("\"250 N\"", bad))
            .unwrap_err()
            .to_string();
        assert!(e.contains(msg), "{bad}: {e}");
    }
}

/// The printed table headlines the crown band (the overall peak is the bead
/// clamp's), shows a factor only with a strength, and `curve.csv` carries
/// the zones too.
#[test]
fn tables_headline_the_crown_band() {
    let text = |args: &[&str]| String::from_utf8(run_ok(args, &[]).stdout).unwrap();
    let plain = text(&["load", "--deflection", "1 in", "--tire", "cooper-8.00-14"]);
    let strong = text(&[
        "load",
        "--deflection",
        "1 in",
        "--tire",
        "cooper-8.00-14",
        "--set",
        "plies.breaking_strength=250 N",
    ]);
    let labels = |t: &str| -> Vec<String> {
        t.lines()
            .filter(|l| l.contains("cord tension") || l.contains("safety factor"))
            .map(|l| l[..32].trim().to_string())
            .collect()
    };
    let zones = [
        "cord tension, crown band",
        "cord tension, sidewall",
        "cord tension, bead zone",
        "max cord tension, anywhere",
    ];
    assert_eq!(labels(&plain), zones);
    let mut with = labels(&strong);
    with.retain(|l| l != "safety factor");
    assert_eq!(with, zones);
    assert_eq!(labels(&strong).len(), 7);
    // engineering units: 12.4 N in the crown band, 4.88 kN carried
    assert!(
        plain.contains("  cord tension, crown band            12.4499 N "),
        "{plain}"
    );
    assert!(plain.contains("4.88396 kN"), "{plain}");
    let d = tempfile::tempdir().unwrap();
    let csv = d.path().join("c.csv");
    let svg = d.path().join("c.svg");
    run_ok(
        &[
            "curve",
            "--tire",
            "cooper-8.00-14",
            "--steps",
            "2",
            "--out",
            csv.to_str().unwrap(),
            "--plot",
            svg.to_str().unwrap(),
        ],
        &[],
    );
    let rows = common::csv_file(&csv);
    for r in &rows {
        let t = |z: &str| -> f64 { r[&format!("max_cord_tension_{z}")].parse().unwrap() };
        let zones = [t("crown_N"), t("sidewall_N"), t("bead_N")];
        assert_eq!(t("N"), zones.iter().copied().fold(0.0, f64::max), "{r:?}");
    }
}

/// A small LHS sweep (continuous values, so the export carries full floats)
/// under load control; its directory.
fn small_sweep(dir: &std::path::Path) -> std::path::PathBuf {
    let file = dir.join("s.toml");
    std::fs::write(
        &file,
        r#"tire = "cooper-8.00-14"
[load]
load = "1000 lbf"
[axes]
"plies.crown_angle" = { from = "32 deg", to = "40 deg" }
"rubber.shear_modulus" = { from = "0.5 MPa", to = "2 MPa" }
"inflation.pressure" = ["20 psi", "28 psi"]
[sampling]
method = "lhs"
samples = 3
seed = 7
"#,
    )
    .unwrap();
    let out = dir.join("out");
    common::sweep_ok(&file, &out);
    out
}

fn json(out: &std::process::Output) -> serde_json::Value {
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn an_exported_design_reproduces_its_row_under_load() {
    let tmp = tempfile::tempdir().unwrap();
    let out = small_sweep(tmp.path());
    let results = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let mut lines = results.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let row: Vec<&str> = lines
        .find(|l| l.starts_with("2,"))
        .unwrap()
        .split(',')
        .collect();
    let tire = tmp.path().join("d2.toml");
    let shown = run_ok(
        &[
            "design",
            out.to_str().unwrap(),
            "--id",
            "2",
            "--export",
            tire.to_str().unwrap(),
        ],
        &[],
    );
    let text = String::from_utf8(shown.stdout).unwrap();
    // inputs in the sweep's units and SI: the angle in deg, the pressure as written
    let angle: f64 = row[1].parse().unwrap();
    let line = text
        .lines()
        .find(|l| l.trim_start().starts_with("plies.crown_angle"))
        .unwrap();
    assert!(
        line.contains(&format!("{} deg", angle.to_degrees()))
            && line.contains(&format!("({angle} rad)")),
        "{line}"
    );
    let line = text
        .lines()
        .find(|l| l.trim_start().starts_with("inflation.pressure"))
        .unwrap();
    assert!(line.contains(" psi") && line.contains(" Pa)"), "{line}");
    // the outputs as in the row
    let lc = header.iter().position(|c| *c == "load_N").unwrap();
    assert!(
        text.lines().any(|l| l.trim_start().starts_with("load_N ")
            && l.split_whitespace().nth(1) == Some(row[lc])
            && l.ends_with(" kN)")),
        "{text}"
    );
    // the exported file writes the axis values in the units the sweep
    // wrote them in, and they read back to the row's numbers to the bit
    let exported = std::fs::read_to_string(&tire).unwrap();
    assert!(
        exported.contains("crown_angle = \"") && exported.contains(" deg\""),
        "{exported}"
    );
    assert!(
        exported.contains("shear_modulus = \"") && exported.contains(" MPa\""),
        "{exported}"
    );
    assert!(exported.starts_with(&format!("# Design 2 of the sweep in {}", out.display())));
    let back = tiresweep::model::tire::Tire::load(tire.to_str().unwrap()).unwrap();
    assert_eq!(back.plies.crown_angle.to_bits(), angle.to_bits());
    let g_row: f64 = row[2].parse().unwrap();
    assert_eq!(back.rubber.shear_modulus.to_bits(), g_row.to_bits());
    // the exported file, loaded at the sweep's load case, gives the row
    let j = json(&run_ok(
        &[
            "load",
            "--tire",
            tire.to_str().unwrap(),
            "--load",
            "1000 lbf",
            "--format",
            "json",
        ],
        &[],
    ));
    let mut compared = 0;
    for (c, v) in header.iter().zip(&row).skip(4) {
        if *c == "status" {
            assert_eq!(*v, "ok");
            continue;
        }
        if v.is_empty() {
            // a figure this design lacks (no breaking strength): absent
            assert!(c.starts_with("cord_safety_factor"), "{c} empty");
            assert!(j.get(*c).is_none(), "{c}: {}", j[*c]);
            compared += 1;
            continue;
        }
        let a: f64 = v.parse().unwrap();
        let b = j[*c]
            .as_f64()
            .unwrap_or_else(|| panic!("{c} not in load's JSON"));
        assert!(
            (a - b).abs() <= 1e-9 * a.abs().max(b.abs()),
            "{c}: row {a}, load {b}"
        );
        compared += 1;
    }
    assert_eq!(compared, header.len() - 5);
    // --set gives the same as the file: the axis values as overrides
    let angle_s = format!("plies.crown_angle={angle}");
    let g = format!("rubber.shear_modulus={}", row[2]);
    let p = format!("inflation.pressure={} Pa", row[3]);
    let k = json(&run_ok(
        &[
            "load", "--set", &angle_s, "--set", &g, "--set", &p, "--load", "1000 lbf", "--format",
            "json",
        ],
        &[],
    ));
    for c in header.iter().skip(4).filter(|c| **c != "status") {
        assert_eq!(k[*c], j[*c], "{c}");
    }
    // a design that is not there: exit 2, the export untouched
    std::fs::write(&tire, "keep").unwrap();
    run_fails(
        &[
            "design",
            out.to_str().unwrap(),
            "--id",
            "3",
            "--export",
            tire.to_str().unwrap(),
        ],
        "--id: 3 is outside the sweep's 3 designs (0 to 2)",
    );
    assert_eq!(std::fs::read_to_string(&tire).unwrap(), "keep");
    // without the sweep's tire hash the export is refused, the file kept
    std::fs::remove_file(out.join("tire.hash")).unwrap();
    run_fails(
        &[
            "design",
            out.to_str().unwrap(),
            "--id",
            "2",
            "--export",
            tire.to_str().unwrap(),
        ],
        "--export: the tire \"cooper-8.00-14\" may have changed since the sweep",
    );
    assert_eq!(std::fs::read_to_string(&tire).unwrap(), "keep");
}

#[test]
fn set_overrides_are_checked_like_sweep_axes() {
    // a unit string, quoted as a shell passes it
    let a = json(&run_ok(
        &[
            "inflate",
            "--set",
            "plies.crown_angle=\"38 deg\"",
            "--format",
            "json",
        ],
        &[],
    ));
    let text = Tire::source_text("cooper-8.00-14")
        .unwrap()
        .replace("crown_angle = \"36 deg\"", "crown_angle = \"38 deg\"");
    let tmp = tempfile::tempdir().unwrap();
    let f = tmp.path().join("t.toml");
    std::fs::write(&f, text).unwrap();
    let b = json(&run_ok(
        &["inflate", "--tire", f.to_str().unwrap(), "--format", "json"],
        &[],
    ));
    assert_eq!(a["crown_cord_tension_N"], b["crown_cord_tension_N"]);
    let c = json(&run_ok(&["inflate", "--format", "json"], &[]));
    assert_ne!(a["crown_cord_tension_N"], c["crown_cord_tension_N"]);
    for (set, msg) in [
        (
            "plies.crown_angel=38 deg",
            "--set: \"plies.crown_angel\" is not a tire-file key (did you mean \"plies.crown_angle\"?); keys are: carcass.profile",
        ),
        (
            "plies.zzz=1",
            "--set: \"plies.zzz\" is not a tire-file key; keys are: carcass.profile",
        ),
        ("plies.count=3", "plies.count: must be an even number >= 2"),
        (
            "plies.count=four",
            "--set plies.count: expected a whole number, got \"four\"",
        ),
        ("plies.crown_angle=38 psi", "plies.crown_angle:"),
        (
            "model.prestress=yes",
            "--set model.prestress: expected true or false",
        ),
        ("plies.crown_angle", "--set: expected key.path=value"),
    ] {
        run_fails(&["inflate", "--set", set], msg);
    }
    for cmd in [
        &["load", "--deflection", "1 in"][..],
        &["curve"][..],
        &["bench"][..],
        &["obstacle"][..],
    ] {
        let mut args = cmd.to_vec();
        args.extend(["--set", "plies.count=3"]);
        run_fails(&args, "plies.count: must be an even number >= 2");
    }
    run_fails(
        &[
            "load",
            "--deflection",
            "1 in",
            "--pressure",
            "20 psi",
            "--set",
            "inflation.pressure=30 psi",
        ],
        "--pressure and --set inflation.pressure: give one of them",
    );
}

#[test]
fn a_sweep_axis_sets_the_breaking_strength_and_its_factors() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("s.toml");
    std::fs::write(
        &file,
        "tire = \"cooper-8.00-14\"\n[load]\ndeflection = \"1 in\"\n[axes]\n\"plies.breaking_strength\" = [\"250 N\", \"50 lbf\"]\n[sampling]\nmethod = \"grid\"\n[objectives]\ncord_safety_factor_crown = \"max\"\n",
    )
    .unwrap();
    let out = tmp.path().join("out");
    common::sweep_ok(&file, &out);
    let text = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split(',')
                .take(header.len() - 1)
                .map(|v| v.parse().unwrap())
                .collect()
        })
        .collect();
    assert_eq!(rows.len(), 2);
    for (r, strength) in rows.iter().zip([250.0, 50.0 * 4.448_221_615_260_5]) {
        assert!((r[col("plies.breaking_strength")] - strength).abs() < 1e-9);
        for z in ["crown", "sidewall", "bead"] {
            let t = r[col(&format!("max_cord_tension_{z}_N"))];
            assert_eq!(
                r[col(&format!("cord_safety_factor_{z}"))],
                r[col("plies.breaking_strength")] / t,
                "{z}"
            );
        }
    }
    // without a strength: empty cells (a failed design's are empty too)
    std::fs::write(
        &file,
        "tire = \"cooper-8.00-14\"\n[load]\ndeflection = \"1 in\"\n[axes]\n\"plies.crown_angle\" = [\"34 deg\", \"38 deg\"]\n[sampling]\nmethod = \"grid\"\n[objectives]\nmax_cord_tension_crown_N = \"min\"\n",
    )
    .unwrap();
    let plain = tmp.path().join("plain");
    common::sweep_ok(&file, &plain);
    let rows = common::csv_file(&plain.join("results.csv"));
    assert_eq!(rows.len(), 2);
    for r in &rows {
        assert_eq!(r["status"], "ok");
        for z in ["crown", "sidewall", "bead"] {
            assert_eq!(r[&format!("cord_safety_factor_{z}")], "", "{z}");
            assert!(
                r[&format!("max_cord_tension_{z}_N")]
                    .parse::<f64>()
                    .unwrap()
                    > 0.0
            );
        }
    }
    // and a sweep that asks for a factor no design can have is refused
    let text = std::fs::read_to_string(&file).unwrap().replace(
        "max_cord_tension_crown_N = \"min\"",
        "cord_safety_factor_crown = \"max\"",
    );
    std::fs::write(&file, text).unwrap();
    common::run_fails(
        &[
            "sweep",
            file.to_str().unwrap(),
            "--out",
            tmp.path().join("x").to_str().unwrap(),
        ],
        "objectives.cord_safety_factor_crown: tire cooper-8.00-14 gives no plies.breaking_strength",
    );
}
