//! What every plot shares: the picture format, fonts, labels in the unit a
//! person reads, colour scales with their bars, ticks, legends, and the
//! `render!` frame that draws to SVG or PNG.

use crate::input_err;
use crate::model::error::{Error, Result};
use crate::model::units::{self, Dim};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

pub(super) fn err<E: std::fmt::Display>(e: E) -> Error {
    Error::Plot(e.to_string())
}

/// The picture format, from the extension of the path the user gave.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ImageFormat {
    Svg,
    Png,
}

impl ImageFormat {
    /// `.svg` or `.png` (any case); anything else is an error naming `flag`.
    pub fn of(flag: &str, path: &Path) -> Result<ImageFormat> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("svg") => Ok(ImageFormat::Svg),
            Some("png") => Ok(ImageFormat::Png),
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
pub(crate) fn fonts() {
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
            ImageFormat::Svg => {
                let root = SVGBackend::new($path, (w, h)).into_drawing_area();
                root.fill(&WHITE).map_err(err)?;
                $draw(&root, $($arg),*)?;
                root.present().map_err(err)?;
            }
            ImageFormat::Png => {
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
pub(super) use render;

/// An axis on our own tick values ([`axis_ticks`]): plotters' choice skips
/// the 2.5 step, so a range of -438 to 401 got a single label, "0".
/// (plotters' `WithKeyPoints` over an f64 range loses its label formatter.)
pub(super) struct Axis {
    inner: RangedCoordf64,
    bold: Vec<f64>,
    light: Vec<f64>,
}

impl Ranged for Axis {
    type FormatOption = plotters::coord::ranged1d::DefaultFormatting;
    type ValueType = f64;
    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(v, limit)
    }
    fn key_points<H: plotters::coord::ranged1d::KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.light.clone()
        } else {
            self.bold.clone()
        }
    }
    fn range(&self) -> std::ops::Range<f64> {
        self.inner.range()
    }
}

pub(super) type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<Axis, Axis>>;
pub(super) type Area<DB> = DrawingArea<DB, Shift>;

/// Pixels the chart of [`xy_chart`] gives its labels and margins, across
/// and down: what is left of the area is the plotting area.
const CHART_FRAME: (u32, u32) = (70 + 2 * 10, 38 + 2 * 10);

/// An x-y chart on `area` with a caption (none if empty), ranges and
/// labelled axes, its mesh drawn.
pub(super) fn xy_chart<'a, DB: DrawingBackend>(
    area: &'a Area<DB>,
    caption: &str,
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
    x_desc: &str,
    y_desc: &str,
) -> Result<Chart<'a, DB>> {
    // labels about 90 px apart across and 40 px down
    let (w, h) = area.dim_in_pixel();
    let (nx, ny) = (
        (w as usize / 90).clamp(3, 10),
        (h as usize / 40).clamp(3, 10),
    );
    let (xs, ys) = (x.end - x.start, y.end - y.start);
    let keyed = |r: std::ops::Range<f64>, n: usize| {
        let t = axis_ticks(r.start, r.end, n);
        let half = t.get(1).map_or(0.0, |b| (b - t[0]) / 2.0);
        let light: Vec<f64> = t
            .iter()
            .map(|v| v - half)
            .chain(t.last().map(|v| v + half))
            .filter(|v| r.contains(v))
            .collect();
        Axis {
            inner: r.into(),
            bold: t,
            light,
        }
    };
    let mut b = ChartBuilder::on(area);
    if !caption.is_empty() {
        b.caption(caption, ("sans-serif", 16));
    }
    let mut chart = b
        .margin(10)
        .x_label_area_size(38)
        .y_label_area_size(70)
        .build_cartesian_2d(keyed(x, nx), keyed(y, ny))
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_label_formatter(&|v| tick_label(*v, xs))
        .y_label_formatter(&|v| tick_label(*v, ys))
        .x_desc(x_desc)
        .y_desc(y_desc)
        .draw()
        .map_err(err)?;
    Ok(chart)
}

