//! The progressive GPU renderer: a scene's buffers, its specialised pipeline and
//! the accumulation buffer.
//!
//! How it works: [`GpuRenderer::new`] uploads
//! [`SceneParams`](super::gpu_types::SceneParams), the density grid and the
//! baked light-depth grid (a 16-byte placeholder where a scene has none:
//! bindings cannot be empty), the noise permutation, and a zeroed
//! [`AccumPixel`] buffer. Frame indices live in a ring of [`FRAME_SLOTS`] uniform
//! slots read through a dynamic offset, so [`GpuRenderer::submit_frames`] records
//! many frames in one submission. Pipelines are created on first use per
//! [`KernelFeatures`] (decided in the core, turned into constants by
//! [`super::pipeline_constants`]) and kept, so switching a scene's features back
//! and forth does not recompile. Changing the scene re-uploads only what changed
//! (the uniforms always, grids when they are other grids) and clears the
//! accumulation (and the order layers of `orders.rs`, when asked for). The
//! renderer is driven through [`crate::backend::ProgressiveRenderer`]
//! (implemented in `backend/gpu.rs`).
//!
//! Where the pieces are: this file holds the buffers and the pipeline cache of
//! one renderer, which change together; the bind group layout, the bind group
//! and the majorant upload are in `bindings.rs`, the timestamp queries in
//! `timestamps.rs`, the uniforms in `scene_params.rs`, shared helpers in
//! `resources.rs`.

use super::bindings::{self, majorant_buffer};
use super::density_data::DensitySources;
use super::gpu_types::{AccumPixel, FrameParams};
use super::orders::GpuOrders;
use super::resources::{check_size, copy_back, create_module, density_buffer, grid_buffer};
use super::scene_params::scene_params;
use super::timestamps::Timestamps;
use super::{GpuContext, GpuError, order_constants, pipeline_constants, shaders};
use crate::accumulator::Accumulator;
use crate::density::{Density, Grid};
use crate::frame::FrameTiming;
use crate::integrator::{KernelFeatures, KernelPath};
use crate::limits::WORKGROUP_SIZE;
use crate::medium::Majorant;
use crate::medium::majorant::MajorantGrid;
use crate::render_scene::RenderScene;
use std::collections::HashMap;
use std::sync::Arc;
use std::time::Instant;
use wgpu::util::DeviceExt;

/// Frames one submission can record (one uniform slot each).
pub const FRAME_SLOTS: u32 = 64;
/// Bytes between frame slots: WebGPU's largest minimum uniform offset alignment.
const FRAME_SLOT_STRIDE: u64 = 256;

/// A scene on the GPU with its accumulation.
pub struct GpuRenderer {
    pub(super) ctx: GpuContext,
    pub(super) scene: Arc<RenderScene>,
    path: KernelPath,
    pub(super) features: KernelFeatures,
    pub(super) width: u32,
    pub(super) height: u32,
    pub(super) frames: u32,
    scene_buf: wgpu::Buffer,
    /// Motion blur's uniform (`motion.rs`).
    motion_buf: wgpu::Buffer,
    frame_buf: wgpu::Buffer,
    accum_buf: wgpu::Buffer,
    /// The density buffer (`density_data`), with what it holds.
    density_buf: (DensitySources, wgpu::Buffer),
    light_depth_buf: (Option<Arc<Grid>>, wgpu::Buffer),
    perm_buf: wgpu::Buffer,
    /// The majorant cells, with the grid they came from (None: a uniform bound).
    majorant_buf: (Option<Arc<MajorantGrid>>, wgpu::Buffer),
    /// The blue-noise mask's ranks (`render.sampler = "blue_noise"`).
    blue_noise_buf: wgpu::Buffer,
    /// K of the order layers asked for (`orders.rs`: `set_orders`).
    pub(super) max_order: Option<u32>,
    /// The layers, while K is asked for and the scene is volpath.
    pub(super) orders: Option<GpuOrders>,
    /// Bound at binding 9 while `orders` is `None`.
    order_placeholder: wgpu::Buffer,
    layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    module: wgpu::ShaderModule,
    /// Keyed by the features and K of the order layers (`None`: none).
    pipelines: HashMap<(KernelFeatures, Option<u32>), wgpu::ComputePipeline>,
    bind_group: wgpu::BindGroup,
    timestamps: Option<Timestamps>,
}

