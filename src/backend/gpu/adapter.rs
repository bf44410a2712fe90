//! Finding a device: the wgpu adapters, the rules that choose one, and what
//! `gpu-info` prints.

use std::fmt::Write;

/// Why no GPU device can be used.
#[derive(Debug, Clone, thiserror::Error)]
pub enum GpuError {
    #[error("no GPU adapter found (backends: {backends}); is a Vulkan driver installed?")]
    NoAdapter { backends: String },
    #[error("WGPU_ADAPTER_NAME={wanted} matches no adapter (found: {found})")]
    NoMatch { wanted: String, found: String },
    #[error(
        "no GPU adapter supports 64-bit float shaders (SHADER_F64), which the assembly needs (found: {found})"
    )]
    NoF64 { found: String },
    #[error(
        "only software adapters have 64-bit float shaders (found: {found}); a software device is for tests, not speed: set WGPU_ADAPTER_NAME to its name to use it anyway"
    )]
    OnlySoftware { found: String },
    #[error("adapter {adapter}: cannot open the device: {message}")]
    Device { adapter: String, message: String },
}

/// What `tiresweep gpu-info` prints about one adapter.
#[derive(Clone, Debug, PartialEq)]
pub struct AdapterSummary {
    pub name: String,
    /// "Vulkan", "Dx12", ...
    pub backend: String,
    pub driver: String,
    pub driver_info: String,
    /// "discrete GPU", "integrated GPU", "virtual GPU", "software (CPU)", "other"
    pub device_type: String,
    /// Device type Cpu (llvmpipe, lavapipe, WARP, SwiftShader).
    pub software: bool,
    /// `SHADER_F64`: required.
    pub f64: bool,
    pub max_storage_buffer_binding_size: u64,
    pub max_buffer_size: u64,
    pub max_compute_workgroups_per_dimension: u32,
    pub max_compute_invocations_per_workgroup: u32,
    pub max_compute_workgroup_storage_size: u32,
}

impl AdapterSummary {
    pub(super) fn of(a: &wgpu::Adapter) -> AdapterSummary {
        let info = a.get_info();
        let limits = a.limits();
        let device_type = match info.device_type {
            wgpu::DeviceType::DiscreteGpu => "discrete GPU",
            wgpu::DeviceType::IntegratedGpu => "integrated GPU",
            wgpu::DeviceType::VirtualGpu => "virtual GPU",
            wgpu::DeviceType::Cpu => "software (CPU)",
            wgpu::DeviceType::Other => "other",
        };
        AdapterSummary {
            name: info.name,
            backend: format!("{:?}", info.backend),
            driver: info.driver,
            driver_info: info.driver_info,
            device_type: device_type.into(),
            software: info.device_type == wgpu::DeviceType::Cpu,
            f64: a.features().contains(wgpu::Features::SHADER_F64),
            max_storage_buffer_binding_size: limits.max_storage_buffer_binding_size,
            max_buffer_size: limits.max_buffer_size,
            max_compute_workgroups_per_dimension: limits.max_compute_workgroups_per_dimension,
            max_compute_invocations_per_workgroup: limits.max_compute_invocations_per_workgroup,
            max_compute_workgroup_storage_size: limits.max_compute_workgroup_storage_size,
        }
    }

    /// "name (backend, device type)"
    /// The error of this adapter's device failing to open.
    pub(super) fn device_error(&self, message: String) -> GpuError {
        GpuError::Device {
            adapter: self.label(),
            message,
        }
    }

    pub fn label(&self) -> String {
        format!("{} ({}, {})", self.name, self.backend, self.device_type)
    }

    /// Preference among usable adapters (higher first).
    fn rank(&self) -> u8 {
        match self.device_type.as_str() {
            "discrete GPU" => 4,
            "integrated GPU" => 3,
            "virtual GPU" => 2,
            "other" => 1,
            _ => 0,
        }
    }
}

/// The backends searched: `WGPU_BACKEND` or Vulkan (+ DX12 on Windows).
/// (those this build has: Vulkan, and DX12 on Windows).
pub(super) fn backends() -> wgpu::Backends {
    wgpu::Backends::from_env().unwrap_or(wgpu::Backends::VULKAN | wgpu::Backends::DX12)
        & wgpu::Instance::enabled_backend_features()
}

/// The searched backends in words, for messages.
pub(super) fn backends_text() -> String {
    let b = backends();
    if b.is_empty() {
        format!(
            "none: WGPU_BACKEND={} names none this build has (Vulkan, and DX12 on Windows)",
            std::env::var("WGPU_BACKEND").unwrap_or_default()
        )
    } else {
        format!("{b:?}")
    }
}

pub(super) fn instance() -> wgpu::Instance {
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
    desc.backends = backends();
    desc.flags = wgpu::InstanceFlags::default().with_env();
    wgpu::Instance::new(desc)
}

pub(super) fn enumerate(instance: &wgpu::Instance) -> Vec<wgpu::Adapter> {
    pollster::block_on(instance.enumerate_adapters(backends()))
}

