// Volume ray casting, stage 2 of 6: reconstruction — the scalar field between voxels
// (trilinear, or the tricubic B-spline from eight trilinear fetches), the pre-classified RGBA
// volume, and the gradient (precomputed texture or central differences).
//
// imports: raycast/params.wgsl

// The volume's texels per axis at full resolution: the texture's, or the bricked volume's.
fn volume_texels() -> vec3<f32> {
    if BRICKED {
        return params.volume_dims;
    }
    return vec3<f32>(textureDimensions(volume));
}

// The reconstructed scalar at p (volume space), texel units: trilinear or tricubic B-spline.
fn sample_volume(p: vec3<f32>) -> f32 {
    return sample_channel(p) * params.volume_texel_scale + params.volume_texel_offset;
}

// The reconstructed texture channel at p, before volume_texel_scale and _offset (an affine map
// commutes with both filters: their weights sum to one).
fn sample_channel(p: vec3<f32>) -> f32 {
    if FILTER == FILTER_TRICUBIC {
        return tricubic_bspline(p);
    }
    return trilinear_fetch(p);
}

// Trilinear reconstruction by the linear sampler: at p in the texture, or inside the brick
// slot that holds p (its one-voxel border holds the filter's eight voxels).
fn trilinear_sampled(p: vec3<f32>) -> f32 {
    if BRICKED {
        let c = bricked_corner(p);
        let pool = vec3<f32>(textureDimensions(volume));
        return textureSampleLevel(volume, volume_sampler, (vec3<f32>(c.i0) + c.w + 0.5) / pool, 0.0).r;
    }
    return textureSampleLevel(volume, volume_sampler, p, 0.0).r;
}

// One trilinear fetch (also each of the B-spline's eight): two or four loads of a PACKED texture, the
// linear sampler when the format is filterable, else the same interpolation from eight
// textureLoads (slower).
fn trilinear_fetch(p: vec3<f32>) -> f32 {
    if PACKED == PACKED_NEIGHBOURHOOD && !BRICKED {
        return trilinear_neighbourhoods(p);
    }
    if PACKED == PACKED_SHORT_PAIR && !BRICKED {
        return trilinear_short_pairs(p);
    }
    if SAMPLER {
        return trilinear_sampled(p);
    }
    return trilinear_loads(p);
}

// Tricubic uniform B-spline from eight trilinear fetches (Sigg & Hadwiger, GPU Gems 2, ch. 20):
// along each axis the four weights w0..w3 of the cubic B-spline combine pairwise into two
// linear fetches at i − 1 + w1/(w0 + w1) and i + 1 + w3/(w2 + w3) with weights w0 + w1 and
// w2 + w3. The border clamps as the trilinear filter does.
fn tricubic_bspline(p: vec3<f32>) -> f32 {
    let dims = volume_texels();
    let x = p * dims - 0.5;
    let i = floor(x);
    let f = x - i;
    let f2 = f * f;
    let f3 = f2 * f;
    let w0 = (1.0 - 3.0 * f + 3.0 * f2 - f3) / 6.0;
    let w1 = (4.0 - 6.0 * f2 + 3.0 * f3) / 6.0;
    let w2 = (1.0 + 3.0 * f + 3.0 * f2 - 3.0 * f3) / 6.0;
    let w3 = f3 / 6.0;
    let g0 = w0 + w1;
    let g1 = w2 + w3;
    // Index-space positions, then volume space (texel centres at (k + ½)/dims).
    let c0 = (i - 1.0 + w1 / g0 + 0.5) / dims;
    let c1 = (i + 1.0 + w3 / g1 + 0.5) / dims;
    let v000 = trilinear_fetch(vec3<f32>(c0.x, c0.y, c0.z));
    let v100 = trilinear_fetch(vec3<f32>(c1.x, c0.y, c0.z));
    let v010 = trilinear_fetch(vec3<f32>(c0.x, c1.y, c0.z));
    let v110 = trilinear_fetch(vec3<f32>(c1.x, c1.y, c0.z));
    let v001 = trilinear_fetch(vec3<f32>(c0.x, c0.y, c1.z));
    let v101 = trilinear_fetch(vec3<f32>(c1.x, c0.y, c1.z));
    let v011 = trilinear_fetch(vec3<f32>(c0.x, c1.y, c1.z));
    let v111 = trilinear_fetch(vec3<f32>(c1.x, c1.y, c1.z));
    let y0 = g0.z * (g0.y * (g0.x * v000 + g1.x * v100) + g1.y * (g0.x * v010 + g1.x * v110));
    let y1 = g1.z * (g0.y * (g0.x * v001 + g1.x * v101) + g1.y * (g0.x * v011 + g1.x * v111));
    return y0 + y1;
}

