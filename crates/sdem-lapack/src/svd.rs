//! `?gesdd` and `?gesvd`: the singular value decomposition `A = U Σ Vᵀ` of an `m × n`
//! matrix, on faer's SVD (bidiagonalisation, then divide and conquer or implicit QR by
//! size). Both drivers share one implementation; they differ in how their job options
//! are spelled, in their argument positions and in their workspace minima.

use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::svd::{svd, svd_scratch, ComputeSvdVectors};
use faer::{Mat, Par};

use crate::args::{dim, lead, mat_mut, mat_ref, Outcome, Stop};
use crate::real::Real;

/// What is wanted of `U` (its columns) or of `Vᵀ` (its rows).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Job {
    /// `'A'`: all `m` columns of `U` (all `n` rows of `Vᵀ`).
    All,
    /// `'S'`: the first `min(m, n)`.
    Thin,
    /// `'O'`: the first `min(m, n)`, written over `A`.
    Overwrite,
    /// `'N'`: none.
    Nothing,
}

impl Job {
    fn parse(c: u8, position: i32) -> Result<Self, Stop> {
        match c {
            b'A' => Ok(Job::All),
            b'S' => Ok(Job::Thin),
            b'O' => Ok(Job::Overwrite),
            b'N' => Ok(Job::Nothing),
            _ => Err(Stop::Argument(position)),
        }
    }

    /// The number of singular vectors computed for a side of length `full`.
    fn count(self, full: usize, thin: usize) -> usize {
        match self {
            Job::All => full,
            Job::Thin | Job::Overwrite => thin,
            Job::Nothing => 0,
        }
    }

    fn faer(self) -> ComputeSvdVectors {
        match self {
            Job::All => ComputeSvdVectors::Full,
            Job::Thin | Job::Overwrite => ComputeSvdVectors::Thin,
            Job::Nothing => ComputeSvdVectors::No,
        }
    }

    /// Whether the output array of this side is referenced (so its leading dimension
    /// must cover it).
    fn uses_array(self) -> bool {
        matches!(self, Job::All | Job::Thin)
    }
}

/// A leading dimension of an optional output: at least 1, and at least `rows` when the
/// array is referenced.
fn output_lead(value: i32, referenced: bool, rows: usize, position: i32) -> Result<usize, Stop> {
    match usize::try_from(value) {
        Ok(ld) if ld >= 1 && !(referenced && ld < rows) => Ok(ld),
        _ => Err(Stop::Argument(position)),
    }
}

/// Sets `WORK(1)` to `minimum` and checks `LWORK` against it; `Ok(true)` for a workspace
/// query (`LWORK = −1`), after which the routine returns.
///
/// # Safety
/// `WORK` has at least one element.
unsafe fn workspace<T: Real>(
    work: *mut T,
    lwork: i32,
    minimum: usize,
    position: i32,
) -> Result<bool, Stop> {
    // SAFETY: the caller's contract.
    unsafe { *work = T::from_count(minimum) };
    if lwork == -1 {
        return Ok(true);
    }
    match usize::try_from(lwork) {
        Ok(lwork) if lwork >= minimum => Ok(false),
        _ => Err(Stop::Argument(position)),
    }
}

/// The arrays of one SVD, already checked.
struct Arrays<T> {
    m: usize,
    n: usize,
    a: *mut T,
    lda: usize,
    s: *mut T,
    u: *mut T,
    ldu: usize,
    vt: *mut T,
    ldvt: usize,
}

/// Computes the SVD into the arrays the jobs name. `non_finite` is the stop for an `A`
/// with an infinite or NaN entry.
///
/// # Safety
/// The arrays hold the elements LAPACK documents for these jobs; `S`, `U` and `VT` do
/// not overlap `A` or each other.
unsafe fn decompose<T: Real>(
    arrays: &Arrays<T>,
    u_job: Job,
    vt_job: Job,
    non_finite: Stop,
) -> Outcome {
    let Arrays {
        m,
        n,
        a,
        lda,
        s,
        u,
        ldu,
        vt,
        ldvt,
    } = *arrays;
    let k = m.min(n);
    if m == 0 || n == 0 {
        return Ok(());
    }
    let (u_cols, v_cols) = (u_job.count(m, k), vt_job.count(n, k));
    let mut values = Diag::<T>::zeros(k);
    let mut left = (u_job != Job::Nothing).then(|| Mat::<T>::zeros(m, u_cols));
    let mut right = (vt_job != Job::Nothing).then(|| Mat::<T>::zeros(n, v_cols));
    {
        // SAFETY: the caller's contract for A; the view ends before A is written.
        let input = unsafe { mat_ref(a.cast_const(), m, n, lda) };
        if (0..n).any(|j| (0..m).any(|i| !input[(i, j)].finite())) {
            return Err(non_finite);
        }
        let mut scratch = MemBuffer::new(svd_scratch::<T>(
            m,
            n,
            u_job.faer(),
            vt_job.faer(),
            Par::Seq,
            Default::default(),
        ));
        svd(
            input,
            values.as_mut(),
            left.as_mut().map(|u| u.as_mut()),
            right.as_mut().map(|v| v.as_mut()),
            Par::Seq,
            MemStack::new(&mut scratch),
            Default::default(),
        )
        .map_err(|_| Stop::Numerical(1))?;
    }
    // SAFETY (the writes below): the caller's contract for S, U, VT and A.
    unsafe {
        let s = core::slice::from_raw_parts_mut(s, k);
        for (i, s) in s.iter_mut().enumerate() {
            *s = values.column_vector()[i];
        }
        if let Some(left) = left {
            let target = if u_job == Job::Overwrite {
                (a, lda)
            } else {
                (u, ldu)
            };
            mat_mut(target.0, m, u_cols, target.1).copy_from(&left);
        }
        if let Some(right) = right {
            let target = if vt_job == Job::Overwrite {
                (a, lda)
            } else {
                (vt, ldvt)
            };
            mat_mut(target.0, v_cols, n, target.1).copy_from(right.transpose());
        }
    }
    Ok(())
}

