//! `?gesv`: `A X = B` by LU factorisation with partial pivoting, as plain loops (an
//! unblocked right-looking elimination), so that the factors, the pivot sequence and the
//! singular case are exactly LAPACK's: `A = P L U` with `L` unit lower triangular below
//! the diagonal of `A` and `U` on and above it, `IPIV(i) = j` when row `i` was swapped
//! with row `j` at step `i`.

use faer::reborrow::ReborrowMut;
use faer::MatMut;

use crate::args::{dim, lead, mat_mut, Outcome, Stop};
use crate::real::Real;

/// Factors `A` in place; `Err(k)`: `U(k, k)` (1-based) is the first exactly zero pivot,
/// and the factorisation was still completed.
fn factor<T: Real>(mut a: MatMut<'_, T>, pivots: &mut [i32]) -> Result<(), i32> {
    let n = a.nrows();
    let mut singular = None;
    for j in 0..n {
        // The first entry of largest magnitude on or below the diagonal.
        let mut p = j;
        for i in j + 1..n {
            if a[(i, j)].magnitude() > a[(p, j)].magnitude() {
                p = i;
            }
        }
        pivots[j] = p as i32 + 1;
        let pivot = a[(p, j)];
        if pivot != T::ZERO {
            if p != j {
                for c in 0..n {
                    let t = a[(j, c)];
                    a[(j, c)] = a[(p, c)];
                    a[(p, c)] = t;
                }
            }
            for i in j + 1..n {
                a[(i, j)] /= pivot;
            }
        } else if singular.is_none() {
            singular = Some(j as i32 + 1);
        }
        for c in j + 1..n {
            let t = a[(j, c)];
            if t != T::ZERO {
                for i in j + 1..n {
                    let l = a[(i, j)];
                    a[(i, c)] -= l * t;
                }
            }
        }
    }
    singular.map_or(Ok(()), Err)
}

/// `B := A⁻¹ B` with `A`'s factors and pivots from [`factor`].
fn solve<T: Real>(lu: MatMut<'_, T>, pivots: &[i32], mut b: MatMut<'_, T>) {
    let n = lu.nrows();
    for (i, &p) in pivots.iter().enumerate() {
        let p = p as usize - 1;
        if p != i {
            for c in 0..b.ncols() {
                let t = b[(i, c)];
                b[(i, c)] = b[(p, c)];
                b[(p, c)] = t;
            }
        }
    }
    for c in 0..b.ncols() {
        for j in 0..n {
            let t = b[(j, c)];
            for i in j + 1..n {
                b[(i, c)] -= t * lu[(i, j)];
            }
        }
        for j in (0..n).rev() {
            let t = b[(j, c)] / lu[(j, j)];
            b[(j, c)] = t;
            for i in 0..j {
                b[(i, c)] -= t * lu[(i, j)];
            }
        }
    }
}

/// Solves `A X = B` for the `n × nrhs` matrix `B` in place, leaving `A`'s LU factors in
/// `A` and the pivots in `IPIV` (`n` entries). `INFO = k > 0`: `U(k, k)` is exactly zero;
/// the factors are complete but `B` is unchanged.
///
/// # Safety
/// `A`, `IPIV` and `B` hold the elements their dimensions address and do not overlap.
#[allow(clippy::too_many_arguments)]
pub(crate) unsafe fn gesv<T: Real>(
    n: i32,
    nrhs: i32,
    a: *mut T,
    lda: i32,
    ipiv: *mut i32,
    b: *mut T,
    ldb: i32,
) -> Outcome {
    let n = dim(n, 1)?;
    let nrhs = dim(nrhs, 2)?;
    let lda = lead(lda, n, 4)?;
    let ldb = lead(ldb, n, 7)?;
    if n == 0 {
        return Ok(());
    }
    // SAFETY: the caller's contract.
    let (mut a, pivots) = unsafe {
        (
            mat_mut(a, n, n, lda),
            core::slice::from_raw_parts_mut(ipiv, n),
        )
    };
    factor(a.rb_mut(), pivots).map_err(Stop::Numerical)?;
    if nrhs > 0 {
        // SAFETY: the caller's contract.
        let b = unsafe { mat_mut(b, n, nrhs, ldb) };
        solve(a, pivots, b);
    }
    Ok(())
}
