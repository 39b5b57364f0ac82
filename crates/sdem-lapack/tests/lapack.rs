//! The LAPACK routines against direct computations on random inputs: Cholesky factors
//! multiplied back, solutions substituted back, LU factors against the pivoted matrix,
//! eigenvalues and singular values of matrices built from known ones, with every option
//! clarabel passes and the others LAPACK defines, workspace queries (`LWORK = −1`) as
//! clarabel makes them, and the `INFO` codes. Unreferenced triangles and padding hold NaN
//! and must come back untouched.

// Index loops read as the matrix formulas they check.
#![allow(clippy::needless_range_loop)]

mod common;

use sdem_lapack::ffi::{dgesdd_, dgesv_, dgesvd_, dpotrf_, dpotrs_, dsyevr_};
/// The element type of the exported routines.
type T = f64;

use common::{ch, orthogonal, tolerance, Float, Padded, Rng};

/// `B Bᵀ / n + I`: symmetric positive definite, eigenvalues in `[1, n + 1]`.
fn spd(n: usize, rng: &mut Rng) -> Vec<Vec<f64>> {
    let b: Vec<Vec<f64>> = (0..n)
        .map(|_| (0..n).map(|_| rng.signed()).collect())
        .collect();
    (0..n)
        .map(|i| {
            (0..n)
                .map(|j| {
                    let dot: f64 = (0..n).map(|l| b[i][l] * b[j][l]).sum();
                    dot / n as f64 + if i == j { 1.0 } else { 0.0 }
                })
                .collect()
        })
        .collect()
}

/// The `uplo` triangle of `full` (with the diagonal), NaN elsewhere.
fn triangle<T: Float>(full: &[Vec<f64>], upper: bool, pad: usize) -> Padded<T> {
    let n = full.len();
    Padded::from_fn(n, n, pad, |i, j| {
        if (upper && i <= j) || (!upper && i >= j) {
            full[i][j]
        } else {
            f64::NAN
        }
    })
}

fn from_rows<T: Float>(rows: &[Vec<f64>], cols: usize, pad: usize) -> Padded<T> {
    Padded::from_fn(rows.len(), cols, pad, |i, j| rows[i][j])
}

/// Whether the entries outside the `uplo` triangle are still NaN.
fn other_triangle_intact<T: Float>(a: &Padded<T>, upper: bool) -> bool {
    (0..a.cols).all(|j| {
        (0..a.rows).all(|i| {
            let referenced = (upper && i <= j) || (!upper && i >= j);
            referenced || a.at(i, j).is_nan()
        })
    })
}

const UPLOS: [u8; 4] = [b'U', b'L', b'u', b'l'];

fn potrf_case() {
    let mut rng = Rng::new(21);
    let sizes = [0, 1, 2, 3, 4, 5, 8, 13, 40, 97];
    for (case, &n) in sizes.iter().cycle().take(40).enumerate() {
        let uplo = UPLOS[case % 4];
        let upper = uplo.eq_ignore_ascii_case(&b'U');
        let full = spd(n, &mut rng);
        let mut a = triangle::<T>(&full, upper, rng.int(0, 2));
        let (ni, mut info) = (n as i32, -99);
        unsafe { dpotrf_(&ch(uplo), &ni, a.ptr_mut(), &a.ld(), &mut info) };
        assert_eq!(info, 0, "potrf {} n={n}", uplo as char);
        // The factor F with A = Fᵀ F (upper) or F Fᵀ (lower), read from its triangle.
        let f = |i: usize, j: usize| {
            if (upper && i <= j) || (!upper && i >= j) {
                a.at(i, j)
            } else {
                0.0
            }
        };
        for i in 0..n {
            for j in 0..n {
                let product: f64 = if upper {
                    (0..n).map(|l| f(l, i) * f(l, j)).sum()
                } else {
                    (0..n).map(|l| f(i, l) * f(j, l)).sum()
                };
                let d = (product - full[i][j]).abs();
                assert!(
                    d <= tolerance::<T>(n, 2.0),
                    "potrf {} n={n}: (i, j) = ({i}, {j}) off by {d}",
                    uplo as char
                );
            }
        }
        assert!(
            other_triangle_intact(&a, upper) && a.padding_intact(),
            "potrf wrote outside its triangle"
        );
    }
}

#[test]
fn potrf_against_direct_computation() {
    potrf_case();
}

