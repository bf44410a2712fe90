//! Tread-point compliance of the carcass (docs/model.md §8.3).
//!
//! The downward displacement at tread point (s, theta) is
//! `Delta_x = sum_k [cos(theta) cos(k theta) alpha(s) + sin(theta) sin(k theta) beta(s)] . x_k`
//! with `alpha = (-sin(phi) U, 0, cos(phi) W)`, `beta = (0, -V, 0)`. Eliminating
//! the carcass, `C = sum_k G_k^T K_k^{-1} G_k` separates into small per-harmonic
//! s-blocks `S_k = [alpha beta]^T K_k^{-1} [alpha beta]` (one Cholesky solve per
//! harmonic) and theta factors: forming C costs O(points^2 K), never a solve
//! of all harmonics together.

use super::active::{SetEnd, Solved};
use crate::model::basis::BasisTables;
use crate::model::design::ModelError;
use crate::model::energy::{self, HarmonicMatrices};
use crate::model::geometry::MidlinePoint;
use crate::numeric::solve::lanes::{self, LANES, Lane};
use crate::numeric::solve::{Cholesky, by_columns, col, col_mut, product};
use faer::linalg::matmul::matmul;
use faer::linalg::triangular_solve::solve_lower_triangular_in_place;
use faer::{Accum, Mat, Par};

/// Per-harmonic factors and s-blocks for a fixed set of s-stations.
pub struct Compliance {
    pub terms: usize,
    pub harmonics: usize,
    /// Number of s-stations.
    pub ms: usize,
    /// `[alpha beta]` load vectors, 3N x 2ms (k = 0 uses the u, w rows).
    pub load: Mat<f64>,
    /// The Cholesky factor of the k = 0 block (2N x 2N) and `L_0^-1 alpha`.
    factor0: Cholesky,
    z0: Mat<f64>,
    /// Harmonics 1..=K, [`LANES`] at a time ([`lanes`]).
    batches: Vec<Batch>,
    /// S blocks, `[(i * ms + i2) * nk + k]`: alpha-alpha, alpha-beta, beta-alpha, beta-beta.
    s_aa: Vec<f64>,
    s_ab: Vec<f64>,
    s_ba: Vec<f64>,
    s_bb: Vec<f64>,
}

/// The harmonics `first..first + count` of a [`Compliance`], one per lane:
/// the factors `L_k` of their blocks and `L_k^-1 [alpha beta]` (3N x 2ms,
/// column-major): the carcass response to tread forces is `L_k^-T` of these
/// times the forces' theta sums ([`Compliance::coefficients`]).
struct Batch {
    first: usize,
    count: usize,
    l: Vec<Lane>,
    z: Vec<Lane>,
}

impl Batch {
    /// One value per harmonic of the batch, `of(k)`, as a lane (zero in
    /// the lanes past its end).
    fn lanes(&self, of: impl Fn(usize) -> f64) -> Lane {
        std::array::from_fn(|l| {
            if l < self.count {
                of(self.first + l)
            } else {
                0.0
            }
        })
    }
}

impl Drop for Batch {
    fn drop(&mut self) {
        lanes::give(std::mem::take(&mut self.l));
        lanes::give(std::mem::take(&mut self.z));
    }
}

/// The stages a block that is not positive definite names: the same words
/// from the CPU's factors and a device's.
const K0_BLOCK: &str = "loading, k = 0";
const HARMONIC_BLOCK: &str = "loading (a harmonic block)";

/// The `[alpha beta]` load vectors of the tread stations (3N x 2ms): the
/// tread displacement's dependence on the carcass coefficients (module notes).
pub fn load_matrix(n: usize, stations: &[MidlinePoint], half_length: f64) -> Mat<f64> {
    let ms = stations.len();
    let xi: Vec<f64> = stations
        .iter()
        .map(|p| (p.s / half_length).clamp(0.0, 1.0))
        .collect();
    let b = BasisTables::at(n, xi, vec![1.0; ms]);
    let mut load = Mat::<f64>::zeros(3 * n, 2 * ms);
    for (i, p) in stations.iter().enumerate() {
        let (sp, cp) = p.phi.sin_cos();
        for j in 0..n {
            load[(energy::U * n + j, i)] = -sp * b.u[i * n + j];
            load[(energy::W * n + j, i)] = cp * b.w[i * n + j];
            load[(energy::V * n + j, ms + i)] = -b.v[i * n + j];
        }
    }
    load
}

