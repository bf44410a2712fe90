//! Assembly throughput of the two backends (docs/architecture.md, "GPU backend internals"): the
//! stage-2 matrices (every harmonic, prestress and -p V2) of batches of
//! cooper-tire variants at the default N = 16, Q = 48, timed on the CPU
//! (`assembly::Cpu`, rayon over designs) and on the GPU backend:
//! `cargo run --release --example gpu_assembly -- 1 64 1024 8192` (batch sizes).
//! A software adapter (llvmpipe) is admitted when no GPU is present: its
//! figures measure correctness plumbing, not GPU speed.

use std::time::Instant;
use tiresweep::backend::assembly::{Assembler, AssemblyJob, Cpu};
use tiresweep::backend::gpu::GpuAssembler;
use tiresweep::model::basis::BasisTables;
use tiresweep::model::design::Design;
use tiresweep::model::energy::{EnergyTerms, Scope};
use tiresweep::model::tire::Tire;
use tiresweep::solvers::inflation::{self, Inflation};

/// Median seconds per design of `reps` runs of one batch (after a warm-up
/// run that sizes the buffers).
fn time(a: &dyn Assembler, basis: &BasisTables, jobs: &[AssemblyJob<'_>], reps: usize) -> f64 {
    drop(a.assemble_batch(basis, jobs).expect("assembly"));
    let mut t: Vec<f64> = (0..reps)
        .map(|_| {
            let t0 = Instant::now();
            let m = a.assemble_batch(basis, jobs).expect("assembly");
            let dt = t0.elapsed().as_secs_f64();
            drop(m);
            dt
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[t.len() / 2] / jobs.len() as f64
}

fn main() {
    let sizes: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("batch sizes"))
        .collect();
    let sizes = if sizes.is_empty() {
        vec![1, 64, 1024, 8192]
    } else {
        sizes
    };
    let base = Tire::load("cooper-8.00-14").expect("example tire");
    let (n, q) = (base.model.meridional_terms, base.model.quadrature_points);
    let basis = BasisTables::new(n, q);
    // 16 distinct designs (ply count and crown angle), cycled
    let designs: Vec<(Design, Inflation)> = (0..16)
        .map(|i| {
            let mut t = base.clone();
            t.plies.count = 2 + i % 4;
            t.plies.crown_angle = (32.0 + i as f64).to_radians();
            let d = Design::new(&t, &basis).expect("design");
            let inf = inflation::inflate(&d, &basis).expect("inflation");
            (d, inf)
        })
        .collect();
    let gpu = match GpuAssembler::new(true) {
        Ok(g) => Some(g),
        Err(e) => {
            println!("no GPU backend: {e}");
            None
        }
    };
    println!(
        "stage-2 assembly, N = {n}, Q = {q}; cpu: {} threads; gpu: {}",
        rayon::current_num_threads(),
        gpu.as_ref()
            .map_or("none".to_string(), |g| g.adapter().label())
    );
    println!(
        "{:>7} {:>14} {:>14}",
        "batch", "cpu us/design", "gpu us/design"
    );
    for &size in &sizes {
        let jobs: Vec<AssemblyJob> = (0..size)
            .map(|i| {
                let (d, inf) = &designs[i % designs.len()];
                AssemblyJob {
                    nodes: &d.nodes,
                    terms: EnergyTerms {
                        prestress: Some(&inf.n0),
                        // nudged per job, out of proportion with the
                        // prestress: the CPU backend assembles repeated
                        // designs and pressure variants once per group,
                        // and this times one assembly per design
                        pressure_v2: d.tire.pressure * (1.0 + 1e-9 * i as f64),
                    },
                    scope: Scope::All,
                }
            })
            .collect();
        let reps = (2048 / size).clamp(1, 5);
        let cpu = time(&Cpu, &basis, &jobs, reps);
        let g = gpu.as_ref().map(|g| time(g, &basis, &jobs, reps));
        println!(
            "{size:>7} {:>14.1} {:>14}",
            cpu * 1e6,
            g.map_or("-".to_string(), |g| format!("{:.1}", g * 1e6))
        );
    }
}
