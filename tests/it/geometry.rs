//! Carcass geometry from the user's side: table profiles as digitised
//! (smoothing to the point precision, shape checks), netting shapes across
//! crown angles, and the plausible ranges of the tire keys.

use tiresweep::model::basis::BasisTables;
use tiresweep::model::design::Design;
use tiresweep::model::geometry::{Midline, MidlinePoint};
use tiresweep::model::tire::Tire;
use tiresweep::solvers::inflation::{InflationReport, inflate};
use tiresweep::solvers::loading::LoadSolver;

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

/// (load, contact area) at 1 in.
fn load_and_area(t: &Tire) -> (f64, f64) {
    let basis = BasisTables::new(t.model.meridional_terms, t.model.quadrature_points);
    let d = Design::new(t, &basis).unwrap();
    let s = LoadSolver::new(&d, &basis).unwrap();
    let r = s.report(&s.at_deflection(IN).unwrap()).unwrap().figures;
    (r.load_N, r.contact_area_m2)
}

/// Exact samples (17 digits) are interpolated, by the default precision
/// the digits give, to the shape's load (4,884.0 N) and area; samples
/// rounded to 0.01 in are smoothed (0.005 in) to within 2 %. The loads are
/// held to the digits docs/model.md §2.3 and §13.5 print (11, 41 and 200
/// points: 4,883.9 / 4,884.0 / 4,884.0 N exact, the area to 0.01 %; 4,930 /
/// 4,861 / 4,892 N rounded): this program's earlier figures, a regression
/// guard; the exact shape is the check.
#[test]
fn digitised_table_profiles_give_the_load_of_the_exact_shape() {
    let (load, area) = load_and_area(&Tire::load("cooper-8.00-14").unwrap());
    assert!((load - 4884.0).abs() <= 0.05, "{load}");
    for (n, exact, rounded) in [
        (11, 4883.9, 4930.0),
        (41, 4884.0, 4861.0),
        (200, 4884.0, 4892.0),
    ] {
        // (digits, the load quoted, to within, the area to within)
        for (digits, quoted, unit, within) in
            [(None, exact, 0.1, 1e-4), (Some(2), rounded, 1.0, 0.02)]
        {
            let (rho, z) = sampled(n, digits);
            let t = Tire::from_toml_str(&table_text(&rho, &z, "")).unwrap();
            let (f, a) = load_and_area(&t);
            eprintln!(
                "{n} points, {digits:?} digits: {f:.1} N vs {load:.1} N, area {a:.6} vs {area:.6}"
            );
            assert!(
                (f - quoted).abs() <= 0.5 * unit && (f / load - 1.0).abs() < 0.02,
                "{n} points rounded to {digits:?} decimals: load {f} is not quoted {quoted}"
            );
            assert!(
                (a / area - 1.0).abs() < within,
                "{n} points rounded to {digits:?} decimals: area {a} vs {area}"
            );
        }
    }
}

/// The error of a tire text (resolved, then built), as text.
fn tire_error(text: &str) -> String {
    match Tire::from_toml_str(text) {
        Err(e) => e.to_string(),
        Ok(t) => match Midline::of_tire(&t) {
            Err(e) => e.to_string(),
            Ok(_) => panic!("{text} was accepted"),
        },
    }
}

#[test]
fn a_dense_digitised_table_is_fast_and_right_and_a_huge_one_is_refused() {
    let (exact, _) = load_and_growth(&Tire::load("cooper-8.00-14").unwrap());
    // digitised to 0.001 in: at 0.01 in, neighbours 0.0045 in apart repeat
    let (rho, z) = sampled(2000, Some(3));
    let start = std::time::Instant::now();
    let t = Tire::from_toml_str(&table_text(&rho, &z, "point_precision = \"0.0005 in\"")).unwrap();
    let m = Midline::of_tire(&t).unwrap();
    assert!(start.elapsed().as_secs_f64() < 2.0, "{:?}", start.elapsed());
    assert!(m.half_length > 0.0);
    let (f, _) = load_and_growth(&t);
    assert!((f / exact - 1.0).abs() < 0.02, "{f} vs {exact}");
    let many = vec!["0.3"; 5001].join(", ");
    let e = tire_error(&table_text(&many, &many, ""));
    assert!(
        e.contains("carcass.rho: 5001 points is outside the plausible range [4, 5000]"),
        "{e}"
    );
}

