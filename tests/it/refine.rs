//! The two kinematics side by side: `tiresweep refine` (the linear front
//! re-solved in the nonlinear mode) and `curve --compare`.

use crate::common;
use common::{coarse_tire, csv_file as table, run_fails, run_ok, sweep_ok};
use std::collections::BTreeMap;
use std::path::Path;

/// A small linear sweep of the coarse cooper tire: 4 crown angles x 2
/// pressures, two objectives, a load floor.
fn finished_sweep(dir: &Path) -> std::path::PathBuf {
    let tire = coarse_tire(dir);
    let file = dir.join("s.toml");
    std::fs::write(
        &file,
        format!(
            "tire = {:?}\n[load]\ndeflection = \"0.8 in\"\n[axes]\n\"plies.crown_angle\" = {{ from = \"32 deg\", to = \"44 deg\", steps = 4 }}\n\"inflation.pressure\" = [\"20 psi\", \"28 psi\"]\n[objectives]\nmax_cord_tension_crown_N = \"min\"\nload_N = \"max\"\n[constraints]\nload_N = {{ min = 2000.0 }}\n",
            tire.to_str().unwrap()
        ),
    )
    .unwrap();
    let out = dir.join("o");
    sweep_ok(&file, &out);
    out
}

fn num(r: &BTreeMap<String, String>, k: &str) -> f64 {
    r[k].parse().unwrap_or_else(|_| panic!("{k}: {:?}", r[k]))
}

fn refine(dir: &Path, extra: &[&str]) -> std::process::Output {
    let mut a = vec!["refine", dir.to_str().unwrap()];
    a.extend_from_slice(extra);
    run_ok(&a, &[])
}

#[test]
fn the_refined_front_is_the_nonlinear_front_of_the_candidates() {
    let d = tempfile::tempdir().unwrap();
    let out = finished_sweep(d.path());
    refine(&out, &["--margin", "1"]);
    let rows = table(&out.join("pareto-nonlinear.csv"));
    // margin 1: every feasible design of the linear sweep is a candidate
    let linear = table(&out.join("pareto.csv"));
    let results = table(&out.join("results.csv"));
    let feasible = results
        .iter()
        .filter(|r| r["status"] == "ok" && num(r, "load_N") >= 2000.0)
        .count();
    assert_eq!(rows.len(), feasible);
    // every linear front design is there with its linear rank
    for l in &linear {
        let r = rows
            .iter()
            .find(|r| r["design_id"] == l["design_id"])
            .unwrap();
        assert_eq!(r["front_rank_linear"], l["front_rank"]);
        assert_eq!(num(r, "load_N_linear"), num(l, "load_N"));
    }
    // the nonlinear tangent carries less load (A10: 20-35 % at 0.5-1 in)
    for r in &rows {
        let ratio = num(r, "load_N_nonlinear") / num(r, "load_N_linear");
        assert!(
            ratio < 0.95 && ratio > 0.5,
            "design {}: {ratio}",
            r["design_id"]
        );
    }
    // front_rank marks exactly the non-dominated ok rows (brute force)
    let ok: Vec<&BTreeMap<String, String>> = rows.iter().filter(|r| r["status"] == "ok").collect();
    let dominated = |a: &BTreeMap<String, String>| {
        let (ta, la) = (
            num(a, "max_cord_tension_crown_N_nonlinear"),
            num(a, "load_N_nonlinear"),
        );
        ok.iter().any(|b| {
            let (tb, lb) = (
                num(b, "max_cord_tension_crown_N_nonlinear"),
                num(b, "load_N_nonlinear"),
            );
            tb <= ta && lb >= la && (tb < ta || lb > la)
        })
    };
    for r in &ok {
        assert_eq!(
            r["front_rank"].is_empty(),
            dominated(r),
            "design {}",
            r["design_id"]
        );
    }
    assert!(rows[0]["front_rank"] == "1");
}

/// A grid of the coarse cooper tire (8 crown angles x 5 pressures) with
/// `objectives` and `constraints` (sweep-file lines), swept in `kinematics`
/// into `dir/NAME`.
fn grid_sweep(
    dir: &Path,
    name: &str,
    kinematics: &str,
    objectives: &str,
    constraints: &str,
) -> std::path::PathBuf {
    let tire = dir.join(format!("tire-{kinematics}.toml"));
    let text = std::fs::read_to_string(coarse_tire(dir)).unwrap();
    std::fs::write(
        &tire,
        text.replace(
            "[model]\n",
            &format!("[model]\nkinematics = {kinematics:?}\n"),
        ),
    )
    .unwrap();
    let file = dir.join(format!("{name}.toml"));
    std::fs::write(
        &file,
        format!(
            "tire = {:?}\n[load]\ndeflection = \"0.8 in\"\n[axes]\n\"plies.crown_angle\" = {{ from = \"30 deg\", to = \"44 deg\", steps = 8 }}\n\"inflation.pressure\" = [\"16 psi\", \"20 psi\", \"24 psi\", \"28 psi\", \"32 psi\"]\n[objectives]\n{objectives}\n[constraints]\n{constraints}\n",
            tire.to_str().unwrap()
        ),
    )
    .unwrap();
    let out = dir.join(name);
    run_ok(
        &[
            "sweep",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--no-report",
        ],
        &[],
    );
    out
}

