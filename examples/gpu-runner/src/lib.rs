//! Runs the compute kernels of sdem's WGSL backend with wgpu: a headless
//! device, a module compiled inside an error scope, f32 inputs uploaded for a
//! batch of states, an entry point dispatched, the outputs read back.
//!
//! The generated module (`sdem build robot.toml --target wgsl`) gives every
//! function an entry point with three bindings in group 0: the batch size
//! (uniform), the inputs and the outputs (storage buffers of `f32`, state after
//! state with the strides the module's header comment states). A [`Kernel`]
//! needs the entry point's name, its two strides and its workgroup size:
//! exactly what `sdem_codegen::backend::wgsl::entry_points` reports.
//!
//! ```no_run
//! use sdem_gpu_runner::{Gpu, KernelSpec};
//!
//! # fn main() -> sdem_gpu_runner::Result<()> {
//! let gpu = Gpu::new()?; // Err(Error::NoAdapter) on a machine without one
//! println!("adapter: {}", gpu.adapter_name());
//! let module = gpu.compile(&std::fs::read_to_string("out/puma560.wgsl").unwrap())?;
//! let gravity = module.kernel(&KernelSpec {
//!     entry_point: "gravity".into(),
//!     input_stride: 6,  // q
//!     output_stride: 6, // g
//!     workgroup_size: 64,
//! })?;
//! let q = vec![0.0f32; 6 * 1000]; // 1,000 states
//! let g = gravity.run(&q)?;       // 6 * 1,000 values
//! # let _ = g;
//! # Ok(())
//! # }
//! ```
//!
//! Every wgpu call that can fail validation runs inside an error scope, so a
//! bad module or an oversized batch comes back as an [`Error`], never as wgpu's
//! default panic. `WGPU_BACKEND` (`vulkan`, `gl`, …) selects the backend as in
//! any wgpu program; on a machine without a GPU, Mesa's lavapipe
//! (`mesa-vulkan-drivers`) is a software Vulkan adapter.
#![deny(missing_docs)]

use std::future::Future;

use wgpu::util::DeviceExt as _;

/// Why a GPU operation failed.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// No adapter (GPU or software) could be found.
    #[error("no GPU adapter: {0}")]
    NoAdapter(String),
    /// The adapter refused to create a device.
    #[error("creating the device: {0}")]
    Device(String),
    /// The WGSL module did not compile (the message is wgpu's diagnostic).
    #[error("compiling the WGSL module: {0}")]
    Shader(String),
    /// The entry point could not be made into a pipeline.
    #[error("entry point {entry_point:?}: {message}")]
    Pipeline {
        /// The entry point.
        entry_point: String,
        /// wgpu's message.
        message: String,
    },
    /// The inputs do not fit the kernel's stride.
    #[error("{len} input floats are not a whole number of states of {stride}")]
    Stride {
        /// Floats given.
        len: usize,
        /// Floats per state.
        stride: usize,
    },
    /// A buffer would exceed the device's limits.
    #[error("a buffer of {bytes} bytes exceeds the device limit of {limit} bytes")]
    TooLarge {
        /// The size asked for.
        bytes: u64,
        /// The device's largest storage binding.
        limit: u64,
    },
    /// Uploading, dispatching or reading back failed.
    #[error("running the kernel: {0}")]
    Run(String),
}

/// Results of the runner.
pub type Result<T> = std::result::Result<T, Error>;

/// The bindings of every generated entry point (group 0): batch size, inputs, outputs.
pub const BINDING_BATCH: u32 = 0;
/// The input storage buffer's binding.
pub const BINDING_INPUTS: u32 = 1;
/// The output storage buffer's binding.
pub const BINDING_OUTPUTS: u32 = 2;

/// The most workgroups a dispatch may have in one dimension (WebGPU's default limit).
const MAX_GROUPS_PER_DIMENSION: u32 = 65_535;

fn wait<F: Future>(f: F) -> F::Output {
    pollster::block_on(f)
}