// Trilinear reconstruction at p (volume space), voxel centres at (i + ½)/dims, clamped at the
// border voxels (what a linear sampler with clamp-to-edge does).
fn trilinear_loads(p: vec3<f32>) -> f32 {
    if BRICKED {
        return trilinear_bricked(p);
    }
    let dims = vec3<i32>(textureDimensions(volume));
    let last = dims - vec3<i32>(1);
    let f = clamp(p * vec3<f32>(dims) - 0.5, vec3<f32>(0.0), vec3<f32>(last));
    let i0 = vec3<i32>(floor(f));
    let i1 = min(i0 + vec3<i32>(1), last);
    return volume_corners(i0, i1, f - vec3<f32>(i0));
}

// trilinear_loads from a PACKED_NEIGHBOURHOOD texture: two loads hold the eight corners.
fn trilinear_neighbourhoods(p: vec3<f32>) -> f32 {
    let dims = vec3<i32>(textureDimensions(volume));
    let last = dims - vec3<i32>(1);
    let f = clamp(p * vec3<f32>(dims) - 0.5, vec3<f32>(0.0), vec3<f32>(last));
    let i0 = vec3<i32>(floor(f));
    let w = f - vec3<f32>(i0);
    let below = textureLoad(volume, i0, 0);
    let above = textureLoad(volume, vec3<i32>(i0.xy, min(i0.z + 1, last.z)), 0);
    let c = mix(below, above, w.z);
    let y = mix(c.xy, c.zw, w.y);
    return mix(y.x, y.y, w.x);
}

// trilinear_loads from a PACKED_SHORT_PAIR texture: four loads hold the eight corners, each
// corner's 16-bit offset as its two unorm bytes (the channel is offset / 255).
fn trilinear_short_pairs(p: vec3<f32>) -> f32 {
    let dims = vec3<i32>(textureDimensions(volume));
    let last = dims - vec3<i32>(1);
    let f = clamp(p * vec3<f32>(dims) - 0.5, vec3<f32>(0.0), vec3<f32>(last));
    let i0 = vec3<i32>(floor(f));
    let w = f - vec3<f32>(i0);
    let i1 = min(i0 + vec3<i32>(1), last);
    let c00 = short_pair(textureLoad(volume, i0, 0));
    let c10 = short_pair(textureLoad(volume, vec3<i32>(i0.x, i1.y, i0.z), 0));
    let c01 = short_pair(textureLoad(volume, vec3<i32>(i0.x, i0.y, i1.z), 0));
    let c11 = short_pair(textureLoad(volume, vec3<i32>(i0.x, i1.y, i1.z), 0));
    let x = mix(mix(c00, c10, w.y), mix(c01, c11, w.y), w.z);
    return mix(x.x, x.y, w.x);
}

// The two voxels of a PACKED_SHORT_PAIR texel, offset / 255 each.
fn short_pair(t: vec4<f32>) -> vec2<f32> {
    return t.xz + 256.0 * t.yw;
}

// The trilinear blend with weights w of the eight volume texels at the corners i0 and i1.
fn volume_corners(i0: vec3<i32>, i1: vec3<i32>, w: vec3<f32>) -> f32 {
    let c000 = textureLoad(volume, vec3<i32>(i0.x, i0.y, i0.z), 0).r;
    let c100 = textureLoad(volume, vec3<i32>(i1.x, i0.y, i0.z), 0).r;
    let c010 = textureLoad(volume, vec3<i32>(i0.x, i1.y, i0.z), 0).r;
    let c110 = textureLoad(volume, vec3<i32>(i1.x, i1.y, i0.z), 0).r;
    let c001 = textureLoad(volume, vec3<i32>(i0.x, i0.y, i1.z), 0).r;
    let c101 = textureLoad(volume, vec3<i32>(i1.x, i0.y, i1.z), 0).r;
    let c011 = textureLoad(volume, vec3<i32>(i0.x, i1.y, i1.z), 0).r;
    let c111 = textureLoad(volume, vec3<i32>(i1.x, i1.y, i1.z), 0).r;
    let c00 = mix(c000, c100, w.x);
    let c10 = mix(c010, c110, w.x);
    let c01 = mix(c001, c101, w.x);
    let c11 = mix(c011, c111, w.x);
    return mix(mix(c00, c10, w.y), mix(c01, c11, w.y), w.z);
}

