//! Property-based fuzzing of everything a user can write: tire files, flags
//! and sweep files, generated around the embedded cooper tire with extreme,
//! malformed and missing values. The invariants, for every input:
//! - exit 0 with finite outputs (no NaN, no null in the JSON), or exit 2 with
//!   an `error:` line that names a tire key, a sweep key or a flag (for an
//!   edited tire file, one of the keys it edited, or `--deflection` for a
//!   solve that fails there);
//! - never a panic, never a signal;
//! - no output file changed when the command fails;
//! - bounded time (a run past [`TIME_LIMIT`] is a failure).
//!
//! CI runs a small budget (`PROPTEST_CASES`, default below). A long campaign:
//! `PROPTEST_CASES=2000 cargo test --release --test it fuzz:: -- --nocapture`
//! (proptest shrinks a failure to a minimal input and prints it).

use proptest::prelude::*;
use proptest::test_runner::Config;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// No command of these tests may run longer (seconds; the slowest legitimate
/// input here, the finest discretisation the ranges allow, takes a few).
const TIME_LIMIT: Duration = Duration::from_secs(120);

/// The seeds of earlier failures, replayed before new cases (checked in).
const REGRESSIONS: &str = "tests/it/fuzz.proptest-regressions";

/// Cases per property when `PROPTEST_CASES` is not set.
const DEFAULT_CASES: u32 = 24;

fn config() -> Config {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(DEFAULT_CASES);
    Config {
        cases,
        // a failure's seed is written to the checked-in regressions file and
        // replayed first on every later run, so that a failure in CI replays
        // on any machine (the tests run in the package root)
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::Direct(REGRESSIONS),
        )),
        ..Config::default()
    }
}

/// The tire keys fuzzed: (section, key, unit of the default, default value).
const TIRE_KEYS: &[(&str, &str, &str, f64)] = &[
    ("carcass", "crown_radius", "in", 13.6),
    ("carcass", "bead_radius", "in", 7.6),
    ("carcass", "bead_half_width", "in", 2.5),
    ("plies", "crown_angle", "deg", 36.0),
    ("plies", "cord_modulus", "GPa", 3.4),
    ("plies", "cord_diameter", "mm", 0.66),
    ("plies", "end_count", "/in", 23.0),
    ("plies", "gauge", "mm", 1.0),
    ("rubber", "shear_modulus", "MPa", 1.0),
    ("rubber", "poisson", "", 0.5),
    ("tread", "crown_thickness", "mm", 11.0),
    ("tread", "width", "in", 5.0),
    ("tread", "surface_radius", "in", 10.0),
    ("tread", "modulus", "MPa", 6.0),
    ("tread", "land_ratio", "", 0.7),
    ("inflation", "pressure", "psi", 20.0),
];

/// Integer keys: (section, key, default).
const COUNT_KEYS: &[(&str, &str, i64)] = &[
    ("plies", "count", 4),
    ("model", "meridional_terms", 16),
    ("model", "harmonics", 32),
    ("model", "quadrature_points", 48),
    ("model", "tread_cells_s", 8),
    ("model", "tread_cells_theta", 24),
];

/// What one generated edit does to a key.
#[derive(Clone, Debug)]
enum Edit {
    /// A quantity: value times the default's scale, in the default's unit
    /// or a unit given here.
    Quantity(String),
    Integer(i64),
    Float(f64),
    Delete,
}

/// Extreme and ordinary numbers, as text a user could type.
fn number_text() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("0".to_string()),
        Just("-1".to_string()),
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("1e300".to_string()),
        Just("1e-300".to_string()),
        Just("1e30".to_string()),
        Just("1e-30".to_string()),
        (-3.0f64..3.0).prop_map(|e| format!("{}", 10f64.powf(e))),
    ]
}

