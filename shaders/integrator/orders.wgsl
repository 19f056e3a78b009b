// Contributions by scattering order: src/integrator/orders.rs (`OrderSink`) on
// the GPU. With ORDERS on, volpath.wgsl adds each contribution beside its
// `radiance +=` into `order_layers` (render_entry.wgsl, binding 9) at its order,
// light or emission, as the CPU's sink does into
// src/order_accumulator.rs; with ORDERS off (the plain render) the calls sit
// behind `if ORDERS`, a constant once the pipeline is made, and the driver
// removes them with what feeds them.
//
// How it works: the layers are planes of f32 RGB, one plane per layer with the
// pixels fastest: element (layer * pixels + pixel) * 3 + channel, so that
// neighbouring invocations write neighbouring words. Layers 0..=K are orders
// 0..=K and layer K + 1 (= ORDER_LAYERS - 1) the rest; with EMIT the emission
// layers follow as ORDER_LAYERS more (emission reported without its
// (1 - albedo) factor, as on the CPU). Each invocation owns its pixel's words
// and the frames of a pass run one after another, so the read-modify-write
// needs no atomics. The sums are f32 across frames (src/gpu/orders.rs says what
// that costs in precision); src/gpu/orders.rs reads them back into an
// `OrderAccumulator`.

// Order layers on (`GpuRenderer::set_orders`); set with ORDER_LAYERS by
// `order_constants` in src/gpu/orders.rs.
override ORDERS: bool = false;
// Layers per kind: K + 2 (orders 0..=K and the rest).
override ORDER_LAYERS: u32 = 2u;

// `Contribution::Light` and `Contribution::Emission`.
const CONTRIBUTION_LIGHT: u32 = 0u;
const CONTRIBUTION_EMISSION: u32 = 1u;

// The pixel whose layers `order_add` writes: set by render_frame.
var<private> order_pixel: u32;

// `OrderSink::add`: `value` at scattering order `order` (above K: the rest).
fn order_add(order: u32, kind: u32, value: vec3<f32>) {
    let layer = kind * ORDER_LAYERS + min(order, ORDER_LAYERS - 1u);
    let i = (layer * scene.width * scene.height + order_pixel) * 3u;
    order_layers[i] += value.x;
    order_layers[i + 1u] += value.y;
    order_layers[i + 2u] += value.z;
}
