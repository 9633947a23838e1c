//! A headless wgpu device for the CLI and tests: no window, no surface.

use crate::device::health::DeviceHealth;
use crate::error::RenderError;

/// Which adapter to prefer when several exist.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum AdapterPreference {
    /// A hardware GPU (discrete, then integrated) when there is one, else a CPU adapter.
    #[default]
    Hardware,
    /// A CPU adapter (Mesa lavapipe) when there is one: the same image on every machine, as
    /// the tests render.
    Cpu,
}

/// A device and queue with the adapter's description.
pub struct HeadlessGpu {
    /// The adapter's name, backend and type.
    pub info: wgpu::AdapterInfo,
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// Its loss and uncaught errors (recorded instead of panicking).
    pub health: DeviceHealth,
}

/// Makes a device on the preferred adapter, with the downlevel limits raised to the adapter's
/// texture sizes (so large volumes fit) and the
/// [`optional_features`](crate::device::features::optional_features)
/// the adapter offers, as `voltf_tests::gpu` does.
pub fn headless_gpu(preference: AdapterPreference) -> Result<HeadlessGpu, RenderError> {
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
        backends: wgpu::Backends::from_env().unwrap_or(wgpu::Backends::PRIMARY),
        ..wgpu::InstanceDescriptor::new_without_display_handle()
    });
    let mut adapters = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()));
    if adapters.is_empty() {
        return Err(RenderError::NoAdapter(
            "the instance lists no adapters (install Mesa's lavapipe: mesa-vulkan-drivers)"
                .to_owned(),
        ));
    }
    adapters.sort_by_key(|a| rank(preference, a.get_info().device_type));
    let adapter = adapters.swap_remove(0);
    let info = adapter.get_info();
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("voltf headless device"),
        required_features: crate::device::features::optional_features(&adapter),
        required_limits: wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits()),
        ..Default::default()
    }))
    .map_err(|e| RenderError::NoAdapter(format!("request_device failed on {}: {e}", info.name)))?;
    let health = DeviceHealth::watch(&device);
    Ok(HeadlessGpu {
        info,
        device,
        queue,
        health,
    })
}

/// Sort key: lower is preferred.
fn rank(preference: AdapterPreference, ty: wgpu::DeviceType) -> u8 {
    match (preference, ty) {
        (AdapterPreference::Cpu, wgpu::DeviceType::Cpu)
        | (AdapterPreference::Hardware, wgpu::DeviceType::DiscreteGpu) => 0,
        (AdapterPreference::Cpu, wgpu::DeviceType::DiscreteGpu)
        | (AdapterPreference::Hardware, wgpu::DeviceType::IntegratedGpu) => 1,
        (AdapterPreference::Cpu, wgpu::DeviceType::IntegratedGpu)
        | (AdapterPreference::Hardware, wgpu::DeviceType::VirtualGpu) => 2,
        (AdapterPreference::Hardware, wgpu::DeviceType::Cpu) => 3,
        _ => 4,
    }
}
