//! Sweep output folders: refusals that leave them as they were, the front
//! and summary reproduced from a results table, constraints, reruns, and the
//! kinematics as an axis.

use super::sweep::{GRID, fixture, rows};
use crate::common;
use common::{run_env as tiresweep, run_fails, run_ok};
use std::path::{Path, PathBuf};

/// Every file under `dir`, path and bytes (to assert "left as it was").
/// The sweep file `sweep` with one pressure changed: another sweep, beside it.
fn other_sweep(sweep: &Path) -> PathBuf {
    let other = sweep.with_file_name("other.toml");
    let text = std::fs::read_to_string(sweep).unwrap();
    std::fs::write(&other, text.replace("\"28 psi\"", "\"30 psi\"")).unwrap();
    other
}

/// `args` fail with `needle` (exit 2) and leave every file under `dir` as it was.
fn refused_untouched(dir: &Path, args: &[&str], needle: &str) {
    let before = snapshot(dir);
    run_fails(args, needle);
    assert_eq!(snapshot(dir), before, "{args:?} changed {}", dir.display());
}

fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = vec![];
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push((p.clone(), std::fs::read(&p).unwrap()));
            }
        }
    }
    out.sort();
    out
}

#[test]
fn resume_and_merge_refuse_an_edited_tire() {
    let d = tempfile::tempdir().unwrap();
    let sweep = fixture(d.path(), GRID);
    let s = sweep.to_str().unwrap();
    let sh = d.path().join("sh");
    for i in 0..2 {
        let shard = format!("{i}/2");
        run_ok(
            &["sweep", s, "--out", sh.to_str().unwrap(), "--shard", &shard],
            &[],
        );
    }
    let (s0, s1) = (sh.join("shard-0-of-2"), sh.join("shard-1-of-2"));
    let hash = std::fs::read_to_string(s0.join("tire.hash")).unwrap();
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(s0.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["tire_hash"].as_str().unwrap(), hash.trim());
    // the sweep file is unchanged; the tire file it names is edited
    let tire = d.path().join("coarse.toml");
    let text = std::fs::read_to_string(&tire).unwrap();
    let line = text
        .lines()
        .find(|l| l.trim_start().starts_with("shear_modulus"))
        .unwrap();
    std::fs::write(&tire, text.replacen(line, "shear_modulus = \"1.1 MPa\"", 1)).unwrap();
    refused_untouched(
        &sh,
        &[
            "sweep",
            s,
            "--out",
            sh.to_str().unwrap(),
            "--shard",
            "0/2",
            "--resume",
        ],
        "differs from the one",
    );
    // merge reads the shards' copies of the tire they ran: the edit of the
    // original does not matter to it
    let merged = d.path().join("merged");
    let merge = [
        "merge",
        s0.to_str().unwrap(),
        s1.to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ];
    run_ok(&merge, &[]);
    assert_eq!(
        std::fs::read_to_string(merged.join("tire.toml")).unwrap(),
        text
    );
    std::fs::remove_dir_all(&merged).unwrap();
    // a shard run again with the edited tire was computed with another one
    run_ok(
        &[
            "sweep",
            s,
            "--out",
            sh.to_str().unwrap(),
            "--shard",
            "1/2",
            "--force",
        ],
        &[],
    );
    run_fails(&merge, "computed with another tire");
    assert!(!merged.exists());
    // restored and run again, both go through
    std::fs::write(&tire, &text).unwrap();
    run_ok(
        &[
            "sweep",
            s,
            "--out",
            sh.to_str().unwrap(),
            "--shard",
            "1/2",
            "--force",
        ],
        &[],
    );
    run_ok(&merge, &[]);
}

#[test]
fn refused_sweeps_leave_the_output_as_it_was() {
    let d = tempfile::tempdir().unwrap();
    let sweep = fixture(d.path(), GRID);
    let s = sweep.to_str().unwrap();
    // an absurd thread count: refused before the directory is made
    let fresh = d.path().join("fresh");
    for t in ["100000", "0", "-1"] {
        run_fails(
            &["sweep", s, "--out", fresh.to_str().unwrap(), "--threads", t],
            &format!("--threads: {t} is outside the plausible range [1, 1024]"),
        );
    }
    assert!(!fresh.exists());
    // a header-only results.csv holds nothing: the next run goes ahead
    let full = d.path().join("full");
    run_ok(&["sweep", s, "--out", full.to_str().unwrap()], &[]);
    let header = std::fs::read_to_string(full.join("results.csv"))
        .unwrap()
        .lines()
        .next()
        .unwrap()
        .to_string();
    std::fs::create_dir_all(&fresh).unwrap();
    std::fs::write(fresh.join("results.csv"), format!("{header}\n")).unwrap();
    run_ok(&["sweep", s, "--out", fresh.to_str().unwrap()], &[]);
    assert_eq!(
        rows(&fresh.join("results.csv")),
        rows(&full.join("results.csv"))
    );
    // --resume on a foreign table with a partial line: refused, nothing cut
    let foreign = d.path().join("foreign");
    std::fs::create_dir_all(&foreign).unwrap();
    for f in ["sweep.toml", "tire.hash"] {
        std::fs::copy(full.join(f), foreign.join(f)).unwrap();
    }
    std::fs::write(
        foreign.join("results.csv"),
        "design_id,x,status\n0,1,ok\n1,2",
    )
    .unwrap();
    refused_untouched(
        &foreign,
        &["sweep", s, "--out", foreign.to_str().unwrap(), "--resume"],
        "its columns differ from this sweep's",
    );
    // a full output of another sweep is refused without --force, untouched
    let other = other_sweep(&sweep);
    refused_untouched(
        &full,
        &[
            "sweep",
            other.to_str().unwrap(),
            "--out",
            full.to_str().unwrap(),
        ],
        "was made by a different sweep file (its sweep.toml differs): choose another --out, or pass --force",
    );
}

