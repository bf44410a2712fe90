//! Human-readable tables and JSON for the reports.

use crate::model::error::{Error, Result};
use crate::model::units::{Dim, to_unit};
use crate::report::columns;
use crate::report::columns::System;
use crate::solvers::inflation::InflationReport;
use crate::solvers::loading::LoadReport;
use serde::Serialize;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// `x` to six significant digits, positional (`345.440`, `2.85807`,
/// `0.832454`), in exponent form only far from 1 (below 1e-4 or from 1e9).
fn significant(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let e = x.abs().log10().floor() as i32;
    if (-4..9).contains(&e) {
        format!("{x:.*}", (5 - e).max(0) as usize)
    } else {
        format!("{x:.5e}")
    }
}

/// The SI units a table picks among for a value of `dim`, smallest first:
/// the largest whose number is at least 1 is shown (engineering notation
/// with the unit prefixes an engineer reads: 345.440 mm, 137.895 kPa,
/// 4.88396 kN).
fn si_ladder(dim: Dim) -> &'static [(&'static str, f64)] {
    match dim {
        Dim::Length => &[("mm", 1e-3), ("m", 1.0)],
        Dim::Pressure => &[("Pa", 1.0), ("kPa", 1e3), ("MPa", 1e6), ("GPa", 1e9)],
        Dim::Force => &[("N", 1.0), ("kN", 1e3)],
        Dim::Stiffness => &[("N/m", 1.0), ("kN/m", 1e3)],
        Dim::Area => &[("mm^2", 1e-6), ("cm^2", 1e-4), ("m^2", 1.0)],
        _ => &[],
    }
}

/// A value as a table shows it in `sys`: number and unit.
pub(crate) fn reading(si: f64, dim: Dim, sys: System) -> (String, &'static str) {
    let ladder = si_ladder(dim);
    let (u, f) = match sys {
        System::Si if !ladder.is_empty() => *ladder
            .iter()
            .rev()
            .find(|(_, f)| si.abs() >= *f)
            .unwrap_or(&ladder[0]),
        System::Us if dim == Dim::Area => ("in^2", 0.0254 * 0.0254),
        _ => {
            let u = columns::shown_unit(dim, sys);
            (u, to_unit(1.0, dim, u).recip())
        }
    };
    (significant(si / f), u)
}

/// One row of a person-readable table: label, the value in the table's
/// system, and beside it the value in the other system.
fn row(out: &mut String, sys: System, label: &str, si: f64, dim: Dim) {
    let other = match sys {
        System::Si => System::Us,
        System::Us => System::Si,
    };
    let (v, u) = reading(si, dim, sys);
    let (o, ou) = reading(si, dim, other);
    let _ = writeln!(out, "  {label:<30} {v:>12} {u:<7} ({o} {ou})");
}

/// The short table printed by `tiresweep inflate`.
pub(crate) fn inflation_table(rep: &InflationReport, sys: System) -> String {
    let r = &rep.figures;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "inflated tire {} (N = {} terms, {} Gauss points{})",
        rep.tire,
        rep.meridional_terms,
        rep.quadrature_points,
        match &rep.nonlinear {
            None => String::new(),
            Some(c) => format!(", nonlinear: {} Newton iterations", c.newton_iterations),
        }
    );
    row(&mut s, sys, "pressure", r.pressure_Pa, Dim::Pressure);
    row(&mut s, sys, "crown radius", r.crown_radius_m, Dim::Length);
    row(
        &mut s,
        sys,
        "max-width radius",
        r.rho_max_width_m,
        Dim::Length,
    );
    row(&mut s, sys, "crown growth", r.crown_growth_m, Dim::Length);
    row(
        &mut s,
        sys,
        "section width growth",
        r.section_width_growth_m,
        Dim::Length,
    );
    // membrane forces per length share the unit of a stiffness
    for (label, v) in [
        ("crown N_s", r.crown_N_s_N_per_m),
        ("crown N_theta", r.crown_N_theta_N_per_m),
        ("bead N_s", r.bead_N_s_N_per_m),
    ] {
        row(&mut s, sys, label, v, Dim::Stiffness);
    }
    row(&mut s, sys, "bead tension", r.bead_tension_N, Dim::Force);
    row(
        &mut s,
        sys,
        "crown cord tension",
        r.crown_cord_tension_N,
        Dim::Force,
    );
    s
}