/// A headless device and its queue.
#[derive(Debug)]
pub struct Gpu {
    device: wgpu::Device,
    queue: wgpu::Queue,
    info: wgpu::AdapterInfo,
    layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
}

impl Gpu {
    /// The default adapter (high-performance preference, no surface), or the
    /// backend `WGPU_BACKEND` names; the device gets the adapter's own limits so
    /// large batches fit. [`Error::NoAdapter`] when there is none.
    pub fn new() -> Result<Self> {
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let adapter = wait(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            ..Default::default()
        }))
        .map_err(|e| Error::NoAdapter(e.to_string()))?;
        let info = adapter.get_info();
        let (device, queue) = wait(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("sdem-gpu-runner"),
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(|e| Error::Device(e.to_string()))?;
        let storage = |binding, read_only| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("sdem batch"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: BINDING_BATCH,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
                storage(BINDING_INPUTS, true),
                storage(BINDING_OUTPUTS, false),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("sdem batch"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        Ok(Gpu {
            device,
            queue,
            info,
            layout,
            pipeline_layout,
        })
    }

    /// The adapter's name (`llvmpipe (LLVM 15.0.6, 256 bits)` for lavapipe).
    pub fn adapter_name(&self) -> &str {
        &self.info.name
    }

    /// Everything wgpu says about the adapter (backend, device type, driver).
    pub fn adapter_info(&self) -> &wgpu::AdapterInfo {
        &self.info
    }

    /// The largest storage buffer binding the device accepts, in bytes.
    pub fn max_binding_bytes(&self) -> u64 {
        let limits = self.device.limits();
        limits
            .max_storage_buffer_binding_size
            .min(limits.max_buffer_size)
    }

    /// Compiles a WGSL module; a diagnostic comes back as [`Error::Shader`].
    pub fn compile(&self, source: &str) -> Result<Module<'_>> {
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = self
            .device
            .create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("sdem module"),
                source: wgpu::ShaderSource::Wgsl(source.into()),
            });
        if let Some(e) = wait(scope.pop()) {
            return Err(Error::Shader(e.to_string()));
        }
        Ok(Module { gpu: self, module })
    }
}

/// A compiled module.
#[derive(Debug)]
pub struct Module<'g> {
    gpu: &'g Gpu,
    module: wgpu::ShaderModule,
}

/// What the runner needs to know about an entry point.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct KernelSpec {
    /// The entry point's name.
    pub entry_point: String,
    /// Input floats per state.
    pub input_stride: usize,
    /// Output floats per state.
    pub output_stride: usize,
    /// The `@workgroup_size` the module declares for it.
    pub workgroup_size: u32,
}

impl<'g> Module<'g> {
    /// The pipeline of one entry point.
    pub fn kernel(&self, spec: &KernelSpec) -> Result<Kernel<'g>> {
        let device = &self.gpu.device;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(&spec.entry_point),
            layout: Some(&self.gpu.pipeline_layout),
            module: &self.module,
            entry_point: Some(&spec.entry_point),
            compilation_options: Default::default(),
            cache: None,
        });
        if let Some(e) = wait(scope.pop()) {
            return Err(Error::Pipeline {
                entry_point: spec.entry_point.clone(),
                message: e.to_string(),
            });
        }
        if spec.workgroup_size == 0 || spec.output_stride == 0 {
            return Err(Error::Pipeline {
                entry_point: spec.entry_point.clone(),
                message: "workgroup size and output stride must be positive".into(),
            });
        }
        Ok(Kernel {
            gpu: self.gpu,
            pipeline,
            spec: spec.clone(),
        })
    }
}

/// One entry point, ready to dispatch.
#[derive(Debug)]
pub struct Kernel<'g> {
    gpu: &'g Gpu,
    pipeline: wgpu::ComputePipeline,
    spec: KernelSpec,
}

/// A batch of states uploaded for one kernel: its buffers live on the device,
/// so it can be dispatched repeatedly (timings) and read back.
#[derive(Debug)]
pub struct Batch<'k> {
    kernel: &'k Kernel<'k>,
    states: usize,
    bind_group: wgpu::BindGroup,
    outputs: wgpu::Buffer,
    staging: wgpu::Buffer,
}

