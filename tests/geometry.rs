//! Carcass geometry from the user's side: table profiles as digitised
//! (smoothing to the point precision, shape checks), netting shapes across
//! crown angles, and the plausible ranges of the tire keys.

use tiresweep::basis::BasisTables;
use tiresweep::design::Design;
use tiresweep::geometry::{Midline, MidlinePoint};
use tiresweep::inflation::{InflationReport, inflate};
use tiresweep::loading::LoadSolver;
use tiresweep::tire::Tire;

const IN: f64 = 0.0254;

fn cooper_text() -> String {
    Tire::source_text("cooper-8.00-14").unwrap()
}

/// The cooper tire with its carcass replaced by `rho`/`z` lists (TOML
/// values) and extra carcass lines.
fn table_text(rho: &str, z: &str, extra: &str) -> String {
    cooper_text()
        .replace(
            "profile = \"netting\"",
            &format!("profile = \"table\"\nrho = [{rho}]\nz = [{z}]\n{extra}"),
        )
        .lines()
        .filter(|l| !l.starts_with("crown_radius") && !l.starts_with("bead_"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The cooper netting midline sampled at `n` points equally spaced in arc
/// length, written in inches rounded to `digits` decimals (None: exact).
fn sampled(n: usize, digits: Option<i32>) -> (String, String) {
    let m = Midline::of_tire(&Tire::load("cooper-8.00-14").unwrap()).unwrap();
    let pts: Vec<MidlinePoint> = (0..n)
        .map(|i| m.point(m.half_length * i as f64 / (n - 1) as f64))
        .collect();
    let fmt = |v: f64| match digits {
        Some(d) => {
            let f = 10f64.powi(d);
            format!("\"{} in\"", (v / IN * f).round() / f)
        }
        None => format!("{v:e}"),
    };
    let list =
        |f: fn(&MidlinePoint) -> f64| pts.iter().map(|p| fmt(f(p))).collect::<Vec<_>>().join(", ");
    (list(|p| p.rho), list(|p| p.z))
}

/// (load at 1 in, crown growth) of a tire.
fn load_and_growth(t: &Tire) -> (f64, f64) {
    let basis = BasisTables::new(t.model.meridional_terms, t.model.quadrature_points);
    let d = Design::new(t, &basis).unwrap();
    let growth = InflationReport::new(&d, &inflate(&d, &basis).unwrap())
        .unwrap()
        .figures
        .crown_growth_m;
    let s = LoadSolver::new(&d, &basis).unwrap();
    (s.at_deflection(IN).unwrap().load, growth)
}

#[test]
fn digitised_table_profiles_give_the_load_of_the_exact_shape() {
    let (exact, _) = load_and_growth(&Tire::load("cooper-8.00-14").unwrap());
    for n in [11, 41, 200] {
        for digits in [None, Some(2)] {
            let (rho, z) = sampled(n, digits);
            let t = Tire::from_toml_str(&table_text(&rho, &z, "")).unwrap();
            let (f, _) = load_and_growth(&t);
            eprintln!("{n} points, {digits:?} digits: {f:.1} N vs {exact:.1} N");
            assert!(
                (f / exact - 1.0).abs() < 0.02,
                "{n} points rounded to {digits:?} decimals: {f} N vs {exact} N"
            );
        }
    }
}
