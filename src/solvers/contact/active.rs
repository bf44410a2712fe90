//! The unilateral active-set iteration on a fixed cell compliance, dense
//! and plain (docs/model.md §8.4): what a device solves
//! (`shaders/contact.wgsl`), and its reference.

use crate::numeric::solve::Cholesky;
use faer::Mat;

/// C f, one faer product over all columns. (A sum over the active columns
/// alone, in scalar code, ran 1.5x more instructions than faer's vector
/// kernel over all of them.)
pub(crate) fn mat_vec(c: &Mat<f64>, f: &[f64]) -> Vec<f64> {
    let fv = faer::ColRef::from_slice(f);
    let mut out = faer::Col::<f64>::zeros(c.nrows());
    faer::linalg::matmul::matmul(&mut out, faer::Accum::Replace, c, fv, 1.0, faer::Par::Seq);
    crate::numeric::simd::settle();
    out.iter().copied().collect()
}

/// The forces of an active-set solve on a grid, `C F` and dF/dH, with the
/// iterations it took (the CPU's [`super::solve_system`], a
/// device's [`active_set`] twin).
#[derive(Clone, Debug)]
pub struct Solved {
    pub forces: Vec<f64>,
    pub cf: Vec<f64>,
    pub stiffness: f64,
    pub iterations: usize,
}

/// How an [`active_set`] solve ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SetEnd {
    Settled,
    /// Not settled within the iterations allowed.
    Unsettled,
    /// A pivot of `K_t^-1 + C` over the set was not > 0.
    NotPositiveDefinite,
}

/// The unilateral active-set iteration of [`super::solve_system`] on a cell
/// compliance `c` (np x np), intrusions `hx` and inverse springs `inv_k`,
/// dense and plain: each set's matrix in cell order, factored afresh. What
/// `shaders/contact.wgsl` computes, and its reference: the same sets and,
/// to round-off, the same forces as [`super::solve_system`].
pub fn active_set(c: &Mat<f64>, hx: &[f64], inv_k: &[f64], max_iter: usize) -> (Solved, SetEnd) {
    let np = hx.len();
    let mut active: Vec<usize> = (0..np).filter(|&p| hx[p] > 0.0).collect();
    let mut iterations = 0;
    loop {
        iterations += 1;
        let m = active.len();
        let a = Mat::from_fn(m, m, |r, q| {
            c[(active[r], active[q])] + if r == q { inv_k[active[r]] } else { 0.0 }
        });
        let Ok(factor) = Cholesky::factor(a) else {
            let zero = vec![0.0; np];
            let solved = Solved {
                forces: zero.clone(),
                cf: zero,
                stiffness: 0.0,
                iterations,
            };
            return (solved, SetEnd::NotPositiveDefinite);
        };
        let mut x = Mat::from_fn(m, 1, |r, _| hx[active[r]]);
        factor.solve_in_place(x.as_mut());
        let mut f = vec![0.0; np];
        for (r, &p) in active.iter().enumerate() {
            f[p] = x[(r, 0)];
        }
        let cf = mat_vec(c, &f);
        let next: Vec<usize> = (0..np).filter(|&p| hx[p] - cf[p] > 0.0).collect();
        let settled = next == active || m == 0;
        if settled || iterations >= max_iter {
            let stiffness = if settled && m > 0 {
                let mut ones = Mat::from_fn(m, 1, |_, _| 1.0);
                factor.solve_in_place(ones.as_mut());
                ones.col(0).iter().sum()
            } else {
                0.0
            };
            let solved = Solved {
                forces: f,
                cf,
                stiffness,
                iterations,
            };
            let end = if settled {
                SetEnd::Settled
            } else {
                SetEnd::Unsettled
            };
            return (solved, end);
        }
        active = next;
    }
}
