//! Prints the README's validation figures (docs/model.md §13):
//! `cargo run --release --example validation`.

use tiresweep::model::basis::BasisTables;
use tiresweep::model::design::Design;
use tiresweep::model::tire::{ContactMode, Tire};
use tiresweep::solvers::inflation::{InflationReport, inflate};
use tiresweep::solvers::loading::{LoadFigures, LoadSolver};

const IN: f64 = 0.0254;
const LBF: f64 = 4.4482216152605;
const PSI: f64 = 6894.757293168361;

fn load(t: &Tire, h: f64) -> LoadFigures {
    let b = BasisTables::new(t.model.meridional_terms, t.model.quadrature_points);
    let d = Design::new(t, &b).unwrap();
    let s = LoadSolver::new(&d, &b).unwrap();
    s.report(&s.at_deflection(h).unwrap()).unwrap().figures
}

/// Largest relative deviation from the axial-equilibrium membrane forces
/// over |s| <= 0.6 L (A9.2), skipping |cos(phi)| < 0.15.
fn membrane_deviation(t: &Tire) -> (f64, f64) {
    let b = BasisTables::new(t.model.meridional_terms, t.model.quadrature_points);
    let d = Design::new(t, &b).unwrap();
    let inf = inflate(&d, &b).unwrap();
    let (rm, l, p) = (d.midline.rho_max_width, d.midline.half_length, t.pressure);
    let (mut es, mut et) = (0.0f64, 0.0f64);
    for i in 0..=60 {
        let st = inf.station(&d, 0.6 * l * i as f64 / 60.0).unwrap();
        let g = st.point;
        let c = g.phi.cos();
        if c.abs() < 0.15 {
            continue;
        }
        let ns = p * (g.rho * g.rho - rm * rm) / (2.0 * g.rho * c);
        let nt = g.rho / c * (p - ns * g.k1);
        es = es.max((st.membrane[0] / ns - 1.0).abs());
        et = et.max((st.membrane[1] / nt - 1.0).abs());
    }
    (es, et)
}

fn main() {
    let cooper = Tire::load("cooper-8.00-14").unwrap();
    let (es, et) = membrane_deviation(&cooper);
    println!(
        "A9.2 cooper: max |N_s| dev {:.3} %, |N_th| dev {:.3} %",
        100.0 * es,
        100.0 * et
    );
    // the cooper midline as a 12-point table (0.0001 in), as in tests/inflation.rs
    let m = tiresweep::model::geometry::Midline::of_tire(&cooper).unwrap();
    let pts: Vec<_> = (0..12)
        .map(|i| m.point(m.half_length * i as f64 / 11.0))
        .collect();
    let list = |f: &dyn Fn(&tiresweep::model::geometry::MidlinePoint) -> f64| {
        pts.iter()
            .map(|p| format!("\"{} in\"", (f(p) / IN * 1e4).round() / 1e4))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let text = Tire::source_text("cooper-8.00-14")
        .unwrap()
        .replace(
            "profile = \"netting\"",
            &format!(
                "profile = \"table\"\nrho = [{}]\nz = [{}]",
                list(&|p| p.rho),
                list(&|p| p.z)
            ),
        )
        .lines()
        .filter(|l| !l.starts_with("crown_radius") && !l.starts_with("bead_"))
        .collect::<Vec<_>>()
        .join("\n");
    let (es, et) = membrane_deviation(&Tire::from_toml_str(&text).unwrap());
    println!(
        "A9.2 table profile: max |N_s| dev {:.3} %, |N_th| dev {:.3} %",
        100.0 * es,
        100.0 * et
    );

    // A9.3 netting case, as in tests/inflation.rs
    let text = Tire::source_text("cooper-8.00-14")
        .unwrap()
        .replace("crown_radius = \"13.6 in\"", "crown_radius = \"14 in\"")
        .replace("bead_radius = \"7.6 in\"", "bead_radius = \"9 in\"")
        .replace(
            "bead_half_width = \"2.5 in\"",
            "max_width_radius = \"11 in\"",
        )
        .replace("crown_angle = \"36 deg\"", "crown_angle = \"35 deg\"")
        .replace("cord_modulus = \"3.4 GPa\"", "cord_modulus = \"3 GPa\"")
        .replace("cord_diameter = \"0.66 mm\"", "cord_diameter = \"0.6 mm\"")
        .replace("end_count = \"23 /in\"", "end_count = \"26 /in\"");
    let net = Tire::from_toml_str(&text).unwrap();
    let b = BasisTables::new(net.model.meridional_terms, net.model.quadrature_points);
    let d = Design::new(&net, &b).unwrap();
    let inf = inflate(&d, &b).unwrap();
    let r = InflationReport::new(&d, &inf).unwrap().figures;
    let tm = inf
        .station(&d, d.midline.max_width_point().s)
        .unwrap()
        .cord_tension;
    println!(
        "A9.3 netting: N_s {:.2} lbf/in, N_th {:.2} lbf/in, T {:.4} lbf, T(rho_m)/T_c {:.4}",
        r.crown_N_s_N_per_m * IN / LBF,
        r.crown_N_theta_N_per_m * IN / LBF,
        r.crown_cord_tension_N / LBF,
        tm / r.crown_cord_tension_N
    );

    // convergence under doubling
    let mut fine = cooper.clone();
    fine.model.meridional_terms *= 2;
    fine.model.quadrature_points *= 2;
    fine.model.harmonics *= 2;
    let g = |t: &Tire| {
        let b = BasisTables::new(t.model.meridional_terms, t.model.quadrature_points);
        let d = Design::new(t, &b).unwrap();
        let inf = inflate(&d, &b).unwrap();
        InflationReport::new(&d, &inf)
            .unwrap()
            .figures
            .crown_growth_m
    };
    let (a, c) = (load(&cooper, IN), load(&fine, IN));
    println!(
        "A9.6 doubling N, K: crown growth {:.3} %, load {:.3} %, patch length {:.3} %",
        100.0 * (g(&fine) / g(&cooper) - 1.0),
        100.0 * (c.load_N / a.load_N - 1.0),
        100.0 * (c.patch_length_m / a.patch_length_m - 1.0)
    );

    // A8 side by side
    for mode in [ContactMode::Unilateral, ContactMode::Seed] {
        let mut t = cooper.clone();
        t.model.contact = mode;
        for h in [0.5, 1.0] {
            let f = load(&t, h * IN);
            println!(
                "A8 {mode:?} {h} in: patch half-length {:.2} in, crown deflection {:.3} in, bulge {:.3} in, load {:.0} lbf, stiffness {:.0} lbf/in, F/(pA) {:.2}",
                f.patch_half_length_m / IN,
                f.crown_deflection_m / IN,
                f.sidewall_bulge_m / IN,
                f.load_N / LBF,
                f.vertical_stiffness_N_per_m * IN / LBF,
                f.load_over_pressure_area
            );
        }
    }

    // A9.5
    for prestress in [true, false] {
        let loads: Vec<String> = [10.0, 20.0, 30.0]
            .iter()
            .map(|p| {
                let mut t = cooper.clone();
                t.pressure = p * PSI;
                t.model.prestress = prestress;
                format!("{:.0}", load(&t, IN).load_N / LBF)
            })
            .collect();
        println!(
            "A9.5 prestress = {prestress}: load at 1 in for 10/20/30 psi: {} lbf",
            loads.join(" / ")
        );
    }
}
