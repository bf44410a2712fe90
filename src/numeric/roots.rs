//! Scalar root bracketing shared by the netting shape (shooting for rho_m)
//! and the seed contact (the patch half-angle): regula falsi with the
//! Illinois modification, superlinear and never leaving its bracket.

/// A root of `f` in a bracket `[a, b]` with `f(a) > 0 > f(b)`. `f` returns
/// the value and a payload kept for the root; the search stops when
/// `|f| <= tol` or the bracket is narrower than `width`. Returns the root,
/// its payload and the number of evaluations, or `None` after `max_iter`.
pub(crate) fn illinois<T, E>(
    mut f: impl FnMut(f64) -> Result<(f64, T), E>,
    (mut a, mut fa): (f64, f64),
    (mut b, mut fb): (f64, f64),
    tol: f64,
    width: f64,
    max_iter: usize,
) -> Result<Option<(f64, T, usize)>, E> {
    debug_assert!(fa > 0.0 && fb < 0.0, "the bracket must change sign");
    let mut side = 0;
    for it in 1..=max_iter {
        let x = (a * fb - b * fa) / (fb - fa);
        let (fx, payload) = f(x)?;
        if fx.abs() <= tol || (b - a).abs() < width {
            return Ok(Some((x, payload, it)));
        }
        // halve the stale end's value when the same end moves twice
        if fx > 0.0 {
            (a, fa) = (x, fx);
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        } else {
            (b, fb) = (x, fx);
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        }
    }
    Ok(None)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_a_root_superlinearly() {
        let mut calls = 0;
        let r = illinois(
            |x: f64| {
                calls += 1;
                Ok::<_, ()>((2.0 - x * x, ()))
            },
            (0.0, 2.0),
            (2.0, -2.0),
            1e-14,
            0.0,
            100,
        )
        .unwrap()
        .unwrap();
        assert!((r.0 - 2f64.sqrt()).abs() < 1e-13);
        assert!(calls < 15, "{calls}");
    }
}