fn potrf_failure_case() {
    let mut rng = Rng::new(22);
    for (uplo, p) in [(b'U', 0), (b'L', 0), (b'U', 3), (b'L', 5)] {
        let mut full = spd(6, &mut rng);
        full[p][p] = -1.0;
        let mut a = triangle::<T>(&full, uplo == b'U', 0);
        let mut info = 0;
        unsafe { dpotrf_(&ch(uplo), &6, a.ptr_mut(), &a.ld(), &mut info) };
        assert_eq!(
            info,
            p as i32 + 1,
            "the leading minor of order {} is not positive definite",
            p + 1
        );
    }
    let mut full = spd(4, &mut rng);
    full[2][2] = f64::NAN;
    let mut a = triangle::<T>(&full, false, 0);
    let mut info = 0;
    unsafe { dpotrf_(&ch(b'L'), &4, a.ptr_mut(), &a.ld(), &mut info) };
    assert_eq!(info, 3, "a NaN pivot stops the factorisation");
    let mut a = triangle::<T>(&spd(4, &mut rng), false, 0);
    for (uplo, n, lda, want) in [(b'X', 4, 4, -1), (b'L', -1, 4, -2), (b'U', 4, 3, -4)] {
        unsafe { dpotrf_(&ch(uplo), &n, a.ptr_mut(), &lda, &mut info) };
        assert_eq!(info, want);
    }
}

#[test]
fn potrf_reports_failures() {
    potrf_failure_case();
}

fn potrs_case() {
    let mut rng = Rng::new(23);
    for (case, &n) in [1, 2, 4, 5, 9, 30].iter().cycle().take(24).enumerate() {
        let uplo = UPLOS[case % 4];
        let upper = uplo.eq_ignore_ascii_case(&b'U');
        let nrhs = rng.int(0, 4);
        let full = spd(n, &mut rng);
        let mut a = triangle::<T>(&full, upper, rng.int(0, 2));
        let b0 = Padded::<T>::random(n, nrhs, rng.int(0, 2), &mut rng);
        let mut x = b0.clone();
        let (ni, nr, mut info) = (n as i32, nrhs as i32, -99);
        unsafe {
            dpotrf_(&ch(uplo), &ni, a.ptr_mut(), &a.ld(), &mut info);
            assert_eq!(info, 0);
            dpotrs_(
                &ch(uplo),
                &ni,
                &nr,
                a.ptr(),
                &a.ld(),
                x.ptr_mut(),
                &x.ld(),
                &mut info,
            );
        }
        assert_eq!(info, 0);
        for c in 0..nrhs {
            for i in 0..n {
                let ax: f64 = (0..n).map(|j| full[i][j] * x.at(j, c)).sum();
                let d = (ax - b0.at(i, c)).abs();
                assert!(
                    d <= tolerance::<T>(n, n as f64),
                    "potrs {} n={n}: residual {d}",
                    uplo as char
                );
            }
        }
        assert!(x.padding_intact());
    }
    let a = Padded::<T>::from_fn(3, 3, 0, |i, j| if i == j { 1.0 } else { 0.0 });
    let mut b = Padded::<T>::random(3, 1, 0, &mut rng);
    let mut info = 0;
    for (uplo, n, nrhs, lda, ldb, want) in [
        (b'X', 3, 1, 3, 3, -1),
        (b'U', -1, 1, 3, 3, -2),
        (b'U', 3, -1, 3, 3, -3),
        (b'L', 3, 1, 2, 3, -5),
        (b'L', 3, 1, 3, 2, -7),
    ] {
        unsafe {
            dpotrs_(
                &ch(uplo),
                &n,
                &nrhs,
                a.ptr(),
                &lda,
                b.ptr_mut(),
                &ldb,
                &mut info,
            )
        };
        assert_eq!(info, want);
    }
}

#[test]
fn potrs_against_direct_computation() {
    potrs_case();
}