/// What a device computes of a [`Compliance`] (`shaders/factor.wgsl`), flat,
/// one slot per harmonic k = 0..=K with nd = 3N (2N for k = 0), zeros
/// wherever k = 0 has nothing (its v rows, its beta columns):
/// `l`: `L_k` packed by rows, lower triangle, `tri(3N)` per slot;
/// `z`: `L_k^-1 [alpha beta]`, 3N x 2ms column-major per slot (k = 0: rows
/// 0..2N of the first ms columns); `s`: `z_k^T z_k`, 2ms x 2ms row-major
/// per slot (k = 0: its alpha-alpha block); `bad`: a pivot was not > 0
/// (that slot's values are then meaningless); `cells`: where it was asked
/// for, the compliance over the cells of one grid ([`Compliance::cells`],
/// np x np for np cells, symmetric), else empty; `contact`: where it was
/// asked for, the unilateral contact solved on those cells
/// ([`super::active_set`]; `cells` then stays where it was formed, empty).
pub struct BlockFactors {
    pub l: Vec<f64>,
    pub z: Vec<f64>,
    pub s: Vec<f64>,
    pub bad: Vec<bool>,
    pub cells: Vec<f64>,
    pub contact: Option<(Solved, SetEnd)>,
}

impl BlockFactors {
    /// The factors from the matrices on the CPU, straight from their
    /// definitions (dense, a harmonic at a time): the reference a device's
    /// are tested against, and what a backend without a device gives.
    pub fn of(m: &HarmonicMatrices, harmonics: usize, load: &Mat<f64>) -> BlockFactors {
        let (n, ms, nk) = (m.terms, load.ncols() / 2, harmonics + 1);
        let nd = 3 * n;
        let (per_l, per_z, per_s) = (lanes::tri(nd), 2 * ms * nd, 4 * ms * ms);
        let mut f = BlockFactors {
            l: vec![0.0; nk * per_l],
            z: vec![0.0; nk * per_z],
            s: vec![0.0; nk * per_s],
            bad: vec![false; nk],
            cells: vec![],
            contact: None,
        };
        for k in 0..nk {
            // k = 0: the (u, w) rows and the alpha columns only
            let (a, rows, cols) = match k {
                0 => (m.block0(), 2 * n, ms),
                _ => (m.block(k), nd, 2 * ms),
            };
            let Ok(c) = Cholesky::factor(a) else {
                f.bad[k] = true;
                continue;
            };
            let l = c.l();
            for i in 0..rows {
                for j in 0..=i {
                    f.l[k * per_l + lanes::tri(i) + j] = l[(i, j)];
                }
            }
            let mut z = load.submatrix(0, 0, rows, cols).to_owned();
            solve_lower_triangular_in_place(l, z.as_mut(), Par::Seq);
            let s = product(z.transpose(), z.as_ref());
            crate::numeric::simd::settle();
            for c in 0..cols {
                for r in 0..rows {
                    f.z[k * per_z + c * nd + r] = z[(r, c)];
                }
                for c2 in 0..cols {
                    f.s[k * per_s + c * 2 * ms + c2] = s[(c, c2)];
                }
            }
        }
        f
    }

    /// These factors with the compliance over the cells of `ns` s-stations
    /// (1..=ns) and `nt` angles `dtheta` apart ([`Compliance::cells`] of
    /// the compliance made of them; zeros where a pivot is flagged): the
    /// CPU reference of a device that forms it where it factored.
    pub fn with_cells(
        mut self,
        n: usize,
        harmonics: usize,
        load: &Mat<f64>,
        [ns, nt]: [usize; 2],
        dtheta: f64,
    ) -> BlockFactors {
        let np = ns * nt;
        self.cells = match Compliance::from_factors(n, harmonics, load.clone(), &self) {
            Ok(c) => {
                let m = c.cells(ns, nt, dtheta);
                (0..np).flat_map(|j| col(&m, j).to_vec()).collect()
            }
            Err(_) => vec![0.0; np * np],
        };
        self
    }

