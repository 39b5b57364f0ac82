//! Operator overloads: `+ - *` and unary `-` for every owned/borrowed
//! combination, compound assignment, and scaling by `f64`.

use std::ops::{Add, AddAssign, Mul, MulAssign, Neg, Sub, SubAssign};

use crate::poly::Poly;

macro_rules! binary {
    ($trait:ident, $method:ident, $body:expr) => {
        impl $trait<&Poly> for &Poly {
            type Output = Poly;
            fn $method(self, rhs: &Poly) -> Poly {
                let f: fn(&Poly, &Poly) -> Poly = $body;
                f(self, rhs)
            }
        }
        impl $trait<Poly> for &Poly {
            type Output = Poly;
            fn $method(self, rhs: Poly) -> Poly {
                $trait::$method(self, &rhs)
            }
        }
        impl $trait<&Poly> for Poly {
            type Output = Poly;
            fn $method(self, rhs: &Poly) -> Poly {
                $trait::$method(&self, rhs)
            }
        }
        impl $trait<Poly> for Poly {
            type Output = Poly;
            fn $method(self, rhs: Poly) -> Poly {
                $trait::$method(&self, &rhs)
            }
        }
    };
}

binary!(Add, add, |a, b| Poly::combine(a, 1.0, b, 1.0));
binary!(Sub, sub, |a, b| Poly::combine(a, 1.0, b, -1.0));
binary!(Mul, mul, Poly::product);

impl Neg for &Poly {
    type Output = Poly;
    fn neg(self) -> Poly {
        self.scale(-1.0)
    }
}

impl Neg for Poly {
    type Output = Poly;
    fn neg(self) -> Poly {
        self.scale(-1.0)
    }
}

impl AddAssign<&Poly> for Poly {
    fn add_assign(&mut self, rhs: &Poly) {
        self.add_scaled(rhs, 1.0);
    }
}

impl AddAssign<Poly> for Poly {
    fn add_assign(&mut self, rhs: Poly) {
        self.add_scaled(&rhs, 1.0);
    }
}

impl SubAssign<&Poly> for Poly {
    fn sub_assign(&mut self, rhs: &Poly) {
        self.add_scaled(rhs, -1.0);
    }
}

impl SubAssign<Poly> for Poly {
    fn sub_assign(&mut self, rhs: Poly) {
        self.add_scaled(&rhs, -1.0);
    }
}

impl MulAssign<&Poly> for Poly {
    fn mul_assign(&mut self, rhs: &Poly) {
        *self = &*self * rhs;
    }
}

impl MulAssign<Poly> for Poly {
    fn mul_assign(&mut self, rhs: Poly) {
        *self = &*self * &rhs;
    }
}

impl Mul<f64> for &Poly {
    type Output = Poly;
    fn mul(self, k: f64) -> Poly {
        self.scale(k)
    }
}

impl Mul<f64> for Poly {
    type Output = Poly;
    fn mul(self, k: f64) -> Poly {
        self.scale(k)
    }
}

impl Mul<&Poly> for f64 {
    type Output = Poly;
    fn mul(self, p: &Poly) -> Poly {
        p.scale(self)
    }
}

impl Mul<Poly> for f64 {
    type Output = Poly;
    fn mul(self, p: Poly) -> Poly {
        p.scale(self)
    }
}

impl MulAssign<f64> for Poly {
    fn mul_assign(&mut self, k: f64) {
        *self = self.scale(k);
    }
}

impl From<f64> for Poly {
    fn from(c: f64) -> Poly {
        Poly::constant(c)
    }
}

impl std::iter::Sum for Poly {
    fn sum<I: Iterator<Item = Poly>>(iter: I) -> Poly {
        let mut acc = Poly::zero();
        for p in iter {
            acc += &p;
        }
        acc
    }
}
