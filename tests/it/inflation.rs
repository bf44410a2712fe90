//! Model A, stage 1 (inflation): the public checks A9.1-A9.3 of docs/model.md §13.3 and
//! the convergence of the inflated figures.

use tiresweep::model::basis::BasisTables;
use tiresweep::model::design::Design;
use tiresweep::model::geometry::{Midline, MidlinePoint};
use tiresweep::model::kinematics::{Fields, strains};
use tiresweep::model::tire::Tire;
use tiresweep::solvers::inflation::{Inflation, InflationReport, inflate};

const IN: f64 = 0.0254;
const PSI: f64 = 6894.757293168361;
const LBF: f64 = 4.4482216152605;

fn solve(t: &Tire) -> (Design, Inflation) {
    let basis = BasisTables::new(t.model.meridional_terms, t.model.quadrature_points);
    let d = Design::new(t, &basis).unwrap();
    let inf = inflate(&d, &basis).unwrap();
    (d, inf)
}

/// An elliptical (non-circular, non-netting) meridian given as a table.
fn ellipse_table() -> (Vec<f64>, Vec<f64>) {
    let (rho0, a, b) = (0.255, 0.09, 0.11);
    let n = 16;
    let t: Vec<f64> = (0..n).map(|i| 2.2 * i as f64 / (n - 1) as f64).collect();
    (
        t.iter().map(|t| rho0 + a * t.cos()).collect(),
        t.iter().map(|t| b * t.sin()).collect(),
    )
}