fn gesv_case() {
    let mut rng = Rng::new(24);
    for &n in &[0, 1, 2, 3, 5, 8, 12, 40] {
        let nrhs = rng.int(0, 3);
        let a0 = Padded::<T>::random(n, n, rng.int(0, 2), &mut rng);
        let b0 = Padded::<T>::random(n, nrhs, rng.int(0, 2), &mut rng);
        let (mut a, mut x) = (a0.clone(), b0.clone());
        let mut ipiv = vec![0i32; n.max(1)];
        let (ni, nr, mut info) = (n as i32, nrhs as i32, -99);
        unsafe {
            dgesv_(
                &ni,
                &nr,
                a.ptr_mut(),
                &a.ld(),
                ipiv.as_mut_ptr(),
                x.ptr_mut(),
                &x.ld(),
                &mut info,
            )
        };
        assert_eq!(info, 0, "gesv n={n}");
        let norm_a = (0..n)
            .map(|i| (0..n).map(|j| a0.at(i, j).abs()).sum::<f64>())
            .fold(0.0, f64::max);
        let norm_x = (0..n)
            .flat_map(|i| (0..nrhs).map(move |c| (i, c)))
            .map(|(i, c)| x.at(i, c).abs())
            .fold(0.0, f64::max);
        for c in 0..nrhs {
            for i in 0..n {
                let ax: f64 = (0..n).map(|j| a0.at(i, j) * x.at(j, c)).sum();
                let d = (ax - b0.at(i, c)).abs();
                assert!(
                    d <= tolerance::<T>(n, norm_a * norm_x),
                    "gesv n={n}: residual {d}"
                );
            }
        }
        // P A = L U, with P the row swaps IPIV lists in order.
        let mut pa: Vec<Vec<f64>> = (0..n)
            .map(|i| (0..n).map(|j| a0.at(i, j)).collect())
            .collect();
        for (i, &p) in ipiv.iter().take(n).enumerate() {
            assert!(p as usize > i && p as usize <= n, "IPIV({}) = {p}", i + 1);
            pa.swap(i, p as usize - 1);
        }
        for i in 0..n {
            for j in 0..n {
                let l = |r: usize, c: usize| {
                    if r == c {
                        1.0
                    } else if r > c {
                        a.at(r, c)
                    } else {
                        0.0
                    }
                };
                let u = |r: usize, c: usize| if r <= c { a.at(r, c) } else { 0.0 };
                let lu: f64 = (0..n).map(|s| l(i, s) * u(s, j)).sum();
                assert!(
                    (lu - pa[i][j]).abs() <= tolerance::<T>(n, norm_a),
                    "gesv n={n}: L U ≠ P A at ({i}, {j})"
                );
                if i > j {
                    assert!(a.at(i, j).abs() <= 1.0, "partial pivoting keeps |L| ≤ 1");
                }
            }
        }
        assert!(a.padding_intact() && x.padding_intact());
    }
}

#[test]
fn gesv_against_direct_computation() {
    gesv_case();
}

fn gesv_failure_case() {
    let mut rng = Rng::new(25);
    for zero_column in [0, 2, 4] {
        let mut a = Padded::<T>::random(5, 5, 0, &mut rng);
        for i in 0..5 {
            a.set(i, zero_column, T::of(0.0));
        }
        let b0 = Padded::<T>::random(5, 2, 0, &mut rng);
        let mut b = b0.clone();
        let mut ipiv = [0i32; 5];
        let mut info = 0;
        unsafe {
            dgesv_(
                &5,
                &2,
                a.ptr_mut(),
                &5,
                ipiv.as_mut_ptr(),
                b.ptr_mut(),
                &5,
                &mut info,
            )
        };
        assert_eq!(
            info,
            zero_column as i32 + 1,
            "U({0}, {0}) is exactly zero",
            zero_column + 1
        );
        assert_eq!(b.data, b0.data, "a singular system leaves B as it was");
    }
    let mut a = Padded::<T>::random(3, 3, 0, &mut rng);
    let mut b = Padded::<T>::random(3, 1, 0, &mut rng);
    let (mut ipiv, mut info) = ([0i32; 3], 0);
    for (n, nrhs, lda, ldb, want) in [
        (-1, 1, 3, 3, -1),
        (3, -1, 3, 3, -2),
        (3, 1, 2, 3, -4),
        (3, 1, 3, 2, -7),
    ] {
        unsafe {
            dgesv_(
                &n,
                &nrhs,
                a.ptr_mut(),
                &lda,
                ipiv.as_mut_ptr(),
                b.ptr_mut(),
                &ldb,
                &mut info,
            )
        };
        assert_eq!(info, want);
    }
}

#[test]
fn gesv_reports_failures() {
    gesv_failure_case();
}

/// `Q diag(λ) Qᵀ` for a random orthogonal `Q`.
fn with_eigenvalues(values: &[f64], rng: &mut Rng) -> Vec<Vec<f64>> {
    let n = values.len();
    let q = orthogonal(n, rng);
    (0..n)
        .map(|i| {
            (0..n)
                .map(|j| (0..n).map(|l| q[i][l] * values[l] * q[j][l]).sum())
                .collect()
        })
        .collect()
}

/// What `?syevr` returned.
struct Eigen<T> {
    info: i32,
    m: usize,
    w: Vec<f64>,
    z: Option<Padded<T>>,
    isuppz: Vec<i32>,
}

