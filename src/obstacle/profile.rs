//! Rigid obstacle profiles: terrain height as a function of horizontal
//! position, measured from the obstacle's leading foot.

use crate::bail_input;
use crate::error::{Context, Result};
use crate::units::{self, Dim};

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
        let len = |s: &str, what: &str| -> Result<f64> {
            let v = units::parse(s, Dim::Length)
                .map_err(|e| crate::input_err!("--obstacle {what}: {e}"))?;
            if v > 0.0 {
                Ok(v)
            } else {
                bail_input!("--obstacle {what}: must be positive, got {s:?}")
            }
        };
        let parts: Vec<&str> = spec.split(':').collect();
        let need = |n: usize| -> Result<()> {
            if parts.len() == n + 1 {
                Ok(())
            } else {
                bail_input!("--obstacle {spec:?}: {} takes {n} length(s)", parts[0])
            }
        };
        Ok(match parts[0] {
            "rect" => {
                need(2)?;
                Obstacle::Rect {
                    h: len(parts[1], "height")?,
                    l: len(parts[2], "length")?,
                }
            }
            "trap" => {
                need(3)?;
                Obstacle::Trapezoid {
                    h: len(parts[1], "height")?,
                    top: len(parts[2], "top length")?,
                    ramp: len(parts[3], "ramp length")?,
                }
            }
            "ramp" => {
                need(2)?;
                Obstacle::Ramp {
                    h: len(parts[1], "height")?,
                    l: len(parts[2], "length")?,
                }
            }
            "halfround" => {
                need(1)?;
                Obstacle::HalfRound {
                    r: len(parts[1], "radius")?,
                }
            }
            "step" => {
                need(1)?;
                Obstacle::Step {
                    h: len(parts[1], "height")?,
                }
            }
            _ if std::path::Path::new(spec).exists() => Self::from_csv(spec)?,
            _ => bail_input!(
                "--obstacle {spec:?}: expected rect:H:L, trap:H:TOP:RAMP, ramp:H:L, halfround:R, step:H or a CSV file of x,height"
            ),
        })
    }

    fn from_csv(path: &str) -> Result<Obstacle> {
        let mut rd = csv::ReaderBuilder::new()
            .has_headers(false)
            .trim(csv::Trim::All)
            .from_path(path)
            .with_context(|| format!("--obstacle: cannot read {path}"))?;
        let (mut x, mut y) = (vec![], vec![]);
        let mut scale = 1.0;
        for (i, rec) in rd.records().enumerate() {
            let rec = rec.with_context(|| format!("--obstacle {path}: line {}", i + 1))?;
            if rec.len() < 2 {
                bail_input!("--obstacle {path}: line {} needs x, height", i + 1);
            }
            match (rec[0].parse::<f64>(), rec[1].parse::<f64>()) {
                (Ok(a), Ok(b)) => {
                    x.push(a * scale);
                    y.push(b * scale);
                }
                _ if i == 0 => {
                    scale = match rec[0].rsplit('_').next() {
                        Some("in") => 0.0254,
                        Some("mm") => 1e-3,
                        _ => 1.0,
                    };
                }
                _ => bail_input!("--obstacle {path}: line {} is not two numbers", i + 1),
            }
        }
        if x.len() < 2 {
            bail_input!("--obstacle {path}: needs at least two points");
        }
        if x.windows(2).any(|w| w[1] <= w[0]) {
            bail_input!("--obstacle {path}: x must increase");
        }
        if y.iter().any(|v| v.is_nan() || *v < 0.0) {
            bail_input!("--obstacle {path}: heights must be >= 0 (rigid obstacles on flat ground)");
        }
        let x0 = x[0];
        x.iter_mut().for_each(|v| *v -= x0);
        Ok(Obstacle::Table { x, y })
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
        let h = Obstacle::parse("halfround:3in").unwrap();
        assert!((h.height(0.0762) - 0.0762).abs() < 1e-12);
        assert!(Obstacle::parse("rect:2in").is_err());
        assert!(Obstacle::parse("rect:2psi:8in").is_err());
        assert!(Obstacle::parse("cone:2in").is_err());
    }
}