#[test]
fn merge_that_fails_on_its_plot_replaces_nothing() {
    let d = tempfile::tempdir().unwrap();
    let sweep = fixture(d.path(), GRID);
    let s = sweep.to_str().unwrap();
    let sh = d.path().join("sh");
    for i in 0..2 {
        let shard = format!("{i}/2");
        run_ok(
            &["sweep", s, "--out", sh.to_str().unwrap(), "--shard", &shard],
            &[],
        );
    }
    let merged = d.path().join("merged");
    std::fs::create_dir_all(merged.join("pareto.svg")).unwrap();
    std::fs::write(merged.join("results.csv"), "an older table\n").unwrap();
    let before = snapshot(&merged);
    let dirs = [sh.join("shard-0-of-2"), sh.join("shard-1-of-2")];
    let out = merged.to_str().unwrap();
    run_fails(
        &[
            "merge",
            dirs[0].to_str().unwrap(),
            dirs[1].to_str().unwrap(),
            "--out",
            out,
        ],
        "pareto.svg: is a directory",
    );
    assert_eq!(snapshot(&merged), before);
    // done right, the merged summary carries the shards' figures
    std::fs::remove_dir(merged.join("pareto.svg")).unwrap();
    run_ok(
        &[
            "merge",
            dirs[0].to_str().unwrap(),
            dirs[1].to_str().unwrap(),
            "--out",
            out,
        ],
        &[],
    );
    let json = |p: &Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(p.join("summary.json")).unwrap()).unwrap()
    };
    let (a, b, m) = (json(&dirs[0]), json(&dirs[1]), json(&merged));
    let sum = a["seconds"].as_f64().unwrap() + b["seconds"].as_f64().unwrap();
    assert!(sum > 0.0);
    assert_eq!(m["seconds"].as_f64().unwrap(), sum);
    let max = a["threads"]
        .as_u64()
        .unwrap()
        .max(b["threads"].as_u64().unwrap());
    assert!(max >= 1);
    assert_eq!(m["threads"].as_u64().unwrap(), max);
    assert_eq!(m["designs_total"], 12);
}

#[test]
fn sweep_level_values_are_checked_up_front() {
    let d = tempfile::tempdir().unwrap();
    let sweep = fixture(d.path(), GRID);
    let text = std::fs::read_to_string(&sweep).unwrap();
    let out = d.path().join("out");
    let case = |from: &str, to: &str, needle: &str| {
        assert!(text.contains(from), "{from}");
        let p = d.path().join("case.toml");
        std::fs::write(&p, text.replacen(from, to, 1)).unwrap();
        run_fails(
            &["sweep", p.to_str().unwrap(), "--out", out.to_str().unwrap()],
            needle,
        );
        assert!(!out.exists());
    };
    case(
        "deflection = \"1.0 in\"",
        "deflection = \"inf in\"",
        "load.deflection: \"inf in\" is not a finite number",
    );
    case(
        "deflection = \"1.0 in\"",
        "deflection = \"1e6 in\"",
        "load.deflection: 1e6 in is outside the plausible range [0.003937, 98.425] in",
    );
    case(
        "deflection = \"1.0 in\"",
        "load = \"-5 lbf\"",
        "load.load: -5 lbf is outside the plausible range [0.22481, 2248100] lbf",
    );
    case(
        "load_N = \"max\"",
        "load_N = \"max\"\n[constraints]\nload_N = { min = nan }",
        "constraints.load_N.min: NaN is not a finite number",
    );
    case(
        "load_N = \"max\"",
        "load_N = \"max\"\n[constraints]\nload_N = { min = 3000.0, max = 2000.0 }",
        "constraints.load_N: min 3000 is above max 2000",
    );
    // 2^64 grid designs: no wrap to zero
    case(
        "\"plies.count\" = [4, 6]\n\"inflation.pressure\" = [\"20 psi\", \"28 psi\"]",
        "\"rubber.shear_modulus\" = { from = \"0.5 MPa\", to = \"2 MPa\", steps = 4294967296 }\n\"tread.modulus\" = { from = \"2 MPa\", to = \"5 MPa\", steps = 4294967296 }",
        "[axes]: the grid (3 x 4294967296 x 4294967296 points) has more than 100000000 designs",
    );
    let sampling = "[sampling]\nmethod = \"grid\"";
    case(
        sampling,
        "[sampling]\nmethod = \"lhs\"\nsamples = 1099511627776",
        "sampling.samples: 1099511627776 is outside the plausible range [1, 100000000]",
    );
    case(
        sampling,
        "[sampling]\nmethod = \"lhs\"\nsamples = 100000000",
        "sampling.samples: an LHS plan of 100000000 samples on 3 axes needs 3.0 GiB",
    );
    case(
        sampling,
        "[sampling]\nmethod = \"sobol\"\nsamples = 65537",
        "sampling.samples: sobol keeps designs distinct up to 65536 samples",
    );
    // sobol_burley's seed is 32 bits: 2^32 + 1 would silently be seed 1
    case(
        sampling,
        "[sampling]\nmethod = \"sobol\"\nsamples = 8\nseed = 4294967297",
        "sampling.seed: a sobol or saltelli plan takes a seed in [0, 4294967295], got 4294967297",
    );
}

