//! What the pass table says of a pass ([`PassInfo`]) and the optimisation levels
//! ([`OptLevel`]): the vocabulary every pass and lowering uses, apart from the
//! pipeline that runs them, so that lowerings can name their rows without
//! depending on the pipeline.

/// A pass's name and what it does, for the pass table and the statistics.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PassInfo {
    /// Short name (`fold`, `cse`, …).
    pub name: &'static str,
    /// One line: what it does.
    pub purpose: &'static str,
    /// The lowest optimisation level that runs it.
    pub level: OptLevel,
}

/// How hard to optimise.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub enum OptLevel {
    /// No passes: literal lowering.
    O0,
    /// Cleanups: merging, symmetry, constant folding, dead code.
    O1,
    /// Everything (the default).
    #[default]
    O2,
}

impl std::str::FromStr for OptLevel {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s.trim_start_matches('-') {
            "O0" | "0" => Ok(OptLevel::O0),
            "O1" | "1" => Ok(OptLevel::O1),
            "O2" | "2" => Ok(OptLevel::O2),
            other => Err(format!("unknown optimisation level {other:?} (O0, O1, O2)")),
        }
    }
}