fn bytes_of(values: &[f32]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_ne_bytes()).collect()
}

impl<'g> Kernel<'g> {
    /// The kernel's description.
    pub fn spec(&self) -> &KernelSpec {
        &self.spec
    }

    /// Uploads `inputs` (`input_stride` floats per state, states back to back).
    pub fn upload(&self, inputs: &[f32]) -> Result<Batch<'_>> {
        let spec = &self.spec;
        if spec.input_stride == 0 || !inputs.len().is_multiple_of(spec.input_stride) {
            return Err(Error::Stride {
                len: inputs.len(),
                stride: spec.input_stride,
            });
        }
        let states = inputs.len() / spec.input_stride;
        let count = u32::try_from(states).map_err(|_| Error::TooLarge {
            bytes: states as u64,
            limit: u32::MAX as u64,
        })?;
        let limit = self.gpu.max_binding_bytes();
        let out_bytes = (states * spec.output_stride * 4) as u64;
        // A binding may not be empty: pad to one float.
        let in_bytes = (inputs.len().max(1) * 4) as u64;
        for bytes in [in_bytes, out_bytes] {
            if bytes > limit {
                return Err(Error::TooLarge { bytes, limit });
            }
        }
        let device = &self.gpu.device;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let memory = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let mut uniform = [0u8; 16];
        uniform[..4].copy_from_slice(&count.to_ne_bytes());
        let batch = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("sdem batch size"),
            contents: &uniform,
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let input = if inputs.is_empty() {
            bytes_of(&[0.0])
        } else {
            bytes_of(inputs)
        };
        let input = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("sdem inputs"),
            contents: &input,
            usage: wgpu::BufferUsages::STORAGE,
        });
        let out_size = out_bytes.max(4);
        let outputs = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("sdem outputs"),
            size: out_size,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let staging = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("sdem readback"),
            size: out_size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("sdem batch"),
            layout: &self.gpu.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: BINDING_BATCH,
                    resource: batch.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: BINDING_INPUTS,
                    resource: input.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: BINDING_OUTPUTS,
                    resource: outputs.as_entire_binding(),
                },
            ],
        });
        let oom = wait(memory.pop());
        let invalid = wait(scope.pop());
        if let Some(e) = oom.or(invalid) {
            return Err(Error::Run(e.to_string()));
        }
        Ok(Batch {
            kernel: self,
            states,
            bind_group,
            outputs,
            staging,
        })
    }

    /// The most states one [`Batch`] may hold: its input and output buffers must each
    /// fit the device's largest storage binding.
    pub fn max_states(&self) -> usize {
        let stride = self.spec.input_stride.max(self.spec.output_stride).max(1);
        let by_binding = self.gpu.max_binding_bytes() / (4 * stride as u64);
        usize::try_from(by_binding)
            .unwrap_or(usize::MAX)
            .min(u32::MAX as usize)
            .max(1)
    }

    /// Uploads, dispatches and reads back: `output_stride` floats per state. A batch
    /// larger than [`Kernel::max_states`] runs in consecutive chunks of that size.
    pub fn run(&self, inputs: &[f32]) -> Result<Vec<f32>> {
        self.run_in_chunks(inputs, self.max_states())
    }

    /// [`Kernel::run`] with at most `chunk_states` states (clamped to
    /// [`Kernel::max_states`]) per upload and dispatch; the outputs are concatenated in
    /// state order.
    pub fn run_in_chunks(&self, inputs: &[f32], chunk_states: usize) -> Result<Vec<f32>> {
        let stride = self.spec.input_stride;
        if stride == 0 || !inputs.len().is_multiple_of(stride) {
            return Err(Error::Stride {
                len: inputs.len(),
                stride,
            });
        }
        let chunk = chunk_states.clamp(1, self.max_states());
        if inputs.len() <= chunk * stride {
            let batch = self.upload(inputs)?;
            batch.dispatch()?;
            return batch.read();
        }
        let mut out = Vec::with_capacity(inputs.len() / stride * self.spec.output_stride);
        for part in inputs.chunks(chunk * stride) {
            let batch = self.upload(part)?;
            batch.dispatch()?;
            out.extend(batch.read()?);
        }
        Ok(out)
    }
}

