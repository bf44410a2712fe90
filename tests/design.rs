//! The design engineer's outputs: cord tension by zone of the meridian and the
//! cord safety factors (README "Outputs").

use tiresweep::basis::BasisTables;
use tiresweep::design::Design;
use tiresweep::inflation::InflationReport;
use tiresweep::loading::{LoadReport, LoadSolver};
use tiresweep::tire::Tire;

const IN: f64 = 0.0254;

fn with_solver<R>(t: &Tire, f: impl FnOnce(&LoadSolver) -> R) -> R {
    let basis = BasisTables::new(t.model.meridional_terms, t.model.quadrature_points);
    let d = Design::new(t, &basis).unwrap();
    let s = LoadSolver::new(&d, &basis).unwrap();
    f(&s)
}

fn report(t: &Tire, h: f64) -> LoadReport {
    with_solver(t, |s| s.report(&s.at_deflection(h).unwrap()).unwrap())
}

fn cooper() -> Tire {
    Tire::load("cooper-8.00-14").unwrap()
}

#[test]
fn zone_maxima_split_the_overall_maximum_and_the_bead_clamp_holds_it_at_1_in() {
    let r = report(&cooper(), 1.0 * IN).figures;
    let zones = [
        r.max_cord_tension_crown_N,
        r.max_cord_tension_sidewall_N,
        r.max_cord_tension_bead_N,
    ];
    for z in zones {
        assert!(z > 0.0 && z <= r.max_cord_tension_N, "{zones:?}");
    }
    assert_eq!(
        zones.iter().copied().fold(0.0, f64::max),
        r.max_cord_tension_N
    );
    // the clamp artefact: the bead zone holds the maximum, nearly twice the
    // crown band's (measured 23.95 N against 12.45 N)
    assert_eq!(r.max_cord_tension_bead_N, r.max_cord_tension_N);
    assert!(
        r.max_cord_tension_bead_N > 1.5 * r.max_cord_tension_crown_N,
        "{zones:?}"
    );
    // the overall peak lies in the bead zone of the meridian
    with_solver(&cooper(), |s| {
        assert_eq!(s.zone_of(r.max_cord_tension_s_m), 2);
        let (crown, bead) = s.zone_bounds();
        let l = s.design.midline.half_length;
        assert!((bead / l - 0.85).abs() < 1e-12);
        assert_eq!(crown, s.surface.shoulder_s);
        assert!(crown > 0.2 * l && crown < bead, "{crown} {bead} {l}");
    });
}

#[test]
fn crown_band_maximum_is_the_inflated_crown_cord_tension_at_a_small_deflection() {
    let t = cooper();
    let inflated = {
        let basis = BasisTables::new(t.model.meridional_terms, t.model.quadrature_points);
        let d = Design::new(&t, &basis).unwrap();
        let inf = tiresweep::inflation::inflate(&d, &basis).unwrap();
        InflationReport::new(&d, &inf).unwrap().figures
    };
    // 0.01 in: the loading adds next to nothing; measured 8.644 N against 8.629 N
    let r = report(&t, 0.01 * IN).figures;
    let ratio = r.max_cord_tension_crown_N / inflated.crown_cord_tension_max_N;
    assert!((ratio - 1.0).abs() < 5e-3, "{ratio}");
    // there the crown band, as netting theory says, carries the most
    assert_eq!(r.max_cord_tension_crown_N, r.max_cord_tension_N);
    // pressed 1 in, the crown band carries more than inflation alone (12.45 N)
    let r1 = report(&t, 1.0 * IN).figures;
    assert!(
        r1.max_cord_tension_crown_N > 1.3 * inflated.crown_cord_tension_max_N,
        "{}",
        r1.max_cord_tension_crown_N
    );
}

#[test]
fn safety_factor_is_the_breaking_strength_over_the_zone_tension() {
    let plain = report(&cooper(), 1.0 * IN).figures;
    assert_eq!(
        [
            plain.cord_safety_factor_crown,
            plain.cord_safety_factor_sidewall,
            plain.cord_safety_factor_bead
        ],
        [0.0; 3]
    );
    let text = tiresweep::tire::Tire::source_text("cooper-8.00-14")
        .unwrap()
        .replace("[plies]\n", "[plies]\nbreaking_strength = \"250 N\"\n");
    let t = Tire::from_toml_str(&text).unwrap();
    assert_eq!(t.plies.breaking_strength, Some(250.0));
    let r = report(&t, 1.0 * IN).figures;
    // the strength changes no tension
    assert_eq!(r.max_cord_tension_crown_N, plain.max_cord_tension_crown_N);
    assert_eq!(r.max_cord_tension_bead_N, plain.max_cord_tension_bead_N);
    assert_eq!(
        r.cord_safety_factor_crown,
        250.0 / r.max_cord_tension_crown_N
    );
    assert_eq!(
        r.cord_safety_factor_sidewall,
        250.0 / r.max_cord_tension_sidewall_N
    );
    assert_eq!(r.cord_safety_factor_bead, 250.0 / r.max_cord_tension_bead_N);
    // lbf is a force too
    let t = Tire::from_toml_str(&text.replace("\"250 N\"", "\"50 lbf\"")).unwrap();
    assert!((t.plies.breaking_strength.unwrap() - 50.0 * 4.4482216152605).abs() < 1e-9);
    // bad values name the key
    for (bad, msg) in [
        ("\"250 psi\"", "plies.breaking_strength:"),
        ("\"-5 N\"", "plies.breaking_strength: must be positive"),
        (
            "\"1e9 N\"",
            "plies.breaking_strength: 1e9 N is outside the plausible range",
        ),
    ] {
        let e = Tire::from_toml_str(&text.replace("\"250 N\"", bad))
            .unwrap_err()
            .to_string();
        assert!(e.contains(msg), "{bad}: {e}");
    }
}
