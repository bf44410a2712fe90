use super::*;
use crate::model::design::Design;
use crate::model::tire::Tire;

/// The thread's G, filled for k^0 only by an inflation, is completed by
/// the loading of the same nodes: its matrices are those of a loading
/// assembled on a fresh thread, to the bit, and so is an inflation
/// after a loading (which reuses the full G).
#[test]
fn a_partly_filled_g_is_completed_for_the_loading() {
    let t = Tire::load("cooper-8.00-14").unwrap();
    let b = BasisTables::new(6, 16);
    let d = Design::new(&t, &b).unwrap();
    let n0: Vec<[f64; 2]> = (0..16).map(|q| [2e4 + q as f64, 1e4]).collect();
    let loading = EnergyTerms {
        prestress: Some(&n0),
        pressure_v2: t.pressure,
    };
    let fresh = |steps: Vec<Scope>| {
        std::thread::scope(|sc| {
            sc.spawn(|| {
                let terms = |s: Scope| match s {
                    Scope::All => loading,
                    Scope::Axisymmetric => crate::solvers::inflation::STAGE1_TERMS,
                };
                steps
                    .into_iter()
                    .map(|s| assemble(&b, &d.nodes, &terms(s), s))
                    .collect::<Vec<_>>()
            })
            .join()
            .unwrap()
        })
    };
    let [direct_all] = <[_; 1]>::try_from(fresh(vec![Scope::All])).unwrap();
    let [direct_axi] = <[_; 1]>::try_from(fresh(vec![Scope::Axisymmetric])).unwrap();
    let [axi, all] = <[_; 2]>::try_from(fresh(vec![Scope::Axisymmetric, Scope::All])).unwrap();
    let [_, axi_after] = <[_; 2]>::try_from(fresh(vec![Scope::All, Scope::Axisymmetric])).unwrap();
    assert!(all.p.iter().zip(&direct_all.p).all(|(x, y)| x == y));
    assert_eq!(all.p0_cos, direct_all.p0_cos);
    assert_eq!(axi.p0_cos, direct_axi.p0_cos);
    assert_eq!(axi_after.p0_cos, direct_axi.p0_cos);
    // the loading's k^2 and k^4 parts are not zero (G's higher powers are used)
    assert!(all.p[2].norm_max() > 0.0 && all.p[4].norm_max() > 0.0);
}

/// The k-polynomial, block-sparse assembly equals a direct dense
/// integration of `B(k)^T C B(k)` at each harmonic.
#[test]
fn harmonic_blocks_match_direct_integration() {
    let mut t = Tire::load("cooper-8.00-14").unwrap();
    t.model.meridional_terms = 5;
    let b = BasisTables::new(5, 20);
    let d = Design::new(&t, &b).unwrap();
    let n0: Vec<[f64; 2]> = (0..20)
        .map(|q| [1e4 + 100.0 * q as f64, 2e4 - 50.0 * q as f64])
        .collect();
    let terms = EnergyTerms {
        prestress: Some(&n0),
        pressure_v2: t.pressure,
    };
    let m = assemble(&b, &d.nodes, &terms, Scope::All);
    let nd = 15;
    for k in 0..4usize {
        let kf = k as f64;
        let mut direct = Mat::<f64>::zeros(nd, nd);
        for (qn, &n0q) in n0.iter().enumerate() {
            let pt = &d.nodes.points[qn];
            let wq = 2.0 * b.weight[qn] * d.nodes.half_length * pt.rho;
            let c = density(&d.nodes.laminates[qn], pt, Some(n0q), t.pressure);
            let g: Vec<[f64; NQ]> = (0..nd)
                .map(|j| generalized(kf, pt, &dof_fields(&b, qn, j, d.nodes.half_length)))
                .collect();
            for i in 0..nd {
                for j in 0..nd {
                    let mut e = [0.0; 2];
                    for &(r, s, v) in &c {
                        e[usize::from(r >= COS)] += v * g[i][r] * g[j][s];
                    }
                    // theta integrals: pi for k >= 1; 2 pi (cos) and 0 (sin) for k = 0
                    direct[(i, j)] += wq
                        * if k == 0 {
                            2.0 * std::f64::consts::PI * e[0]
                        } else {
                            std::f64::consts::PI * (e[0] + e[1])
                        };
                }
            }
        }
        let assembled = if k == 0 { m.block0() } else { m.block(k) };
        let size = if k == 0 { 10 } else { nd };
        let scale = (0..size).map(|i| direct[(i, i)].abs()).fold(0.0, f64::max);
        for i in 0..size {
            for j in 0..size {
                let diff = (assembled[(i, j)] - direct[(i, j)]).abs();
                assert!(
                    diff < 1e-10 * scale,
                    "k {k} ({i}, {j}): {} vs {}",
                    assembled[(i, j)],
                    direct[(i, j)]
                );
            }
        }
    }
}
