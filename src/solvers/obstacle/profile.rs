//! Rigid obstacle profiles: terrain height as a function of horizontal
//! position, measured from the obstacle's leading foot.

use super::setup::{IN, Names, Segments};
use crate::bail_input;
use crate::model::error::{Context, Result};
use crate::model::units::{self, Dim};

/// A rigid obstacle on flat ground.
#[derive(Clone, Debug, PartialEq)]
pub enum Obstacle {
    /// Rectangular block of height h and length l (the seed's 2 x 8 in).
    Rect { h: f64, l: f64 },
    /// Trapezoid: ramp up over `ramp`, flat top of length `top`, ramp down.
    Trapezoid { h: f64, top: f64, ramp: f64 },
    /// Ramp up over length l onto a plateau of height h (no end).
    Ramp { h: f64, l: f64 },
    /// Half-round bump of radius r.
    HalfRound { r: f64 },
    /// Step up by h (no end).
    Step { h: f64 },
    /// Piecewise-linear profile (x, height) from a CSV file, x increasing;
    /// flat ground at height 0 outside it.
    Table { x: Vec<f64>, y: Vec<f64> },
}

impl Obstacle {
    /// Parse `rect:2in:8in`, `trap:H:TOP:RAMP`, `ramp:H:L`, `halfround:R`,
    /// `step:H`, or the path of a CSV file of x, height (SI, or with a header
    /// naming units: `x_m,height_m` or `x_in,height_in`).
    pub fn parse(spec: &str) -> Result<Obstacle> {
        Self::parse_as(spec, "--obstacle")
    }

    /// [`Obstacle::parse`], naming the flag or key `label` in errors. Heights
    /// and lengths are checked against `obstacle.height` and
    /// `obstacle.length` (`limits::OBSTACLE`).
    pub(crate) fn parse_as(spec: &str, label: &str) -> Result<Obstacle> {
        let dim = |s: &str, what: &str, range: &str| -> Result<f64> {
            let v = units::parse(s, Dim::Length)
                .map_err(|e| crate::input_err!("{label} {what}: {e}"))?;
            super::setup::in_range(range, &format!("{label} {what}"), v, s)
        };
        let len = |s: &str, what: &str| dim(s, what, "length");
        let high = |s: &str, what: &str| dim(s, what, "height");
        let parts: Vec<&str> = spec.split(':').collect();
        let need = |n: usize| -> Result<()> {
            if parts.len() == n + 1 {
                Ok(())
            } else {
                bail_input!("{label} {spec:?}: {} takes {n} length(s)", parts[0])
            }
        };
        Ok(match parts[0] {
            "rect" => {
                need(2)?;
                Obstacle::Rect {
                    h: high(parts[1], "height")?,
                    l: len(parts[2], "length")?,
                }
            }
            "trap" => {
                need(3)?;
                Obstacle::Trapezoid {
                    h: high(parts[1], "height")?,
                    top: len(parts[2], "top length")?,
                    ramp: len(parts[3], "ramp length")?,
                }
            }
            "ramp" => {
                need(2)?;
                Obstacle::Ramp {
                    h: high(parts[1], "height")?,
                    l: len(parts[2], "length")?,
                }
            }
            "halfround" => {
                need(1)?;
                Obstacle::HalfRound {
                    r: high(parts[1], "radius")?,
                }
            }
            "step" => {
                need(1)?;
                Obstacle::Step {
                    h: high(parts[1], "height")?,
                }
            }
            _ if std::path::Path::new(spec).exists() => Self::from_csv(spec, label)?,
            _ => bail_input!(
                "{label} {spec:?}: expected rect:H:L, trap:H:TOP:RAMP, ramp:H:L, halfround:R, step:H or a CSV file of x,height"
            ),
        })
    }