/// [`xy_chart`] with one length per pixel across and down, so that shapes
/// are not distorted (a footprint, a midline): the ranges are widened
/// about their centres until both scales match.
pub(super) fn equal_chart<'a, DB: DrawingBackend>(
    area: &'a Area<DB>,
    caption: &str,
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
    x_desc: &str,
    y_desc: &str,
) -> Result<Chart<'a, DB>> {
    let (w, h) = area.dim_in_pixel();
    // the caption takes its font's height plus the chart margin
    let caption_px = if caption.is_empty() { 0 } else { 16 + 10 };
    let pw = w.saturating_sub(CHART_FRAME.0).max(1) as f64;
    let ph = h.saturating_sub(CHART_FRAME.1 + caption_px).max(1) as f64;
    let per_px = ((x.end - x.start) / pw).max((y.end - y.start) / ph);
    let around = |r: std::ops::Range<f64>, px: f64| {
        let c = 0.5 * (r.start + r.end);
        (c - 0.5 * per_px * px)..(c + 0.5 * per_px * px)
    };
    xy_chart(area, caption, around(x, pw), around(y, ph), x_desc, y_desc)
}

/// Axis tick values: the multiples of a 1-2-2.5-5 step inside `lo..hi`,
/// the finest step that gives at most `most` of them (at least 2 where
/// the range allows).
pub(super) fn axis_ticks(lo: f64, hi: f64, most: usize) -> Vec<f64> {
    let span = hi - lo;
    if !(span > 0.0 && span.is_finite()) {
        return vec![lo];
    }
    let most = most.max(2);
    let mut p = 10f64.powf((span / most as f64).log10().floor() - 1.0);
    loop {
        for m in [1.0, 2.0, 2.5, 5.0] {
            let step = m * p;
            let (a, b) = ((lo / step).ceil() as i64, (hi / step).floor() as i64);
            if b - a < most as i64 {
                // -0 printed as 0
                return (a..=b).map(|k| k as f64 * step + 0.0).collect();
            }
        }
        p *= 10.0;
    }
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
    match crate::model::tire::key_kind(column) {
        Some(crate::model::tire::KeyKind::Quantity(d)) if si_unit(d).is_some() => {
            format!("{} ({})", words(column), si_unit(d).unwrap_or_default())
        }
        _ => words(column),
    }
}

/// The SI unit a results column of dimension `d` is written in.
pub(super) fn si_unit(d: Dim) -> Option<&'static str> {
    Some(match d {
        Dim::Length => "m",
        Dim::Pressure => "Pa",
        Dim::Angle => "deg",
        Dim::Force => "N",
        Dim::PerLength => "1/m",
        _ => return None,
    })
}

/// How a column is drawn: the factor from its values to the drawn ones
/// and its axis label. Angles are drawn in degrees ([`drawn_factor`]); SI
/// pressures and stiffnesses with the prefix that suits the largest value
/// (484 kPa, not 484000 Pa; 3.4 GPa for a cord modulus).
pub fn drawn(column: &str, values: impl Iterator<Item = f64>) -> (f64, String) {
    let (f, l) = (drawn_factor(column), label(column));
    let big = values
        .map(f64::abs)
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max);
    for (unit, prefixes) in [
        (
            "(Pa)",
            &[("(GPa)", 1e9), ("(MPa)", 1e6), ("(kPa)", 1e3)][..],
        ),
        ("(N/m)", &[("(kN/m)", 1e3)][..]),
    ] {
        if let Some(stem) = l.strip_suffix(unit) {
            if let Some((u, k)) = prefixes.iter().find(|(_, k)| big >= *k) {
                return (f / k, format!("{stem}{u}"));
            }
        }
    }
    (f, l)
}

