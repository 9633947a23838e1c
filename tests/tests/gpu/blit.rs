//! The viewport's composite (`passes::blit`): a frame as large as its rect lands in it texel
//! for texel (the linear sampler read at texel centres), a smaller frame is stretched and
//! filtered, and the target outside the rect keeps what was there.

#![allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]

use voltf_render::passes::blit::{Blit, BlitBinding};
use voltf_tests::gpu::test_gpu;
use wgpu::util::DeviceExt;

const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
const TARGET: [u32; 2] = [20, 16];

/// A frame of `w × h` texels, texel (x, y) = (37x mod 256, 23y mod 256, x + y, 255).
fn frame(gpu: &voltf_tests::gpu::TestGpu, [w, h]: [u32; 2]) -> (wgpu::Texture, Vec<[u8; 4]>) {
    let texels: Vec<[u8; 4]> = (0..h)
        .flat_map(|y| {
            (0..w).map(move |x| {
                [
                    (37 * x % 256) as u8,
                    (23 * y % 256) as u8,
                    (x + y) as u8,
                    255,
                ]
            })
        })
        .collect();
    let texture = gpu.device.create_texture_with_data(
        &gpu.queue,
        &wgpu::TextureDescriptor {
            label: Some("frame"),
            size: wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: FORMAT,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        },
        wgpu::util::TextureDataOrder::LayerMajor,
        bytemuck::cast_slice(&texels),
    );
    (texture, texels)
}

/// Composites `frame` into the rect `[x, y, w, h]` of a target cleared to opaque white, as
/// egui-wgpu does (viewport and scissor on the rect); returns the target's pixels.
fn composite(
    gpu: &voltf_tests::gpu::TestGpu,
    frame: &wgpu::Texture,
    rect: [u32; 4],
) -> Vec<[u8; 4]> {
    let device = &gpu.device;
    let blit = Blit::new(device, FORMAT);
    let mut binding = BlitBinding::new(device);
    let rect_px = rect.map(|v| v as f32);
    binding.write_uniforms(&gpu.queue, &blit.uniforms(rect_px, [0.0, 0.0, 1.0]));
    binding.bind_frame(
        device,
        &blit,
        &frame.create_view(&wgpu::TextureViewDescriptor::default()),
    );
    let target = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("target"),
        size: wgpu::Extent3d {
            width: TARGET[0],
            height: TARGET[1],
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: FORMAT,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    let view = target.create_view(&wgpu::TextureViewDescriptor::default());
    let row_bytes = 256u32;
    let readback = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size: u64::from(row_bytes * TARGET[1]),
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
    {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("composite"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::WHITE),
                    store: wgpu::StoreOp::Store,
                },
            })],
            ..Default::default()
        });
        let [x, y, w, h] = rect_px;
        pass.set_viewport(x, y, w, h, 0.0, 1.0);
        pass.set_scissor_rect(rect[0], rect[1], rect[2], rect[3]);
        blit.draw(&mut pass, &binding);
    }
    encoder.copy_texture_to_buffer(
        target.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &readback,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(row_bytes),
                rows_per_image: None,
            },
        },
        target.size(),
    );
    gpu.queue.submit([encoder.finish()]);
    readback
        .slice(..)
        .map_async(wgpu::MapMode::Read, |r| r.unwrap());
    gpu.wait();
    let bytes = readback.slice(..).get_mapped_range().unwrap().to_vec();
    (0..TARGET[1])
        .flat_map(|y| {
            let row = &bytes[(y * row_bytes) as usize..];
            (0..TARGET[0] as usize).map(move |x| row[4 * x..4 * x + 4].try_into().unwrap())
        })
        .collect()
}

#[test]
fn a_frame_the_size_of_its_rect_is_composited_texel_for_texel() {
    let Some(gpu) = test_gpu("a_frame_the_size_of_its_rect_is_composited_texel_for_texel") else {
        return;
    };
    let (texture, texels) = frame(&gpu, [11, 7]);
    let rect = [3, 5, 11, 7];
    let pixels = composite(&gpu, &texture, rect);
    for y in 0..TARGET[1] {
        for x in 0..TARGET[0] {
            let got = pixels[(y * TARGET[0] + x) as usize];
            let inside = (rect[0]..rect[0] + rect[2]).contains(&x)
                && (rect[1]..rect[1] + rect[3]).contains(&y);
            let want = if inside {
                texels[((y - rect[1]) * 11 + (x - rect[0])) as usize]
            } else {
                [255; 4]
            };
            assert_eq!(got, want, "pixel ({x}, {y})");
        }
    }
}

#[test]
fn a_smaller_frame_is_stretched_over_its_rect_and_filtered() {
    let Some(gpu) = test_gpu("a_smaller_frame_is_stretched_over_its_rect_and_filtered") else {
        return;
    };
    let (texture, texels) = frame(&gpu, [5, 4]);
    // Twice the frame along each axis.
    let rect = [2, 1, 10, 8];
    let pixels = composite(&gpu, &texture, rect);
    let at = |x: u32, y: u32| pixels[(y * TARGET[0] + x) as usize];
    // A pixel a quarter texel past texel `a`'s centre towards texel `b`: ¾ of a, ¼ of b, in
    // `channel`.
    let quarter_blend = |got: [u8; 4], a: usize, b: usize, channel: usize, what: &str| {
        let got = f32::from(got[channel]);
        let want = 0.75 * f32::from(texels[a][channel]) + 0.25 * f32::from(texels[b][channel]);
        assert!((got - want).abs() <= 1.5, "{what}: {got} against {want}");
    };
    // Pixel (2i + 1) of the rect lies a quarter texel right of texel i's centre (red: 37 per
    // texel), and likewise down the first column (green: 23 per texel).
    for i in 0..4u32 {
        let got = at(rect[0] + 2 * i + 1, rect[1]);
        quarter_blend(got, i as usize, i as usize + 1, 0, &format!("x {i}"));
    }
    for j in 0..3u32 {
        let got = at(rect[0], rect[1] + 2 * j + 1);
        quarter_blend(
            got,
            (j * 5) as usize,
            ((j + 1) * 5) as usize,
            1,
            &format!("y {j}"),
        );
    }
    // Outside the rect the clear stays.
    assert_eq!(at(0, 0), [255; 4]);
    assert_eq!(at(rect[0] + rect[2], rect[1] + rect[3]), [255; 4]);
}
