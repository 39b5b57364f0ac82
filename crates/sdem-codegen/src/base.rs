//! The base regressor `Y_b(q, q̇, q̈)` and the base parameters as runtime inputs.
//!
//! Not every standard inertial parameter moves the torques, and some move them only
//! in fixed combinations. The identifiable combinations, the base parameters
//! `π_b = K π`, are found numerically (sdem-num's `identify::BaseParameters`, which
//! sdem-codegen cannot depend on); the caller hands them over as plain data, a
//! [`BaseMap`]: the matrix `K` (base × standard) and, for each base parameter, the
//! standard parameter whose column of `Y` is its column of `Y_b` (`K` restricted to
//! those columns is the identity). Then `Y = Y_b K`, so `Y π = Y_b π_b` for all `π`,
//! and `Y_b` is a column selection of the symbolic regressor, optimised as a whole
//! like every other function.
//!
//! [`BaseMap::reduce`] checks `Y = Y_b K` on the polynomials themselves (every
//! coefficient, to [`BASE_TOLERANCE`] of the regressor's largest), so a map computed
//! for another robot, or with another parameter order, is refused rather than
//! generated into wrong code.
//!
//! Joint friction columns ([`crate::friction`]) are identifiable one by one: they
//! follow the base columns unchanged, so `π_b` is `K π`, then `F_v`, then `F_c` of the
//! joints with friction.

use sdem_dynamics::Robot;
use sdem_poly::Poly;

use crate::Result;

/// A base-parameter map that does not fit its regressor or is malformed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BaseMapError {
    /// The map's arrays disagree with its counts.
    #[error(
        "the base map has {coefficients} coefficients and {expressions} expressions for \
         {base} base × {standard} standard parameters"
    )]
    Shape {
        /// Entries of `K`.
        coefficients: usize,
        /// Symbolic expressions.
        expressions: usize,
        /// Base parameters.
        base: usize,
        /// Standard parameters.
        standard: usize,
    },
    /// An independent column is out of range.
    #[error("base parameter {base} names standard parameter {column} of {standard}")]
    Column {
        /// The base parameter.
        base: usize,
        /// The standard column it names.
        column: usize,
        /// Standard parameters.
        standard: usize,
    },
    /// `K` is not the identity on the independent columns.
    #[error("K is not the identity on the independent columns (K[{row}][{column}] = {value})")]
    NotIdentity {
        /// Row of `K`.
        row: usize,
        /// Column of `K`.
        column: usize,
        /// Its value.
        value: f64,
    },
    /// The regressor's columns do not match the map.
    #[error(
        "the base map is for {standard} standard parameters; the regressor has {columns} \
         columns ({friction} for friction)"
    )]
    Columns {
        /// Standard parameters of the map.
        standard: usize,
        /// Columns of the regressor.
        columns: usize,
        /// Of which friction.
        friction: usize,
    },
    /// `Y ≠ Y_b K`: the map was computed for another robot.
    #[error(
        "the base map does not reduce this regressor: row {row}, standard column {column} \
         differs from Y_b K by {difference:e} (computed for another robot?)"
    )]
    DoesNotReduce {
        /// Regressor row.
        row: usize,
        /// Standard column.
        column: usize,
        /// Largest coefficient of the difference.
        difference: f64,
    },
}

/// What computes a robot's base parameters for the [`crate::Builder`]: the numeric
/// side (sdem-num) lives outside sdem-codegen, so the caller supplies it.
/// `sdem::base::NumericBase` is one; any `Fn(&Robot) -> Result<BaseMap, E>` with an
/// error `E` is another.
pub trait BaseParameterSource {
    /// The base map of `robot` (its standard parameters in the regressor's order).
    fn base_map(&self, robot: &Robot) -> std::result::Result<BaseMap, SourceError>;
}

/// The error of a [`BaseParameterSource`]: whatever its numeric side returned.
pub type SourceError = Box<dyn std::error::Error + Send + Sync>;

impl<F, E> BaseParameterSource for F
where
    F: Fn(&Robot) -> std::result::Result<BaseMap, E>,
    E: Into<SourceError>,
{
    fn base_map(&self, robot: &Robot) -> std::result::Result<BaseMap, SourceError> {
        self(robot).map_err(Into::into)
    }
}

