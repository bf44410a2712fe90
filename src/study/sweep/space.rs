//! The design space: design id -> axis values (README "Sweep file": grid order
//! with the last axis fastest; LHS and Sobol by sample index; Saltelli by
//! base row and block, [`crate::study::sobol::locate`]).

#[cfg(test)]
use super::spec::SOBOL_MAX_SAMPLES;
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
            Method::Grid | Method::List => vec![],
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
            // A and B from one Owen-scrambled Sobol sequence of dimension 2d
            Method::Saltelli => {
                let d = spec.axes.len();
                let base = |row: usize, dim: usize| {
                    f64::from(sobol_burley::sample(
                        row as u32,
                        dim as u32,
                        spec.seed as u32,
                    ))
                };
                let mut f = vec![Vec::with_capacity(n); d];
                for id in 0..n {
                    for (k, u) in crate::study::sobol::fractions(id, d, base)
                        .into_iter()
                        .enumerate()
                    {
                        f[k].push(u);
                    }
                }
                f
            }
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
            // row `id` of every column
            Method::List => spec.axes.iter().map(|a| a.grid_value(id)).collect(),
            _ => spec
                .axes
                .iter()
                .enumerate()
                .map(|(k, a)| a.sample_value(self.fractions[k][id]))
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::sweep::outputs::output_names;

    fn sobol(samples: usize) -> crate::model::error::Result<SweepSpec> {
        let text = format!(
            r#"tire = "cooper-8.00-14"
[load]
deflection = "1 in"
[axes]
"plies.crown_angle" = {{ from = "30 deg", to = "40 deg" }}
"rubber.shear_modulus" = {{ from = "0.5 MPa", to = "2 MPa" }}
[sampling]
method = "sobol"
samples = {samples}
seed = 3
"#
        );
        SweepSpec::from_str(&text, &output_names(false))
    }

    #[test]
    fn sobol_designs_stay_distinct_up_to_the_limit_and_past_it_is_an_error() {
        let spec = sobol(SOBOL_MAX_SAMPLES).unwrap();
        let space = Space::new(&spec);
        let mut seen: Vec<(u64, u64)> = (0..spec.total())
            .map(|i| {
                (
                    space.fractions[0][i].to_bits(),
                    space.fractions[1][i].to_bits(),
                )
            })
            .collect();
        seen.sort_unstable();
        seen.dedup();
        assert_eq!(seen.len(), SOBOL_MAX_SAMPLES);
        let e = sobol(SOBOL_MAX_SAMPLES + 1).unwrap_err().to_string();
        assert!(
            e.contains(
                "sampling.samples: sobol keeps designs distinct up to 65536 samples, got 65537"
            ),
            "{e}"
        );
    }

    #[test]
    fn sobol_plans_are_nets_in_range_and_scrambled_by_the_seed() {
        // the first 2^m points of a (scrambled) Sobol sequence put exactly
        // one point in each interval [i, i + 1) / 2^m of every dimension
        let spec = sobol(64).unwrap();
        let space = Space::new(&spec);
        for d in 0..2 {
            let mut bins = [0; 64];
            for &u in &space.fractions[d] {
                assert!((0.0..1.0).contains(&u));
                bins[(u * 64.0) as usize] += 1;
            }
            assert!(bins.iter().all(|&b| b == 1), "dimension {d}: {bins:?}");
        }
        // and the values span their ranges, [from, to)
        for id in 0..spec.total() {
            let v = space.values(&spec, id);
            let a = v[0].as_float().unwrap().to_degrees();
            let g = v[1].as_float().unwrap();
            assert!(
                (30.0..40.0).contains(&a) && (0.5e6..2e6).contains(&g),
                "{a} {g}"
            );
        }
        // another seed, another scramble: no point in common
        let other = SweepSpec::from_str(
            &spec.text.replace("seed = 3", "seed = 4"),
            &output_names(false),
        )
        .unwrap();
        let o = Space::new(&other);
        let same = (0..64)
            .filter(|&i| o.fractions[0][i] == space.fractions[0][i])
            .count();
        assert_eq!(same, 0);
        // scrambled: not the plain Sobol points (0, 1/2, 1/4, 3/4, ...)
        assert!(space.fractions[0][0] != 0.0 && space.fractions[0][1] != 0.5);
    }

    #[test]
    fn saltelli_blocks_are_a_b_and_a_with_one_column_of_b() {
        let text = sobol(8).unwrap().text.replace("\"sobol\"", "\"saltelli\"");
        let spec = SweepSpec::from_str(&text, &output_names(false)).unwrap();
        assert_eq!(spec.total(), 8 * 4);
        let space = Space::new(&spec);
        let f = |id: usize| [space.fractions[0][id], space.fractions[1][id]];
        for j in 0..8 {
            let (a, b) = (f(4 * j), f(4 * j + 1));
            assert_eq!(f(4 * j + 2), [b[0], a[1]]);
            assert_eq!(f(4 * j + 3), [a[0], b[1]]);
            // A and B are different points of the sequence
            assert!(a[0] != b[0] && a[1] != b[1]);
        }
        // the A rows are the Owen-scrambled Sobol points themselves
        assert_eq!(f(4)[0], f64::from(sobol_burley::sample(1, 0, 3)));
    }
}