/// The short table printed by `tiresweep load`.
pub(crate) fn load_table(rep: &LoadReport, sys: System) -> String {
    let r = &rep.figures;
    let mut s = String::new();
    match &rep.nonlinear {
        None => {
            let _ = writeln!(
                s,
                "loaded tire {} ({} contact, N = {}, K = {}, {} contact iterations)",
                rep.tire, rep.contact, rep.meridional_terms, rep.harmonics, r.contact_iterations
            );
        }
        Some(c) => {
            let _ = writeln!(
                s,
                "loaded tire {} (nonlinear, {} contact, N = {}, K = {}, {} steps, {} Newton and \
                 {} Krylov iterations)",
                rep.tire,
                rep.contact,
                rep.meridional_terms,
                rep.harmonics,
                c.steps,
                c.newton_iterations,
                c.krylov_iterations
            );
        }
    }
    row(
        &mut s,
        sys,
        "pressure",
        rep.inflation.pressure_Pa,
        Dim::Pressure,
    );
    row(&mut s, sys, "deflection", r.deflection_m, Dim::Length);
    row(&mut s, sys, "load", r.load_N, Dim::Force);
    row(
        &mut s,
        sys,
        "vertical stiffness",
        r.vertical_stiffness_N_per_m,
        Dim::Stiffness,
    );
    row(
        &mut s,
        sys,
        "patch half-length",
        r.patch_half_length_m,
        Dim::Length,
    );
    row(&mut s, sys, "patch width", r.patch_width_m, Dim::Length);
    row(&mut s, sys, "contact area", r.contact_area_m2, Dim::Area);
    row(
        &mut s,
        sys,
        "mean contact pressure",
        r.mean_contact_pressure_Pa,
        Dim::Pressure,
    );
    row(
        &mut s,
        sys,
        "max contact pressure",
        r.max_contact_pressure_Pa,
        Dim::Pressure,
    );
    let _ = writeln!(
        s,
        "  {:<30} {:>12.4}",
        "load / (pressure x area)", r.load_over_pressure_area
    );
    row(
        &mut s,
        sys,
        "crown deflection",
        r.crown_deflection_m,
        Dim::Length,
    );
    row(
        &mut s,
        sys,
        "sidewall bulge",
        r.sidewall_bulge_m,
        Dim::Length,
    );
    // the crown band first: the overall peak sits at the clamped bead edge
    // of the Ritz basis (docs/model.md §9.2), a modelling artefact
    for (zone, t, safety) in [
        (
            "crown band",
            r.max_cord_tension_crown_N,
            r.cord_safety_factor_crown,
        ),
        (
            "sidewall",
            r.max_cord_tension_sidewall_N,
            r.cord_safety_factor_sidewall,
        ),
        (
            "bead zone",
            r.max_cord_tension_bead_N,
            r.cord_safety_factor_bead,
        ),
    ] {
        row(&mut s, sys, &format!("cord tension, {zone}"), t, Dim::Force);
        if let Some(f) = safety {
            let _ = writeln!(s, "  {:<30} {:>12}", "  safety factor", significant(f));
        }
    }
    let (at, unit) = reading(r.max_cord_tension_s_m, Dim::Length, sys);
    row(
        &mut s,
        sys,
        "max cord tension, anywhere",
        r.max_cord_tension_N,
        Dim::Force,
    );
    let _ = writeln!(
        s,
        "  {:<30} ply {} at s = {at} {unit}, theta = {:.1} deg",
        "  (where)",
        r.max_cord_tension_ply,
        r.max_cord_tension_theta_rad.to_degrees()
    );
    row(
        &mut s,
        sys,
        "max interply shear",
        r.max_interply_shear_Pa,
        Dim::Pressure,
    );
    s
}

/// Every output file of one command, staged: each is written to a temporary
/// in its own folder and renamed into place only by [`Outputs::commit`], once
/// the whole command has succeeded. Dropped without a commit (an error, a
/// panic), the temporaries are removed and the folders this command created
/// are removed again if empty, so a failing command leaves every output as
/// it was.
#[derive(Default)]
pub struct Outputs {
    /// (temporary, final path), in staging order.
    staged: Vec<(PathBuf, PathBuf)>,
    created_dirs: Vec<PathBuf>,
}

impl Outputs {
    pub fn new() -> Outputs {
        Outputs::default()
    }

