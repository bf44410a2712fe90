//! The GPU assembly backend against the CPU reference (`energy::assemble`).
//!
//! These tests need a wgpu adapter with f64 shaders; a software one
//! (Mesa's llvmpipe) is admitted explicitly. Those that need one are
//! `#[ignore]`d, so that a plain `cargo test` counts them as not run;
//! `cargo test -- --include-ignored` (as `.ci/run`) runs them. Run without
//! any adapter they print "skipped: no GPU adapter" and pass, unless
//! `TIRESWEEP_REQUIRE_GPU=1`, which CI sets so that the GPU path cannot
//! silently stop being tested.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::OnceLock;
use tiresweep::backend::assembly::{Assembler, AssemblyJob};
use tiresweep::backend::gpu::{GpuAssembler, GpuError};
use tiresweep::model::basis::BasisTables;
use tiresweep::model::design::Design;
use tiresweep::model::energy::{self, EnergyTerms, HarmonicMatrices, Scope};
use tiresweep::model::geometry::Midline;
use tiresweep::model::tire::{AngleLaw, Profile, Tire};
use tiresweep::solvers::inflation::{self, STAGE1_TERMS};

/// One device for every test of this file (opening llvmpipe and compiling
/// the pipelines is the slow part).
fn gpu() -> Option<&'static GpuAssembler> {
    static GPU: OnceLock<Result<GpuAssembler, GpuError>> = OnceLock::new();
    match GPU.get_or_init(|| GpuAssembler::new(true)) {
        Ok(g) => Some(g),
        Err(e) => {
            if std::env::var("TIRESWEEP_REQUIRE_GPU").is_ok_and(|v| v == "1") {
                panic!("TIRESWEEP_REQUIRE_GPU=1 but the GPU backend is unavailable: {e}");
            }
            eprintln!("skipped: no GPU adapter ({e})");
            None
        }
    }
}

/// A random design around one of the example tires: plies, angles, cord
/// and rubber, pressure, netting closure, and table profiles built from a
/// netting midline with perturbed points.
fn random_tire(rng: &mut ChaCha8Rng, n: usize, q: usize) -> Option<Tire> {
    let name = if rng.random_bool(0.5) {
        "cooper-8.00-14"
    } else {
        "wes-9.00-14-2pr"
    };
    let mut t = Tire::load(name).unwrap();
    t.model.meridional_terms = n;
    t.model.quadrature_points = q;
    t.plies.count = rng.random_range(2..=8);
    t.plies.crown_angle = rng.random_range(28.0f64..42.0).to_radians();
    t.plies.cord_modulus *= rng.random_range(0.5..2.0);
    t.plies.end_count *= rng.random_range(0.8..1.2);
    t.plies.angle_law = if rng.random_bool(0.8) {
        AngleLaw::Pantograph
    } else {
        AngleLaw::Constant
    };
    t.rubber.shear_modulus *= rng.random_range(0.5..2.0);
    t.pressure *= rng.random_range(0.5..2.0);
    if let Profile::Netting { closure, .. } = &mut t.profile {
        use tiresweep::model::tire::NettingClosure::*;
        if let BeadHalfWidth(h) = closure {
            *h *= rng.random_range(0.9..1.1);
        }
    }
    if rng.random_bool(0.3) {
        // a table profile: points of the netting midline, slightly moved
        let m = Midline::of_tire(&t).ok()?;
        let k = rng.random_range(8..16);
        let l = m.half_length;
        let pts: Vec<_> = (0..k)
            .map(|i| m.point(l * i as f64 / (k - 1) as f64))
            .collect();
        let scale = 2e-3 * l / k as f64;
        let rho = pts.iter().map(|p| p.rho).collect();
        let z = pts
            .iter()
            .enumerate()
            .map(|(i, p)| {
                if i == 0 {
                    0.0
                } else {
                    p.z + scale * rng.random_range(-1.0..1.0)
                }
            })
            .collect();
        // interpolated exactly, or smoothed at the default 0.005 in
        let precision = if rng.random_bool(0.5) { 0.0 } else { 1.27e-4 };
        t.profile = Profile::Table { rho, z, precision };
    }
    Some(t)
}

