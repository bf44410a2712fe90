//! Pictures with plotters, SVG or PNG by the output's extension: the
//! footprint pressure map and the midlines at theta = 0 (seed Figs. 8-11),
//! x-y curves, scatter plots (the Pareto front, `tiresweep plot`) and the
//! model B history. Every value encoded by colour has a colour bar with its
//! unit.

use crate::error::{Error, Result};
use crate::input_err;
use crate::loading::LoadReport;
use crate::units::{self, Dim};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

fn err<E: std::fmt::Display>(e: E) -> Error {
    Error::Plot(e.to_string())
}

/// The picture format, from the extension of the path the user gave.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Svg,
    Png,
}

impl Format {
    /// `.svg` or `.png` (any case); anything else is an error naming `flag`.
    pub fn of(flag: &str, path: &Path) -> Result<Format> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("svg") => Ok(Format::Svg),
            Some("png") => Ok(Format::Png),
            _ => Err(input_err!(
                "{flag}: {}: the picture format comes from the extension: give a .svg or .png file",
                path.display()
            )),
        }
    }
}

/// The bitmap backend draws text with a font of its own: DejaVu Sans,
/// compiled in, so that no system font is needed (SVG names the family and
/// leaves it to the viewer, but text is laid out with the same metrics).
/// Every drawing calls this first, SVG ones too (plotters measures text).
pub fn fonts() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
    });
}

/// Draw with `$draw(&root, args...)` on the backend `$format` asks for,
/// into `$path` (the staged temporary, whose extension is not the user's).
macro_rules! render {
    ($path:expr, $format:expr, $size:expr, $draw:ident ( $($arg:expr),* )) => {{
        fonts();
        let (w, h): (u32, u32) = $size;
        match $format {
            Format::Svg => {
                let root = SVGBackend::new($path, (w, h)).into_drawing_area();
                root.fill(&WHITE).map_err(err)?;
                $draw(&root, $($arg),*)?;
                root.present().map_err(err)?;
            }
            Format::Png => {
                let mut buf = vec![0u8; (w * h * 3) as usize];
                {
                    let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
                    root.fill(&WHITE).map_err(err)?;
                    $draw(&root, $($arg),*)?;
                    root.present().map_err(err)?;
                }
                image::save_buffer_with_format(
                    $path,
                    &buf,
                    w,
                    h,
                    image::ColorType::Rgb8,
                    image::ImageFormat::Png,
                )
                .map_err(err)?;
            }
        }
        Ok(())
    }};
}

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;
type Area<DB> = DrawingArea<DB, Shift>;

/// An x-y chart on `area` with a caption (none if empty), ranges and
/// labelled axes, its mesh drawn.
fn xy_chart<'a, DB: DrawingBackend>(
    area: &'a Area<DB>,
    caption: &str,
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
    x_desc: &str,
    y_desc: &str,
) -> Result<Chart<'a, DB>> {
    // labels about 90 px apart, with no more decimals than the range needs
    let (w, h) = area.dim_in_pixel();
    let (nx, ny) = (
        (w as usize / 90).clamp(3, 10),
        (h as usize / 50).clamp(3, 10),
    );
    let (xs, ys) = (x.end - x.start, y.end - y.start);
    let mut b = ChartBuilder::on(area);
    if !caption.is_empty() {
        b.caption(caption, ("sans-serif", 16));
    }
    let mut chart = b
        .margin(10)
        .x_label_area_size(38)
        .y_label_area_size(70)
        .build_cartesian_2d(x, y)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_labels(nx)
        .y_labels(ny)
        .x_label_formatter(&|v| tick_label(*v, xs))
        .y_label_formatter(&|v| tick_label(*v, ys))
        .x_desc(x_desc)
        .y_desc(y_desc)
        .draw()
        .map_err(err)?;
    Ok(chart)
}

/// A readable axis label from a column name: the unit suffix in brackets,
/// underscores and dots as spaces (`max_cord_tension_N` -> "max cord
/// tension (N)", `vertical_stiffness_N_per_m` -> "vertical stiffness (N/m)");
/// a tire key (`plies.crown_angle`) gets the SI unit of its dimension.
pub fn label(column: &str) -> String {
    // longest first: `_N_per_m` before `_m`
    const SUFFIXES: &[(&str, &str)] = &[
        ("_lbf_s_per_in", "lbf·s/in"),
        ("_N_s_per_m", "N·s/m"),
        ("_lbf_per_in", "lbf/in"),
        ("_N_per_m", "N/m"),
        ("_in_per_s2", "in/s²"),
        ("_m_per_s2", "m/s²"),
        ("_in_per_s", "in/s"),
        ("_per_in", "1/in"),
        ("_lbf_in", "lbf·in"),
        ("_lbm", "lbm"),
        ("_m_per_s", "m/s"),
        ("_ft_per_s", "ft/s"),
        ("_m2", "m²"),
        ("_in2", "in²"),
        // drawn in degrees ([`drawn_factor`])
        ("_rad", "deg"),
        ("_deg", "deg"),
        ("_psi", "psi"),
        ("_lbf", "lbf"),
        ("_kPa", "kPa"),
        ("_MPa", "MPa"),
        ("_Pa", "Pa"),
        ("_in", "in"),
        ("_mm", "mm"),
        ("_kg", "kg"),
        ("_J", "J"),
        ("_N", "N"),
        ("_m", "m"),
        ("_s", "s"),
    ];
    let words = |s: &str| s.replace(['_', '.'], " ");
    if let Some((s, u)) = SUFFIXES.iter().find_map(|(s, u)| {
        column
            .strip_suffix(s)
            .filter(|b| !b.is_empty())
            .map(|b| (b, *u))
    }) {
        return format!("{} ({u})", words(s));
    }
    match crate::tire::key_kind(column) {
        Some(crate::tire::KeyKind::Quantity(d)) if si_unit(d).is_some() => {
            format!("{} ({})", words(column), si_unit(d).unwrap_or_default())
        }
        _ => words(column),
    }
}

