//! Motion blur on the GPU: the `motion` uniform (binding 10) that
//! `shaders/medium/medium.wgsl`'s `read_point()` reads, from the scene's
//! [`crate::medium::motion::Motion`].
//!
//! How it works: the velocity's component grids travel in the density buffer
//! (after everything else, [`super::density_data`]); [`motion_params`] takes
//! their offsets from the same layout, with the offset they are stored with,
//! the grid-to-world matrix and the shutter in seconds. Without motion the
//! uniform is zero and the `MOTION` constant is off, so nothing reads it.

use super::gpu_types::MotionParams;
use crate::render_scene::RenderScene;
use wgpu::util::DeviceExt;

/// The `motion` uniform of `scene` (zero without motion blur).
pub fn motion_params(scene: &RenderScene) -> MotionParams {
    let Some(motion) = &scene.medium.motion else {
        return MotionParams::default();
    };
    let layout = super::density_data::layout(&super::density_data::DensitySources::of(scene));
    let (_, offset, linear) = motion.velocity.parts();
    let [x, y, z] = layout.velocity;
    MotionParams {
        velocity_x: x,
        velocity_y: y,
        velocity_z: z,
        linear_x: linear.x_axis.to_array(),
        offset,
        linear_y: linear.y_axis.to_array(),
        shutter_secs: motion.shutter_secs,
        linear_z: linear.z_axis.to_array(),
        _pad0: 0,
    }
}

/// A uniform buffer holding [`motion_params`] of `scene` (rewritten by
/// `GpuRenderer::set_scene`).
pub(super) fn motion_buffer(device: &wgpu::Device, scene: &RenderScene) -> wgpu::Buffer {
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("motion params"),
        contents: bytemuck::bytes_of(&motion_params(scene)),
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
    })
}