/// A design drawn by [`random_tire`] (N and Q of `basis`), shaped by `shape`,
/// designed and inflated; None where either fails (the caller draws again).
fn inflated(
    rng: &mut ChaCha8Rng,
    basis: &BasisTables,
    shape: impl Fn(&mut Tire),
) -> Option<(Design, inflation::Inflation)> {
    let mut t = random_tire(rng, basis.terms, basis.points())?;
    shape(&mut t);
    let d = Design::new(&t, basis).ok()?;
    let inf = inflation::inflate(&d, basis).ok()?;
    Some((d, inf))
}

/// Largest |a - b| over the largest |b|.
fn rel(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let diff = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    diff / scale
}

/// An inflated design ([`inflated`]) with its tread, the load vectors of
/// its stations and the grid of its first contact solve from `start`.
struct Treaded {
    d: Design,
    inf: inflation::Inflation,
    tread: tiresweep::solvers::loading::Tread,
    load: faer::Mat<f64>,
    grid: tiresweep::solvers::contact::Grid,
}

/// A [`Treaded`] design, or None where any step fails (the caller draws again).
fn treaded(
    rng: &mut ChaCha8Rng,
    basis: &BasisTables,
    shape: impl Fn(&mut Tire),
    start: tiresweep::solvers::loading::Start,
) -> Option<Treaded> {
    use tiresweep::solvers::loading::Tread;
    let (d, inf) = inflated(rng, basis, shape)?;
    let tread = Tread::new(&d, &inf).ok()?;
    let grid = tread.first_grid(&d, start)?;
    let load = tiresweep::solvers::contact::compliance::load_matrix(
        basis.terms,
        &tread.points,
        d.midline.half_length,
    );
    Some(Treaded {
        d,
        inf,
        tread,
        load,
        grid,
    })
}

/// The stage-2 factor job of an inflated design.
fn stage2_job<'a>(
    (d, inf): (&'a Design, &'a inflation::Inflation),
    load: &'a faer::Mat<f64>,
    cells: Option<&'a tiresweep::solvers::contact::Grid>,
) -> tiresweep::backend::assembly::FactorJob<'a> {
    tiresweep::backend::assembly::FactorJob {
        assembly: AssemblyJob {
            nodes: &d.nodes,
            terms: tiresweep::solvers::loading::stage2_terms(d, inf),
            scope: Scope::All,
        },
        harmonics: d.tire.model.harmonics,
        load,
        cells,
        contact: None,
    }
}

/// Largest |a - b| over the largest |b| of each matrix, worst over the six.
fn relative_difference(gpu: &HarmonicMatrices, cpu: &HarmonicMatrices) -> f64 {
    let pairs = std::iter::once((&gpu.p0_cos, &cpu.p0_cos)).chain(gpu.p.iter().zip(&cpu.p));
    let mut worst: f64 = 0.0;
    for (g, c) in pairs {
        assert_eq!((g.nrows(), g.ncols()), (c.nrows(), c.ncols()));
        let (mut diff, mut scale): (f64, f64) = (0.0, 0.0);
        for j in 0..c.ncols() {
            for i in 0..c.nrows() {
                diff = diff.max((g[(i, j)] - c[(i, j)]).abs());
                scale = scale.max(c[(i, j)].abs());
            }
        }
        // a matrix the CPU leaves zero must come back exactly zero
        worst = worst.max(if scale == 0.0 {
            if diff == 0.0 { 0.0 } else { f64::INFINITY }
        } else {
            diff / scale
        });
    }
    worst
}