#[test]
fn pareto_counts_the_rows_whose_objective_is_not_a_number() {
    let d = tempfile::tempdir().unwrap();
    let r = d.path().join("results.csv");
    std::fs::write(
        &r,
        "design_id,a,b,status\n0,1,2,ok\n1,nan,1,ok\n2,,0,ok\n3,2,1,ok\n4,0,0,failed\n",
    )
    .unwrap();
    let out = tiresweep(
        &[
            "pareto",
            r.to_str().unwrap(),
            "--objective",
            "a=min",
            "--objective",
            "b=min",
        ],
        &[],
    );
    assert_eq!(out.status.code(), Some(0));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("pareto: 2 of 4 ok rows left out: an objective is not a number"),
        "{err}"
    );
    let printed: Vec<String> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(String::from)
        .collect();
    // (1, 2) and (2, 1): normalised (0, 1) and (1, 0), equally far from the
    // ideal; both ends of a front of two, crowding distance infinite
    assert_eq!(
        printed,
        [
            "design_id,a,b,status,front_rank,crowding_distance",
            "0,1,2,ok,1,inf",
            "3,2,1,ok,1,inf"
        ]
    );
    // an output file in a missing folder: named, nothing written
    run_fails(
        &[
            "pareto",
            r.to_str().unwrap(),
            "--objective",
            "a=min",
            "--out",
            d.path().join("nodir/p.csv").to_str().unwrap(),
        ],
        "the folder",
    );
    assert!(!d.path().join("nodir").exists());
}

