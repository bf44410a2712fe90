//! Helpers shared by the tests that drive the real binary.
// (each subject uses a subset of these)
#![allow(dead_code)]

use std::process::{Command, Output};

/// Run the binary with `args` and extra environment variables; the batch
/// system's shard variables of the calling shell are removed.
pub fn run_env(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_tiresweep"));
    c.args(args);
    for k in [
        "SLURM_ARRAY_TASK_ID",
        "SLURM_ARRAY_TASK_COUNT",
        "SLURM_ARRAY_TASK_MIN",
        "JOB_COMPLETION_INDEX",
    ] {
        c.env_remove(k);
    }
    c.envs(env.iter().copied());
    c.output().expect("binary runs")
}

pub fn run(args: &[&str]) -> Output {
    run_env(args, &[])
}

/// Run and require success; the output for further checks.
pub fn run_ok(args: &[&str], env: &[(&str, &str)]) -> Output {
    let out = run_env(args, env);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Run and require exit code 2 with `needle` in the message and no panic.
pub fn run_fails(args: &[&str], needle: &str) {
    let out = run(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(
        err.contains(needle),
        "{args:?}: expected {needle:?} in {err}"
    );
    assert!(!err.contains("panicked"), "{args:?}: {err}");
}

/// Every key is a finite number in the JSON object.
pub fn assert_finite_keys(v: &serde_json::Value, keys: &[&str]) {
    for key in keys {
        assert!(
            v[key].as_f64().is_some_and(f64::is_finite),
            "{key}: {}",
            v[key]
        );
    }
}

/// The cooper tire on a coarse discretisation (fast designs), written as
/// `dir/coarse.toml`; its path.
pub fn coarse_tire(dir: &std::path::Path) -> std::path::PathBuf {
    let tire = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/sweeps/tires/cooper-8.00-14.toml"
    ))
    .unwrap()
        + "\n[model]\nmeridional_terms = 8\nharmonics = 10\nquadrature_points = 24\ntread_cells_s = 4\ntread_cells_theta = 10\n";
    let path = dir.join("coarse.toml");
    std::fs::write(&path, tire).unwrap();
    path
}

/// Run `sweep FILE --out OUT` and require success.
pub fn sweep_ok(file: &std::path::Path, out: &std::path::Path) -> Output {
    run_ok(
        &[
            "sweep",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &[],
    )
}

/// A CSV text as rows of column name -> field.
pub fn csv_rows(text: &str) -> Vec<std::collections::BTreeMap<String, String>> {
    let mut rd = csv::Reader::from_reader(text.as_bytes());
    let head: Vec<String> = rd.headers().unwrap().iter().map(String::from).collect();
    rd.records()
        .map(|r| {
            head.iter()
                .cloned()
                .zip(r.unwrap().iter().map(String::from))
                .collect()
        })
        .collect()
}

/// A CSV file as rows of column name -> field.
pub fn csv_file(path: &std::path::Path) -> Vec<std::collections::BTreeMap<String, String>> {
    csv_rows(&std::fs::read_to_string(path).unwrap())
}

/// The finite-element peer's published figures (tests/data/fe-peer.toml):
/// `peer("inflation", "crown_growth_nonlinear_in")`.
pub fn peer(section: &str, key: &str) -> toml::Value {
    let text = include_str!("../data/fe-peer.toml");
    let t: toml::Table = text.parse().expect("fe-peer.toml is TOML");
    t[section][key].clone()
}