#[test]
fn point_precision_is_checked_and_too_coarse_a_precision_is_an_error() {
    let (rho, z) = sampled(11, Some(2));
    let e = tire_error(&table_text(&rho, &z, "point_precision = \"1 in\""));
    assert!(
        e.contains("carcass.point_precision: 1 in is outside the plausible range [0, 0.19685] in"),
        "{e}"
    );
    // a section 16 mm across digitised to 5 mm: a parabola fits within that
    let t: Vec<f64> = (0..8).map(|i| 2.4 * i as f64 / 7.0).collect();
    let rho: Vec<f64> = t.iter().map(|t| 0.25 + 0.008 * t.cos()).collect();
    let z: Vec<f64> = t.iter().map(|t| 0.008 * t.sin()).collect();
    let e = Midline::from_points(&rho, &z, 5e-3)
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("carcass.point_precision: "), "{e}");
    assert!(e.contains("even the smoothest curve"), "{e}");
    assert!(Midline::from_points(&rho, &z, 1e-5).is_ok());
    // exact points at precision 0 are interpolated: the spline passes
    // through every one
    let (rho, z) = sampled(11, None);
    let t = Tire::from_toml_str(&table_text(&rho, &z, "point_precision = 0")).unwrap();
    let m = Midline::of_tire(&t).unwrap();
    let cooper = Midline::of_tire(&Tire::load("cooper-8.00-14").unwrap()).unwrap();
    let bead = m.point(m.half_length);
    let want = cooper.point(cooper.half_length);
    assert!((bead.rho - want.rho).abs() < 1e-12 && (bead.z - want.z).abs() < 1e-12);
}

/// The sampled cooper points as numbers (m), for editing.
fn points(n: usize) -> (Vec<f64>, Vec<f64>) {
    let m = Midline::of_tire(&Tire::load("cooper-8.00-14").unwrap()).unwrap();
    (0..n)
        .map(|i| {
            let p = m.point(m.half_length * i as f64 / (n - 1) as f64);
            (p.rho, p.z)
        })
        .unzip()
}

fn list(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x}"))
        .collect::<Vec<_>>()
        .join(", ")
}

#[test]
fn table_profiles_are_checked_as_shapes_by_point_index() {
    let (rho, z) = points(11);
    let err = |rho: &[f64], z: &[f64]| tire_error(&table_text(&list(rho), &list(z), ""));
    // unsorted: points 4 and 5 swapped
    let (mut r, mut zz) = (rho.clone(), z.clone());
    r.swap(4, 5);
    zz.swap(4, 5);
    let e = err(&r, &zz);
    assert!(e.starts_with("carcass.rho[5]: "), "{e}");
    assert!(e.contains("is above carcass.rho[4]"), "{e}");
    // a loop: the last points climb back toward the crown
    let mut r = rho.clone();
    r[9] = rho[6];
    r[10] = rho[5];
    let e = err(&r, &z);
    assert!(e.starts_with("carcass.rho[9]: "), "{e}");
    // zig-zag: point 6 thrown far to the side and back
    let mut zz = z.clone();
    zz[6] = z[6] + 0.2;
    zz[7] = z[7] - 0.0;
    let mut r = rho.clone();
    r[6] = 0.5 * (rho[5] + rho[6]);
    let e = err(&r, &zz);
    assert!(e.starts_with("carcass.z[6]: "), "{e}");
    assert!(e.contains("zig-zag"), "{e}");
    // negative z
    let mut zz = z.clone();
    zz[3] = -0.01;
    let e = err(&rho, &zz);
    assert!(
        e.contains("carcass.z[3]: -0.01 is outside the plausible range [0, 2.5] m"),
        "{e}"
    );
    // a repeated point
    let (mut r, mut zz) = (rho.clone(), z.clone());
    r[7] = r[6];
    zz[7] = zz[6];
    let e = err(&r, &zz);
    assert!(e.contains("carcass.rho[7]: point 7 repeats point 6"), "{e}");
    // not starting at the crown
    let mut zz = z.clone();
    zz[0] = 0.01;
    let e = err(&rho, &zz);
    assert!(e.starts_with("carcass.z[0]: must be 0"), "{e}");
}

/// The cooper tire at crown angle `deg`.
fn cooper_at(deg: f64) -> Result<Tire, String> {
    let text = cooper_text().replace(
        "crown_angle = \"36 deg\"",
        &format!("crown_angle = \"{deg} deg\""),
    );
    let t = Tire::from_toml_str(&text).map_err(|e| e.to_string())?;
    Midline::of_tire(&t).map_err(|e| e.to_string())?;
    Ok(t)
}

