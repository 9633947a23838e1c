// Volume ray casting, stage 4 of 5: shading — two-sided Blinn–Phong from the gradient
// (Engel & Ertl, EG 2002 STAR, §2.4).

// Blinn–Phong on a premultiplied colour with the gradient g: two-sided (the normal is turned
// towards the viewer, so the sign of the gradient does not matter), with the headlight
// (light = viewer) or the fixed light of params.light. Where the gradient vanishes the colour is
// left unshaded.
fn shade(c: vec4<f32>, g: vec3<f32>, to_eye_world: vec3<f32>) -> vec4<f32> {
    let len = length(g);
    if len < 1e-12 {
        return c;
    }
    // World and volume axes are parallel (world_from_volume is a scale and a translation), so
    // the gradient's components are already world components.
    var n = g / len;
    let v = to_eye_world;
    if dot(n, v) < 0.0 {
        n = -n;
    }
    var l = v;
    if params.light_fixed != 0u {
        l = params.to_light_world;
    }
    let h = normalize(l + v);
    let diffuse = max(dot(n, l), 0.0);
    var specular = 0.0;
    if diffuse > 0.0 {
        specular = pow(max(dot(n, h), 0.0), params.shininess);
    }
    let lit = c.rgb * (params.ambient + params.diffuse * diffuse) + params.specular * specular * c.a;
    return vec4<f32>(lit, c.a);
}
