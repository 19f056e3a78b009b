//! The progressive GPU renderer: a scene's buffers, its specialised pipeline and
//! the accumulation buffer.
//!
//! How it works: [`GpuRenderer::new`] uploads [`SceneParams`], the density grid
//! and the baked light-depth grid (a 16-byte placeholder where a scene has none:
//! bindings cannot be empty), the noise permutation, and a zeroed
//! [`AccumPixel`] buffer. Frame indices live in a ring of [`FRAME_SLOTS`] uniform
//! slots read through a dynamic offset, so [`GpuRenderer::render_frames`] records
//! many frames in one submission. Pipelines are created on first use per
//! [`KernelFeatures`] (decided in the core, turned into constants by
//! [`super::pipeline_constants`]) and kept, so switching a scene's features back
//! and forth does not recompile. Changing the scene re-uploads only what changed
//! (the uniforms always, grids when they are other grids) and clears the
//! accumulation. The renderer is driven through
//! [`crate::backend::ProgressiveRenderer`] (implemented in `backend/gpu.rs`).

use super::gpu_types::{AccumPixel, FrameParams, GridParams, SceneParams};
use super::{GpuContext, GpuError, pipeline_constants, shaders};
use crate::accumulator::Accumulator;
use crate::backend::FrameTiming;
use crate::density::{Density, Grid};
use crate::integrator::{KernelFeatures, KernelPath};
use crate::limits::WORKGROUP_SIZE;
use crate::render_scene::RenderScene;
use crate::scene::Termination;
use crate::shape::Shape;
use std::collections::HashMap;
use std::num::NonZeroU64;
use std::sync::Arc;
use std::time::{Duration, Instant};
use wgpu::util::DeviceExt;

/// Frames one submission can record (one uniform slot each).
pub const FRAME_SLOTS: u32 = 64;
/// Bytes between frame slots: WebGPU's largest minimum uniform offset alignment.
const FRAME_SLOT_STRIDE: u64 = 256;
struct Timestamps {
    queries: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    readback: wgpu::Buffer,
    period_ns: f64,
}

/// A scene on the GPU with its accumulation.
pub struct GpuRenderer {
    ctx: GpuContext,
    scene: Arc<RenderScene>,
    path: KernelPath,
    features: KernelFeatures,
    width: u32,
    height: u32,
    frames: u32,
    scene_buf: wgpu::Buffer,
    frame_buf: wgpu::Buffer,
    accum_buf: wgpu::Buffer,
    density_buf: (Option<Arc<Grid>>, wgpu::Buffer),
    light_depth_buf: (Option<Arc<Grid>>, wgpu::Buffer),
    perm_buf: wgpu::Buffer,
    layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    module: wgpu::ShaderModule,
    pipelines: HashMap<KernelFeatures, wgpu::ComputePipeline>,
    bind_group: wgpu::BindGroup,
    timestamps: Option<Timestamps>,
}

fn grid_params(g: &Grid) -> GridParams {
    let (min, max) = g.bounds();
    let res = g.resolution();
    GridParams {
        min: min.to_array(),
        res_x: res.x,
        max: max.to_array(),
        res_y: res.y,
        voxels_per_unit: g.voxels_per_unit().to_array(),
        res_z: res.z,
    }
}

/// The uniforms of `scene` at `width` x `height`.
pub fn scene_params(scene: &RenderScene, width: u32, height: u32) -> SceneParams {
    let c = &scene.camera;
    let m = &scene.medium;
    let s = &scene.settings;
    let (shape_a, shape_radius, shape_b) = match scene.shape {
        Shape::Sphere { center, radius } => (center, radius, center),
        Shape::Box { min, max } => (min, 0.0, max),
    };
    let mut p = SceneParams {
        eye: c.eye.to_array(),
        tan_half_fov_y: c.tan_half_fov_y,
        cam_right: c.world_from_camera.x_axis.to_array(),
        width,
        cam_up: c.world_from_camera.y_axis.to_array(),
        height,
        cam_forward: c.world_from_camera.z_axis.to_array(),
        seed: s.seed,
        shape_a: shape_a.to_array(),
        shape_radius,
        shape_b: shape_b.to_array(),
        steps: s.steps,
        sigma_a: m.sigma_a.to_array(),
        step_length: s.step_length.unwrap_or(0.0),
        sigma_s: m.sigma_s.to_array(),
        light_steps: s.light_steps,
        sigma_t: m.sigma_t.to_array(),
        g: m.g,
        emission: m.emission.unwrap_or(glam::Vec3::ZERO).to_array(),
        density: 0.0,
        dir_to_light: scene.light.dir_to_light.to_array(),
        roulette_threshold: if s.termination == Termination::None { 0.0 } else { s.roulette_threshold },
        irradiance: scene.light.irradiance.to_array(),
        roulette_d: s.roulette_d,
        background: scene.background.to_array(),
        ..SceneParams::default()
    };
    match &m.density {
        Density::Constant(d) => p.density = *d,
        Density::Noise(n) => {
            let d = n.desc();
            p.noise_octaves = d.octaves;
            p.noise_frequency = d.frequency as f32;
            p.noise_lacunarity = d.lacunarity as f32;
            p.noise_gain = d.gain as f32;
            p.noise_offset = d.offset as f32;
            p.noise_scale = d.scale as f32;
            p.noise_falloff_start = d.falloff_start as f32;
            p.noise_falloff_end = d.falloff_end as f32;
        }
        Density::Grid(g) => p.density_grid = grid_params(g),
    }
    if let Some(l) = &scene.light_depth {
        p.light_depth = grid_params(l);
    }
    p
}

