//! The denoiser on the GPU: [`crate::denoise`]'s a-trous passes as compute
//! passes (`shaders/denoise.wgsl`), from the renderer's accumulation buffer to
//! a denoised `array<vec4<f32>>` that stays on the GPU for the display pass
//! ([`super::DisplayTarget::resolve_denoised`]).
//!
//! How it works: `denoise_load` writes mean and variance of the mean into the
//! first of two ping-pong pairs of colour and variance buffers; each pass `i`
//! then runs `prefilter_variance` (into a third variance buffer) and
//! `atrous_step` (taps `2^i` apart) from one pair into the other, and the last
//! colour is copied into the denoised buffer: one command encoder, one submit.
//! Every pass has its own [`DenoiseParams`] uniform (a buffer written twice
//! before one submit would give both passes the second value). Below two frames
//! the passes are skipped and the denoised buffer holds the mean, as the CPU's
//! [`crate::denoise::denoise`] returns it.
//!
//! The GPU sums in f32 (Kahan-compensated sum, plain sum of squares), the CPU
//! reads the same sums into f64: the mean agrees to f32 rounding, the
//! variance of the mean to the rounding of `sum_sq / n - mean^2` (a relative
//! ~1e-7 of `mean^2`), so the two denoisers agree closely but not bit for bit
//! (`tests/gpu/gpu_denoise.rs` states the tolerance).

use super::gpu_types::DenoiseParams;
use super::renderer::GpuRenderer;
use super::resources::{check_size, copy_back, create_module};
use super::{GpuContext, GpuError, shaders};
use crate::denoise::{DenoiseSettings, ITERATIONS};
use crate::limits::WORKGROUP_SIZE;
use crate::output::RgbImage;

/// Buffers and pipelines that denoise one image size.
pub struct GpuDenoiser {
    ctx: GpuContext,
    width: u32,
    height: u32,
    params: Vec<wgpu::Buffer>,
    colour: [wgpu::Buffer; 2],
    variance: [wgpu::Buffer; 2],
    variance_filtered: wgpu::Buffer,
    denoised: wgpu::Buffer,
    load: wgpu::ComputePipeline,
    prefilter: wgpu::ComputePipeline,
    atrous: wgpu::ComputePipeline,
}