    /// Whether these are factors a compliance can be made of (or refused
    /// by, a pivot being flagged): the sizes of N terms, K harmonics, ms
    /// stations and np cells (0: none asked for), the cell compliance or,
    /// with `contact`, the contact solved on it, and, when no pivot is
    /// flagged, every value finite.
    pub fn usable(&self, n: usize, harmonics: usize, ms: usize, np: usize, contact: bool) -> bool {
        let solved = self.contact.as_ref().map(|c| &c.0);
        let finite = || {
            let contact = solved.into_iter().flat_map(|c| [&c.forces, &c.cf]);
            [&self.l, &self.z, &self.s, &self.cells]
                .into_iter()
                .chain(contact)
                .all(|v| v.iter().all(|x| x.is_finite()))
                && solved.is_none_or(|c| c.stiffness.is_finite())
        };
        let contact_shaped = match solved {
            Some(c) => contact && c.forces.len() == np && c.cf.len() == np,
            None => !contact,
        };
        self.shaped(n, harmonics, ms)
            && self.cells.len() == if contact { 0 } else { np * np }
            && contact_shaped
            && (self.bad.iter().any(|&b| b) || finite())
    }

    /// The cell compliance as a matrix (np x np), if there is one.
    pub fn cell_matrix(&self) -> Option<Mat<f64>> {
        let np = self.cells.len().isqrt();
        (np > 0).then(|| Mat::from_fn(np, np, |i, j| self.cells[j * np + i]))
    }

    /// Whether the slots have the sizes of N terms, K harmonics and ms stations.
    fn shaped(&self, n: usize, harmonics: usize, ms: usize) -> bool {
        let nk = harmonics + 1;
        self.l.len() == nk * lanes::tri(3 * n)
            && self.z.len() == nk * 6 * n * ms
            && self.s.len() == nk * 4 * ms * ms
            && self.bad.len() == nk
    }
}

/// cos(theta) cos(k theta) and sin(theta) sin(k theta) for k = 0..=K.
pub(crate) fn theta_factors(theta: f64, harmonics: usize) -> (Vec<f64>, Vec<f64>) {
    let (st, ct) = theta.sin_cos();
    let (ck, sk) = crate::model::basis::harmonic_trig(theta, harmonics + 1);
    (
        ck.iter().map(|c| ct * c).collect(),
        sk.iter().map(|s| st * s).collect(),
    )
}

impl Compliance {
    /// Factor every harmonic block and form the s-blocks at `stations`
    /// (arc lengths 0 <= s <= L with their midline points).
    pub fn new(
        m: &HarmonicMatrices,
        harmonics: usize,
        stations: &[MidlinePoint],
        half_length: f64,
    ) -> Result<Compliance, ModelError> {
        let n = m.terms;
        let ms = stations.len();
        let load = load_matrix(n, stations, half_length);
        let nk = harmonics + 1;
        let mut batches = Vec::with_capacity(harmonics.div_ceil(LANES));
        let mut s_blocks = vec![vec![0.0; ms * ms * nk]; 4];
        let at = |i: usize, i2: usize, k: usize| (i * ms + i2) * nk + k;
        // k = 0: the (u, w) dofs only, and alpha alone (beta has no k = 0
        // part, sin 0 = 0): S_0 = (L^-1 alpha)^T (L^-1 alpha)
        let factor0 = Cholesky::factor(m.block0())
            .map_err(|_| ModelError::NotPositiveDefinite { stage: K0_BLOCK })?;
        let mut z0 = load.submatrix(0, 0, 2 * n, ms).to_owned();
        solve_lower_triangular_in_place(factor0.l(), z0.as_mut(), Par::Seq);
        let s0 = product(z0.transpose(), z0.as_ref());
        crate::numeric::simd::settle();
        for i in 0..ms {
            for i2 in 0..ms {
                s_blocks[0][at(i, i2, 0)] = s0[(i, i2)];
            }
        }
        // k >= 1: LANES harmonics at a time, one per vector lane
        let nd = 3 * n;
        let ks: Vec<usize> = (1..nk).collect();
        for batch in ks.chunks(LANES) {
            let mut a = m.block_lanes(batch);
            let bad = lanes::cholesky(&mut a, nd);
            if bad[..batch.len()].iter().any(|&b| b) {
                return Err(ModelError::NotPositiveDefinite {
                    stage: HARMONIC_BLOCK,
                });
            }
            // z = L^-1 [alpha beta]; beta loads only the v dofs, the last
            // N rows: its substitution starts there (the rows above stay 0)
            let mut z = lanes::take(0);
            for c in 0..2 * ms {
                z.extend(col(&load, c).iter().map(|&v| [v; LANES]));
            }
            let (za, zb) = z.split_at_mut(nd * ms);
            lanes::forward(&a, nd, za, ms, 0);
            lanes::forward(&a, nd, zb, ms, 2 * n);
            // S = z^T z by blocks, beta's zeros above the v rows skipped:
            // alpha-alpha and beta-beta (i <= i2), alpha-beta (all)
            let pairs: Vec<(usize, usize, usize)> = (0..ms)
                .flat_map(|i| {
                    let sym = (i..ms).flat_map(move |i2| [(i, i2, 0), (ms + i, ms + i2, 2 * n)]);
                    sym.chain((0..ms).map(move |i2| (i, ms + i2, 2 * n)))
                })
                .collect();
            let dots = lanes::dots(&z, nd, &pairs);
            // the lanes are consecutive harmonics: consecutive entries of
            // an s-block's run over k
            let (k0, m) = (batch[0], batch.len());
            for (&(c1, c2, _), d) in pairs.iter().zip(&dots) {
                let (i, i2) = (c1 % ms, c2 % ms);
                let (to, mirror) = match (c1 < ms, c2 < ms) {
                    (true, true) => (0, 0),
                    (false, false) => (3, 3),
                    // alpha-beta, and beta-alpha its transpose
                    _ => (1, 2),
                };
                s_blocks[to][at(i, i2, k0)..at(i, i2, k0) + m].copy_from_slice(&d[..m]);
                s_blocks[mirror][at(i2, i, k0)..at(i2, i, k0) + m].copy_from_slice(&d[..m]);
            }
            batches.push(Batch {
                first: batch[0],
                count: batch.len(),
                l: a,
                z,
            });
        }
        Ok(Compliance::of_parts(
            n, harmonics, load, factor0, z0, batches, s_blocks,
        ))
    }