/// The SI unit a results column of dimension `d` is written in.
fn si_unit(d: Dim) -> Option<&'static str> {
    Some(match d {
        Dim::Length => "m",
        Dim::Pressure => "Pa",
        Dim::Angle => "deg",
        Dim::Force => "N",
        Dim::PerLength => "1/m",
        _ => return None,
    })
}

/// The factor from a column's values to the drawn ones: angles are drawn
/// in degrees in both unit systems (an SI `_rad` column, an angle tire key
/// such as `plies.crown_angle`), everything else as written.
pub fn drawn_factor(column: &str) -> f64 {
    let rad = column.strip_suffix("_rad").is_some_and(|b| !b.is_empty())
        || matches!(
            crate::tire::key_kind(column),
            Some(crate::tire::KeyKind::Quantity(Dim::Angle))
        );
    if rad {
        180.0 / std::f64::consts::PI
    } else {
        1.0
    }
}

/// A value-to-colour map (viridis) with what its colour bar says.
#[derive(Clone, Debug)]
pub struct ColourScale {
    /// The ends of the scale, in the unit shown.
    pub lo: f64,
    pub hi: f64,
    /// The quantity and unit, "contact pressure (psi)".
    pub title: String,
    /// How the ends were chosen (printed under the bar).
    pub note: Vec<String>,
}

impl ColourScale {
    /// Where `v` sits on the scale, clamped to [0, 1].
    pub fn fraction(&self, v: f64) -> f64 {
        let span = self.hi - self.lo;
        if span > 0.0 {
            ((v - self.lo) / span).clamp(0.0, 1.0)
        } else {
            0.5
        }
    }

    pub fn colour(&self, v: f64) -> RGBColor {
        ViridisRGB::get_color(self.fraction(v))
    }

    /// From the smallest to the largest of `values` (a point if all agree).
    fn spanning(title: String, values: impl Iterator<Item = f64>, note: Vec<String>) -> Self {
        let (lo, hi) = values
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
        let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) };
        ColourScale {
            lo,
            hi,
            title,
            note,
        }
    }
}

/// The footprint's colour scale: `--pressure-scale MIN:MAX` (a unit on
/// either end, "0:60psi", "0 psi:400 kPa"; shown in the unit of MAX), or
/// 0 to the largest cell pressure in psi.
#[derive(Clone, Debug, Default)]
pub struct PressureScale {
    /// (min, max) in Pa and the unit to show; None: 0 to this plot's maximum.
    pub fixed: Option<(f64, f64, &'static str)>,
    /// The flag text, quoted in the note under the bar.
    pub text: String,
}

impl PressureScale {
    pub fn parse(flag: &str, text: &str) -> Result<PressureScale> {
        let bad = |why: &str| {
            input_err!(
                "{flag}: {text:?}: {why}; expected MIN:MAX with a pressure unit, e.g. 0:60psi"
            )
        };
        let (a, b) = text.split_once(':').ok_or_else(|| bad("no ':'"))?;
        let unit = units::unit_of(b, Dim::Pressure)
            .filter(|u| !u.is_empty())
            .or_else(|| units::unit_of(a, Dim::Pressure).filter(|u| !u.is_empty()))
            .ok_or_else(|| bad("no pressure unit"))?;
        let read = |s: &str| -> Result<f64> {
            let s = s.trim();
            // a bare number takes the other end's unit
            let with_unit = match s.parse::<f64>() {
                Ok(_) => format!("{s} {unit}"),
                Err(_) => s.to_string(),
            };
            units::parse(&with_unit, Dim::Pressure).map_err(|e| input_err!("{flag}: {e}"))
        };
        let (lo, hi) = (read(a)?, read(b)?);
        if lo < 0.0 || lo >= hi {
            return Err(bad("need 0 <= MIN < MAX"));
        }
        Ok(PressureScale {
            fixed: Some((lo, hi, unit)),
            text: text.to_string(),
        })
    }