    /// Read a CSV profile; every bad line is an error naming the file and
    /// the line (1-based, the header included).
    fn from_csv(path: &str, label: &str) -> Result<Obstacle> {
        let mut rd = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .trim(csv::Trim::All)
            .from_path(path)
            .with_context(|| format!("{label}: cannot read {path}"))?;
        let (mut x, mut y) = (vec![], vec![]);
        let (mut scale, mut unit) = (1.0, "m");
        let mut rd_prev: Option<String> = None;
        for (i, rec) in rd.records().enumerate() {
            let line = i + 1;
            let rec = rec.with_context(|| format!("{label} {path}: line {line}"))?;
            // a third field is a misread row (a stray comma, a pasted
            // column), not something to drop silently
            if rec.len() != 2 {
                bail_input!(
                    "{label} {path}: line {line}: expected two fields, x and height, found {}",
                    rec.len()
                );
            }
            let (a, b) = match (rec[0].parse::<f64>(), rec[1].parse::<f64>()) {
                (Ok(a), Ok(b)) => (a * scale, b * scale),
                _ if i == 0 => {
                    (scale, unit) = match rec[0].rsplit('_').next() {
                        Some("in") => (0.0254, "in"),
                        Some("mm") => (1e-3, "mm"),
                        _ => (1.0, "m"),
                    };
                    continue;
                }
                _ => bail_input!("{label} {path}: line {line} is not two numbers"),
            };
            if !(a.is_finite() && b.is_finite()) {
                bail_input!(
                    "{label} {path}: line {line}: x and height must be finite numbers, got {}, {}",
                    &rec[0],
                    &rec[1]
                );
            }
            if let Some(&prev) = x.last()
                && a <= prev
            {
                let before = rd_prev.as_deref().unwrap_or("");
                bail_input!(
                    "{label} {path}: line {line}: x = {} {unit} does not increase past the line before ({before} {unit}); x must increase strictly (a vertical face needs a short horizontal run)",
                    &rec[0]
                );
            }
            if b < 0.0 {
                bail_input!(
                    "{label} {path}: line {line}: height {} is negative (rigid obstacles on flat ground have heights >= 0)",
                    &rec[1]
                );
            }
            if b > 0.0 {
                let what = format!("{label} {path}: line {line}: height");
                super::setup::in_range("height", &what, b, &format!("{} {unit}", &rec[1]))?;
            }
            x.push(a);
            y.push(b);
            rd_prev = Some(rec[0].to_string());
        }
        if x.len() < 2 {
            bail_input!(
                "{label} {path}: needs at least two points (x, height), found {}",
                x.len()
            );
        }
        let x0 = x[0];
        x.iter_mut().for_each(|v| *v -= x0);
        let extent = *x.last().expect("two points");
        super::setup::in_range(
            "length",
            &format!("{label} {path}: x extent"),
            extent,
            &format!("{extent} m"),
        )?;
        Ok(Obstacle::Table { x, y })
    }

    /// The greatest terrain height.
    pub(crate) fn max_height(&self) -> f64 {
        match self {
            Obstacle::Rect { h, .. }
            | Obstacle::Trapezoid { h, .. }
            | Obstacle::Ramp { h, .. }
            | Obstacle::Step { h } => *h,
            Obstacle::HalfRound { r } => *r,
            Obstacle::Table { y, .. } => y.iter().copied().fold(0.0, f64::max),
        }
    }

    /// The shortest length the step must resolve (None where the profile is
    /// continuous at every scale below its size: tables, steps).
    pub(crate) fn shortest_feature(&self) -> Option<f64> {
        match *self {
            Obstacle::Rect { l, .. } | Obstacle::Ramp { l, .. } => Some(l),
            Obstacle::Trapezoid { top, ramp, .. } => Some(top.min(ramp)),
            Obstacle::HalfRound { r } => Some(2.0 * r),
            Obstacle::Step { .. } | Obstacle::Table { .. } => None,
        }
    }

