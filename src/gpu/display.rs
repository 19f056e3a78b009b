//! The display pass: the accumulated mean as sRGB colours in a texture that stays
//! on the GPU, for egui to show without a copy to the CPU.
//!
//! How it works: the texture is `Rgba8Unorm` with storage and sampling usage. The
//! compute shader (`shaders/display.wgsl`) applies the compare mode, exposure,
//! the tone map and the sRGB curve of [`crate::display`], line for line, and
//! stores the encoded values. egui
//! keeps its own textures the same way (sRGB-encoded bytes in `Rgba8Unorm`, as
//! its renderer requires of native textures), so the image looks exactly as the
//! CPU backend's uploaded bytes do. Compare modes read a reference image uploaded
//! once. [`DisplayTarget::resolve_denoised`] shows a [`GpuDenoiser`]'s output
//! instead of the mean, through a second entry point of the same shader
//! (`resolve_denoised`), with the same compare modes and mapping.

use super::denoise::GpuDenoiser;
use super::gpu_types::DisplayParams;
use super::renderer::GpuRenderer;
#[cfg(any(test, feature = "test-support"))]
use super::resources::copy_back;
use super::resources::create_module;
use super::{GpuContext, GpuError, shaders};
use crate::display::DisplaySettings;
use crate::gpu::wgsl_code::WgslCode;
use crate::limits::WORKGROUP_SIZE;
use crate::output::RgbImage;
use std::num::NonZeroU64;

/// A display texture and the pass that fills it.
pub struct DisplayTarget {
    ctx: GpuContext,
    width: u32,
    height: u32,
    /// Read back by tests only; the views hold what the display pass needs.
    #[cfg_attr(not(any(test, feature = "test-support")), allow(dead_code))]
    texture: wgpu::Texture,
    storage_view: wgpu::TextureView,
    sampled_view: wgpu::TextureView,
    params_buf: wgpu::Buffer,
    reference_buf: wgpu::Buffer,
    has_reference: bool,
    layout: wgpu::BindGroupLayout,
    pipeline: wgpu::ComputePipeline,
    /// The layout and pipeline of `resolve_denoised` (the denoised buffer at
    /// binding 4 instead of the accumulation at 1).
    denoised_layout: wgpu::BindGroupLayout,
    denoised_pipeline: wgpu::ComputePipeline,
    /// The layout and pipeline of `resolve_denoised_split` (both buffers).
    split_layout: wgpu::BindGroupLayout,
    split_pipeline: wgpu::ComputePipeline,
}

