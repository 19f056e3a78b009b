//! Which renderer the viewer starts on: `auto` (the default), `cpu` or `gpu`,
//! resolved against the adapters the window found, with the reason the status
//! bar shows.
//!
//! How it works: the GPU backend renders on the window's own wgpu device. When
//! that device is a hardware GPU (discrete, integrated or virtual), `auto`
//! renders on it. When it is a software rasteriser (Mesa's lavapipe/llvmpipe,
//! SwiftShader: wgpu's `DeviceType::Cpu`), the compute shaders run on the CPU
//! through a Vulkan emulation, several times slower than the rayon renderer
//! (`volscope bench` on a 2-core machine: `ms_cloud` 512x512 volpath 925 ms a
//! frame on the CPU against 1,761 ms on lavapipe), so `auto` picks the CPU. A
//! window drawn with OpenGL has no wgpu device at all: the CPU again. `gpu`
//! forces the GPU whenever the window has a wgpu device, software or not.

use crate::backend::Backend;

/// The backend asked for on the command line.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BackendChoice {
    /// A hardware GPU when the window has one, else the CPU.
    #[default]
    Auto,
    /// The CPU renderer.
    Cpu,
    /// The GPU renderer on the window's device, whatever it is.
    Gpu,
}

impl std::str::FromStr for BackendChoice {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "auto" => Ok(Self::Auto),
            "cpu" => Ok(Self::Cpu),
            "gpu" => Ok(Self::Gpu),
            _ => Err(format!("unknown backend {s:?}: expected \"auto\", \"cpu\" or \"gpu\"")),
        }
    }
}

/// What the viewer knows of a wgpu adapter.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct AdapterSummary {
    /// Its name ("llvmpipe (LLVM 15.0.6, 256 bits)", "NVIDIA GeForce RTX 4090").
    pub name: String,
    /// What kind of device it is.
    pub device_type: wgpu::DeviceType,
}

impl AdapterSummary {
    /// From wgpu's adapter information.
    pub fn of(info: &wgpu::AdapterInfo) -> Self {
        Self { name: info.name.clone(), device_type: info.device_type }
    }

    /// A software rasteriser rather than a GPU. `Other` (a driver that does
    /// not say) counts as hardware: forcing the CPU on a real GPU would cost
    /// more than trying it.
    pub fn is_software(&self) -> bool {
        self.device_type == wgpu::DeviceType::Cpu
    }
}

/// The backend a choice resolves to, and why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ResolvedBackend {
    /// The backend to render on.
    pub backend: Backend,
    /// Why, for the status bar ("the only GPU adapter is a software renderer,
    /// llvmpipe ...").
    pub why: String,
}

/// Resolves `choice` given the window's adapter (`None` when the window runs
/// on OpenGL) and every adapter wgpu found.
pub fn resolve(choice: BackendChoice, window: Option<&AdapterSummary>, all: &[AdapterSummary]) -> ResolvedBackend {
    let pick = |backend, why: String| ResolvedBackend { backend, why };
    match (choice, window) {
        (BackendChoice::Cpu, _) => pick(Backend::Cpu, "asked for with --backend cpu".into()),
        (_, None) => {
            pick(Backend::Cpu, "the window runs on OpenGL, without the wgpu device the GPU backend needs".into())
        }
        (BackendChoice::Gpu, Some(w)) => pick(Backend::Gpu, format!("asked for with --backend gpu, on {}", w.name)),
        (BackendChoice::Auto, Some(w)) if !w.is_software() => {
            pick(Backend::Gpu, format!("hardware adapter {}", w.name))
        }
        (BackendChoice::Auto, Some(w)) => match all.iter().find(|a| !a.is_software()) {
            // wgpu ranks software adapters last, so this is rare: the window's
            // surface could not be presented by the hardware one.
            Some(hw) => pick(
                Backend::Cpu,
                format!(
                    "the window's GPU adapter is a software renderer, {}; {} does not drive the window",
                    w.name, hw.name
                ),
            ),
            None => pick(Backend::Cpu, format!("the only GPU adapter is a software renderer, {}", w.name)),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use wgpu::DeviceType;

    fn adapter(name: &str, device_type: DeviceType) -> AdapterSummary {
        AdapterSummary { name: name.into(), device_type }
    }

    #[test]
    fn auto_takes_a_hardware_gpu_and_leaves_a_software_one() {
        let lavapipe = adapter("llvmpipe (LLVM 15.0.6, 256 bits)", DeviceType::Cpu);
        let r = resolve(BackendChoice::Auto, Some(&lavapipe), std::slice::from_ref(&lavapipe));
        assert_eq!(r.backend, Backend::Cpu);
        assert_eq!(r.why, "the only GPU adapter is a software renderer, llvmpipe (LLVM 15.0.6, 256 bits)");
        for t in [DeviceType::DiscreteGpu, DeviceType::IntegratedGpu, DeviceType::VirtualGpu, DeviceType::Other] {
            let gpu = adapter("a GPU", t);
            let r = resolve(BackendChoice::Auto, Some(&gpu), &[lavapipe.clone(), gpu.clone()]);
            assert_eq!(r.backend, Backend::Gpu, "{t:?}");
        }
        // A software window beside a hardware adapter: still the CPU, and the
        // reason names both.
        let hw = adapter("RTX", DeviceType::DiscreteGpu);
        let r = resolve(BackendChoice::Auto, Some(&lavapipe), &[lavapipe.clone(), hw]);
        assert_eq!(r.backend, Backend::Cpu);
        assert!(r.why.contains("llvmpipe") && r.why.contains("RTX"), "{}", r.why);
    }

    #[test]
    fn forced_choices_hold_and_opengl_means_the_cpu() {
        let lavapipe = adapter("llvmpipe", DeviceType::Cpu);
        assert_eq!(resolve(BackendChoice::Gpu, Some(&lavapipe), &[]).backend, Backend::Gpu);
        let hw = adapter("RTX", DeviceType::DiscreteGpu);
        assert_eq!(resolve(BackendChoice::Cpu, Some(&hw), &[]).backend, Backend::Cpu);
        for c in [BackendChoice::Auto, BackendChoice::Gpu] {
            let r = resolve(c, None, &[]);
            assert_eq!(r.backend, Backend::Cpu);
            assert!(r.why.contains("OpenGL"), "{}", r.why);
        }
    }

    #[test]
    fn choices_parse_from_their_names_and_nothing_else() {
        assert_eq!("auto".parse::<BackendChoice>(), Ok(BackendChoice::Auto));
        assert_eq!("GPU".parse::<BackendChoice>(), Ok(BackendChoice::Gpu));
        assert_eq!("cpu".parse::<BackendChoice>(), Ok(BackendChoice::Cpu));
        let e = "cuda".parse::<BackendChoice>().unwrap_err();
        assert!(e.contains("\"cuda\"") && e.contains("auto"), "{e}");
    }
}