    /// The colour scale for a plot whose largest cell pressure is `max_pa`.
    pub fn scale(&self, max_pa: f64) -> ColourScale {
        match self.fixed {
            // back in the unit written, the round trip's last bit removed
            // (60 psi is 60 on the bar, not 59.99999999999999)
            Some((lo, hi, u)) => ColourScale {
                lo: (units::to_unit(lo, Dim::Pressure, u) * 1e9).round() / 1e9,
                hi: (units::to_unit(hi, Dim::Pressure, u) * 1e9).round() / 1e9,
                title: format!("contact pressure ({u})"),
                note: vec!["fixed by".into(), format!("--pressure-scale {}", self.text)],
            },
            None => ColourScale {
                lo: 0.0,
                hi: units::to_unit(max_pa, Dim::Pressure, "psi").max(1e-9),
                title: "contact pressure (psi)".into(),
                note: vec![
                    "0 to this plot's max".into(),
                    "(fix it with".into(),
                    "--pressure-scale)".into(),
                ],
            },
        }
    }
}

/// Tick values between `lo` and `hi` at a 1-2-2.5-5 step, both ends
/// always labelled, inner ticks kept clear of the ends.
fn ticks(lo: f64, hi: f64) -> Vec<f64> {
    let span = hi - lo;
    if span.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return vec![lo];
    }
    let raw = span / 8.0;
    let p = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * p)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * p);
    let mut t = vec![lo];
    let mut k = (lo / step).floor() + 1.0;
    while k * step < hi - 0.4 * step {
        if k * step > lo + 0.4 * step {
            t.push(k * step);
        }
        k += 1.0;
    }
    t.push(hi);
    t
}

/// A tick label: as many decimals as the scale's resolution needs, at most 6.
fn tick_label(v: f64, span: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e6).contains(&a) {
        return format!("{v:.3e}");
    }
    let res = (span / 500.0).max(a * 1e-4);
    let d = (-res.log10().floor()).clamp(0.0, 6.0) as usize;
    let s = format!("{v:.d$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// A vertical colour bar with its title, tick labels and note, filling `area`.
fn colour_bar<DB: DrawingBackend>(area: &Area<DB>, s: &ColourScale) -> Result<()> {
    let (_, h) = area.dim_in_pixel();
    let (x0, x1) = (12, 32);
    let (top, bottom) = (60, h as i32 - 40 - 16 * s.note.len() as i32);
    // the title as quantity over unit, so that it fits a narrow column
    let (q, u) = match s.title.rfind(" (") {
        Some(i) => (&s.title[..i], &s.title[i + 1..]),
        None => (s.title.as_str(), ""),
    };
    let font = ("sans-serif", 13).into_font();
    for (i, line) in [q, u].iter().enumerate() {
        area.draw(&Text::new(
            line.to_string(),
            (4, 18 + 16 * i as i32),
            font.clone(),
        ))
        .map_err(err)?;
    }
    let n = 120;
    for i in 0..n {
        let f0 = i as f64 / n as f64;
        let f1 = (i + 1) as f64 / n as f64;
        let y = |f: f64| bottom - ((bottom - top) as f64 * f).round() as i32;
        let c = ViridisRGB::get_color((f0 + f1) / 2.0);
        area.draw(&Rectangle::new([(x0, y(f1)), (x1, y(f0))], c.filled()))
            .map_err(err)?;
    }
    area.draw(&Rectangle::new(
        [(x0, top), (x1, bottom)],
        BLACK.stroke_width(1),
    ))
    .map_err(err)?;
    let label_style = ("sans-serif", 12)
        .into_font()
        .into_text_style(area)
        .pos(Pos::new(HPos::Left, VPos::Center));
    for v in ticks(s.lo, s.hi) {
        let y = bottom - ((bottom - top) as f64 * s.fraction(v)).round() as i32;
        area.draw(&PathElement::new([(x1, y), (x1 + 4, y)], BLACK))
            .map_err(err)?;
        area.draw(&Text::new(
            tick_label(v, s.hi - s.lo),
            (x1 + 7, y),
            label_style.clone(),
        ))
        .map_err(err)?;
    }
    for (i, line) in s.note.iter().enumerate() {
        area.draw(&Text::new(
            line.clone(),
            (4, bottom + 16 + 16 * i as i32),
            ("sans-serif", 11).into_font(),
        ))
        .map_err(err)?;
    }
    Ok(())
}

/// Footprint pressure map with its colour bar (left) and undeformed /
/// deformed midlines (right).
pub fn load_plot(r: &LoadReport, scale: &PressureScale, path: &Path, format: Format) -> Result<()> {
    render!(path, format, (1200, 500), draw_load(r, scale))
}

fn draw_load<DB: DrawingBackend>(
    root: &Area<DB>,
    r: &LoadReport,
    scale: &PressureScale,
) -> Result<()> {
    let (left, right) = root.split_horizontally(700);
    let (map, bar) = left.split_horizontally(590);
    let in_ = 0.0254;
    let cells = &r.footprint;
    let p_max = cells.iter().map(|c| c.pressure_Pa).fold(0.0, f64::max);
    let cs = scale.scale(p_max.max(1.0));
    let unit = scale.fixed.map_or("psi", |f| f.2);
    let xr = cells.iter().map(|c| c.x_m.abs()).fold(0.0, f64::max) / in_ * 1.1 + 0.1;
    let yr = cells.iter().map(|c| c.y_m.abs()).fold(0.0, f64::max) / in_ * 1.2 + 0.1;
    let caption = format!(
        "{}: footprint, {:.0} lbf at {:.2} in (max {:.1} {unit})",
        r.tire,
        r.figures.load_N / 4.448_221_615_260_5,
        r.figures.deflection_m / in_,
        units::to_unit(p_max, Dim::Pressure, unit)
    );
    let mut chart = xy_chart(
        &map,
        &caption,
        -xr..xr,
        -yr..yr,
        "along the road (in)",
        "across (in)",
    )?;
    // cell half-sizes from the grid spacing of the data
    // x = rho_t sin(theta) differs slightly from s-station to s-station:
    // take the cell length from the theta spacing at the tread radius
    let theta_max = cells.iter().map(|c| c.theta_rad.abs()).fold(0.0, f64::max);
    let radius = xr / 1.1 / theta_max.sin().max(1e-9);
    let dx = half_spacing(cells.iter().map(|c| c.theta_rad)) * radius;
    let dy = mean_half_spacing(cells.iter().map(|c| c.y_m / in_));
    chart
        .draw_series(cells.iter().filter(|c| c.pressure_Pa > 0.0).map(|c| {
            let (x, y) = (c.x_m / in_, c.y_m / in_);
            let colour = cs.colour(units::to_unit(c.pressure_Pa, Dim::Pressure, unit));
            Rectangle::new([(x - dx, y - dy), (x + dx, y + dy)], colour.filled())
        }))
        .map_err(err)?;
    colour_bar(&bar, &cs)?;
    let m = &r.midline;
    let rho = |v: &[f64]| v.iter().map(|x| x / in_).collect::<Vec<_>>();
    let (r0, r1) = (rho(&m.rho_m), rho(&m.rho_deformed_m));
    let (z0, z1) = (rho(&m.z_m), rho(&m.z_deformed_m));
    let lo = r0.iter().chain(&r1).cloned().fold(f64::INFINITY, f64::min) - 0.5;
    let hi = r0
        .iter()
        .chain(&r1)
        .cloned()
        .fold(f64::NEG_INFINITY, f64::max)
        + 0.5;
    let zw = z0.iter().chain(&z1).map(|z| z.abs()).fold(0.0, f64::max) + 0.5;
    let mut chart = xy_chart(
        &right,
        "midline at the patch centre",
        -zw..zw,
        lo..hi,
        "lateral z (in)",
        "radius rho (in)",
    )?;
    for (name, colour, z, r) in [
        ("undeformed", BLUE, &z0, &r0),
        ("inflated and loaded", RED, &z1, &r1),
    ] {
        chart
            .draw_series(LineSeries::new(
                z.iter().cloned().zip(r.iter().cloned()),
                colour,
            ))
            .map_err(err)?
            .label(name)
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour));
    }
    draw_legend(&mut chart)?;
    Ok(())
}