/// The ids of a front table's ranked rows.
fn front_ids(path: &Path) -> Vec<String> {
    let mut ids: Vec<String> = table(path)
        .into_iter()
        .filter(|r| !r["front_rank"].is_empty())
        .map(|r| r["design_id"].clone())
        .collect();
    ids.sort_by_key(|i| i.parse::<usize>().unwrap());
    ids
}

#[test]
fn the_refined_front_is_the_full_nonlinear_sweeps_front_across_a_constraint() {
    // a load floor that the linear front just clears: in the nonlinear mode
    // (loads 10-25 % lower) every design near the linear front falls below
    // it, and the nonlinear front is made of designs the margin never takes
    let d = tempfile::tempdir().unwrap();
    let objectives = "max_contact_pressure_Pa = \"min\"\nmax_cord_tension_crown_N = \"min\"";
    let floor = "load_N = { min = 3200.0 }";
    let linear = grid_sweep(d.path(), "linear", "linear", objectives, floor);
    let full = grid_sweep(d.path(), "full", "nonlinear", objectives, floor);
    refine(&linear, &[]);
    let truth = front_ids(&full.join("pareto.csv"));
    assert!(truth.len() >= 3, "{truth:?}");
    assert_eq!(front_ids(&linear.join("pareto-nonlinear.csv")), truth);
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(linear.join("refine/summary.json")).unwrap())
            .unwrap();
    // the margin's candidates alone were all infeasible: the shifts found it
    assert!(
        s["rounds"].as_u64().unwrap() >= 2 && s["added_by_shifts"].as_u64().unwrap() > 0,
        "{s}"
    );
    assert!(
        s["candidates"].as_u64().unwrap() < 40,
        "fewer designs than the full sweep: {s}"
    );
    let load = &s["shift_envelope"]["load_N"];
    assert!(
        load[0].as_f64().unwrap() < load[1].as_f64().unwrap() && load[1].as_f64().unwrap() < 1.0,
        "{s}"
    );
    assert!(
        s["guarantee"]
            .as_str()
            .unwrap()
            .starts_with("the front of a full nonlinear sweep")
    );
}

#[test]
fn the_refined_front_is_the_full_nonlinear_sweeps_front_with_three_objectives() {
    let d = tempfile::tempdir().unwrap();
    let objectives =
        "max_cord_tension_crown_N = \"min\"\nload_N = \"max\"\nmax_contact_pressure_Pa = \"min\"";
    let floor = "load_N = { min = 2000.0 }";
    let linear = grid_sweep(d.path(), "linear", "linear", objectives, floor);
    let full = grid_sweep(d.path(), "full", "nonlinear", objectives, floor);
    refine(&linear, &[]);
    assert_eq!(
        front_ids(&linear.join("pareto-nonlinear.csv")),
        front_ids(&full.join("pareto.csv"))
    );
}

#[test]
fn a_refined_row_is_the_nonlinear_load_of_that_design() {
    let d = tempfile::tempdir().unwrap();
    let out = finished_sweep(d.path());
    refine(&out, &[]);
    let rows = table(&out.join("pareto-nonlinear.csv"));
    let r = &rows[0];
    let id = &r["design_id"];
    let tire = d.path().join("design.toml");
    run_ok(
        &[
            "design",
            out.to_str().unwrap(),
            "--id",
            id,
            "--export",
            tire.to_str().unwrap(),
        ],
        &[],
    );
    let load = run_ok(
        &[
            "load",
            "--tire",
            tire.to_str().unwrap(),
            "--deflection",
            "0.8 in",
            "--set",
            "model.kinematics=\"nonlinear\"",
            "--format",
            "json",
        ],
        &[],
    );
    let v: serde_json::Value = serde_json::from_slice(&load.stdout).unwrap();
    let f = v["load_N"].as_f64().unwrap();
    assert!(
        (f / num(r, "load_N_nonlinear") - 1.0).abs() < 1e-12,
        "{f} vs {}",
        r["load_N_nonlinear"]
    );
}

#[test]
fn shards_and_a_killed_run_give_the_unsharded_refinement() {
    let d = tempfile::tempdir().unwrap();
    let out = finished_sweep(d.path());
    refine(&out, &["--margin", "0.2"]);
    let whole = std::fs::read_to_string(out.join("pareto-nonlinear.csv")).unwrap();
    // again in two shards, the second one killed mid-line
    refine(&out, &["--margin", "0.2", "--force", "--shard", "0/2"]);
    assert!(!out.join("pareto-nonlinear.csv").exists());
    refine(&out, &["--margin", "0.2", "--shard", "1/2"]);
    let shard = out.join("refine/shard-1-of-2/results.csv");
    let text = std::fs::read_to_string(&shard).unwrap();
    let cut = text.trim_end().rfind('\n').unwrap() + 10;
    std::fs::write(&shard, &text[..cut]).unwrap();
    // the gathering run solves the lost design again and writes the front
    let g = refine(&out, &["--margin", "0.2"]);
    assert!(
        String::from_utf8_lossy(&g.stderr).contains("1 of"),
        "{}",
        String::from_utf8_lossy(&g.stderr)
    );
    assert_eq!(
        std::fs::read_to_string(out.join("pareto-nonlinear.csv")).unwrap(),
        whole
    );
}

