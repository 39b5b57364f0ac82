//! The configuration `sdem view --q` draws: `joint=value` pairs, comma-separated,
//! radians for revolute joints and metres for prismatic ones. Joints not named are
//! at 0; coupling followers take the value their coupling gives them.

use sdem_dynamics::Robot;

use super::{Result, ViewError};

/// A checked configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct Configuration {
    /// One value per independent coordinate, in the robot's coordinate order.
    pub q: Vec<f64>,
    /// Notes for the user (a value outside the joint's limits), one line each.
    pub warnings: Vec<String>,
}

/// Parses `text` (`j1=0.3,j2=-0.7`; empty for q = 0) for `robot`.
///
/// ```
/// use sdem_cli::view::config;
/// use sdem_num::fixtures;
///
/// let robot = fixtures::planar_two_link(1.0, 0.8, 2.0, 1.5);
/// let names: Vec<&str> = robot.joints.iter().map(|j| j.name.as_str()).collect();
/// let c = config::parse(&robot, &format!("{}=0.5", names[1])).unwrap();
/// assert_eq!(c.q, vec![0.0, 0.5]);
/// assert!(config::parse(&robot, "nope=1").is_err());
/// ```
pub fn parse(robot: &Robot, text: &str) -> Result<Configuration> {
    let coordinates = robot.independent_joints();
    let mut q = vec![0.0; coordinates.len()];
    let mut set = vec![false; coordinates.len()];
    let mut warnings = Vec::new();
    for entry in text.split(',').map(str::trim).filter(|e| !e.is_empty()) {
        let Some((name, value)) = entry.split_once('=') else {
            return Err(ViewError::Malformed(entry.to_string()));
        };
        let (name, value) = (name.trim(), value.trim());
        if name.is_empty() {
            return Err(ViewError::Malformed(entry.to_string()));
        }
        let Some(joint) = robot.joints.iter().position(|j| j.name == name) else {
            let known: Vec<&str> = coordinates
                .iter()
                .map(|&j| robot.joints[j].name.as_str())
                .collect();
            return Err(ViewError::UnknownJoint {
                name: name.to_string(),
                known: known.join(", "),
            });
        };
        if let Some(c) = robot.couplings.iter().find(|c| c.follower == joint) {
            return Err(ViewError::Follower {
                name: name.to_string(),
                leader: robot.joints[c.leader].name.clone(),
            });
        }
        let x: f64 = match value.parse() {
            Ok(x) if f64::is_finite(x) => x,
            _ => {
                return Err(ViewError::BadValue {
                    name: name.to_string(),
                    value: value.to_string(),
                })
            }
        };
        let k = coordinates
            .iter()
            .position(|&j| j == joint)
            .expect("a joint that is not a follower is a coordinate");
        if set[k] {
            return Err(ViewError::Duplicate(name.to_string()));
        }
        set[k] = true;
        q[k] = x;
        let limits = robot.joints[joint].limits;
        let below = limits.lower.is_some_and(|l| x < l);
        let above = limits.upper.is_some_and(|u| x > u);
        if below || above {
            let bound = |b: Option<f64>| b.map_or("-".to_string(), |b| format!("{b}"));
            warnings.push(format!(
                "joint `{name}` = {x} is outside its limits [{}, {}]",
                bound(limits.lower),
                bound(limits.upper)
            ));
        }
    }
    Ok(Configuration { q, warnings })
}

#[cfg(test)]
mod tests {
    use super::*;
    use sdem_num::fixtures;

    fn two_link() -> (Robot, String, String) {
        let robot = fixtures::planar_two_link(1.0, 0.8, 2.0, 1.5);
        let a = robot.joints[0].name.clone();
        let b = robot.joints[1].name.clone();
        (robot, a, b)
    }

    #[test]
    fn values_land_on_their_coordinates() {
        let (robot, a, b) = two_link();
        let c = parse(&robot, &format!(" {b} = -0.25 , {a}=1e-1 ")).unwrap();
        assert_eq!(c.q, vec![0.1, -0.25]);
        assert!(c.warnings.is_empty());
        assert_eq!(parse(&robot, "").unwrap().q, vec![0.0, 0.0]);
    }

    #[test]
    fn bad_entries_are_named() {
        let (robot, a, _) = two_link();
        let e = parse(&robot, "elbow=1").unwrap_err().to_string();
        assert!(e.contains("`elbow`") && e.contains(&a), "{e}");
        let e = parse(&robot, &format!("{a}=fast")).unwrap_err().to_string();
        assert!(e.contains("`fast`"), "{e}");
        let e = parse(&robot, &format!("{a}=inf")).unwrap_err();
        assert!(matches!(e, ViewError::BadValue { .. }));
        let e = parse(&robot, &format!("{a}=1,{a}=2")).unwrap_err();
        assert!(matches!(e, ViewError::Duplicate(_)));
        assert!(matches!(
            parse(&robot, "0.3").unwrap_err(),
            ViewError::Malformed(_)
        ));
        assert!(matches!(
            parse(&robot, "=0.3").unwrap_err(),
            ViewError::Malformed(_)
        ));
    }

    #[test]
    fn a_coupling_follower_is_refused_naming_its_leader() {
        let robot = fixtures::random_coupled_tree(3, 5);
        let c = robot.couplings.first().expect("the fixture has couplings");
        let follower = robot.joints[c.follower].name.clone();
        let leader = robot.joints[c.leader].name.clone();
        let e = parse(&robot, &format!("{follower}=0.1")).unwrap_err();
        assert_eq!(
            e.to_string(),
            format!("--q sets joint `{follower}`, which follows `{leader}` (a coupling); set `{leader}` instead")
        );
        assert_eq!(parse(&robot, "").unwrap().q.len(), robot.dof());
    }
}