impl DisplayTarget {
    /// A `width` x `height` target.
    pub fn new(ctx: &GpuContext, width: u32, height: u32) -> Result<Self, GpuError> {
        let device = &ctx.device;
        let module = create_module(ctx, "display", shaders::display())?;
        let texture = ctx.scoped("creating the display texture", || {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some("volscope display"),
                size: wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::Rgba8Unorm,
                usage: wgpu::TextureUsages::STORAGE_BINDING
                    | wgpu::TextureUsages::TEXTURE_BINDING
                    | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[],
            })
        })?;
        let (storage_view, sampled_view) = ctx.scoped("creating the display texture views", || {
            let storage = texture.create_view(&wgpu::TextureViewDescriptor {
                usage: Some(wgpu::TextureUsages::STORAGE_BINDING),
                ..Default::default()
            });
            let sampled = texture.create_view(&wgpu::TextureViewDescriptor {
                usage: Some(wgpu::TextureUsages::TEXTURE_BINDING),
                ..Default::default()
            });
            (storage, sampled)
        })?;
        let buffer = |binding, ty| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer { ty, has_dynamic_offset: false, min_binding_size: None },
            count: None,
        };
        let texture_entry = wgpu::BindGroupLayoutEntry {
            binding: 3,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::StorageTexture {
                access: wgpu::StorageTextureAccess::WriteOnly,
                format: wgpu::TextureFormat::Rgba8Unorm,
                view_dimension: wgpu::TextureViewDimension::D2,
            },
            count: None,
        };
        // Binding 1 (the accumulation) for `resolve_display`, 4 (the denoised
        // image) for `resolve_denoised`, both for `resolve_denoised_split`.
        let layout_with = |sources: &[u32]| {
            let mut entries = vec![
                buffer(0, wgpu::BufferBindingType::Uniform),
                buffer(2, wgpu::BufferBindingType::Storage { read_only: true }),
                texture_entry,
            ];
            entries.extend(sources.iter().map(|&b| buffer(b, wgpu::BufferBindingType::Storage { read_only: true })));
            device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("display"),
                entries: &entries,
            })
        };
        let (layout, denoised_layout, split_layout) = (layout_with(&[1]), layout_with(&[4]), layout_with(&[1, 4]));
        let pipeline_for = |entry: &'static str, layout: &wgpu::BindGroupLayout| {
            let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("display"),
                bind_group_layouts: &[Some(layout)],
                immediate_size: 0,
            });
            ctx.scoped("creating the display pipeline", || {
                device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(entry),
                    layout: Some(&pipeline_layout),
                    module: &module,
                    entry_point: Some(entry),
                    compilation_options: Default::default(),
                    cache: None,
                })
            })
            .map_err(|e| GpuError::Shader {
                module: "display",
                features: entry.into(),
                message: e.to_string(),
            })
        };
        let pipeline = pipeline_for("resolve_display", &layout)?;
        let denoised_pipeline = pipeline_for("resolve_denoised", &denoised_layout)?;
        let split_pipeline = pipeline_for("resolve_denoised_split", &split_layout)?;
        let params_buf = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("display params"),
            size: size_of::<DisplayParams>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let reference_buf = Self::reference_buffer(ctx, None);
        Ok(Self {
            ctx: ctx.clone(),
            width,
            height,
            texture,
            storage_view,
            sampled_view,
            params_buf,
            reference_buf,
            has_reference: false,
            layout,
            pipeline,
            denoised_layout,
            denoised_pipeline,
            split_layout,
            split_pipeline,
        })
    }

    fn reference_buffer(ctx: &GpuContext, img: Option<&RgbImage>) -> wgpu::Buffer {
        use wgpu::util::DeviceExt;
        let data: Vec<[f32; 4]> = match img {
            Some(r) => r.pixels.iter().map(|p| [p.x, p.y, p.z, 0.0]).collect(),
            None => vec![[0.0; 4]],
        };
        ctx.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("reference image"),
            contents: bytemuck::cast_slice(&data),
            usage: wgpu::BufferUsages::STORAGE,
        })
    }

    /// Texture size.
    pub fn size(&self) -> crate::frame::ImageSize {
        crate::frame::ImageSize::new(self.width, self.height)
    }

    /// The view to register with egui's renderer (sampling only).
    pub fn view(&self) -> &wgpu::TextureView {
        &self.sampled_view
    }

    /// Uploads the reference of the compare modes (ignored unless its size matches).
    pub fn set_reference(&mut self, reference: Option<&RgbImage>) {
        let r = reference.filter(|r| r.width == self.width && r.height == self.height);
        self.has_reference = r.is_some();
        self.reference_buf = Self::reference_buffer(&self.ctx, r);
    }

    /// Writes `renderer`'s current mean into the texture, shown by `settings`
    /// (its compare mode applies only while a reference is set).
    pub fn resolve(&self, renderer: &GpuRenderer, settings: &DisplaySettings) -> Result<(), GpuError> {
        self.resolve_from(renderer, settings, (&self.pipeline, &self.layout), &[(1, renderer.accum_buffer())])
    }

    /// Writes `denoiser`'s output into the texture instead of the mean, shown
    /// the same way; run the denoiser on `renderer` first
    /// ([`GpuDenoiser::run`]), in the same queue, so it is its latest image.
    pub fn resolve_denoised(
        &self,
        renderer: &GpuRenderer,
        denoiser: &GpuDenoiser,
        settings: &DisplaySettings,
    ) -> Result<(), GpuError> {
        self.resolve_denoised_as(renderer, denoiser, settings, false)
    }

    /// The raw mean on the left half (columns x < width / 2), `denoiser`'s
    /// output on the right, shown by `settings`' exposure and tone map (no
    /// compare mode: the split is one); the CPU shows the same as
    /// [`crate::display::display_rgba8`] of the denoised image in
    /// [`crate::display::CompareMode::Split`] against the raw mean.
    pub fn resolve_denoised_split(
        &self,
        renderer: &GpuRenderer,
        denoiser: &GpuDenoiser,
        settings: &DisplaySettings,
    ) -> Result<(), GpuError> {
        self.resolve_denoised_as(renderer, denoiser, settings, true)
    }

    /// The denoised view, whole or as the raw | denoised split.
    fn resolve_denoised_as(
        &self,
        renderer: &GpuRenderer,
        denoiser: &GpuDenoiser,
        settings: &DisplaySettings,
        split: bool,
    ) -> Result<(), GpuError> {
        if denoiser.size() != self.size() {
            return Err(self.misfit("denoised image", denoiser.size()));
        }
        let denoised = (4, denoiser.denoised_buffer());
        if !split {
            return self.resolve_from(
                renderer,
                settings,
                (&self.denoised_pipeline, &self.denoised_layout),
                &[denoised],
            );
        }
        let plain = DisplaySettings { compare: crate::display::CompareMode::Off, ..*settings };
        let sources = [(1, renderer.accum_buffer()), denoised];
        self.resolve_from(renderer, &plain, (&self.split_pipeline, &self.split_layout), &sources)
    }

    fn misfit(&self, what: &str, size: crate::frame::ImageSize) -> GpuError {
        GpuError::Operation {
            operation: "display",
            message: format!(
                "{what} {} x {} does not fit the {} x {} display texture",
                size.width, size.height, self.width, self.height
            ),
        }
    }

    /// One dispatch of `pass` (pipeline and layout) with `source` (binding and
    /// buffer) as the image to show.
    fn resolve_from(
        &self,
        renderer: &GpuRenderer,
        settings: &DisplaySettings,
        pass: (&wgpu::ComputePipeline, &wgpu::BindGroupLayout),
        sources: &[(u32, &wgpu::Buffer)],
    ) -> Result<(), GpuError> {
        let size = renderer.size();
        if size != self.size() {
            return Err(self.misfit("image", size));
        }
        let params = DisplayParams {
            exposure_scale: settings.exposure_stops.exp2(),
            tonemap: settings.tonemap.wgsl_code(),
            compare: settings.compare.wgsl_code(),
            difference_gain: settings.difference_gain,
            width: self.width,
            height: self.height,
            frames: renderer.frames(),
            has_reference: self.has_reference as u32,
        };
        self.ctx.queue.write_buffer(&self.params_buf, 0, bytemuck::bytes_of(&params));
        self.ctx.scoped("showing the image", || {
            let mut entries = vec![
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                        buffer: &self.params_buf,
                        offset: 0,
                        size: NonZeroU64::new(size_of::<DisplayParams>() as u64),
                    }),
                },
                wgpu::BindGroupEntry { binding: 2, resource: self.reference_buf.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 3, resource: wgpu::BindingResource::TextureView(&self.storage_view) },
            ];
            entries.extend(
                sources.iter().map(|(b, buf)| wgpu::BindGroupEntry { binding: *b, resource: buf.as_entire_binding() }),
            );
            let bind_group = self.ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("display"),
                layout: pass.1,
                entries: &entries,
            });
            let mut enc = self.ctx.device.create_command_encoder(&Default::default());
            {
                let pipeline = pass.0;
                let mut pass = enc.begin_compute_pass(&Default::default());
                pass.set_pipeline(pipeline);
                pass.set_bind_group(0, &bind_group, &[]);
                pass.dispatch_workgroups(self.width.div_ceil(WORKGROUP_SIZE), self.height.div_ceil(WORKGROUP_SIZE), 1);
            }
            self.ctx.queue.submit([enc.finish()]);
        })
    }

    /// Copies the texture back as RGBA8 rows (tests only: the viewer never calls
    /// this).
    #[cfg(any(test, feature = "test-support"))]
    pub fn read_rgba(&self) -> Result<Vec<u8>, GpuError> {
        let row = self.width * 4;
        let padded = row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let bytes = padded as u64 * self.height as u64;
        let data = copy_back(&self.ctx, "copying the display back", bytes, |enc, staging| {
            enc.copy_texture_to_buffer(
                self.texture.as_image_copy(),
                wgpu::TexelCopyBufferInfo {
                    buffer: staging,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(padded),
                        rows_per_image: Some(self.height),
                    },
                },
                wgpu::Extent3d { width: self.width, height: self.height, depth_or_array_layers: 1 },
            )
        })?;
        Ok(data.chunks(padded as usize).flat_map(|r| r[..row as usize].to_vec()).collect())
    }
}
