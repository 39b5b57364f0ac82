//! The BLAS routines against direct sums on random inputs: every option character (in
//! both cases), padded leading dimensions, positive and negative increments, `α = 0`,
//! `β = 0` over a NaN output (which must not be read), empty dimensions; unreferenced
//! triangles and padding must come back untouched, and illegal arguments must leave the
//! output as it was.

// Index loops read as the matrix formulas they check.
#![allow(clippy::needless_range_loop)]

mod common;

use sdem_lapack::ffi::{dgemm_, dgemv_, dsymv_, dsyr2k_, dsyrk_};
/// The element type of the exported routines.
type T = f64;

use common::{ch, max_diff, tolerance, Float, Padded, Rng};

/// `(α, β)` for case `i`: the special values BLAS treats apart, then random ones.
fn scalars(choice: usize, rng: &mut Rng) -> (f64, f64) {
    match choice {
        0 => (1.0, 0.0),
        1 => (1.0, 1.0),
        2 => (0.0, rng.signed()),
        3 => (rng.signed(), 0.0),
        4 => (0.0, 1.0),
        _ => (rng.signed(), rng.signed()),
    }
}

fn transposes(c: u8) -> bool {
    c.eq_ignore_ascii_case(&b'T') || c.eq_ignore_ascii_case(&b'C')
}

/// The output before the call: random, or NaN everywhere when `β = 0` (never read).
fn output<T: Float>(rows: usize, cols: usize, beta: f64, rng: &mut Rng) -> Padded<T> {
    let pad = rng.int(0, 2);
    if beta == 0.0 {
        Padded::sentinel(rows, cols, pad)
    } else {
        Padded::random(rows, cols, pad, rng)
    }
}

/// `α P + β C₀` where `β C₀` is left out for `β = 0`.
fn update<T: Float>(p: &[Vec<f64>], alpha: f64, beta: f64, c0: &Padded<T>) -> Vec<Vec<f64>> {
    (0..c0.rows)
        .map(|i| {
            (0..c0.cols)
                .map(|j| {
                    let before = if beta == 0.0 { 0.0 } else { beta * c0.at(i, j) };
                    let product = if p.is_empty() || p[0].is_empty() {
                        0.0
                    } else {
                        p[i][j]
                    };
                    alpha * product + before
                })
                .collect()
        })
        .collect()
}

fn gemm_case() {
    let mut rng = Rng::new(11);
    for case in 0..400 {
        let (m, n, k) = (rng.int(0, 9), rng.int(0, 9), rng.int(0, 9));
        let ta = [b'N', b'T', b'c', b'n'][case % 4];
        let tb = [b'N', b't', b'T', b'C'][(case / 4) % 4];
        let (alpha, beta) = scalars(rng.int(0, 5), &mut rng);
        let op_a = Padded::<T>::random(m, k, rng.int(0, 2), &mut rng);
        let op_b = Padded::<T>::random(k, n, rng.int(0, 2), &mut rng);
        let a = if transposes(ta) {
            op_a.transposed()
        } else {
            op_a.clone()
        };
        let b = if transposes(tb) {
            op_b.transposed()
        } else {
            op_b.clone()
        };
        let mut c = output::<T>(m, n, beta, &mut rng);
        let want = update(&common::product(&op_a, &op_b), alpha, beta, &c);
        let (mi, ni, ki) = (m as i32, n as i32, k as i32);
        let (al, be) = (T::of(alpha), T::of(beta));
        unsafe {
            dgemm_(
                &ch(ta),
                &ch(tb),
                &mi,
                &ni,
                &ki,
                &al,
                a.ptr(),
                &a.ld(),
                b.ptr(),
                &b.ld(),
                &be,
                c.ptr_mut(),
                &c.ld(),
            );
        }
        let d = max_diff(&c, &want);
        assert!(
            d <= tolerance::<T>(k, 1.0),
            "gemm {ta} {tb} {m}×{n}×{k} α={alpha} β={beta}: {d}",
            ta = ta as char,
            tb = tb as char
        );
        assert!(c.padding_intact(), "gemm wrote outside C");
    }
}

#[test]
fn gemm_against_direct_computation() {
    gemm_case();
}

/// A random `n × n` output with NaN outside the `uplo` triangle (and inside it when
/// `β = 0`).
fn triangle_output<T: Float>(n: usize, upper: bool, beta: f64, rng: &mut Rng) -> Padded<T> {
    let mut c = output::<T>(n, n, beta, rng);
    for j in 0..n {
        for i in 0..n {
            if (upper && i > j) || (!upper && i < j) {
                c.set(i, j, T::sentinel());
            }
        }
    }
    c
}

