//! The small dense symmetric positive definite systems every stage solves:
//! the harmonic blocks (3N x 3N, 48 x 48 at the defaults) and the contact
//! sets (about 110 x 110). faer's Cholesky, computed in place on a matrix
//! the caller built and hands over: `Llt::new` first copied each matrix into a
//! fresh zeroed one, which at these sizes cost a third as much as the
//! factorisation itself (docs/performance.md).

pub mod lanes;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::{cholesky_in_place, cholesky_in_place_scratch};
use faer::linalg::matmul::matmul;
use faer::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_upper_triangular_in_place,
};
use faer::{Accum, Mat, MatMut, MatRef, Par};
use std::sync::Arc;

/// Column j of an owned matrix as a slice.
pub fn col(m: &Mat<f64>, j: usize) -> &[f64] {
    m.col(j)
        .try_as_col_major()
        .expect("owned column")
        .as_slice()
}

/// Column j of an owned matrix as a mutable slice.
pub(crate) fn col_mut(m: &mut Mat<f64>, j: usize) -> &mut [f64] {
    m.col_mut(j)
        .try_as_col_major_mut()
        .expect("owned column")
        .as_slice_mut()
}

/// A `rows x cols` matrix filled one column slice at a time (`fill(j,
/// column)`): a closure per entry (`Mat::from_fn`) cost more than the
/// products that read the report's tables.
pub(crate) fn by_columns(
    rows: usize,
    cols: usize,
    mut fill: impl FnMut(usize, &mut [f64]),
) -> Mat<f64> {
    let mut m = Mat::<f64>::zeros(rows, cols);
    for j in 0..cols {
        fill(j, col_mut(&mut m, j));
    }
    m
}

