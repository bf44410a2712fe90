//! List studies (`[sampling] method = "list"`): exactly the listed designs,
//! in file order, resumable, shardable and mergeable as the other methods.

use crate::common::*;
use std::path::Path;

const LIST: &str = "# a test plan\nplies.crown_angle_deg,plies.count,inflation.pressure,rubber.shear_modulus\n36,4,24 psi,1 MPa\n38.5,4,28 psi,0.8 MPa\n40,6,30 psi,1.2 MPa\n33,2,20 psi,1 MPa\n";

/// A list sweep of the coarse tire in `dir/plans/`, its list beside it.
fn list_sweep(dir: &Path, list: &str) -> std::path::PathBuf {
    let plans = dir.join("plans");
    std::fs::create_dir_all(&plans).unwrap();
    let tire = coarse_tire(dir);
    std::fs::write(plans.join("designs.csv"), list).unwrap();
    let file = plans.join("list.toml");
    std::fs::write(
        &file,
        format!(
            "tire = {:?}\n[load]\ndeflection = \"1 in\"\n[sampling]\nmethod = \"list\"\nfile = \"designs.csv\"\n[objectives]\nmax_cord_tension_crown_N = \"min\"\nload_N = \"max\"\n",
            tire.to_str().unwrap()
        ),
    )
    .unwrap();
    file
}

#[test]
fn a_list_study_evaluates_exactly_the_listed_designs_in_file_order() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let file = list_sweep(d, LIST);
    let out = d.join("out");
    sweep_ok(&file, &out);
    let rows = csv_file(&out.join("results.csv"));
    assert_eq!(rows.len(), 4);
    let want = [
        (36.0, 4, 24.0),
        (38.5, 4, 28.0),
        (40.0, 6, 30.0),
        (33.0, 2, 20.0),
    ];
    for (id, (row, (angle, plies, psi))) in rows.iter().zip(want).enumerate() {
        assert_eq!(row["design_id"], id.to_string());
        let a: f64 = row["plies.crown_angle"].parse().unwrap();
        assert!((a - f64::to_radians(angle)).abs() < 1e-15);
        assert_eq!(row["plies.count"], plies.to_string());
        let p: f64 = row["inflation.pressure"].parse().unwrap();
        assert!((p / (psi * 6_894.757_293_168_36) - 1.0).abs() < 1e-12);
        assert_eq!(row["status"], "ok");
    }
    // a row is the design's `load` to 1e-9 (its exported tire file)
    let tire = d.join("d2.toml");
    run_ok(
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
    let o = run_ok(
        &[
            "load",
            "--tire",
            tire.to_str().unwrap(),
            "--deflection",
            "1 in",
            "--format",
            "json",
        ],
        &[],
    );
    let l: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let load: f64 = rows[2]["load_N"].parse().unwrap();
    assert!((l["load_N"].as_f64().unwrap() / load - 1.0).abs() < 1e-9);
    // the folder keeps the list it ran
    assert_eq!(std::fs::read_to_string(out.join("list.csv")).unwrap(), LIST);
}

#[test]
fn a_list_study_resumes_shards_and_merges_to_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let file = list_sweep(d, LIST);
    let (whole, part, shards) = (d.join("whole"), d.join("part"), d.join("shards"));
    sweep_ok(&file, &whole);
    let full = std::fs::read_to_string(whole.join("results.csv")).unwrap();
    // a run cut after two rows, then resumed
    sweep_ok(&file, &part);
    let cut: String = full.lines().take(3).map(|l| format!("{l}\n")).collect();
    std::fs::write(part.join("results.csv"), cut).unwrap();
    let f = file.to_str().unwrap();
    run_ok(
        &["sweep", f, "--out", part.to_str().unwrap(), "--resume"],
        &[],
    );
    assert_eq!(
        std::fs::read_to_string(part.join("results.csv")).unwrap(),
        full
    );
    for s in ["0/3", "1/3", "2/3"] {
        run_ok(
            &["sweep", f, "--out", shards.to_str().unwrap(), "--shard", s],
            &[],
        );
    }
    let merged = d.join("merged");
    let shard_dirs: Vec<String> = (0..3)
        .map(|i| {
            shards
                .join(format!("shard-{i}-of-3"))
                .to_str()
                .unwrap()
                .to_string()
        })
        .collect();
    let mut args = vec!["merge"];
    args.extend(shard_dirs.iter().map(String::as_str));
    args.extend(["--out", merged.to_str().unwrap()]);
    run_ok(&args, &[]);
    assert_eq!(
        std::fs::read_to_string(merged.join("results.csv")).unwrap(),
        full
    );
    assert_eq!(
        std::fs::read_to_string(merged.join("pareto.csv")).unwrap(),
        std::fs::read_to_string(whole.join("pareto.csv")).unwrap()
    );
    // the list edited since: resuming is refused, nothing touched
    std::fs::write(
        file.parent().unwrap().join("designs.csv"),
        LIST.replace("40,6", "41,6"),
    )
    .unwrap();
    run_fails(
        &["sweep", f, "--out", part.to_str().unwrap(), "--resume"],
        "design list",
    );
    assert_eq!(
        std::fs::read_to_string(part.join("results.csv")).unwrap(),
        full
    );
}

#[test]
fn bad_list_studies_are_refused_before_any_design_runs() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let file = list_sweep(d, LIST);
    let text = std::fs::read_to_string(&file).unwrap();
    let out = d.join("out");
    let o = out.to_str().unwrap();
    let cases = [
        (
            text.replace("method = \"list\"\n", "method = \"list\"\nsamples = 4\n"),
            "leave samples out",
        ),
        (
            text.replace("file = \"designs.csv\"\n", ""),
            "sampling.file",
        ),
        (text.replace("designs.csv", "missing.csv"), "cannot read"),
        (
            text.replace("method = \"list\"", "method = \"lhs\"\nsamples = 4"),
            "sampling.file",
        ),
        (
            text.replace("[sampling]", "[axes]\n\"plies.count\" = [2, 4]\n[sampling]"),
            "a list study takes its axes from the columns",
        ),
    ];
    for (i, (t, needle)) in cases.iter().enumerate() {
        let f = file.with_file_name(format!("bad{i}.toml"));
        std::fs::write(&f, t).unwrap();
        run_fails(&["sweep", f.to_str().unwrap(), "--out", o], needle);
        assert!(!out.exists(), "{needle}: a refused sweep made its folder");
    }
    for (list, needle) in [
        (
            "plies.count\n4.5\n",
            "designs.csv:2, column 1 (plies.count): expected a whole number",
        ),
        ("inflation.pressure\n20\n", "did you mean \"20 psi\""),
        ("plies.crown_angel_deg\n36\n", "not a tire-file key"),
        ("plies.count\n3\n", "design 0 (its first row)"),
    ] {
        let f = list_sweep(d, list);
        run_fails(&["sweep", f.to_str().unwrap(), "--out", o], needle);
    }
}