/// Jobs of every kind: stage 1 at both scopes, stage 2 with and without
/// prestress and -p V2 (the prestress of each design's own inflation).
#[test]
#[ignore = "needs a GPU adapter with f64 (Mesa llvmpipe will do): cargo test --locked -- --include-ignored"]
fn gpu_matches_cpu_over_random_designs() {
    let Some(gpu) = gpu() else { return };
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    let mut worst: f64 = 0.0;
    let (mut count, mut table) = (0, 0);
    for (n, q, designs) in [
        (4, 12, 80),
        (6, 20, 80),
        (9, 27, 60),
        (16, 48, 60),
        (5, 61, 40),
    ] {
        let basis = BasisTables::new(n, q);
        let mut built = Vec::new();
        while built.len() < designs {
            // some random combinations are not buildable (no netting shape,
            // cord volume fraction): skip them
            let Some(t) = random_tire(&mut rng, n, q) else {
                continue;
            };
            let Ok(d) = Design::new(&t, &basis) else {
                continue;
            };
            let Ok(inf) = inflation::inflate(&d, &basis) else {
                continue;
            };
            table += usize::from(matches!(t.profile, Profile::Table { .. }));
            built.push((d, inf));
        }
        let jobs: Vec<AssemblyJob> = built
            .iter()
            .enumerate()
            .map(|(i, (d, inf))| {
                let (terms, scope) = match i % 4 {
                    0 => (STAGE1_TERMS, Scope::Axisymmetric),
                    1 => (STAGE1_TERMS, Scope::All),
                    2 => (
                        EnergyTerms {
                            prestress: Some(&inf.n0),
                            pressure_v2: d.tire.pressure,
                        },
                        Scope::All,
                    ),
                    _ => (
                        EnergyTerms {
                            prestress: Some(&inf.n0),
                            pressure_v2: 0.0,
                        },
                        if rng.random_bool(0.5) {
                            Scope::All
                        } else {
                            Scope::Axisymmetric
                        },
                    ),
                };
                AssemblyJob {
                    nodes: &d.nodes,
                    terms,
                    scope,
                }
            })
            .collect();
        let got = gpu.assemble_batch(&basis, &jobs).unwrap();
        assert_eq!(got.len(), jobs.len());
        for (g, j) in got.iter().zip(&jobs) {
            let c = energy::assemble(&basis, j.nodes, &j.terms, j.scope);
            let r = relative_difference(g, &c);
            // llvmpipe: 4.6e-16; a driver that fuses multiply-adds may reach
            // the a-priori bound of a 48-node, 8-term sum, about 1e-13
            assert!(r < 1e-13, "N {n} Q {q}: relative difference {r:e}");
            worst = worst.max(r);
            count += 1;
        }
    }
    eprintln!(
        "GPU ({}) vs CPU assembly: largest relative matrix difference {worst:.2e} over {count} designs",
        gpu.device()
    );
    // the sample covers both profile kinds
    assert!(
        table > 20 && table < count - 20,
        "{table} table profiles of {count}"
    );
}

/// Reused buffers: a small batch after a large one, a batch with another
/// basis, and an empty batch give what the CPU gives.
#[test]
#[ignore = "needs a GPU adapter with f64 (Mesa llvmpipe will do): cargo test --locked -- --include-ignored"]
fn buffers_are_reused_across_batch_sizes_and_bases() {
    let Some(gpu) = gpu() else { return };
    let mut t = Tire::load("cooper-8.00-14").unwrap();
    for (n, q) in [(8, 24), (3, 10), (8, 24)] {
        t.model.meridional_terms = n;
        let basis = BasisTables::new(n, q);
        let d = Design::new(&t, &basis).unwrap();
        for size in [33, 1] {
            let jobs = vec![
                AssemblyJob {
                    nodes: &d.nodes,
                    terms: STAGE1_TERMS,
                    scope: Scope::All,
                };
                size
            ];
            let got = gpu.assemble_batch(&basis, &jobs).unwrap();
            let c = energy::assemble(&basis, &d.nodes, &STAGE1_TERMS, Scope::All);
            assert_eq!(got.len(), size);
            for g in &got {
                assert!(relative_difference(g, &c) < 1e-13);
            }
        }
        assert!(gpu.assemble_batch(&basis, &[]).unwrap().is_empty());
    }
}

