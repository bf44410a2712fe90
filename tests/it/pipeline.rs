//! The staged batch pipeline against the per-design reference path: every
//! output column of the shipped sweeps, failing designs kept in their rows,
//! and backend failures (errors, panics, malformed matrices) retried on the
//! CPU and counted.

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use tiresweep::backend::Backend;
use tiresweep::backend::assembly::{self, Assembler, AssemblyError, AssemblyJob, FactorJob};
use tiresweep::model::basis::BasisTables;
use tiresweep::model::energy::HarmonicMatrices;
use tiresweep::solvers::contact::SetEnd;
use tiresweep::solvers::contact::compliance::BlockFactors;
use tiresweep::study::sweep::evaluate::{self, Cache};
use tiresweep::study::sweep::folder::{self, Shard};
use tiresweep::study::sweep::outputs;
use tiresweep::study::sweep::run::{self, RunOptions, Summary};
use tiresweep::study::sweep::space::Space;
use tiresweep::study::sweep::spec::SweepSpec;
use tiresweep::study::sweep::table::{self, Results};

use crate::common;

fn shipped(name: &str) -> SweepSpec {
    tiresweep::study::sweep::load_spec(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("sweeps")
            .join(name),
    )
    .unwrap()
}

fn options(
    out: &Path,
    shard: Shard,
    assembler: Box<dyn Assembler>,
    batch: Option<usize>,
) -> RunOptions {
    RunOptions {
        out: out.to_path_buf(),
        threads: Some(2),
        shard,
        resume: false,
        force: false,
        progress: false,
        assembler,
        batch_size: batch,
    }
}

/// Run through the staged pipeline, then compare every row with the
/// per-design reference [`evaluate::evaluate`]: outputs to 1e-12 relative, the
/// status text exactly. Returns the summary and the number of ok rows.
fn staged_equals_reference(spec: &SweepSpec, opts: &RunOptions) -> (Summary, usize) {
    staged_near_reference(spec, opts, 0.0)
}

/// [`staged_equals_reference`] with outputs within `tol` relative (0: to
/// the bit): for a backend that computes some stage its own way.
fn staged_near_reference(spec: &SweepSpec, opts: &RunOptions, tol: f64) -> (Summary, usize) {
    let summary = run::run(spec, opts).unwrap();
    let dir = folder::shard_dir(&opts.out, opts.shard);
    let results = Results::read(&dir.join("results.csv")).unwrap();
    let columns = table::columns(spec);
    assert_eq!(results.columns, columns);
    let ids = results.ids().unwrap();
    let expected: Vec<usize> = (0..spec.total())
        .filter(|&i| opts.shard.contains(i))
        .collect();
    assert_eq!(ids, expected, "every design of the shard once, in id order");
    let (space, cache) = (Space::new(spec), Cache::default());
    let first_output = 1 + spec.axes.len();
    let status = columns.len() - 1;
    let mut ok = 0;
    for (row, &id) in results.rows.iter().zip(&ids) {
        let reference = evaluate::evaluate(spec, spec.tire_table(&space.values(spec, id)), &cache);
        match reference {
            Ok(values) => {
                assert_eq!(row[status], "ok", "design {id}");
                assert_eq!(values.len(), status - first_output);
                for (k, v) in values.iter().enumerate() {
                    // a figure the design lacks is an empty cell
                    let cell = &row[first_output + k];
                    let got: f64 = if cell.is_empty() {
                        f64::NAN
                    } else {
                        cell.parse().unwrap()
                    };
                    let name = &columns[first_output + k];
                    if v.is_nan() {
                        assert!(got.is_nan(), "design {id} {name}: {got} vs NaN");
                    } else if tol == 0.0 {
                        // to the bit: a design's row depends on it alone
                        assert!(
                            got.to_bits() == v.to_bits(),
                            "design {id} {name}: staged {got} vs reference {v}"
                        );
                    } else {
                        let rel = (got - v).abs() / v.abs().max(1e-300);
                        assert!(
                            got == *v || rel <= tol,
                            "design {id} {name}: staged {got} vs reference {v}"
                        );
                    }
                }
                ok += 1;
            }
            Err(e) => assert_eq!(row[status], e.to_string().replace('\n', " "), "design {id}"),
        }
    }
    (summary, ok)
}

