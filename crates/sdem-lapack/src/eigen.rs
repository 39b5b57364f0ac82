//! `?syevr`: eigenvalues and optionally eigenvectors of a symmetric matrix, all of them
//! or those in an index range or a value interval, on faer's self-adjoint
//! eigendecomposition (Householder tridiagonalisation, then implicit QR or divide and
//! conquer).

use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{self_adjoint_evd, self_adjoint_evd_scratch, ComputeEigenvectors};
use faer::{Mat, Par};

use crate::args::{dim, lead, mat_mut, mat_ref, Outcome, Stop, Uplo};
use crate::real::Real;

/// Which eigenvalues `?syevr` returns.
enum Range<T> {
    /// `'A'`: all.
    All,
    /// `'V'`: those in the half-open interval `(vl, vu]`.
    Interval(T, T),
    /// `'I'`: the `il`-th through the `iu`-th smallest (1-based).
    Indices(usize, usize),
}

impl<T: Real> Range<T> {
    /// `RANGE` with its bounds (`VL`, `VU`) and indices (`IL`, `IU`) for order `n`;
    /// `RANGE` itself is checked to be one of `'A'`, `'V'`, `'I'`.
    fn parse(range: u8, n: usize, (vl, vu): (T, T), (il, iu): (i32, i32)) -> Result<Self, Stop> {
        match range {
            b'A' => Ok(Range::All),
            b'V' => {
                if n > 0 && vu <= vl {
                    return Err(Stop::Argument(8));
                }
                Ok(Range::Interval(vl, vu))
            }
            _ => {
                let first = usize::try_from(il)
                    .ok()
                    .filter(|&il| il >= 1 && il <= n.max(1));
                let first = first.ok_or(Stop::Argument(9))?;
                let last = usize::try_from(iu)
                    .ok()
                    .filter(|&iu| iu >= n.min(first) && iu <= n);
                Ok(Range::Indices(first, last.ok_or(Stop::Argument(10))?))
            }
        }
    }

    /// The first selected eigenvalue's index and how many are selected, of the
    /// ascending `values`.
    fn select(&self, values: &[T]) -> (usize, usize) {
        let n = values.len();
        match *self {
            Range::All => (0, n),
            Range::Indices(il, iu) => (il - 1, iu + 1 - il),
            Range::Interval(vl, vu) => {
                let below = |bound: T| values.iter().filter(|&&v| v <= bound).count();
                let first = below(vl);
                (first, below(vu) - first)
            }
        }
    }
}

/// The eigenvalues of the symmetric matrix whose lower triangle is `lower`, ascending,
/// and with `wantz` its eigenvectors; `INFO = 1` when faer's iteration fails.
fn decompose<T: Real>(
    lower: faer::MatRef<'_, T>,
    wantz: bool,
) -> Result<(Diag<T>, Option<Mat<T>>), Stop> {
    let n = lower.nrows();
    let mut values = Diag::<T>::zeros(n);
    let mut vectors = wantz.then(|| Mat::<T>::zeros(n, n));
    let compute = if wantz {
        ComputeEigenvectors::Yes
    } else {
        ComputeEigenvectors::No
    };
    let mut scratch = MemBuffer::new(self_adjoint_evd_scratch::<T>(
        n,
        compute,
        Par::Seq,
        Default::default(),
    ));
    self_adjoint_evd(
        lower,
        values.as_mut(),
        vectors.as_mut().map(|v| v.as_mut()),
        Par::Seq,
        MemStack::new(&mut scratch),
        Default::default(),
    )
    .map_err(|_| Stop::Numerical(1))?;
    Ok((values, vectors))
}

/// LAPACK's minimum `LWORK` and `LIWORK` for `?syevr` of order `n`, which a workspace
/// query reports (the routines allocate their own scratch, so the minimum is optimal).
fn workspace(n: usize) -> (usize, usize) {
    ((26 * n).max(1), (10 * n).max(1))
}

