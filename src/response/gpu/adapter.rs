//! Adapter probing: which adapter the GPU backend opens, and what it is.
//!
//! Preference: a discrete GPU, then integrated, virtual, other, and a CPU/software
//! rasterizer (lavapipe, llvmpipe, WARP) last; among equals a native API over GL.
//! [`ADAPTER_ENV`] overrides the ranking by name. Whether `auto` takes the adapter found is
//! decided in [`crate::response::select`], not here.

use std::fmt;

use super::{GpuError, Precision};

/// Environment variable that picks an adapter by (case-insensitive) name substring, e.g.
/// `QUAKESPEC_GPU_ADAPTER=llvmpipe` forces the software rasterizer on a machine with a GPU.
pub const ADAPTER_ENV: &str = "QUAKESPEC_GPU_ADAPTER";

/// What `quakespec bench` and `--backend auto` print about the adapter.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AdapterSummary {
    pub name: String,
    /// "DiscreteGpu", "IntegratedGpu", "VirtualGpu", "Cpu" or "Other".
    pub device_type: String,
    /// "vulkan", "metal", "dx12", "gl", ...
    pub backend: String,
    pub has_f64: bool,
}

impl AdapterSummary {
    pub(super) fn of(adapter: &wgpu::Adapter) -> Self {
        let info = adapter.get_info();
        AdapterSummary {
            name: info.name,
            device_type: format!("{:?}", info.device_type),
            backend: info.backend.to_str().to_string(),
            has_f64: adapter.features().contains(wgpu::Features::SHADER_F64),
        }
    }

    /// A CPU/software rasterizer (lavapipe, llvmpipe, WARP): it runs the kernel on the CPU,
    /// slower than the CPU backend itself.
    pub fn is_software(&self) -> bool {
        self.device_type == format!("{:?}", wgpu::DeviceType::Cpu)
    }
}

impl fmt::Display for AdapterSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} ({}, {}, {})",
            self.name,
            self.device_type,
            self.backend,
            if self.has_f64 { "f64" } else { "no f64" }
        )
    }
}

/// The adapter [`GpuBackend::new`](super::GpuBackend::new) would pick; starts no device.
/// The error is always [`GpuError::NoAdapter`], saying what was found instead.
pub fn probe_adapter() -> Result<AdapterSummary, GpuError> {
    choose_adapter(&new_instance()).map(|a| AdapterSummary::of(&a))
}

pub(super) fn new_instance() -> wgpu::Instance {
    // From the environment, so WGPU_BACKEND and friends work as wgpu documents them.
    wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env())
}

/// Preference among adapters: a discrete GPU first, then integrated, virtual, other, and a
/// CPU/software rasterizer last; among equals, a native API over GL.
fn adapter_rank(device_type: wgpu::DeviceType, backend: wgpu::Backend) -> (u8, u8) {
    let device = match device_type {
        wgpu::DeviceType::DiscreteGpu => 4,
        wgpu::DeviceType::IntegratedGpu => 3,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Other => 1,
        wgpu::DeviceType::Cpu => 0,
    };
    let api = match backend {
        wgpu::Backend::Vulkan | wgpu::Backend::Metal | wgpu::Backend::Dx12 => 1,
        _ => 0,
    };
    (device, api)
}

pub(super) fn choose_adapter(instance: &wgpu::Instance) -> Result<wgpu::Adapter, GpuError> {
    let all = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()));
    let names: Vec<String> = all.iter().map(|a| a.get_info().name).collect();
    let usable: Vec<wgpu::Adapter> = all
        .into_iter()
        .filter(|a| {
            a.get_downlevel_capabilities()
                .flags
                .contains(wgpu::DownlevelFlags::COMPUTE_SHADERS)
        })
        .collect();
    if let Ok(want) = std::env::var(ADAPTER_ENV) {
        let want_l = want.to_ascii_lowercase();
        return usable
            .into_iter()
            .find(|a| a.get_info().name.to_ascii_lowercase().contains(&want_l))
            .ok_or_else(|| {
                GpuError::NoAdapter(format!(
                    "{ADAPTER_ENV}={want} matches no adapter with compute shaders (found: {})",
                    if names.is_empty() {
                        "none".to_string()
                    } else {
                        names.join("; ")
                    }
                ))
            });
    }
    usable
        .into_iter()
        .max_by_key(|a| {
            let info = a.get_info();
            adapter_rank(info.device_type, info.backend)
        })
        .ok_or_else(|| {
            GpuError::NoAdapter(if names.is_empty() {
                "wgpu found none (no GPU driver; on Linux, Mesa's lavapipe \
                 (mesa-vulkan-drivers) gives a software one)"
                    .to_string()
            } else {
                format!("none of [{}] has compute shaders", names.join("; "))
            })
        })
}

/// Whether an adapter with `features` can run the kernel at `precision`; the error names
/// the adapter.
pub fn check_precision(
    adapter: &str,
    device_type: &str,
    features: wgpu::Features,
    precision: Precision,
) -> Result<(), GpuError> {
    if precision == Precision::F64 && !features.contains(wgpu::Features::SHADER_F64) {
        return Err(GpuError::NoF64 {
            adapter: adapter.to_string(),
            device_type: device_type.to_string(),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use wgpu::{Backend, DeviceType};

    /// discrete > integrated > virtual > other > software, whatever the API; a native API
    /// over GL only between adapters of one kind.
    #[test]
    fn adapters_rank_hardware_first_and_software_last() {
        let order = [
            DeviceType::DiscreteGpu,
            DeviceType::IntegratedGpu,
            DeviceType::VirtualGpu,
            DeviceType::Other,
            DeviceType::Cpu,
        ];
        for w in order.windows(2) {
            assert!(
                adapter_rank(w[0], Backend::Gl) > adapter_rank(w[1], Backend::Vulkan),
                "{:?} on GL must outrank {:?} on Vulkan",
                w[0],
                w[1]
            );
        }
        for t in order {
            for native in [Backend::Vulkan, Backend::Metal, Backend::Dx12] {
                assert!(
                    adapter_rank(t, native) > adapter_rank(t, Backend::Gl),
                    "{t:?}"
                );
            }
        }
    }

    #[test]
    fn only_a_cpu_device_type_is_software() {
        let summary = |device_type: DeviceType| AdapterSummary {
            name: "x".into(),
            device_type: format!("{device_type:?}"),
            backend: "vulkan".into(),
            has_f64: false,
        };
        assert!(summary(DeviceType::Cpu).is_software());
        for t in [
            DeviceType::DiscreteGpu,
            DeviceType::IntegratedGpu,
            DeviceType::VirtualGpu,
            DeviceType::Other,
        ] {
            assert!(!summary(t).is_software(), "{t:?}");
        }
    }
}
