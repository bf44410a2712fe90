//! `[sampling] method = "saltelli"` and `tiresweep sensitivity` end to end on
//! the cooper tire (coarse model keys). The estimators themselves are checked
//! against Ishigami in `src/sensitivity.rs`; here outputs whose dependence is
//! known exactly: `pressure_Pa` is the pressure axis itself, the netting
//! shape (`rho_max_width_m`) depends on the cord angle only.

use crate::common;
use common::{run_fails, run_ok};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

fn sweep_file(dir: &Path, samples: usize) -> PathBuf {
    let tire = dir.join("coarse.toml");
    let text = tiresweep::model::tire::Tire::source_text("cooper-8.00-14").unwrap()
        + "\n[model]\nmeridional_terms = 10\nharmonics = 12\ntread_cells_s = 6\ntread_cells_theta = 16\n";
    std::fs::write(&tire, text).unwrap();
    let file = dir.join("s.toml");
    std::fs::write(
        &file,
        format!(
            r#"tire = {tire:?}
[load]
deflection = "1 in"
[axes]
"plies.crown_angle" = {{ from = "30 deg", to = "42 deg" }}
"inflation.pressure" = {{ from = "16 psi", to = "32 psi" }}
[sampling]
method = "saltelli"
samples = {samples}
seed = 1
"#
        ),
    )
    .unwrap();
    file
}

type Table = HashMap<(String, String), [f64; 9]>;

fn read(path: &Path) -> Table {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "output,axis,S1,S1_low,S1_high,ST,ST_low,ST_high,rows,S1_conf,ST_conf"
    );
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let v: Vec<f64> = f[2..].iter().map(|x| x.parse().unwrap()).collect();
            ((f[0].to_string(), f[1].to_string()), v.try_into().unwrap())
        })
        .collect()
}

const ANGLE: &str = "plies.crown_angle";
const PRESSURE: &str = "inflation.pressure";

#[test]
fn saltelli_sweep_gives_indices_that_match_what_drives_each_output() {
    let tmp = tempfile::tempdir().unwrap();
    let file = sweep_file(tmp.path(), 256);
    let out = tmp.path().join("out");
    let o = common::sweep_ok(&file, &out);
    // N (d + 2) designs
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("1024 designs (1024 this run, 1024 ok"),
        "{err}"
    );
    let o = run_ok(&["sensitivity", out.to_str().unwrap()], &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("from 256 base rows"), "{err}");
    let t = read(&out.join("sensitivity.csv"));
    let get = |o: &str, a: &str| t[&(o.to_string(), a.to_string())];
    // known exactly: pressure_Pa is the pressure axis (S = ST = 1, the angle's 0)
    let p = get("pressure_Pa", PRESSURE);
    assert!(
        (p[0] - 1.0).abs() < 0.02 && (p[3] - 1.0).abs() < 0.02,
        "{p:?}"
    );
    assert_eq!(get("pressure_Pa", ANGLE)[0], 0.0);
    assert_eq!(get("pressure_Pa", ANGLE)[3], 0.0);
    // the netting shape: the cord angle alone
    let r = get("rho_max_width_m", ANGLE);
    assert!((r[0] - 1.0).abs() < 0.02, "{r:?}");
    assert_eq!(get("rho_max_width_m", PRESSURE)[3], 0.0);
    // crown N_s = p (rc^2 - rm^2) / (2 rc) is pressure-driven; the sidewall
    // bulge and interply shear follow the cord angle
    assert!(get("crown_N_s_N_per_m", PRESSURE)[0] > 0.9);
    assert!(get("crown_N_s_N_per_m", ANGLE)[3] < 0.01);
    for o in ["sidewall_bulge_m", "max_interply_shear_Pa"] {
        assert!(get(o, ANGLE)[0] > 0.9, "{o}: {:?}", get(o, ANGLE));
        assert!(get(o, PRESSURE)[3] < 0.05, "{o}: {:?}", get(o, PRESSURE));
    }
    // every index: in [-0.1, 1.1], ST >= S1 less its interval, intervals
    // bracket the estimate, the first orders add up to at most 1
    let mut outputs: Vec<&str> = t.keys().map(|k| k.0.as_str()).collect();
    outputs.sort_unstable();
    outputs.dedup();
    // constant outputs (the safety factors without a strength, the crown
    // radius) have no indices
    assert!(!outputs.contains(&"cord_safety_factor_crown"));
    assert!(outputs.len() >= 25, "{outputs:?}");
    // outputs that take a few values only (located on the tread cells or
    // the stress grid: patch width, the ply and angle of the peak) are step
    // functions, where the first-order estimator is poor; their interval
    // says so (patch width: S1 -2.5 in [-9.1, 4.1] measured)
    let results = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let mut lines = results.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let distinct = |o: &str| {
        let c = header.iter().position(|h| *h == o).unwrap();
        let mut v: Vec<&str> = rows.iter().map(|r| r[c]).collect();
        v.sort_unstable();
        v.dedup();
        v.len()
    };
    let w = get("patch_width_m", ANGLE);
    assert!(distinct("patch_width_m") < 20 && w[2] - w[1] > 1.0, "{w:?}");
    for o in outputs.iter().filter(|o| distinct(o) >= 20) {
        let mut sum = 0.0;
        for a in [ANGLE, PRESSURE] {
            let v = get(o, a);
            assert_eq!(v[6], 256.0);
            assert!((-0.1..=1.1).contains(&v[0]), "{o} {a}: {v:?}");
            assert!((-0.1..=1.1).contains(&v[3]), "{o} {a}: {v:?}");
            assert!(v[1] <= v[0] && v[0] <= v[2], "{o} {a}: {v:?}");
            assert!(v[4] <= v[3] && v[3] <= v[5], "{o} {a}: {v:?}");
            assert!(v[3] >= v[0] - (v[2] - v[1]), "{o} {a}: {v:?}");
            // SALib's _conf (1.96 bootstrap standard deviations) against
            // the percentile interval's half-width: alike where smooth
            for (conf, lo, hi) in [(v[7], v[1], v[2]), (v[8], v[4], v[5])] {
                let half = 0.5 * (hi - lo);
                assert!(
                    conf >= 0.0 && (conf - half).abs() <= 0.35 * half + 1e-9,
                    "{o} {a}: {v:?}"
                );
            }
            sum += v[0];
        }
        assert!(sum <= 1.1, "{o}: sum S1 {sum}");
    }
    let svg = std::fs::read_to_string(out.join("sensitivity.svg")).unwrap();
    // one picture: a row per output and a column per axis, read as labels
    assert!(svg.starts_with("<svg") && svg.contains("Sobol indices of"));
    assert!(svg.contains("crown N s (N/m)") && svg.contains("plies crown angle (deg)"));
    assert!(svg.contains("256 of 256 base rows used"));
    assert!(!svg.contains("crown_N_s_N_per_m"));
    // every cell prints its indices as in the CSV, or flags one outside
    // [0, 1] as noise with its interval, never as a value
    for ((o, a), v) in &t {
        let label = |x: f64| format!("{x:.2}");
        for (name, (e, lo, hi)) in [("S1", (v[0], v[1], v[2])), ("ST", (v[3], v[4], v[5]))] {
            let want = if (0.0..=1.0).contains(&e) {
                format!("{name} {} [{}, {}]", label(e), label(lo), label(hi))
            } else {
                format!("{name} noise [{}, {}]", label(lo), label(hi))
            };
            assert!(svg.contains(&want), "{o} {a}: {want}");
        }
    }

    // one output by name; a failed design drops its base row
    let csv = out.join("results.csv");
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let ncols = lines[0].split(',').count();
    // design 5 = base row 1, point B
    let i = lines.iter().position(|l| l.starts_with("5,")).unwrap();
    let f: Vec<&str> = lines[i].split(',').collect();
    let mut broken = vec![f[0], f[1], f[2]];
    broken.extend(std::iter::repeat_n("", ncols - 4));
    broken.push("loading: a failure");
    lines[i] = broken.join(",");
    std::fs::write(&csv, lines.join("\n") + "\n").unwrap();
    // into its own file (--out): the full table stays as it was
    let full = std::fs::read(out.join("sensitivity.csv")).unwrap();
    let one = out.join("pressure.csv");
    let o = run_ok(
        &[
            "sensitivity",
            out.to_str().unwrap(),
            "--output",
            "pressure_Pa",
            "--resamples",
            "200",
            "--out",
            one.to_str().unwrap(),
        ],
        &[],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("sensitivity: 1 of 256 base rows dropped"),
        "{err}"
    );
    let t = read(&one);
    assert_eq!(t.len(), 2);
    assert_eq!(t[&("pressure_Pa".into(), PRESSURE.into())][6], 255.0);
    assert!(out.join("pressure.svg").is_file());
    assert_eq!(std::fs::read(out.join("sensitivity.csv")).unwrap(), full);
}