/// A job that does not fit its basis is an error naming the job, not a
/// panic or an out-of-bounds read on the device.
#[test]
#[ignore = "needs a GPU adapter with f64 (Mesa llvmpipe will do): cargo test --locked -- --include-ignored"]
fn mismatched_job_is_an_error() {
    let Some(gpu) = gpu() else { return };
    let t = Tire::load("cooper-8.00-14").unwrap();
    let d = Design::new(&t, &BasisTables::new(4, 12)).unwrap();
    let other = BasisTables::new(4, 14);
    let jobs = [AssemblyJob {
        nodes: &d.nodes,
        terms: STAGE1_TERMS,
        scope: Scope::All,
    }];
    let e = gpu.assemble_batch(&other, &jobs).unwrap_err();
    assert_eq!(e.backend, "gpu");
    assert!(
        e.message.contains("batch of 1 designs, job 0")
            && e.message
                .contains("12 points and 12 laminates for a 14-point basis"),
        "{e}"
    );
}

/// A lost device fails the batch with an error that names it; it does not
/// panic, and later batches fail the same way.
#[test]
#[ignore = "needs a GPU adapter with f64 (Mesa llvmpipe will do): cargo test --locked -- --include-ignored"]
fn lost_device_is_an_error_naming_the_batch() {
    if gpu().is_none() {
        return;
    }
    let own = GpuAssembler::new(true).unwrap();
    let t = Tire::load("cooper-8.00-14").unwrap();
    let basis = BasisTables::new(4, 12);
    let d = Design::new(&t, &basis).unwrap();
    let jobs = vec![
        AssemblyJob {
            nodes: &d.nodes,
            terms: STAGE1_TERMS,
            scope: Scope::All,
        };
        2
    ];
    assert!(own.assemble_batch(&basis, &jobs).is_ok());
    own.destroy_device();
    for _ in 0..2 {
        let e = own.assemble_batch(&basis, &jobs).unwrap_err();
        eprintln!("{e}");
        assert!(e.message.contains("batch of 2 designs"), "{e}");
        assert!(e.message.to_lowercase().contains("lost"), "{e}");
    }
}

/// `gpu-info`'s text lists every adapter with its f64 support and says
/// which one `--backend gpu` and `--backend auto` would use.
#[test]
fn gpu_info_lists_every_adapter_and_the_choice() {
    let all = tiresweep::backend::gpu::adapters();
    let report = tiresweep::backend::gpu::adapters_report();
    eprintln!("{report}");
    if all.is_empty() {
        assert!(report.contains("no adapter found"), "{report}");
    }
    for (i, a) in all.iter().enumerate() {
        assert!(
            report.contains(&format!("adapter {i}: {}", a.name)),
            "{report}"
        );
    }
    assert!(
        report.contains(
            "on the device (the linear kinematics): assemble, factor, compliance, contact:"
        ),
        "{report}"
    );
    assert!(report.contains("on the host: "), "{report}");
    let yes = all.iter().filter(|a| a.f64).count();
    assert_eq!(
        report.matches("SHADER_F64)      yes").count(),
        yes,
        "{report}"
    );
    assert_eq!(
        report.matches("SHADER_F64)      no").count(),
        all.len() - yes
    );
    match tiresweep::backend::gpu::selected_adapter(false) {
        Ok(a) => {
            assert!(!a.software || std::env::var("WGPU_ADAPTER_NAME").is_ok());
            assert!(report.contains(&format!("{}\n", a.label())), "{report}");
            assert!(report.contains("--backend auto would use: gpu on adapter"));
        }
        Err(e) => {
            assert!(
                report.contains(&format!("--backend gpu would use: none: {e}")),
                "{report}"
            );
            assert!(report.contains("--backend auto would use: cpu"), "{report}");
        }
    }
}

