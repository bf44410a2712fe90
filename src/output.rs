//! Human-readable tables and JSON for the reports.

use crate::inflation::InflationReport;
use crate::units::{Dim, to_unit};
use std::fmt::Write;

/// One row of a person-readable table: label, SI value, SI unit, and the
/// customary unit shown beside it.
fn row(out: &mut String, label: &str, si: f64, dim: Dim, si_unit: &str, alt: Option<&str>) {
    let _ = write!(out, "  {label:<30} {si:>12.5e} {si_unit:<7}");
    if let Some(u) = alt {
        let _ = write!(out, " ({:.4} {u})", to_unit(si, dim, u));
    }
    out.push('\n');
}

/// The short table printed by `tiresweep inflate`.
pub fn inflation_table(r: &InflationReport) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "inflated tire {} (N = {} terms, {} Gauss points)",
        r.tire, r.meridional_terms, r.quadrature_points
    );
    row(
        &mut s,
        "pressure",
        r.pressure_Pa,
        Dim::Pressure,
        "Pa",
        Some("psi"),
    );
    row(
        &mut s,
        "crown radius",
        r.crown_radius_m,
        Dim::Length,
        "m",
        Some("in"),
    );
    row(
        &mut s,
        "max-width radius",
        r.rho_max_width_m,
        Dim::Length,
        "m",
        Some("in"),
    );
    row(
        &mut s,
        "crown growth",
        r.crown_growth_m,
        Dim::Length,
        "m",
        Some("mm"),
    );
    row(
        &mut s,
        "section width growth",
        r.section_width_growth_m,
        Dim::Length,
        "m",
        Some("mm"),
    );
    let per_in = |v: f64| v * 0.0254 / 4.448_221_615_260_5;
    for (label, v) in [
        ("crown N_s", r.crown_N_s_N_per_m),
        ("crown N_theta", r.crown_N_theta_N_per_m),
        ("bead N_s", r.bead_N_s_N_per_m),
    ] {
        let _ = writeln!(
            s,
            "  {label:<30} {v:>12.5e} N/m     ({:.3} lbf/in)",
            per_in(v)
        );
    }
    row(
        &mut s,
        "bead tension",
        r.bead_tension_N,
        Dim::Force,
        "N",
        Some("lbf"),
    );
    row(
        &mut s,
        "crown cord tension",
        r.crown_cord_tension_N,
        Dim::Force,
        "N",
        Some("lbf"),
    );
    s
}
