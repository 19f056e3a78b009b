//! The render pipeline's bindings: the bind group layout (what each binding
//! number holds), the bind group over a renderer's nine buffers, and the
//! upload of the majorant cells, one of those buffers.
//!
//! How it works: the layout has the scene uniforms at binding 0, the frame
//! uniforms at 1 (read through a dynamic offset, one slot per frame), the
//! accumulation at 2 (read-write) and the read-only storage buffers after it:
//! density 3, light depth 4, noise permutation 5, majorant cells 6, blue-noise
//! ranks 7, at 8 the density buffer again (its second view in the shader,
//! `density_words`), and at 9 the order layers (read-write; a placeholder
//! without them: `orders.rs`), and at 10 motion blur's uniform (`motion.rs`).
//! [`bind_group`] binds the buffers in that order; a renderer
//! calls it again whenever it replaces one of them.

use super::gpu_types::{FrameParams, MotionParams, SceneParams};
use super::resources::{check_size, storage_entry, uniform_entry};
use super::{GpuContext, GpuError};
use crate::medium::Majorant;
use crate::medium::majorant::MajorantGrid;
use crate::render_scene::RenderScene;
use std::num::NonZeroU64;
use std::sync::Arc;
use wgpu::util::DeviceExt;

/// The bind group layout of the render pipeline.
pub(super) fn bind_group_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("render"),
        entries: &[
            uniform_entry(0, false, size_of::<SceneParams>() as u64),
            uniform_entry(1, true, size_of::<FrameParams>() as u64),
            storage_entry(2, false),
            storage_entry(3, true),
            storage_entry(4, true),
            storage_entry(5, true),
            storage_entry(6, true),
            storage_entry(7, true),
            storage_entry(8, true),
            storage_entry(9, false),
            uniform_entry(10, false, size_of::<MotionParams>() as u64),
        ],
    })
}

/// The bind group over `b`: scene, frame, accumulation, density, light depth,
/// permutation, majorant, blue-noise, order-layer and motion buffers, in binding
/// order (the density buffer again at 8).
pub(super) fn bind_group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    b: [&wgpu::Buffer; 10],
) -> wgpu::BindGroup {
    let frame = wgpu::BufferBinding { buffer: b[1], offset: 0, size: NonZeroU64::new(size_of::<FrameParams>() as u64) };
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
            wgpu::BindGroupEntry { binding: 6, resource: b[6].as_entire_binding() },
            wgpu::BindGroupEntry { binding: 7, resource: b[7].as_entire_binding() },
            // The density buffer's second view (`density_words`).
            wgpu::BindGroupEntry { binding: 8, resource: b[3].as_entire_binding() },
            wgpu::BindGroupEntry { binding: 9, resource: b[8].as_entire_binding() },
            wgpu::BindGroupEntry { binding: 10, resource: b[9].as_entire_binding() },
        ],
    })
}

/// The majorant cells of `scene` in a storage buffer.
pub(super) fn majorant_buffer(
    ctx: &GpuContext,
    scene: &RenderScene,
) -> Result<(Option<Arc<MajorantGrid>>, wgpu::Buffer), GpuError> {
    let cells = super::scene_params::majorant_cells(scene);
    let bytes = std::mem::size_of_val(cells.as_slice()) as u64;
    check_size(ctx, format!("the majorant grid ({} cells)", cells.len()), bytes)?;
    let buffer = ctx.scoped("uploading the majorant grid", || {
        ctx.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("majorant grid"),
            contents: bytemuck::cast_slice(&cells),
            usage: wgpu::BufferUsages::STORAGE,
        })
    })?;
    let grid = match &scene.medium.majorant {
        Majorant::Grid(g) => Some(g.clone()),
        Majorant::Uniform(_) => None,
    };
    Ok((grid, buffer))
}