#[test]
fn sensitivity_refuses_what_it_cannot_analyse() {
    let tmp = tempfile::tempdir().unwrap();
    let file = sweep_file(tmp.path(), 4);
    let out = tmp.path().join("out");
    common::sweep_ok(&file, &out);
    let dir = out.to_str().unwrap();
    run_fails(
        &["sensitivity", dir, "--output", "load_lbf"],
        "--output: \"load_lbf\" is not an output; outputs are: deflection_m",
    );
    run_fails(
        &["sensitivity", dir, "--resamples", "5"],
        "--resamples: 5 is outside the plausible range [100, 100000]",
    );
    run_fails(
        &["sensitivity", dir, "--out", "indices.txt"],
        "--out: indices.txt: give a .csv file",
    );
    assert!(!out.join("sensitivity.csv").exists());
    // a sweep sampled otherwise
    let text = std::fs::read_to_string(&file)
        .unwrap()
        .replace("\"saltelli\"", "\"sobol\"");
    let other = tmp.path().join("sobol.toml");
    std::fs::write(&other, text).unwrap();
    let o2 = tmp.path().join("o2");
    run_ok(
        &[
            "sweep",
            other.to_str().unwrap(),
            "--out",
            o2.to_str().unwrap(),
        ],
        &[],
    );
    run_fails(
        &["sensitivity", o2.to_str().unwrap()],
        "the sweep was sampled with method = \"sobol\"; Sobol indices need [sampling] method = \"saltelli\"",
    );
    // the sweep file's limits
    let text = std::fs::read_to_string(&file).unwrap();
    let big = tmp.path().join("big.toml");
    std::fs::write(&big, text.replace("samples = 4", "samples = 65537")).unwrap();
    run_fails(
        &["sweep", big.to_str().unwrap()],
        "sampling.samples: saltelli draws its base rows from a Sobol sequence, distinct up to 65536 rows, got 65537",
    );
    std::fs::write(&big, text.replace("samples = 4\n", "")).unwrap();
    run_fails(
        &["sweep", big.to_str().unwrap()],
        "sampling.samples: needed for method saltelli",
    );
}