/// `?gesdd`: the SVD by divide and conquer, `jobz` choosing the singular vectors for both
/// sides (`'O'`: `U`'s thin columns over `A` when `m ≥ n`, else `Vᵀ`'s thin rows). `A` is
/// left as it is unless overwritten (LAPACK allows it to be destroyed); `IWORK` is not
/// used. `INFO = −4`: `A` holds a non-finite entry (as LAPACK ≥ 3.7 reports it);
/// `INFO = 1`: the iteration did not converge.
///
/// # Safety
/// As LAPACK documents the arrays; `WORK` has `max(1, LWORK)` elements.
#[allow(clippy::too_many_arguments)]
pub(crate) unsafe fn gesdd<T: Real>(
    jobz: u8,
    m: i32,
    n: i32,
    a: *mut T,
    lda: i32,
    s: *mut T,
    u: *mut T,
    ldu: i32,
    vt: *mut T,
    ldvt: i32,
    work: *mut T,
    lwork: i32,
) -> Outcome {
    if !matches!(jobz, b'A' | b'S' | b'O' | b'N') {
        return Err(Stop::Argument(1));
    }
    let m = dim(m, 2)?;
    let n = dim(n, 3)?;
    let lda = lead(lda, m, 5)?;
    let (k, longest) = (m.min(n), m.max(n));
    let (u_job, vt_job) = match jobz {
        b'A' => (Job::All, Job::All),
        b'S' => (Job::Thin, Job::Thin),
        b'O' if m >= n => (Job::Overwrite, Job::Thin),
        b'O' => (Job::Thin, Job::Overwrite),
        _ => (Job::Nothing, Job::Nothing),
    };
    let ldu = output_lead(ldu, u_job.uses_array(), m, 8)?;
    let vt_rows = vt_job.count(n, k);
    let ldvt = output_lead(ldvt, vt_job.uses_array(), vt_rows, 10)?;
    let minimum = match jobz {
        _ if k == 0 => 1,
        b'N' => 3 * k + longest.max(7 * k),
        b'O' => 3 * k + longest.max(5 * k * k + 4 * k),
        b'S' => 4 * k * k + 7 * k,
        _ => 4 * k * k + 6 * k + longest,
    };
    // SAFETY: WORK has at least one element.
    if unsafe { workspace(work, lwork, minimum, 12)? } {
        return Ok(());
    }
    let arrays = Arrays {
        m,
        n,
        a,
        lda,
        s,
        u,
        ldu,
        vt,
        ldvt,
    };
    // SAFETY: the caller's contract.
    unsafe { decompose(&arrays, u_job, vt_job, Stop::Argument(4)) }
}

/// `?gesvd`: the SVD with `jobu` and `jobvt` choosing each side's singular vectors (not
/// both `'O'`). `A` is left as it is unless overwritten. `INFO = 1`: the iteration did
/// not converge, or `A` holds a non-finite entry.
///
/// # Safety
/// As [`gesdd`].
#[allow(clippy::too_many_arguments)]
pub(crate) unsafe fn gesvd<T: Real>(
    jobu: u8,
    jobvt: u8,
    m: i32,
    n: i32,
    a: *mut T,
    lda: i32,
    s: *mut T,
    u: *mut T,
    ldu: i32,
    vt: *mut T,
    ldvt: i32,
    work: *mut T,
    lwork: i32,
) -> Outcome {
    let u_job = Job::parse(jobu, 1)?;
    let vt_job = Job::parse(jobvt, 2)?;
    if u_job == Job::Overwrite && vt_job == Job::Overwrite {
        return Err(Stop::Argument(2));
    }
    let m = dim(m, 3)?;
    let n = dim(n, 4)?;
    let lda = lead(lda, m, 6)?;
    let (k, longest) = (m.min(n), m.max(n));
    let ldu = output_lead(ldu, u_job.uses_array(), m, 9)?;
    let ldvt = output_lead(ldvt, vt_job.uses_array(), vt_job.count(n, k), 11)?;
    let minimum = if k == 0 {
        1
    } else {
        (3 * k + longest).max(5 * k)
    };
    // SAFETY: WORK has at least one element.
    if unsafe { workspace(work, lwork, minimum, 13)? } {
        return Ok(());
    }
    let arrays = Arrays {
        m,
        n,
        a,
        lda,
        s,
        u,
        ldu,
        vt,
        ldvt,
    };
    // SAFETY: the caller's contract.
    unsafe { decompose(&arrays, u_job, vt_job, Stop::Numerical(1)) }
}
