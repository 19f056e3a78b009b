//! The pinhole camera of the conventions: `eye`, `target`, `up`, vertical field
//! of view, image rows top to bottom.
//!
//! How it works: `world_from_camera` holds the camera's right, up and forward axes
//! as columns. A point (x, y) in pixel units (0..width, 0..height, y down) maps to
//! the direction `forward + ndc_x * tan(fov_y / 2) * aspect * right + ndc_y *
//! tan(fov_y / 2) * up`, normalised, with ndc in [-1, 1] and ndc_y up.

use glam::{Mat3, Vec3};

/// A ray with a unit direction.
#[derive(Clone, Copy, Debug)]
pub struct Ray {
    /// Origin (world).
    pub origin: Vec3,
    /// Unit direction (world).
    pub dir: Vec3,
}

impl Ray {
    /// The point at parameter `t` (distance, since `dir` is unit).
    #[inline]
    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + self.dir * t
    }
}

/// A validated pinhole camera.
#[derive(Clone, Copy, Debug)]
pub struct Camera {
    /// Eye position (world).
    pub eye: Vec3,
    /// Columns: right, up, forward (world).
    pub world_from_camera: Mat3,
    /// tan(fov_y / 2).
    pub tan_half_fov_y: f32,
}

impl Camera {
    /// Builds the camera; `None` when target == eye or `up` is parallel to the view.
    pub fn look_at(eye: Vec3, target: Vec3, up: Vec3, fov_y_deg: f32) -> Option<Self> {
        let forward = (target - eye).try_normalize()?;
        let right = forward.cross(up).try_normalize()?;
        let true_up = right.cross(forward);
        Some(Self {
            eye,
            world_from_camera: Mat3::from_cols(right, true_up, forward),
            tan_half_fov_y: (fov_y_deg.to_radians() * 0.5).tan(),
        })
    }

    /// The ray through point (`x_px`, `y_px`) of a `width` x `height` image.
    #[inline]
    pub fn ray(&self, x_px: f32, y_px: f32, width: u32, height: u32) -> Ray {
        let aspect = width as f32 / height as f32;
        let ndc_x = 2.0 * x_px / width as f32 - 1.0;
        let ndc_y = 1.0 - 2.0 * y_px / height as f32;
        let local = Vec3::new(ndc_x * self.tan_half_fov_y * aspect, ndc_y * self.tan_half_fov_y, 1.0);
        Ray { origin: self.eye, dir: (self.world_from_camera * local).normalize() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn canonical() -> Camera {
        Camera::look_at(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, Vec3::Y, 40.0).unwrap()
    }

    #[test]
    fn centre_ray_looks_at_target() {
        let r = canonical().ray(50.0, 50.0, 100, 100);
        assert!((r.dir - Vec3::new(0.0, 0.0, -1.0)).length() < 1e-6);
    }

    #[test]
    fn rows_run_top_to_bottom_and_fov_is_vertical() {
        let c = canonical();
        let top = c.ray(100.0, 0.0, 200, 100).dir;
        assert!(top.y > 0.0);
        let angle = top.angle_between(Vec3::NEG_Z).to_degrees();
        assert!((angle - 20.0).abs() < 1e-3, "{angle}");
        let right = c.ray(200.0, 50.0, 200, 100).dir;
        assert!(right.x > 0.0);
        // Horizontal half-angle follows the aspect ratio 2.
        let h = right.angle_between(Vec3::NEG_Z).to_radians().tan();
        let expected = 2.0 * 20f32.to_radians().tan();
        assert!((right.x / -right.z - expected).abs() < 1e-5, "{h}");
    }

    #[test]
    fn degenerate_cameras_are_refused() {
        assert!(Camera::look_at(Vec3::ONE, Vec3::ONE, Vec3::Y, 40.0).is_none());
        assert!(Camera::look_at(Vec3::Y, Vec3::ZERO, Vec3::Y, 40.0).is_none());
    }
}