/// The `?syevr` contract: `M` eigenvalues in ascending order in `W`, their orthonormal
/// eigenvectors in the first `M` columns of `Z` when `jobz = 'V'`, and for the whole
/// spectrum the support of each (`ISUPPZ(2i−1)`, `ISUPPZ(2i)`: its first and last
/// nonzero rows). `A`'s `uplo` triangle is read and left as it is (LAPACK allows it to be
/// destroyed); `ABSTOL` is ignored, faer iterates to full accuracy. `INFO = 1`: the
/// iteration did not converge, or `A` holds a non-finite entry.
///
/// # Safety
/// The arrays hold the elements LAPACK's documentation of `?syevr` gives them for these
/// arguments (`W` `n`, `Z` `ldz × M`, `ISUPPZ` `2·M`, `WORK` `max(1, LWORK)`, `IWORK`
/// `max(1, LIWORK)`); outputs do not overlap `A` or each other.
#[allow(clippy::too_many_arguments)]
pub(crate) unsafe fn syevr<T: Real>(
    jobz: u8,
    range: u8,
    uplo: u8,
    n: i32,
    a: *const T,
    lda: i32,
    vl: T,
    vu: T,
    il: i32,
    iu: i32,
    m: *mut i32,
    w: *mut T,
    z: *mut T,
    ldz: i32,
    isuppz: *mut i32,
    work: *mut T,
    lwork: i32,
    iwork: *mut i32,
    liwork: i32,
) -> Outcome {
    let wantz = match jobz {
        b'V' => true,
        b'N' => false,
        _ => return Err(Stop::Argument(1)),
    };
    if !matches!(range, b'A' | b'V' | b'I') {
        return Err(Stop::Argument(2));
    }
    let uplo = Uplo::parse(uplo, 3)?;
    let n = dim(n, 4)?;
    let lda = lead(lda, n, 6)?;
    let range = Range::parse(range, n, (vl, vu), (il, iu))?;
    let ldz = usize::try_from(ldz)
        .ok()
        .filter(|&ldz| ldz >= 1 && !(wantz && ldz < n));
    let ldz = ldz.ok_or(Stop::Argument(15))?;
    let (lwmin, liwmin) = workspace(n);
    // SAFETY: WORK and IWORK have at least one element.
    unsafe {
        *work = T::from_count(lwmin);
        *iwork = liwmin as i32;
    }
    let query = lwork == -1 || liwork == -1;
    if !query && (lwork < 0 || (lwork as usize) < lwmin) {
        return Err(Stop::Argument(18));
    }
    if !query && (liwork < 0 || (liwork as usize) < liwmin) {
        return Err(Stop::Argument(20));
    }
    if query {
        return Ok(());
    }
    // SAFETY: M is a scalar output.
    unsafe { *m = 0 };
    if n == 0 {
        return Ok(());
    }

    // SAFETY: the caller's contract for A.
    let stored = unsafe { mat_ref(a, n, n, lda) };
    let lower = match uplo {
        Uplo::Lower => stored,
        Uplo::Upper => stored.transpose(),
    };
    if (0..n).any(|j| (j..n).any(|i| !lower[(i, j)].finite())) {
        return Err(Stop::Numerical(1));
    }
    let (values, vectors) = decompose(lower, wantz)?;
    let values: Vec<T> = values.column_vector().iter().copied().collect();

    let (first, count) = range.select(&values);
    let whole_spectrum = count == n;
    // SAFETY: M is a scalar output, W has n elements.
    unsafe {
        *m = count as i32;
        let w = core::slice::from_raw_parts_mut(w, n);
        for (i, w) in w.iter_mut().take(count).enumerate() {
            *w = values[first + i];
        }
    }
    if let Some(vectors) = vectors {
        // SAFETY: Z holds ldz × M elements (M ≥ 1 here or nothing is written).
        let mut z = unsafe { mat_mut(z, n, count, ldz) };
        z.copy_from(vectors.subcols(first, count));
        if whole_spectrum {
            // SAFETY: ISUPPZ has 2·M elements.
            let support = unsafe { core::slice::from_raw_parts_mut(isuppz, 2 * count) };
            for (j, pair) in support.chunks_exact_mut(2).enumerate() {
                let nonzero = |i: &usize| z[(*i, j)] != T::ZERO;
                let top = (0..n).find(nonzero).unwrap_or(0);
                let bottom = (0..n).rev().find(nonzero).unwrap_or(0);
                pair[0] = top as i32 + 1;
                pair[1] = bottom as i32 + 1;
            }
        }
    }
    Ok(())
}