/// The features a GPU pipeline is compiled for and cached under: the GPU
/// marches every subsegment (`skip_empty` is the CPU's; docs/sampling.md says
/// why), so one pipeline serves whatever that switch says.
fn pipeline_key(features: KernelFeatures) -> KernelFeatures {
    // Without emission, where Le would come from does not matter either.
    let mut key = features;
    if !key.shared.emit {
        key.shared.emission = crate::emission::EmissionKind::Constant;
    }
    if let crate::integrator::IntegratorFeatures::RayMarch(r) = &mut key.integrator {
        r.skip_empty = false;
    }
    key
}

impl GpuRenderer {
    /// Uploads `scene` for a `width` x `height` image.
    pub fn new(ctx: &GpuContext, scene: Arc<RenderScene>, width: u32, height: u32) -> Result<Self, GpuError> {
        ctx.check_lost()?;
        let pixels = width as u64 * height as u64;
        check_size(
            ctx,
            format!("the {width} x {height} accumulation buffer"),
            pixels * size_of::<AccumPixel>() as u64,
        )?;
        let groups = width.div_ceil(WORKGROUP_SIZE).max(height.div_ceil(WORKGROUP_SIZE));
        let max_workgroups = ctx.device.limits().max_compute_workgroups_per_dimension;
        if width == 0 || height == 0 || groups > max_workgroups {
            return Err(GpuError::ImageSize { width, height, workgroups: groups, max_workgroups });
        }
        let device = &ctx.device;
        let module = create_module(ctx, "render", shaders::render())?;
        let layout = bindings::bind_group_layout(device);
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("render"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let params = scene_params(&scene, width, height);
        let scene_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("scene params"),
            contents: bytemuck::bytes_of(&params),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let motion_buf = super::motion::motion_buffer(device, &scene);
        let frame_buf = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("frame params"),
            size: FRAME_SLOTS as u64 * FRAME_SLOT_STRIDE,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let accum_buf = ctx.scoped("allocating the accumulation buffer", || {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("accumulation"),
                size: pixels * size_of::<AccumPixel>() as u64,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        })?;
        let sources = DensitySources::of(&scene);
        let density_buf = (sources.clone(), density_buffer(ctx, &sources)?);
        let light_depth = scene.light_depth.clone();
        let light_depth_buf = (light_depth.clone(), grid_buffer(ctx, "light-depth grid", light_depth.as_ref())?);
        let perm = match &scene.medium.density {
            Density::Noise(n) => n.permutation(),
            _ => [0; 256],
        };
        let perm_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("noise permutation"),
            contents: bytemuck::cast_slice(&perm),
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        });
        let majorant_buf = majorant_buffer(ctx, &scene)?;
        // The same for every scene; 16 KiB, so it is bound whatever the sampler.
        let blue_noise_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("blue-noise mask"),
            contents: bytemuck::cast_slice(&crate::rng::blue_noise::mask_u32()),
            usage: wgpu::BufferUsages::STORAGE,
        });
        let timestamps = Timestamps::new(ctx);
        let order_placeholder = super::orders::placeholder(device);
        let bind_group = bindings::bind_group(
            device,
            &layout,
            [
                &scene_buf,
                &frame_buf,
                &accum_buf,
                &density_buf.1,
                &light_depth_buf.1,
                &perm_buf,
                &majorant_buf.1,
                &blue_noise_buf,
                &order_placeholder,
                &motion_buf,
            ],
        );
        let features = KernelFeatures::for_scene(&scene, KernelPath::Specialized);
        let mut r = Self {
            ctx: ctx.clone(),
            scene,
            path: KernelPath::Specialized,
            features,
            width,
            height,
            frames: 0,
            scene_buf,
            motion_buf,
            frame_buf,
            accum_buf,
            density_buf,
            light_depth_buf,
            perm_buf,
            majorant_buf,
            blue_noise_buf,
            max_order: None,
            orders: None,
            order_placeholder,
            layout,
            pipeline_layout,
            module,
            pipelines: HashMap::new(),
            bind_group,
            timestamps,
        };
        r.pipeline(features)?;
        Ok(r)
    }

    pub(super) fn rebind(&mut self) {
        self.bind_group = bindings::bind_group(
            &self.ctx.device,
            &self.layout,
            [
                &self.scene_buf,
                &self.frame_buf,
                &self.accum_buf,
                &self.density_buf.1,
                &self.light_depth_buf.1,
                &self.perm_buf,
                &self.majorant_buf.1,
                &self.blue_noise_buf,
                self.orders.as_ref().map_or(&self.order_placeholder, |o| &o.buffer),
                &self.motion_buf,
            ],
        );
    }

    /// The pipeline for `features` (with the order layers in use), compiled on
    /// first use.
    pub(super) fn pipeline(&mut self, features: KernelFeatures) -> Result<&wgpu::ComputePipeline, GpuError> {
        let key = (pipeline_key(features), self.order_key());
        let features = key.0;
        if !self.pipelines.contains_key(&key) {
            let mut constants = pipeline_constants(&features);
            constants.extend(order_constants(key.1));
            let p = self
                .ctx
                .scoped("creating the render pipeline", || {
                    self.ctx.device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                        label: Some("render_frame"),
                        layout: Some(&self.pipeline_layout),
                        module: &self.module,
                        entry_point: Some("render_frame"),
                        compilation_options: wgpu::PipelineCompilationOptions {
                            constants: &constants,
                            zero_initialize_workgroup_memory: false,
                        },
                        cache: None,
                    })
                })
                .map_err(|e| GpuError::Shader {
                    module: "render",
                    features: features.to_string(),
                    message: e.to_string(),
                })?;
            self.pipelines.insert(key, p);
        }
        self.pipelines.get(&key).ok_or(GpuError::Operation { operation: "pipeline cache", message: "missing".into() })
    }

    /// The context this renders with.
    pub fn context(&self) -> &GpuContext {
        &self.ctx
    }

    /// The scene being rendered.
    pub fn scene(&self) -> &Arc<RenderScene> {
        &self.scene
    }

    /// The specialisation in use.
    pub fn features(&self) -> KernelFeatures {
        self.features
    }

    /// The kernel path in use.
    pub fn path(&self) -> KernelPath {
        self.path
    }

    /// The image size.
    pub fn size(&self) -> crate::frame::ImageSize {
        crate::frame::ImageSize::new(self.width, self.height)
    }

    /// Frames accumulated.
    pub fn frames(&self) -> u32 {
        self.frames
    }

    /// The accumulation buffer (for the display pass).
    pub(crate) fn accum_buffer(&self) -> &wgpu::Buffer {
        &self.accum_buf
    }

    /// Uses the specialised or the general kernel from now on; clears the image.
    pub(crate) fn set_path(&mut self, path: KernelPath) -> Result<(), GpuError> {
        self.path = path;
        self.features = KernelFeatures::for_scene(&self.scene, path);
        self.sync_orders()?;
        self.pipeline(self.features)?;
        self.clear()
    }

    /// Renders another scene at the same size; uploads what changed and clears.
    pub(crate) fn set_scene(&mut self, scene: Arc<RenderScene>) -> Result<(), GpuError> {
        self.ctx.check_lost()?;
        let sources = DensitySources::of(&scene);
        let same = |a: &Option<Arc<Grid>>, b: &Option<Arc<Grid>>| match (a, b) {
            (Some(a), Some(b)) => Arc::ptr_eq(a, b),
            (None, None) => true,
            _ => false,
        };
        let mut rebind = false;
        if !self.density_buf.0.same_as(&sources) {
            self.density_buf = (sources.clone(), density_buffer(&self.ctx, &sources)?);
            rebind = true;
        }
        if !same(&self.light_depth_buf.0, &scene.light_depth) {
            let l = scene.light_depth.clone();
            self.light_depth_buf = (l.clone(), grid_buffer(&self.ctx, "light-depth grid", l.as_ref())?);
            rebind = true;
        }
        if let Density::Noise(n) = &scene.medium.density {
            self.ctx.queue.write_buffer(&self.perm_buf, 0, bytemuck::cast_slice(&n.permutation()));
        }
        let unchanged = match (&self.majorant_buf.0, &scene.medium.majorant) {
            (Some(a), Majorant::Grid(b)) => Arc::ptr_eq(a, b),
            _ => false,
        };
        if !unchanged {
            self.majorant_buf = majorant_buffer(&self.ctx, &scene)?;
            rebind = true;
        }
        if rebind {
            self.rebind();
        }
        let params = scene_params(&scene, self.width, self.height);
        self.ctx.queue.write_buffer(&self.scene_buf, 0, bytemuck::bytes_of(&params));
        let motion = super::motion::motion_params(&scene);
        self.ctx.queue.write_buffer(&self.motion_buf, 0, bytemuck::bytes_of(&motion));
        self.scene = scene;
        self.set_path(self.path)
    }

    /// Zeroes the accumulation and the order layers.
    pub(crate) fn clear(&mut self) -> Result<(), GpuError> {
        let mut enc = self.ctx.device.create_command_encoder(&Default::default());
        enc.clear_buffer(&self.accum_buf, 0, None);
        if let Some(o) = &self.orders {
            enc.clear_buffer(&o.buffer, 0, None);
        }
        self.ctx.queue.submit([enc.finish()]);
        self.frames = 0;
        Ok(())
    }

    /// Records `count` frames (at most [`FRAME_SLOTS`]) in one submission, without
    /// waiting for them; `timed` writes the pass's timestamps.
    pub(crate) fn submit_frames(&mut self, count: u32, timed: bool) -> Result<(), GpuError> {
        self.ctx.check_lost()?;
        let count = count.clamp(1, FRAME_SLOTS);
        let mut slots = vec![0u8; count as usize * FRAME_SLOT_STRIDE as usize];
        for k in 0..count {
            let p = FrameParams { frame: self.frames + k, ..Default::default() };
            let at = k as usize * FRAME_SLOT_STRIDE as usize;
            slots[at..at + size_of::<FrameParams>()].copy_from_slice(bytemuck::bytes_of(&p));
        }
        self.ctx.queue.write_buffer(&self.frame_buf, 0, &slots);
        let features = self.features;
        self.pipeline(features)?;
        let pipeline = &self.pipelines[&(pipeline_key(features), self.order_key())];
        let (gx, gy) = (self.width.div_ceil(WORKGROUP_SIZE), self.height.div_ceil(WORKGROUP_SIZE));
        let ts = self.timestamps.as_ref().filter(|_| timed);
        self.ctx.scoped("rendering a frame", || {
            let mut enc = self.ctx.device.create_command_encoder(&Default::default());
            {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("render_frame"),
                    timestamp_writes: ts.map(Timestamps::pass_writes),
                });
                pass.set_pipeline(pipeline);
                for k in 0..count {
                    pass.set_bind_group(0, &self.bind_group, &[(k as u64 * FRAME_SLOT_STRIDE) as u32]);
                    pass.dispatch_workgroups(gx, gy, 1);
                }
            }
            if let Some(t) = ts {
                t.resolve(&mut enc);
            }
            self.ctx.queue.submit([enc.finish()]);
        })?;
        self.frames += count;
        Ok(())
    }

    /// Renders one frame and waits for it; the GPU time comes from timestamp
    /// queries where the adapter has them.
    pub(crate) fn time_one_frame(&mut self) -> Result<FrameTiming, GpuError> {
        let start = Instant::now();
        self.submit_frames(1, true)?;
        self.ctx.wait()?;
        let wall = start.elapsed();
        let gpu = match &self.timestamps {
            Some(t) => Some(t.read(&self.ctx)?),
            None => None,
        };
        Ok(FrameTiming { wall, gpu })
    }

    /// Copies the sums back: the same statistics as the CPU's accumulator.
    pub fn read_accumulator(&self) -> Result<Accumulator, GpuError> {
        let bytes = self.width as u64 * self.height as u64 * size_of::<AccumPixel>() as u64;
        let data = copy_back(&self.ctx, "copying the image back", bytes, |enc, staging| {
            enc.copy_buffer_to_buffer(&self.accum_buf, 0, staging, 0, bytes)
        })?;
        let pixels: Vec<AccumPixel> = bytemuck::pod_collect_to_vec(&data);
        let sum = pixels
            .iter()
            .map(|p| {
                // The compensated sum: sum minus what was rounded away, in f64.
                let s = |i: usize| p.sum[i] as f64 - p.compensation[i] as f64;
                glam::DVec3::new(s(0), s(1), s(2))
            })
            .collect();
        let sum_sq = pixels.iter().map(|p| glam::Vec3::from_slice(&p.sum_sq[..3]).as_dvec3()).collect();
        Ok(Accumulator::from_sums(self.width, self.height, sum, sum_sq, self.frames))
    }
}