/// The adapter name wanted through `WGPU_ADAPTER_NAME`, if set.
pub(super) fn wanted_name() -> Option<String> {
    std::env::var("WGPU_ADAPTER_NAME")
        .ok()
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
}

/// Pick the adapter to use among `all` (index), or say why none fits.
/// `allow_software` admits software adapters without naming them.
pub(super) fn choose(
    all: &[AdapterSummary],
    wanted: Option<&str>,
    allow_software: bool,
) -> Result<usize, GpuError> {
    let found = || {
        let list: Vec<String> = all
            .iter()
            .map(|a| format!("{}{}", a.label(), if a.f64 { "" } else { " without f64" }))
            .collect();
        if list.is_empty() {
            "none".to_string()
        } else {
            list.join("; ")
        }
    };
    if all.is_empty() {
        return Err(GpuError::NoAdapter {
            backends: backends_text(),
        });
    }
    if let Some(w) = wanted {
        let w = w.to_lowercase();
        let named: Vec<usize> = (0..all.len())
            .filter(|&i| all[i].name.to_lowercase().contains(&w))
            .collect();
        if named.is_empty() {
            return Err(GpuError::NoMatch {
                wanted: w,
                found: found(),
            });
        }
        // naming an adapter admits it even if it is a software one
        return named
            .iter()
            .copied()
            .find(|&i| all[i].f64)
            .ok_or_else(|| GpuError::NoF64 { found: found() });
    }
    let with_f64 = || (0..all.len()).filter(|&i| all[i].f64);
    if with_f64().next().is_none() {
        return Err(GpuError::NoF64 { found: found() });
    }
    // max_by_key keeps the last of equals: reverse to keep the first
    with_f64()
        .rev()
        .filter(|&i| allow_software || !all[i].software)
        .max_by_key(|&i| all[i].rank())
        .ok_or_else(|| GpuError::OnlySoftware { found: found() })
}

/// Every adapter wgpu finds on the searched backends.
pub fn adapters() -> Vec<AdapterSummary> {
    enumerate(&instance())
        .iter()
        .map(AdapterSummary::of)
        .collect()
}

/// Device nodes (in `/dev`) one of which every hardware GPU driver on
/// Linux opens: DRM (Mesa's Intel, AMD, virtio and Arm drivers), NVIDIA's,
/// WSL's, Qualcomm's, Arm Mali's and Vivante's.
const GPU_NODES: &[&str] = &["dri", "nvidia", "dxg", "kgsl", "mali", "galcore"];

/// Whether `dev` (a `/dev` folder) holds a GPU device node ([`GPU_NODES`];
/// an empty `dri` folder holds none).
fn has_gpu_node(dev: &std::path::Path) -> bool {
    let Ok(entries) = std::fs::read_dir(dev) else {
        return false;
    };
    entries.flatten().any(|e| {
        let name = e.file_name();
        let name = name.to_string_lossy();
        GPU_NODES.iter().any(|p| name.starts_with(p))
            && (name != "dri" || std::fs::read_dir(e.path()).is_ok_and(|mut d| d.next().is_some()))
    })
}

/// Whether `--backend auto` should look for a hardware adapter at all.
/// Probing loads every installed Vulkan driver (Mesa's lavapipe brings
/// LLVM): about 50 ms per process on a machine without a GPU, a fifth of
/// the README sweep. On Linux a hardware adapter needs a device node, so
/// without one `auto` is the CPU at once; elsewhere, or when
/// `WGPU_ADAPTER_NAME` names an adapter (a software one may be meant), it
/// probes. `--backend gpu` always probes (and says why it found none).
pub(crate) fn auto_should_probe() -> bool {
    wanted_name().is_some() || !cfg!(target_os = "linux") || has_gpu_node("/dev".as_ref())
}

/// The adapter `--backend gpu` (and `auto`) would use, or why none.
pub fn selected_adapter(allow_software: bool) -> Result<AdapterSummary, GpuError> {
    let all = adapters();
    let i = choose(&all, wanted_name().as_deref(), allow_software)?;
    Ok(all[i].clone())
}