    /// The compliance of its parts; `s_blocks` alpha-alpha, alpha-beta,
    /// beta-alpha, beta-beta.
    fn of_parts(
        n: usize,
        harmonics: usize,
        load: Mat<f64>,
        factor0: Cholesky,
        z0: Mat<f64>,
        batches: Vec<Batch>,
        s_blocks: Vec<Vec<f64>>,
    ) -> Compliance {
        let [s_aa, s_ab, s_ba, s_bb]: [Vec<f64>; 4] = s_blocks.try_into().expect("four blocks");
        Compliance {
            terms: n,
            harmonics,
            ms: load.ncols() / 2,
            load,
            factor0,
            z0,
            batches,
            s_aa,
            s_ab,
            s_ba,
            s_bb,
        }
    }

    /// The compliance from a device's factors of the blocks (as
    /// [`Compliance::new`] computes them from the matrices, to round-off),
    /// `load` being [`load_matrix`] of its stations.
    pub fn from_factors(
        n: usize,
        harmonics: usize,
        load: Mat<f64>,
        f: &BlockFactors,
    ) -> Result<Compliance, ModelError> {
        let (nd, ms, nk) = (3 * n, load.ncols() / 2, harmonics + 1);
        // the caller checked `usable` (its finiteness scan is not repeated)
        assert!(f.shaped(n, harmonics, ms), "block factors of another shape");
        if f.bad[0] {
            return Err(ModelError::NotPositiveDefinite { stage: K0_BLOCK });
        }
        if f.bad.iter().any(|&b| b) {
            return Err(ModelError::NotPositiveDefinite {
                stage: HARMONIC_BLOCK,
            });
        }
        let (per_l, per_z, per_s) = (lanes::tri(nd), 2 * ms * nd, 4 * ms * ms);
        let factor0 = Cholesky::from_lower(Mat::from_fn(2 * n, 2 * n, |i, j| {
            if j <= i { f.l[lanes::tri(i) + j] } else { 0.0 }
        }));
        let z0 = Mat::from_fn(2 * n, ms, |i, c| f.z[c * nd + i]);
        let mut s_blocks = vec![vec![0.0; ms * ms * nk]; 4];
        let at = |i: usize, i2: usize, k: usize| (i * ms + i2) * nk + k;
        for k in 0..nk {
            let s = &f.s[k * per_s..(k + 1) * per_s];
            for i in 0..ms {
                for i2 in 0..ms {
                    s_blocks[0][at(i, i2, k)] = s[i * 2 * ms + i2];
                    if k > 0 {
                        s_blocks[1][at(i, i2, k)] = s[i * 2 * ms + ms + i2];
                        s_blocks[2][at(i, i2, k)] = s[(ms + i) * 2 * ms + i2];
                        s_blocks[3][at(i, i2, k)] = s[(ms + i) * 2 * ms + ms + i2];
                    }
                }
            }
        }
        // the lanes past a batch's end as the CPU leaves them: identity
        // factors and the loads themselves; each lane's run copied whole
        let ks: Vec<usize> = (1..nk).collect();
        let batches = ks
            .chunks(LANES)
            .map(|batch| {
                let (mut l, mut z) = (lanes::take(per_l), lanes::take(per_z));
                for (ln, &k) in batch.iter().enumerate() {
                    let fl = &f.l[k * per_l..(k + 1) * per_l];
                    let fz = &f.z[k * per_z..(k + 1) * per_z];
                    l.iter_mut().zip(fl).for_each(|(d, &v)| d[ln] = v);
                    z.iter_mut().zip(fz).for_each(|(d, &v)| d[ln] = v);
                }
                for ln in batch.len()..LANES {
                    for i in 0..nd {
                        for j in 0..=i {
                            l[lanes::tri(i) + j][ln] = f64::from(u8::from(i == j));
                        }
                    }
                    for c in 0..2 * ms {
                        let column = col(&load, c);
                        let run = &mut z[c * nd..(c + 1) * nd];
                        run.iter_mut().zip(column).for_each(|(d, &v)| d[ln] = v);
                    }
                }
                Batch {
                    first: batch[0],
                    count: batch.len(),
                    l,
                    z,
                }
            })
            .collect();
        Ok(Compliance::of_parts(
            n, harmonics, load, factor0, z0, batches, s_blocks,
        ))
    }

