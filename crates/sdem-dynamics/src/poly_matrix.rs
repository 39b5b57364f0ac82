//! Dense matrices of polynomials (row-major), the shape of most model outputs.

use nalgebra::DMatrix;
use sdem_poly::{Point, Poly};

/// A dense `rows × cols` matrix of polynomials, row-major.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct PolyMatrix {
    rows: usize,
    cols: usize,
    data: Vec<Poly>,
}

impl PolyMatrix {
    /// A matrix of zeros.
    pub fn zeros(rows: usize, cols: usize) -> PolyMatrix {
        PolyMatrix {
            rows,
            cols,
            data: vec![Poly::zero(); rows * cols],
        }
    }

    /// A column vector.
    pub fn column(entries: Vec<Poly>) -> PolyMatrix {
        PolyMatrix {
            rows: entries.len(),
            cols: 1,
            data: entries,
        }
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Number of columns.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// The entry at `(r, c)`; panics when out of range, like slice indexing.
    pub fn get(&self, r: usize, c: usize) -> &Poly {
        assert!(r < self.rows && c < self.cols, "index out of range");
        &self.data[r * self.cols + c]
    }

    /// The entry at `(r, c)`, mutably; panics when out of range.
    pub fn get_mut(&mut self, r: usize, c: usize) -> &mut Poly {
        assert!(r < self.rows && c < self.cols, "index out of range");
        &mut self.data[r * self.cols + c]
    }

    /// The entries in row-major order.
    pub fn entries(&self) -> &[Poly] {
        &self.data
    }

    /// Mutable entries in row-major order.
    pub fn entries_mut(&mut self) -> &mut [Poly] {
        &mut self.data
    }

    /// Total number of terms over all entries.
    pub fn term_count(&self) -> usize {
        self.data.iter().map(Poly::len).sum()
    }

    /// The numeric matrix at point `p`.
    pub fn eval(&self, p: &Point) -> DMatrix<f64> {
        DMatrix::from_fn(self.rows, self.cols, |r, c| self.get(r, c).eval(p))
    }

    /// Applies `f` to every entry.
    pub fn map(&self, mut f: impl FnMut(&Poly) -> Poly) -> PolyMatrix {
        PolyMatrix {
            rows: self.rows,
            cols: self.cols,
            data: self.data.iter().map(&mut f).collect(),
        }
    }
}

impl std::ops::Index<(usize, usize)> for PolyMatrix {
    type Output = Poly;
    fn index(&self, (r, c): (usize, usize)) -> &Poly {
        self.get(r, c)
    }
}

impl std::ops::IndexMut<(usize, usize)> for PolyMatrix {
    fn index_mut(&mut self, (r, c): (usize, usize)) -> &mut Poly {
        self.get_mut(r, c)
    }
}
