//! Per-stage timings of the staged sweep pipeline (docs/performance.md):
//! prepare, assemble (both passes) and solve (inflation + loading) per design,
//! for batches of 1, 64, 1024 and 8192 designs of a sweep file (its ids
//! cycled when the batch is larger than the sweep), stages run one after the
//! other so that each is timed alone.
//!
//! `cargo run --release --example pipeline -- [SWEEP] [--backend auto|cpu|gpu]
//! [--threads N] [--sizes 1,64,1024,8192]` (default: the README sweep,
//! sweeps/cord-angle-plies.toml, on the CPU with 2 threads).

use std::time::Instant;
use tiresweep::backend::Backend;
use tiresweep::study::sweep::evaluate::Cache;
use tiresweep::study::sweep::space::Space;
use tiresweep::study::sweep::stages::{Pipeline, StageTimes};

fn main() {
    let mut sweep =
        concat!(env!("CARGO_MANIFEST_DIR"), "/sweeps/cord-angle-plies.toml").to_string();
    let (mut backend, mut threads) = (Backend::Cpu, 2);
    let mut sizes = vec![1, 64, 1024, 8192];
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || args.next().unwrap_or_else(|| panic!("{a} needs a value"));
        match a.as_str() {
            "--backend" => {
                backend = match value().as_str() {
                    "auto" => Backend::Auto,
                    "cpu" => Backend::Cpu,
                    "gpu" => Backend::Gpu,
                    b => panic!("--backend: {b:?} is not auto, cpu or gpu"),
                }
            }
            "--threads" => threads = value().parse().expect("--threads: an integer"),
            "--sizes" => {
                sizes = value()
                    .split(',')
                    .map(|s| s.trim().parse().expect("--sizes: integers"))
                    .collect()
            }
            _ => sweep = a,
        }
    }
    let spec = tiresweep::study::sweep::load_spec(sweep.as_ref()).unwrap_or_else(|e| panic!("{e}"));
    let assembler = tiresweep::backend::assembler_for(backend).unwrap_or_else(|e| panic!("{e}"));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let (space, cache) = (Space::new(&spec), Cache::default());
    let tick = || {};
    let pipeline = Pipeline {
        spec: &spec,
        space: &space,
        cache: &cache,
        assembler: assembler.as_ref(),
        pool: &pool,
        tick: &tick,
        overlap: false,
    };
    let total = spec.total();
    // the caches (basis tables, midlines) are warm before timing, as in a sweep
    pipeline.evaluate(&(0..total).collect::<Vec<_>>());
    println!(
        "{sweep}: {} backend on {}, {threads} threads; wall ms per design (each stage's wall time over the designs)",
        assembler.kind().name(),
        assembler.device()
    );
    println!("| batch | designs | prepare | assemble (and factor) | solve | designs/s |");
    println!("|---|---|---|---|---|---|");
    for &b in &sizes {
        // at least 256 designs per size (a few batches for the small ones)
        let batches = 256usize.div_ceil(b).max(1);
        let mut times = StageTimes::default();
        let mut failed = 0;
        let t0 = Instant::now();
        for k in 0..batches {
            let ids: Vec<usize> = (0..b).map(|i| (k * b + i) % total).collect();
            let s = pipeline.evaluate(&ids);
            failed += s.items.iter().filter(|r| r.is_err()).count();
            times += s.times;
        }
        let wall = t0.elapsed().as_secs_f64();
        let n = (batches * b) as f64;
        println!(
            "| {b} | {} | {:.3} | {:.3} | {:.3} | {:.0} |",
            batches * b,
            1e3 * times.prepare / n,
            1e3 * (times.assemble + times.factor) / n,
            1e3 * (times.inflate + times.solve) / n,
            n / wall
        );
        assert_eq!(failed, 0, "designs failed in the benchmark");
    }
    // the whole pipeline as a sweep runs it (batches of 32 per thread), with
    // and without two batches in flight, alternated against machine noise
    let batch = tiresweep::study::sweep::run::batch_size(assembler.kind(), threads);
    let ids: Vec<usize> = (0..8 * batch).map(|i| i % total).collect();
    let mut rate = [vec![], vec![]];
    for _ in 0..3 {
        for (k, overlap) in [false, true].into_iter().enumerate() {
            let p = Pipeline {
                overlap,
                ..pipeline
            };
            let t0 = Instant::now();
            p.run(ids.chunks(batch), |_| Ok(())).unwrap();
            rate[k].push(ids.len() as f64 / t0.elapsed().as_secs_f64());
        }
    }
    for (k, name) in ["one batch at a time", "two batches in flight"]
        .iter()
        .enumerate()
    {
        rate[k].sort_by(f64::total_cmp);
        println!(
            "pipeline, batches of {batch}, {name}: {:.0} designs/s (median of 3; {:.0}..{:.0})",
            rate[k][1], rate[k][0], rate[k][2]
        );
    }
}
