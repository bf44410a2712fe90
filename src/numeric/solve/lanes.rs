//! Many small SPD systems at once, one per SIMD lane: the harmonic blocks
//! of the compliance (docs/model.md §8.3), 32 matrices of 48 x 48 per design at the
//! defaults, factored and solved `LANES` harmonics at a time.
//!
//! A matrix per lane means every operation of the textbook (unblocked)
//! Cholesky and substitution is a vector operation across the lanes, with
//! no shuffles, no remainder loops and no dispatch per call: at these sizes
//! faer's blocked kernels for one matrix spent most of their time in setup
//! (docs/performance.md). The loops are plain Rust over `[f64; LANES]`,
//! which the compiler turns into vector instructions; each public kernel
//! ([`cholesky`], [`forward`], [`back`], [`dots`]) is also compiled for
//! AVX-512 and AVX2 and runs the best the CPU has (`dispatched!`). There is
//! no fused multiply-add (Rust never contracts `a * b + c` on its own), so
//! the AVX-512, AVX2 and baseline builds of a kernel round alike.
//!
//! Storage: a matrix is packed by rows, lower triangle only, entry (i, j) at
//! `tri(i) + j` (j <= i); a block of right-hand sides is column-major.

/// Matrices per batch.
pub(crate) const LANES: usize = 8;

/// One entry of every lane's matrix.
pub(crate) type Lane = [f64; LANES];

/// Start of row i of a packed lower triangle.
#[inline(always)]
pub(crate) fn tri(i: usize) -> usize {
    i * (i + 1) / 2
}

