//! A wgpu device and queue, headless or handed in.
//!
//! How it works: [`GpuContext::new_headless`] asks wgpu for the highest-performance
//! adapter on any backend (a real GPU, or Mesa's lavapipe, a CPU Vulkan driver),
//! and a device with the adapter's storage-buffer limits (voxel grids and 1080p
//! accumulation buffers exceed WebGPU's defaults) and timestamp queries where the
//! adapter has them. It installs an uncaptured-error handler that records instead
//! of panicking (wgpu's default panics) and a device-lost callback, both read by
//! [`GpuContext::check_lost`].

use super::GpuError;
use std::sync::{Arc, Mutex};

/// What volscope asks of a device (headless, and the viewer's window through
/// eframe): WebGPU's default limits but the adapter's own storage-buffer sizes
/// (voxel grids and large accumulation buffers exceed the 128 MiB default), a
/// 2D texture size of 8192 (or the adapter's, if smaller) as egui wants for
/// large displays, and timestamp queries where the adapter has them.
pub fn device_descriptor(adapter: &wgpu::Adapter) -> wgpu::DeviceDescriptor<'static> {
    let available = adapter.limits();
    let base = if adapter.get_info().backend == wgpu::Backend::Gl {
        wgpu::Limits::downlevel_webgl2_defaults()
    } else {
        wgpu::Limits::default()
    };
    wgpu::DeviceDescriptor {
        label: Some("volscope"),
        required_features: adapter.features() & wgpu::Features::TIMESTAMP_QUERY,
        required_limits: wgpu::Limits {
            max_storage_buffer_binding_size: available.max_storage_buffer_binding_size,
            max_buffer_size: available.max_buffer_size,
            max_texture_dimension_2d: available.max_texture_dimension_2d.min(8192),
            ..base
        },
        experimental_features: wgpu::ExperimentalFeatures::disabled(),
        memory_hints: wgpu::MemoryHints::Performance,
        trace: wgpu::Trace::Off,
    }
}

/// A device and queue to render with.
#[derive(Clone, Debug)]
pub struct GpuContext {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// What the adapter is, when known (a device handed in may come without it).
    pub adapter_info: Option<wgpu::AdapterInfo>,
    lost: Arc<Mutex<Option<String>>>,
}

impl GpuContext {
    /// Creates a device on the best adapter, without a window.
    pub fn new_headless() -> Result<Self, GpuError> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: None,
            apply_limit_buckets: false,
        }))
        .map_err(|e| GpuError::NoAdapter(e.to_string()))?;
        let info = adapter.get_info();
        // An OpenGL adapter without compute shaders (what wgpu finds when no
        // Vulkan driver is installed) cannot run the renderer at all: say so,
        // rather than failing later on a storage-buffer limit of 0.
        let compute = adapter.get_downlevel_capabilities().flags.contains(wgpu::DownlevelFlags::COMPUTE_SHADERS);
        if !compute || adapter.limits().max_storage_buffer_binding_size == 0 {
            return Err(GpuError::NoAdapter(format!(
                "the only adapter, {} ({:?}), has no compute shaders or storage buffers",
                info.name, info.backend
            )));
        }
        let (device, queue) = pollster::block_on(adapter.request_device(&device_descriptor(&adapter)))
            .map_err(|e| GpuError::RequestDevice { adapter: info.name.clone(), message: e.to_string() })?;
        Ok(Self::from_device(device, queue, Some(info)))
    }

    /// Wraps a device created elsewhere (eframe's, in the viewer).
    pub fn from_device(device: wgpu::Device, queue: wgpu::Queue, adapter_info: Option<wgpu::AdapterInfo>) -> Self {
        let lost = Arc::new(Mutex::new(None));
        let l = lost.clone();
        device.set_device_lost_callback(move |reason, message| {
            if let Ok(mut slot) = l.lock() {
                *slot = Some(format!("{reason:?}: {message}"));
            }
        });
        // wgpu panics on errors outside an error scope by default; every call of
        // ours is scoped, so anything that lands here is logged, not fatal.
        device.on_uncaptured_error(Arc::new(|e| eprintln!("volscope: uncaptured GPU error: {e}")));
        Self { device, queue, adapter_info, lost }
    }

    /// Wraps a device that belongs to someone else (`gpu::run`'s caller) without
    /// installing volscope's lost-device callback and error handler, which would
    /// replace the owner's. A lost device still surfaces, as an error of the next
    /// call or wait.
    pub fn borrowed(device: wgpu::Device, queue: wgpu::Queue) -> Self {
        Self { device, queue, adapter_info: None, lost: Arc::new(Mutex::new(None)) }
    }

    /// A one-line description of the adapter.
    pub fn describe(&self) -> String {
        match &self.adapter_info {
            Some(i) => format!("{} ({:?}, {:?})", i.name, i.backend, i.device_type),
            None => "a GPU device handed in by the caller".to_string(),
        }
    }

    /// True when timestamp queries are available.
    pub fn has_timestamps(&self) -> bool {
        self.device.features().contains(wgpu::Features::TIMESTAMP_QUERY)
    }

    /// An error if the device has been lost.
    pub fn check_lost(&self) -> Result<(), GpuError> {
        match self.lost.lock().ok().and_then(|s| s.clone()) {
            Some(m) => Err(GpuError::DeviceLost(m)),
            None => Ok(()),
        }
    }

    /// Waits for all submitted work.
    pub fn wait(&self) -> Result<(), GpuError> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| GpuError::Operation { operation: "wait", message: e.to_string() })?;
        self.check_lost()
    }

    /// Runs `f` inside a validation and out-of-memory error scope and reports what
    /// it raised.
    pub fn scoped<T>(&self, operation: &'static str, f: impl FnOnce() -> T) -> Result<T, GpuError> {
        let oom = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let validation = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let value = f();
        let v = pollster::block_on(validation.pop());
        let o = pollster::block_on(oom.pop());
        if let Some(e) = v.or(o) {
            self.check_lost()?;
            return Err(GpuError::Operation { operation, message: e.to_string() });
        }
        Ok(value)
    }
}
