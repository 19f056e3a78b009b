// The pinhole camera and its rays, as src/camera.rs: `Ray` (origin, unit
// direction; `Ray::at(t)` is written out as `ray.origin + ray.dir * t` where it is
// used) and `Camera::ray` as `camera_ray()`, which reads the camera from `scene`
// (its axes are the columns of `world_from_camera`, see src/gpu/scene_params.rs).
//
// How it works: a point (x, y) in pixel units (y down) maps to ndc in [-1, 1]
// with ndc_y up, then to the direction `forward + ndc_x * tan(fov_y / 2) * aspect
// * right + ndc_y * tan(fov_y / 2) * up`, normalised.

struct Ray {
    origin: vec3<f32>,
    dir: vec3<f32>,
}

fn camera_ray(x_px: f32, y_px: f32) -> Ray {
    let w = f32(scene.width);
    let h = f32(scene.height);
    let aspect = w / h;
    let ndc_x = 2.0 * x_px / w - 1.0;
    let ndc_y = 1.0 - 2.0 * y_px / h;
    let local = vec3<f32>(ndc_x * scene.tan_half_fov_y * aspect, ndc_y * scene.tan_half_fov_y, 1.0);
    let dir = scene.cam_right * local.x + scene.cam_up * local.y + scene.cam_forward * local.z;
    return Ray(scene.eye, normalize(dir));
}
