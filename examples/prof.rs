use tiresweep::*;
fn main() {
    let t = tire::Tire::load("cooper-8.00-14").unwrap();
    let basis = basis::BasisTables::new(16, 48);
    for _ in 0..std::env::args().nth(1).map_or(200, |a| a.parse().unwrap()) {
        let d = design::Design::new(&t, &basis).unwrap();
        let s = loading::LoadSolver::new(&d, &basis).unwrap();
        let c = s.at_deflection(0.0254).unwrap();
        let _ = s.report(&c).unwrap();
    }
}