/// A quantity edit: a scale of the default (log-uniform over 6 decades), or
/// an extreme number, in the key's own unit, SI, a wrong unit or garbage.
fn quantity(unit: &'static str, default: f64) -> impl Strategy<Value = Edit> {
    prop_oneof![
        3 => (-3.0f64..3.0).prop_map(move |e| Edit::Quantity(format!(
            "{} {unit}",
            default * 10f64.powf(e)
        ))),
        2 => number_text().prop_map(move |n| Edit::Quantity(format!("{n} {unit}"))),
        1 => number_text().prop_map(|n| Edit::Quantity(format!("{n} furlong"))),
        1 => (-1e6f64..1e6).prop_map(Edit::Float),
        1 => Just(Edit::Quantity("twenty".into())),
        1 => Just(Edit::Delete),
    ]
}

fn integer(default: i64) -> impl Strategy<Value = Edit> {
    prop_oneof![
        3 => (0i64..=3 * default).prop_map(Edit::Integer),
        2 => prop_oneof![
            Just(0i64),
            Just(-1),
            Just(1),
            Just(3),
            Just(1_000_000),
            Just(i64::MAX),
            Just(i64::MIN)
        ]
        .prop_map(Edit::Integer),
        1 => Just(Edit::Float(2.5)),
        1 => Just(Edit::Delete),
    ]
}

/// One key of the tire and its edit.
fn tire_edit() -> impl Strategy<Value = (String, String, Edit)> {
    let q = (0..TIRE_KEYS.len()).prop_flat_map(|i| {
        let (sec, key, unit, def) = TIRE_KEYS[i];
        quantity(unit, def).prop_map(move |e| (sec.to_string(), key.to_string(), e))
    });
    let c = (0..COUNT_KEYS.len()).prop_flat_map(|i| {
        let (sec, key, def) = COUNT_KEYS[i];
        integer(def).prop_map(move |e| (sec.to_string(), key.to_string(), e))
    });
    prop_oneof![3 => q, 1 => c]
}

/// The cooper tire with the edits applied.
fn tire_text(edits: &[(String, String, Edit)]) -> String {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/tires/cooper-8.00-14.toml"),
    )
    .expect("embedded tire file");
    let mut t: toml::Table = text.parse().expect("embedded tire parses");
    for (sec, key, edit) in edits {
        let section = t
            .entry(sec.clone())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            .as_table_mut()
            .expect("sections are tables");
        match edit {
            Edit::Quantity(s) => {
                section.insert(key.clone(), toml::Value::String(s.clone()));
            }
            Edit::Integer(i) => {
                section.insert(key.clone(), toml::Value::Integer(*i));
            }
            Edit::Float(f) => {
                section.insert(key.clone(), toml::Value::Float(*f));
            }
            Edit::Delete => {
                section.remove(key);
            }
        }
    }
    toml::to_string(&t).expect("table serialises")
}