/// Calls `?syevr` the way clarabel does: a workspace query (`LWORK = LIWORK = −1`), then
/// the call with the sizes it returned; `Z` is a one-element array, never read, when
/// `jobz = 'N'`.
#[allow(clippy::too_many_arguments)]
fn eigen_by_query(
    jobz: u8,
    range: u8,
    uplo: u8,
    a: &mut Padded<T>,
    vl: f64,
    vu: f64,
    il: i32,
    iu: i32,
) -> Eigen<T> {
    let n = a.rows;
    let wantz = jobz.eq_ignore_ascii_case(&b'V');
    let mut z = if wantz {
        Padded::<T>::sentinel(n, n, 1)
    } else {
        Padded::<T>::sentinel(1, 1, 0)
    };
    let ldz = if wantz { z.ld() } else { n.max(1) as i32 };
    let mut w = vec![T::sentinel(); n.max(1)];
    let mut isuppz = vec![0i32; 2 * n.max(1)];
    let (mut work, mut iwork) = (vec![T::of(1.0)], vec![1i32]);
    let (ni, vl, vu, abstol) = (n as i32, T::of(vl), T::of(vu), T::of(-1.0));
    let (mut m, mut info) = (-1, -99);
    let (mut lwork, mut liwork) = (-1, -1);
    for pass in 0..2 {
        unsafe {
            dsyevr_(
                &ch(jobz),
                &ch(range),
                &ch(uplo),
                &ni,
                a.ptr_mut(),
                &a.ld(),
                &vl,
                &vu,
                &il,
                &iu,
                &abstol,
                &mut m,
                w.as_mut_ptr(),
                z.ptr_mut(),
                &ldz,
                isuppz.as_mut_ptr(),
                work.as_mut_ptr(),
                &lwork,
                iwork.as_mut_ptr(),
                &liwork,
                &mut info,
            );
        }
        if info != 0 {
            break;
        }
        if pass == 0 {
            lwork = work[0].to() as i32;
            liwork = iwork[0];
            assert!(
                lwork as usize >= (26 * n).max(1) && liwork as usize >= (10 * n).max(1),
                "the query reports LAPACK's minimum"
            );
            work.resize(lwork as usize, T::of(0.0));
            iwork.resize(liwork as usize, 0);
        }
    }
    Eigen {
        info,
        m: m.max(0) as usize,
        w: w.iter().map(|x| x.to()).collect(),
        z: wantz.then_some(z),
        isuppz,
    }
}

/// Checks `M`, `W` against the known eigenvalues `want[first..first + count]`, and when
/// computed, the eigenvectors: `A z = λ z`, orthonormal, and their support.
fn check_eigen<T: Float>(
    got: &Eigen<T>,
    full: &[Vec<f64>],
    want: &[f64],
    first: usize,
    count: usize,
    what: &str,
) {
    let n = full.len();
    assert_eq!(got.info, 0, "{what}");
    assert_eq!(got.m, count, "{what}: M");
    let scale = n as f64;
    for i in 0..count {
        let d = (got.w[i] - want[first + i]).abs();
        assert!(
            d <= tolerance::<T>(n, scale),
            "{what}: eigenvalue {i} off by {d}"
        );
    }
    let Some(z) = &got.z else { return };
    for j in 0..count {
        for i in 0..n {
            let az: f64 = (0..n).map(|l| full[i][l] * z.at(l, j)).sum();
            let d = (az - got.w[j] * z.at(i, j)).abs();
            assert!(
                d <= tolerance::<T>(n, scale),
                "{what}: (A − λ) z off by {d}"
            );
        }
        for k in 0..count {
            let dot: f64 = (0..n).map(|i| z.at(i, j) * z.at(i, k)).sum();
            let d = (dot - if j == k { 1.0 } else { 0.0 }).abs();
            assert!(d <= tolerance::<T>(n, 1.0), "{what}: Zᵀ Z off by {d}");
        }
    }
    for j in count..n {
        assert!(
            (0..n).all(|i| z.at(i, j).is_nan()),
            "{what}: wrote Z beyond its M columns"
        );
    }
    if count == n {
        for j in 0..n {
            let (top, bottom) = (got.isuppz[2 * j], got.isuppz[2 * j + 1]);
            assert!(
                1 <= top && top <= bottom && bottom as usize <= n,
                "{what}: ISUPPZ"
            );
            let outside = (0..n).filter(|&i| i + 1 < top as usize || i + 1 > bottom as usize);
            assert!(
                outside.into_iter().all(|i| z.at(i, j) == 0.0),
                "{what}: nonzero outside ISUPPZ"
            );
        }
    }
}

