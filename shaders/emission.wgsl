// Emitted radiance Le(x), as src/emission.rs: `Emission::radiance` is
// `emission_radiance()`, specialised on `EMISSION_KIND` (`EmissionKind`).
//
// How it works: `scene.emission` is `Emission::factor` (the constant Le, the
// blackbody intensity or the grid-scale colour). A blackbody emission maps its
// temperature grid's value (density/sparse.wgsl) to kelvin and reads the
// `BlackbodyTable` that the density buffer carries from `scene.blackbody_offset`
// (4 floats an entry, linear in T, as src/blackbody.rs); a grid-scale emission
// multiplies the colour by its grid's value.

// Le at world point p (read where the density is read: `read_point()`).
fn emission_radiance(p_frame: vec3<f32>) -> vec3<f32> {
    let p = read_point(p_frame);
    if EMISSION_KIND == EMISSION_KIND_BLACKBODY {
        let t = (sparse_lookup(scene.emission_grid, p) - scene.temperature_offset) * scene.temperature_scale;
        // As BlackbodyTable::lookup: 0 below MIN_TEMPERATURE_K (and NaN), linear in T.
        if !(t >= BLACKBODY_MIN_K) {
            return vec3<f32>(0.0);
        }
        let last = f32(BLACKBODY_ENTRIES - 1u);
        let f = min(t * scene.blackbody_entries_per_kelvin, last);
        let i = min(u32(f), BLACKBODY_ENTRIES - 2u);
        let frac = f - f32(i);
        let o = scene.blackbody_offset + 4u * i;
        let a = vec3<f32>(density_data[o], density_data[o + 1u], density_data[o + 2u]);
        let b = vec3<f32>(density_data[o + 4u], density_data[o + 5u], density_data[o + 6u]);
        return scene.emission * mix(a, b, vec3<f32>(frac));
    } else if EMISSION_KIND == EMISSION_KIND_GRID_SCALE {
        return scene.emission * sparse_lookup(scene.emission_grid, p);
    }
    return scene.emission;
}
