//! TREE-SDEM's term-matrix export.

use crate::poly::Poly;
use crate::var::Var;

/// A polynomial as TREE-SDEM's term matrix: one row per term (in canonical
/// order), each row `[coefficient, e_0, e_1, …]` where `e_k` is the exponent
/// of `columns[k]`.
#[derive(Clone, Debug, PartialEq)]
pub struct TermMatrix {
    /// The variable of each exponent column (column `k + 1` of a row).
    pub columns: Vec<Var>,
    /// The rows: coefficient first, then one exponent per column.
    pub rows: Vec<Vec<f64>>,
}

/// Why a term matrix could not be built.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum TermMatrixError {
    /// A variable of the polynomial has no column.
    #[error("variable {0:?} occurs in the polynomial but has no column")]
    MissingColumn(Var),
}

/// TREE-SDEM's column layout for `n_trig` trig pairs and `n_plain` plain
/// variables: `c_0, s_0, c_1, s_1, …, c_{n-1}, s_{n-1}`, then `x_0 … x_{m-1}`.
pub fn tree_sdem_columns(n_trig: u16, n_plain: u16) -> Vec<Var> {
    (0..n_trig)
        .flat_map(|i| [Var::Cos(i), Var::Sin(i)])
        .chain((0..n_plain).map(Var::Plain))
        .collect()
}

impl Poly {
    /// The term matrix with the given exponent columns (see [`TermMatrix`]
    /// and [`tree_sdem_columns`] for TREE-SDEM's layout). Every variable that
    /// occurs must have a column; columns of absent variables hold zeros.
    pub fn term_matrix(&self, columns: &[Var]) -> Result<TermMatrix, TermMatrixError> {
        if let Some(v) = self.vars().into_iter().find(|v| !columns.contains(v)) {
            return Err(TermMatrixError::MissingColumn(v));
        }
        let rows = self
            .terms()
            .map(|(c, m)| {
                std::iter::once(c)
                    .chain(columns.iter().map(|&v| m.exponent(v) as f64))
                    .collect()
            })
            .collect();
        Ok(TermMatrix {
            columns: columns.to_vec(),
            rows,
        })
    }
}
