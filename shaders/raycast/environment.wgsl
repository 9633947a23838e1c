// The environment's light (Engel & Ertl, EG 2002 STAR, §5.3): its pre-filtered layers and
// the look-up of a world direction, shared by the ray caster's shading (shade.wgsl) and the
// path tracer (pathtrace.wgsl), which both bind it at group 3, bindings 3 and 4.
//
// imports: raycast/params.wgsl

// The environment pre-filtered (voltf_core::environment::Prefiltered): layer 0 the diffuse
// map, layers 1… the specular maps of growing Phong exponents; equirectangular, u the
// longitude atan2(x, −z), v the polar angle from +y. The sampler wraps u and clamps v.
@group(3) @binding(3) var environment_map: texture_2d_array<f32>;
@group(3) @binding(4) var environment_sampler: sampler;

const PI: f32 = 3.14159265358979;

// The environment's radiance towards world direction d in layer `layer` (fractional: the two
// layers around it mixed).
fn environment_at(d_world: vec3<f32>, layer: f32) -> vec3<f32> {
    let d = vec3<f32>(
        dot(params.environment_x, d_world),
        dot(params.environment_y, d_world),
        dot(params.environment_z, d_world),
    );
    let len = max(length(d), 1e-20);
    let uv = vec2<f32>(0.5 + atan2(d.x, -d.z) / (2.0 * PI), acos(clamp(d.y / len, -1.0, 1.0)) / PI);
    let lo = floor(layer);
    let hi = min(lo + 1.0, params.environment_last_layer);
    let a = textureSampleLevel(environment_map, environment_sampler, uv, i32(lo), 0.0).rgb;
    let b = textureSampleLevel(environment_map, environment_sampler, uv, i32(hi), 0.0).rgb;
    return mix(a, b, layer - lo);
}