    /// theta factors of a set of angles as a (2 (K+1)) x m matrix, rows
    /// `cos(theta) cos(k theta)` (k = 0..=K) then `sin(theta) sin(k theta)`.
    pub fn theta_matrix(&self, tf: &[&(Vec<f64>, Vec<f64>)]) -> Mat<f64> {
        let nk = self.harmonics + 1;
        Mat::from_fn(2 * nk, tf.len(), |r, j| {
            if r < nk { tf[j].0[r] } else { tf[j].1[r - nk] }
        })
    }

    /// C over the cells of `ns` s-stations (1..=ns) and `nt` uniform angles
    /// `theta_j = (j + 1/2) dtheta`, i-major. An entry is
    /// `sum_k t_m^T D_ii2,k t_n` with the theta factors `t` of
    /// [`theta_factors`]; on a uniform grid the products `cos(k theta_m)
    /// cos(k theta_n)` etc. are half sums of `cos(k d dtheta)` and
    /// `sin(k d dtheta)` at `d = m - n` and `m + n + 1`, so each station
    /// pair needs the four harmonic sums at 2 nt values of d (one matrix
    /// product for all pairs), not a product over all angle pairs: 5x fewer
    /// operations than `t^T D t` per pair.
    pub fn cells(&self, ns: usize, nt: usize, dtheta: f64) -> Mat<f64> {
        let mut c = Mat::<f64>::zeros(ns * nt, ns * nt);
        self.cells_into(ns, nt, dtheta, &mut c);
        c
    }

