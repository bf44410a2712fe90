//! The design space: design id -> axis values (MODEL.md "Sweeps": grid order
//! with the last axis fastest; LHS and Sobol by sample index).

use super::spec::{Method, SweepSpec};
use rand::seq::SliceRandom;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Axis values of every design, computed once (LHS needs the whole plan).
pub struct Space {
    /// `[axis][sample]` fractions in [0, 1) for LHS/Sobol; empty for a grid.
    fractions: Vec<Vec<f64>>,
}

impl Space {
    pub fn new(spec: &SweepSpec) -> Space {
        let n = spec.total();
        let fractions = match spec.method {
            Method::Grid => vec![],
            Method::Lhs => {
                // one stratum per sample and axis, strata shuffled per axis,
                // a uniform point inside each stratum
                let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
                (0..spec.axes.len())
                    .map(|_| {
                        let mut strata: Vec<usize> = (0..n).collect();
                        strata.shuffle(&mut rng);
                        strata
                            .into_iter()
                            .map(|k| (k as f64 + rng.random::<f64>()) / n as f64)
                            .collect()
                    })
                    .collect()
            }
            // Owen-scrambled Sobol (Burley 2020), one dimension per axis
            Method::Sobol => (0..spec.axes.len())
                .map(|d| {
                    (0..n)
                        .map(|i| {
                            f64::from(sobol_burley::sample(i as u32, d as u32, spec.seed as u32))
                        })
                        .collect()
                })
                .collect(),
        };
        Space { fractions }
    }

    /// The axis values (as TOML values) of design `id`.
    pub fn values(&self, spec: &SweepSpec, id: usize) -> Vec<toml::Value> {
        match spec.method {
            Method::Grid => {
                let mut rest = id;
                let mut out = vec![toml::Value::Integer(0); spec.axes.len()];
                for (k, a) in spec.axes.iter().enumerate().rev() {
                    let len = a.grid_len();
                    out[k] = a.grid_value(rest % len);
                    rest /= len;
                }
                out
            }
            _ => spec
                .axes
                .iter()
                .enumerate()
                .map(|(k, a)| a.sample_value(self.fractions[k][id]))
                .collect(),
        }
    }
}