    /// The temporary to write `path`'s content to. Errors name the path: not
    /// a file name, a directory, or a folder that does not exist.
    pub fn stage(&mut self, path: &Path) -> Result<PathBuf> {
        if let Some((tmp, _)) = self.staged.iter().find(|(_, p)| p == path) {
            return Ok(tmp.clone());
        }
        let name = path
            .file_name()
            .ok_or_else(|| Error::Input(format!("{}: not a file path", path.display())))?;
        if path.is_dir() {
            return Err(Error::Input(format!(
                "{}: is a directory; give a file path",
                path.display()
            )));
        }
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            if !dir.is_dir() {
                return Err(Error::Input(format!(
                    "cannot write {}: the folder {} does not exist",
                    path.display(),
                    dir.display()
                )));
            }
        }
        let mut tmp_name = std::ffi::OsString::from(".");
        tmp_name.push(name);
        tmp_name.push(format!(".{}.tmp", std::process::id()));
        let tmp = path.with_file_name(tmp_name);
        self.staged.push((tmp.clone(), path.to_path_buf()));
        Ok(tmp)
    }

    /// Stage `path` and write it through `write` (given the temporary).
    pub fn write<E: From<Error>>(
        &mut self,
        path: &Path,
        write: impl FnOnce(&Path) -> std::result::Result<(), E>,
    ) -> std::result::Result<(), E> {
        let tmp = self.stage(path)?;
        write(&tmp)
    }

    pub fn bytes(&mut self, path: &Path, bytes: impl AsRef<[u8]>) -> Result<()> {
        self.write(path, |tmp| {
            std::fs::write(tmp, bytes)
                .map_err(|e| Error::Input(format!("cannot write {}: {e}", path.display())))
        })
    }

    pub fn csv<T: Serialize>(&mut self, path: &Path, rows: &[T]) -> Result<()> {
        self.csv_in(path, rows, System::Si)
    }

    /// Rows as CSV with names and values in `sys` ([`csv_to`]).
    pub(crate) fn csv_in<T: Serialize>(
        &mut self,
        path: &Path,
        rows: &[T],
        sys: System,
    ) -> Result<()> {
        self.write(path, |tmp| csv_to(tmp, rows, sys))
    }

    /// Create an output directory (and its parents); the ones created here
    /// are removed again, if still empty, when the command fails.
    pub fn create_dir(&mut self, dir: &Path) -> Result<()> {
        let mut missing = vec![];
        let mut d = Some(dir);
        while let Some(p) = d.filter(|p| !p.as_os_str().is_empty() && !p.exists()) {
            missing.push(p.to_path_buf());
            d = p.parent();
        }
        std::fs::create_dir_all(dir)
            .map_err(|e| Error::Input(format!("cannot create {}: {e}", dir.display())))?;
        self.created_dirs.extend(missing.into_iter().rev());
        Ok(())
    }

    /// Rename every staged file into place.
    pub fn commit(mut self) -> Result<()> {
        let staged = std::mem::take(&mut self.staged);
        self.created_dirs.clear();
        for (i, (tmp, path)) in staged.iter().enumerate() {
            if let Err(e) = std::fs::rename(tmp, path) {
                for (t, _) in &staged[i..] {
                    let _ = std::fs::remove_file(t);
                }
                return Err(Error::Input(format!(
                    "cannot write {}: {e}",
                    path.display()
                )));
            }
        }
        Ok(())
    }
}

impl Drop for Outputs {
    fn drop(&mut self) {
        for (tmp, _) in &self.staged {
            let _ = std::fs::remove_file(tmp);
        }
        // innermost first; a folder that holds anything stays
        for d in self.created_dirs.iter().rev() {
            let _ = std::fs::remove_dir(d);
        }
    }
}

/// Write bytes to a file atomically.
pub(crate) fn write_atomic(path: &Path, bytes: impl AsRef<[u8]>) -> Result<()> {
    let mut out = Outputs::new();
    out.bytes(path, bytes)?;
    out.commit()
}

/// Serialize rows to a CSV file at `path` as it is: column names and
/// values in `sys` ([`columns::output`]), floats shortest round-trip
/// ([`columns::shortest`]). Whole numbers in a column without a unit (counts,
/// ids) stay as they are.
pub(crate) fn csv_to<T: Serialize>(path: &Path, rows: &[T], sys: System) -> Result<()> {
    // serialized once in memory (the csv crate names the columns), then
    // every field rewritten: the files are small (curves, footprints)
    let mut mem = csv::Writer::from_writer(vec![]);
    for r in rows {
        mem.serialize(r)?;
    }
    let bytes = mem
        .into_inner()
        .map_err(|e| Error::Input(format!("cannot write {}: {e}", path.display())))?;
    let mut rd = csv::Reader::from_reader(&bytes[..]);
    let cols: Vec<columns::Column> = rd
        .headers()?
        .iter()
        .map(|h| columns::output(h, sys))
        .collect();
    let mut w = csv::Writer::from_path(path)?;
    if rows.is_empty() {
        w.flush()?;
        return Ok(());
    }
    w.write_record(cols.iter().map(|c| c.name.as_str()))?;
    for rec in rd.records() {
        let rec = rec?;
        let fields = rec.iter().zip(&cols).map(|(f, c)| {
            let whole = f.parse::<i64>().is_ok();
            match f.parse::<f64>() {
                Ok(v) if !(whole && c.unit_si == 1.0) => columns::shortest(c.value(v)),
                _ => f.to_string(),
            }
        });
        w.write_record(fields.collect::<Vec<_>>())?;
    }
    w.flush()?;
    Ok(())
}