#[test]
fn a_panic_in_one_design_stays_in_its_row() {
    let d = tempfile::tempdir().unwrap();
    let sweep = fixture(d.path(), GRID);
    let text = std::fs::read_to_string(&sweep).unwrap().replacen(
        "\"plies.count\" = [4, 6]",
        "\"model.harmonics\" = [10, 4611686018427387904]",
        1,
    );
    std::fs::write(&sweep, text).unwrap();
    let out_dir = d.path().join("out");
    let out = tiresweep(
        &[
            "sweep",
            sweep.to_str().unwrap(),
            "--out",
            out_dir.to_str().unwrap(),
        ],
        &[],
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    if out.status.code() == Some(2) {
        // a range on the key refuses the value up front: just as good
        assert!(err.contains("model.harmonics"), "{err}");
        return;
    }
    assert_eq!(out.status.code(), Some(0), "{err}");
    let t = std::fs::read_to_string(out_dir.join("results.csv")).unwrap();
    let col = t
        .lines()
        .next()
        .unwrap()
        .split(',')
        .position(|c| c == "model.harmonics")
        .unwrap();
    let (mut good, mut caught) = (0, 0);
    for l in t.lines().skip(1) {
        let f: Vec<&str> = l.split(',').collect();
        if f[col] == "10" {
            assert!(l.ends_with(",ok"), "{l}");
            good += 1;
        } else {
            assert!(
                f.last()
                    .unwrap()
                    .contains("internal error (panic) in this design"),
                "{l}"
            );
            caught += 1;
        }
    }
    assert_eq!((good, caught), (6, 6));
}

/// A coarse sweep of 5 x 2 x 2 = 20 designs where some designs fail (26 deg:
/// no netting shape reaches the bead) and each constraint, written as a unit
/// string, removes some of the rest.
fn constrained_fixture(dir: &Path) -> PathBuf {
    common::coarse_tire(dir);
    let sweep = format!(
        r#"
tire = "{}"
[load]
deflection = "1.0 in"
[axes]
"plies.crown_angle" = {{ from = "26 deg", to = "40 deg", steps = 5 }}
"plies.count" = [4, 6]
"inflation.pressure" = ["20 psi", "28 psi"]
[objectives]
max_cord_tension_crown_N = "min"
load_N = "max"
max_contact_pressure_Pa = "min"
[constraints]
load_N = {{ min = "1200 lbf" }}
max_contact_pressure_Pa = {{ max = "80 psi" }}
"#,
        dir.join("coarse.toml").display()
    );
    let path = dir.join("constrained.toml");
    std::fs::write(&path, sweep).unwrap();
    path
}

#[test]
fn pareto_reproduces_the_sweeps_front_and_summary_from_its_results() {
    let d = tempfile::tempdir().unwrap();
    let sweep = constrained_fixture(d.path());
    let out = d.path().join("o");
    let done = common::sweep_ok(&sweep, &out);
    let results = out.join("results.csv");
    let r = results.to_str().unwrap();
    let objectives = [
        "--objective",
        "max_cord_tension_crown_N=min",
        "--objective",
        "load_N=max",
        "--objective",
        "max_contact_pressure_Pa=min",
    ];
    // the same bounds in other units and forms: the same front, byte for byte
    for cons in [
        ["load_N=1200 lbf:", "max_contact_pressure_Pa=:80 psi"],
        [
            "load_N=\"1200 lbf\":",
            "max_contact_pressure_Pa=:\"551.58 kPa\"",
        ],
        [
            "load_N=5337.865938312:",
            "max_contact_pressure_Pa=:551580.5834534",
        ],
    ] {
        let mut args = vec!["pareto", r];
        args.extend(objectives);
        for c in cons {
            args.extend(["--constraint", c]);
        }
        let p = run_ok(&args, &[]);
        assert_eq!(
            String::from_utf8_lossy(&p.stdout),
            std::fs::read_to_string(out.join("pareto.csv")).unwrap(),
            "{cons:?}"
        );
    }
    // the summary by the definitions, from the table in memory
    let rows = common::csv_file(&results);
    let num = |r: &std::collections::BTreeMap<String, String>, c: &str| -> f64 {
        r[c].parse().unwrap_or(f64::NAN)
    };
    let ok: Vec<_> = rows.iter().filter(|r| r["status"] == "ok").collect();
    let failed = rows.len() - ok.len();
    assert!(failed > 0 && !ok.is_empty());
    type Row = std::collections::BTreeMap<String, String>;
    let load_ok = |r: &Row| num(r, "load_N") >= 5337.865938312;
    let pressure_ok = |r: &Row| num(r, "max_contact_pressure_Pa") <= 551_580.583_453_4;
    let low = ok.iter().filter(|r| !load_ok(r)).count();
    let high = ok.iter().filter(|r| !pressure_ok(r)).count();
    let feasible: Vec<_> = ok.iter().filter(|r| load_ok(r) && pressure_ok(r)).collect();
    assert!(low > 0 && high > 0 && !feasible.is_empty());
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(v["constraint_removed"]["load_N"], low);
    assert_eq!(v["constraint_removed"]["max_contact_pressure_Pa"], high);
    assert_eq!(v["constraint_removed_any"], ok.len() - feasible.len());
    // every failure here is the netting shape: one reason, its numbers as #
    let f = v["failures"].as_array().unwrap();
    assert_eq!(f.len(), 1, "{f:?}");
    assert_eq!(f[0]["count"], failed);
    let reason = f[0]["reason"].as_str().unwrap();
    assert!(
        reason.starts_with(
            "carcass: no netting shape reaches the bead: carcass.bead_half_width = # m"
        ),
        "{reason}"
    );
    assert!(!reason.chars().any(|c| c.is_ascii_digit()), "{reason}");
    let first = rows.iter().find(|r| r["status"] != "ok").unwrap();
    assert_eq!(f[0]["first_design_id"].to_string(), first["design_id"]);
    // best per objective over the feasible designs
    for (obj, min) in [
        ("max_cord_tension_crown_N", true),
        ("load_N", false),
        ("max_contact_pressure_Pa", true),
    ] {
        let best = feasible
            .iter()
            .min_by(|a, b| {
                let (x, y) = (num(a, obj), num(b, obj));
                if min {
                    x.total_cmp(&y)
                } else {
                    y.total_cmp(&x)
                }
            })
            .unwrap();
        assert_eq!(v["best"][obj]["design_id"].to_string(), best["design_id"]);
        assert_eq!(v["best"][obj]["value"].as_f64().unwrap(), num(best, obj));
    }
    // the end of sweep says the same
    let err = String::from_utf8_lossy(&done.stderr);
    assert!(
        err.contains(&format!(
            "removed by constraints: {} designs (by each: load_N {low}, max_contact_pressure_Pa {high})",
            ok.len() - feasible.len()
        )),
        "{err}"
    );
    assert!(
        err.contains(&format!("failed: {failed} designs, by reason")),
        "{err}"
    );
    let rank1 = v["front_rank_1_design_id"].to_string();
    assert!(err.contains(&format!(
        "front_rank 1 (nearest the ideal point): design {rank1}"
    )));
    // front_rank by its definition: each objective scaled to [0, 1] over the
    // front (0 best), Euclidean distance to 0, rank 1 nearest
    let front = common::csv_file(&out.join("pareto.csv"));
    assert!(front.len() >= 3);
    let objs = [
        ("max_cord_tension_crown_N", 1.0),
        ("load_N", -1.0),
        ("max_contact_pressure_Pa", 1.0),
    ];
    let scaled: Vec<Vec<f64>> = front
        .iter()
        .map(|r| objs.iter().map(|(o, s)| s * num(r, o)).collect())
        .collect();
    let dist: Vec<f64> = scaled
        .iter()
        .map(|p| {
            (0..3)
                .map(|k| {
                    let lo = scaled.iter().map(|q| q[k]).fold(f64::INFINITY, f64::min);
                    let hi = scaled
                        .iter()
                        .map(|q| q[k])
                        .fold(f64::NEG_INFINITY, f64::max);
                    ((p[k] - lo) / (hi - lo)).powi(2)
                })
                .sum::<f64>()
                .sqrt()
        })
        .collect();
    for (r, d) in front.iter().zip(&dist) {
        let nearer = dist.iter().filter(|e| *e < d).count();
        assert_eq!(
            r["front_rank"],
            (nearer + 1).to_string(),
            "{}",
            r["design_id"]
        );
    }
    assert!(
        front
            .iter()
            .any(|r| r["design_id"] == rank1 && r["front_rank"] == "1")
    );
}

#[test]
fn constraint_bounds_of_the_wrong_dimension_or_column_are_named() {
    let d = tempfile::tempdir().unwrap();
    let sweep = constrained_fixture(d.path());
    let text = std::fs::read_to_string(&sweep).unwrap();
    // in the sweep file: refused before any design runs
    std::fs::write(&sweep, text.replace("\"1200 lbf\"", "\"1200 psi\"")).unwrap();
    let out = d.path().join("o");
    run_fails(
        &[
            "sweep",
            sweep.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        "constraints.load_N.min: \"1200 psi\" is not a force",
    );
    assert!(!out.exists());
    std::fs::write(&sweep, &text).unwrap();
    common::sweep_ok(&sweep, &out);
    let r = out.join("results.csv");
    let pareto = |c: &str, needle: &str| {
        run_fails(
            &[
                "pareto",
                r.to_str().unwrap(),
                "--objective",
                "load_N=max",
                "--constraint",
                c,
            ],
            needle,
        )
    };
    pareto(
        "deflection_m=:0.9 psi",
        "--constraint deflection_m: MAX: \"0.9 psi\" is not a length",
    );
    pareto(
        "lod_N=1:",
        "--constraint: \"lod_N\" is not a column; columns are: design_id, plies.crown_angle",
    );
    pareto("load_N=1", "--constraint: expected NAME=MIN:MAX");
    pareto("load_N=:", "--constraint load_N: give MIN, MAX or both");
    pareto("load_N=9:1", "--constraint load_N: min 9 is above max 1");
    pareto("load_N=inf:", "is not a finite number");
    // an axis column takes its key's unit: 34 deg and up
    let p = run_ok(
        &[
            "pareto",
            r.to_str().unwrap(),
            "--objective",
            "load_N=max",
            "--constraint",
            "plies.crown_angle=34 deg:",
        ],
        &[],
    );
    let rows = String::from_utf8_lossy(&p.stdout).to_string();
    let front = common::csv_rows(&rows);
    assert!(!front.is_empty());
    assert!(
        front
            .iter()
            .all(|r| r["plies.crown_angle"].parse::<f64>().unwrap() >= 34f64.to_radians() - 1e-12)
    );
}

#[test]
fn rerunning_a_sweep_explains_itself() {
    let d = tempfile::tempdir().unwrap();
    let sweep = fixture(d.path(), GRID);
    let s = sweep.to_str().unwrap();
    let out = d.path().join("o");
    let o = out.to_str().unwrap();
    common::sweep_ok(&sweep, &out);
    // the same sweep, complete: said, exit 0, nothing touched
    let before = snapshot(&out);
    let again = tiresweep(&["sweep", s, "--out", o], &[]);
    assert_eq!(again.status.code(), Some(0));
    let err = String::from_utf8_lossy(&again.stderr);
    assert!(
        err.contains(&format!(
            "nothing to do: 12 designs already in {o}; use --resume to recompute its front and summary, or --force to start again"
        )),
        "{err}"
    );
    assert_eq!(snapshot(&out), before);
    // incomplete (the last 5 rows gone): use --resume, nothing touched
    let cut = d.path().join("cut");
    std::fs::create_dir(&cut).unwrap();
    for f in ["sweep.toml", "tire.hash"] {
        std::fs::copy(out.join(f), cut.join(f)).unwrap();
    }
    let text = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    std::fs::write(cut.join("results.csv"), lines[..8].join("\n") + "\n").unwrap();
    refused_untouched(
        &cut,
        &["sweep", s, "--out", cut.to_str().unwrap()],
        "holds 7 of the 12 designs of this sweep: pass --resume to finish it, or --force to start again",
    );
    // all rows but no summary (stopped before the front was written)
    std::fs::write(cut.join("results.csv"), &text).unwrap();
    refused_untouched(
        &cut,
        &["sweep", s, "--out", cut.to_str().unwrap()],
        "holds all 12 designs of this sweep but no summary.json",
    );
    // --force replaces another sweep's results: the new sweep's files alone
    let other = other_sweep(&sweep);
    let fresh = d.path().join("fresh");
    common::sweep_ok(&other, &fresh);
    std::fs::write(out.join("sensitivity.csv"), "stale").unwrap();
    // a --force run refused on a flag replaces nothing
    refused_untouched(
        &out,
        &[
            "sweep",
            other.to_str().unwrap(),
            "--out",
            o,
            "--force",
            "--threads",
            "0",
        ],
        "--threads: 0 is outside the plausible range",
    );
    run_ok(
        &["sweep", other.to_str().unwrap(), "--out", o, "--force"],
        &[],
    );
    for f in ["results.csv", "pareto.csv", "sweep.toml", "tire.hash"] {
        assert_eq!(
            std::fs::read(out.join(f)).unwrap(),
            std::fs::read(fresh.join(f)).unwrap(),
            "{f}"
        );
    }
    assert!(!out.join("sensitivity.csv").exists());
    // --force and --resume contradict each other
    let both = tiresweep(&["sweep", s, "--out", o, "--force", "--resume"], &[]);
    assert_eq!(both.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&both.stderr).contains("cannot be used with"));
}

/// `model.kinematics` as a sweep axis: each design is solved in its own
/// mode (the last axis varies fastest: odd design ids are nonlinear),
/// summary.json says the kinematics vary by axis, and the nonlinear rows
/// carry less load at 1 in.
#[test]
fn kinematics_is_a_sweep_axis() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    common::coarse_tire(dir);
    let sweep = format!(
        r#"
tire = "{}"
[load]
deflection = "1.0 in"
[axes]
"inflation.pressure" = ["20 psi", "28 psi"]
"model.kinematics" = ["linear", "nonlinear"]
[sampling]
method = "grid"
[objectives]
load_N = "max"
"#,
        dir.join("coarse.toml").display()
    );
    let path = dir.join("sweep.toml");
    std::fs::write(&path, sweep).unwrap();
    let out = dir.join("out");
    common::sweep_ok(&path, &out);
    let mut rd = csv::Reader::from_path(out.join("results.csv")).unwrap();
    let head = rd.headers().unwrap().clone();
    let col = |name: &str| head.iter().position(|h| h == name).unwrap();
    let (lc, ic, sc) = (col("load_N"), col("design_id"), col("status"));
    assert!(head.iter().any(|h| h == "model.kinematics"));
    let rows: Vec<csv::StringRecord> = rd.records().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), 4);
    let kc = col("model.kinematics");
    let load = |id: &str| -> f64 {
        let r = rows.iter().find(|r| &r[ic] == id).unwrap();
        assert_eq!(&r[sc], "ok");
        r[lc].parse().unwrap()
    };
    // the switch is written as the sweep file gives it
    let modes: Vec<&str> = rows.iter().map(|r| &r[kc]).collect();
    assert_eq!(modes, ["linear", "nonlinear", "linear", "nonlinear"]);
    for (lin, nl) in [("0", "1"), ("2", "3")] {
        let ratio = load(nl) / load(lin);
        assert!(
            (0.65..0.85).contains(&ratio),
            "designs {lin}, {nl}: {ratio}"
        );
    }
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["kinematics"], "by axis");
}