/// The workgroup grid for `states` states: `(x, y)` with `x ≤ 65,535`.
pub fn grid(states: usize, workgroup_size: u32) -> (u32, u32) {
    let groups = states.div_ceil(workgroup_size as usize);
    if groups == 0 {
        return (0, 0);
    }
    let x = groups.min(MAX_GROUPS_PER_DIMENSION as usize);
    (x as u32, groups.div_ceil(x) as u32)
}

impl Batch<'_> {
    /// The number of states.
    pub fn states(&self) -> usize {
        self.states
    }

    /// Runs the kernel over every state and waits until the device is done.
    pub fn dispatch(&self) -> Result<()> {
        let gpu = self.kernel.gpu;
        let (x, y) = grid(self.states, self.kernel.spec.workgroup_size);
        let scope = gpu.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("sdem dispatch"),
            });
        if x > 0 {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some(&self.kernel.spec.entry_point),
                timestamp_writes: None,
            });
            pass.set_pipeline(&self.kernel.pipeline);
            pass.set_bind_group(0, &self.bind_group, &[]);
            pass.dispatch_workgroups(x, y, 1);
        }
        gpu.queue.submit([encoder.finish()]);
        if let Some(e) = wait(scope.pop()) {
            return Err(Error::Run(e.to_string()));
        }
        gpu.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| Error::Run(e.to_string()))?;
        Ok(())
    }

    /// Copies the outputs back: `output_stride` floats per state.
    pub fn read(&self) -> Result<Vec<f32>> {
        let gpu = self.kernel.gpu;
        let floats = self.states * self.kernel.spec.output_stride;
        if floats == 0 {
            return Ok(Vec::new());
        }
        let scope = gpu.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("sdem readback"),
            });
        encoder.copy_buffer_to_buffer(&self.outputs, 0, &self.staging, 0, None);
        gpu.queue.submit([encoder.finish()]);
        let (tx, rx) = std::sync::mpsc::channel();
        self.staging
            .slice(..)
            .map_async(wgpu::MapMode::Read, move |r| {
                let _ = tx.send(r);
            });
        gpu.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| Error::Run(e.to_string()))?;
        if let Some(e) = wait(scope.pop()) {
            return Err(Error::Run(e.to_string()));
        }
        rx.recv()
            .map_err(|e| Error::Run(e.to_string()))?
            .map_err(|e| Error::Run(e.to_string()))?;
        let values = {
            let view = self
                .staging
                .slice(..)
                .get_mapped_range()
                .map_err(|e| Error::Run(e.to_string()))?;
            view[..floats * 4]
                .chunks_exact(4)
                .map(|b| f32::from_ne_bytes([b[0], b[1], b[2], b[3]]))
                .collect()
        };
        self.staging.unmap();
        Ok(values)
    }
}

#[cfg(test)]
mod tests {
    use super::grid;

    #[test]
    fn the_grid_covers_every_state_within_the_dimension_limit() {
        assert_eq!(grid(0, 64), (0, 0));
        assert_eq!(grid(1, 64), (1, 1));
        assert_eq!(grid(4096, 64), (64, 1));
        assert_eq!(grid(65_535 * 64, 64), (65_535, 1));
        let (x, y) = grid(65_535 * 64 + 1, 64);
        assert_eq!((x, y), (65_535, 2));
        for (states, wg) in [(1_000_000, 64), (10_000_000, 64), (5, 1), (70_000_000, 256)] {
            let (x, y) = grid(states, wg);
            assert!(x <= 65_535);
            assert!(x as usize * y as usize * wg as usize >= states);
        }
    }
}
