// The majorant grid's 3D DDA (Amanatides and Woo), as src/medium/majorant/dda.rs:
// the cells of the majorant grid that a ray crosses, in order, each as a
// `MajorantSegment` with the cell's density bounds; `Dda::new` is `dda_new()`,
// `Dda::next` is `dda_next()`. The grid is `scene.majorant` with its (max, min)
// bounds per cell in `majorant_data` (`MajorantGrid::cell`: `majorant_cell()`).
//
// How it works: at the start point the ray's cell is found; per axis, `t_next`
// is the ray parameter of the next cell face it crosses and `t_delta` the
// parameter length of one cell (F32_MAX for a zero direction component, where
// Rust has infinity). Each step yields [t, min(t_next, t1)] with the cell's
// bounds, then moves one cell along the axis whose face comes first. When the
// next cell would leave the grid (rounding at the exit), the current cell's
// segment is extended to t1. A homogeneous medium has no grid: one segment with
// its density as both bounds (`ConstantMajorant`: `scene.majorant_max`,
// `scene.majorant_min`).

const F32_MAX: f32 = 3.4028234663852886e38;

// A piece of a ray with constant density bounds.
struct MajorantSegment {
    t0: f32,
    t1: f32,
    max: f32,
    min: f32,
}

// The DDA's state (src/medium/majorant/dda.rs `Dda`).
struct Dda {
    cell: vec3<i32>,
    step: vec3<i32>,
    t_next: vec3<f32>,
    t_delta: vec3<f32>,
    t: f32,
    t_end: f32,
    done: bool,
}

fn majorant_resolution() -> vec3<i32> {
    return vec3<i32>(i32(scene.majorant.res_x), i32(scene.majorant.res_y), i32(scene.majorant.res_z));
}

fn majorant_cell(c: vec3<i32>) -> vec2<f32> {
    let g = scene.majorant;
    return majorant_data[(u32(c.z) * g.res_y + u32(c.y)) * g.res_x + u32(c.x)];
}

// The segments of [t0, t1] of `ray`. A homogeneous medium has one, with its
// density as both bounds.
fn dda_new(ray: Ray, t0: f32, t1: f32) -> Dda {
    var d = Dda(vec3<i32>(0), vec3<i32>(0), vec3<f32>(F32_MAX), vec3<f32>(F32_MAX), t0, t1, !(t1 > t0));
    if DENSITY_KIND == DENSITY_KIND_CONSTANT {
        return d;
    }
    let g = scene.majorant;
    let cpu = g.voxels_per_unit;
    let p = ray.origin + ray.dir * t0;
    let last = majorant_resolution() - vec3<i32>(1);
    let gc = min(max(floor((p - g.min) * cpu), vec3<f32>(0.0)), vec3<f32>(last));
    d.cell = vec3<i32>(gc);
    let positive = ray.dir > vec3<f32>(0.0);
    let moving = ray.dir != vec3<f32>(0.0);
    let face = g.min + (vec3<f32>(d.cell) + select(vec3<f32>(0.0), vec3<f32>(1.0), positive)) / cpu;
    let dir = select(vec3<f32>(1.0), ray.dir, moving);
    d.step = select(vec3<i32>(0), select(vec3<i32>(-1), vec3<i32>(1), positive), moving);
    d.t_next = select(vec3<f32>(F32_MAX), t0 + max((face - p) / dir, vec3<f32>(0.0)), moving);
    d.t_delta = select(vec3<f32>(F32_MAX), 1.0 / (cpu * abs(dir)), moving);
    return d;
}

fn dda_next(d: ptr<function, Dda>) -> MajorantSegment {
    if DENSITY_KIND == DENSITY_KIND_CONSTANT {
        (*d).done = true;
        return MajorantSegment((*d).t, (*d).t_end, scene.majorant_max, scene.majorant_min);
    }
    let bounds = majorant_cell((*d).cell);
    let tn = (*d).t_next;
    var axis = 2;
    if tn.x <= tn.y && tn.x <= tn.z {
        axis = 0;
    } else if tn.y <= tn.z {
        axis = 1;
    }
    let exit = tn[axis];
    let next_cell = (*d).cell[axis] + (*d).step[axis];
    var end = exit;
    if exit >= (*d).t_end || next_cell < 0 || next_cell >= majorant_resolution()[axis] {
        (*d).done = true;
        end = (*d).t_end;
    } else {
        (*d).cell[axis] = next_cell;
        (*d).t_next[axis] += (*d).t_delta[axis];
    }
    let seg = MajorantSegment((*d).t, end, bounds.x, bounds.y);
    (*d).t = end;
    return seg;
}