#[test]
fn staged_sweeps_equal_the_per_design_path_on_the_shipped_sweeps() {
    let d = tempfile::tempdir().unwrap();
    // deflection control, a quarter of the grid (ids 0, 4, 8, ...)
    let spec = shipped("cord-angle-plies.toml");
    let shard = Shard { index: 0, count: 4 };
    let opts = options(&d.path().join("a"), shard, Box::new(assembly::Cpu), None);
    let (s, ok) = staged_equals_reference(&spec, &opts);
    assert_eq!(ok, 54);
    assert_eq!(
        (s.backend, s.adapter.as_str(), s.batches_retried_on_cpu),
        ("cpu", "cpu", 0)
    );
    assert_eq!(s.batch_size, 64);
    // load control, batches of 5 so that a partial batch comes last
    let spec = shipped("lhs-cord-rubber.toml");
    let shard = Shard { index: 1, count: 2 };
    let opts = options(&d.path().join("b"), shard, Box::new(assembly::Cpu), Some(5));
    let (s, ok) = staged_equals_reference(&spec, &opts);
    assert_eq!((ok, s.designs_evaluated_this_run), (32, 32));
    // model B outputs too
    let spec = shipped("obstacle-harshness.toml");
    let shard = Shard { index: 0, count: 3 };
    let opts = options(&d.path().join("c"), shard, Box::new(assembly::Cpu), Some(4));
    let (_, ok) = staged_equals_reference(&spec, &opts);
    assert_eq!(ok, 10);
    let r = Results::read(&folder::shard_dir(&opts.out, shard).join("results.csv")).unwrap();
    assert!(r.col("obstacle_peak_fz_N").is_ok());
}

/// The coarse cooper tire of the CLI tests with a sweep over it; `angles` is
/// the crown-angle axis.
fn coarse(dir: &Path, angles: &str) -> SweepSpec {
    let path = common::coarse_tire(dir);
    let text = format!(
        r#"
tire = "{}"
[load]
deflection = "1.0 in"
[axes]
"plies.crown_angle" = {angles}
"plies.count" = [4, 6]
"inflation.pressure" = ["20 psi", "28 psi"]
[sampling]
method = "grid"
[objectives]
max_cord_tension_N = "min"
load_N = "max"
"#,
        path.display()
    );
    let with_obstacle = false;
    SweepSpec::from_str(&text, &outputs::output_names(with_obstacle)).unwrap()
}

