//! Snapping angles to multiples of π/2, when asked ([`LoadOptions::snap_angles`]).
//!
//! Robot descriptions often write π/2 as `1.5708` or `1.570796325`. sdem keeps
//! every number as written by default; with a tolerance `tol`, an angle `a` with
//! `|a − k·π/2| ≤ tol` for an integer `k` (and `a ≠ k·π/2`) becomes `k·π/2` — the
//! `f64` nearest to it — and a note names the angle, its old and new value and the
//! size of the change.
//!
//! [`LoadOptions::snap_angles`]: super::options::LoadOptions::snap_angles

use std::f64::consts::FRAC_PI_2;

use super::description::{Description, Geometry};
use super::diagnostic::{Diagnostic, Span};

/// `angle` snapped to the nearest multiple of π/2 when it lies within `tol` of it
/// and not on it.
pub fn snapped(angle: f64, tol: f64) -> Option<f64> {
    if !angle.is_finite() {
        return None;
    }
    let exact = (angle / FRAC_PI_2).round() * FRAC_PI_2;
    ((exact - angle).abs() <= tol && exact != angle).then_some(exact)
}

/// How a multiple of π/2 is written in notes: `0`, `π/2`, `-π`, `3π/2`, ….
fn multiple(value: f64) -> String {
    let k = (value / FRAC_PI_2).round() as i64;
    let (sign, k) = if k < 0 { ("-", -k) } else { ("", k) };
    match k {
        0 => "0".to_string(),
        1 => format!("{sign}π/2"),
        2 => format!("{sign}π"),
        k if k % 2 == 0 => format!("{sign}{}π", k / 2),
        k => format!("{sign}{k}π/2"),
    }
}

/// The names of the three `rpy` angles.
const RPY: [&str; 3] = ["roll", "pitch", "yaw"];

/// Snaps roll, pitch and yaw in place (see [`angles`]).
pub fn rpy(values: &mut [f64; 3], tol: f64, what: &str, span: Option<Span>) -> Vec<Diagnostic> {
    angles(values, &RPY, tol, what, span)
}

/// Snaps each of `values` in place, `names` naming them; one note per changed angle,
/// located at `span`. `what` names the place, e.g. "`rpy` of joint `elbow`".
pub fn angles(
    values: &mut [f64],
    names: &[&str],
    tol: f64,
    what: &str,
    span: Option<Span>,
) -> Vec<Diagnostic> {
    let mut notes = Vec::new();
    for (angle, name) in values.iter_mut().zip(names) {
        let Some(exact) = snapped(*angle, tol) else {
            continue;
        };
        notes.push(
            Diagnostic::note(format!(
                "{what}: {name} {:?} snapped to {}, a change of {:.1e} rad",
                *angle,
                multiple(exact),
                (exact - *angle).abs()
            ))
            .at(
                span.clone(),
                format!("{name} {:?} → {}", *angle, multiple(exact)),
            )
            .help("asked for by `--snap-angles`; without it sdem uses every angle as written"),
        );
        *angle = exact;
    }
    notes
}

/// Snaps the angles of a description as written (robot.toml): joint and frame `rpy`,
/// DH `alpha` and `theta`. Returns one note per change.
pub fn description(desc: &mut Description, tol: f64) -> Vec<Diagnostic> {
    let mut notes = Vec::new();
    for joint in &mut desc.joints {
        let name = &joint.name.value;
        match &mut joint.geometry {
            Geometry::Origin { rpy: r, .. } => notes.extend(rpy(
                &mut r.value,
                tol,
                &format!("`rpy` of joint `{name}`"),
                r.span.clone(),
            )),
            Geometry::Dh(p) | Geometry::ModifiedDh(p) => {
                let mut values = [p.value.alpha, p.value.theta];
                notes.extend(angles(
                    &mut values,
                    &["alpha", "theta"],
                    tol,
                    &format!("the DH parameters of joint `{name}`"),
                    p.span.clone(),
                ));
                [p.value.alpha, p.value.theta] = values;
            }
        }
    }
    for frame in &mut desc.frames {
        notes.extend(rpy(
            &mut frame.rpy.value,
            tol,
            &format!("`rpy` of frame `{}`", frame.name.value),
            frame.rpy.span.clone(),
        ));
    }
    notes
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    // Approximations of π/2 and π, as files write them, are what is tested.
    #[allow(clippy::approx_constant)]
    fn near_multiples_snap_and_others_stay() {
        assert_eq!(snapped(1.570796325, 1e-6), Some(FRAC_PI_2));
        assert_eq!(snapped(1.5708, 1e-4), Some(FRAC_PI_2));
        assert_eq!(snapped(1.5708, 1e-6), None);
        assert_eq!(snapped(-3.14159265, 1e-6), Some(-PI));
        assert_eq!(snapped(4.6e-8, 1e-6), Some(0.0));
        assert_eq!(snapped(FRAC_PI_2, 1e-6), None);
        assert_eq!(snapped(0.3, 0.1), None);
        assert_eq!(snapped(f64::NAN, 1.0), None);
        assert_eq!(multiple(-PI), "-π");
        assert_eq!(multiple(3.0 * FRAC_PI_2), "3π/2");
        assert_eq!(multiple(2.0 * PI), "2π");
    }
}
