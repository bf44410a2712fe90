use tiresweep::*;
fn run(n: usize, k: usize, q: usize, ns: usize, nt: usize) -> (f64, f64, f64) {
    let mut t = tire::Tire::load("cooper-8.00-14").unwrap();
    t.model.meridional_terms = n;
    t.model.harmonics = k;
    t.model.quadrature_points = q;
    t.model.tread_cells_s = ns;
    t.model.tread_cells_theta = nt;
    let basis = basis::BasisTables::new(n, q);
    let d = design::Design::new(&t, &basis).unwrap();
    let s = loading::LoadSolver::new(&d, &basis).unwrap();
    let c = s.at_deflection(0.0254).unwrap();
    let r = s.report(&c).unwrap();
    (
        r.figures.load_N,
        r.figures.patch_length_m,
        r.figures.patch_width_m,
    )
}
fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    for c in args.chunks(5) {
        let (f, pl, pw) = run(c[0], c[1], c[2], c[3], c[4]);
        println!(
            "N={} K={} Q={} ns={} nt={}: load {:.2} patch {:.5} width {:.5}",
            c[0], c[1], c[2], c[3], c[4], f, pl, pw
        );
    }
}
