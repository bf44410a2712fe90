//! Several load cases per design (`[load]` with a list): each case's
//! columns are what a one-case sweep at that case writes, tagged `_caseK`
//! before the unit; objectives and constraints name any case's column.

use crate::common::*;
use std::collections::BTreeMap;
use std::path::Path;

/// A sweep of the coarse tire over two axes at `load` (a `[load]` line).
fn sweep_file(dir: &Path, name: &str, load: &str, tail: &str) -> std::path::PathBuf {
    let tire = coarse_tire(dir);
    let file = dir.join(name);
    std::fs::write(
        &file,
        format!(
            "tire = {:?}\n[load]\n{load}\n[axes]\n\"plies.crown_angle\" = {{ from = \"32 deg\", to = \"40 deg\", steps = 3 }}\n\"plies.count\" = [4, 6]\n{tail}",
            tire.to_str().unwrap()
        ),
    )
    .unwrap();
    file
}

const OBJECTIVES: &str = "[objectives]\nmax_cord_tension_crown_N = \"min\"\nload_N = \"max\"\n";

fn rows(dir: &Path) -> Vec<BTreeMap<String, String>> {
    csv_file(&dir.join("results.csv"))
}

#[test]
fn each_case_writes_what_a_one_case_sweep_at_it_writes() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let two = sweep_file(
        d,
        "two.toml",
        "deflection = [\"0.5 in\", \"1.0 in\"]",
        "[objectives]\nmax_cord_tension_crown_case2_N = \"min\"\nload_case1_N = \"max\"\n[constraints]\nload_case2_N = { min = \"1000 lbf\" }\n",
    );
    let cases = [
        sweep_file(d, "half.toml", "deflection = \"0.5 in\"", OBJECTIVES),
        sweep_file(d, "one.toml", "deflection = \"1.0 in\"", OBJECTIVES),
    ];
    sweep_ok(&two, &d.join("two"));
    let multi = rows(&d.join("two"));
    assert_eq!(multi.len(), 6);
    for (k, file) in cases.iter().enumerate() {
        let out = d.join(format!("case{}", k + 1));
        sweep_ok(file, &out);
        let single = rows(&out);
        for (m, s) in multi.iter().zip(&single) {
            let mut loaded = 0;
            for (name, v) in s {
                match m.get(name) {
                    // the inflated state and the axes: once, the same
                    Some(mv) => assert_eq!(mv, v, "{name}"),
                    // a loaded figure: this case's column, to the bit
                    None => {
                        let t = tagged(name, k + 1);
                        assert_eq!(m.get(&t), Some(v), "design {}: {t}", s["design_id"]);
                        loaded += 1;
                    }
                }
            }
            assert!(loaded > 20, "{loaded} loaded columns");
        }
    }
    // the front is over the named cases' columns, the constraint applied
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("two/summary.json")).unwrap())
            .unwrap();
    let removed = summary["constraint_removed"]["load_case2_N"]
        .as_u64()
        .unwrap();
    let below = multi
        .iter()
        .filter(|r| r["load_case2_N"].parse::<f64>().unwrap() < 1000.0 * 4.448_221_615_260_5)
        .count();
    assert_eq!(removed as usize, below);
    // the exported design names both cases' `load` flags
    let o = run_ok(
        &["design", d.join("two").to_str().unwrap(), "--id", "1"],
        &[],
    );
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("load_case2_N"), "{text}");
}

/// `name` as case `k`'s column: `_caseK` before the SI unit ending.
fn tagged(name: &str, k: usize) -> String {
    for unit in ["_N_per_m", "_m2", "_Pa", "_rad", "_N", "_m", "_J"] {
        if let Some(stem) = name.strip_suffix(unit) {
            return format!("{stem}_case{k}{unit}");
        }
    }
    format!("{name}_case{k}")
}

#[test]
fn load_case_lists_and_their_names_are_checked() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let out = d.join("out");
    for (load, tail, needle) in [
        (
            "deflection = []",
            OBJECTIVES,
            "load.deflection: give 1 to 64 load cases, got 0",
        ),
        (
            "deflection = [\"0.5 in\", \"9 m\"]",
            OBJECTIVES,
            "load.deflection[1]",
        ),
        (
            "load = [\"500 lbf\", 0.5]",
            OBJECTIVES,
            "load.load[1]: load.load: 0.5 is outside",
        ),
        // with two cases the names carry the case
        (
            "deflection = [\"0.5 in\", \"1 in\"]",
            OBJECTIVES,
            "\"max_cord_tension_crown_N\" is not an output",
        ),
        (
            "deflection = [\"0.5 in\", \"1 in\"]",
            "[objectives]\nload_case3_N = \"max\"\n",
            "load_case3_N",
        ),
    ] {
        let f = sweep_file(d, "bad.toml", load, tail);
        run_fails(
            &["sweep", f.to_str().unwrap(), "--out", out.to_str().unwrap()],
            needle,
        );
        assert!(!out.exists());
    }
}