#[test]
fn a_design_failing_in_a_batch_keeps_its_row_and_the_others_are_ok() {
    let d = tempfile::tempdir().unwrap();
    // at 26 deg no netting shape reaches the coarse tire's bead point
    let spec = coarse(d.path(), r#"["26 deg", "36 deg", "40 deg"]"#);
    let opts = options(
        &d.path().join("o"),
        Shard::ALL,
        Box::new(assembly::Cpu),
        Some(5),
    );
    let (s, ok) = staged_equals_reference(&spec, &opts);
    assert_eq!((ok, s.designs_failed, s.designs_ok), (8, 4, 8));
    let r = std::fs::read_to_string(opts.out.join("results.csv")).unwrap();
    let failed: Vec<&str> = r.lines().skip(1).filter(|l| !l.ends_with(",ok")).collect();
    assert_eq!(failed.len(), 4);
    assert!(
        failed
            .iter()
            .all(|l| l.contains("no netting shape reaches the bead"))
    );
}

/// A device that fails in the ways a GPU can: call `n` of `assemble_batch`
/// returns an error, panics, or returns too few or non-finite matrices
/// (by `mode[n]`); every other call is the CPU backend.
struct Flaky {
    modes: Vec<&'static str>,
    calls: AtomicUsize,
}

impl Assembler for Flaky {
    fn kind(&self) -> tiresweep::backend::Kind {
        tiresweep::backend::Kind::Gpu
    }
    fn device(&self) -> String {
        "flaky test device".into()
    }
    fn assemble_batch(
        &self,
        basis: &BasisTables,
        jobs: &[AssemblyJob<'_>],
    ) -> Result<Vec<Arc<HarmonicMatrices>>, AssemblyError> {
        let n = self.calls.fetch_add(1, Ordering::SeqCst);
        let m = assembly::Cpu.assemble_batch(basis, jobs)?;
        spoiled(self.modes.get(n), m, |m| {
            Arc::make_mut(&mut m[0]).p[2][(1, 1)] = f64::NAN
        })
    }
}

/// A backend's result as `mode` spoils it: an error, a panic, one item
/// short, or `nan` applied; anything else (or none) leaves it as it is.
fn spoiled<T>(
    mode: Option<&&str>,
    mut v: Vec<T>,
    nan: impl FnOnce(&mut Vec<T>),
) -> Result<Vec<T>, AssemblyError> {
    match mode.copied().unwrap_or("ok") {
        "error" => {
            return Err(AssemblyError {
                backend: "gpu".into(),
                message: "device lost".into(),
            });
        }
        "panic" => panic!("shader validation failed"),
        "short" => {
            v.pop();
        }
        "nan" => nan(&mut v),
        _ => {}
    }
    Ok(v)
}

#[test]
fn backend_failures_are_retried_on_the_cpu_and_counted() {
    let d = tempfile::tempdir().unwrap();
    let spec = coarse(d.path(), r#"{ from = "34 deg", to = "40 deg", steps = 3 }"#);
    // 12 designs in batches of 4: three batches, two assembly calls each,
    // in order (stage 1, stage 2) per batch, two batches in flight
    let flaky = Flaky {
        modes: vec!["ok", "error", "panic", "ok", "short", "nan"],
        calls: AtomicUsize::new(0),
    };
    let opts = options(&d.path().join("o"), Shard::ALL, Box::new(flaky), Some(4));
    let (s, ok) = staged_equals_reference(&spec, &opts);
    assert_eq!(ok, 12);
    assert_eq!(s.designs_failed, 0);
    assert_eq!(
        (s.backend, s.adapter.as_str()),
        ("gpu", "flaky test device")
    );
    // batch 2 failed twice (both assemblies) and counts once
    assert_eq!(s.batches_retried_on_cpu, 3);
    let reasons = s.retry_reasons.join("\n");
    for needle in [
        "stage-2 assembly of designs 0..=3: gpu backend: device lost; retried on the CPU",
        "stage-1 assembly of designs 4..=7: gpu backend panicked: shader validation failed",
        "stage-1 assembly of designs 8..=11: gpu backend returned 3 matrices for 4 designs",
        "stage-2 assembly of designs 8..=11: gpu backend: the matrices of design 0 of the batch have the wrong shape or are not finite",
    ] {
        assert!(reasons.contains(needle), "{needle:?} not in\n{reasons}");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(opts.out.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(json["batches_retried_on_cpu"], 3);
    assert_eq!(json["adapter"], "flaky test device");
}

/// A backend that factors on its "device", forms the cell compliance and
/// solves the contact there (the CPU reference of the kernels,
/// `BlockFactors::of`, `with_cells` and `active_set`) whose n-th factor
/// call errs, panics, returns too few factor sets, or NaN factors and
/// forces and a contact that did not settle (by `modes[n]`).
struct FlakyFactors {
    modes: Vec<&'static str>,
    calls: AtomicUsize,
}

impl Assembler for FlakyFactors {
    fn kind(&self) -> tiresweep::backend::Kind {
        tiresweep::backend::Kind::Gpu
    }
    fn device(&self) -> String {
        "flaky factoring device".into()
    }
    fn assemble_batch(
        &self,
        basis: &BasisTables,
        jobs: &[AssemblyJob<'_>],
    ) -> Result<Vec<Arc<HarmonicMatrices>>, AssemblyError> {
        assembly::Cpu.assemble_batch(basis, jobs)
    }
    fn device_stages(&self) -> &'static [&'static str] {
        use assembly::stage;
        &[
            stage::ASSEMBLE,
            stage::FACTOR,
            stage::COMPLIANCE,
            stage::CONTACT,
        ]
    }
    fn factor_batch(
        &self,
        basis: &BasisTables,
        jobs: &[FactorJob<'_>],
    ) -> Result<Vec<BlockFactors>, AssemblyError> {
        let n = self.calls.fetch_add(1, Ordering::SeqCst);
        let f = assembly::Cpu.factor_batch(basis, jobs)?;
        spoiled(self.modes.get(n), f, |f| {
            f[1].z[3] = f64::NAN;
            let (forces, _) = f[2].contact.as_mut().expect("a contact solved");
            forces.forces[5] = f64::NAN;
            // a contact that did not settle: the CPU solves it again
            f[3].contact.as_mut().expect("a contact solved").1 = SetEnd::Unsettled;
        })
    }
}

/// The factor stage's seam: designs factored on the "device" give the
/// per-design path's rows to round-off; a factor call that fails leaves its
/// designs to be factored on the CPU, and unusable factors their design
/// alone, counted in `designs_finished_on_cpu` and named in the reasons;
/// `device_stages` says what ran there.
#[test]
fn factor_failures_are_finished_on_the_cpu_and_counted() {
    let d = tempfile::tempdir().unwrap();
    let spec = coarse(d.path(), r#"{ from = "34 deg", to = "40 deg", steps = 5 }"#);
    // 20 designs in batches of 4: five batches, one factor call each
    let flaky = FlakyFactors {
        modes: vec!["ok", "error", "panic", "short", "nan"],
        calls: AtomicUsize::new(0),
    };
    let opts = options(&d.path().join("o"), Shard::ALL, Box::new(flaky), Some(4));
    let (s, ok) = staged_near_reference(&spec, &opts, 1e-9);
    assert_eq!((ok, s.designs_failed), (20, 0));
    assert_eq!(
        s.device_stages,
        ["assemble", "factor", "compliance", "contact"]
    );
    // three whole batches, the designs whose factors and contact forces
    // are NaN, and the one whose contact did not settle
    assert_eq!(
        (s.batches_retried_on_cpu, s.designs_finished_on_cpu),
        (4, 15)
    );
    let reasons = s.retry_reasons.join("\n");
    for needle in [
        "stage-2 assembly and factoring of designs 4..=7: gpu backend: device lost; factored on the CPU",
        "of designs 8..=11: gpu backend panicked: shader validation failed",
        "of designs 12..=15: gpu backend returned 3 factor sets for 4 designs",
        "stage-2 factoring of design 17: gpu backend: its factors have the wrong shape or are not finite; factored on the CPU",
        "stage-2 factoring of design 18: gpu backend: its factors have the wrong shape or are not finite",
    ] {
        assert!(reasons.contains(needle), "{needle:?} not in\n{reasons}");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(opts.out.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(json["designs_finished_on_cpu"], 15);
    assert_eq!(
        json["device_stages"],
        serde_json::json!(["assemble", "factor", "compliance", "contact"])
    );
    for st in ["prepare", "assemble", "inflate", "solve"] {
        assert!(
            json["stage_seconds"][st]["host"].as_f64().unwrap() >= 0.0,
            "{json}"
        );
    }
}

/// The adapter to run the GPU tests on: any with f64, a software one
/// included (named through WGPU_ADAPTER_NAME, as a user would). None, with a
/// visible message, when there is none, unless TIRESWEEP_REQUIRE_GPU=1.
fn test_adapter() -> Option<String> {
    match tiresweep::backend::gpu::selected_adapter(true) {
        Ok(a) => Some(a.name),
        Err(e) => {
            if std::env::var("TIRESWEEP_REQUIRE_GPU").is_ok_and(|v| v == "1") {
                panic!("TIRESWEEP_REQUIRE_GPU=1 but no GPU adapter with f64: {e}");
            }
            eprintln!("skipped: no GPU adapter ({e})");
            None
        }
    }
}

#[test]
fn backend_choice_follows_the_adapters_found() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("o");
    let sweep = concat!(env!("CARGO_MANIFEST_DIR"), "/sweeps/cord-angle-plies.toml");
    let args = [
        "sweep",
        sweep,
        "--out",
        out.to_str().unwrap(),
        "--backend",
        "gpu",
        "--shard",
        "0/50",
    ];
    match tiresweep::backend::gpu::selected_adapter(false) {
        // no hardware adapter: --backend gpu says why, writes nothing, and
        // auto is the CPU (never a software device unless named)
        Err(e) => {
            let why = e.to_string();
            common::run_fails(&args, &format!("--backend gpu: {why}"));
            assert!(!out.exists());
            let a = tiresweep::backend::assembler_for(Backend::Auto).unwrap();
            assert_eq!((a.kind().name(), a.device()), ("cpu", "cpu".to_string()));
        }
        Ok(hw) => {
            let a = tiresweep::backend::assembler_for(Backend::Auto).unwrap();
            assert_eq!((a.kind().name(), a.device()), ("gpu", hw.name));
        }
    }
    let a = tiresweep::backend::assembler_for(Backend::Cpu).unwrap();
    assert_eq!((a.kind().name(), a.device()), ("cpu", "cpu".to_string()));
}

/// End to end through the binary, on each shipped sweep (deflection
/// control, load control, model B): every output column agrees between
/// `--backend cpu` and `--backend gpu` to 1e-9 relative, the status and the
/// discrete columns exactly, and summary.json names the backend, the
/// adapter and the stages that ran on the device, none finished on the CPU.
#[test]
#[ignore = "needs a GPU adapter with f64 (Mesa llvmpipe will do): cargo test --locked -- --include-ignored"]
fn gpu_and_cpu_sweeps_agree_in_every_column() {
    let Some(adapter) = test_adapter() else {
        return;
    };
    let d = tempfile::tempdir().unwrap();
    let (mut worst, mut cells) = (0.0f64, 0);
    for (name, shard) in [
        ("lhs-cord-rubber", "0/4"),
        ("cord-angle-plies", "1/4"),
        ("obstacle-harshness", "0/3"),
    ] {
        let sweep = format!("{}/sweeps/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        let mut tables = vec![];
        for backend in ["cpu", "gpu"] {
            let out = d.path().join(format!("{name}-{backend}"));
            common::run_ok(
                &[
                    "sweep",
                    &sweep,
                    "--out",
                    out.to_str().unwrap(),
                    "--backend",
                    backend,
                    "--shard",
                    shard,
                ],
                &[("WGPU_ADAPTER_NAME", adapter.as_str())],
            );
            let (i, n) = shard.split_once('/').unwrap();
            let out = out.join(format!("shard-{i}-of-{n}"));
            let json: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                    .unwrap();
            assert_eq!(json["backend"], backend);
            assert_eq!(json["batches_retried_on_cpu"], 0, "{json}");
            assert_eq!(json["designs_finished_on_cpu"], 0, "{json}");
            // the contact on the device under deflection control only
            let stages = match (backend, name) {
                ("gpu", "lhs-cord-rubber") => {
                    serde_json::json!(["assemble", "factor", "compliance"])
                }
                ("gpu", _) => serde_json::json!(["assemble", "factor", "compliance", "contact"]),
                _ => serde_json::json!([]),
            };
            assert_eq!(json["device_stages"], stages, "{name}");
            // host seconds for every stage; device seconds for the device
            // stages, llvmpipe having timestamp queries
            let seconds = &json["stage_seconds"];
            let all = [
                "prepare",
                "assemble",
                "inflate",
                "factor",
                "compliance",
                "contact",
                "solve",
            ];
            for st in all {
                assert!(seconds[st]["host"].as_f64().unwrap() >= 0.0, "{json}");
                let device = &seconds[st]["device"];
                let ran = stages.as_array().unwrap().iter().any(|s| s == st);
                match (backend, st) {
                    ("gpu", "assemble" | "factor" | "compliance" | "contact") if ran => {
                        assert!(device.as_f64().unwrap() > 0.0, "{json}")
                    }
                    _ => assert!(device.is_null(), "{json}"),
                }
            }
            if backend == "gpu" {
                assert_eq!(json["adapter"], adapter.as_str());
            }
            tables.push(Results::read(&out.join("results.csv")).unwrap());
        }
        let (cpu, gpu) = (&tables[0], &tables[1]);
        assert_eq!(cpu.columns, gpu.columns);
        assert_eq!(cpu.rows.len(), gpu.rows.len());
        for (a, b) in cpu.rows.iter().zip(&gpu.rows) {
            for ((col, x), y) in cpu.columns.iter().zip(a).zip(b) {
                match (x.parse::<f64>(), y.parse::<f64>()) {
                    (Ok(x), Ok(y)) if x.is_finite() => {
                        let rel = (x - y).abs() / x.abs().max(1e-300);
                        let rel = if x == y { 0.0 } else { rel };
                        assert!(rel <= 1e-9, "{name} {col}: cpu {x} vs gpu {y}");
                        worst = worst.max(rel);
                        cells += 1;
                    }
                    _ => assert_eq!(x, y, "{name} {col}"),
                }
            }
        }
    }
    eprintln!("largest relative difference cpu vs gpu over {cells} values: {worst:.2e}");
}

/// `benches/device.sh`, the benchmark a GPU machine runs, runs here on the
/// software device (a shard of the shipped sweeps, a small generated one)
/// and gives its table: a row per sweep, the factor stage on the device,
/// nothing finished on the CPU, the backends within 1e-9 and no discrete
/// mismatch. So the script is ready for the first GPU machine it meets.
#[test]
#[ignore = "needs a GPU adapter with f64 (Mesa llvmpipe will do): cargo test --locked -- --include-ignored"]
fn device_benchmark_runs_and_reports_parity() {
    let Some(adapter) = test_adapter() else {
        return;
    };
    let d = tempfile::tempdir().unwrap();
    let out = std::process::Command::new("sh")
        .arg("benches/device.sh")
        .arg(env!("CARGO_BIN_EXE_tiresweep"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("DEVICE_DESIGNS", "24")
        .env("DEVICE_SHARD", "0/16")
        .env("WGPU_ADAPTER_NAME", &adapter)
        .env("OUT", d.path())
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let table = std::fs::read_to_string(d.path().join("device-table.md")).unwrap();
    assert!(table.contains(&adapter), "{table}");
    let rows: Vec<Vec<&str>> = table
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| sweep"))
        .map(|l| l.split('|').map(str::trim).collect())
        .collect();
    let names: Vec<&str> = rows.iter().map(|r| r[1]).collect();
    assert_eq!(
        names,
        ["cord-angle-plies", "lhs-cord-rubber", "generated"],
        "{table}"
    );
    for r in &rows {
        // device seconds of the device stages, llvmpipe timing them; the
        // contact runs there under deflection control only
        let contact = r[1] != "lhs-cord-rubber";
        let device: Vec<&str> = r[7].split(' ').collect();
        assert_eq!(device.len(), 4, "{table}");
        for (i, t) in device.iter().enumerate() {
            match t.parse::<f64>() {
                Ok(t) => assert!(t > 0.0 && (i < 3 || contact), "{table}"),
                Err(_) => assert!(*t == "null" && i == 3 && !contact, "{table}"),
            }
        }
        let stages = match contact {
            true => "[assemble,factor,compliance,contact]",
            false => "[assemble,factor,compliance]",
        };
        assert_eq!(r[8], stages, "{table}");
        assert_eq!(r[9], "0", "{table}");
        let worst: f64 = r[10].parse().unwrap();
        assert!(worst <= 1e-9, "{table}");
        assert_eq!(r[11], "0", "{table}");
    }
    assert_eq!(rows[2][2], "24", "{table}");
}