    /// [`Compliance::cells`] written into `c` (ns nt x ns nt), every entry
    /// overwritten: a recycled buffer needs no clearing.
    pub(crate) fn cells_into(&self, ns: usize, nt: usize, dtheta: f64, c: &mut Mat<f64>) {
        assert_eq!(
            (c.nrows(), c.ncols()),
            (ns * nt, ns * nt),
            "cell matrix shape"
        );
        let nk = self.harmonics + 1;
        let nd = 2 * nt;
        let trig: Vec<(Vec<f64>, Vec<f64>)> = (0..nd)
            .map(|d| crate::model::basis::harmonic_trig(d as f64 * dtheta, nk))
            .collect();
        let tcos = by_columns(nd, nk, |k, c| {
            c.iter_mut().zip(&trig).for_each(|(v, t)| *v = t.0[k])
        });
        let tsin = by_columns(nd, nk, |k, c| {
            c.iter_mut().zip(&trig).for_each(|(v, t)| *v = t.1[k])
        });
        // the station pairs i <= i2, with their s-blocks as columns:
        // (aa, bb) against cos, (ab, ba) against sin
        let pairs: Vec<(usize, usize)> = (1..=ns)
            .flat_map(|i| (i..=ns).map(move |i2| (i, i2)))
            .collect();
        let at = |i: usize, i2: usize| (i * self.ms + i2) * nk;
        let coef = |a: &[f64], b: &[f64]| {
            by_columns(nk, 2 * pairs.len(), |c, out| {
                let (i, i2) = pairs[c / 2];
                out.copy_from_slice(&[a, b][c % 2][at(i, i2)..at(i, i2) + nk]);
            })
        };
        let mut rc = Mat::<f64>::zeros(nd, 2 * pairs.len());
        let mut rs = Mat::<f64>::zeros(nd, 2 * pairs.len());
        matmul(
            &mut rc,
            Accum::Replace,
            &tcos,
            coef(&self.s_aa, &self.s_bb),
            0.5,
            Par::Seq,
        );
        matmul(
            &mut rs,
            Accum::Replace,
            &tsin,
            coef(&self.s_ab, &self.s_ba),
            0.5,
            Par::Seq,
        );
        crate::numeric::simd::settle();
        let (c1, s1): (Vec<f64>, Vec<f64>) = (0..nt)
            .map(|j| {
                let (s, c) = ((j as f64 + 0.5) * dtheta).sin_cos();
                (c, s)
            })
            .unzip();
        let mut b = Mat::<f64>::zeros(nt, nt);
        // the d = m - n parts of one pair, buffers kept across the pairs
        let mut ext_bufs: [Vec<f64>; 4] = Default::default();
        for (p, &(i, i2)) in pairs.iter().enumerate() {
            let (aa, bb) = (col(&rc, 2 * p), col(&rc, 2 * p + 1));
            let (ab, ba) = (col(&rs, 2 * p), col(&rs, 2 * p + 1));
            // the d = m - n parts over -(nt - 1)..nt, index d + nt - 1: cos
            // sums even in d, sin sums odd (sin(k (n - m) dtheta) = -sin(k d dtheta))
            let ext = |out: &mut Vec<f64>, x: &[f64], odd: bool| {
                out.clear();
                out.extend((0..2 * nt - 1).map(|e| {
                    let d = e as isize - (nt as isize - 1);
                    let v = x[d.unsigned_abs()];
                    if odd && d < 0 { -v } else { v }
                }));
            };
            let [aa_d, bb_d, ab_d, ba_d] = &mut ext_bufs;
            ext(aa_d, aa, false);
            ext(bb_d, bb, false);
            ext(ab_d, ab, true);
            ext(ba_d, ba, true);
            for n in 0..nt {
                let out = col_mut(&mut b, n);
                // for m = 0..nt: d = m - n from index nt - 1 - n, m + n + 1 from n + 1
                let (o, h) = (nt - 1 - n, n + 1);
                let (cn, sn) = (c1[n], s1[n]);
                let parts = aa_d[o..o + nt]
                    .iter()
                    .zip(&bb_d[o..o + nt])
                    .zip(ab_d[o..o + nt].iter().zip(&ba_d[o..o + nt]))
                    .zip(aa[h..h + nt].iter().zip(&bb[h..h + nt]))
                    .zip(ab[h..h + nt].iter().zip(&ba[h..h + nt]));
                for ((v, (&cm, &sm)), ((((ad, bd), (abd, bad)), (ah, bh)), (abh, bah))) in
                    out.iter_mut().zip(c1.iter().zip(&s1)).zip(parts)
                {
                    *v = cm * (cn * (ad + ah) + sn * (abh - abd))
                        + sm * (sn * (bd - bh) + cn * (bah + bad));
                }
            }
            // the pairs i <= i2 and their mirror images cover every block
            let (r0, c0) = ((i - 1) * nt, (i2 - 1) * nt);
            c.submatrix_mut(r0, c0, nt, nt).copy_from(&b);
            if i2 != i {
                c.submatrix_mut(c0, r0, nt, nt).copy_from(b.transpose());
            }
        }
    }

