//! Readable text form: `0.4318*c2*s3 - 1.2*x3^2`.

use std::fmt;

use crate::names::Names;
use crate::poly::Poly;

/// Writes `p` with `names`. Coefficients use Rust's shortest round-trip form,
/// so the text parses back to the identical polynomial.
pub(crate) fn write_poly(f: &mut fmt::Formatter<'_>, p: &Poly, names: &Names) -> fmt::Result {
    if p.is_zero() {
        return f.write_str("0");
    }
    for (k, (c, m)) in p.terms().enumerate() {
        let negative = c.is_sign_negative();
        match (k, negative) {
            (0, true) => f.write_str("-")?,
            (0, false) => {}
            (_, true) => f.write_str(" - ")?,
            (_, false) => f.write_str(" + ")?,
        }
        let a = c.abs();
        let mut first = true;
        if a != 1.0 || m.is_one() {
            write!(f, "{a}")?;
            first = false;
        }
        for (v, e) in m.exponents() {
            if !first {
                f.write_str("*")?;
            }
            first = false;
            f.write_str(&names.name(v))?;
            if e != 1 {
                write!(f, "^{e}")?;
            }
        }
    }
    Ok(())
}

/// A [`Poly`] shown with custom [`Names`]; see [`Poly::display_with`].
pub struct PolyDisplay<'a> {
    poly: &'a Poly,
    names: &'a Names,
}

impl fmt::Display for PolyDisplay<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write_poly(f, self.poly, self.names)
    }
}

impl Poly {
    /// Displays the polynomial with the given variable names.
    pub fn display_with<'a>(&'a self, names: &'a Names) -> PolyDisplay<'a> {
        PolyDisplay { poly: self, names }
    }
}

impl fmt::Display for Poly {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write_poly(f, self, &Names::new())
    }
}