/// Half the mean spacing between distinct values (rows of unequal spacing
/// then neither gap nor overlap much).
fn mean_half_spacing(v: impl Iterator<Item = f64>) -> f64 {
    let mut xs: Vec<f64> = v.collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    match xs.len() {
        0 | 1 => 0.1,
        n => 0.5 * (xs[n - 1] - xs[0]) / (n - 1) as f64,
    }
}

/// Half the smallest positive spacing between distinct values.
fn half_spacing(v: impl Iterator<Item = f64>) -> f64 {
    let mut xs: Vec<f64> = v.collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    xs.windows(2)
        .map(|w| w[1] - w[0])
        .fold(f64::INFINITY, f64::min)
        .min(1.0)
        * 0.5
}

/// The series legend, in the upper-left corner on a translucent white box.
fn draw_legend<'a, DB: DrawingBackend + 'a>(chart: &mut Chart<'a, DB>) -> Result<()> {
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(err)
}

/// The x and y ranges of some points, widened by 5 % (a unit square when
/// there are none).
fn padded_bounds(pts: impl Iterator<Item = (f64, f64)>) -> ((f64, f64), (f64, f64)) {
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for (x, y) in pts.filter(|p| p.0.is_finite() && p.1.is_finite()) {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    if !x0.is_finite() {
        return ((0.0, 1.0), (0.0, 1.0));
    }
    let pad = |a: f64, b: f64| {
        let d = (b - a).abs().max(1e-12 * a.abs().max(1.0)) * 0.05;
        (a - d, b + d)
    };
    (pad(x0, x1), pad(y0, y1))
}

/// One or more x-y curves with axis labels.
pub fn curves(
    path: &Path,
    format: Format,
    title: &str,
    x_desc: &str,
    y_desc: &str,
    series: &[(&str, Vec<(f64, f64)>)],
) -> Result<()> {
    render!(
        path,
        format,
        (800, 500),
        draw_curves(title, x_desc, y_desc, series)
    )
}

fn draw_curves<DB: DrawingBackend>(
    root: &Area<DB>,
    title: &str,
    x_desc: &str,
    y_desc: &str,
    series: &[(&str, Vec<(f64, f64)>)],
) -> Result<()> {
    let ((x0, x1), (y0, y1)) = padded_bounds(series.iter().flat_map(|s| s.1.iter().copied()));
    let mut chart = xy_chart(root, title, x0..x1, y0..y1, x_desc, y_desc)?;
    for (i, (name, pts)) in series.iter().enumerate() {
        let colour = Palette99::pick(i).to_rgba();
        chart
            .draw_series(LineSeries::new(pts.iter().cloned(), colour.stroke_width(2)))
            .map_err(err)?
            .label(*name)
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour));
    }
    if series.len() > 1 {
        draw_legend(&mut chart)?;
    }
    Ok(())
}

