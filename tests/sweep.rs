//! The sweep engine: resume after a kill, shards and merge, the Pareto
//! subcommand, design ids and sampling plans, and bad sweep files.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

mod common;

use common::{run_env as tiresweep, run_fails, run_ok};

/// A coarse tire (fast designs) and a sweep of 3 x 2 x 2 = 12 designs over it.
fn fixture(dir: &Path, sampling: &str) -> PathBuf {
    common::coarse_tire(dir);
    let sweep = format!(
        r#"
tire = "{}"
[load]
deflection = "1.0 in"
[axes]
"plies.crown_angle" = {{ from = "34 deg", to = "40 deg", steps = 3 }}
"plies.count" = [4, 6]
"inflation.pressure" = ["20 psi", "28 psi"]
{sampling}
[objectives]
max_cord_tension_N = "min"
load_N = "max"
"#,
        dir.join("coarse.toml").display()
    );
    let path = dir.join("sweep.toml");
    std::fs::write(&path, sweep).unwrap();
    path
}

/// `tiresweep sweep SWEEP --out OUT EXTRA...`, required to succeed.
fn sweep_into(sweep: &Path, out: &Path, extra: &[&str]) {
    let mut args = vec![
        "sweep",
        sweep.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend(extra);
    run_ok(&args, &[]);
}

const GRID: &str = "[sampling]\nmethod = \"grid\"";

fn rows(path: &Path) -> BTreeSet<String> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(String::from)
        .collect()
}