    /// Terrain height at distance u past the obstacle's leading foot.
    pub fn height(&self, u: f64) -> f64 {
        if u < 0.0 {
            return 0.0;
        }
        match *self {
            Obstacle::Rect { h, l } => {
                if u < l {
                    h
                } else {
                    0.0
                }
            }
            Obstacle::Trapezoid { h, top, ramp } => {
                if u < ramp {
                    h * u / ramp
                } else if u < ramp + top {
                    h
                } else if u < 2.0 * ramp + top {
                    h * (2.0 * ramp + top - u) / ramp
                } else {
                    0.0
                }
            }
            Obstacle::Ramp { h, l } => h * (u / l).min(1.0),
            Obstacle::HalfRound { r } => {
                if u < 2.0 * r {
                    (r * r - (u - r).powi(2)).max(0.0).sqrt()
                } else {
                    0.0
                }
            }
            Obstacle::Step { h } => h,
            Obstacle::Table { ref x, ref y } => {
                if u >= *x.last().expect("two points") {
                    return 0.0;
                }
                let i = x.partition_point(|&v| v <= u).max(1);
                y[i - 1] + (u - x[i - 1]) / (x[i] - x[i - 1]) * (y[i] - y[i - 1])
            }
        }
    }

    /// Length over which the terrain is raised (infinite for steps and ramps).
    pub fn length(&self) -> f64 {
        match *self {
            Obstacle::Rect { l, .. } => l,
            Obstacle::Trapezoid { top, ramp, .. } => top + 2.0 * ramp,
            Obstacle::HalfRound { r } => 2.0 * r,
            Obstacle::Ramp { .. } | Obstacle::Step { .. } => f64::INFINITY,
            Obstacle::Table { ref x, .. } => *x.last().expect("two points"),
        }
    }
}

impl Segments {
    /// Refuse an obstacle taller than [`Segments::max_obstacle_height`].
    pub(crate) fn check_obstacle(&self, ob: &Obstacle, names: Names) -> Result<()> {
        let (h, h_max) = (ob.max_height(), self.max_obstacle_height());
        if h > h_max {
            bail_input!(
                "{}: the obstacle is {h:.4} m ({:.2} in) tall, taller than the active region reaches, R (1 - cos phi_a) = {h_max:.4} m ({:.2} in) for the free radius R = {:.4} m and {} = {:.1} deg: it would meet the tire above its segments",
                names.key("obstacle"),
                h / IN,
                h_max / IN,
                self.radius,
                names.key("active_angle"),
                self.half_angle.to_degrees()
            );
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shapes_have_their_heights() {
        let r = Obstacle::parse("rect:2in:8in").unwrap();
        assert_eq!(
            r,
            Obstacle::Rect {
                h: 0.0508,
                l: 0.2032
            }
        );
        assert_eq!(r.height(0.1), 0.0508);
        assert_eq!(r.height(0.21), 0.0);
        assert_eq!(r.height(-0.01), 0.0);
        let t = Obstacle::parse("trap:2in:4in:2in").unwrap();
        assert!((t.height(0.0254) - 0.0254).abs() < 1e-12);
        // up the ramp, along the top, down the far ramp (2 in long from
        // 6 in), and flat again after 8 in
        let inch = 0.0254;
        for (u, height) in [
            (1.0, 1.0),
            (3.0, 2.0),
            (5.9, 2.0),
            (6.5, 1.5),
            (7.5, 0.5),
            (8.1, 0.0),
        ] {
            let got = t.height(u * inch) / inch;
            assert!((got - height).abs() < 1e-12, "at {u} in: {got} in");
        }
        let h = Obstacle::parse("halfround:3in").unwrap();
        assert!((h.height(0.0762) - 0.0762).abs() < 1e-12);
        assert!(Obstacle::parse("rect:2in").is_err());
        assert!(Obstacle::parse("rect:2psi:8in").is_err());
        assert!(Obstacle::parse("cone:2in").is_err());
    }
}
