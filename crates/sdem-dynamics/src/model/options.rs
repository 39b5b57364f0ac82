//! How a description is loaded: [`LoadOptions`], taken by every front end.

/// Options of loading a robot description (robot.toml or URDF). The default is the
/// documented loading policy (docs/urdf.md): what computes is loaded, questionable
/// input is a located warning, and no number of the file is changed.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LoadOptions {
    /// Turn every warning into an error (`--strict`), for users who want a
    /// physically consistent model or nothing. Notes (changes the user asked for)
    /// stay notes.
    pub strict: bool,
    /// Snap every rotation angle of the file (joint and inertial `rpy`, frame `rpy`,
    /// DH `alpha` and `theta`) that lies within this many radians of a multiple of
    /// π/2, but not on it, to that multiple (`--snap-angles TOL`); each change is
    /// reported as a note with its size. `None` (the default) changes nothing.
    pub snap_angles: Option<f64>,
}