/// What a scatter mark stands for (drawn in this order, the front on top).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Mark {
    /// Evaluated, outside a constraint: grey.
    Infeasible,
    /// Feasible but dominated: light blue.
    Dominated,
    /// A point of a plot without a front: one colour, or the colour column.
    Plain,
    /// Non-dominated: the colour column's colour, or red.
    Front,
}

pub const GREY: RGBColor = RGBColor(160, 160, 160);
pub const LIGHT: RGBColor = RGBColor(166, 206, 227);
pub const PLAIN: RGBColor = RGBColor(31, 119, 180);
pub const FRONT: RGBColor = RGBColor(215, 48, 39);

impl Mark {
    fn radius(self) -> i32 {
        match self {
            Mark::Infeasible | Mark::Dominated => 3,
            Mark::Plain => 4,
            Mark::Front => 5,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Mark::Infeasible => "infeasible",
            Mark::Dominated => "dominated",
            Mark::Plain => "designs",
            Mark::Front => "Pareto front",
        }
    }

    /// The colour column applies to the front (or to every point of a plot
    /// without a front).
    fn coloured(self) -> bool {
        matches!(self, Mark::Plain | Mark::Front)
    }

    fn fixed_colour(self) -> RGBColor {
        match self {
            Mark::Infeasible => GREY,
            Mark::Dominated => LIGHT,
            Mark::Plain => PLAIN,
            Mark::Front => FRONT,
        }
    }
}

/// A scatter plot: each point's values (one per column in `labels`), its
/// mark; `colour`: index of the column that colours the front (or every
/// point when there is no front).
pub struct Scatter {
    pub title: String,
    pub labels: Vec<String>,
    pub points: Vec<(Vec<f64>, Mark)>,
    pub colour: Option<usize>,
    /// Lines under the legend (what was left out and why).
    pub notes: Vec<String>,
    /// Add the pairwise views of the first three columns below the main one.
    pub pairs: bool,
}

impl Scatter {
    fn colour_scale(&self) -> Option<ColourScale> {
        let c = self.colour?;
        let values = self
            .points
            .iter()
            .filter(|p| p.1.coloured())
            .map(|p| p.0[c]);
        let whose = if self.points.iter().any(|p| p.1 == Mark::Front) {
            "the front"
        } else {
            "the points"
        };
        Some(ColourScale::spanning(
            self.labels[c].clone(),
            values,
            vec![format!("range of {whose}")],
        ))
    }
}

/// Draw a scatter plot: the main view (first two columns), to its right the
/// legend (outside the plotting area) and the colour bar, below it the
/// pairwise views when asked.
pub fn scatter(path: &Path, format: Format, s: &Scatter) -> Result<()> {
    let pairs = s.pairs && s.labels.len() >= 3;
    let size = if pairs { (1100, 960) } else { (1100, 600) };
    render!(path, format, size, draw_scatter(s, pairs))
}

fn draw_scatter<DB: DrawingBackend>(root: &Area<DB>, s: &Scatter, pairs: bool) -> Result<()> {
    let (title, body) = root.split_vertically(34);
    title
        .draw(&Text::new(s.title.clone(), (16, 10), ("sans-serif", 17)))
        .map_err(err)?;
    let (top, bottom) = if pairs {
        body.split_vertically(566)
    } else {
        let h = body.dim_in_pixel().1;
        body.split_vertically(h)
    };
    let (main, side) = top.split_horizontally(820);
    let cs = s.colour_scale();
    scatter_panel(&main, s, 0, 1, cs.as_ref())?;
    // legend: one row per kind of mark drawn, the mark as in the plot
    let mut y = 16;
    let font = ("sans-serif", 13).into_font();
    let style = font
        .into_text_style(&side)
        .pos(Pos::new(HPos::Left, VPos::Center));
    let mut kinds: Vec<Mark> = s.points.iter().map(|p| p.1).collect();
    kinds.sort();
    kinds.dedup();
    for k in kinds {
        let n = s.points.iter().filter(|p| p.1 == k).count();
        let fill = match (&cs, k.coloured()) {
            (Some(c), true) => c.colour((c.lo + c.hi) / 2.0),
            _ => k.fixed_colour(),
        };
        draw_mark(&side, (20, y), k, fill)?;
        let text = if cs.is_some() && k.coloured() {
            format!("{} ({n}), colour:", k.name())
        } else {
            format!("{} ({n})", k.name())
        };
        side.draw(&Text::new(text, (32, y), style.clone()))
            .map_err(err)?;
        y += 20;
    }
    for line in &s.notes {
        side.draw(&Text::new(line.clone(), (12, y), style.clone()))
            .map_err(err)?;
        y += 18;
    }
    if let Some(c) = &cs {
        let (_, rest) = side.split_vertically(y + 4);
        colour_bar(&rest, c)?;
    }
    if pairs {
        let panels = bottom.split_evenly((1, 3));
        for (area, (i, j)) in panels.iter().zip([(0, 1), (0, 2), (1, 2)]) {
            scatter_panel(area, s, i, j, cs.as_ref())?;
        }
    }
    Ok(())
}