/// A batch larger than a chunk runs in several chunks, in job order, each
/// design's matrices as the CPU's.
#[test]
#[ignore = "needs a GPU adapter with f64 (Mesa llvmpipe will do): cargo test --locked -- --include-ignored"]
fn chunked_batch_keeps_job_order() {
    if gpu().is_none() {
        return;
    }
    let own = GpuAssembler::new(true).unwrap().with_chunk_limit(7);
    let basis = BasisTables::new(5, 15);
    let designs: Vec<Design> = (2..=6)
        .map(|plies| {
            let mut t = Tire::load("cooper-8.00-14").unwrap();
            t.model.meridional_terms = 5;
            t.plies.count = plies;
            Design::new(&t, &basis).unwrap()
        })
        .collect();
    // 23 jobs: 3 full chunks and a partial one, scopes alternating
    let jobs: Vec<AssemblyJob> = (0..23)
        .map(|i| AssemblyJob {
            nodes: &designs[i % designs.len()].nodes,
            terms: STAGE1_TERMS,
            scope: if i % 3 == 0 {
                Scope::Axisymmetric
            } else {
                Scope::All
            },
        })
        .collect();
    let got = own.assemble_batch(&basis, &jobs).unwrap();
    assert_eq!(got.len(), 23);
    for (g, j) in got.iter().zip(&jobs) {
        let c = energy::assemble(&basis, j.nodes, &j.terms, j.scope);
        assert!(relative_difference(g, &c) < 1e-13);
    }
}

/// The factor stage, kernel by kernel against the CPU's `Compliance::new`
/// from the CPU's matrices: the s-blocks (through the cell compliance over
/// a grid), `L^-1 [alpha beta]` and L (through the carcass coefficients of
/// a set of forces) and L alone (block solves), over designs that differ
/// in plies, angles, pressure, harmonics and station count, in one batch of
/// several shapes and chunks; and a block that is not positive definite is
/// the CPU's error.
#[test]
#[ignore = "needs a GPU adapter with f64 (Mesa llvmpipe will do): cargo test --locked -- --include-ignored"]
fn factor_stage_matches_cpu_compliance() {
    use tiresweep::backend::assembly::FactorJob;
    use tiresweep::solvers::contact::compliance::{BlockFactors, Compliance, load_matrix};
    use tiresweep::solvers::loading::stage2_terms;
    if gpu().is_none() {
        return;
    }
    let own = GpuAssembler::new(true).unwrap().with_chunk_limit(5);
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let (n, q) = (6, 20);
    let basis = BasisTables::new(n, q);
    let mut built = vec![];
    while built.len() < 13 {
        let k = [4, 9, 16][built.len() % 3];
        let Some((d, inf)) = inflated(&mut rng, &basis, |t| t.model.harmonics = k) else {
            continue;
        };
        let ms = 3 + built.len() % 2;
        let l = d.midline.half_length;
        let points: Vec<_> = (0..ms)
            .map(|i| d.midline.point(0.4 * l * i as f64 / ms as f64))
            .collect();
        let load = load_matrix(n, &points, l);
        built.push((d, inf, points, load));
    }
    let jobs: Vec<FactorJob> = built
        .iter()
        .map(|(d, inf, _, load)| stage2_job((d, inf), load, None))
        .collect();
    let got = own.factor_batch(&basis, &jobs).unwrap();
    let mut worst = [0.0f64; 3];
    let mut entries = [0.0f64; 3];
    for ((d, inf, points, load), f) in built.iter().zip(&got) {
        let k = d.tire.model.harmonics;
        let m = energy::assemble(&basis, &d.nodes, &stage2_terms(d, inf), Scope::All);
        // entry by entry against the CPU's reference of the same kernels
        let r = BlockFactors::of(&m, k, load);
        assert_eq!(f.bad, r.bad);
        for (w, (a, b)) in entries
            .iter_mut()
            .zip([(&f.l, &r.l), (&f.z, &r.z), (&f.s, &r.s)])
        {
            *w = w.max(rel(a, b));
        }
        let cpu = Compliance::new(&m, k, points, d.midline.half_length).unwrap();
        let dev = Compliance::from_factors(n, k, load.clone(), f).unwrap();
        let ms = points.len();
        let cells = |c: &Compliance| {
            let m = c.cells(ms - 1, 7, 0.05);
            (0..m.ncols())
                .flat_map(|j| (0..m.nrows()).map(move |i| (i, j)))
                .map(|(i, j)| m[(i, j)])
                .collect::<Vec<_>>()
        };
        let tf: Vec<(Vec<f64>, Vec<f64>)> = (0..7)
            .map(|j| {
                let th = (j as f64 + 0.5) * 0.05;
                let c = (0..=k)
                    .map(|kk| th.cos() * (kk as f64 * th).cos())
                    .collect();
                let s = (0..=k)
                    .map(|kk| th.sin() * (kk as f64 * th).sin())
                    .collect();
                (c, s)
            })
            .collect();
        let forces: Vec<(usize, usize, f64)> = (0..9)
            .map(|i| (i % ms, (3 * i) % 7, 100.0 + i as f64))
            .collect();
        let coef = |c: &Compliance| c.coefficients(&forces, &tf).concat();
        let r: Vec<f64> = (0..(k + 1) * 3 * n)
            .map(|i| ((i * 7919) % 13) as f64 - 6.0)
            .collect();
        let r: Vec<f64> = r
            .iter()
            .enumerate()
            .map(|(i, v)| {
                if i % (3 * n) >= 2 * n && i < 3 * n {
                    0.0
                } else {
                    *v
                }
            })
            .collect();
        for (w, x) in worst.iter_mut().zip([
            rel(&cells(&dev), &cells(&cpu)),
            rel(&coef(&dev), &coef(&cpu)),
            rel(&dev.solve_blocks(&r), &cpu.solve_blocks(&r)),
        ]) {
            *w = w.max(x);
        }
    }
    eprintln!(
        "factor stage vs CPU: L {:.2e}, z {:.2e}, S {:.2e}; cells {:.2e}, coefficients {:.2e}, block solves {:.2e}",
        entries[0], entries[1], entries[2], worst[0], worst[1], worst[2]
    );
    assert!(
        entries.iter().chain(&worst).all(|&w| w < 1e-12),
        "{entries:?} {worst:?}"
    );
    // a negative stiffness (a pressure far past the shell's buckling) fails
    // as the CPU fails, by its flag
    let mut bad = jobs[0];
    let (d, inf, _, _) = &built[0];
    let mut n0 = inf.n0.clone();
    n0.iter_mut()
        .for_each(|v| *v = [-1e9 * v[0].abs().max(1.0), -1e9 * v[1].abs().max(1.0)]);
    bad.assembly.terms = EnergyTerms {
        prestress: Some(&n0),
        pressure_v2: d.tire.pressure,
    };
    let f = own.factor_batch(&basis, &[bad]).unwrap().pop().unwrap();
    let e = Compliance::from_factors(n, d.tire.model.harmonics, bad.load.clone(), &f)
        .err()
        .expect("not positive definite");
    let m = energy::assemble(&basis, &d.nodes, &bad.assembly.terms, Scope::All);
    let cpu = Compliance::new(
        &m,
        d.tire.model.harmonics,
        &built[0].2,
        d.midline.half_length,
    )
    .err()
    .unwrap();
    assert_eq!(e.to_string(), cpu.to_string());
    // the buffers that held it hold nothing of it next time: the same
    // batch again gives the same bits
    let again = own.factor_batch(&basis, &jobs).unwrap();
    for (a, b) in again.iter().zip(&got) {
        assert!(a.l == b.l && a.z == b.z && a.s == b.s && a.bad == b.bad);
    }
}