/// The text of `tiresweep gpu-info`: each adapter, its f64 support and
/// limits, and which one the GPU backend would use.
pub(super) fn report(extra: &dyn Fn(&AdapterSummary) -> String) -> String {
    let all = adapters();
    let mut out = String::new();
    let _ = writeln!(out, "backends searched: {}", backends_text());
    if let Some(w) = wanted_name() {
        let _ = writeln!(out, "WGPU_ADAPTER_NAME={w}");
    }
    if all.is_empty() {
        let _ = writeln!(out, "no adapter found");
    }
    for (i, a) in all.iter().enumerate() {
        let _ = writeln!(out, "adapter {i}: {}", a.name);
        let _ = writeln!(out, "  backend                       {}", a.backend);
        let _ = writeln!(
            out,
            "  driver                        {} {}",
            a.driver, a.driver_info
        );
        let _ = writeln!(out, "  device type                   {}", a.device_type);
        let _ = writeln!(
            out,
            "  f64 shaders (SHADER_F64)      {}",
            if a.f64 { "yes" } else { "no" }
        );
        let _ = writeln!(
            out,
            "  max storage buffer binding    {} MiB",
            a.max_storage_buffer_binding_size >> 20
        );
        let _ = writeln!(
            out,
            "  max buffer size               {} MiB",
            a.max_buffer_size >> 20
        );
        let _ = writeln!(
            out,
            "  max workgroups per dimension  {}",
            a.max_compute_workgroups_per_dimension
        );
        let _ = writeln!(
            out,
            "  max invocations per workgroup {}",
            a.max_compute_invocations_per_workgroup
        );
        let _ = writeln!(
            out,
            "  max workgroup storage         {} KiB",
            a.max_compute_workgroup_storage_size >> 10
        );
        out.push_str(&extra(a));
    }
    let used = match choose(&all, wanted_name().as_deref(), false) {
        Ok(i) => format!("adapter {i}, {}", all[i].label()),
        Err(e) => format!("none: {e}"),
    };
    let _ = writeln!(out, "--backend gpu would use: {used}");
    let auto = match choose(&all, wanted_name().as_deref(), false) {
        _ if !auto_should_probe() => "cpu (no GPU device node in /dev: not probed)".to_string(),
        Ok(i) => format!("gpu on adapter {i}"),
        Err(_) => "cpu".to_string(),
    };
    let _ = writeln!(out, "--backend auto would use: {auto}");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_gpu_device_node_is_what_makes_auto_probe() {
        let dev = std::env::temp_dir().join(format!("tiresweep-dev-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dev);
        std::fs::create_dir_all(dev.join("dri")).unwrap();
        for f in ["null", "tty0", "nvme0n1", "fuse"] {
            std::fs::write(dev.join(f), "").unwrap();
        }
        // a machine without a GPU: ordinary nodes and an empty dri folder
        assert!(!has_gpu_node(&dev));
        assert!(!has_gpu_node(&dev.join("missing")));
        std::fs::write(dev.join("dri/renderD128"), "").unwrap();
        assert!(has_gpu_node(&dev));
        std::fs::remove_dir_all(dev.join("dri")).unwrap();
        assert!(!has_gpu_node(&dev));
        for node in ["nvidiactl", "dxg", "kgsl-3d0", "mali0"] {
            std::fs::write(dev.join(node), "").unwrap();
            assert!(has_gpu_node(&dev), "{node}");
            std::fs::remove_file(dev.join(node)).unwrap();
        }
        std::fs::remove_dir_all(&dev).unwrap();
    }

    fn adapter(name: &str, device_type: &str, f64: bool) -> AdapterSummary {
        AdapterSummary {
            name: name.into(),
            backend: "Vulkan".into(),
            driver: String::new(),
            driver_info: String::new(),
            device_type: device_type.into(),
            software: device_type == "software (CPU)",
            f64,
            max_storage_buffer_binding_size: 1 << 27,
            max_buffer_size: 1 << 28,
            max_compute_workgroups_per_dimension: 65535,
            max_compute_invocations_per_workgroup: 256,
            max_compute_workgroup_storage_size: 16384,
        }
    }

    #[test]
    fn adapter_choice_follows_the_rules() {
        let sw = adapter("llvmpipe (LLVM 19)", "software (CPU)", true);
        let igpu = adapter("Intel UHD", "integrated GPU", true);
        let dgpu = adapter("NVIDIA H100", "discrete GPU", true);
        let nof64 = adapter("Apple M2", "integrated GPU", false);
        // no adapter at all
        let e = choose(&[], None, false).unwrap_err();
        assert!(e.to_string().contains("no GPU adapter found"), "{e}");
        // a software adapter only when allowed or named
        let only_sw = [sw.clone()];
        let e = choose(&only_sw, None, false).unwrap_err();
        assert!(matches!(e, GpuError::OnlySoftware { .. }), "{e}");
        assert!(e.to_string().contains("llvmpipe"), "{e}");
        assert_eq!(choose(&only_sw, None, true).unwrap(), 0);
        assert_eq!(choose(&only_sw, Some("LLVMpipe"), false).unwrap(), 0);
        // hardware first: discrete over integrated over software
        let mixed = [sw.clone(), igpu.clone(), dgpu.clone()];
        assert_eq!(choose(&mixed, None, true).unwrap(), 2);
        assert_eq!(choose(&[sw.clone(), igpu.clone()], None, true).unwrap(), 1);
        // no f64 anywhere: the error says so
        let e = choose(std::slice::from_ref(&nof64), None, true).unwrap_err();
        assert!(e.to_string().contains("SHADER_F64"), "{e}");
        assert!(
            e.to_string()
                .contains("Apple M2 (Vulkan, integrated GPU) without f64"),
            "{e}"
        );
        // a named adapter without f64 is refused, not replaced by another
        let e = choose(&[nof64, dgpu], Some("apple"), false).unwrap_err();
        assert!(matches!(e, GpuError::NoF64 { .. }), "{e}");
        // a name that matches nothing
        let e = choose(&mixed, Some("radeon"), false).unwrap_err();
        assert!(
            e.to_string()
                .contains("WGPU_ADAPTER_NAME=radeon matches no adapter"),
            "{e}"
        );
    }
}