// trilinear_loads through the page table: the level-0 brick holding the sample's lower voxel
// names the slot and level of the finest resident brick covering it; the sample is
// reconstructed at that level (voxel centres of level L at ((i + ½)·2^L) level-0 texels) from
// the slot's eight voxels. A slot holds its brick's voxels with a one-voxel border copied from
// the neighbours (clamped to the volume's edge), so the eight voxels are always in the slot:
// at level 0 the result is the single texture's, bit for bit up to rounding, and borders are
// seamless.
fn trilinear_bricked(p: vec3<f32>) -> f32 {
    let c = bricked_corner(p);
    return volume_corners(c.i0, c.i0 + vec3<i32>(1), c.w);
}

// Where a bricked sample reads: the pool texel of the lowest of its eight voxels and the
// trilinear weights.
struct BrickedCorner {
    i0: vec3<i32>,
    w: vec3<f32>,
}

fn bricked_corner(p: vec3<f32>) -> BrickedCorner {
    let dims0 = params.volume_dims;
    let f0 = clamp(p * dims0 - 0.5, vec3<f32>(0.0), dims0 - 1.0);
    let edge = params.brick_edge_voxels;
    let grid = params.page_grid;
    let b0 = min(vec3<u32>(floor(f0)) / edge, grid - vec3<u32>(1u));
    let entry = page_table[b0.x + grid.x * (b0.y + grid.y * b0.z)];
    let level = entry >> 24u;
    let slot = entry & 0xffffffu;
    let scale = f32(1u << level);
    let dims_level = ceil(dims0 / scale);
    let f = clamp((f0 + 0.5) / scale - 0.5, vec3<f32>(0.0), dims_level - 1.0);
    let b = b0 >> vec3<u32>(level);
    let local = f - vec3<f32>(b * edge) + 1.0;
    let n = params.pool_slots;
    let slot_xyz = vec3<u32>(slot % n.x, (slot / n.x) % n.y, slot / (n.x * n.y));
    let origin = vec3<i32>(slot_xyz * (edge + 2u));
    let i0f = floor(local);
    return BrickedCorner(origin + vec3<i32>(i0f), local - i0f);
}

// Trilinear RGBA from the pre-classified volume, like sample_volume.
fn sample_classified(p: vec3<f32>) -> vec4<f32> {
    let dims = vec3<i32>(textureDimensions(classified));
    let last = dims - vec3<i32>(1);
    let f = clamp(p * vec3<f32>(dims) - 0.5, vec3<f32>(0.0), vec3<f32>(last));
    let i0 = vec3<i32>(floor(f));
    let i1 = min(i0 + vec3<i32>(1), last);
    let w = f - vec3<f32>(i0);
    let c000 = textureLoad(classified, vec3<i32>(i0.x, i0.y, i0.z), 0);
    let c100 = textureLoad(classified, vec3<i32>(i1.x, i0.y, i0.z), 0);
    let c010 = textureLoad(classified, vec3<i32>(i0.x, i1.y, i0.z), 0);
    let c110 = textureLoad(classified, vec3<i32>(i1.x, i1.y, i0.z), 0);
    let c001 = textureLoad(classified, vec3<i32>(i0.x, i0.y, i1.z), 0);
    let c101 = textureLoad(classified, vec3<i32>(i1.x, i0.y, i1.z), 0);
    let c011 = textureLoad(classified, vec3<i32>(i0.x, i1.y, i1.z), 0);
    let c111 = textureLoad(classified, vec3<i32>(i1.x, i1.y, i1.z), 0);
    let c00 = mix(c000, c100, w.x);
    let c10 = mix(c010, c110, w.x);
    let c01 = mix(c001, c101, w.x);
    let c11 = mix(c011, c111, w.x);
    return mix(mix(c00, c10, w.y), mix(c01, c11, w.y), w.z);
}

// Central differences of the reconstructed field, in texel units per world unit (only the
// direction matters for lighting).
fn gradient(p: vec3<f32>) -> vec3<f32> {
    if GRADIENT_TEXTURE {
        return textureSampleLevel(gradients, gradient_sampler, p, 0.0).xyz * params.gradient_scale;
    }
    let h = 1.0 / volume_texels();
    let gx = sample_volume(p + vec3<f32>(h.x, 0.0, 0.0)) - sample_volume(p - vec3<f32>(h.x, 0.0, 0.0));
    let gy = sample_volume(p + vec3<f32>(0.0, h.y, 0.0)) - sample_volume(p - vec3<f32>(0.0, h.y, 0.0));
    let gz = sample_volume(p + vec3<f32>(0.0, 0.0, h.z)) - sample_volume(p - vec3<f32>(0.0, 0.0, h.z));
    return vec3<f32>(gx, gy, gz) * params.inv_two_spacing_world;
}