/// The factor from a column's values to the drawn ones: angles are drawn
/// in degrees in both unit systems (an SI `_rad` column, an angle tire key
/// such as `plies.crown_angle`), everything else as written.
pub(crate) fn drawn_factor(column: &str) -> f64 {
    let rad = column.strip_suffix("_rad").is_some_and(|b| !b.is_empty())
        || matches!(
            crate::model::tire::key_kind(column),
            Some(crate::model::tire::KeyKind::Quantity(Dim::Angle))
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
    /// A few whole values (`plies.count`): one distinct colour each, shown
    /// as swatches, not as a continuous bar.
    pub levels: Option<Vec<f64>>,
}

/// The colours of [`ColourScale::levels`] (the Tableau 10 palette, which
/// stays distinct for readers with the common colour deficiencies).
const LEVEL_COLOURS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
    RGBColor(214, 39, 40),
];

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
        match &self.levels {
            Some(l) => {
                let i = l.iter().position(|x| *x == v).unwrap_or(0);
                LEVEL_COLOURS[i % LEVEL_COLOURS.len()]
            }
            None => ViridisRGB::get_color(self.fraction(v)),
        }
    }

    /// From the smallest to the largest of `values` (a point if all agree).
    pub(super) fn spanning(
        title: String,
        values: impl Iterator<Item = f64>,
        note: Vec<String>,
    ) -> Self {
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
            levels: None,
        }
    }

    /// [`Self::spanning`], or distinct colours when the values are at most
    /// [`LEVEL_COLOURS`] whole numbers (a count, a switch).
    pub(super) fn of_values(title: String, values: &[f64], note: Vec<String>) -> Self {
        let mut levels: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
        levels.sort_by(f64::total_cmp);
        levels.dedup();
        let whole = levels.iter().all(|v| v.fract() == 0.0);
        let mut s = Self::spanning(title, values.iter().copied(), note);
        if whole && !levels.is_empty() && levels.len() <= LEVEL_COLOURS.len() {
            s.levels = Some(levels);
        }
        s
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
                levels: None,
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
                levels: None,
            },
        }
    }
}

/// Tick values between `lo` and `hi` at a 1-2-2.5-5 step, both ends
/// always labelled, inner ticks kept clear of the ends.
pub(super) fn ticks(lo: f64, hi: f64) -> Vec<f64> {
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
pub(super) fn tick_label(v: f64, span: f64) -> String {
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
pub(super) fn colour_bar<DB: DrawingBackend>(area: &Area<DB>, s: &ColourScale) -> Result<()> {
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
    if let Some(levels) = &s.levels {
        for (i, v) in levels.iter().enumerate() {
            let y = top + 22 * i as i32;
            area.draw(&Rectangle::new(
                [(x0, y), (x1, y + 14)],
                s.colour(*v).filled(),
            ))
            .map_err(err)?;
            area.draw(&Text::new(
                tick_label(*v, 1.0),
                (x1 + 7, y + 2),
                ("sans-serif", 12).into_font(),
            ))
            .map_err(err)?;
        }
        return Ok(());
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

/// The series legend, in the upper-left corner on a translucent white box.
pub(super) fn draw_legend<'a, DB: DrawingBackend + 'a>(chart: &mut Chart<'a, DB>) -> Result<()> {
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
pub(super) fn padded_bounds(pts: impl Iterator<Item = (f64, f64)>) -> ((f64, f64), (f64, f64)) {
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
            ImageFormat::of("--plot", Path::new("a/b.SVG")).unwrap(),
            ImageFormat::Svg
        );
        assert_eq!(
            ImageFormat::of("--plot", Path::new("b.png")).unwrap(),
            ImageFormat::Png
        );
        for p in ["b.pdf", "b", "b.svg.tmp"] {
            let e = ImageFormat::of("--plot", Path::new(p))
                .unwrap_err()
                .to_string();
            assert!(
                e.starts_with("--plot: ") && e.contains(".svg or .png"),
                "{e}"
            );
        }
    }
}