/// A filled circle, with a black ring when it is a front mark.
fn draw_mark<DB: DrawingBackend>(
    area: &Area<DB>,
    at: (i32, i32),
    k: Mark,
    fill: RGBColor,
) -> Result<()> {
    area.draw(&Circle::new(at, k.radius(), fill.filled()))
        .map_err(err)?;
    if k == Mark::Front {
        area.draw(&Circle::new(at, k.radius(), BLACK.stroke_width(1)))
            .map_err(err)?;
    }
    Ok(())
}

/// Columns `i` (x) and `j` (y) of every point, by mark, the front on top.
fn scatter_panel<DB: DrawingBackend>(
    area: &Area<DB>,
    s: &Scatter,
    i: usize,
    j: usize,
    cs: Option<&ColourScale>,
) -> Result<()> {
    let finite = |p: &&(Vec<f64>, Mark)| p.0[i].is_finite() && p.0[j].is_finite();
    let ((x0, x1), (y0, y1)) =
        padded_bounds(s.points.iter().filter(finite).map(|p| (p.0[i], p.0[j])));
    let mut chart = xy_chart(area, "", x0..x1, y0..y1, &s.labels[i], &s.labels[j])?;
    for k in [Mark::Infeasible, Mark::Dominated, Mark::Plain, Mark::Front] {
        let pts: Vec<&(Vec<f64>, Mark)> = s
            .points
            .iter()
            .filter(finite)
            .filter(|p| p.1 == k)
            .collect();
        chart
            .draw_series(pts.iter().map(|p| {
                let fill = match (cs, s.colour, k.coloured()) {
                    (Some(c), Some(ci), true) => c.colour(p.0[ci]),
                    _ => k.fixed_colour(),
                };
                Circle::new((p.0[i], p.0[j]), k.radius(), fill.filled())
            }))
            .map_err(err)?;
        if k == Mark::Front {
            chart
                .draw_series(
                    pts.iter()
                        .map(|p| Circle::new((p.0[i], p.0[j]), k.radius(), BLACK.stroke_width(1))),
                )
                .map_err(err)?;
        }
    }
    Ok(())
}

/// A design that moved between two evaluations: from the linear mode's
/// objectives to the nonlinear mode's (`refine`).
pub struct Move {
    pub from: (f64, f64),
    pub to: (f64, f64),
    /// On the front of the second evaluation.
    pub front: bool,
}

/// How far each design moved: a grey line from its first position (hollow
/// circle) to its second (filled: red with a ring on the new front, light
/// blue off it).
pub fn moves(
    path: &Path,
    format: Format,
    title: &str,
    labels: &[String; 2],
    m: &[Move],
) -> Result<()> {
    render!(path, format, (1100, 640), draw_moves(title, labels, m))
}

fn draw_moves<DB: DrawingBackend>(
    root: &Area<DB>,
    title: &str,
    labels: &[String; 2],
    m: &[Move],
) -> Result<()> {
    let (head, body) = root.split_vertically(34);
    head.draw(&Text::new(title.to_string(), (16, 10), ("sans-serif", 15)))
        .map_err(err)?;
    let (main, side) = body.split_horizontally(860);
    let ((x0, x1), (y0, y1)) = padded_bounds(m.iter().flat_map(|v| [v.from, v.to]));
    let mut chart = xy_chart(&main, "", x0..x1, y0..y1, &labels[0], &labels[1])?;
    chart
        .draw_series(
            m.iter()
                .map(|v| PathElement::new(vec![v.from, v.to], GREY.stroke_width(1))),
        )
        .map_err(err)?;
    chart
        .draw_series(
            m.iter()
                .map(|v| Circle::new(v.from, 3, GREY.stroke_width(1))),
        )
        .map_err(err)?;
    for front in [false, true] {
        let k = if front { Mark::Front } else { Mark::Dominated };
        chart
            .draw_series(
                m.iter()
                    .filter(|v| v.front == front)
                    .map(|v| Circle::new(v.to, k.radius(), k.fixed_colour().filled())),
            )
            .map_err(err)?;
        if front {
            chart
                .draw_series(
                    m.iter()
                        .filter(|v| v.front)
                        .map(|v| Circle::new(v.to, k.radius(), BLACK.stroke_width(1))),
                )
                .map_err(err)?;
        }
    }
    let style = ("sans-serif", 13)
        .into_font()
        .into_text_style(&side)
        .pos(Pos::new(HPos::Left, VPos::Center));
    let on = m.iter().filter(|v| v.front).count();
    let rows: [(Option<Mark>, String); 3] = [
        (None, format!("linear ({})", m.len())),
        (
            Some(Mark::Dominated),
            format!("nonlinear, dominated ({})", m.len() - on),
        ),
        (Some(Mark::Front), format!("nonlinear front ({on})")),
    ];
    for (n, (k, text)) in rows.into_iter().enumerate() {
        let y = 16 + 20 * n as i32;
        match k {
            Some(k) => draw_mark(&side, (20, y), k, k.fixed_colour())?,
            None => side
                .draw(&Circle::new((20, y), 3, GREY.stroke_width(1)))
                .map_err(err)?,
        }
        side.draw(&Text::new(text, (32, y), style.clone()))
            .map_err(err)?;
    }
    Ok(())
}