/// The compliance stage against the CPU's `Compliance::cells`: the cell
/// compliance of each design's first contact grid (`Tread::first_grid`,
/// at a deflection or at a load), formed on the device from the s-blocks
/// of the factor stage, over designs that differ in plies, angles,
/// pressure, harmonics and tread cells, in one batch of several shapes
/// (a design without a grid among them) and chunks: within 1e-12 of the
/// largest entry, and symmetric to the bit as the CPU's.
#[test]
#[ignore = "needs a GPU adapter with f64 (Mesa llvmpipe will do): cargo test --locked -- --include-ignored"]
fn compliance_stage_matches_cpu_cells() {
    use tiresweep::backend::assembly::FactorJob;
    use tiresweep::solvers::contact::compliance::Compliance;
    use tiresweep::solvers::loading::{Start, stage2_terms};
    if gpu().is_none() {
        return;
    }
    let own = GpuAssembler::new(true).unwrap().with_chunk_limit(3);
    let mut rng = ChaCha8Rng::seed_from_u64(25);
    let (n, q) = (6, 20);
    let basis = BasisTables::new(n, q);
    let mut built = vec![];
    while built.len() < 9 {
        let i = built.len();
        let start = match i % 3 {
            0 => Start::Load,
            _ => Start::Deflection(rng.random_range(0.3..1.5) * 0.0254),
        };
        let shape = |t: &mut Tire| {
            t.model.harmonics = [6, 12][i % 2];
            t.model.tread_cells_s = [3, 5][(i / 2) % 2];
            t.model.tread_cells_theta = [7, 10][(i / 3) % 2];
        };
        built.extend(treaded(&mut rng, &basis, shape, start));
    }
    let jobs: Vec<FactorJob> = built
        .iter()
        .enumerate()
        .map(|(i, b)| stage2_job((&b.d, &b.inf), &b.load, (i != 4).then_some(&b.grid)))
        .collect();
    let got = own.factor_batch(&basis, &jobs).unwrap();
    let mut worst = 0.0f64;
    for (i, (b, f)) in built.iter().zip(&got).enumerate() {
        let Treaded {
            d,
            inf,
            tread,
            grid,
            ..
        } = b;
        if i == 4 {
            assert!(f.cells.is_empty() && f.cell_matrix().is_none());
            continue;
        }
        let k = d.tire.model.harmonics;
        let m = energy::assemble(&basis, &d.nodes, &stage2_terms(d, inf), Scope::All);
        let cpu = Compliance::new(&m, k, &tread.points, d.midline.half_length)
            .unwrap()
            .cells(grid.ns(), grid.nt(), grid.dtheta);
        let dev = f.cell_matrix().unwrap();
        assert_eq!((dev.nrows(), dev.ncols()), (cpu.nrows(), cpu.ncols()));
        let np = cpu.nrows();
        let (mut diff, mut scale) = (0.0f64, 0.0f64);
        for r in 0..np {
            for c in 0..np {
                assert_eq!(dev[(r, c)].to_bits(), dev[(c, r)].to_bits(), "symmetric");
                diff = diff.max((dev[(r, c)] - cpu[(r, c)]).abs());
                scale = scale.max(cpu[(r, c)].abs());
            }
        }
        worst = worst.max(diff / scale);
    }
    eprintln!("compliance stage vs CPU cells: {worst:.2e}");
    assert!(worst < 1e-12, "{worst:e}");
    // a grid that does not fit its stations is refused, naming the job
    let mut wrong = jobs[1];
    wrong.cells = Some(&built[2].grid);
    let e = own
        .factor_batch(&basis, &[jobs[0], wrong])
        .err()
        .expect("refused");
    assert!(
        e.message.contains("job 1") && e.message.contains("does not fit"),
        "{e}"
    );
}