fn syevr_case() {
    let mut rng = Rng::new(26);
    let mut case = 0;
    for &n in &[0, 1, 2, 3, 4, 5, 9, 16] {
        for repeated in [false, true] {
            // Eigenvalues at least 0.7 apart, or (repeated) with one value three times.
            let mut values: Vec<f64> = (0..n)
                .map(|i| i as f64 - n as f64 / 2.0 + 0.3 * rng.unit())
                .collect();
            if repeated && n >= 4 {
                values[2] = values[1];
                values[3] = values[1];
            }
            let full = with_eigenvalues(&values, &mut rng);
            for jobz in [b'V', b'N', b'v', b'n'] {
                for range in [b'A', b'I', b'V', b'a', b'i', b'v'] {
                    case += 1;
                    let uplo = UPLOS[case % 4];
                    let upper = uplo.eq_ignore_ascii_case(&b'U');
                    let mut a = triangle::<T>(&full, upper, rng.int(0, 2));
                    let (lo, hi) = {
                        let x = rng.int(0, n);
                        let y = rng.int(0, n);
                        (x.min(y), x.max(y))
                    };
                    let (vl, vu, il, iu, first, count) = match range.to_ascii_uppercase() {
                        b'A' => (0.0, 0.0, 0, 0, 0, n),
                        b'I' if n == 0 => (0.0, 0.0, 1, 0, 0, 0),
                        b'I' => {
                            let lo = lo.max(1).min(n);
                            let hi = hi.max(lo);
                            (0.0, 0.0, lo as i32, hi as i32, lo - 1, hi + 1 - lo)
                        }
                        _ => {
                            // Bounds halfway between eigenvalues select lo..hi.
                            let bound = |i: usize| {
                                if i == 0 {
                                    values.first().map_or(-1.0, |v| v - 1.0)
                                } else if i == n {
                                    values[n - 1] + 1.0
                                } else {
                                    (values[i - 1] + values[i]) / 2.0
                                }
                            };
                            let (vl, vu) =
                                (bound(lo), if hi > lo { bound(hi) } else { bound(lo) + 0.1 });
                            (vl, vu, 0, 0, lo, hi - lo)
                        }
                    };
                    if repeated && n >= 4 && range.eq_ignore_ascii_case(&b'V') {
                        continue;
                    }
                    let got = eigen_by_query(jobz, range, uplo, &mut a, vl, vu, il, iu);
                    let what = format!(
                        "syevr {} {} {} n={n} repeated={repeated}",
                        jobz as char, range as char, uplo as char
                    );
                    check_eigen(&got, &full, &values, first, count, &what);
                    assert!(
                        other_triangle_intact(&a, upper) && a.padding_intact(),
                        "{what}: wrote A outside its triangle"
                    );
                }
            }
        }
    }
}

#[test]
fn syevr_against_direct_computation() {
    syevr_case();
}

fn syevr_argument_case() {
    let n = 4;
    let mut rng = Rng::new(27);
    let full = spd(n, &mut rng);
    let call = |jobz: u8,
                range: u8,
                uplo: u8,
                n: i32,
                lda: i32,
                vl: f64,
                vu: f64,
                il: i32,
                iu: i32,
                ldz: i32,
                lwork: i32,
                liwork: i32| {
        let mut a = triangle::<T>(&full, true, 0);
        let mut z = Padded::<T>::sentinel(4, 4, 0);
        let (mut w, mut isuppz) = (vec![T::of(0.0); 4], vec![0i32; 8]);
        let (mut work, mut iwork) = (vec![T::of(0.0); 200], vec![0i32; 50]);
        let (mut m, mut info) = (0, 0);
        unsafe {
            dsyevr_(
                &ch(jobz),
                &ch(range),
                &ch(uplo),
                &n,
                a.ptr_mut(),
                &lda,
                &T::of(vl),
                &T::of(vu),
                &il,
                &iu,
                &T::of(0.0),
                &mut m,
                w.as_mut_ptr(),
                z.ptr_mut(),
                &ldz,
                isuppz.as_mut_ptr(),
                work.as_mut_ptr(),
                &lwork,
                iwork.as_mut_ptr(),
                &liwork,
                &mut info,
            );
        }
        info
    };
    assert_eq!(call(b'V', b'A', b'U', 4, 4, 0.0, 0.0, 0, 0, 4, 104, 40), 0);
    assert_eq!(call(b'X', b'A', b'U', 4, 4, 0.0, 0.0, 0, 0, 4, 104, 40), -1);
    assert_eq!(call(b'V', b'X', b'U', 4, 4, 0.0, 0.0, 0, 0, 4, 104, 40), -2);
    assert_eq!(call(b'V', b'A', b'X', 4, 4, 0.0, 0.0, 0, 0, 4, 104, 40), -3);
    assert_eq!(
        call(b'V', b'A', b'U', -1, 4, 0.0, 0.0, 0, 0, 4, 104, 40),
        -4
    );
    assert_eq!(call(b'V', b'A', b'U', 4, 3, 0.0, 0.0, 0, 0, 4, 104, 40), -6);
    assert_eq!(call(b'V', b'V', b'U', 4, 4, 1.0, 1.0, 0, 0, 4, 104, 40), -8);
    assert_eq!(call(b'V', b'I', b'U', 4, 4, 0.0, 0.0, 0, 2, 4, 104, 40), -9);
    assert_eq!(
        call(b'V', b'I', b'U', 4, 4, 0.0, 0.0, 2, 5, 4, 104, 40),
        -10
    );
    assert_eq!(
        call(b'V', b'I', b'U', 4, 4, 0.0, 0.0, 3, 2, 4, 104, 40),
        -10
    );
    assert_eq!(
        call(b'V', b'A', b'U', 4, 4, 0.0, 0.0, 0, 0, 3, 104, 40),
        -15
    );
    assert_eq!(
        call(b'N', b'A', b'U', 4, 4, 0.0, 0.0, 0, 0, 1, 104, 40),
        0,
        "Z is not referenced without vectors"
    );
    assert_eq!(
        call(b'V', b'A', b'U', 4, 4, 0.0, 0.0, 0, 0, 4, 103, 40),
        -18
    );
    assert_eq!(
        call(b'V', b'A', b'U', 4, 4, 0.0, 0.0, 0, 0, 4, 104, 39),
        -20
    );
    assert_eq!(
        call(b'V', b'A', b'U', 4, 4, 0.0, 0.0, 0, 0, 4, -1, 39),
        0,
        "a query ignores the sizes"
    );
}