impl GpuDenoiser {
    /// A denoiser for `width` x `height` images on `ctx`.
    pub fn new(ctx: &GpuContext, width: u32, height: u32) -> Result<Self, GpuError> {
        let device = &ctx.device;
        let module = create_module(ctx, "denoise", shaders::denoise())?;
        let bytes = width as u64 * height as u64 * 16;
        check_size(ctx, format!("the denoiser's planes ({width} x {height} pixels)"), bytes)?;
        let plane = |label: &'static str| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: bytes.max(16),
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let (colour, variance, variance_filtered, denoised) = ctx.scoped("creating the denoiser's buffers", || {
            (
                [plane("denoise colour 0"), plane("denoise colour 1")],
                [plane("denoise variance 0"), plane("denoise variance 1")],
                plane("denoise variance filtered"),
                plane("denoised"),
            )
        })?;
        let params = (0..*ITERATIONS.end())
            .map(|_| {
                device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("denoise params"),
                    size: size_of::<DenoiseParams>() as u64,
                    usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                })
            })
            .collect();
        let pipeline = |entry: &'static str| {
            ctx.scoped("creating a denoise pipeline", || {
                device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(entry),
                    layout: None,
                    module: &module,
                    entry_point: Some(entry),
                    compilation_options: Default::default(),
                    cache: None,
                })
            })
            .map_err(|e| GpuError::Shader {
                module: "denoise",
                features: entry.into(),
                message: e.to_string(),
            })
        };
        Ok(Self {
            ctx: ctx.clone(),
            width,
            height,
            params,
            colour,
            variance,
            variance_filtered,
            denoised,
            load: pipeline("denoise_load")?,
            prefilter: pipeline("prefilter_variance")?,
            atrous: pipeline("atrous_step")?,
        })
    }

    /// Image size.
    pub fn size(&self) -> crate::frame::ImageSize {
        crate::frame::ImageSize::new(self.width, self.height)
    }

    /// The denoised image, `width * height` `vec4<f32>` (w unused), written by
    /// [`Self::run`].
    pub fn denoised_buffer(&self) -> &wgpu::Buffer {
        &self.denoised
    }

    /// Denoises `renderer`'s accumulation into [`Self::denoised_buffer`]
    /// (submitted, not waited for). `settings` are validated first.
    pub fn run(&self, renderer: &GpuRenderer, settings: &DenoiseSettings) -> Result<(), GpuError> {
        let invalid = |message: String| GpuError::Operation { operation: "denoise", message };
        settings.validate().map_err(|e| invalid(e.to_string()))?;
        let size = renderer.size();
        if (size.width, size.height) != (self.width, self.height) {
            return Err(invalid(format!(
                "image {} x {} does not fit the {} x {} denoiser",
                size.width, size.height, self.width, self.height
            )));
        }
        let frames = renderer.frames();
        let iterations = if frames < 2 { 0 } else { settings.iterations };
        for (i, buf) in self.params.iter().enumerate() {
            let p = DenoiseParams {
                width: self.width,
                height: self.height,
                frames,
                step_px: 1 << i,
                inv_strength_sq: 1.0 / (settings.strength * settings.strength),
                ..Default::default()
            };
            self.ctx.queue.write_buffer(buf, 0, bytemuck::bytes_of(&p));
        }
        self.ctx.scoped("denoising the image", || {
            let mut enc = self.ctx.device.create_command_encoder(&Default::default());
            let params = &self.params[0];
            let out = [&self.colour[0], &self.variance[0]];
            self.pass(&mut enc, &self.load, &[(0, params), (1, renderer.accum_buffer()), (5, out[0]), (6, out[1])]);
            for i in 0..iterations as usize {
                let (from, to) = (i % 2, 1 - i % 2);
                let (params, variance) = (&self.params[i], &self.variance[from]);
                self.pass(&mut enc, &self.prefilter, &[(0, params), (3, variance), (6, &self.variance_filtered)]);
                self.pass(
                    &mut enc,
                    &self.atrous,
                    &[
                        (0, params),
                        (2, &self.colour[from]),
                        (3, variance),
                        (4, &self.variance_filtered),
                        (5, &self.colour[to]),
                        (6, &self.variance[to]),
                    ],
                );
            }
            let last = &self.colour[iterations as usize % 2];
            enc.copy_buffer_to_buffer(last, 0, &self.denoised, 0, self.denoised.size());
            self.ctx.queue.submit([enc.finish()]);
        })
    }

    /// Records one dispatch of `pipeline` over the image with `buffers` bound
    /// at their binding numbers.
    fn pass(&self, enc: &mut wgpu::CommandEncoder, pipeline: &wgpu::ComputePipeline, buffers: &[(u32, &wgpu::Buffer)]) {
        let entries: Vec<wgpu::BindGroupEntry> = buffers
            .iter()
            .map(|(binding, buffer)| wgpu::BindGroupEntry { binding: *binding, resource: buffer.as_entire_binding() })
            .collect();
        let bind_group = self.ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("denoise"),
            layout: &pipeline.get_bind_group_layout(0),
            entries: &entries,
        });
        let mut pass = enc.begin_compute_pass(&Default::default());
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &bind_group, &[]);
        pass.dispatch_workgroups(self.width.div_ceil(WORKGROUP_SIZE), self.height.div_ceil(WORKGROUP_SIZE), 1);
    }

    /// Copies the denoised image back (tests, files): waits for the GPU.
    pub fn read_denoised(&self) -> Result<RgbImage, GpuError> {
        let bytes = self.width as u64 * self.height as u64 * 16;
        let data = copy_back(&self.ctx, "copying the denoised image back", bytes, |enc, staging| {
            enc.copy_buffer_to_buffer(&self.denoised, 0, staging, 0, bytes)
        })?;
        let texels: Vec<[f32; 4]> = bytemuck::pod_collect_to_vec(&data);
        let pixels = texels.iter().map(|t| glam::Vec3::new(t[0], t[1], t[2])).collect();
        Ok(RgbImage { width: self.width, height: self.height, pixels })
    }
}