/// The contact stage against the CPU: each design's unilateral contact on
/// its first grid at a deflection, solved on the device on the cell
/// compliance formed there, in one batch of several shapes and chunks whose
/// designs settle after different numbers of iterations: the same sets and
/// iterations as the dense reference (`active_set` on the CPU's cells) and
/// as the CPU's own solve (`LoadSolver::at_deflection`), its forces, `C F`
/// and dF/dH within 1e-12 of the reference, and the cell compliance stays
/// on the device.
#[test]
#[ignore = "needs a GPU adapter with f64 (Mesa llvmpipe will do): cargo test --locked -- --include-ignored"]
fn contact_stage_matches_cpu_contact() {
    use tiresweep::backend::assembly::{ContactJob, FactorJob};
    use tiresweep::solvers::contact::compliance::Compliance;
    use tiresweep::solvers::contact::{SetEnd, active_set};
    use tiresweep::solvers::loading::{LoadSolver, Start, stage2_terms};
    if gpu().is_none() {
        return;
    }
    let own = GpuAssembler::new(true).unwrap().with_chunk_limit(3);
    let mut rng = ChaCha8Rng::seed_from_u64(26);
    // the defaults (N = 16, K = 32, 8 x 24 cells) and smaller grids
    let (n, q) = (16, 48);
    let basis = BasisTables::new(n, q);
    // each with its deflection, intrusions and inverse springs
    let with_contact = |b: Treaded, h: f64| {
        let (hx, springs) = b.tread.intrusions(&b.grid, h);
        let inv_k: Vec<f64> = springs.iter().map(|k| 1.0 / k).collect();
        (b, h, hx, inv_k)
    };
    let mut built = vec![];
    while built.len() < 8 {
        let i = built.len();
        let h = rng.random_range(0.3..1.6) * 0.0254;
        let shape = |t: &mut Tire| {
            t.model.harmonics = [32, 16][i % 2];
            t.model.tread_cells_s = [8, 6][(i / 2) % 2];
            t.model.tread_cells_theta = [24, 16][(i / 4) % 2];
        };
        let b = treaded(&mut rng, &basis, shape, Start::Deflection(h));
        built.extend(b.map(|b| with_contact(b, h)));
    }
    type Contacted = (Treaded, f64, Vec<f64>, Vec<f64>);
    fn job((b, _, hx, inv_k): &Contacted) -> FactorJob<'_> {
        FactorJob {
            contact: Some(ContactJob { hx, inv_k }),
            ..stage2_job((&b.d, &b.inf), &b.load, Some(&b.grid))
        }
    }
    let jobs: Vec<FactorJob> = built.iter().map(job).collect();
    let got = own.factor_batch(&basis, &jobs).unwrap();
    let (mut worst, mut iterations) = (0.0f64, vec![]);
    for ((b, h, hx, inv_k), f) in built.iter().zip(&got) {
        let Treaded {
            d,
            inf,
            tread,
            grid,
            ..
        } = b;
        assert!(
            f.cells.is_empty(),
            "the cell compliance stayed on the device"
        );
        let (dev, end) = f.contact.as_ref().expect("a contact solved");
        assert_eq!(*end, SetEnd::Settled);
        let k = d.tire.model.harmonics;
        let m = energy::assemble(&basis, &d.nodes, &stage2_terms(d, inf), Scope::All);
        let c = Compliance::new(&m, k, &tread.points, d.midline.half_length)
            .unwrap()
            .cells(grid.ns(), grid.nt(), grid.dtheta);
        // 60: the CPU's limit (contact::MAX_ITERATIONS)
        let (cpu, cpu_end) = active_set(&c, hx, inv_k, 60);
        assert_eq!((cpu_end, cpu.iterations), (SetEnd::Settled, dev.iterations));
        let active = |f: &[f64]| f.iter().map(|&v| v != 0.0).collect::<Vec<_>>();
        assert_eq!(active(&dev.forces), active(&cpu.forces));
        worst = worst
            .max(rel(&dev.forces, &cpu.forces))
            .max(rel(&dev.cf, &cpu.cf))
            .max((dev.stiffness / cpu.stiffness - 1.0).abs());
        // the CPU's own solve: the same grid, set and iterations
        let own_solve = LoadSolver::new(d, &basis)
            .unwrap()
            .at_deflection(*h)
            .unwrap();
        assert_eq!(own_solve.iterations, dev.iterations);
        let forces: Vec<f64> = own_solve.forces.iter().map(|x| x.2).collect();
        assert_eq!(active(&forces), active(&dev.forces));
        assert!(rel(&dev.forces, &forces) < 1e-10);
        iterations.push(dev.iterations);
    }
    eprintln!("contact stage vs CPU: {worst:.2e}; iterations {iterations:?}");
    assert!(worst < 1e-12, "{worst:e}");
    iterations.sort_unstable();
    iterations.dedup();
    assert!(
        iterations.len() > 1,
        "the designs settle after different iterations"
    );
    // a grid of more cells than the device solves the contact for is
    // refused, naming the job (the sweep solves those on the host)
    let shape = |t: &mut Tire| t.model.tread_cells_s = 11;
    let big = (0..)
        .find_map(|_| treaded(&mut rng, &basis, shape, Start::Deflection(0.0254)))
        .map(|b| with_contact(b, 0.0254))
        .unwrap();
    assert!(big.0.grid.ns() * big.0.grid.nt() > 256);
    let e = own
        .factor_batch(&basis, &[job(&big)])
        .err()
        .expect("refused");
    assert!(
        e.message.contains("job 0") && e.message.contains("at most 256 cells"),
        "{e}"
    );
}