#[test]
fn syevr_reports_illegal_arguments() {
    syevr_argument_case();
}

/// `U₀ diag(σ) V₀ᵀ` (`m × n`) for random orthogonal `U₀`, `V₀`, with the singular values
/// `σ` (descending, the last zero when `deficient`).
fn with_singular_values(
    m: usize,
    n: usize,
    deficient: bool,
    rng: &mut Rng,
) -> (Vec<Vec<f64>>, Vec<f64>) {
    let k = m.min(n);
    let mut sigma: Vec<f64> = (0..k).map(|i| (k - i) as f64 + 0.3 * rng.unit()).collect();
    if deficient && k > 1 {
        sigma[k - 1] = 0.0;
    }
    let (u, v) = (orthogonal(m, rng), orthogonal(n, rng));
    let a = (0..m)
        .map(|i| {
            (0..n)
                .map(|j| (0..k).map(|l| u[i][l] * sigma[l] * v[j][l]).sum())
                .collect()
        })
        .collect();
    (a, sigma)
}

/// Where an SVD driver put each factor.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Out {
    /// In its own array, with this many columns of `U` (rows of `Vᵀ`).
    Array(usize),
    /// Over `A`: `min(m, n)` of them.
    OverA,
    /// Not computed.
    Nothing,
}

/// The singular values against `sigma`, and the factors that were computed: orthonormal,
/// and (when both are) multiplying back to `A`.
#[allow(clippy::too_many_arguments)]
fn check_svd<T: Float>(
    a0: &[Vec<f64>],
    sigma: &[f64],
    s: &[T],
    a: &Padded<T>,
    u: &Padded<T>,
    vt: &Padded<T>,
    u_out: Out,
    vt_out: Out,
    what: &str,
) {
    let (m, n) = (a0.len(), a0.first().map_or(0, Vec::len));
    let k = m.min(n);
    let scale = k as f64 + 1.0;
    for i in 0..k {
        let d = (s[i].to() - sigma[i]).abs();
        assert!(
            d <= tolerance::<T>(m.max(n), scale),
            "{what}: σ{i} off by {d}"
        );
    }
    if k == 0 {
        // LAPACK returns at once for an empty matrix: nothing is written.
        return;
    }
    let u_of = |i: usize, l: usize| match u_out {
        Out::Array(_) => u.at(i, l),
        _ => a.at(i, l),
    };
    let vt_of = |l: usize, j: usize| match vt_out {
        Out::Array(_) => vt.at(l, j),
        _ => a.at(l, j),
    };
    let count = |out: Out| match out {
        Out::Array(c) => c,
        Out::OverA => k,
        Out::Nothing => 0,
    };
    let (uc, vr) = (count(u_out), count(vt_out));
    for p in 0..uc {
        for q in 0..uc {
            let dot: f64 = (0..m).map(|i| u_of(i, p) * u_of(i, q)).sum();
            assert!(
                (dot - if p == q { 1.0 } else { 0.0 }).abs() <= tolerance::<T>(m, 1.0),
                "{what}: Uᵀ U ≠ I"
            );
        }
    }
    for p in 0..vr {
        for q in 0..vr {
            let dot: f64 = (0..n).map(|j| vt_of(p, j) * vt_of(q, j)).sum();
            assert!(
                (dot - if p == q { 1.0 } else { 0.0 }).abs() <= tolerance::<T>(n, 1.0),
                "{what}: Vᵀ V ≠ I"
            );
        }
    }
    if uc > 0 && vr > 0 {
        for i in 0..m {
            for j in 0..n {
                let back: f64 = (0..k).map(|l| u_of(i, l) * s[l].to() * vt_of(l, j)).sum();
                let d = (back - a0[i][j]).abs();
                assert!(
                    d <= tolerance::<T>(m.max(n), scale),
                    "{what}: U Σ Vᵀ off by {d}"
                );
            }
        }
    }
}

