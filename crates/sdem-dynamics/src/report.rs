//! What a derivation did: per output group, how many polynomials and terms it
//! produced and how long it took; and the progress events a front end may show.

use std::fmt;
use std::time::Duration;

use crate::poly_matrix::PolyMatrix;

/// A group of outputs derived together.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum OutputGroup {
    /// Joint transforms and joint twists (always derived).
    Kinematics,
    /// The mass matrix `D(q)`.
    MassMatrix,
    /// The Coriolis/centrifugal vector `h(q, q̇)` (and the `h_ikm` tensor if asked).
    Coriolis,
    /// The gravity vector `g(q)`.
    Gravity,
    /// The inverse dynamics `τ = D q̈ + h + g`.
    InverseDynamics,
    /// Forward kinematics and Jacobians of frames.
    Frames,
    /// The identification regressor `Y(q, q̇, q̈)`.
    Regressor,
    /// Loop-closure equations `Φ`, `Φ_q`, `γ`.
    Loops,
}

impl OutputGroup {
    /// A short lowercase name.
    pub fn name(self) -> &'static str {
        match self {
            OutputGroup::Kinematics => "kinematics",
            OutputGroup::MassMatrix => "mass matrix",
            OutputGroup::Coriolis => "coriolis",
            OutputGroup::Gravity => "gravity",
            OutputGroup::InverseDynamics => "inverse dynamics",
            OutputGroup::Frames => "frames",
            OutputGroup::Regressor => "regressor",
            OutputGroup::Loops => "loops",
        }
    }
}

/// A progress event: `done` of `total` steps of `group` are finished.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Progress {
    /// The group being derived.
    pub group: OutputGroup,
    /// Steps finished.
    pub done: usize,
    /// Steps in the group.
    pub total: usize,
}

/// Statistics of one output group.
#[derive(Clone, Debug, PartialEq)]
pub struct GroupReport {
    /// The group.
    pub group: OutputGroup,
    /// Number of polynomials produced (matrix entries counted one by one).
    pub outputs: usize,
    /// Total number of terms over those polynomials.
    pub terms: usize,
    /// Wall time spent.
    pub time: Duration,
}

/// Statistics of a whole derivation, groups in the order they ran.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct DeriveReport {
    /// One entry per derived group.
    pub groups: Vec<GroupReport>,
    /// Wall time of the whole derivation. The regressor runs beside the other
    /// groups, so this is less than [`DeriveReport::total_time`] when it is derived.
    pub wall: Duration,
}

impl DeriveReport {
    /// The entry for `group`, if it was derived.
    pub fn group(&self, group: OutputGroup) -> Option<&GroupReport> {
        self.groups.iter().find(|g| g.group == group)
    }

    /// Total terms over all groups.
    pub fn total_terms(&self) -> usize {
        self.groups.iter().map(|g| g.terms).sum()
    }

    /// The sum of the groups' times (more than [`DeriveReport::wall`] where
    /// groups ran at the same time).
    pub fn total_time(&self) -> Duration {
        self.groups.iter().map(|g| g.time).sum()
    }

    pub(crate) fn push(
        &mut self,
        group: OutputGroup,
        outputs: usize,
        terms: usize,
        time: Duration,
    ) {
        self.groups.push(GroupReport {
            group,
            outputs,
            terms,
            time,
        });
    }

    /// Adds `group`'s line for the matrix `m`: its entries and terms.
    pub(crate) fn push_matrix(&mut self, group: OutputGroup, m: &PolyMatrix, time: Duration) {
        self.push(group, m.rows() * m.cols(), m.term_count(), time);
    }
}

impl fmt::Display for DeriveReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{:<18} {:>9} {:>11} {:>11}",
            "group", "outputs", "terms", "time ms"
        )?;
        for g in &self.groups {
            writeln!(
                f,
                "{:<18} {:>9} {:>11} {:>11.3}",
                g.group.name(),
                g.outputs,
                g.terms,
                g.time.as_secs_f64() * 1e3
            )?;
        }
        write!(
            f,
            "{:<18} {:>9} {:>11} {:>11.3}",
            "total",
            self.groups.iter().map(|g| g.outputs).sum::<usize>(),
            self.total_terms(),
            self.wall.as_secs_f64() * 1e3
        )
    }
}
