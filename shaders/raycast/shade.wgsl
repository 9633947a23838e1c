// Volume ray casting, stage 4 of 6: shading — two-sided Blinn–Phong from the gradient
// (Engel & Ertl, EG 2002 STAR, §2.4) or the environment's reflection maps (§5.3), the light
// volume's shadows and the ambient occlusion (§5.4).
//
// imports: raycast/params.wgsl, raycast/environment.wgsl

// The light's transmittance per texel of light_dims, and the openness per texel of
// occlusion_dims (light.wgsl fills them; x fastest).
@group(3) @binding(0) var<storage, read> light_volume: array<f32>;
@group(3) @binding(1) var<storage, read> occlusion_volume: array<f32>;
// The light a sample at p receives: x the directional light (its transmittance from the light
// volume, weighted by the shadow strength), y the ambient light (the occlusion volume's
// openness, weighted by its strength); 1 where they are off.
fn light_factors(p: vec3<f32>) -> vec2<f32> {
    var f = vec2<f32>(1.0);
    if SHADOWS {
        f.x = 1.0 - params.shadow_strength * (1.0 - grid_at(0u, params.light_dims, p + params.light_bias));
    }
    if OCCLUSION {
        f.y = 1.0 - params.occlusion_strength * (1.0 - grid_at(1u, params.occlusion_dims, p));
    }
    return f;
}

// A grid's trilinear cell at p (volume space; texel centres at (i + ½)/n, clamped at the border):
// the lower and upper corners and the weights.
struct GridCell {
    lo: vec3<u32>,
    hi: vec3<u32>,
    w: vec3<f32>,
}

fn grid_cell(n: vec3<u32>, p: vec3<f32>) -> GridCell {
    let last = vec3<f32>(n - vec3<u32>(1u));
    let f = clamp(p * vec3<f32>(n) - 0.5, vec3<f32>(0.0), last);
    let lo = vec3<u32>(floor(f));
    let hi = min(lo + vec3<u32>(1u), n - vec3<u32>(1u));
    return GridCell(lo, hi, f - vec3<f32>(lo));
}

// Texel i of the light volume (which = 0) or the occlusion volume (which = 1).
fn grid_load(which: u32, i: u32) -> f32 {
    if which == 0u {
        return light_volume[i];
    }
    return occlusion_volume[i];
}

// The light (which = 0) or occlusion (which = 1) volume of n texels at p, trilinear.
fn grid_at(which: u32, n: vec3<u32>, p: vec3<f32>) -> f32 {
    let g = grid_cell(n, p);
    let r0 = (g.lo.z * n.y + g.lo.y) * n.x;
    let r1 = (g.lo.z * n.y + g.hi.y) * n.x;
    let r2 = (g.hi.z * n.y + g.lo.y) * n.x;
    let r3 = (g.hi.z * n.y + g.hi.y) * n.x;
    let c00 = mix(grid_load(which, r0 + g.lo.x), grid_load(which, r0 + g.hi.x), g.w.x);
    let c10 = mix(grid_load(which, r1 + g.lo.x), grid_load(which, r1 + g.hi.x), g.w.x);
    let c01 = mix(grid_load(which, r2 + g.lo.x), grid_load(which, r2 + g.hi.x), g.w.x);
    let c11 = mix(grid_load(which, r3 + g.lo.x), grid_load(which, r3 + g.hi.x), g.w.x);
    return mix(mix(c00, c10, g.w.y), mix(c01, c11, g.w.y), g.w.z);
}

// Blinn–Phong on a premultiplied colour with the gradient g: two-sided (the normal is turned
// towards the viewer, so the sign of the gradient does not matter), with the headlight
// (light = viewer) or the fixed light of params.light; `lit` from light_factors scales the
// directional (diffuse and specular) and the ambient terms. Where the gradient vanishes the
// colour is left unshaded, only scaled by both factors.
fn shade(c: vec4<f32>, g: vec3<f32>, to_eye_world: vec3<f32>, lit: vec2<f32>) -> vec4<f32> {
    let len = length(g);
    if len < 1e-12 {
        if SHADOWS || OCCLUSION {
            return vec4<f32>(c.rgb * (lit.x * lit.y), c.a);
        }
        return c;
    }
    // World and volume axes are parallel (world_from_volume is a scale and a translation), so
    // the gradient's components are already world components.
    var n = g / len;
    let v = to_eye_world;
    if dot(n, v) < 0.0 {
        n = -n;
    }
    if ENVIRONMENT {
        // The reflection maps (§5.3, Figures 24–26): the diffuse map at the normal, the
        // specular map of the shininess at the reflection vector. The occlusion and the light
        // volume darken the environment's light as they darken a light's.
        let k = params.environment_strength * lit.x * lit.y;
        let r = 2.0 * dot(n, v) * n - v;
        let diffuse_light = environment_at(n, 0.0);
        let specular_light = environment_at(r, params.environment_specular_layer);
        let rgb = c.rgb * (params.ambient * lit.y + params.diffuse * k * diffuse_light)
            + params.specular * k * specular_light * c.a;
        return vec4<f32>(rgb, c.a);
    }
    var l = v;
    if runtime_u32(params.light_fixed) != 0u {
        l = params.to_light_world;
    }
    let h = normalize(l + v);
    let diffuse = max(dot(n, l), 0.0);
    var specular = 0.0;
    if diffuse > 0.0 {
        specular = pow(max(dot(n, h), 0.0), params.shininess);
    }
    if SHADOWS || OCCLUSION {
        let rgb = c.rgb * (params.ambient * lit.y + params.diffuse * diffuse * lit.x)
            + params.specular * specular * c.a * lit.x;
        return vec4<f32>(rgb, c.a);
    }
    // Without them the expression of unlit frames, so their images stay bit for bit.
    let rgb = c.rgb * (params.ambient + params.diffuse * diffuse) + params.specular * specular * c.a;
    return vec4<f32>(rgb, c.a);
}
