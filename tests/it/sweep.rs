//! The sweep engine: resume after a kill, shards and merge, the Pareto
//! subcommand, design ids and sampling plans, and bad sweep files.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

use crate::common;

use common::{run_env as tiresweep, run_fails, run_ok};

/// A coarse tire (fast designs) and a sweep of 3 x 2 x 2 = 12 designs over it.
pub fn fixture(dir: &Path, sampling: &str) -> PathBuf {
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
pub fn sweep_into(sweep: &Path, out: &Path, extra: &[&str]) {
    let mut args = vec![
        "sweep",
        sweep.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend(extra);
    run_ok(&args, &[]);
}

pub const GRID: &str = "[sampling]\nmethod = \"grid\"";

pub fn rows(path: &Path) -> BTreeSet<String> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(String::from)
        .collect()
}

/// Run `sweep SWEEP --out OUT --threads 1` and kill it (SIGKILL) once its
/// results.csv has more than `lines` lines; whether it was still running.
fn kill_sweep_after(sweep: &str, out: &Path, lines: usize) -> bool {
    let mut child = Command::new(env!("CARGO_BIN_EXE_tiresweep"))
        .args([
            "sweep",
            sweep,
            "--out",
            out.to_str().unwrap(),
            "--threads",
            "1",
        ])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let results = out.join("results.csv");
    let count = || std::fs::read_to_string(&results).map_or(0, |t| t.lines().count());
    while count() <= lines {
        if child.try_wait().unwrap().is_some() {
            return false;
        }
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    let running = child.try_wait().unwrap().is_none();
    let _ = child.kill();
    child.wait().unwrap();
    running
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
    kill_sweep_after(s, &killed, 2);
    let results = killed.join("results.csv");
    run_ok(
        &["sweep", s, "--out", killed.to_str().unwrap(), "--resume"],
        &[],
    );
    assert_eq!(rows(&results), rows(&full.join("results.csv")));
}

/// A kill loses at most the batch in flight: killed once three batches (32
/// designs each on one thread) of 1,600 are written, the folder holds them
/// and fewer rows than the sweep; the resume computes only the rest and
/// ends with the uninterrupted run's rows (issue 25).
#[test]
fn a_kill_after_several_batches_keeps_them_and_resume_does_the_rest() {
    let d = tempfile::tempdir().unwrap();
    let big = fixture(d.path(), GRID);
    let text = std::fs::read_to_string(&big)
        .unwrap()
        .replace(
            "{ from = \"34 deg\", to = \"40 deg\", steps = 3 }",
            "{ from = \"34 deg\", to = \"40 deg\", steps = 200 }",
        )
        .replace("[4, 6]", "[2, 4, 6, 8]");
    std::fs::write(&big, text).unwrap();
    let s = big.to_str().unwrap();
    let (full, killed) = (d.path().join("full"), d.path().join("killed"));
    run_ok(&["sweep", s, "--out", full.to_str().unwrap()], &[]);
    let total = std::fs::read_to_string(full.join("results.csv"))
        .unwrap()
        .lines()
        .count()
        - 1;
    assert_eq!(total, 1600);
    assert!(
        kill_sweep_after(s, &killed, 3 * 32),
        "the sweep ended before the kill"
    );
    let results = killed.join("results.csv");
    // the complete rows (a kill inside a write leaves a partial last one,
    // which the resume cuts)
    let text = std::fs::read_to_string(&results).unwrap();
    let kept = text.matches('\n').count() - 1;
    assert!(kept >= 96 && kept < total, "{kept} rows of {total} kept");
    run_ok(
        &["sweep", s, "--out", killed.to_str().unwrap(), "--resume"],
        &[],
    );
    assert_eq!(rows(&results), rows(&full.join("results.csv")));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(killed.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["designs_resumed"], kept);
    assert_eq!(summary["designs_evaluated_this_run"], total - kept);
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

/// A design's row depends on that design alone: the README sweep (six
/// pressures of each design, which once shared an interpolated assembly
/// within a batch) gives the same bytes in three shards merged, and on one
/// thread (other batches) as on two.
#[test]
fn a_row_is_the_same_bytes_in_any_shard_and_on_any_thread_count() {
    let d = tempfile::tempdir().unwrap();
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/sweeps/cord-angle-plies.toml");
    let dir = |n: &str| d.path().join(n).to_str().unwrap().to_string();
    let sweep = |out: &str, extra: &[&str]| {
        let mut a = vec!["sweep", file, "--out", out, "--no-report"];
        a.extend_from_slice(extra);
        run_ok(&a, &[]);
    };
    sweep(&dir("two"), &["--threads", "2"]);
    sweep(&dir("one"), &["--threads", "1"]);
    for i in 0..3 {
        sweep(
            &dir("sh"),
            &["--shard", &format!("{i}/3"), "--threads", "2"],
        );
    }
    let shards: Vec<String> = (0..3).map(|i| dir(&format!("sh/shard-{i}-of-3"))).collect();
    let mut a = vec!["merge"];
    a.extend(shards.iter().map(String::as_str));
    let merged = dir("merged");
    a.extend(["--out", &merged, "--no-report"]);
    run_ok(&a, &[]);
    let bytes = |d: &str, f: &str| std::fs::read(Path::new(d).join(f)).unwrap();
    for f in ["results.csv", "pareto.csv"] {
        assert!(
            bytes(&dir("one"), f) == bytes(&dir("two"), f),
            "{f}: one thread against two"
        );
        assert!(
            bytes(&merged, f) == bytes(&dir("two"), f),
            "{f}: three shards merged"
        );
    }
}

/// A grid range by its increment (`step = "2 deg"`) is the same grid as by
/// its number of points; an increment that does not divide the range, both
/// keys, or a non-positive one are errors naming the axis.
#[test]
fn a_grid_range_takes_an_increment() {
    let d = tempfile::tempdir().unwrap();
    let tire = crate::common::coarse_tire(d.path());
    let write = |name: &str, range: &str| {
        let f = d.path().join(format!("{name}.toml"));
        std::fs::write(
            &f,
            format!(
                "tire = {:?}\n[load]\ndeflection = \"0.8 in\"\n[axes]\n\"plies.crown_angle\" = {{ from = \"32 deg\", to = \"40 deg\", {range} }}\n\"inflation.pressure\" = [\"20 psi\", \"28 psi\"]\n",
                tire.to_str().unwrap()
            ),
        )
        .unwrap();
        f
    };
    let by_count = write("count", "steps = 5");
    let by_step = write("step", "step = \"2 deg\"");
    let (a, b) = (d.path().join("a"), d.path().join("b"));
    for (f, o) in [(&by_count, &a), (&by_step, &b)] {
        run_ok(
            &[
                "sweep",
                f.to_str().unwrap(),
                "--out",
                o.to_str().unwrap(),
                "--no-report",
            ],
            &[],
        );
    }
    let rows = |o: &Path| std::fs::read(o.join("results.csv")).unwrap();
    assert!(rows(&a) == rows(&b), "the same ten designs");
    let bad = write("bad", "step = \"3 deg\"");
    run_fails(
        &["sweep", bad.to_str().unwrap()],
        "axes.\"plies.crown_angle\".step: \"3 deg\" does not divide the range into whole steps (2.667 of them)",
    );
    let both = write("both", "steps = 5, step = \"2 deg\"");
    run_fails(
        &["sweep", both.to_str().unwrap()],
        "give steps (the number of points) or step (the increment), not both",
    );
    let zero = write("zero", "step = \"0 deg\"");
    run_fails(
        &["sweep", zero.to_str().unwrap()],
        "step: must be a positive increment",
    );
}