#[test]
fn refine_errors_name_the_flag_and_touch_nothing() {
    let d = tempfile::tempdir().unwrap();
    let out = finished_sweep(d.path());
    let o = out.to_str().unwrap();
    run_fails(
        &["refine", o, "--margin", "2"],
        "--margin: 2 is outside the plausible range [0, 1]",
    );
    run_fails(
        &["refine", o, "--margin", "wide"],
        "--margin: expected a fraction",
    );
    refine(&out, &["--margin", "0.1"]);
    let before = std::fs::read(out.join("pareto-nonlinear.csv")).unwrap();
    run_fails(
        &["refine", o, "--margin", "0.3"],
        "pass the same --margin, or --force",
    );
    assert_eq!(
        std::fs::read(out.join("pareto-nonlinear.csv")).unwrap(),
        before
    );
    run_fails(
        &["refine", d.path().to_str().unwrap()],
        "not a sweep output directory",
    );
    // an unfinished sweep (no summary.json yet) is not refined
    std::fs::remove_file(out.join("summary.json")).unwrap();
    run_fails(&["refine", o], "the sweep has not finished");
}

#[test]
fn curve_compare_holds_both_modes_and_the_linear_one_unchanged() {
    let d = tempfile::tempdir().unwrap();
    let tire = coarse_tire(d.path());
    let csv = |name: &str| d.path().join(name).to_str().unwrap().to_string();
    let args = |out: &str, plot: &str| {
        vec![
            "curve".to_string(),
            "--tire".into(),
            tire.to_str().unwrap().into(),
            "--from".into(),
            "0.05 in".into(),
            "--to".into(),
            "1 in".into(),
            "--steps".into(),
            "3".into(),
            "--out".into(),
            out.into(),
            "--plot".into(),
            plot.into(),
        ]
    };
    let plain = args(&csv("a.csv"), &csv("a.svg"));
    run_ok(&plain.iter().map(String::as_str).collect::<Vec<_>>(), &[]);
    let mut both = args(&csv("b.csv"), &csv("b.svg"));
    both.push("--compare".into());
    run_ok(&both.iter().map(String::as_str).collect::<Vec<_>>(), &[]);
    let a = table(Path::new(&csv("a.csv")));
    let b = table(Path::new(&csv("b.csv")));
    assert_eq!(b.len(), 2 * a.len());
    // the tire's own (linear) curve first, exactly as without --compare
    assert_eq!(&b[..a.len()], &a[..]);
    assert!(a.iter().all(|r| r["kinematics"] == "linear"));
    for (l, n) in a.iter().zip(&b[a.len()..]) {
        assert_eq!(n["kinematics"], "nonlinear");
        assert_eq!(l["deflection_m"], n["deflection_m"]);
    }
    let ratio = |i: usize| num(&b[a.len() + i], "load_N") / num(&a[i], "load_N");
    // A10.4: the modes agree at small deflection; at 1 in the nonlinear
    // load is well below the tangent's
    assert!((ratio(0) - 1.0).abs() < 0.02, "{}", ratio(0));
    assert!(ratio(2) < 0.9, "{}", ratio(2));
}

/// Off a terminal (a log, CI) a sweep and a refine still report progress,
/// a line per interval (`TIRESWEEP_PROGRESS_SECONDS`; 0: every design but
/// the last), with the counts and a time left.
#[test]
fn sweep_and_refine_log_progress_off_a_terminal() {
    let d = tempfile::tempdir().unwrap();
    let file = crate::sweep::fixture(d.path(), crate::sweep::GRID);
    let out = d.path().join("o");
    let every = [("TIRESWEEP_PROGRESS_SECONDS", "0")];
    let o = run_ok(
        &[
            "sweep",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &every,
    );
    let err = String::from_utf8_lossy(&o.stderr);
    let lines: Vec<&str> = err
        .lines()
        .filter(|l| l.starts_with("progress: "))
        .collect();
    assert_eq!(lines.len(), 11, "{err}");
    assert!(
        lines[0].starts_with("progress: 1 of 12 designs (8 %), "),
        "{err}"
    );
    assert!(lines[10].contains("11 of 12 designs") && lines[10].ends_with(" s left"));
    let o = run_ok(&["refine", out.to_str().unwrap(), "--margin", "1"], &every);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("progress: 1 of "), "{err}");
    // the default interval (10 s) says nothing in a run this short
    let o = run_ok(
        &[
            "sweep",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--force",
        ],
        &[],
    );
    assert!(!String::from_utf8_lossy(&o.stderr).contains("progress: "));
}