    /// The compliance block between the angles of `left` at s-station i and
    /// the angles of `right` at station i2: `left^T D_ii2 right`, one matrix
    /// product (theta matrices from [`Compliance::theta_matrix`]), at any
    /// angles: the direct form of what [`Compliance::cells`] computes on a
    /// uniform grid (and the tests' reference for it).
    pub fn block(&self, i: usize, i2: usize, left: &Mat<f64>, right: &Mat<f64>) -> Mat<f64> {
        let nk = self.harmonics + 1;
        let at = (i * self.ms + i2) * nk;
        let (aa, ab) = (&self.s_aa[at..at + nk], &self.s_ab[at..at + nk]);
        let (ba, bb) = (&self.s_ba[at..at + nk], &self.s_bb[at..at + nk]);
        let mut e = Mat::<f64>::zeros(2 * nk, right.ncols());
        for j in 0..right.ncols() {
            let (tc, ts) = col(right, j).split_at(nk);
            let out = col_mut(&mut e, j);
            let (oc, os) = out.split_at_mut(nk);
            for k in 0..nk {
                oc[k] = aa[k] * tc[k] + ab[k] * ts[k];
                os[k] = ba[k] * tc[k] + bb[k] * ts[k];
            }
        }
        let out = product(left.transpose(), e.as_ref());
        crate::numeric::simd::settle();
        out
    }

    /// Accumulate `D_ii2 y` into `out`: the s-block between stations i and
    /// i2 applied to a vector of theta amplitudes `y` (2 (K+1): the cos rows
    /// then the sin rows, as a column of [`Compliance::theta_matrix`] times
    /// forces). The displacement a set of forces causes at one station costs
    /// O(K) per station pair this way, against a block product in
    /// [`Compliance::block`].
    pub(crate) fn apply(&self, i: usize, i2: usize, y: &[f64], out: &mut [f64]) {
        let nk = self.harmonics + 1;
        let at = (i * self.ms + i2) * nk;
        let (aa, ab) = (&self.s_aa[at..at + nk], &self.s_ab[at..at + nk]);
        let (ba, bb) = (&self.s_ba[at..at + nk], &self.s_bb[at..at + nk]);
        let (yc, ys) = y.split_at(nk);
        let (oc, os) = out.split_at_mut(nk);
        for k in 0..nk {
            oc[k] += aa[k] * yc[k] + ab[k] * ys[k];
            os[k] += ba[k] * yc[k] + bb[k] * ys[k];
        }
    }

    /// `K_k^-1 r_k` for every harmonic k, `r` holding 3N entries per
    /// harmonic (k = 0 reads and writes its first 2N, the rest stay 0).
    pub fn solve_blocks(&self, r: &[f64]) -> Vec<f64> {
        let (n, nd) = (self.terms, 3 * self.terms);
        let mut out = vec![0.0; r.len()];
        let mut x0 = Mat::from_fn(2 * n, 1, |i, _| r[i]);
        self.factor0.solve_in_place(x0.as_mut());
        out[..2 * n].copy_from_slice(col(&x0, 0));
        for b in &self.batches {
            let mut y: Vec<Lane> = (0..nd).map(|i| b.lanes(|k| r[nd * k + i])).collect();
            lanes::forward(&b.l, nd, &mut y, 1, 0);
            lanes::back(&b.l, nd, &mut y);
            for l in 0..b.count {
                let k = b.first + l;
                for (o, v) in out[nd * k..nd * (k + 1)].iter_mut().zip(&y) {
                    *o = v[l];
                }
            }
        }
        out
    }