/// The seed's Fig. 17 quantities against time: obstacle height under the
/// axle, vertical axle displacement, horizontal force.
pub fn history(
    path: &Path,
    format: Format,
    r: &crate::obstacle::ObstacleReport,
    run: &crate::obstacle::Run,
) -> Result<()> {
    render!(path, format, (900, 760), draw_history(r, run))
}

fn draw_history<DB: DrawingBackend>(
    root: &Area<DB>,
    r: &crate::obstacle::ObstacleReport,
    run: &crate::obstacle::Run,
) -> Result<()> {
    let (title, body) = root.split_vertically(30);
    title
        .draw(&Text::new(
            format!(
                "{} over {} at {:.1} ft/s, {:.0} lbf, {} segments",
                r.tire,
                r.obstacle,
                r.speed_m_per_s / 0.3048,
                r.static_load_N / 4.448_221_615_260_5,
                r.segments
            ),
            (20, 8),
            ("sans-serif", 16),
        ))
        .map_err(err)?;
    let panels = body.split_evenly((3, 1));
    let h = &run.history;
    let t: Vec<f64> = h.iter().map(|s| s.t).collect();
    let series: [(&str, Vec<f64>); 3] = [
        (
            "obstacle height under the axle (in)",
            h.iter().map(|s| s.ground / 0.0254).collect(),
        ),
        (
            "vertical axle displacement z (in)",
            h.iter().map(|s| s.z / 0.0254).collect(),
        ),
        (
            "horizontal force on the axle fx (lbf)",
            h.iter().map(|s| s.fx / 4.448_221_615_260_5).collect(),
        ),
    ];
    let t1 = t.last().copied().unwrap_or(1.0).max(1e-6);
    for (area, (name, v)) in panels.iter().zip(series.iter()) {
        let lo = v.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let pad = ((hi - lo).abs() * 0.08).max(1e-3);
        let mut chart = xy_chart(area, "", 0.0..t1, (lo - pad)..(hi + pad), "time (s)", name)?;
        chart
            .draw_series(LineSeries::new(
                t.iter().cloned().zip(v.iter().cloned()),
                BLUE.stroke_width(2),
            ))
            .map_err(err)?;
    }
    Ok(())
}

/// The rows of some columns of a results table (`ok` rows only when it has
/// a `status` column), read record by record: memory grows with the rows
/// times the columns asked for, not with the file.
pub struct Columns {
    /// One entry per kept row, one value per column asked for (NaN: empty).
    pub rows: Vec<Vec<f64>>,
    /// Rows whose status was not `ok` (failed designs, no outputs).
    pub not_ok: usize,
}

fn open_csv(path: &Path) -> Result<csv::Reader<std::fs::File>> {
    let f =
        std::fs::File::open(path).map_err(|e| input_err!("cannot read {}: {e}", path.display()))?;
    Ok(csv::ReaderBuilder::new().from_reader(f))
}

fn cell(s: &str) -> Option<f64> {
    if s.trim().is_empty() {
        Some(f64::NAN)
    } else {
        s.trim().parse().ok()
    }
}

/// The columns of `path` that hold numbers in every `ok` row (one pass).
pub fn numeric_columns(path: &Path) -> Result<Vec<String>> {
    let mut rd = open_csv(path)?;
    let header: Vec<String> = rd.headers()?.iter().map(String::from).collect();
    let status = header.iter().position(|c| c == "status");
    let mut numeric = vec![true; header.len()];
    let mut seen = vec![false; header.len()];
    for rec in rd.records() {
        let rec = rec?;
        if status.is_some_and(|s| rec.get(s) != Some("ok")) {
            continue;
        }
        for (k, v) in rec.iter().enumerate().take(header.len()) {
            match cell(v) {
                Some(x) => seen[k] |= !x.is_nan(),
                None => numeric[k] = false,
            }
        }
    }
    Ok(header
        .into_iter()
        .enumerate()
        .filter(|(k, _)| numeric[*k] && seen[*k])
        .map(|(_, c)| c)
        .collect())
}

