// Volume ray casting, label maps (LABELS): a crossed label surface as the frames draw it, shared
// by the scalar march and the channels' march. Not joined into the light passes, which take only
// the surfaces' opacity (label_surfaces_keep in light.wgsl).
//
// imports: raycast/params.wgsl, raycast/shade.wgsl, raycast/labels.wgsl

// Label l's crossed surface sc (premultiplied, from label_crossing) at p: Blinn–Phong shaded with
// the normal of l's indicator when `shading_on`, and lit by the light and occlusion volumes.
fn lit_label_surface(sc: vec4<f32>, p: vec3<f32>, l: u32, to_eye: vec3<f32>, shading_on: bool) -> vec4<f32> {
    var lit = vec2<f32>(1.0);
    if SHADOWS || OCCLUSION {
        lit = light_factors(p);
    }
    if shading_on {
        return shade(sc, label_gradient(p, l), to_eye, lit);
    }
    return vec4<f32>(sc.rgb * (lit.x * lit.y), sc.a);
}