/// Relative tolerance of the check `Y = Y_b K`.
pub const BASE_TOLERANCE: f64 = 1e-6;

/// Which standard parameters make up the base parameters (plain data from the caller).
#[derive(Clone, Debug, PartialEq)]
pub struct BaseMap {
    /// For each base parameter, the standard parameter (column of `Y`) it is named after.
    pub independent: Vec<usize>,
    /// `K`, base × standard, row-major: `π_b = K π`.
    pub combination: Vec<f64>,
    /// The number of standard parameters (columns of `K`).
    pub standard: usize,
    /// Each base parameter as readable text (`Izz_link2 + 0.18645124 m_link3`), for the
    /// generated documentation.
    pub expressions: Vec<String>,
}

impl BaseMap {
    /// The number of base parameters.
    pub fn count(&self) -> usize {
        self.independent.len()
    }

    /// Checks the map's shape and that `K` is the identity on its independent columns.
    pub fn validate(&self) -> Result<()> {
        let (nb, p) = (self.count(), self.standard);
        if self.combination.len() != nb * p || self.expressions.len() != nb {
            return Err(BaseMapError::Shape {
                coefficients: self.combination.len(),
                expressions: self.expressions.len(),
                base: nb,
                standard: p,
            }
            .into());
        }
        for (k, &c) in self.independent.iter().enumerate() {
            if c >= p {
                return Err(BaseMapError::Column {
                    base: k,
                    column: c,
                    standard: p,
                }
                .into());
            }
            for (m, &d) in self.independent.iter().enumerate() {
                let want = if k == m { 1.0 } else { 0.0 };
                if self.combination[k * p + d] != want {
                    return Err(BaseMapError::NotIdentity {
                        row: k,
                        column: d,
                        value: self.combination[k * p + d],
                    }
                    .into());
                }
            }
        }
        Ok(())
    }

    /// `Y_b` (n × (nb + extra), row-major) from the regressor `y` (n × (p + extra)),
    /// whose last `extra` columns (friction) are kept as they are; fails unless
    /// `Y = Y_b K` on the first `p` columns.
    pub fn reduce(&self, y: &[Poly], n: usize, cols: usize, extra: usize) -> Result<Vec<Poly>> {
        self.validate()?;
        let (nb, p) = (self.count(), self.standard);
        if cols != p + extra || y.len() != n * cols {
            return Err(BaseMapError::Columns {
                standard: p,
                columns: cols,
                friction: extra,
            }
            .into());
        }
        let mut yb = Vec::with_capacity(n * (nb + extra));
        for i in 0..n {
            let row = &y[i * cols..(i + 1) * cols];
            yb.extend(self.independent.iter().map(|&c| row[c].clone()));
            yb.extend(row[p..].iter().cloned());
        }
        let largest = y
            .iter()
            .flat_map(|e| e.terms().map(|(c, _)| c.abs()))
            .fold(0.0, f64::max);
        for i in 0..n {
            for j in 0..p {
                let mut back = Poly::zero();
                for k in 0..nb {
                    let kk = self.combination[k * p + j];
                    if kk != 0.0 {
                        back.add_scaled(&yb[i * (nb + extra) + k], kk);
                    }
                }
                let diff = &back - &y[i * cols + j];
                let worst = diff.terms().map(|(c, _)| c.abs()).fold(0.0, f64::max);
                if worst > BASE_TOLERANCE * largest.max(1.0) {
                    return Err(BaseMapError::DoesNotReduce {
                        row: i,
                        column: j,
                        difference: worst,
                    }
                    .into());
                }
            }
        }
        Ok(yb)
    }
}

/// The base regressor of a robot: `Y_b`, n × `count` row-major, and the base
/// parameters' expressions (friction coefficients included).
#[derive(Clone, Debug, PartialEq)]
pub struct BaseOutputs {
    /// `Y_b`, row-major.
    pub regressor: Vec<Poly>,
    /// Its number of columns: base parameters, then friction coefficients.
    pub count: usize,
    /// For each column, the column of the regressor (`regressor`'s Y, friction
    /// columns included) it is.
    pub columns: Vec<usize>,
    /// Column k's parameter as text.
    pub expressions: Vec<String>,
}
