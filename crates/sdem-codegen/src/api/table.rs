//! The one pass table: every row a [`Report`] can hold, in the order reports,
//! `sdem build --print-pass-stats` ([`legend`]) and the docs list them. The
//! pipeline's passes come first in the order [`crate::Pipeline`] runs them,
//! then the route choices ([`super::routes`]) and the lowerings and
//! derivatives they compare. It lives above `passes`, `lower` and `diff`
//! because it names rows of all three.

use crate::passes::{self, PassInfo, Report};
use crate::{diff, lower};

/// Every row a report can hold: the pipeline's passes, then the comparisons
/// between a function's candidate routes and forms ([`super::routes`]).
pub const TABLE: [PassInfo; 20] = [
    passes::merge::INFO,
    passes::structure::INFO,
    passes::trig::INFO,
    passes::factor::INFO,
    passes::fold::INFO,
    passes::cse::INFO,
    passes::dce::INFO,
    passes::schedule::INFO,
    passes::sum_order::INFO,
    super::routes::LAGRANGE_EULER,
    lower::rnea::INFO,
    lower::crba::INFO,
    lower::aba::INFO,
    lower::floating::INFO,
    diff::tangent::INFO,
    diff::adjoint::INFO,
    diff::tangent::JDOT_INFO,
    lower::kinematics::INFO,
    lower::potential::INFO,
    lower::regressor::INFO,
];

/// The rows of [`TABLE`] that `reports` use, one line each (`name: purpose`).
pub fn legend(reports: &[Report]) -> String {
    let used = |info: &PassInfo| {
        reports
            .iter()
            .any(|r| r.passes.iter().any(|p| p.info.name == info.name))
    };
    let mut s = String::from("passes:\n");
    for info in TABLE.iter().filter(|i| used(i)) {
        s.push_str(&format!("  {:<14} {}\n", info.name, info.purpose));
    }
    s
}