/// `a b` as a new matrix (faer's kernel, sequential; the caller settles
/// the vector registers, [`crate::numeric::simd::settle`]).
pub(crate) fn product(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Mat<f64> {
    let mut out = Mat::<f64>::zeros(a.nrows(), b.ncols());
    matmul(&mut out, Accum::Replace, a, b, 1.0, Par::Seq);
    out
}

/// `a . b` in four running sums (a single one is a chain of dependent adds
/// that the compiler may not reorder, so it cannot use vector registers).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// A Cholesky factor `A = L L^T`; only L's lower triangle is meaningful.
#[derive(Clone, Debug)]
pub(crate) struct Cholesky {
    /// L is the leading `n` x `n` block: a factor extended in place after
    /// dropping rows keeps its larger buffer. Shared (a kept factor and the
    /// solve that starts from it), copied only when a shared one is extended.
    l: Arc<Mat<f64>>,
    n: usize,
}

/// The matrix handed to [`Cholesky::factor`] is not positive definite.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct NotPositiveDefinite;

impl Cholesky {
    /// Factor the symmetric matrix `a` (its lower triangle is read and
    /// overwritten by L).
    pub(crate) fn factor(mut a: Mat<f64>) -> Result<Cholesky, NotPositiveDefinite> {
        let n = a.nrows();
        let mut buf = MemBuffer::new(cholesky_in_place_scratch::<f64>(
            n,
            Par::Seq,
            Default::default(),
        ));
        let done = cholesky_in_place(
            a.as_mut(),
            Default::default(),
            Par::Seq,
            MemStack::new(&mut buf),
            Default::default(),
        );
        crate::numeric::simd::settle();
        match done {
            Ok(_) => Ok(Cholesky { l: Arc::new(a), n }),
            Err(_) => Err(NotPositiveDefinite),
        }
    }

    /// A factor computed elsewhere (a device's): `l` lower triangular with
    /// a positive diagonal.
    pub(crate) fn from_lower(l: Mat<f64>) -> Cholesky {
        let n = l.nrows();
        Cholesky { l: Arc::new(l), n }
    }

    /// The factor of `[A11 A21^T; A21 A22]` where this is the factor of a
    /// matrix whose leading `keep` x `keep` block is A11: that block of L is
    /// kept, `L21 = A21 L11^-T` and `L22 L22^T = A22 - L21 L21^T` are
    /// computed (the lower triangle of `a22` is read). Costs O(m keep^2 +
    /// m^2 keep + m^3) for m new rows, against O((keep + m)^3) afresh; the
    /// new rows are written into this factor's buffer when they fit.
    pub fn extend(
        mut self,
        keep: usize,
        a21: MatRef<'_, f64>,
        mut a22: Mat<f64>,
    ) -> Result<Cholesky, NotPositiveDefinite> {
        let m = a22.nrows();
        let n = keep + m;
        if m == 0 {
            self.n = keep;
            return Ok(self);
        }
        // X = L11^-1 A21^T = L21^T
        let mut x = a21.transpose().to_owned();
        solve_lower_triangular_in_place(self.l.submatrix(0, 0, keep, keep), x.as_mut(), Par::Seq);
        matmul(
            a22.as_mut(),
            Accum::Add,
            x.transpose(),
            x.as_ref(),
            -1.0,
            Par::Seq,
        );
        let l22 = Cholesky::factor(a22)?;
        if n > self.l.nrows() {
            let mut l = Mat::<f64>::zeros(n, n);
            l.submatrix_mut(0, 0, keep, keep)
                .copy_from(self.l.submatrix(0, 0, keep, keep));
            self.l = Arc::new(l);
        }
        let l = Arc::make_mut(&mut self.l);
        l.submatrix_mut(keep, 0, m, keep).copy_from(x.transpose());
        l.submatrix_mut(keep, keep, m, m).copy_from(l22.l());
        crate::numeric::simd::settle();
        self.n = n;
        Ok(self)
    }

    /// L (lower triangle).
    pub fn l(&self) -> MatRef<'_, f64> {
        self.l.submatrix(0, 0, self.n, self.n)
    }

    /// `rhs <- A^-1 rhs`.
    pub(crate) fn solve_in_place(&self, mut rhs: MatMut<'_, f64>) {
        solve_lower_triangular_in_place(self.l(), rhs.as_mut(), Par::Seq);
        solve_upper_triangular_in_place(self.l().transpose(), rhs, Par::Seq);
        crate::numeric::simd::settle();
    }

    /// `y <- L^-T y` for one column: dot products down L's (contiguous)
    /// columns. At these sizes faer's general triangular kernel costs more
    /// in setup than this loop in arithmetic.
    pub(crate) fn back_substitute(&self, y: &mut [f64]) {
        let l = self.l();
        for i in (0..self.n).rev() {
            let c = &col(&self.l, i)[..self.n];
            let s = dot(&c[i + 1..], &y[i + 1..]);
            y[i] = (y[i] - s) / l[(i, i)];
        }
    }

    /// `A^-1 rhs`.
    #[cfg(test)]
    fn solve(&self, rhs: &Mat<f64>) -> Mat<f64> {
        let mut x = rhs.clone();
        self.solve_in_place(x.as_mut());
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A x = b is solved to round-off, also by a factor extended from a\n    /// leading block, and an indefinite matrix is refused.
    #[test]
    fn solves_spd_and_refuses_indefinite() {
        let n = 7;
        let a = Mat::from_fn(n, n, |i, j| {
            1.0 / (1.0 + i as f64 + j as f64) + if i == j { 2.0 } else { 0.0 }
        });
        let b = Mat::from_fn(n, 2, |i, j| (i + 3 * j) as f64 - 2.5);
        let x = Cholesky::factor(a.clone()).unwrap().solve(&b);
        let r = &a * &x - &b;
        let worst = (0..n)
            .flat_map(|i| (0..2).map(move |j| (i, j)))
            .map(|(i, j)| r[(i, j)].abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-13, "residual {worst}");
        // the leading 4 x 4 block of a 5 x 5 factor, extended to the whole
        let lead = Cholesky::factor(a.submatrix(0, 0, 5, 5).to_owned()).unwrap();
        let ext = lead
            .clone()
            .extend(
                4,
                a.submatrix(4, 0, 3, 4),
                a.submatrix(4, 4, 3, 3).to_owned(),
            )
            .unwrap();
        // dropping the last row of the 5 x 5 factor leaves the 4 x 4 one
        let short = lead
            .extend(4, a.submatrix(4, 0, 0, 4), Mat::zeros(0, 0))
            .unwrap();
        let want = Cholesky::factor(a.submatrix(0, 0, 4, 4).to_owned()).unwrap();
        assert_eq!(short.l().nrows(), 4);
        assert!((short.l() - want.l()).norm_max() < 1e-14);
        let y = ext.solve(&b);
        // L L^T x = b as L^T x = L^-1 b by the column back substitution
        let mut z = b.col(1).to_owned();
        solve_lower_triangular_in_place(ext.l(), z.as_mat_mut(), Par::Seq);
        let mut zs: Vec<f64> = z.iter().copied().collect();
        ext.back_substitute(&mut zs);
        for i in 0..n {
            assert!((zs[i] - x[(i, 1)]).abs() < 1e-13 * (1.0 + x[(i, 1)].abs()));
        }
        for i in 0..n {
            for j in 0..2 {
                assert!((y[(i, j)] - x[(i, j)]).abs() < 1e-13 * (1.0 + x[(i, j)].abs()));
            }
        }
        let mut bad = a;
        bad[(3, 3)] = -1.0;
        assert_eq!(Cholesky::factor(bad).err(), Some(NotPositiveDefinite));
    }
}
