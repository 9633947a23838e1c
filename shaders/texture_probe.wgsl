// Copies every texel of a 3D r32float texture into a storage buffer, so a test can check that
// a volume uploaded as a 3D texture arrives on the GPU unchanged and in voltf's layout
// (x fastest, then y, then z).
//
// imports: none

@group(0) @binding(0) var volume: texture_3d<f32>;
@group(0) @binding(1) var<storage, read_write> out_values: array<f32>;

@compute @workgroup_size(4, 4, 4)
fn probe(@builtin(global_invocation_id) id: vec3<u32>) {
    let dims = textureDimensions(volume);
    if (any(id >= dims)) {
        return;
    }
    let index = id.x + dims.x * (id.y + dims.y * id.z);
    out_values[index] = textureLoad(volume, vec3<i32>(id), 0).r;
}