/// The referenced triangle against `want`, and NaN left everywhere else.
fn check_triangle<T: Float>(c: &Padded<T>, want: &[Vec<f64>], upper: bool, tol: f64, what: &str) {
    for j in 0..c.cols {
        for i in 0..c.rows {
            let referenced = if upper { i <= j } else { i >= j };
            if referenced {
                let d = (c.at(i, j) - want[i][j]).abs();
                assert!(d <= tol, "{what}: C[{i}][{j}] off by {d}");
            } else {
                assert!(
                    c.at(i, j).is_nan(),
                    "{what}: wrote C[{i}][{j}] outside the triangle"
                );
            }
        }
    }
    assert!(c.padding_intact(), "{what}: wrote outside C");
}

fn syrk_case() {
    let mut rng = Rng::new(12);
    for case in 0..300 {
        let (n, k) = (rng.int(0, 9), rng.int(0, 9));
        let uplo = [b'U', b'L', b'u', b'l'][case % 4];
        let trans = [b'N', b'T', b'C'][(case / 4) % 3];
        let upper = uplo.eq_ignore_ascii_case(&b'U');
        let (alpha, beta) = scalars(rng.int(0, 5), &mut rng);
        let op_a = Padded::<T>::random(n, k, rng.int(0, 2), &mut rng);
        let a = if transposes(trans) {
            op_a.transposed()
        } else {
            op_a.clone()
        };
        let mut c = triangle_output::<T>(n, upper, beta, &mut rng);
        let want = update(&common::product(&op_a, &op_a.transposed()), alpha, beta, &c);
        let (ni, ki) = (n as i32, k as i32);
        let (al, be) = (T::of(alpha), T::of(beta));
        unsafe {
            dsyrk_(
                &ch(uplo),
                &ch(trans),
                &ni,
                &ki,
                &al,
                a.ptr(),
                &a.ld(),
                &be,
                c.ptr_mut(),
                &c.ld(),
            );
        }
        let what = format!(
            "syrk {} {} n={n} k={k} α={alpha} β={beta}",
            uplo as char, trans as char
        );
        check_triangle(&c, &want, upper, tolerance::<T>(k, 1.0), &what);
    }
}

#[test]
fn syrk_against_direct_computation() {
    syrk_case();
}

fn syr2k_case() {
    let mut rng = Rng::new(13);
    for case in 0..300 {
        let (n, k) = (rng.int(0, 9), rng.int(0, 9));
        let uplo = [b'U', b'L', b'u', b'l'][case % 4];
        let trans = [b'N', b'T', b'C'][(case / 4) % 3];
        let upper = uplo.eq_ignore_ascii_case(&b'U');
        let (alpha, beta) = scalars(rng.int(0, 5), &mut rng);
        let op_a = Padded::<T>::random(n, k, rng.int(0, 2), &mut rng);
        let op_b = Padded::<T>::random(n, k, rng.int(0, 2), &mut rng);
        let (a, b) = if transposes(trans) {
            (op_a.transposed(), op_b.transposed())
        } else {
            (op_a.clone(), op_b.clone())
        };
        let mut c = triangle_output::<T>(n, upper, beta, &mut rng);
        let ab = common::product(&op_a, &op_b.transposed());
        let sum: Vec<Vec<f64>> = (0..n)
            .map(|i| (0..n).map(|j| ab[i][j] + ab[j][i]).collect())
            .collect();
        let want = update(&sum, alpha, beta, &c);
        let (ni, ki) = (n as i32, k as i32);
        let (al, be) = (T::of(alpha), T::of(beta));
        unsafe {
            dsyr2k_(
                &ch(uplo),
                &ch(trans),
                &ni,
                &ki,
                &al,
                a.ptr(),
                &a.ld(),
                b.ptr(),
                &b.ld(),
                &be,
                c.ptr_mut(),
                &c.ld(),
            );
        }
        let what = format!(
            "syr2k {} {} n={n} k={k} α={alpha} β={beta}",
            uplo as char, trans as char
        );
        check_triangle(&c, &want, upper, tolerance::<T>(2 * k, 1.0), &what);
    }
}

#[test]
fn syr2k_against_direct_computation() {
    syr2k_case();
}

/// A BLAS vector of `len` elements `inc` apart, NaN between them; element `i` at BLAS's
/// position for `inc`.
struct Vector<T> {
    data: Vec<T>,
    inc: i32,
    len: usize,
}