const SHAPES: [(usize, usize); 9] = [
    (0, 3),
    (3, 0),
    (1, 1),
    (4, 4),
    (5, 3),
    (3, 5),
    (7, 2),
    (2, 7),
    (12, 12),
];

/// Calls an SVD driver as clarabel does: a workspace query, then the call with the size
/// it returned; returns `INFO`, and checks that one element less is refused.
fn with_query<T: Float>(
    k: usize,
    lwork_position: i32,
    mut call: impl FnMut(&mut [T], i32) -> i32,
) -> i32 {
    let mut work = vec![T::of(0.0)];
    let info = call(&mut work, -1);
    assert_eq!(info, 0, "the workspace query");
    let lwork = work[0].to() as usize;
    assert!(lwork >= 1);
    let mut work = vec![T::of(0.0); lwork];
    if k > 0 {
        assert_eq!(
            call(&mut work, lwork as i32 - 1),
            -lwork_position,
            "one element short of the minimum"
        );
    }
    call(&mut work, lwork as i32)
}

fn gesdd_case() {
    let mut rng = Rng::new(28);
    for (case, &(m, n)) in SHAPES.iter().enumerate() {
        let k = m.min(n);
        for jobz in [b'A', b'S', b'O', b'N', b's'] {
            let (a0, sigma) = with_singular_values(m, n, case % 2 == 1, &mut rng);
            let (u_out, vt_out) = match jobz.to_ascii_uppercase() {
                b'A' => (Out::Array(m), Out::Array(n)),
                b'S' => (Out::Array(k), Out::Array(k)),
                b'O' if m >= n => (Out::OverA, Out::Array(n)),
                b'O' => (Out::Array(m), Out::OverA),
                _ => (Out::Nothing, Out::Nothing),
            };
            let mut a = from_rows::<T>(&a0, n, rng.int(0, 2));
            let mut u = Padded::<T>::sentinel(m, m, 1);
            let mut vt = Padded::<T>::sentinel(n, n, 1);
            let mut s = vec![T::sentinel(); k.max(1)];
            let mut iwork = vec![0i32; 8 * k.max(1)];
            let (mi, ni) = (m as i32, n as i32);
            let (ldu, ldvt) = (u.ld(), vt.ld());
            let info = with_query::<T>(k, 12, |work, lwork| {
                let mut info = -99;
                unsafe {
                    dgesdd_(
                        &ch(jobz),
                        &mi,
                        &ni,
                        a.ptr_mut(),
                        &a.ld(),
                        s.as_mut_ptr(),
                        u.ptr_mut(),
                        &ldu,
                        vt.ptr_mut(),
                        &ldvt,
                        work.as_mut_ptr(),
                        &lwork,
                        iwork.as_mut_ptr(),
                        &mut info,
                    );
                }
                info
            });
            let what = format!("gesdd {} {m}×{n}", jobz as char);
            assert_eq!(info, 0, "{what}");
            check_svd(&a0, &sigma, &s, &a, &u, &vt, u_out, vt_out, &what);
        }
    }
}

#[test]
fn gesdd_against_direct_computation() {
    gesdd_case();
}

fn gesvd_case() {
    let mut rng = Rng::new(29);
    for (case, &(m, n)) in SHAPES.iter().enumerate() {
        let k = m.min(n);
        for jobu in [b'A', b'S', b'O', b'N'] {
            for jobvt in [b'A', b'S', b'O', b'N'] {
                if jobu == b'O' && jobvt == b'O' {
                    continue;
                }
                let (a0, sigma) = with_singular_values(m, n, case % 2 == 0, &mut rng);
                let out = |job: u8, full: usize| match job {
                    b'A' => Out::Array(full),
                    b'S' => Out::Array(k),
                    b'O' => Out::OverA,
                    _ => Out::Nothing,
                };
                let (u_out, vt_out) = (out(jobu, m), out(jobvt, n));
                let mut a = from_rows::<T>(&a0, n, rng.int(0, 2));
                let mut u = Padded::<T>::sentinel(m, m, 1);
                let mut vt = Padded::<T>::sentinel(n, n, 1);
                let mut s = vec![T::sentinel(); k.max(1)];
                let (mi, ni) = (m as i32, n as i32);
                let (ldu, ldvt) = (u.ld(), vt.ld());
                let info = with_query::<T>(k, 13, |work, lwork| {
                    let mut info = -99;
                    unsafe {
                        dgesvd_(
                            &ch(jobu),
                            &ch(jobvt),
                            &mi,
                            &ni,
                            a.ptr_mut(),
                            &a.ld(),
                            s.as_mut_ptr(),
                            u.ptr_mut(),
                            &ldu,
                            vt.ptr_mut(),
                            &ldvt,
                            work.as_mut_ptr(),
                            &lwork,
                            &mut info,
                        );
                    }
                    info
                });
                let what = format!("gesvd {} {} {m}×{n}", jobu as char, jobvt as char);
                assert_eq!(info, 0, "{what}");
                check_svd(&a0, &sigma, &s, &a, &u, &vt, u_out, vt_out, &what);
            }
        }
    }
}

