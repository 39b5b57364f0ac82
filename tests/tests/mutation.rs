//! Randomised mutations of valid robot.toml files never panic the front end.
//!
//! Bytes and lines of the good inputs are deleted, duplicated, flipped and swapped
//! with a fixed-seed generator. Every mutant must give either a `Robot` that keeps
//! the IR's invariants or diagnostics with at least one error, and rendering them
//! must not panic either. `SDEM_MUTATIONS=<n>` runs n mutations instead of 400.

use std::fs;
use std::panic;
use std::path::Path;

use sdem_dynamics::model::{self, RenderOptions};
use sdem_dynamics::Robot;

struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        // xorshift64*
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

const BYTES: &[u8] = b"=[]{}\",.#\n 0123456789-+eE_abxyz";

fn mutate(text: &str, rng: &mut Rng) -> String {
    let mut bytes = text.as_bytes().to_vec();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let edits = 1 + rng.below(3);
    let mut by_lines = false;
    for _ in 0..edits {
        match rng.below(7) {
            0 if !bytes.is_empty() => {
                let at = rng.below(bytes.len());
                bytes.remove(at);
            }
            1 if !bytes.is_empty() => {
                let at = rng.below(bytes.len());
                bytes.insert(at, bytes[at]);
            }
            2 if !bytes.is_empty() => {
                let at = rng.below(bytes.len());
                bytes[at] = BYTES[rng.below(BYTES.len())];
            }
            3 if !bytes.is_empty() => {
                let at = rng.below(bytes.len());
                bytes[at] ^= 1 << rng.below(8);
            }
            4 if !lines.is_empty() => {
                by_lines = true;
                let at = rng.below(lines.len());
                lines.remove(at);
            }
            5 if !lines.is_empty() => {
                by_lines = true;
                let at = rng.below(lines.len());
                let line = lines[at].clone();
                lines.insert(rng.below(lines.len() + 1), line);
            }
            _ if lines.len() > 1 => {
                by_lines = true;
                let (a, b) = (rng.below(lines.len()), rng.below(lines.len()));
                lines.swap(a, b);
            }
            _ => {}
        }
    }
    if by_lines {
        lines.join("\n")
    } else {
        String::from_utf8_lossy(&bytes).into_owned()
    }
}

fn check_invariants(robot: &Robot) {
    assert!(!robot.bodies.is_empty());
    assert_eq!(robot.bodies.len(), robot.joints.len() + 1);
    for (k, j) in robot.joints.iter().enumerate() {
        assert_eq!(j.child, k + 1);
        assert!(j.parent < j.child);
        assert!((j.axis.norm() - 1.0).abs() < 1e-9);
    }
    for b in &robot.bodies {
        assert!(b.inertia.mass >= 0.0 && b.inertia.mass.is_finite());
    }
    for f in &robot.frames {
        assert!(f.body < robot.bodies.len());
    }
    for c in &robot.couplings {
        assert!(c.follower < robot.joints.len() && c.leader < robot.joints.len());
    }
    for l in &robot.loops {
        assert_ne!(robot.frames[l.frame_a].body, robot.frames[l.frame_b].body);
    }
}

#[test]
fn mutated_inputs_give_a_robot_or_a_diagnostic() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("in/good");
    let mut sources: Vec<_> = fs::read_dir(&dir)
        .expect("good inputs")
        .map(|e| e.expect("entry").path())
        .collect();
    sources.sort();
    let texts: Vec<String> = sources
        .iter()
        .map(|p| fs::read_to_string(p).expect("readable"))
        .collect();
    assert!(!texts.is_empty());
    let (mut accepted, mut rejected) = (0, 0);
    let count: u64 = std::env::var("SDEM_MUTATIONS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(400);
    for seed in 1..=count {
        let mut rng = Rng(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15));
        let text = mutate(&texts[seed as usize % texts.len()], &mut rng);
        let outcome = panic::catch_unwind(|| match model::from_toml_str("mutant.toml", &text) {
            Ok(loaded) => {
                check_invariants(&loaded.robot);
                let _ = loaded.warnings.render(RenderOptions::default());
                true
            }
            Err(diagnostics) => {
                assert!(diagnostics.has_errors(), "rejected without an error");
                let rendered = diagnostics.render(RenderOptions::default());
                assert!(rendered.contains("mutant.toml"), "{rendered}");
                false
            }
        });
        match outcome {
            Ok(true) => accepted += 1,
            Ok(false) => rejected += 1,
            Err(_) => panic!("seed {seed} panicked on:\n{text}"),
        }
    }
    eprintln!("accepted {accepted}, rejected {rejected}");
    // The mutations must exercise both outcomes, or the test proves little.
    assert!(
        accepted > 20 && rejected > 100,
        "accepted {accepted}, rejected {rejected}"
    );
}