#[test]
fn netting_shapes_are_continuous_across_crown_angles() {
    // 29.9 and 30.05 deg solved before, 29.8 and 30.0 failed between them
    let solved: Vec<(f64, (f64, f64))> = [29.8, 29.9, 30.0, 30.05]
        .iter()
        .map(|&a| (a, load_and_growth(&cooper_at(a).unwrap())))
        .collect();
    for w in solved.windows(2) {
        let ((a, (fa, ga)), (b, (fb, gb))) = (w[0], w[1]);
        eprintln!("{a}: {fa} N {ga} m; {b}: {fb} N {gb} m");
        assert!(
            (fa / fb - 1.0).abs() < 0.01,
            "load {fa} at {a} deg, {fb} at {b} deg"
        );
        assert!(
            (ga / gb - 1.0).abs() < 0.02,
            "growth {ga} at {a} deg, {gb} at {b} deg"
        );
    }
    // below about 29.55 deg no net reaches a 2.5 in bead half-width: the
    // narrowest shape (the net turning back exactly at the bead) is wider.
    // The reachable range is an ordered, finite interval that closes in on
    // 2.5 in as the angle rises.
    let mut last_min = f64::INFINITY;
    for a in [28.0, 29.0, 29.5] {
        let e = cooper_at(a).unwrap_err();
        let tail = e
            .split("lie between ")
            .nth(1)
            .unwrap_or_else(|| panic!("{e}"));
        let v: Vec<f64> = tail
            .split(" m")
            .filter_map(|x| x.trim_start_matches(" and").trim().parse().ok())
            .collect();
        assert_eq!(v.len(), 2, "{e}");
        assert!(v[0].is_finite() && v[1].is_finite() && v[0] <= v[1], "{e}");
        assert!(v[0] > 2.5 * IN && v[0] < last_min, "{e}");
        last_min = v[0];
    }
    assert!(last_min < 2.52 * IN, "{last_min}");
    // far below, no net closes at all
    let e = cooper_at(25.0).unwrap_err();
    assert!(
        e.contains("no net of cords at plies.crown_angle 25.00 deg closes"),
        "{e}"
    );
    // near 0 the shooting overflows: no range of absurd or infinite bounds
    // is offered, only what to raise
    let e = cooper_at(0.01).unwrap_err();
    assert!(
        e.contains("no net of cords at plies.crown_angle 0.01 deg closes")
            && e.contains("raise plies.crown_angle")
            && !e.contains("lie between"),
        "{e}"
    );
}

#[test]
fn every_tire_key_has_a_plausible_range() {
    let text = cooper_text();
    let with = |old: &str, new: &str| {
        assert!(text.contains(old), "{old}");
        text.replace(old, new)
    };
    let model = |line: &str| format!("{text}\n[model]\n{line}\n");
    let cases = [
        (
            with("count = 4", "count = 1000000"),
            "plies.count: 1000000 is outside the plausible range [2, 40]",
        ),
        (
            with("cord_modulus = \"3.4 GPa\"", "cord_modulus = \"1e-300 Pa\""),
            "plies.cord_modulus: 1e-300 Pa is outside the plausible range [100000000, 1000000000000] Pa",
        ),
        (
            with("crown_radius = \"13.6 in\"", "crown_radius = \"1e300 m\""),
            "carcass.crown_radius: 1e300 m is outside the plausible range (0.05, 5] m",
        ),
        (
            with("pressure = \"20 psi\"", "pressure = \"1e30 psi\""),
            "inflation.pressure: 1e30 psi is outside the plausible range [1, 290.08] psi",
        ),
        (
            with("gauge = \"1.0 mm\"", "gauge = \"1 m\""),
            "plies.gauge: 1 m is outside the plausible range [0.00005, 0.02] m",
        ),
        (
            with("end_count = \"23 /in\"", "end_count = \"1e6 /in\""),
            "plies.end_count: 1e6 /in is outside the plausible range [2.54, 2540] /in",
        ),
        (
            with("shear_modulus = \"1.0 MPa\"", "shear_modulus = \"1 Pa\""),
            "rubber.shear_modulus: 1 Pa is outside the plausible range [10000, 1000000000] Pa",
        ),
        (
            with("poisson = 0.5", "poisson = 0.7"),
            "rubber.poisson: 0.7 is outside the plausible range [0, 0.5]",
        ),
        (
            with("modulus = \"6 MPa\"", "modulus = \"6e20 MPa\""),
            "tread.modulus: 6e20 MPa is outside the plausible range [0.1, 10000] MPa",
        ),
        (
            with("crown_angle = \"36 deg\"", "crown_angle = \"89.5 deg\""),
            "plies.crown_angle: 89.5 deg is outside the plausible range (0, 89] deg",
        ),
        (
            model("meridional_terms = 1000"),
            "model.meridional_terms: 1000 is outside the plausible range [1, 64]",
        ),
        (
            model("harmonics = 1000"),
            "model.harmonics: 1000 is outside the plausible range [0, 256]",
        ),
        (
            model("quadrature_points = 1000000"),
            "model.quadrature_points: 1000000 is outside the plausible range [2, 2048]",
        ),
        (
            model("tread_cells_theta = 100000"),
            "model.tread_cells_theta: 100000 is outside the plausible range [4, 256]",
        ),
        (
            model("tread_cells_s = 64\ntread_cells_theta = 256"),
            "model.tread_cells_theta: model.tread_cells_s x model.tread_cells_theta = 64 x 256",
        ),
    ];
    let wrong: Vec<String> = cases
        .iter()
        .filter_map(|(text, want)| {
            let e = Tire::from_toml_str(text).unwrap_err().to_string();
            (!e.contains(want)).then(|| format!("expected {want:?} in {e:?}"))
        })
        .collect();
    assert!(wrong.is_empty(), "{wrong:#?}");
    // the embedded tires are inside every range
    for (name, _) in tiresweep::model::tire::EMBEDDED {
        Tire::load(name).unwrap();
    }
}