fn check_size(ctx: &GpuContext, what: impl Into<String>, bytes: u64) -> Result<(), GpuError> {
    let limits = ctx.device.limits();
    let limit = limits.max_storage_buffer_binding_size.min(limits.max_buffer_size);
    if bytes > limit {
        return Err(GpuError::TooLarge { what: what.into(), bytes, limit });
    }
    Ok(())
}

fn grid_buffer(ctx: &GpuContext, label: &'static str, grid: Option<&Arc<Grid>>) -> Result<wgpu::Buffer, GpuError> {
    let placeholder = [0.0f32; 4];
    let data: &[f32] = grid.map(|g| g.data()).unwrap_or(&placeholder);
    let bytes = std::mem::size_of_val(data) as u64;
    if let Some(g) = grid {
        let r = g.resolution();
        check_size(ctx, format!("the {label} ({} x {} x {} voxels)", r.x, r.y, r.z), bytes)?;
    }
    ctx.scoped("uploading a grid", || {
        ctx.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: bytemuck::cast_slice(data),
            usage: wgpu::BufferUsages::STORAGE,
        })
    })
}

fn storage_entry(binding: u32, read_only: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

fn uniform_entry(binding: u32, dynamic: bool, size: u64) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: dynamic,
            min_binding_size: NonZeroU64::new(size),
        },
        count: None,
    }
}