#[test]
fn resume_after_a_kill_gives_the_same_rows() {
    let d = tempfile::tempdir().unwrap();
    let sweep = fixture(d.path(), GRID);
    let (full, cut) = (d.path().join("full"), d.path().join("cut"));
    let s = sweep.to_str().unwrap();
    run_ok(&["sweep", s, "--out", full.to_str().unwrap()], &[]);
    let whole = std::fs::read_to_string(full.join("results.csv")).unwrap();
    assert_eq!(whole.lines().count(), 13);
    assert!(whole.lines().skip(1).all(|l| l.ends_with(",ok")));
    // a run killed mid-write: five complete rows and half of the sixth
    std::fs::create_dir_all(&cut).unwrap();
    for f in ["sweep.toml", "tire.hash"] {
        std::fs::copy(full.join(f), cut.join(f)).unwrap();
    }
    let lines: Vec<&str> = whole.lines().collect();
    let partial = format!(
        "{}\n{}",
        lines[..6].join("\n"),
        &lines[6][..lines[6].len() / 2]
    );
    std::fs::write(cut.join("results.csv"), partial).unwrap();
    // without --resume the existing output is refused and left as it was
    run_fails(&["sweep", s, "--out", cut.to_str().unwrap()], "--resume");
    run_ok(
        &["sweep", s, "--out", cut.to_str().unwrap(), "--resume"],
        &[],
    );
    assert_eq!(
        rows(&cut.join("results.csv")),
        rows(&full.join("results.csv"))
    );
    assert_eq!(
        rows(&cut.join("pareto.csv")),
        rows(&full.join("pareto.csv"))
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(cut.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["designs_resumed"], 5);
    assert_eq!(summary["designs_evaluated_this_run"], 7);
    // and a real kill at a random moment, then resume
    let killed = d.path().join("killed");
    let mut child = Command::new(env!("CARGO_BIN_EXE_tiresweep"))
        .args([
            "sweep",
            s,
            "--out",
            killed.to_str().unwrap(),
            "--threads",
            "1",
        ])
        .spawn()
        .unwrap();
    let results = killed.join("results.csv");
    for _ in 0..2000 {
        if std::fs::read_to_string(&results).is_ok_and(|t| t.lines().count() > 2) {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    let _ = child.kill();
    let _ = child.wait();
    run_ok(
        &["sweep", s, "--out", killed.to_str().unwrap(), "--resume"],
        &[],
    );
    assert_eq!(rows(&results), rows(&full.join("results.csv")));
}

#[test]
fn resume_refuses_a_design_id_outside_the_sweep() {
    let d = tempfile::tempdir().unwrap();
    let sweep = fixture(d.path(), GRID);
    let out = d.path().join("o");
    sweep_into(&sweep, &out, &[]);
    let results = out.join("results.csv");
    let mut t = std::fs::read_to_string(&results).unwrap();
    let last = t.lines().last().unwrap().to_string();
    t.push_str(&last.replacen("11,", "99,", 1));
    t.push('\n');
    std::fs::write(&results, &t).unwrap();
    run_fails(
        &[
            "sweep",
            sweep.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--resume",
        ],
        "row 14: design_id \"99\" is not one of this sweep's 12 designs",
    );
    assert_eq!(std::fs::read_to_string(&results).unwrap(), t);
}

#[test]
fn shards_merge_into_the_unsharded_sweep() {
    let d = tempfile::tempdir().unwrap();
    let sweep = fixture(d.path(), GRID);
    let s = sweep.to_str().unwrap();
    let (full, sharded, merged) = (
        d.path().join("full"),
        d.path().join("sh"),
        d.path().join("merged"),
    );
    run_ok(&["sweep", s, "--out", full.to_str().unwrap()], &[]);
    let sh = sharded.to_str().unwrap();
    run_ok(&["sweep", s, "--out", sh, "--shard", "0/3"], &[]);
    // shard 1 from a Slurm array numbered from 4, shard 2 from an Indexed Job
    run_ok(
        &["sweep", s, "--out", sh],
        &[
            ("SLURM_ARRAY_TASK_ID", "5"),
            ("SLURM_ARRAY_TASK_MIN", "4"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
        ],
    );
    let dirs: Vec<PathBuf> = (0..3)
        .map(|i| sharded.join(format!("shard-{i}-of-3")))
        .collect();
    let ds: Vec<&str> = dirs.iter().map(|p| p.to_str().unwrap()).collect();
    // a missing shard is an error naming the missing designs and their shard
    run_fails(
        &["merge", ds[0], ds[1], "--out", merged.to_str().unwrap()],
        "merge: 4 of 12 designs are missing (first: [2, 5, 8, 11]) (shard 2/3); run the missing shards",
    );
    assert!(!merged.exists());
    run_ok(
        &["sweep", s, "--out", sh, "--shard-count", "3"],
        &[("JOB_COMPLETION_INDEX", "2")],
    );
    // each shard holds ids with id % 3 == i
    for (i, dir) in dirs.iter().enumerate() {
        let t = std::fs::read_to_string(dir.join("results.csv")).unwrap();
        assert!(
            t.lines()
                .skip(1)
                .all(|l| l.split(',').next().unwrap().parse::<usize>().unwrap() % 3 == i)
        );
    }
    // a design in two shards: named, with both shards
    let dup = d.path().join("dup");
    std::fs::create_dir_all(&dup).unwrap();
    for f in ["sweep.toml", "tire.hash", "summary.json", "results.csv"] {
        std::fs::copy(dirs[0].join(f), dup.join(f)).unwrap();
    }
    let one = std::fs::read_to_string(dirs[1].join("results.csv")).unwrap();
    let mut t = std::fs::read_to_string(dup.join("results.csv")).unwrap();
    t.push_str(one.lines().nth(2).unwrap());
    t.push('\n');
    std::fs::write(dup.join("results.csv"), t).unwrap();
    let dp = dup.to_str().unwrap();
    run_fails(
        &["merge", dp, ds[1], ds[2], "--out", merged.to_str().unwrap()],
        &format!(
            "merge: design_id 4 appears more than once: in {dp} and in {}",
            ds[1]
        ),
    );
    run_fails(
        &[
            "merge",
            ds[0],
            ds[0],
            ds[1],
            ds[2],
            "--out",
            merged.to_str().unwrap(),
        ],
        &format!(
            "merge: design_id 0 appears more than once: in {0} and in {0}",
            ds[0]
        ),
    );
    assert!(!merged.exists());
    // a resumed shard holds its rows in two runs of increasing id
    let zero = dirs[0].join("results.csv");
    let t = std::fs::read_to_string(&zero).unwrap();
    let lines: Vec<&str> = t.lines().collect();
    let resumed = [&lines[..1], &lines[3..], &lines[1..3]].concat().join("\n") + "\n";
    std::fs::write(&zero, resumed).unwrap();
    run_ok(
        &[
            "merge",
            ds[0],
            ds[1],
            ds[2],
            "--out",
            merged.to_str().unwrap(),
        ],
        &[],
    );
    // the same rows in the same (id) order: the same bytes
    assert_eq!(
        std::fs::read_to_string(merged.join("results.csv")).unwrap(),
        std::fs::read_to_string(full.join("results.csv")).unwrap()
    );
    assert_eq!(
        rows(&merged.join("pareto.csv")),
        rows(&full.join("pareto.csv"))
    );
    assert!(merged.join("pareto.svg").exists());
    // the pareto subcommand recomputes the same front from the results
    let out = tiresweep(
        &[
            "pareto",
            merged.join("results.csv").to_str().unwrap(),
            "--objective",
            "max_cord_tension_N=min",
            "--objective",
            "load_N=max",
        ],
        &[],
    );
    let printed: BTreeSet<String> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(String::from)
        .collect();
    assert_eq!(printed, rows(&full.join("pareto.csv")));
}

#[test]
fn grid_ids_put_the_last_axis_fastest() {
    let d = tempfile::tempdir().unwrap();
    let sweep = fixture(d.path(), GRID);
    let out = d.path().join("o");
    sweep_into(&sweep, &out, &[]);
    let r = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let mut by_id: Vec<Vec<String>> = r
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    by_id.sort_by_key(|f| f[0].parse::<usize>().unwrap());
    // columns: id, crown angle, ply count, pressure
    assert_eq!(by_id[0][1..3], by_id[1][1..3]);
    assert_ne!(by_id[0][3], by_id[1][3]);
    assert_eq!(by_id[1][2], "4");
    assert_eq!(by_id[2][2], "6");
    let angle = |i: usize| by_id[i][1].parse::<f64>().unwrap().to_degrees();
    assert!((angle(0) - 34.0).abs() < 1e-9 && (angle(11) - 40.0).abs() < 1e-9);
    // SI: 20 psi in Pa
    assert!((by_id[0][3].parse::<f64>().unwrap() - 137_895.145_863_367).abs() < 1e-6);
}

#[test]
fn latin_hypercube_fills_every_stratum_once() {
    let d = tempfile::tempdir().unwrap();
    let n = 10;
    let sweep = fixture(
        d.path(),
        &format!("[sampling]\nmethod = \"lhs\"\nsamples = {n}\nseed = 3"),
    );
    // the fixture's grid range doubles as a continuous LHS range
    let out = d.path().join("o");
    sweep_into(&sweep, &out, &[]);
    let r = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let (lo, hi) = (34f64.to_radians(), 40f64.to_radians());
    let mut strata: Vec<usize> = r
        .lines()
        .skip(1)
        .map(|l| {
            let a: f64 = l.split(',').nth(1).unwrap().parse().unwrap();
            ((a - lo) / (hi - lo) * n as f64) as usize
        })
        .collect();
    strata.sort();
    assert_eq!(strata, (0..n).collect::<Vec<_>>());
}

#[test]
fn sobol_plan_is_reproducible_and_in_range() {
    let d = tempfile::tempdir().unwrap();
    let sweep = fixture(
        d.path(),
        "[sampling]\nmethod = \"sobol\"\nsamples = 8\nseed = 1",
    );
    let (a, b) = (d.path().join("a"), d.path().join("b"));
    for o in [&a, &b] {
        sweep_into(&sweep, o, &["--threads", "1"]);
    }
    assert_eq!(rows(&a.join("results.csv")), rows(&b.join("results.csv")));
    let r = std::fs::read_to_string(a.join("results.csv")).unwrap();
    let angles: BTreeSet<String> = r
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().to_string())
        .collect();
    assert_eq!(angles.len(), 8, "distinct sample points");
}

#[test]
fn bad_sweep_files_fail_before_any_design_runs() {
    let d = tempfile::tempdir().unwrap();
    let good = std::fs::read_to_string(fixture(d.path(), GRID)).unwrap();
    let out = d.path().join("o");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("results.csv"), "precious").unwrap();
    let cases = [
        (
            "\"plies.count\" = [4, 6]",
            "\"plies.colour\" = [4, 6]",
            "plies.colour",
        ),
        (
            "\"inflation.pressure\" = [\"20 psi\", \"28 psi\"]",
            "\"inflation.pressure\" = [\"20 in\"]",
            "is not a pressure",
        ),
        ("steps = 3", "steps = 0", "empty range"),
        ("\"plies.count\" = [4, 6]", "\"plies.count\" = []", "empty"),
        (
            "max_cord_tension_N = \"min\"",
            "max_cord_strain = \"min\"",
            "max_cord_strain",
        ),
        (
            "\"plies.count\" = [4, 6]",
            "\"plies.count\" = [4, 5]",
            "even",
        ),
        ("load_N = \"max\"", "load_N = \"most\"", "objectives.load_N"),
        (
            "deflection = \"1.0 in\"",
            "deflection = \"1.0 psi\"",
            "load.deflection",
        ),
    ];
    for (from, to, needle) in cases {
        assert!(good.contains(from), "{from}");
        let path = d.path().join("bad.toml");
        std::fs::write(&path, good.replacen(from, to, 1)).unwrap();
        let args = [
            "sweep",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--resume",
        ];
        run_fails(&args, needle);
        assert_eq!(
            std::fs::read_to_string(out.join("results.csv")).unwrap(),
            "precious"
        );
        assert!(!out.join("sweep.toml").exists());
    }
    for bad in ["3", "1/0", "4/3"] {
        run_fails(&["sweep", "x.toml", "--shard", bad], "--shard");
    }
}

#[test]
fn obstacle_section_adds_traversal_outputs_usable_as_objectives() {
    let d = tempfile::tempdir().unwrap();
    let base = std::fs::read_to_string(fixture(d.path(), GRID)).unwrap();
    let text = base.replace(
        "[objectives]\nmax_cord_tension_N = \"min\"\nload_N = \"max\"",
        "[objectives]\nmax_cord_tension_N = \"min\"\nobstacle_peak_fz_N = \"min\"\n\n[obstacle]\nobstacle = \"rect:2in:8in\"\nspeed = \"2 ft/s\"\nload = \"1000 lbf\"\nsegments = 10",
    );
    assert_ne!(text, base);
    let path = d.path().join("ob.toml");
    std::fs::write(&path, &text).unwrap();
    let out = d.path().join("o");
    sweep_into(&path, &out, &[]);
    let r = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let header: Vec<&str> = r.lines().next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let (k, fz, dur) = (
        col("obstacle_K_N_per_m"),
        col("obstacle_peak_fz_N"),
        col("obstacle_response_duration_s"),
    );
    let mut ks = vec![];
    for line in r.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(*f.last().unwrap(), "ok");
        let peak: f64 = f[fz].parse().unwrap();
        assert!(
            peak > 1000.0 * 4.448,
            "the block raises the vertical force above the static load"
        );
        assert!(f[dur].parse::<f64>().unwrap() > 0.3);
        ks.push(f[k].parse::<f64>().unwrap());
    }
    // K follows each design's shell model: a stiffer (higher pressure) tire, a stiffer spring
    assert!(
        ks.iter().cloned().fold(0.0, f64::max)
            > 1.2 * ks.iter().cloned().fold(f64::INFINITY, f64::min)
    );
    assert!(
        std::fs::read_to_string(out.join("pareto.csv"))
            .unwrap()
            .lines()
            .count()
            > 1
    );
    // a bad [obstacle] key fails before any design runs
    std::fs::write(&path, text.replace("segments = 10", "segmnets = 10")).unwrap();
    let bad_out = d.path().join("p");
    run_fails(
        &[
            "sweep",
            path.to_str().unwrap(),
            "--out",
            bad_out.to_str().unwrap(),
        ],
        "obstacle.segmnets",
    );
    assert!(!d.path().join("p").exists());
}

#[test]
fn a_failing_design_gets_its_status_and_the_sweep_goes_on() {
    let d = tempfile::tempdir().unwrap();
    let base = std::fs::read_to_string(fixture(d.path(), GRID)).unwrap();
    // at 26 deg no netting shape reaches the fixture's bead point
    let text = base.replace("from = \"34 deg\"", "from = \"26 deg\"");
    let path = d.path().join("f.toml");
    std::fs::write(&path, text).unwrap();
    let out = d.path().join("o");
    sweep_into(&path, &out, &[]);
    let r = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let failed: Vec<&str> = r.lines().skip(1).filter(|l| !l.ends_with(",ok")).collect();
    let ok = r.lines().skip(1).count() - failed.len();
    assert!(
        !failed.is_empty() && ok > 0,
        "{} failed, {ok} ok",
        failed.len()
    );
    assert!(
        failed
            .iter()
            .all(|l| l.contains("no netting shape reaches the bead"))
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["designs_failed"], failed.len());
    // failed designs never reach the front
    let front = std::fs::read_to_string(out.join("pareto.csv")).unwrap();
    let mut rd = csv::Reader::from_reader(front.as_bytes());
    let status = rd.headers().unwrap().iter().position(|c| c == "status");
    let status = status.unwrap();
    assert!(rd.records().all(|r| &r.unwrap()[status] == "ok"));
}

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
    let merged = d.path().join("merged");
    run_fails(
        &[
            "merge",
            s0.to_str().unwrap(),
            s1.to_str().unwrap(),
            "--out",
            merged.to_str().unwrap(),
        ],
        "computed with another tire",
    );
    assert!(!merged.exists());
    // restored, both go through
    std::fs::write(&tire, &text).unwrap();
    run_ok(
        &[
            "merge",
            s0.to_str().unwrap(),
            s1.to_str().unwrap(),
            "--out",
            merged.to_str().unwrap(),
        ],
        &[],
    );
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
    // (1, 2) and (2, 1): normalised (0, 1) and (1, 0), equally far from the ideal
    assert_eq!(
        printed,
        [
            "design_id,a,b,status,front_rank",
            "0,1,2,ok,1",
            "3,2,1,ok,1"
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