    /// Carcass coefficients of every harmonic k under upward forces
    /// `(i, j, F)` at s-station i and theta-station j (factors `tf`):
    /// `x_k = -K_k^-1 G_k F` (3N each; for k = 0 the v part is zero).
    pub fn coefficients(
        &self,
        forces: &[(usize, usize, f64)],
        tf: &[(Vec<f64>, Vec<f64>)],
    ) -> Vec<Vec<f64>> {
        let (ms, nk) = (self.ms, self.harmonics + 1);
        // the forces' theta sums at each station (row c of [alpha beta]),
        // every harmonic in one pass over the forces: `w[c * nk + k]`, each
        // force adding to two contiguous runs over k (a cell off the contact
        // adds exact zeros: skipped)
        let mut w = vec![0.0; 2 * ms * nk];
        for &(i, j, f) in forces.iter().filter(|c| c.2 != 0.0) {
            let (tc, ts) = &tf[j];
            for (c, t) in [(i, tc), (ms + i, ts)] {
                for (v, &x) in w[c * nk..(c + 1) * nk].iter_mut().zip(t) {
                    *v += f * x;
                }
            }
        }
        // L^-1 G w from the stored L^-1 G, then one back substitution:
        // no solve of the load afresh; -K^-1 G F, padded to 3N (k = 0 has
        // no v rows)
        let nd = 3 * self.terms;
        let mut y0 = vec![0.0; self.z0.nrows()];
        for c in 0..self.z0.ncols() {
            let wc = w[c * nk];
            for (yr, &zr) in y0.iter_mut().zip(col(&self.z0, c)) {
                *yr += zr * wc;
            }
        }
        self.factor0.back_substitute(&mut y0);
        y0.iter_mut().for_each(|v| *v = -*v);
        y0.resize(nd, 0.0);
        let mut out = vec![y0];
        for b in &self.batches {
            let mut y = vec![[0.0; LANES]; nd];
            for c in 0..2 * ms {
                let wc = b.lanes(|k| w[c * nk + k]);
                for (yr, zr) in y.iter_mut().zip(&b.z[c * nd..(c + 1) * nd]) {
                    for l in 0..LANES {
                        yr[l] += zr[l] * wc[l];
                    }
                }
            }
            lanes::back(&b.l, nd, &mut y);
            out.extend((0..b.count).map(|l| y.iter().map(|v| -v[l]).collect()));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Factors of N = 2 terms, K = 1 and one station, every slot its size.
    fn sized() -> BlockFactors {
        let (n, nk, ms) = (2, 2, 1);
        BlockFactors {
            l: vec![0.5; nk * lanes::tri(3 * n)],
            z: vec![0.5; nk * 6 * n * ms],
            s: vec![0.5; nk * 4 * ms * ms],
            bad: vec![false; nk],
            cells: vec![0.5; 4],
            contact: None,
        }
    }

    /// A device's factors are used only when every slot has its size, and
    /// non-finite values only when a pivot flag says why.
    #[test]
    fn factors_of_another_shape_or_not_finite_are_not_usable() {
        assert!(sized().usable(2, 1, 1, 2, false));
        assert!(
            !sized().usable(3, 1, 1, 2, false)
                && !sized().usable(2, 2, 1, 2, false)
                && !sized().usable(2, 1, 2, 2, false)
                && !sized().usable(2, 1, 1, 1, false)
                && !sized().usable(2, 1, 1, 0, false)
        );
        for slot in 0..5 {
            let mut f = sized();
            match slot {
                0 => _ = f.l.pop(),
                1 => _ = f.z.pop(),
                2 => _ = f.s.pop(),
                3 => _ = f.cells.pop(),
                _ => _ = f.bad.pop(),
            }
            assert!(!f.usable(2, 1, 1, 2, false), "slot {slot} one short");
        }
        for slot in 0..2 {
            let mut f = sized();
            match slot {
                0 => f.s[3] = f64::NAN,
                _ => f.cells[3] = f64::INFINITY,
            }
            assert!(!f.usable(2, 1, 1, 2, false));
            f.bad[1] = true;
            assert!(
                f.usable(2, 1, 1, 2, false),
                "a flagged pivot explains the NaN"
            );
        }
        let c = sized().cell_matrix().unwrap();
        assert_eq!((c.nrows(), c.ncols()), (2, 2));
        let mut none = sized();
        none.cells.clear();
        assert!(none.cell_matrix().is_none() && none.usable(2, 1, 1, 0, false));
        // a contact solved on two cells instead of the cells coming back
        let solved = |forces: Vec<f64>| super::Solved {
            cf: vec![0.5; forces.len()],
            forces,
            stiffness: 1.0,
            iterations: 2,
        };
        let mut k = none;
        assert!(!k.usable(2, 1, 1, 2, true), "no contact");
        k.contact = Some((solved(vec![0.5; 2]), super::SetEnd::Settled));
        assert!(k.usable(2, 1, 1, 2, true) && !k.usable(2, 1, 1, 2, false));
        assert!(!k.usable(2, 1, 1, 3, true), "forces of another grid");
        k.contact = Some((solved(vec![0.5, f64::NAN]), super::SetEnd::Settled));
        assert!(!k.usable(2, 1, 1, 2, true), "not finite");
        let mut both = sized();
        both.contact = Some((solved(vec![0.5; 2]), super::SetEnd::Settled));
        assert!(!both.usable(2, 1, 1, 2, true), "cells back as well");
    }
}
