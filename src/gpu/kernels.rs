//! Runs the small WGSL kernels of `shaders/kernels.wgsl` (random numbers, phase
//! function, noise) on input buffers, so tests can compare the GPU's values with
//! the Rust functions they port.
//!
//! How it works: each call uploads the inputs as `vec4<u32>` (floats by their
//! bits), dispatches one thread per input, and reads the `vec4<f32>` outputs
//! back. The scene uniform supplies the noise parameters.

use super::gpu_types::SceneParams;
use super::resources::{copy_back, create_module};
use super::{GpuContext, GpuError};
use crate::gpu::wgsl_code::WgslCode;
use crate::rng::SamplerKind;
use wgpu::util::DeviceExt;

/// A kernel of shaders/kernels.wgsl.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kernel {
    /// in (pixel, frame, seed, stream) -> numbers 0, 1, 7, 123456 of the stream.
    Rng,
    /// in (g, cos) as f32 bits -> HG in x.
    Phase,
    /// in a point as f32 bits -> (Perlin, fBm, noise density in a sphere).
    Noise,
    /// in (ray_dir, g) as f32 bits -> the HG sample for numbers 0 and 1 of
    /// stream 0 of pixel (thread index, frame 0, seed 0).
    SampleHg,
    /// in (pixel index, x | y << 16, frame, seed) -> numbers 0 and 37 of
    /// `STREAM_CAMERA` and pair 0 of `STREAM_PIXEL`, by this sampler.
    Sampler(SamplerKind),
}

impl Kernel {
    fn entry_point(self) -> &'static str {
        match self {
            Kernel::Rng => "rng_kernel",
            Kernel::Phase => "phase_kernel",
            Kernel::Noise => "noise_kernel",
            Kernel::SampleHg => "sample_kernel",
            Kernel::Sampler(_) => "sampler_kernel",
        }
    }
}

/// Runs `kernel` over `inputs` with the noise permutation `perm` and scene
/// uniforms `scene`.
pub fn run_kernel(
    ctx: &GpuContext,
    kernel: Kernel,
    inputs: &[[u32; 4]],
    perm: &[u32; 256],
    scene: &SceneParams,
) -> Result<Vec<[f32; 4]>, GpuError> {
    let device = &ctx.device;
    let module = create_module(ctx, "kernels", super::shaders::kernels())?;
    let constants: Vec<(&str, f64)> = match kernel {
        Kernel::Sampler(kind) => vec![(SamplerKind::WGSL_NAME, f64::from(kind.wgsl_code()))],
        _ => Vec::new(),
    };
    let pipeline = ctx
        .scoped("creating a test kernel", || {
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(kernel.entry_point()),
                layout: None,
                module: &module,
                entry_point: Some(kernel.entry_point()),
                compilation_options: wgpu::PipelineCompilationOptions { constants: &constants, ..Default::default() },
                cache: None,
            })
        })
        .map_err(|e| GpuError::Shader {
            module: "kernels",
            features: kernel.entry_point().into(),
            message: e.to_string(),
        })?;
    let n = inputs.len().max(1);
    let bytes = (n * 16) as u64;
    let mut padded = inputs.to_vec();
    padded.resize(n, [0; 4]);
    let init = |label, contents: &[u8], usage| {
        device.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some(label), contents, usage })
    };
    let input = init("kernel in", bytemuck::cast_slice(&padded), wgpu::BufferUsages::STORAGE);
    let output = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("kernel out"),
        size: bytes,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let perm_buf = init("perm", bytemuck::cast_slice(perm), wgpu::BufferUsages::STORAGE);
    let scene_buf = init("scene", bytemuck::bytes_of(scene), wgpu::BufferUsages::UNIFORM);
    let mask = crate::rng::blue_noise::mask_u32();
    let mask_buf = init("blue-noise mask", bytemuck::cast_slice(&mask), wgpu::BufferUsages::STORAGE);
    ctx.scoped("running a test kernel", || {
        // The automatic layout keeps only the bindings this entry point uses.
        let layout = pipeline.get_bind_group_layout(0);
        let all = [(0, &input), (1, &output), (2, &perm_buf), (3, &scene_buf), (4, &mask_buf)];
        // rng.wgsl reads the mask in a branch on SAMPLER: statically used by
        // every kernel that draws numbers, whatever the sampler.
        let used: &[u32] = match kernel {
            Kernel::Phase => &[0, 1],
            Kernel::Rng | Kernel::SampleHg | Kernel::Sampler(_) => &[0, 1, 4],
            Kernel::Noise => &[0, 1, 2, 3],
        };
        let entries: Vec<_> = all
            .iter()
            .filter(|(b, _)| used.contains(b))
            .map(|(b, buf)| wgpu::BindGroupEntry { binding: *b, resource: buf.as_entire_binding() })
            .collect();
        let bind_group =
            device.create_bind_group(&wgpu::BindGroupDescriptor { label: None, layout: &layout, entries: &entries });
        let mut enc = device.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_compute_pass(&Default::default());
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &bind_group, &[]);
            pass.dispatch_workgroups((n as u32).div_ceil(crate::limits::KERNEL_WORKGROUP_SIZE), 1, 1);
        }
        ctx.queue.submit([enc.finish()]);
    })?;
    let data = copy_back(ctx, "reading a test kernel's output", bytes, |enc, staging| {
        enc.copy_buffer_to_buffer(&output, 0, staging, 0, bytes)
    })?;
    let mut out: Vec<[f32; 4]> = bytemuck::pod_collect_to_vec(&data);
    out.truncate(inputs.len());
    Ok(out)
}
