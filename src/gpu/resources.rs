//! GPU resources the passes share: size checks against the device's limits,
//! grid and bind-group helpers, shader modules, and copies back to the CPU, each
//! in an error scope so that a failure comes back as a [`GpuError`].

use super::{GpuContext, GpuError};
use crate::density::Grid;
use std::num::NonZeroU64;
use std::sync::Arc;
use wgpu::util::DeviceExt;

pub(crate) fn check_size(ctx: &GpuContext, what: impl Into<String>, bytes: u64) -> Result<(), GpuError> {
    let limits = ctx.device.limits();
    let limit = limits.max_storage_buffer_binding_size.min(limits.max_buffer_size);
    if bytes > limit {
        return Err(GpuError::TooLarge { what: what.into(), bytes, limit });
    }
    Ok(())
}

pub(crate) fn grid_buffer(
    ctx: &GpuContext,
    label: &'static str,
    grid: Option<&Arc<Grid>>,
) -> Result<wgpu::Buffer, GpuError> {
    // The GPU reads the x-fastest layout (`shaders/density/grid.wgsl`).
    let data: Vec<f32> = grid.map(|g| g.to_linear()).unwrap_or_else(|| vec![0.0; 4]);
    let bytes = std::mem::size_of_val(data.as_slice()) as u64;
    if let Some(g) = grid {
        let r = g.resolution();
        check_size(ctx, format!("the {label} ({} x {} x {} voxels)", r.x, r.y, r.z), bytes)?;
    }
    ctx.scoped("uploading a grid", || {
        ctx.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: bytemuck::cast_slice(&data),
            usage: wgpu::BufferUsages::STORAGE,
        })
    })
}

pub(crate) fn storage_entry(binding: u32, read_only: bool) -> wgpu::BindGroupLayoutEntry {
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

pub(crate) fn uniform_entry(binding: u32, dynamic: bool, size: u64) -> wgpu::BindGroupLayoutEntry {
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

/// The density buffer of `sources` (see `density_data`), checked against the
/// device's buffer limit first.
pub(crate) fn density_buffer(
    ctx: &GpuContext,
    sources: &super::density_data::DensitySources,
) -> Result<wgpu::Buffer, GpuError> {
    let l = super::density_data::layout(sources);
    check_size(ctx, sources.describe(), l.words * 4)?;
    let data = super::density_data::pack(sources);
    ctx.scoped("uploading the density data", || {
        ctx.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("density data"),
            contents: bytemuck::cast_slice(&data),
            usage: wgpu::BufferUsages::STORAGE,
        })
    })
}