#[test]
fn gesvd_against_direct_computation() {
    gesvd_case();
}

fn svd_argument_case() {
    let mut rng = Rng::new(30);
    let mut work = vec![T::of(0.0); 500];
    let mut iwork = vec![0i32; 40];
    let mut s = vec![T::of(0.0); 4];
    let mut u = Padded::<T>::sentinel(5, 5, 0);
    let mut vt = Padded::<T>::sentinel(5, 5, 0);
    let mut gesdd = |jobz: u8, m: i32, n: i32, lda: i32, ldu: i32, ldvt: i32, nan: bool| {
        let mut a = Padded::<T>::random(5, 4, 0, &mut rng);
        if nan {
            a.set(1, 2, T::of(f64::NAN));
        }
        let mut info = 0;
        unsafe {
            dgesdd_(
                &ch(jobz),
                &m,
                &n,
                a.ptr_mut(),
                &lda,
                s.as_mut_ptr(),
                u.ptr_mut(),
                &ldu,
                vt.ptr_mut(),
                &ldvt,
                work.as_mut_ptr(),
                &500,
                iwork.as_mut_ptr(),
                &mut info,
            );
        }
        info
    };
    assert_eq!(gesdd(b'S', 5, 4, 5, 5, 4, false), 0);
    assert_eq!(gesdd(b'X', 5, 4, 5, 5, 4, false), -1);
    assert_eq!(gesdd(b'S', -1, 4, 5, 5, 4, false), -2);
    assert_eq!(gesdd(b'S', 5, -1, 5, 5, 4, false), -3);
    assert_eq!(gesdd(b'S', 5, 4, 4, 5, 4, false), -5);
    assert_eq!(gesdd(b'S', 5, 4, 5, 4, 4, false), -8);
    assert_eq!(gesdd(b'S', 5, 4, 5, 5, 3, false), -10);
    assert_eq!(gesdd(b'A', 5, 4, 5, 5, 3, false), -10);
    assert_eq!(
        gesdd(b'N', 5, 4, 5, 1, 1, false),
        0,
        "U and VT are not referenced"
    );
    assert_eq!(gesdd(b'S', 5, 4, 5, 5, 4, true), -4, "a NaN entry");

    let mut s = vec![T::of(0.0); 4];
    let mut gesvd = |jobu: u8, jobvt: u8, m: i32, lda: i32, ldu: i32, ldvt: i32| {
        let mut a = Padded::<T>::random(5, 4, 0, &mut rng);
        let mut info = 0;
        unsafe {
            dgesvd_(
                &ch(jobu),
                &ch(jobvt),
                &m,
                &4,
                a.ptr_mut(),
                &lda,
                s.as_mut_ptr(),
                u.ptr_mut(),
                &ldu,
                vt.ptr_mut(),
                &ldvt,
                work.as_mut_ptr(),
                &500,
                &mut info,
            );
        }
        info
    };
    assert_eq!(gesvd(b'S', b'S', 5, 5, 5, 4), 0);
    assert_eq!(gesvd(b'X', b'S', 5, 5, 5, 4), -1);
    assert_eq!(gesvd(b'S', b'X', 5, 5, 5, 4), -2);
    assert_eq!(gesvd(b'O', b'O', 5, 5, 5, 4), -2);
    assert_eq!(gesvd(b'S', b'S', -1, 5, 5, 4), -3);
    assert_eq!(gesvd(b'S', b'S', 5, 4, 5, 4), -6);
    assert_eq!(gesvd(b'A', b'S', 5, 5, 4, 4), -9);
    assert_eq!(gesvd(b'S', b'A', 5, 5, 5, 3), -11);
    assert_eq!(
        gesvd(b'O', b'N', 5, 5, 1, 1),
        0,
        "U and VT are not referenced"
    );
}

#[test]
fn svd_drivers_report_illegal_arguments() {
    svd_argument_case();
}