impl<T: Float> Vector<T> {
    fn new(values: &[f64], inc: i32) -> Self {
        let len = values.len();
        let step = inc.unsigned_abs() as usize;
        let mut data = vec![T::sentinel(); (len.max(1) - 1) * step + 1];
        let mut v = Vector {
            data: Vec::new(),
            inc,
            len,
        };
        for (i, &x) in values.iter().enumerate() {
            data[v.position(i)] = T::of(x);
        }
        v.data = data;
        v
    }
    fn position(&self, i: usize) -> usize {
        let step = self.inc.unsigned_abs() as usize;
        if self.inc > 0 {
            i * step
        } else {
            (self.len - 1 - i) * step
        }
    }
    fn get(&self, i: usize) -> f64 {
        self.data[self.position(i)].to()
    }
    /// Whether every element between the vector's elements is still NaN.
    fn gaps_intact(&self) -> bool {
        let used: Vec<usize> = (0..self.len).map(|i| self.position(i)).collect();
        self.data
            .iter()
            .enumerate()
            .all(|(p, x)| used.contains(&p) || x.to().is_nan())
    }
}

fn random_values(len: usize, nan: bool, rng: &mut Rng) -> Vec<f64> {
    (0..len)
        .map(|_| if nan { f64::NAN } else { rng.signed() })
        .collect()
}

fn gemv_case() {
    let mut rng = Rng::new(14);
    let increments = [1, 2, -1, -3];
    for case in 0..400 {
        let (m, n) = (rng.int(0, 9), rng.int(0, 9));
        let trans = [b'N', b'T', b'c', b'n'][case % 4];
        let (incx, incy) = (increments[(case / 4) % 4], increments[(case / 16) % 4]);
        let (alpha, beta) = scalars(rng.int(0, 5), &mut rng);
        let a = Padded::<T>::random(m, n, rng.int(0, 2), &mut rng);
        let op_a = if transposes(trans) {
            a.transposed()
        } else {
            a.clone()
        };
        let x_values = random_values(op_a.cols, false, &mut rng);
        let y_values = random_values(op_a.rows, beta == 0.0, &mut rng);
        let x = Vector::<T>::new(&x_values, incx);
        let mut y = Vector::<T>::new(&y_values, incy);
        let want: Vec<f64> = (0..op_a.rows)
            .map(|i| {
                let ax: f64 = (0..op_a.cols).map(|j| op_a.at(i, j) * x_values[j]).sum();
                alpha * ax + if beta == 0.0 { 0.0 } else { beta * y.get(i) }
            })
            .collect();
        let (mi, ni) = (m as i32, n as i32);
        let (al, be) = (T::of(alpha), T::of(beta));
        unsafe {
            dgemv_(
                &ch(trans),
                &mi,
                &ni,
                &al,
                a.ptr(),
                &a.ld(),
                x.data.as_ptr(),
                &incx,
                &be,
                y.data.as_mut_ptr(),
                &incy,
            );
        }
        for (i, w) in want.iter().enumerate() {
            let d = (y.get(i) - w).abs();
            let what = format!(
                "gemv {} {m}×{n} incx={incx} incy={incy} α={alpha} β={beta}",
                trans as char
            );
            // m = 0 or n = 0 is a quick return: y is left as it was.
            if m == 0 || n == 0 {
                let before = T::of(y_values[i]).to();
                let same = y.get(i) == before || (y.get(i).is_nan() && before.is_nan());
                assert!(same, "{what}: changed y");
            } else {
                assert!(
                    d <= tolerance::<T>(op_a.cols, 1.0),
                    "{what}: y[{i}] off by {d}"
                );
            }
        }
        assert!(y.gaps_intact(), "gemv wrote between y's elements");
    }
}

#[test]
fn gemv_against_direct_computation() {
    gemv_case();
}

