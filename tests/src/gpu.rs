//! A wgpu device for tests, preferring a CPU adapter (Mesa lavapipe) so results are the same on
//! every machine.
//!
//! When no adapter exists the tests skip *loudly*, unless `VOLTF_REQUIRE_GPU=1` is set (as
//! `.ci/run` does), in which case they fail.

/// The environment variable that turns a missing adapter into a failure.
pub const REQUIRE_GPU_VAR: &str = "VOLTF_REQUIRE_GPU";

/// A device and queue on the chosen adapter.
pub struct TestGpu {
    /// The adapter's description (name, backend, device type).
    pub info: wgpu::AdapterInfo,
    /// The adapter (to request another device on the same instance).
    pub adapter: wgpu::Adapter,
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
}

/// Whether `VOLTF_REQUIRE_GPU=1` is set.
pub fn gpu_required() -> bool {
    std::env::var(REQUIRE_GPU_VAR).is_ok_and(|v| v.trim() == "1")
}

/// Makes a device on the best adapter for tests: a `DeviceType::Cpu` adapter when there is one,
/// else any other.
///
/// Returns `None` (after printing a loud notice) when there is no adapter and
/// `VOLTF_REQUIRE_GPU` is unset; panics when it is set to 1.
pub fn test_gpu(test_name: &str) -> Option<TestGpu> {
    match try_test_gpu() {
        Ok(gpu) => Some(gpu),
        Err(why) => {
            assert!(
                !gpu_required(),
                "{test_name}: {REQUIRE_GPU_VAR}=1 but no usable wgpu adapter: {why}. \
                 Install Mesa's lavapipe (apt-get install mesa-vulkan-drivers)."
            );
            loud_skip_notice(&format!(
                "\n==============================================================\n\
                 SKIPPING GPU TEST {test_name}: no wgpu adapter ({why}).\n\
                 Set {REQUIRE_GPU_VAR}=1 to make this a failure.\n\
                 ==============================================================\n"
            ));
            None
        }
    }
}

fn try_test_gpu() -> Result<TestGpu, String> {
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
        backends: wgpu::Backends::from_env().unwrap_or(wgpu::Backends::PRIMARY),
        ..wgpu::InstanceDescriptor::new_without_display_handle()
    });
    let adapters = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()));
    let mut adapters: Vec<wgpu::Adapter> = adapters;
    if adapters.is_empty() {
        return Err("the instance lists no adapters".to_owned());
    }
    // A CPU adapter first: deterministic results and the same as CI.
    adapters.sort_by_key(|a| match a.get_info().device_type {
        wgpu::DeviceType::Cpu => 0,
        wgpu::DeviceType::DiscreteGpu => 1,
        wgpu::DeviceType::IntegratedGpu => 2,
        _ => 3,
    });
    let adapter = adapters.swap_remove(0);
    let info = adapter.get_info();
    let (device, queue) = request_device(&adapter)?;
    Ok(TestGpu {
        info,
        adapter,
        device,
        queue,
    })
}

fn request_device(adapter: &wgpu::Adapter) -> Result<(wgpu::Device, wgpu::Queue), String> {
    pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("voltf test device"),
        required_features: voltf_render::device::optional_features(adapter),
        required_limits: wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits()),
        ..Default::default()
    }))
    .map_err(|e| format!("request_device failed on {}: {e}", adapter.get_info().name))
}

impl TestGpu {
    /// Another device on the same adapter and instance (as a host recreating its device
    /// would get).
    pub fn another_device(&self) -> Self {
        let (device, queue) = request_device(&self.adapter).expect("a second device");
        Self {
            info: self.info.clone(),
            adapter: self.adapter.clone(),
            device,
            queue,
        }
    }

    /// Waits for all submitted work; software adapters can be slow, so no timeout.
    pub fn wait(&self) {
        self.device
            .poll(wgpu::PollType::Wait {
                submission_index: None,
                timeout: None,
            })
            .expect("device poll failed");
    }
}

/// Prints a skip notice on stderr, where cargo test shows it even for passing tests.
#[expect(clippy::print_stderr, reason = "a skipped GPU test must say so loudly")]
pub fn loud_skip_notice(text: &str) {
    eprintln!("{text}");
}

/// The frame of `preset`'s recipe for `view` on `context`, with the 1D LUT as its only table
/// (post-classification and the intensity projections).
///
/// # Panics
/// When the frame fails (a test failure).
pub fn render_with_lut(
    context: &voltf_render::GpuContext,
    volume: &std::sync::Arc<voltf_core::Volume>,
    preset: &voltf_core::preset::Preset,
    technique: voltf_core::preset::Technique,
    view: &voltf_render::View,
) -> voltf_render::Image {
    let recipe = voltf_render::Recipe::new(volume, preset, technique);
    let tables = voltf_render::SceneTables {
        tf2d: None,
        ..voltf_render::SceneTables::of_recipe(
            &recipe,
            &voltf_render::FieldRanges::default(),
            None,
            1,
        )
    };
    match context.render_image(volume, &tables, &recipe.params(view)) {
        Ok(image) => image,
        Err(e) => panic!("{}: {e}", volume.name()),
    }
}
