//! Human-readable tables and JSON for the reports.

use crate::error::{Error, Result};
use crate::inflation::InflationReport;
use crate::loading::{LoadFigures, LoadReport};
use crate::units::{Dim, to_unit};
use serde::Serialize;
use std::fmt::Write;
use std::path::Path;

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
pub fn inflation_table(rep: &InflationReport) -> String {
    let r = &rep.figures;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "inflated tire {} (N = {} terms, {} Gauss points)",
        rep.tire, rep.meridional_terms, rep.quadrature_points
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
    // membrane forces per length share the unit of a stiffness
    for (label, v) in [
        ("crown N_s", r.crown_N_s_N_per_m),
        ("crown N_theta", r.crown_N_theta_N_per_m),
        ("bead N_s", r.bead_N_s_N_per_m),
    ] {
        row(&mut s, label, v, Dim::Stiffness, "N/m", Some("lbf/in"));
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

/// The short table printed by `tiresweep load`.
pub fn load_table(rep: &LoadReport) -> String {
    let r = &rep.figures;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "loaded tire {} ({} contact, N = {}, K = {}, {} contact iterations)",
        rep.tire, rep.contact, rep.meridional_terms, rep.harmonics, r.contact_iterations
    );
    row(
        &mut s,
        "pressure",
        rep.inflation.pressure_Pa,
        Dim::Pressure,
        "Pa",
        Some("psi"),
    );
    row(
        &mut s,
        "deflection",
        r.deflection_m,
        Dim::Length,
        "m",
        Some("in"),
    );
    row(&mut s, "load", r.load_N, Dim::Force, "N", Some("lbf"));
    row(
        &mut s,
        "vertical stiffness",
        r.vertical_stiffness_N_per_m,
        Dim::Stiffness,
        "N/m",
        Some("lbf/in"),
    );
    row(
        &mut s,
        "patch half-length",
        r.patch_half_length_m,
        Dim::Length,
        "m",
        Some("in"),
    );
    row(
        &mut s,
        "patch width",
        r.patch_width_m,
        Dim::Length,
        "m",
        Some("in"),
    );
    let _ = writeln!(
        s,
        "  {:<30} {:>12.5e} m^2     ({:.3} in^2)",
        "contact area",
        r.contact_area_m2,
        r.contact_area_m2 / 0.0254f64.powi(2)
    );
    row(
        &mut s,
        "mean contact pressure",
        r.mean_contact_pressure_Pa,
        Dim::Pressure,
        "Pa",
        Some("psi"),
    );
    row(
        &mut s,
        "max contact pressure",
        r.max_contact_pressure_Pa,
        Dim::Pressure,
        "Pa",
        Some("psi"),
    );
    let _ = writeln!(
        s,
        "  {:<30} {:>12.4}",
        "load / (pressure x area)", r.load_over_pressure_area
    );
    row(
        &mut s,
        "crown deflection",
        r.crown_deflection_m,
        Dim::Length,
        "m",
        Some("in"),
    );
    row(
        &mut s,
        "sidewall bulge",
        r.sidewall_bulge_m,
        Dim::Length,
        "m",
        Some("in"),
    );
    row(
        &mut s,
        "max cord tension",
        r.max_cord_tension_N,
        Dim::Force,
        "N",
        Some("lbf"),
    );
    let _ = writeln!(
        s,
        "  {:<30} ply {} at s = {:.4} m, theta = {:.1} deg",
        "  (where)",
        r.max_cord_tension_ply,
        r.max_cord_tension_s_m,
        r.max_cord_tension_theta_rad.to_degrees()
    );
    row(
        &mut s,
        "max interply shear",
        r.max_interply_shear_Pa,
        Dim::Pressure,
        "Pa",
        Some("psi"),
    );
    s
}

/// Write through a temporary file beside `path`, then rename: a failed or
/// interrupted write never leaves a half file in place of a good one.
pub fn atomically<E: From<Error>>(
    path: &Path,
    write: impl FnOnce(&Path) -> std::result::Result<(), E>,
) -> std::result::Result<(), E> {
    let name = path
        .file_name()
        .ok_or_else(|| Error::Input(format!("{} is not a file path", path.display())))?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(".tmp");
    let tmp = path.with_file_name(tmp_name);
    write(&tmp)?;
    std::fs::rename(&tmp, path)
        .map_err(|e| Error::Input(format!("renaming into {}: {e}", path.display())))?;
    Ok(())
}

/// Write bytes to a file atomically.
pub fn write_atomic(path: &Path, bytes: impl AsRef<[u8]>) -> Result<()> {
    atomically(path, |tmp| Ok::<(), Error>(std::fs::write(tmp, bytes)?))
}

/// Serialize rows to a CSV file (atomically).
pub fn write_csv<T: Serialize>(path: &Path, rows: &[T]) -> Result<()> {
    atomically::<Error>(path, |tmp| {
        let mut w = csv::Writer::from_path(tmp)?;
        for r in rows {
            w.serialize(r)?;
        }
        w.flush()?;
        Ok(())
    })
}

/// One point of the load-deflection curve.
#[derive(Clone, Debug, Serialize)]
#[allow(non_snake_case)]
pub struct CurveRow {
    pub deflection_m: f64,
    pub load_N: f64,
    pub vertical_stiffness_N_per_m: f64,
    pub patch_half_length_m: f64,
    pub patch_width_m: f64,
    pub contact_area_m2: f64,
    pub crown_deflection_m: f64,
    pub sidewall_bulge_m: f64,
    pub max_cord_tension_N: f64,
}

impl From<&LoadFigures> for CurveRow {
    fn from(f: &LoadFigures) -> CurveRow {
        CurveRow {
            deflection_m: f.deflection_m,
            load_N: f.load_N,
            vertical_stiffness_N_per_m: f.vertical_stiffness_N_per_m,
            patch_half_length_m: f.patch_half_length_m,
            patch_width_m: f.patch_width_m,
            contact_area_m2: f.contact_area_m2,
            crown_deflection_m: f.crown_deflection_m,
            sidewall_bulge_m: f.sidewall_bulge_m,
            max_cord_tension_N: f.max_cord_tension_N,
        }
    }
}

/// The time history of a traversal as CSV (README "Obstacle traversal").
pub fn write_history(path: &Path, run: &crate::obstacle::Run) -> Result<()> {
    atomically::<Error>(path, |tmp| {
        let mut w = csv::Writer::from_path(tmp)?;
        let n = run.history.first().map_or(0, |s| s.deltas.len());
        let mut header: Vec<String> = [
            "t_s",
            "x_m",
            "z_m",
            "z_acc_m_per_s2",
            "fx_N",
            "fz_N",
            "obstacle_height_m",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        header.extend((1..=n).map(|i| format!("delta_{i}_m")));
        w.write_record(&header)?;
        for s in &run.history {
            let mut rec: Vec<String> = [s.t, s.x, s.z, s.z_acc, s.fx, s.fz, s.ground]
                .iter()
                .map(|v| format!("{v}"))
                .collect();
            rec.extend(s.deltas.iter().map(|v| format!("{v}")));
            w.write_record(&rec)?;
        }
        w.flush()?;
        Ok(())
    })
}

/// The short table printed by `tiresweep obstacle`.
pub fn obstacle_table(r: &crate::obstacle::ObstacleReport) -> String {
    let f = &r.figures;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{} over {} at {:.2} ft/s, {} segments over +-{:.1} deg, K from {}",
        r.tire,
        r.obstacle,
        r.speed_m_per_s / 0.3048,
        r.segments,
        r.active_half_angle_rad.to_degrees(),
        r.calibration
    );
    row(
        &mut s,
        "segment spring K",
        r.K_N_per_m,
        Dim::Stiffness,
        "N/m",
        Some("lbf/in"),
    );
    row(
        &mut s,
        "static load",
        r.static_load_N,
        Dim::Force,
        "N",
        Some("lbf"),
    );
    row(
        &mut s,
        "static deflection",
        f.static_deflection_m,
        Dim::Length,
        "m",
        Some("in"),
    );
    row(
        &mut s,
        "peak propelling force fx",
        f.peak_fx_N,
        Dim::Force,
        "N",
        Some("lbf"),
    );
    row(
        &mut s,
        "peak restraining force fx",
        f.min_fx_N,
        Dim::Force,
        "N",
        Some("lbf"),
    );
    row(
        &mut s,
        "peak vertical force fz",
        f.peak_fz_N,
        Dim::Force,
        "N",
        Some("lbf"),
    );
    row(
        &mut s,
        "highest axle z",
        f.peak_z_m,
        Dim::Length,
        "m",
        Some("in"),
    );
    row(
        &mut s,
        "lowest axle z",
        f.min_z_m,
        Dim::Length,
        "m",
        Some("in"),
    );
    let _ = writeln!(
        s,
        "  {:<30} {:>12.4} s",
        "response duration", f.response_duration_s
    );
    let _ = writeln!(
        s,
        "  {:<30} {:>12.4} s",
        "obstacle under the axle", f.obstacle_duration_s
    );
    s
}