/// Print to standard output, reporting a closed pipe as an error (which
/// `main` turns into a quiet exit) instead of panicking as `print!` does.
pub fn print(text: &str) -> Result<()> {
    use std::io::Write as _;
    let mut o = std::io::stdout().lock();
    o.write_all(text.as_bytes())?;
    o.flush()?;
    Ok(())
}

fn csv_io(e: &csv::Error) -> Option<&std::io::Error> {
    match e.kind() {
        csv::ErrorKind::Io(e) => Some(e),
        _ => None,
    }
}

/// A message on standard error that never panics: a closed stderr
/// (`2>&1 | head -1`) loses the message, not the command's status.
#[macro_export]
macro_rules! note {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($t)*);
    }};
}

/// Is a closed standard output (EPIPE) the cause of this error?
pub fn is_broken_pipe(e: &(dyn std::error::Error + 'static)) -> bool {
    let mut cur: Option<&(dyn std::error::Error + 'static)> = Some(e);
    while let Some(c) = cur {
        let io = c
            .downcast_ref::<std::io::Error>()
            .or_else(|| c.downcast_ref::<csv::Error>().and_then(csv_io))
            .or_else(|| match c.downcast_ref::<Error>() {
                Some(Error::Io(e)) => Some(e),
                Some(Error::Csv(e)) => csv_io(e),
                _ => None,
            });
        if io.is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe) {
            return true;
        }
        cur = c.source();
    }
    false
}

/// One point of the load-deflection curve.
#[derive(Clone, Debug, Serialize)]
#[allow(non_snake_case)]
pub(crate) struct CurveRow {
    pub deflection_m: f64,
    pub load_N: f64,
    pub vertical_stiffness_N_per_m: f64,
    pub patch_half_length_m: f64,
    pub patch_width_m: f64,
    pub contact_area_m2: f64,
    pub crown_deflection_m: f64,
    pub sidewall_bulge_m: f64,
    pub max_cord_tension_N: f64,
    /// `linear` or `nonlinear`: the mode of this point (`curve --compare`
    /// writes both).
    pub kinematics: &'static str,
    /// The inflation pressure (`curve --measured` draws one curve per
    /// pressure of its data).
    pub pressure_Pa: f64,
    /// The cord tension by zone (the overall peak, above, is the bead
    /// clamp's in most designs): appended, so earlier columns keep their
    /// places.
    pub max_cord_tension_crown_N: f64,
    pub max_cord_tension_sidewall_N: f64,
    pub max_cord_tension_bead_N: f64,
}

impl CurveRow {
    /// The curve point of a load report.
    pub fn of(r: &LoadReport) -> CurveRow {
        let f = &r.figures;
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
            kinematics: r.kinematics,
            pressure_Pa: r.inflation.pressure_Pa,
            max_cord_tension_crown_N: f.max_cord_tension_crown_N,
            max_cord_tension_sidewall_N: f.max_cord_tension_sidewall_N,
            max_cord_tension_bead_N: f.max_cord_tension_bead_N,
        }
    }
}

/// The time history as CSV at `path` as it is (for [`Outputs::write`]),
/// names and values in `sys`.
pub(crate) fn history_to(
    path: &Path,
    run: &crate::solvers::obstacle::Run,
    sys: System,
) -> Result<()> {
    let mut w = csv::Writer::from_path(path)?;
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
    let cols: Vec<columns::Column> = header.iter().map(|h| columns::output(h, sys)).collect();
    w.write_record(cols.iter().map(|c| c.name.as_str()))?;
    for s in &run.history {
        let head = [s.t, s.x, s.z, s.z_acc, s.fx, s.fz, s.ground];
        let rec = head
            .iter()
            .chain(&s.deltas)
            .zip(&cols)
            .map(|(&v, c)| columns::shortest(c.value(v)));
        w.write_record(rec.collect::<Vec<_>>())?;
    }
    w.flush()?;
    Ok(())
}

