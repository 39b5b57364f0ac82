//! The host's code generator: Cranelift's native target with sdem's settings,
//! built once per process.

use std::sync::OnceLock;

use cranelift_codegen::isa::OwnedTargetIsa;
use cranelift_codegen::settings::{self, Configurable};

use crate::{Error, Result};

/// The native target and what it offers.
pub(crate) struct Native {
    /// Cranelift's description of the host.
    pub isa: OwnedTargetIsa,
    /// Whether it has a fused multiply-add instruction.
    pub fma: bool,
}

/// The host's target, or why Cranelift cannot generate code for it.
pub(crate) fn native() -> Result<&'static Native> {
    static NATIVE: OnceLock<std::result::Result<Native, String>> = OnceLock::new();
    NATIVE
        .get_or_init(build)
        .as_ref()
        .map_err(|m| Error::Unsupported(m.clone()))
}

/// Settings, as measured by the `jit_speed` bench on the 7-joint arm:
/// - no mid-end optimisation (`opt_level` none): the programs are optimised DAGs
///   already (common subexpressions shared, constants folded), so Cranelift's
///   e-graph pass finds nothing to speed up, and compiling takes about 20% less;
/// - the backtracking register allocator: the single-pass one compiles another
///   25% faster but its code spills so much that it runs 2–3× slower;
/// - no IR verifier (the programs are verified before translation; it doubles
///   compile time).
fn build() -> std::result::Result<Native, String> {
    let mut flags = settings::builder();
    for (name, value) in [
        ("opt_level", "none"),
        ("regalloc_algorithm", "backtracking"),
        ("enable_verifier", "false"),
        ("is_pic", "false"),
    ] {
        flags.set(name, value).map_err(|e| e.to_string())?;
    }
    let isa = cranelift_native::builder()
        .map_err(str::to_string)?
        .finish(settings::Flags::new(flags))
        .map_err(|e| e.to_string())?;
    // x86-64 says whether it has FMA3; the other Cranelift targets (aarch64,
    // riscv64, s390x) always have a fused multiply-add.
    let fma = isa
        .isa_flags()
        .iter()
        .find(|v| v.name == "has_fma")
        .and_then(|v| v.as_bool())
        .unwrap_or(isa.name() != "x64");
    Ok(Native { isa, fma })
}
