//! The WGSL backend: one compute-shader module per robot, evaluating one state
//! per invocation over storage buffers.
//!
//! ```wgsl
//! struct Batch { count: u32 }
//! @group(0) @binding(0) var<uniform> batch: Batch;
//! @group(0) @binding(1) var<storage, read> inputs: array<f32>;
//! @group(0) @binding(2) var<storage, read_write> outputs: array<f32>;
//!
//! @compute @workgroup_size(64)
//! fn inverse_dynamics(@builtin(global_invocation_id) gid: vec3<u32>,
//!                     @builtin(num_workgroups) groups: vec3<u32>) { … }
//! ```
//!
//! Every function of the unit becomes an entry point with the same three
//! bindings, so one bind-group layout serves them all. A batch is laid out
//! state after state: state `s` of a function with input stride `I` (the sum of
//! its input lengths, `q` then `qd` then … in parameter order) reads
//! `inputs[s·I .. s·I + I]` and writes `outputs[s·O .. s·O + O]`, `O` being the
//! sum of its output lengths; matrices are row-major. [`writer::entry_points`]
//! gives these strides and offsets to a host program; the module's header
//! comment states them too.
//!
//! Scalars are `f32`: WGSL has no portable `f64`, so the writer takes no
//! precision. The code is the same straight-line program as the C and Rust
//! backends (sin/cos once per angle, forward dynamics through the unrolled
//! LᵀDL solve), evaluated in f32; callers finish the unit for f32 with
//! [`crate::passes::sum_order::apply`] first (the CLI and the [`crate::Builder`]
//! do), and the header comment states the accuracy to expect. Names from the input reach identifiers only through the
//! [`super::namer::Namer`] (avoiding [`keywords::is_reserved`]) and comments only
//! as printable ASCII with no `/*` or `*/`.

pub mod keywords;
pub mod writer;

pub use writer::{entry_points, write, EntryPoint, Field};

/// The default number of invocations per workgroup.
pub const DEFAULT_WORKGROUP_SIZE: u32 = 64;

/// The largest workgroup size every WebGPU device supports
/// (`maxComputeInvocationsPerWorkgroup` and `maxComputeWorkgroupSizeX` default limits).
pub const MAX_WORKGROUP_SIZE: u32 = 256;

/// Options of the WGSL backend.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Options {
    /// Invocations per workgroup, 1 to [`MAX_WORKGROUP_SIZE`] (default 64).
    pub workgroup_size: u32,
    /// The file stem; default: the robot's name. Mangled either way.
    pub name: Option<String>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            workgroup_size: DEFAULT_WORKGROUP_SIZE,
            name: None,
        }
    }
}