/// A table-profile tire: the cooper midline as a tire engineer would type it,
/// 12 stations to 0.0001 in (a CAD export, stated exact: `point_precision =
/// 0` interpolates them), on the cooper's plies and tread.
fn table_tire() -> Tire {
    let cooper = Tire::load("cooper-8.00-14").unwrap();
    let m = Midline::of_tire(&cooper).unwrap();
    let round = |x: f64| (x / IN * 1e4).round() / 1e4;
    let pts: Vec<_> = (0..12)
        .map(|i| m.point(m.half_length * i as f64 / 11.0))
        .collect();
    let list = |f: &dyn Fn(&MidlinePoint) -> f64| {
        pts.iter()
            .map(|p| format!("\"{} in\"", round(f(p))))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let text = Tire::source_text("cooper-8.00-14")
        .unwrap()
        .replace(
            "profile = \"netting\"",
            &format!(
                "profile = \"table\"\nrho = [{}]\nz = [{}]\npoint_precision = 0",
                list(&|p| p.rho),
                list(&|p| p.z)
            ),
        )
        .lines()
        .filter(|l| !l.starts_with("crown_radius") && !l.starts_with("bead_"))
        .collect::<Vec<_>>()
        .join("\n");
    let t = Tire::from_toml_str(&text).unwrap();
    assert!(matches!(
        t.profile,
        tiresweep::model::tire::Profile::Table { .. }
    ));
    t
}

/// Field amplitudes and s-derivatives by fourth-order central differences
/// along the midline.
fn numeric_fields(m: &Midline, s: f64, f: impl Fn(&MidlinePoint) -> [f64; 3]) -> Fields {
    let h = 2e-3 * m.half_length;
    let at: Vec<[f64; 3]> = (-2..=2).map(|i| f(&m.point(s + i as f64 * h))).collect();
    let d1 = |c: usize| (at[0][c] - 8.0 * at[1][c] + 8.0 * at[3][c] - at[4][c]) / (12.0 * h);
    let d2 = |c: usize| {
        (-at[0][c] + 16.0 * at[1][c] - 30.0 * at[2][c] + 16.0 * at[3][c] - at[4][c])
            / (12.0 * h * h)
    };
    Fields {
        u: at[2][0],
        u_s: d1(0),
        v: at[2][1],
        v_s: d1(1),
        w: at[2][2],
        w_s: d1(2),
        w_ss: d2(2),
    }
}

/// A9.1: the six rigid-body motions give zero strain and curvature change on
/// a curved, non-circular meridian.
#[test]
fn rigid_body_motions_are_strain_free() {
    let (rho, z) = ellipse_table();
    let cooper = Tire::load("cooper-8.00-14").unwrap();
    // the netting midline is smooth to all orders: numerical differentiation
    // is accurate to ~1e-9; the quintic spline's third derivative is only
    // continuous, which limits the finite differences to ~1e-5.
    for (m, tol) in [
        (Midline::of_tire(&cooper).unwrap(), 1e-7),
        (Midline::from_table(&rho, &z).unwrap(), 2e-5),
    ] {
        rigid_modes_on(&m, tol);
    }
}

fn rigid_modes_on(m: &Midline, tol: f64) {
    // (k, amplitudes (U, V, W) as functions of the midline point). k = -1 and
    // k = 0 with v stand for the other parity (u, w ~ sin, v ~ cos).
    type Mode = (f64, fn(&MidlinePoint) -> [f64; 3]);
    let modes: [(&str, Mode); 6] = [
        (
            "translation along the axle",
            (0.0, |p| [p.phi.cos(), 0.0, p.phi.sin()]),
        ),
        (
            "vertical translation",
            (1.0, |p| [-p.phi.sin(), -1.0, p.phi.cos()]),
        ),
        (
            "fore-aft translation",
            (-1.0, |p| [-p.phi.sin(), 1.0, p.phi.cos()]),
        ),
        ("spin about the axle", (0.0, |p| [0.0, p.rho, 0.0])),
        (
            "rotation about the travel axis",
            (1.0, |p| {
                let (s, c) = p.phi.sin_cos();
                [-p.z * s - p.rho * c, -p.z, p.z * c - p.rho * s]
            }),
        ),
        (
            "rotation about the vertical",
            (-1.0, |p| {
                let (s, c) = p.phi.sin_cos();
                [p.z * s + p.rho * c, -p.z, p.rho * s - p.z * c]
            }),
        ),
    ];
    let l = m.half_length;
    for (name, (k, mode)) in modes {
        // the spin has v = rho; take the k = 0 kinematics of the other parity
        for i in 1..40 {
            let s = -0.95 * l + 1.9 * l * i as f64 / 40.0;
            let f = numeric_fields(m, s, mode);
            let e = strains(k, &m.point(s), &f).deformation();
            // strains are dimensionless, curvatures per length: scale by L
            let scale = [1.0, 1.0, 1.0, l, l, l];
            for (j, v) in e.iter().enumerate() {
                assert!(
                    (v * scale[j]).abs() < tol,
                    "{name}: strain {j} = {v:e} at s = {s:.4}"
                );
            }
        }
        // and a deformation that is not rigid is not strain-free
        let f = numeric_fields(m, 0.3 * l, |p| [0.0, 0.0, p.rho]);
        let e = strains(0.0, &m.point(0.3 * l), &f).deformation();
        assert!(e[1] > 0.5, "eps_th {}", e[1]);
    }
}

/// A9.2: stage-1 membrane forces match axial equilibrium,
/// N_s = p (rho^2 - rho_m^2) / (2 rho cos(phi)), N_th = rho/cos(phi) (p - N_s/r1),
/// within 2 % over the middle 60 % of the meridian; the largest deviations
/// of N_s and N_th, in per cent to 0.01 (docs/model.md §13.5 quotes them).
fn check_membrane_equilibrium(t: &Tire) -> [f64; 2] {
    let (d, inf) = solve(t);
    let p = t.pressure;
    let rm = d.midline.rho_max_width;
    let l = d.midline.half_length;
    let mut checked = 0;
    let mut worst = [0.0f64; 2];
    for i in 0..=60 {
        let s = 0.6 * l * i as f64 / 60.0;
        let st = inf.station(&d, s).unwrap();
        let g = st.point;
        let c = g.phi.cos();
        // the closed forms are 0/0 at the max-width point: skip its vicinity
        if c.abs() < 0.15 {
            continue;
        }
        let ns = p * (g.rho * g.rho - rm * rm) / (2.0 * g.rho * c);
        let nt = g.rho / c * (p - ns * g.k1);
        let [ns_h, nt_h] = st.membrane;
        assert!(
            (ns_h / ns - 1.0).abs() < 0.02,
            "{}: N_s {ns_h} vs {ns} at s = {s:.4}",
            t.name
        );
        assert!(
            (nt_h / nt - 1.0).abs() < 0.02,
            "{}: N_th {nt_h} vs {nt} at s = {s:.4}",
            t.name
        );
        worst = [
            worst[0].max((ns_h / ns - 1.0).abs()),
            worst[1].max((nt_h / nt - 1.0).abs()),
        ];
        checked += 1;
    }
    assert!(checked > 30);
    worst.map(|w| (w * 1e4).round() / 100.0)
}

#[test]
fn membrane_forces_match_axial_equilibrium_on_the_cooper_tire() {
    // as quoted (this program's earlier values: a regression guard)
    let w = check_membrane_equilibrium(&Tire::load("cooper-8.00-14").unwrap());
    assert_eq!(w, [0.43, 0.80]);
}

#[test]
fn membrane_forces_match_axial_equilibrium_on_a_table_profile() {
    let w = check_membrane_equilibrium(&table_tire());
    assert_eq!(w, [0.48, 1.11]);
}

/// A9.3: netting theory worked case (p = 20 psi, rho_c = 14 in, rho_m = 11 in,
/// beta_c = 35 deg, 4 plies, 26 ends/in, cord modulus 1000x the rubber's).
#[test]
fn netting_worked_case() {
    let text = r#"
        name = "netting check"
        [carcass]
        profile = "netting"
        crown_radius = "14 in"
        max_width_radius = "11 in"
        bead_radius = "9 in"
        [plies]
        count = 4
        crown_angle = "35 deg"
        cord_modulus = "3 GPa"
        cord_diameter = "0.6 mm"
        end_count = "26 /in"
        gauge = "1 mm"
        [rubber]
        shear_modulus = "1 MPa"
        [tread]
        crown_thickness = "10 mm"
        width = "5 in"
        surface_radius = "10 in"
        modulus = "6 MPa"
        land_ratio = 0.7
        [inflation]
        pressure = "20 psi"
    "#;
    let t = Tire::from_toml_str(text).unwrap();
    assert!((t.pressure / PSI - 20.0).abs() < 1e-12);
    let (d, inf) = solve(&t);
    let r = InflationReport::new(&d, &inf).unwrap();
    let lbf_in = LBF / IN;
    let within = |got: f64, want: f64, what: &str| {
        assert!((got / want - 1.0).abs() < 0.03, "{what}: {got} vs {want}");
    };
    within(
        r.figures.crown_N_s_N_per_m / lbf_in,
        53.57,
        "crown N_s (lbf/in)",
    );
    within(
        r.figures.crown_N_theta_N_per_m / lbf_in,
        109.26,
        "crown N_theta (lbf/in)",
    );
    within(
        r.figures.crown_cord_tension_N / LBF,
        1.566,
        "crown cord tension (lbf)",
    );
    let mw = d.midline.max_width_point();
    let t_m = inf.station(&d, mw.s).unwrap().cord_tension;
    within(t_m / r.figures.crown_cord_tension_N, 0.562, "T(rho_m)/T_c");
    // and to the digits docs/model.md §13.5 prints (this program's: a
    // regression guard; the seed's closed forms above are the check)
    for (got, quoted, unit, what) in [
        (r.figures.crown_N_s_N_per_m / lbf_in, 53.66, 0.01, "N_s"),
        (
            r.figures.crown_N_theta_N_per_m / lbf_in,
            108.06,
            0.01,
            "N_theta",
        ),
        (r.figures.crown_cord_tension_N / LBF, 1.539, 0.001, "T_c"),
        (
            t_m / r.figures.crown_cord_tension_N,
            0.569,
            0.001,
            "T(rho_m)/T_c",
        ),
    ] {
        assert!(
            (got - quoted).abs() <= 0.5 * unit,
            "{what}: {got} is not quoted {quoted}"
        );
    }
    assert!((r.figures.rho_max_width_m / IN - 11.0).abs() < 1e-6);
}

/// docs/model.md §9.3: the inflated cooper tire's cords at the maximum
/// width carry 0.55 of the crown's tension (netting: largest at the crown;
/// measured 0.553).
#[test]
fn sidewall_cords_carry_a_part_of_the_crown_tension() {
    let t = Tire::load("cooper-8.00-14").unwrap();
    let (d, inf) = solve(&t);
    let crown = InflationReport::new(&d, &inf)
        .unwrap()
        .figures
        .crown_cord_tension_N;
    let mw = d.midline.max_width_point();
    let ratio = inf.station(&d, mw.s).unwrap().cord_tension / crown;
    assert!((ratio - 0.55).abs() <= 0.005, "{ratio}");
}

/// Doubling the meridional terms moves the crown growth by under 0.001 %,
/// as docs/model.md §13.5 quotes.
#[test]
fn crown_growth_converges_under_doubling_n() {
    let mut t = Tire::load("cooper-8.00-14").unwrap();
    let growth = |t: &Tire| {
        let (d, inf) = solve(t);
        InflationReport::new(&d, &inf)
            .unwrap()
            .figures
            .crown_growth_m
    };
    let base = growth(&t);
    t.model.meridional_terms *= 2;
    t.model.quadrature_points *= 2;
    let fine = growth(&t);
    assert!((base / fine - 1.0).abs() < 1e-5, "{base} vs {fine}");
    assert!(base > 0.0);
}