/// The short table printed by `tiresweep obstacle`.
pub(crate) fn obstacle_table(r: &crate::solvers::obstacle::ObstacleReport, sys: System) -> String {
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
    row(&mut s, sys, "segment spring K", r.K_N_per_m, Dim::Stiffness);
    row(&mut s, sys, "static load", r.static_load_N, Dim::Force);
    row(
        &mut s,
        sys,
        "static deflection",
        f.static_deflection_m,
        Dim::Length,
    );
    row(
        &mut s,
        sys,
        "peak propelling force fx",
        f.peak_fx_N,
        Dim::Force,
    );
    row(
        &mut s,
        sys,
        "peak restraining force fx",
        f.min_fx_N,
        Dim::Force,
    );
    row(
        &mut s,
        sys,
        "peak vertical force fz",
        f.peak_fz_N,
        Dim::Force,
    );
    row(&mut s, sys, "highest axle z", f.peak_z_m, Dim::Length);
    row(&mut s, sys, "lowest axle z", f.min_z_m, Dim::Length);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_read_in_engineering_units_with_six_digits() {
        for (si, dim, sys, want) in [
            (0.345_44, Dim::Length, System::Si, ("345.440", "mm")),
            (2.858_07e-3, Dim::Length, System::Si, ("2.85807", "mm")),
            (-8.324_54e-4, Dim::Length, System::Si, ("-0.832454", "mm")),
            (1.5, Dim::Length, System::Si, ("1.50000", "m")),
            (137_895.0, Dim::Pressure, System::Si, ("137.895", "kPa")),
            (2.5e9, Dim::Pressure, System::Si, ("2.50000", "GPa")),
            (4_883.96, Dim::Force, System::Si, ("4.88396", "kN")),
            (23.948_1, Dim::Force, System::Si, ("23.9481", "N")),
            (316_009.0, Dim::Stiffness, System::Si, ("316.009", "kN/m")),
            (0.022_320_2, Dim::Area, System::Si, ("223.202", "cm^2")),
            (0.0254, Dim::Length, System::Us, ("1.00000", "in")),
            (
                4_448.221_615_260_5,
                Dim::Force,
                System::Us,
                ("1000.00", "lbf"),
            ),
            (
                0.0254 * 0.0254 * 34.5,
                Dim::Area,
                System::Us,
                ("34.5000", "in^2"),
            ),
            (0.0, Dim::Force, System::Si, ("0", "N")),
            (1.0e-9, Dim::Length, System::Si, ("1.00000e-6", "mm")),
        ] {
            let (v, u) = reading(si, dim, sys);
            assert_eq!((v.as_str(), u), want, "{si} {dim:?}");
        }
        let mut s = String::new();
        row(&mut s, System::Si, "load", 4_448.221_615_260_5, Dim::Force);
        assert_eq!(
            s,
            format!("  {:<30} {:>12} kN      (1000.00 lbf)\n", "load", "4.44822")
        );
        s.clear();
        row(&mut s, System::Us, "load", 4_448.221_615_260_5, Dim::Force);
        assert!(s.ends_with("1000.00 lbf     (4.44822 kN)\n"), "{s}");
    }

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn outputs_appear_together_or_not_at_all() {
        let d = tempfile::tempdir().unwrap();
        let (a, b) = (d.path().join("a.csv"), d.path().join("new/b.svg"));
        std::fs::write(&a, "old").unwrap();
        {
            let mut o = Outputs::new();
            o.create_dir(&d.path().join("new")).unwrap();
            o.bytes(&a, "fresh").unwrap();
            o.bytes(&b, "fresh").unwrap();
            // dropped without commit: a failing command
        }
        assert_eq!(std::fs::read_to_string(&a).unwrap(), "old");
        assert_eq!(names(d.path()), ["a.csv"]);
        let mut o = Outputs::new();
        o.create_dir(&d.path().join("new")).unwrap();
        o.bytes(&a, "fresh").unwrap();
        o.bytes(&b, "fresh").unwrap();
        o.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&a).unwrap(), "fresh");
        assert_eq!(std::fs::read_to_string(&b).unwrap(), "fresh");
        assert_eq!(names(d.path()), ["a.csv", "new"]);
        // a folder that is missing, a directory in place of a file
        let e = Outputs::new()
            .stage(&d.path().join("none/x.csv"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("the folder") && e.contains("none does not exist"),
            "{e}"
        );
        let e = Outputs::new().stage(&d.path().join("new")).unwrap_err();
        assert!(
            e.to_string()
                .ends_with("new: is a directory; give a file path")
        );
    }
}