/// `pub fn $name(args) -> ret`: the lanes' kernel `$body` (an
/// `#[inline(always)]` fn), compiled for AVX-512 and for AVX2 besides the
/// baseline, the best one the CPU has chosen at each call.
macro_rules! dispatched {
    ($(#[$doc:meta])* fn $name:ident($($arg:ident: $ty:ty),*) -> $ret:ty = $body:ident, check $check:expr) => {
        $(#[$doc])*
        pub fn $name($($arg: $ty),*) -> $ret {
            assert!($check, concat!(stringify!($name), ": slices too short"));
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx512f")]
                unsafe fn avx512($($arg: $ty),*) -> $ret {
                    $body($($arg),*)
                }
                #[target_feature(enable = "avx2")]
                unsafe fn avx2($($arg: $ty),*) -> $ret {
                    $body($($arg),*)
                }
                if std::arch::is_x86_feature_detected!("avx512f") {
                    // SAFETY: the CPU has AVX-512F (checked on this line)
                    return unsafe { avx512($($arg),*) };
                }
                if std::arch::is_x86_feature_detected!("avx2") {
                    // SAFETY: the CPU has AVX2 (checked on this line)
                    return unsafe { avx2($($arg),*) };
                }
            }
            $body($($arg),*)
        }
    };
}

dispatched! {
    /// Column j, rows `rows` (all >= j), of a packed lower triangle set to
    /// `sum_t f[t] src[t][i]` in every lane (one to three terms, summed left
    /// to right): the harmonic blocks from their powers of k
    /// ([`crate::model::energy::HarmonicMatrices::block_lanes`]).
    fn set_column(
        out: &mut [Lane],
        j: usize,
        rows: std::ops::Range<usize>,
        f: &[Lane],
        src: &[&[f64]]
    ) -> () = set_column_in,
    check rows.start >= j && tri(rows.end) <= out.len() && src.iter().all(|x| x.len() >= rows.end)
}

#[inline(always)]
fn set_column_in(
    out: &mut [Lane],
    j: usize,
    rows: std::ops::Range<usize>,
    f: &[Lane],
    src: &[&[f64]],
) {
    match (f, src) {
        ([fa], [x]) => {
            for i in rows {
                let v = &mut out[tri(i) + j];
                for l in 0..LANES {
                    v[l] = fa[l] * x[i];
                }
            }
        }
        ([fa, fb], [x, y]) => {
            for i in rows {
                let v = &mut out[tri(i) + j];
                for l in 0..LANES {
                    v[l] = fa[l] * x[i] + fb[l] * y[i];
                }
            }
        }
        ([fa, fb, fc], [x, y, z]) => {
            for i in rows {
                let v = &mut out[tri(i) + j];
                for l in 0..LANES {
                    v[l] = fa[l] * x[i] + fb[l] * y[i] + fc[l] * z[i];
                }
            }
        }
        _ => unreachable!("one to three terms, as many factors as sources"),
    }
}

thread_local! {
    /// Lane buffers of finished batches, for the next ones on this thread.
    static SPARE: std::cell::RefCell<Vec<Vec<Lane>>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// A buffer of `len` lanes whose contents are unspecified (an earlier
/// batch's, or zeros): for a caller that overwrites every entry. A fresh
/// buffer per batch was zeroed and brought into the cache anew (1.3 % of a
/// sweep for the harmonic blocks alone).
pub fn take(len: usize) -> Vec<Lane> {
    let mut v = SPARE.with_borrow_mut(Vec::pop).unwrap_or_default();
    if v.len() > len {
        v.truncate(len);
    } else {
        v.resize(len, [0.0; LANES]);
    }
    v
}

/// Hand a buffer back for [`take`] (a few are kept per thread).
pub fn give(v: Vec<Lane>) {
    SPARE.with_borrow_mut(|spare| {
        if spare.len() < 16 {
            spare.push(v);
        }
    });
}

/// The lanes' `x - a b`.
#[inline(always)]
fn sub_mul(x: &mut Lane, a: &Lane, b: &Lane) {
    for l in 0..LANES {
        x[l] -= a[l] * b[l];
    }
}

dispatched! {
    /// `L L^T = A` for every lane, in place on the packed lower triangle of
    /// order n. Returns the lanes whose matrix is not positive definite (a
    /// pivot not > 0); their L is meaningless, the other lanes are unaffected.
    fn cholesky(a: &mut [Lane], n: usize) -> [bool; LANES] = cholesky_in,
    check a.len() >= tri(n)
}

/// Column by column (Cholesky-Crout): `L_jj = sqrt(A_jj - sum_p L_jp^2)`,
/// `L_ij = (A_ij - sum_p L_ip L_jp) / L_jj`, each sum over p < j running
/// along two contiguous packed rows. Four rows i at a time share the loads
/// of row j and give four independent chains of additions.
#[inline(always)]
fn cholesky_in(a: &mut [Lane], n: usize) -> [bool; LANES] {
    let mut bad = [false; LANES];
    for j in 0..n {
        let rj = tri(j);
        // the diagonal, in four partial sums (one chain would wait on
        // each addition)
        let mut acc = [[0.0; LANES]; 4];
        for (p, x) in a[rj..rj + j].iter().enumerate() {
            let s = &mut acc[p % 4];
            for l in 0..LANES {
                s[l] += x[l] * x[l];
            }
        }
        let mut d = a[rj + j];
        let mut inv = [0.0; LANES];
        for l in 0..LANES {
            d[l] -= (acc[0][l] + acc[1][l]) + (acc[2][l] + acc[3][l]);
            // not > 0, NaN included; a failed lane goes on with a harmless
            // pivot
            let ok = d[l] > 0.0;
            bad[l] |= !ok;
            let v = if ok { d[l] } else { 1.0 };
            d[l] = v.sqrt();
            inv[l] = 1.0 / d[l];
        }
        a[rj + j] = d;
        let mut i = j + 1;
        while i + 4 <= n {
            // row j, and rows i..i + 4 (consecutive in the packing)
            let (head, tail) = a.split_at_mut(tri(i));
            let yj = &head[rj..rj + j];
            let (r0, rest) = tail.split_at_mut(i + 1);
            let (r1, rest) = rest.split_at_mut(i + 2);
            let (r2, r3) = rest.split_at_mut(i + 3);
            let mut s = [r0[j], r1[j], r2[j], r3[j]];
            let rows = r0[..j]
                .iter()
                .zip(&r1[..j])
                .zip(r2[..j].iter().zip(&r3[..j]));
            for (y, ((x0, x1), (x2, x3))) in yj.iter().zip(rows) {
                sub_mul(&mut s[0], x0, y);
                sub_mul(&mut s[1], x1, y);
                sub_mul(&mut s[2], x2, y);
                sub_mul(&mut s[3], x3, y);
            }
            for (q, row) in [r0, r1, r2, r3].into_iter().enumerate() {
                for l in 0..LANES {
                    s[q][l] *= inv[l];
                }
                row[j] = s[q];
            }
            i += 4;
        }
        for i in i..n {
            let ri = tri(i);
            let mut s = a[ri + j];
            for p in 0..j {
                let (x, y) = (a[ri + p], a[rj + p]);
                sub_mul(&mut s, &x, &y);
            }
            for l in 0..LANES {
                s[l] *= inv[l];
            }
            a[ri + j] = s;
        }
    }
    bad
}

dispatched! {
    /// `z <- L^-1 z` for every lane and each of the `cols` columns of z
    /// (column-major, n rows), L from [`cholesky`]. Each column's rows above
    /// `first` must be zero (they stay zero): the substitution starts there.
    fn forward(l: &[Lane], n: usize, z: &mut [Lane], cols: usize, first: usize) -> () = forward_in,
    check l.len() >= tri(n) && z.len() >= n * cols && first <= n
}

/// Row by row: `z_i = (z_i - sum_p L_ip z_p) / L_ii`, p from `first`,
/// three columns at a time (one load of `L_ip` serves the three, and each
/// sum runs as two independent chains of additions).
#[inline(always)]
fn forward_in(l: &[Lane], n: usize, z: &mut [Lane], cols: usize, first: usize) {
    let mut c0 = 0;
    while c0 + 3 <= cols {
        forward_cols::<3>(l, n, &mut z[c0 * n..(c0 + 3) * n], first);
        c0 += 3;
    }
    for c in c0..cols {
        forward_cols::<1>(l, n, &mut z[c * n..(c + 1) * n], first);
    }
}

#[inline(always)]
fn forward_cols<const C: usize>(l: &[Lane], n: usize, z: &mut [Lane], first: usize) {
    for i in first..n {
        let ri = tri(i);
        let mut s = [[[0.0; LANES]; 2]; C];
        let mut p = first;
        while p + 2 <= i {
            let (x0, x1) = (l[ri + p], l[ri + p + 1]);
            for (c, sc) in s.iter_mut().enumerate() {
                sub_mul(&mut sc[0], &x0, &z[c * n + p]);
                sub_mul(&mut sc[1], &x1, &z[c * n + p + 1]);
            }
            p += 2;
        }
        if p < i {
            let x = l[ri + p];
            for (c, sc) in s.iter_mut().enumerate() {
                sub_mul(&mut sc[0], &x, &z[c * n + p]);
            }
        }
        let d = l[ri + i];
        for (c, sc) in s.iter().enumerate() {
            let v = &mut z[c * n + i];
            for q in 0..LANES {
                v[q] = (v[q] + (sc[0][q] + sc[1][q])) / d[q];
            }
        }
    }
}

dispatched! {
    /// `y <- L^-T y` for every lane (one column each), L from [`cholesky`].
    fn back(l: &[Lane], n: usize, y: &mut [Lane]) -> () = back_in,
    check l.len() >= tri(n) && y.len() >= n
}

/// From the last row up: `y_i = (y_i - sum_{p > i} L_pi y_p) / L_ii`, the
/// sum in two chains. (As updates `y_p -= L_ip y_i` the loop over p has no
/// carried value, and the compiler vectorized it across p with gathers
/// instead of across the lanes: 3x slower.)
#[inline(always)]
fn back_in(l: &[Lane], n: usize, y: &mut [Lane]) {
    for i in (0..n).rev() {
        let (mut s0, mut s1) = ([0.0; LANES], [0.0; LANES]);
        let mut p = i + 1;
        while p + 2 <= n {
            sub_mul(&mut s0, &l[tri(p) + i], &y[p]);
            sub_mul(&mut s1, &l[tri(p + 1) + i], &y[p + 1]);
            p += 2;
        }
        if p < n {
            sub_mul(&mut s0, &l[tri(p) + i], &y[p]);
        }
        let d = l[tri(i) + i];
        let v = &mut y[i];
        for q in 0..LANES {
            v[q] = (v[q] + (s0[q] + s1[q])) / d[q];
        }
    }
}

dispatched! {
    /// The dot products of column pairs `(c1, c2, first)` of z (column-major,
    /// n rows) over rows `first..n`, every lane.
    fn dots(z: &[Lane], n: usize, pairs: &[(usize, usize, usize)]) -> Vec<Lane> = dots_in,
    check pairs.iter().all(|&(a, b, f)| a.max(b) * n + n <= z.len() && f <= n)
}

/// Each sum in two chains (alternate rows); a plain loop, no closure (a
/// closure was not inlined into the AVX builds).
#[inline(always)]
fn dots_in(z: &[Lane], n: usize, pairs: &[(usize, usize, usize)]) -> Vec<Lane> {
    let mut out = Vec::with_capacity(pairs.len());
    for &(c1, c2, first) in pairs {
        let (x, y) = (&z[c1 * n..c1 * n + n], &z[c2 * n..c2 * n + n]);
        let (mut s0, mut s1) = ([0.0; LANES], [0.0; LANES]);
        let mut r = first;
        while r + 2 <= n {
            for q in 0..LANES {
                s0[q] += x[r][q] * y[r][q];
                s1[q] += x[r + 1][q] * y[r + 1][q];
            }
            r += 2;
        }
        if r < n {
            for q in 0..LANES {
                s0[q] += x[r][q] * y[r][q];
            }
        }
        let mut d = [0.0; LANES];
        for q in 0..LANES {
            d[q] = s0[q] + s1[q];
        }
        out.push(d);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::Mat;

    /// Eight different SPD matrices (and one that is not) factored and
    /// solved together agree with faer's Cholesky and triangular solves of
    /// each alone, to round-off (seven right-hand sides: the three-column
    /// blocks and the remainder), and the build this CPU runs (AVX-512 or
    /// AVX2) gives the baseline build's bits.
    #[test]
    fn lanes_factor_and_solve_like_faer_one_by_one() {
        let n = 13;
        let spd = |lane: usize| {
            let b = Mat::from_fn(n, n, |i, j| {
                (((i * 7 + j * 13 + lane * 5) % 17) as f64 / 17.0 - 0.4) * (1.0 + lane as f64)
            });
            let mut a = &b * b.transpose();
            for i in 0..n {
                a[(i, i)] += 0.5 + lane as f64;
            }
            a
        };
        let mats: Vec<Mat<f64>> = (0..LANES).map(spd).collect();
        let mut packed = vec![[0.0; LANES]; tri(n)];
        for (l, m) in mats.iter().enumerate() {
            for i in 0..n {
                for j in 0..=i {
                    packed[tri(i) + j][l] = m[(i, j)];
                }
            }
        }
        let mut bad_one = packed.clone();
        bad_one[tri(5) + 5][3] = -1.0;
        assert_eq!(
            cholesky(&mut bad_one, n),
            std::array::from_fn(|l| l == 3),
            "only lane 3 fails"
        );
        // the baseline build of each kernel, for the bit comparison below
        let mut packed_base = packed.clone();
        assert_eq!(cholesky_in(&mut packed_base, n), [false; LANES]);
        assert_eq!(cholesky(&mut packed, n), [false; LANES]);
        // seven right-hand sides, zero above row `first`
        let (cols, first) = (7, 4);
        let rhs = |l: usize| {
            Mat::from_fn(n, cols, |i, c| {
                if i < first {
                    0.0
                } else {
                    (i + 2 * c + l) as f64 - 6.5
                }
            })
        };
        let rs: Vec<Mat<f64>> = (0..LANES).map(rhs).collect();
        let mut z: Vec<Lane> = (0..n * cols)
            .map(|e| std::array::from_fn(|l| rs[l][(e % n, e / n)]))
            .collect();
        let mut z_base = z.clone();
        forward_in(&packed, n, &mut z_base, cols, first);
        forward(&packed, n, &mut z, cols, first);
        let mut yb = z[..n].to_vec();
        let mut yb_base = yb.clone();
        back_in(&packed, n, &mut yb_base);
        back(&packed, n, &mut yb);
        let pairs = [(0, 1, 0), (2, 2, first), (6, 3, 2)];
        let (d, d_base) = (dots(&z, n, &pairs), dots_in(&z, n, &pairs));
        // the vector builds this CPU runs round exactly as the baseline one
        let bits = |v: &[Lane]| v.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&packed), bits(&packed_base), "cholesky");
        assert_eq!(bits(&z), bits(&z_base), "forward");
        assert_eq!(bits(&yb), bits(&yb_base), "back");
        assert_eq!(bits(&d), bits(&d_base), "dots");
        for (&(c1, c2, f), dl) in pairs.iter().zip(&d) {
            for l in 0..LANES {
                let want: f64 = (f..n).map(|r| z[c1 * n + r][l] * z[c2 * n + r][l]).sum();
                assert!(
                    (dl[l] - want).abs() <= 1e-12 * (1.0 + want.abs()),
                    "dot lane {l}"
                );
            }
        }
        for (l, m) in mats.iter().enumerate() {
            let llt = m.llt(faer::Side::Lower).unwrap();
            let lf = llt.L();
            let mut zf = rhs(l);
            faer::linalg::triangular_solve::solve_lower_triangular_in_place(
                lf,
                zf.as_mut(),
                faer::Par::Seq,
            );
            // L^-T of the first column, against faer's
            let mut yf = zf.col(0).to_owned();
            faer::linalg::triangular_solve::solve_upper_triangular_in_place(
                lf.transpose(),
                yf.as_mat_mut(),
                faer::Par::Seq,
            );
            for i in 0..n {
                let want = yf[i];
                assert!(
                    (yb[i][l] - want).abs() <= 1e-12 * (1.0 + want.abs()),
                    "back lane {l}"
                );
            }
            for i in 0..n {
                for j in 0..=i {
                    let (got, want) = (packed[tri(i) + j][l], lf[(i, j)]);
                    assert!(
                        (got - want).abs() <= 1e-13 * lf[(i, i)],
                        "L lane {l} ({i}, {j})"
                    );
                }
                for c in 0..cols {
                    let (got, want) = (z[c * n + i][l], zf[(i, c)]);
                    assert!(
                        (got - want).abs() <= 1e-12 * (1.0 + want.abs()),
                        "z lane {l}"
                    );
                }
            }
        }
    }
}
