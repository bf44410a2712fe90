//! Discretisation study (docs/model.md §13.5): load and
//! patch length of the cooper tire at 1 in for given N K Q ns nt quintuples:
//! `cargo run --release --example study -- 16 32 48 8 24  32 64 96 8 24`.

use tiresweep::{model::basis, model::design, model::tire, solvers::loading};

fn run(n: usize, k: usize, q: usize, ns: usize, nt: usize) -> (f64, f64) {
    let mut t = tire::Tire::load("cooper-8.00-14").unwrap();
    t.model.meridional_terms = n;
    t.model.harmonics = k;
    t.model.quadrature_points = q;
    t.model.tread_cells_s = ns;
    t.model.tread_cells_theta = nt;
    let basis = basis::BasisTables::new(n, q);
    let d = design::Design::new(&t, &basis).unwrap();
    let s = loading::LoadSolver::new(&d, &basis).unwrap();
    let r = s.report(&s.at_deflection(0.0254).unwrap()).unwrap();
    (r.figures.load_N, r.figures.patch_length_m)
}

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("integers: N K Q ns nt ..."))
        .collect();
    for c in args.chunks(5).filter(|c| c.len() == 5) {
        let (f, pl) = run(c[0], c[1], c[2], c[3], c[4]);
        println!(
            "N={} K={} Q={} cells {}x{}: load {f:.1} N, patch length {pl:.5} m",
            c[0], c[1], c[2], c[3], c[4]
        );
    }
}