/// Read the columns named in `wanted` (flag, column). An unknown or
/// non-numeric column is an error naming the flag and the column and
/// listing the numeric columns.
pub fn read_columns(path: &Path, wanted: &[(&str, &str)]) -> Result<Columns> {
    let listing = || -> String {
        numeric_columns(path)
            .map(|c| c.join(", "))
            .unwrap_or_default()
    };
    let mut rd = open_csv(path)?;
    let header: Vec<String> = rd
        .headers()
        .map_err(|e| input_err!("{}: no header: {e}", path.display()))?
        .iter()
        .map(String::from)
        .collect();
    let mut idx = vec![];
    for (flag, name) in wanted {
        match header.iter().position(|c| c == name) {
            Some(i) => idx.push(i),
            None => {
                return Err(input_err!(
                    "{flag}: {name:?} is not a column of {}; its numeric columns are: {}",
                    path.display(),
                    listing()
                ));
            }
        }
    }
    let status = header.iter().position(|c| c == "status");
    let mut out = Columns {
        rows: vec![],
        not_ok: 0,
    };
    for (line, rec) in rd.records().enumerate() {
        let rec = rec.map_err(|e| input_err!("{}: row {}: {e}", path.display(), line + 2))?;
        if status.is_some_and(|s| rec.get(s) != Some("ok")) {
            out.not_ok += 1;
            continue;
        }
        let mut row = Vec::with_capacity(idx.len());
        for (&i, (flag, name)) in idx.iter().zip(wanted) {
            let v = rec.get(i).unwrap_or("");
            row.push(cell(v).ok_or_else(|| {
                input_err!(
                    "{flag}: column {name:?} is not numeric (row {}: {v:?}); the numeric columns of {} are: {}",
                    line + 2,
                    path.display(),
                    listing()
                )
            })?);
        }
        out.rows.push(row);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_carry_the_unit_of_the_suffix() {
        assert_eq!(label("max_cord_tension_N"), "max cord tension (N)");
        assert_eq!(label("load_N"), "load (N)");
        assert_eq!(label("deflection_m"), "deflection (m)");
        assert_eq!(label("max_interply_shear_Pa"), "max interply shear (Pa)");
        assert_eq!(
            label("vertical_stiffness_N_per_m"),
            "vertical stiffness (N/m)"
        );
        assert_eq!(label("contact_area_m2"), "contact area (m²)");
        assert_eq!(label("plies.crown_angle"), "plies crown angle (deg)");
        assert_eq!(
            label("max_cord_tension_theta_rad"),
            "max cord tension theta (deg)"
        );
        assert_eq!(label("plies.crown_angle_deg"), "plies crown angle (deg)");
        assert_eq!(label("load_lbf"), "load (lbf)");
        assert_eq!(
            label("potential_energy_lbf_in"),
            "potential energy (lbf·in)"
        );
        assert_eq!(label("obstacle_K_lbf_per_in"), "obstacle K (lbf/in)");
        assert!((drawn_factor("plies.crown_angle") * 0.5 - 0.5f64.to_degrees()).abs() < 1e-12);
        assert_eq!(drawn_factor("plies.crown_angle_deg"), 1.0);
        assert_eq!(drawn_factor("load_N"), 1.0);
        assert_eq!(label("plies.count"), "plies count");
        assert_eq!(label("design_id"), "design id");
    }

    #[test]
    fn a_fixed_pressure_scale_puts_its_middle_at_the_middle_colour() {
        let s = PressureScale::parse("--pressure-scale", "0:60psi").unwrap();
        let (lo, hi, u) = s.fixed.unwrap();
        assert_eq!((lo, u), (0.0, "psi"));
        assert!((hi - 60.0 * 6_894.757_293).abs() < 1e-3, "{hi}");
        let cs = s.scale(1e9);
        assert_eq!(cs.colour(30.0), ViridisRGB::get_color(0.5));
        // beyond the ends: clamped to the end colours
        assert_eq!(cs.colour(90.0), ViridisRGB::get_color(1.0));
        assert_eq!(*ticks(cs.lo, cs.hi).last().unwrap(), 60.0);
        // a unit on the lower end only, and kPa shown as kPa
        let s = PressureScale::parse("--pressure-scale", "0 kPa:400").unwrap();
        assert_eq!(s.fixed.unwrap().2, "kPa");
        assert_eq!(s.scale(1.0).hi, 400.0);
        for bad in ["60psi", "0:60", "60psi:0psi", "0:60 lbf", "-1:60psi"] {
            let e = PressureScale::parse("--pressure-scale", bad).unwrap_err();
            assert!(e.to_string().starts_with("--pressure-scale: "), "{e}");
        }
    }

    #[test]
    fn ticks_label_both_ends_and_nice_steps_between() {
        assert_eq!(ticks(0.0, 60.0), [0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0]);
        // an odd maximum is labelled itself, the last inner tick kept clear
        let t = ticks(0.0, 37.4);
        assert_eq!(t, [0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 37.4]);
        // an inner tick closer than 0.4 steps to the end is dropped
        assert_eq!(
            ticks(0.0, 36.0),
            [0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 36.0]
        );
        assert_eq!(tick_label(37.4, 37.4), "37.4");
        assert_eq!(tick_label(2.5, 10.0), "2.5");
        assert_eq!(tick_label(60.0, 60.0), "60");
    }

    #[test]
    fn the_format_comes_from_the_extension() {
        assert_eq!(
            Format::of("--plot", Path::new("a/b.SVG")).unwrap(),
            Format::Svg
        );
        assert_eq!(
            Format::of("--plot", Path::new("b.png")).unwrap(),
            Format::Png
        );
        for p in ["b.pdf", "b", "b.svg.tmp"] {
            let e = Format::of("--plot", Path::new(p)).unwrap_err().to_string();
            assert!(
                e.starts_with("--plot: ") && e.contains(".svg or .png"),
                "{e}"
            );
        }
    }
}
