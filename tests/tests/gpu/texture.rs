//! Proves the GPU test helper end to end: a volume uploaded as a 3D texture reads back unchanged
//! through a compute shader from `shaders/`.

#![allow(
    clippy::unwrap_used,
    clippy::float_cmp,
    reason = "test code: a panic is a failure, and exact values are the point"
)]

use voltf_tests::gpu::test_gpu;
use wgpu::util::DeviceExt;

const PROBE_WGSL: &str = voltf_render::shaders::TEXTURE_PROBE.source;

#[test]
fn volume_texture_round_trip() {
    let Some(gpu) = test_gpu("volume_texture_round_trip") else {
        return;
    };
    eprintln!("adapter: {:?}", gpu.info);
    let dims = [9u32, 7, 5];
    let values: Vec<f32> = (0..dims[2])
        .flat_map(|z| {
            (0..dims[1])
                .flat_map(move |y| (0..dims[0]).map(move |x| (x + 10 * y + 100 * z) as f32 + 0.5))
        })
        .collect();

    let device = &gpu.device;
    let texture = device.create_texture_with_data(
        &gpu.queue,
        &wgpu::TextureDescriptor {
            label: Some("probe volume"),
            size: wgpu::Extent3d {
                width: dims[0],
                height: dims[1],
                depth_or_array_layers: dims[2],
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D3,
            format: wgpu::TextureFormat::R32Float,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        },
        wgpu::util::TextureDataOrder::LayerMajor,
        bytemuck::cast_slice(&values),
    );
    let size_bytes = size_of_val(values.as_slice()) as u64;
    let out = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("probe out"),
        size: size_bytes,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let readback = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("probe readback"),
        size: size_bytes,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("texture_probe.wgsl"),
        source: wgpu::ShaderSource::Wgsl(PROBE_WGSL.into()),
    });
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some("probe"),
        layout: None,
        module: &module,
        entry_point: Some("probe"),
        compilation_options: wgpu::PipelineCompilationOptions::default(),
        cache: None,
    });
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("probe"),
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(&view),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: out.as_entire_binding(),
            },
        ],
    });
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
    {
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bind_group, &[]);
        pass.dispatch_workgroups(
            dims[0].div_ceil(4),
            dims[1].div_ceil(4),
            dims[2].div_ceil(4),
        );
    }
    encoder.copy_buffer_to_buffer(&out, 0, &readback, 0, size_bytes);
    gpu.queue.submit([encoder.finish()]);

    let slice = readback.slice(..);
    slice.map_async(wgpu::MapMode::Read, |r| r.expect("map failed"));
    gpu.wait();
    let got: Vec<f32> =
        bytemuck::cast_slice(&slice.get_mapped_range().expect("mapped range")).to_vec();
    assert_eq!(got.len(), values.len());
    for (i, (g, want)) in got.iter().zip(&values).enumerate() {
        assert!(
            g.to_bits() == want.to_bits(),
            "texel {i}: got {g}, want {want}"
        );
    }
}
