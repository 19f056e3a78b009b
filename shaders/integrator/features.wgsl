// The specialisation, mirroring src/integrator/features.rs: the
// pipeline-overridable constants are set per scene from the one `KernelFeatures`
// (`pipeline_constants` in src/gpu/pipeline.rs), so a homogeneous medium compiles
// no density lookup and uses the closed-form light transmittance, an isotropic
// medium compiles no HG, a medium without emission no emission term, and so on.
//
// How it works: each constant is one field of `SharedFeatures`, `RayMarchFeatures`
// or `VolpathFeatures` (noted beside it), and `VOLPATH` is the variant of
// `IntegratorFeatures`. Branches on them are constant once the pipeline is
// created, and the driver removes the dead ones. `SharedFeatures::sampler` is
// `SAMPLER` in rng.wgsl, which the test kernels share.
//
// Keep in sync with `pipeline_constants` in src/gpu/pipeline.rs. The enums' values
// are named in the prelude (DENSITY_KIND_GRID, ...: `WgslCode`, src/gpu/wgsl_code.rs).

// shared.shape_box
override SHAPE_BOX: bool = false;
// shared.density: constant, procedural noise, voxel grid or sparse brick grid.
override DENSITY_KIND: u32 = 0u;
// shared.emission, with EMIT: constant Le, blackbody of a temperature grid, or
// colour times a grid.
override EMISSION_KIND: u32 = 0u;
// ray_march.light: closed form (homogeneous), marched, or baked optical depth.
override LIGHT_KIND: u32 = 0u;
// shared.scatter
override SCATTER: bool = true;
// shared.emit
override EMIT: bool = false;
// shared.hg
override HG: bool = true;
// ray_march.termination: none, cut-off or Russian roulette.
override TERMINATION: u32 = 0u;
// ray_march.backward
override BACKWARD: bool = false;
// ray_march.energy_conserving
override ENERGY_CONSERVING: bool = false;
// ray_march.jitter
override JITTER: bool = true;
// shared.pixel_jitter
override PIXEL_JITTER: bool = true;
// IntegratorFeatures::Volpath: volpath (volpath.wgsl) instead of the ray marcher.
override VOLPATH: bool = false;
// shared.env: the background lights the medium (`background_lights`).
override ENV: bool = false;
// ray_march.octaves: octaves of the multiple-scattering approximation (1:
// single scattering; at most MAX_OCTAVES).
override OCTAVES: u32 = 1u;
// shared.motion: motion blur, each camera sample at its time in the shutter
// (medium.wgsl `read_point()`).
override MOTION: bool = false;
// volpath.estimator: ESTIMATOR_RATIO, ESTIMATOR_DELTA or ESTIMATOR_RESIDUAL_RATIO
// (the shadow rays' estimator, tracking.wgsl `transmittance()`).
override ESTIMATOR: u32 = 0u;
// volpath.free_flight: FREE_FLIGHT_DELTA or FREE_FLIGHT_DECOMPOSITION (the path
// segments' free flights, tracking.wgsl `component()`).
override FREE_FLIGHT: u32 = 0u;