/// What a run did.
struct Ran {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

/// Run the binary with a time limit (killed past it: a failure).
fn run_limited(args: &[&str], dir: &Path) -> Ran {
    let mut child = Command::new(env!("CARGO_BIN_EXE_tiresweep"))
        .args(args)
        .current_dir(dir)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("JOB_COMPLETION_INDEX")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("binary starts");
    let start = Instant::now();
    // Drain the pipes on threads so a chatty child never blocks on them.
    let mut out = child.stdout.take().expect("stdout");
    let mut err = child.stderr.take().expect("stderr");
    let t_out = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut out, &mut s).ok();
        s
    });
    let t_err = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut err, &mut s).ok();
        s
    });
    let status = loop {
        if let Some(s) = child.try_wait().expect("wait") {
            break s;
        }
        if start.elapsed() > TIME_LIMIT {
            child.kill().ok();
            child.wait().ok();
            panic!("{args:?}: still running after {TIME_LIMIT:?}");
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    Ran {
        code: status.code(),
        stdout: t_out.join().unwrap_or_default(),
        stderr: t_err.join().unwrap_or_default(),
    }
}

/// Every number in the JSON document is finite and nothing is null (serde
/// writes a NaN as null).
fn all_finite(v: &serde_json::Value, path: &str) -> Result<(), String> {
    match v {
        serde_json::Value::Null => Err(format!("{path} is null")),
        serde_json::Value::Number(n) => match n.as_f64() {
            Some(x) if x.is_finite() => Ok(()),
            _ => Err(format!("{path} = {n}")),
        },
        serde_json::Value::Array(a) => a
            .iter()
            .enumerate()
            .try_for_each(|(i, x)| all_finite(x, &format!("{path}[{i}]"))),
        serde_json::Value::Object(m) => m
            .iter()
            .try_for_each(|(k, x)| all_finite(x, &format!("{path}.{k}"))),
        _ => Ok(()),
    }
}

/// Does the message name a key or a flag: `section.key` of a tire or sweep
/// file, or `--flag`?
fn names_key_or_flag(err: &str) -> bool {
    let tire = TIRE_KEYS
        .iter()
        .map(|k| (k.0, k.1))
        .chain(COUNT_KEYS.iter().map(|k| (k.0, k.1)))
        .any(|(s, k)| err.contains(&format!("{s}.{k}")));
    tire || err.contains("--")
        || [
            "carcass.",
            "plies.",
            "rubber.",
            "tread.",
            "model.",
            "inflation.",
            "load.",
            "axes",
            "sampling",
            "objectives",
            "constraints",
            "obstacle",
        ]
        .iter()
        .any(|k| err.contains(k))
}

/// The common invariants of one run, with `outputs` files that must stay as
/// they were on failure.
fn check_run(ran: &Ran, args: &[&str], outputs: &[(&Path, &str)]) -> Result<(), TestCaseError> {
    let ctx = format!("{args:?}\nstdout: {}\nstderr: {}", ran.stdout, ran.stderr);
    prop_assert!(!ran.stderr.contains("panicked"), "panic: {ctx}");
    match ran.code {
        Some(0) => {
            if args.contains(&"json") {
                let v: serde_json::Value = serde_json::from_str(&ran.stdout)
                    .map_err(|e| TestCaseError::fail(format!("bad JSON {e}: {ctx}")))?;
                all_finite(&v, "").map_err(|e| TestCaseError::fail(format!("{e}: {ctx}")))?;
            }
        }
        // a sweep that ran but in which every design failed: the grouped
        // reasons, then the error; its rows are kept (README "What a sweep
        // writes")
        Some(2) if ran.stderr.contains("\nerror: every one of the ") => {
            prop_assert!(
                ran.stderr.contains(" designs, by reason (numbers as #):"),
                "no reasons: {ctx}"
            );
        }
        Some(2) => {
            prop_assert!(ran.stderr.starts_with("error:"), "no error line: {ctx}");
            prop_assert!(
                names_key_or_flag(&ran.stderr),
                "error names no key or flag: {ctx}"
            );
            for (path, before) in outputs {
                let now = std::fs::read_to_string(path).unwrap_or_default();
                prop_assert_eq!(
                    &now,
                    before,
                    "{} changed on failure: {}",
                    path.display(),
                    ctx
                );
            }
        }
        other => prop_assert!(false, "exit {other:?}: {ctx}"),
    }
    Ok(())
}

const SENTINEL: &str = "sentinel: must survive a failing command\n";

proptest! {
    #![proptest_config(config())]

    /// Tire files with one or two keys edited, loaded at 1 in with a
    /// footprint file that must survive a failure.
    #[test]
    fn tire_files(edits in prop::collection::vec(tire_edit(), 1..=2)) {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("t.toml"), tire_text(&edits)).unwrap();
        let fp = dir.path().join("fp.csv");
        std::fs::write(&fp, SENTINEL).unwrap();
        let args = ["load", "--tire", "t.toml", "--deflection", "1 in", "--format", "json", "--footprint", "fp.csv"];
        let ran = run_limited(&args, dir.path());
        check_run(&ran, &args, &[(&fp, SENTINEL)])?;
        // a refused tire names a key it edited (the flag, for a solve that
        // fails at the deflection), not just any key (issue 25)
        if ran.code == Some(2) {
            let named = edits.iter().any(|(sec, key, _)| ran.stderr.contains(&format!("{sec}.{key}")));
            prop_assert!(
                named || ran.stderr.contains("--deflection"),
                "names none of the edited keys {:?}: {}",
                edits.iter().map(|e| format!("{}.{}", e.0, e.1)).collect::<Vec<_>>(),
                ran.stderr
            );
        }
    }

    /// Flags of the single-design commands with extreme or malformed values.
    #[test]
    fn flags(
        which in 0usize..6,
        a in number_text(),
        unit in prop::sample::select(vec!["in", "psi", "lbf", "PSI", "mm", "deg", "", "N", "ft/s", "s"]),
    ) {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("o.csv");
        std::fs::write(&out, SENTINEL).unwrap();
        let v = format!("{a} {unit}");
        let args: Vec<&str> = match which {
            0 => vec!["load", "--deflection", &v, "--format", "json", "--footprint", "o.csv"],
            1 => vec!["load", "--load", &v, "--format", "json", "--footprint", "o.csv"],
            2 => vec!["inflate", "--pressure", &v, "--format", "json"],
            3 => vec!["curve", "--to", &v, "--steps", "3", "--out", "o.csv"],
            4 => vec!["curve", "--steps", &a, "--out", "o.csv"],
            _ => vec!["obstacle", "--speed", &v, "--format", "json", "--out", "o.csv"],
        };
        let ran = run_limited(&args, dir.path());
        check_run(&ran, &args, &[(&out, SENTINEL)])?;
    }

    /// Sweep files with generated axes, sampling and constraints, on a
    /// coarse discretisation so each design is quick.
    #[test]
    fn sweep_files(
        angle in prop_oneof![Just("\"30 deg\"".to_string()), number_text().prop_map(|n| format!("\"{n} deg\""))],
        count in prop_oneof![Just("2".to_string()), Just("3".to_string()), Just("-4".to_string()), Just("1000000".to_string())],
        method in prop::sample::select(vec!["grid", "lhs", "sobol", "random"]),
        samples in prop_oneof![Just(4i64), Just(0), Just(-1), Just(1 << 40)],
        cmin in number_text(),
        deflection in prop_oneof![Just("\"0.5 in\"".to_string()), number_text().prop_map(|n| format!("\"{n} in\""))],
    ) {
        let dir = tempfile::tempdir().unwrap();
        let sweep = format!(
            "tire = \"cooper-8.00-14\"\n\
             [load]\ndeflection = {deflection}\n\
             [axes]\n\"plies.crown_angle\" = {{ from = {angle}, to = \"40 deg\", steps = 2 }}\n\
             \"plies.count\" = [4, {count}]\n\
             \"model.meridional_terms\" = [8]\n\"model.harmonics\" = [8]\n\
             [sampling]\nmethod = \"{method}\"\nsamples = {samples}\nseed = 1\n\
             [objectives]\nload_N = \"max\"\n\
             [constraints]\nload_N = {{ min = {cmin} }}\n"
        );
        std::fs::write(dir.path().join("s.toml"), &sweep).unwrap();
        let args = ["sweep", "s.toml", "--out", "o", "--threads", "1"];
        let ran = run_limited(&args, dir.path());
        check_run(&ran, &args, &[])?;
        let results = dir.path().join("o/results.csv");
        // a sweep that ran but in which every design failed exits 2 and
        // keeps its rows (each with its reason); a refused one writes none
        let all_failed = ran.stderr.contains("designs failed (reasons above");
        if ran.code == Some(2) && !all_failed {
            prop_assert!(!results.exists(), "a refused sweep left {}: {}", results.display(), ran.stderr);
        } else {
            // every row is ok or carries its own error; the ids are distinct
            let text = std::fs::read_to_string(&results).unwrap();
            let ids: Vec<&str> = text.lines().skip(1).map(|l| l.split(',').next().unwrap()).collect();
            let mut unique = ids.clone();
            unique.sort();
            unique.dedup();
            prop_assert_eq!(unique.len(), ids.len(), "repeated design ids: {}", sweep);
            if all_failed {
                prop_assert!(
                    text.lines().skip(1).all(|l| !l.ends_with(",ok")),
                    "exit 2 for all failed, but a row is ok: {}", sweep
                );
            }
        }
    }
}