/// A folder written before the canonical tire hash holds the hash of the
/// tire's `Debug` text: it still resumes, its designs still export, and a
/// really different tire is still refused.
#[test]
fn folders_with_the_legacy_tire_hash_still_resume_and_export() {
    let d = tempfile::tempdir().unwrap();
    let sweep = fixture(d.path(), GRID);
    let out = d.path().join("out");
    super::sweep::sweep_into(&sweep, &out, &[]);
    let tire =
        tiresweep::model::tire::Tire::load(d.path().join("coarse.toml").to_str().unwrap()).unwrap();
    let now = std::fs::read_to_string(out.join("tire.hash")).unwrap();
    assert_eq!(now.trim(), tire.hash());
    std::fs::write(out.join("tire.hash"), format!("{}\n", tire.legacy_hash())).unwrap();
    let before = rows(&out.join("results.csv"));
    // a resume after the kill of its last rows recomputes only those
    let text = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let kept: Vec<&str> = text.lines().take(8).collect();
    std::fs::write(out.join("results.csv"), kept.join("\n") + "\n").unwrap();
    std::fs::remove_file(out.join("summary.json")).unwrap();
    super::sweep::sweep_into(&sweep, &out, &["--resume"]);
    assert_eq!(rows(&out.join("results.csv")), before);
    // design --export trusts the legacy hash as well
    std::fs::write(out.join("tire.hash"), format!("{}\n", tire.legacy_hash())).unwrap();
    let exported = d.path().join("design-3.toml");
    common::run_ok(
        &[
            "design",
            out.to_str().unwrap(),
            "--id",
            "3",
            "--export",
            exported.to_str().unwrap(),
        ],
        &[],
    );
    assert!(exported.is_file());
    // neither hash of this tire: refused, naming the tire hash
    std::fs::write(out.join("tire.hash"), "0123456789abcdef\n").unwrap();
    common::run_fails(
        &[
            "sweep",
            sweep.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--resume",
        ],
        "tire hash",
    );
}

