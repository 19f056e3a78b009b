//! Orbiting the camera around its target: drag to turn, wheel to zoom.
//!
//! How it works: the eye is kept in spherical coordinates around the target
//! (distance, azimuth about +y, elevation), with elevation clamped short of the
//! poles so the view never lines up with the up vector.

use glam::DVec3;

/// Largest |elevation| in degrees.
const MAX_ELEVATION_DEG: f64 = 89.0;

/// Moves `eye` around `target` by the given angles (degrees) and zoom factor.
pub fn orbit(eye: [f64; 3], target: [f64; 3], d_azimuth_deg: f64, d_elevation_deg: f64, zoom: f64) -> [f64; 3] {
    let (e, t) = (DVec3::from(eye), DVec3::from(target));
    let v = e - t;
    let dist = v.length().max(1e-6);
    let az = v.x.atan2(v.z) + d_azimuth_deg.to_radians();
    let el = ((v.y / dist).clamp(-1.0, 1.0).asin().to_degrees() + d_elevation_deg)
        .clamp(-MAX_ELEVATION_DEG, MAX_ELEVATION_DEG)
        .to_radians();
    let dist = (dist * zoom).clamp(1e-3, 1e5);
    let dir = DVec3::new(el.cos() * az.sin(), el.sin(), el.cos() * az.cos());
    (t + dir * dist).to_array()
}

/// (azimuth, elevation) in degrees of a direction (azimuth from +z toward +x).
pub fn angles_of(dir: [f64; 3]) -> (f64, f64) {
    let d = DVec3::from(dir).normalize_or(DVec3::Z);
    (d.x.atan2(d.z).to_degrees(), d.y.clamp(-1.0, 1.0).asin().to_degrees())
}

/// The unit direction with these angles in degrees.
pub fn dir_of(azimuth_deg: f64, elevation_deg: f64) -> [f64; 3] {
    let (az, el) = (azimuth_deg.to_radians(), elevation_deg.to_radians());
    [el.cos() * az.sin(), el.sin(), el.cos() * az.cos()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orbit_keeps_distance_and_zoom_scales_it() {
        let e = orbit([0.0, 0.0, 4.0], [0.0; 3], 90.0, 0.0, 1.0);
        assert!((DVec3::from(e) - DVec3::new(4.0, 0.0, 0.0)).length() < 1e-9);
        let e = orbit([0.0, 0.0, 4.0], [0.0; 3], 0.0, 200.0, 0.5);
        assert!((DVec3::from(e).length() - 2.0).abs() < 1e-9);
        assert!(e[1] < 2.0 && e[1] > 1.99); // clamped at 89 degrees
    }

    #[test]
    fn angles_round_trip() {
        let d = [0.3, 0.5, -0.8];
        let (a, e) = angles_of(d);
        let back = DVec3::from(dir_of(a, e));
        assert!((back - DVec3::from(d).normalize()).length() < 1e-9);
    }
}