/// 11 points of the default midline joined by straight lines and sampled
/// at 200 points along them (exact digits): each segment's points lie on
/// its chord.
fn polyline_table() -> (String, String) {
    let m = Midline::of_tire(&Tire::load("cooper-8.00-14").unwrap()).unwrap();
    let corners: Vec<MidlinePoint> = (0..11)
        .map(|i| m.point(m.half_length * i as f64 / 10.0))
        .collect();
    let (mut rho, mut z) = (vec![], vec![]);
    for k in 0..200 {
        let f = 10.0 * k as f64 / 199.0;
        let i = (f.floor() as usize).min(9);
        let u = f - i as f64;
        let (a, b) = (&corners[i], &corners[i + 1]);
        rho.push(a.rho + u * (b.rho - a.rho));
        z.push(a.z + u * (b.z - a.z));
    }
    let list = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:e}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    (list(&rho), list(&z))
}

/// A digitisation by line segments is refused, naming its corners and the
/// point precision that smooths them; with that precision it gives the
/// load of the shape it samples. Exact samples of a smooth midline are
/// interpolated (the default precision comes from the digits written) and
/// give its load to 0.2 %, rounded ones are smoothed to 2 %.
#[test]
fn a_polyline_table_is_refused_and_written_digits_set_the_precision() {
    let (rho, z) = polyline_table();
    let e = tire_error(&table_text(&rho, &z, ""));
    assert!(
        e.starts_with(
            "carcass.rho: the table runs straight between sharp turns at points 19-20, 39-40,"
        ),
        "{e}"
    );
    let p = e.split("carcass.point_precision = \"").nth(1).unwrap();
    let p = p.split('"').next().unwrap().to_string();
    let (exact, _) = load_and_growth(&Tire::load("cooper-8.00-14").unwrap());
    let t =
        Tire::from_toml_str(&table_text(&rho, &z, &format!("point_precision = \"{p}\""))).unwrap();
    let (f, _) = load_and_growth(&t);
    // rounded, not recovered: 5,409 N at 0.034 in against 4,884 N
    // (docs/model.md §2.3's digits, this program's: a regression guard)
    eprintln!("polyline at {p}: {f:.1} N vs {exact:.1} N");
    assert_eq!(p, "0.034 in");
    assert!((f - 5409.0).abs() <= 0.5, "{f} vs {exact}");
    assert!(
        e.contains("Give the 11 points the segments join instead"),
        "{e}"
    );
    // the 11 points themselves, exact: interpolated, the load of the shape
    let (rho, z) = sampled(11, None);
    let (f, _) = load_and_growth(&Tire::from_toml_str(&table_text(&rho, &z, "")).unwrap());
    assert!((f / exact - 1.0).abs() < 0.002, "{f} vs {exact}");
    assert!((f - 4884.0).abs() <= 0.5, "{f}");
}

/// docs/model.md §2.3, why the spline is fitted and its precision read
/// from the digits: the default midline at 41 points rounded to 0.01 in
/// gives 27,339 N at 1 in through an interpolating spline, and its 41 exact
/// points smoothed at a fixed 0.005 in give 4,875 N, against the shape's
/// 4,884 N (this program's figures: a regression guard of the text).
#[test]
fn the_precision_choices_cost_what_the_docs_say() {
    for (digits, precision, quoted) in [(Some(2), "0 in", 27339.0), (None, "0.005 in", 4875.0)] {
        let (rho, z) = sampled(41, digits);
        let text = table_text(&rho, &z, &format!("point_precision = \"{precision}\""));
        let (f, _) = load_and_growth(&Tire::from_toml_str(&text).unwrap());
        assert!(
            (f - quoted).abs() <= 0.5,
            "{digits:?} digits at {precision}: {f} is not quoted {quoted}"
        );
    }
}
