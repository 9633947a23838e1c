//! The ray cast's bind groups, one per update rate
//! ([`raycast_groups`](crate::passes::raycast_groups)): the volume's is made once with the
//! renderer, the others when a handle they bind changes (wgpu's handles compare by identity),
//! and reused by every encode in between.

use crate::passes::raycast_groups::RaycastLayouts;

/// How many groups of one rate are kept: a frame and its two queries each bind their own
/// uniforms and query buffer.
const KEPT: usize = 3;

/// The groups of one rate made last, keyed by the handles they bind.
struct GroupCache<K> {
    made: Vec<(K, wgpu::BindGroup)>,
}

impl<K: PartialEq> GroupCache<K> {
    fn new() -> Self {
        Self { made: Vec::new() }
    }

    /// The group binding `key`, made by `make` (and `count` bumped) unless it is kept.
    fn get(
        &mut self,
        key: K,
        count: &mut u64,
        make: impl FnOnce(&K) -> wgpu::BindGroup,
    ) -> wgpu::BindGroup {
        if let Some(k) = self.made.iter().position(|(kept, _)| *kept == key) {
            // The most recent last, so the oldest is dropped first.
            let entry = self.made.remove(k);
            let group = entry.1.clone();
            self.made.push(entry);
            return group;
        }
        *count += 1;
        let group = make(&key);
        if self.made.len() == KEPT {
            self.made.remove(0);
        }
        self.made.push((key, group.clone()));
        group
    }
}

/// What group 1 binds: the volume texture, its sampler, the gradients, their sampler and the
/// page table.
pub(super) struct VolumeBindings<'a> {
    pub volume: &'a wgpu::TextureView,
    pub volume_sampler: &'a wgpu::Sampler,
    pub gradients: &'a wgpu::TextureView,
    pub gradient_sampler: &'a wgpu::Sampler,
    pub page_table: &'a wgpu::Buffer,
}

/// The renderer's bind groups.
pub(super) struct BindGroups {
    /// Group 1, fixed for the renderer's volume.
    pub volume: wgpu::BindGroup,
    frame: GroupCache<wgpu::Buffer>,
    classification: GroupCache<[wgpu::TextureView; 7]>,
    lighting: GroupCache<([wgpu::Buffer; 3], wgpu::TextureView)>,
    /// How many groups were made since the renderer's start (the volume's not counted).
    made: u64,
}

impl BindGroups {
    /// Makes group 1 for `bindings`; the others follow on first use.
    pub fn new(device: &wgpu::Device, layouts: &RaycastLayouts, bindings: &VolumeBindings) -> Self {
        let volume = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("raycast volume"),
            layout: &layouts.volume,
            entries: &entries([
                wgpu::BindingResource::TextureView(bindings.volume),
                wgpu::BindingResource::Sampler(bindings.volume_sampler),
                wgpu::BindingResource::TextureView(bindings.gradients),
                wgpu::BindingResource::Sampler(bindings.gradient_sampler),
                bindings.page_table.as_entire_binding(),
            ]),
        });
        Self {
            volume,
            frame: GroupCache::new(),
            classification: GroupCache::new(),
            lighting: GroupCache::new(),
            made: 0,
        }
    }

    /// How many groups were made so far (a frame that changed nothing makes none).
    pub fn made(&self) -> u64 {
        self.made
    }

    /// Group 0 for the pass's uniform block.
    pub fn frame(
        &mut self,
        device: &wgpu::Device,
        layouts: &RaycastLayouts,
        uniforms: &wgpu::Buffer,
    ) -> wgpu::BindGroup {
        self.frame
            .get(uniforms.clone(), &mut self.made, |uniforms| {
                device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("raycast frame"),
                    layout: &layouts.frame,
                    entries: &entries([uniforms.as_entire_binding()]),
                })
            })
    }

    /// Group 2 for `[lut, table, classified, tf2d, brick distances, labels, label table]`.
    pub fn classification(
        &mut self,
        device: &wgpu::Device,
        layouts: &RaycastLayouts,
        views: [wgpu::TextureView; 7],
    ) -> wgpu::BindGroup {
        self.classification.get(views, &mut self.made, |views| {
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("raycast classification"),
                layout: &layouts.classification,
                entries: &entries(views.each_ref().map(wgpu::BindingResource::TextureView)),
            })
        })
    }

    /// Group 3 for `[light grid, occlusion grid, query buffer]` and the environment's layers
    /// with `environment_sampler`.
    pub fn lighting(
        &mut self,
        device: &wgpu::Device,
        layouts: &RaycastLayouts,
        buffers: [&wgpu::Buffer; 3],
        environment: &wgpu::TextureView,
        environment_sampler: &wgpu::Sampler,
    ) -> wgpu::BindGroup {
        let key = (buffers.map(Clone::clone), environment.clone());
        self.lighting
            .get(key, &mut self.made, |(buffers, environment)| {
                let [light, occlusion, query] = buffers;
                device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("raycast lighting"),
                    layout: &layouts.lighting,
                    entries: &entries([
                        light.as_entire_binding(),
                        occlusion.as_entire_binding(),
                        query.as_entire_binding(),
                        wgpu::BindingResource::TextureView(environment),
                        wgpu::BindingResource::Sampler(environment_sampler),
                    ]),
                })
            })
    }
}

/// `resources` at bindings 0, 1, …
fn entries<const N: usize>(
    resources: [wgpu::BindingResource<'_>; N],
) -> [wgpu::BindGroupEntry<'_>; N] {
    let mut binding = 0;
    resources.map(|resource| {
        let entry = wgpu::BindGroupEntry { binding, resource };
        binding += 1;
        entry
    })
}