/// A sweep in which every design failed has no answer: exit 2 after the
/// grouped reasons, every row kept with its status.
#[test]
fn a_sweep_in_which_every_design_failed_exits_2_and_keeps_its_rows() {
    let d = tempfile::tempdir().unwrap();
    let sweep = fixture(d.path(), GRID);
    // beyond half the section height of every design
    let text = std::fs::read_to_string(&sweep)
        .unwrap()
        .replace("deflection = \"1.0 in\"", "deflection = \"9 in\"");
    std::fs::write(&sweep, text).unwrap();
    let out = d.path().join("out");
    let o = tiresweep(
        &[
            "sweep",
            sweep.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &[],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("failed: 12 designs, by reason"), "{err}");
    assert!(
        err.contains("error: every one of the 12 designs failed"),
        "{err}"
    );
    let rows: Vec<String> = rows(&out.join("results.csv"))
        .into_iter()
        .filter(|r| !r.starts_with("design_id"))
        .collect();
    assert_eq!(rows.len(), 12);
    assert!(rows.iter().all(|r| !r.ends_with(",ok")), "{rows:?}");
}

/// `--force` removes every output derived from the old rows, the
/// refinement of the old front included.
#[test]
fn force_removes_the_old_refinement_with_the_old_front() {
    let d = tempfile::tempdir().unwrap();
    let sweep = fixture(d.path(), GRID);
    let out = d.path().join("out");
    super::sweep::sweep_into(&sweep, &out, &[]);
    std::fs::create_dir_all(out.join("refine")).unwrap();
    std::fs::write(out.join("refine/refine.toml"), "margin = 0.05\n").unwrap();
    std::fs::write(out.join("pareto-nonlinear.csv"), "design_id\n").unwrap();
    std::fs::write(out.join("pareto-nonlinear.svg"), "<svg/>").unwrap();
    super::sweep::sweep_into(&sweep, &out, &["--force"]);
    for f in ["refine", "pareto-nonlinear.csv", "pareto-nonlinear.svg"] {
        assert!(!out.join(f).exists(), "{f} survived --force");
    }
    assert!(out.join("pareto.csv").is_file());
}

/// A folder without rows can still hold what a run would replace: a
/// results.csv that is not a results table, or another sweep's sweep.toml.
/// Both are refused and left as they were; `--force` replaces them.
#[test]
fn a_foreign_results_file_or_sweep_file_without_rows_is_not_replaced() {
    let d = tempfile::tempdir().unwrap();
    let sweep = fixture(d.path(), GRID);
    let out = d.path().join("out");
    std::fs::create_dir_all(&out).unwrap();
    let args = [
        "sweep",
        sweep.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    std::fs::write(out.join("results.csv"), "my notes, keep them").unwrap();
    refused_untouched(&out, &args, "is not this sweep's results table");
    // not text at all
    std::fs::write(out.join("results.csv"), [0xff_u8, 0xfe, 0x00, 0x01]).unwrap();
    refused_untouched(&out, &args, "is not this sweep's results table");
    std::fs::remove_file(out.join("results.csv")).unwrap();
    std::fs::write(out.join("sweep.toml"), "tire = \"wes-9.00-14-2pr\"\n").unwrap();
    refused_untouched(&out, &args, "holds another sweep file (and no results yet)");
    let mut forced = args.to_vec();
    forced.push("--force");
    run_ok(&forced, &[]);
    assert_eq!(
        std::fs::read_to_string(out.join("sweep.toml")).unwrap(),
        std::fs::read_to_string(&sweep).unwrap()
    );
}

/// Ctrl-C (SIGINT) stops a sweep after the batch in flight: exit 130 and a
/// message that says how many designs are kept and how to go on; the
/// resumed run then finishes exactly the designs that were missing.
#[cfg(unix)]
#[test]
fn an_interrupted_sweep_says_what_it_kept_and_resumes() {
    let d = tempfile::tempdir().unwrap();
    // 2 x 10 x 40 = 800 designs of the default tire, 25 batches on one thread
    let sweep = d.path().join("long.toml");
    std::fs::write(
        &sweep,
        r#"tire = "cooper-8.00-14"
[load]
deflection = "1.0 in"
[axes]
"plies.count" = [4, 6]
"plies.crown_angle" = { from = "32 deg", to = "41 deg", steps = 10 }
"inflation.pressure" = { from = "16 psi", to = "36 psi", steps = 40 }
[sampling]
method = "grid"
[objectives]
load_N = "max"
"#,
    )
    .unwrap();
    let out = d.path().join("out");
    let args = [
        "sweep",
        sweep.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--threads",
        "1",
        "--backend",
        "cpu",
    ];
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_tiresweep"))
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // wait for the first batch's rows, then interrupt
    let results = out.join("results.csv");
    let t0 = std::time::Instant::now();
    while std::fs::read_to_string(&results).map_or(0, |t| t.lines().count()) < 2 {
        assert!(t0.elapsed().as_secs() < 60, "no rows after a minute");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    // SAFETY: sends a signal to our own child
    unsafe {
        libc::kill(child.id() as i32, libc::SIGINT);
    }
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{err}");
    let kept = rows(&results).len() - 1;
    assert!(kept > 0 && kept < 800, "{kept} rows kept");
    assert!(
        err.contains(&format!(
            "interrupted: {kept} of the 800 designs are in {}; run the same command with --resume to finish",
            results.display()
        )),
        "{err}"
    );
    let mut resume = args.to_vec();
    resume.push("--resume");
    let o = run_ok(&resume, &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains(&format!(
            "800 designs ({} this run, 800 ok, 0 failed)",
            800 - kept
        )),
        "{err}"
    );
    assert_eq!(rows(&results).len(), 801);
}

/// What pymoo users read off a front: pareto.csv's `crowding_distance`
/// (NSGA-II) and summary.json's `hypervolume` (objectives normalised over the
/// front, reference 1.1), each against its definition worked here apart.
#[test]
fn the_front_carries_its_crowding_distance_and_the_summary_its_hypervolume() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("o");
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/sweeps/lhs-cord-rubber.toml");
    run_ok(
        &["sweep", file, "--out", out.to_str().unwrap(), "--no-report"],
        &[],
    );
    let text = std::fs::read_to_string(out.join("pareto.csv")).unwrap();
    let mut rd = csv::Reader::from_reader(text.as_bytes());
    let head: Vec<String> = rd.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(&head[head.len() - 2..], ["front_rank", "crowding_distance"]);
    let col = |n: &str| head.iter().position(|h| h == n).unwrap();
    let (t, h, c) = (
        col("max_cord_tension_crown_N"),
        col("deflection_m"),
        col("crowding_distance"),
    );
    let rows: Vec<Vec<String>> = rd
        .records()
        .map(|r| r.unwrap().iter().map(String::from).collect())
        .collect();
    let n = rows.len();
    assert!(n >= 4, "{n} on the front");
    // both objectives minimised, normalised over the front
    let raw: Vec<[f64; 2]> = rows
        .iter()
        .map(|r| [r[t].parse().unwrap(), r[h].parse().unwrap()])
        .collect();
    let norm: Vec<[f64; 2]> = {
        let lo = [0, 1].map(|k| raw.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min));
        let hi = [0, 1].map(|k| raw.iter().map(|p| p[k]).fold(f64::NEG_INFINITY, f64::max));
        raw.iter()
            .map(|p| [0, 1].map(|k| (p[k] - lo[k]) / (hi[k] - lo[k])))
            .collect()
    };
    // crowding: a two-objective front sorted by the first runs down in the
    // second, so both sorts give the same neighbours
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| norm[a][0].total_cmp(&norm[b][0]));
    for (pos, &i) in order.iter().enumerate() {
        let got: f64 = rows[i][c].parse().unwrap();
        if pos == 0 || pos == n - 1 {
            assert!(got.is_infinite(), "an end: {got}");
        } else {
            let (a, b) = (norm[order[pos - 1]], norm[order[pos + 1]]);
            let want = (b[0] - a[0]) + (a[1] - b[1]);
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
    }
    // the hypervolume of a staircase, box by box to the reference
    let mut area = 0.0;
    let mut y = 1.1;
    for &i in &order {
        area += (1.1 - norm[i][0]) * (y - norm[i][1]);
        y = norm[i][1];
    }
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let hv = s["hypervolume"].as_f64().unwrap();
    assert!((hv - area).abs() < 1e-12, "{hv} vs {area}");
    assert!(hv > 1.1 * 1.1 * 0.5 && hv < 1.1 * 1.1, "{hv}");
    assert!(
        s["hypervolume_reference"]
            .as_str()
            .unwrap()
            .contains("1.1 in every objective")
    );
    // levels.csv: every feasible design's non-domination level, pymoo's rank
    let results = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let mut rd = csv::Reader::from_reader(results.as_bytes());
    let rh: Vec<String> = rd.headers().unwrap().iter().map(String::from).collect();
    let rc = |n: &str| rh.iter().position(|h| h == n).unwrap();
    let (rt, rdf, rs, rsh) = (
        rc("max_cord_tension_crown_N"),
        rc("deflection_m"),
        rc("status"),
        rc("max_interply_shear_Pa"),
    );
    let feasible: std::collections::BTreeMap<usize, [f64; 2]> = rd
        .records()
        .map(|r| r.unwrap())
        .filter(|r| &r[rs] == "ok" && r[rsh].parse::<f64>().unwrap() <= 2.0e6)
        .map(|r| {
            (
                r[0].parse().unwrap(),
                [r[rt].parse().unwrap(), r[rdf].parse().unwrap()],
            )
        })
        .collect();
    let levels: std::collections::BTreeMap<usize, usize> =
        std::fs::read_to_string(out.join("levels.csv"))
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| {
                let (a, b) = l.split_once(',').unwrap();
                (a.parse().unwrap(), b.parse().unwrap())
            })
            .collect();
    assert_eq!(
        levels.keys().collect::<Vec<_>>(),
        feasible.keys().collect::<Vec<_>>()
    );
    let beats = |a: &[f64; 2], b: &[f64; 2]| a[0] <= b[0] && a[1] <= b[1] && a != b;
    for (id, &l) in &levels {
        let p = &feasible[id];
        // beaten by a design of the level before, by none of its own or later
        let by = |k: usize| {
            levels
                .iter()
                .any(|(j, &m)| m == k && beats(&feasible[j], p))
        };
        assert!(l == 1 || by(l - 1), "design {id} at level {l}");
        assert!(
            !levels
                .iter()
                .any(|(j, &m)| m >= l && beats(&feasible[j], p)),
            "design {id}"
        );
    }
    let front: Vec<usize> = rows.iter().map(|r| r[0].parse().unwrap()).collect();
    let first: Vec<usize> = levels
        .iter()
        .filter(|(_, l)| **l == 1)
        .map(|(&i, _)| i)
        .collect();
    assert_eq!(first, front);
    assert_eq!(
        s["nondomination_levels"].as_u64().unwrap() as usize,
        *levels.values().max().unwrap()
    );
    assert!(*levels.values().max().unwrap() >= 3);
}