fn symv_case() {
    let mut rng = Rng::new(15);
    let increments = [1, 3, -1, -2];
    for case in 0..300 {
        let n = rng.int(0, 9);
        let uplo = [b'U', b'L', b'u', b'l'][case % 4];
        let upper = uplo.eq_ignore_ascii_case(&b'U');
        let (incx, incy) = (increments[(case / 4) % 4], increments[(case / 16) % 4]);
        let (alpha, beta) = scalars(rng.int(0, 5), &mut rng);
        let full = Padded::<T>::random(n, n, 0, &mut rng);
        let symmetric = |i: usize, j: usize| full.at(i.min(j), i.max(j));
        let a = Padded::<T>::from_fn(n, n, rng.int(0, 2), |i, j| {
            let referenced = if upper { i <= j } else { i >= j };
            if referenced {
                symmetric(i, j)
            } else {
                f64::NAN
            }
        });
        let x_values = random_values(n, false, &mut rng);
        let y_values = random_values(n, beta == 0.0, &mut rng);
        let x = Vector::<T>::new(&x_values, incx);
        let mut y = Vector::<T>::new(&y_values, incy);
        let want: Vec<f64> = (0..n)
            .map(|i| {
                let ax: f64 = (0..n).map(|j| symmetric(i, j) * x_values[j]).sum();
                alpha * ax + if beta == 0.0 { 0.0 } else { beta * y.get(i) }
            })
            .collect();
        let ni = n as i32;
        let (al, be) = (T::of(alpha), T::of(beta));
        unsafe {
            dsymv_(
                &ch(uplo),
                &ni,
                &al,
                a.ptr(),
                &a.ld(),
                x.data.as_ptr(),
                &incx,
                &be,
                y.data.as_mut_ptr(),
                &incy,
            );
        }
        for (i, w) in want.iter().enumerate() {
            let d = (y.get(i) - w).abs();
            assert!(
                d <= tolerance::<T>(n, 1.0),
                "symv {} n={n} incx={incx} incy={incy} α={alpha} β={beta}: y[{i}] off by {d}",
                uplo as char
            );
        }
        assert!(y.gaps_intact(), "symv wrote between y's elements");
    }
}

#[test]
fn symv_against_direct_computation() {
    symv_case();
}

/// An illegal argument leaves the output untouched (the routine reports it on standard
/// error and returns).
#[test]
fn illegal_arguments_compute_nothing() {
    let a = Padded::<f64>::from_fn(3, 3, 0, |i, j| (i + j) as f64);
    let fresh = || Padded::<f64>::from_fn(3, 3, 0, |i, j| (10 * i + j) as f64);
    let (three, two, minus) = (3, 2, -1);
    let (one, zero) = (1.0, 0.0);
    type Call<'a> = Box<dyn Fn(&mut Padded<f64>) + 'a>;
    let calls: [(&str, Call); 6] = [
        (
            "gemm transa",
            Box::new(|c| unsafe {
                dgemm_(
                    &ch(b'X'),
                    &ch(b'N'),
                    &three,
                    &three,
                    &three,
                    &one,
                    a.ptr(),
                    &three,
                    a.ptr(),
                    &three,
                    &zero,
                    c.ptr_mut(),
                    &three,
                )
            }),
        ),
        (
            "gemm ldc",
            Box::new(|c| unsafe {
                dgemm_(
                    &ch(b'N'),
                    &ch(b'N'),
                    &three,
                    &three,
                    &three,
                    &one,
                    a.ptr(),
                    &three,
                    a.ptr(),
                    &three,
                    &zero,
                    c.ptr_mut(),
                    &two,
                )
            }),
        ),
        (
            "gemm k",
            Box::new(|c| unsafe {
                dgemm_(
                    &ch(b'N'),
                    &ch(b'N'),
                    &three,
                    &three,
                    &minus,
                    &one,
                    a.ptr(),
                    &three,
                    a.ptr(),
                    &three,
                    &zero,
                    c.ptr_mut(),
                    &three,
                )
            }),
        ),
        (
            "syrk trans",
            Box::new(|c| unsafe {
                dsyrk_(
                    &ch(b'U'),
                    &ch(b'X'),
                    &three,
                    &three,
                    &one,
                    a.ptr(),
                    &three,
                    &zero,
                    c.ptr_mut(),
                    &three,
                )
            }),
        ),
        (
            "syr2k lda",
            Box::new(|c| unsafe {
                dsyr2k_(
                    &ch(b'L'),
                    &ch(b'N'),
                    &three,
                    &three,
                    &one,
                    a.ptr(),
                    &two,
                    a.ptr(),
                    &three,
                    &zero,
                    c.ptr_mut(),
                    &three,
                )
            }),
        ),
        (
            "symv incx",
            Box::new(|c| unsafe {
                let zero_inc = 0;
                dsymv_(
                    &ch(b'U'),
                    &three,
                    &one,
                    a.ptr(),
                    &three,
                    a.ptr(),
                    &zero_inc,
                    &zero,
                    c.ptr_mut(),
                    &zero_inc,
                )
            }),
        ),
    ];
    for (what, call) in calls {
        let mut c = fresh();
        call(&mut c);
        assert_eq!(c.data, fresh().data, "{what}: the output changed");
    }
}