/// Creates a shader module, reporting compile errors as [`GpuError::Shader`].
pub fn create_module(
    ctx: &GpuContext,
    name: &'static str,
    source: &'static str,
) -> Result<wgpu::ShaderModule, GpuError> {
    ctx.scoped("creating a shader module", || {
        ctx.device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(name),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        })
    })
    .map_err(|e| GpuError::Shader { module: name, features: "any".into(), message: e.to_string() })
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
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("render"),
            entries: &[
                uniform_entry(0, false, size_of::<SceneParams>() as u64),
                uniform_entry(1, true, size_of::<FrameParams>() as u64),
                storage_entry(2, false),
                storage_entry(3, true),
                storage_entry(4, true),
                storage_entry(5, true),
            ],
        });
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
        let density_grid = match &scene.medium.density {
            Density::Grid(g) => Some(g.clone()),
            _ => None,
        };
        let density_buf = (density_grid.clone(), grid_buffer(ctx, "density grid", density_grid.as_ref())?);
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
        let timestamps = ctx.has_timestamps().then(|| Timestamps {
            queries: device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("frame timestamps"),
                ty: wgpu::QueryType::Timestamp,
                count: 2,
            }),
            resolve: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("timestamp resolve"),
                size: 16,
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            }),
            readback: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("timestamp readback"),
                size: 16,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            period_ns: ctx.queue.get_timestamp_period() as f64,
        });
        let bind_group = Self::make_bind_group(
            device,
            &layout,
            [&scene_buf, &frame_buf, &accum_buf, &density_buf.1, &light_depth_buf.1, &perm_buf],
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
            frame_buf,
            accum_buf,
            density_buf,
            light_depth_buf,
            perm_buf,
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

    fn make_bind_group(
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        b: [&wgpu::Buffer; 6],
    ) -> wgpu::BindGroup {
        let frame =
            wgpu::BufferBinding { buffer: b[1], offset: 0, size: NonZeroU64::new(size_of::<FrameParams>() as u64) };
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("render"),
            layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: b[0].as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::Buffer(frame) },
                wgpu::BindGroupEntry { binding: 2, resource: b[2].as_entire_binding() },
                wgpu::BindGroupEntry { binding: 3, resource: b[3].as_entire_binding() },
                wgpu::BindGroupEntry { binding: 4, resource: b[4].as_entire_binding() },
                wgpu::BindGroupEntry { binding: 5, resource: b[5].as_entire_binding() },
            ],
        })
    }

    fn rebind(&mut self) {
        self.bind_group = Self::make_bind_group(
            &self.ctx.device,
            &self.layout,
            [&self.scene_buf, &self.frame_buf, &self.accum_buf, &self.density_buf.1, &self.light_depth_buf.1, &self.perm_buf],
        );
    }

    /// The pipeline for `features`, compiled on first use.
    fn pipeline(&mut self, features: KernelFeatures) -> Result<&wgpu::ComputePipeline, GpuError> {
        if !self.pipelines.contains_key(&features) {
            let constants = pipeline_constants(&features);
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
            self.pipelines.insert(features, p);
        }
        self.pipelines
            .get(&features)
            .ok_or(GpuError::Operation { operation: "pipeline cache", message: "missing".into() })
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

    /// Image width.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Image height.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Frames accumulated.
    pub fn frames(&self) -> u32 {
        self.frames
    }

    /// The accumulation buffer (for the display pass).
    pub fn accum_buffer(&self) -> &wgpu::Buffer {
        &self.accum_buf
    }

    /// Uses the specialised or the general kernel from now on; clears the image.
    pub(crate) fn set_path(&mut self, path: KernelPath) -> Result<(), GpuError> {
        self.path = path;
        self.features = KernelFeatures::for_scene(&self.scene, path);
        self.pipeline(self.features)?;
        self.clear()
    }

    /// Renders another scene at the same size; uploads what changed and clears.
    pub(crate) fn set_scene(&mut self, scene: Arc<RenderScene>) -> Result<(), GpuError> {
        self.ctx.check_lost()?;
        let density_grid = match &scene.medium.density {
            Density::Grid(g) => Some(g.clone()),
            _ => None,
        };
        let same = |a: &Option<Arc<Grid>>, b: &Option<Arc<Grid>>| match (a, b) {
            (Some(a), Some(b)) => Arc::ptr_eq(a, b),
            (None, None) => true,
            _ => false,
        };
        let mut rebind = false;
        if !same(&self.density_buf.0, &density_grid) {
            self.density_buf = (density_grid.clone(), grid_buffer(&self.ctx, "density grid", density_grid.as_ref())?);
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
        if rebind {
            self.rebind();
        }
        let params = scene_params(&scene, self.width, self.height);
        self.ctx.queue.write_buffer(&self.scene_buf, 0, bytemuck::bytes_of(&params));
        self.scene = scene;
        self.set_path(self.path)
    }

    /// Zeroes the accumulation.
    pub(crate) fn clear(&mut self) -> Result<(), GpuError> {
        let mut enc = self.ctx.device.create_command_encoder(&Default::default());
        enc.clear_buffer(&self.accum_buf, 0, None);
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
        let pipeline = &self.pipelines[&features];
        let (gx, gy) = (self.width.div_ceil(WORKGROUP_SIZE), self.height.div_ceil(WORKGROUP_SIZE));
        let ts = self.timestamps.as_ref().filter(|_| timed);
        self.ctx.scoped("rendering a frame", || {
            let mut enc = self.ctx.device.create_command_encoder(&Default::default());
            {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("render_frame"),
                    timestamp_writes: ts.map(|t| wgpu::ComputePassTimestampWrites {
                        query_set: &t.queries,
                        beginning_of_pass_write_index: Some(0),
                        end_of_pass_write_index: Some(1),
                    }),
                });
                pass.set_pipeline(pipeline);
                for k in 0..count {
                    pass.set_bind_group(0, &self.bind_group, &[(k as u64 * FRAME_SLOT_STRIDE) as u32]);
                    pass.dispatch_workgroups(gx, gy, 1);
                }
            }
            if let Some(t) = ts {
                enc.resolve_query_set(&t.queries, 0..2, &t.resolve, 0);
                enc.copy_buffer_to_buffer(&t.resolve, 0, &t.readback, 0, 16);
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
            Some(t) => {
                let bytes = read_buffer(&self.ctx, &t.readback, 16)?;
                let ticks: [u64; 2] = bytemuck::pod_read_unaligned(&bytes);
                Some(Duration::from_nanos((ticks[1].saturating_sub(ticks[0]) as f64 * t.period_ns) as u64))
            }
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

/// Copies `bytes` from the GPU to the CPU: `record` writes them into a fresh
/// MAP_READ staging buffer, which is then submitted, waited for and read.
pub(crate) fn copy_back(
    ctx: &GpuContext,
    operation: &'static str,
    bytes: u64,
    record: impl FnOnce(&mut wgpu::CommandEncoder, &wgpu::Buffer),
) -> Result<Vec<u8>, GpuError> {
    let staging = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size: bytes,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    ctx.scoped(operation, || {
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        record(&mut enc, &staging);
        ctx.queue.submit([enc.finish()]);
    })?;
    read_buffer(ctx, &staging, bytes)
}

/// Maps `buffer` (MAP_READ, with completed writes) and copies `bytes` out.
pub(crate) fn read_buffer(ctx: &GpuContext, buffer: &wgpu::Buffer, bytes: u64) -> Result<Vec<u8>, GpuError> {
    let (tx, rx) = std::sync::mpsc::channel();
    buffer.map_async(wgpu::MapMode::Read, 0..bytes, move |r| {
        let _ = tx.send(r);
    });
    ctx.wait()?;
    match rx.recv() {
        Ok(Ok(())) => {}
        Ok(Err(e)) => return Err(GpuError::Operation { operation: "reading back", message: e.to_string() }),
        Err(_) => {
            return Err(GpuError::Operation { operation: "reading back", message: "map callback dropped".into() });
        }
    }
    let out = {
        let view = buffer
            .get_mapped_range(0..bytes)
            .map_err(|e| GpuError::Operation { operation: "reading back", message: e.to_string() })?;
        view.to_vec()
    };
    buffer.unmap();
    Ok(out)
}