/// A tire path in a sweep file is read from the sweep file's folder, and
/// the output folder keeps a copy, so that `design`, `refine` and
/// `--resume` find the tire the sweep ran from any folder, even once the
/// file has moved.
#[test]
fn a_tire_path_is_relative_to_the_sweep_file_and_the_folder_keeps_it() {
    let d = tempfile::tempdir().unwrap();
    let file = crate::sweep::fixture(d.path(), crate::sweep::GRID);
    // the fixture names the tire by its absolute path: make it relative
    let text = std::fs::read_to_string(&file).unwrap();
    let abs = d.path().join("coarse.toml");
    std::fs::write(&file, text.replace(abs.to_str().unwrap(), "coarse.toml")).unwrap();
    // the tests run in the package root, where no coarse.toml is
    assert!(!std::path::Path::new("coarse.toml").exists());
    let out = d.path().join("o");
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
    let copy = std::fs::read_to_string(out.join("tire.toml")).unwrap();
    assert_eq!(copy, std::fs::read_to_string(&abs).unwrap());
    std::fs::remove_file(&abs).unwrap();
    let o = out.to_str().unwrap();
    run_ok(&["design", o, "--id", "3"], &[]);
    run_ok(&["refine", o, "--margin", "0"], &[]);
    // the sweep file itself no longer finds it: the message says where it looked
    run_fails(
        &["sweep", file.to_str().unwrap(), "--out", o, "--resume"],
        &format!(
            "tire: tire file \"coarse.toml\" not found beside the sweep file (in {})",
            d.path().display()
        ),
    );
    // an embedded tire has no copy; --force removes the old one
    std::fs::write(
        &file,
        std::fs::read_to_string(&file)
            .unwrap()
            .replace("\"coarse.toml\"", "\"cooper-8.00-14\""),
    )
    .unwrap();
    run_ok(
        &[
            "sweep",
            file.to_str().unwrap(),
            "--out",
            o,
            "--force",
            "--no-report",
        ],
        &[],
    );
    assert!(!out.join("tire.toml").exists());
}
