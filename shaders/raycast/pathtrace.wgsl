// Progressive path tracing: Monte Carlo volumetric scattering through the classified volume,
// lit by the environment (Kroes et al., Exposure Render, PLoS ONE 2012: delta tracking and
// hybrid scattering). Joined after params, reconstruct, classify and environment, so a sample
// is reconstructed and classified exactly as the ray caster's (`CLASSIFY` post or 2D TF,
// `FILTER`, `GRADIENT_TEXTURE`, `BRICKED`), clip box and planes included.
//
// The classified opacity a per opacity unit distance u is the extinction σ = −ln(1 − a) / u
// per world unit (so a homogeneous stretch L long lets exp(−σL) = (1 − a)^(L/u) through, the
// ray caster's opacity correction), and the TF colour the single-scattering albedo. Free
// paths are sampled by delta tracking against a majorant σ̄ ≥ σ: tentative
// collisions at exponential steps of mean 1/σ̄, each real with probability σ/σ̄. The majorant
// is per brick (`majorants`: the TF's largest extinction over the brick's value range), so
// thin tissue is not sampled at bone's rate and an empty brick costs one step. A real
// collision scatters off a surface with probability min(|∇f| / surface_gradient, 1) — a
// Lambertian lobe around the gradient turned towards the incoming ray, from a point lifted a
// voxel off the surface so that the reflection leaves the surface's own voxel (else the
// medium just below the surface would scatter it again, sharpening the lobe) — else through
// the isotropic phase function; the throughput takes the albedo each time. A path that leaves the
// clip box takes the environment's radiance (its sharpest pre-filtered layer); a camera ray
// that meets nothing shows the background. Paths end after max_bounces scatterings.
//
// Next-event estimation: at every scattering a direction is also drawn towards the
// environment's light (its importance tables), its light carried through the volume by
// ratio tracking; that estimate and the escaping path's are weighted by the balance heuristic
// (multiple importance sampling), so a sun or a studio's key light costs few paths. The
// optional area light is sampled at every scattering the same way, alone: rays that happen to
// meet it do not count it, and camera rays do not see it.
//
// Each invocation of `trace` traces `samples` paths of one pixel of a band of rows (a
// pixel-jittered camera ray each) and adds (Σ radiance, count) to its texel of `accumulated`;
// `resolve` writes the means into the frame.
//
// imports: raycast/params.wgsl, raycast/reconstruct.wgsl, raycast/classify.wgsl, raycast/environment.wgsl

struct PathPass {
    // The index of this dispatch's first sample per pixel (seeds the random numbers).
    first_sample: u32,
    // Paths per pixel in this dispatch.
    samples: u32,
    // Scatterings before a path ends (its light then 0).
    max_bounces: u32,
    // Seeds the random numbers of a frame.
    seed: u32,
    pad_3: f32,
    // |∇| (texel units per world unit) at and above which a collision scatters off a surface.
    surface_gradient: f32,
    // The environment layer escaped paths read.
    environment_layer: f32,
    // How far a surface scattering lifts the path off the surface along its normal, world
    // units (a voxel): the reflected ray starts outside the voxel it reflected in.
    surface_offset_world: f32,
    // The dispatch traces the rows first_row..end_row (a band of the image).
    first_row: u32,
    end_row: u32,
    // The environment importance tables' size (`environment_cdf`), texels.
    environment_width: u32,
    environment_height: u32,
    // The area light: a disc of this centre, radius and unit normal (facing the volume), world
    // space, and radiance; light_on 0: none.
    light_position_world: vec3<f32>,
    light_radius_world: f32,
    light_normal_world: vec3<f32>,
    light_on: u32,
    light_radiance: vec3<f32>,
    pad_4: f32,
}

@group(3) @binding(0) var<uniform> path: PathPass;
@group(3) @binding(1) var<storage, read_write> accumulated: array<vec4<f32>>;
// The mean radiance per pixel (`resolve`), clamped to [0, 1]; what the viewport shows.
@group(3) @binding(2) var resolved: texture_storage_2d<rgba8unorm, write>;
// Per brick of params.brick_voxels³ texels: an extinction (per world unit) no point of the
// brick exceeds (voltf_render::volume::majorants).
@group(3) @binding(5) var majorants: texture_3d<f32>;
// The sharpest environment layer's importance tables (voltf_core::environment::Importance):
// environment_height inclusive row CDF values, then per row environment_width texel ones.
@group(3) @binding(6) var<storage, read> environment_cdf: array<f32>;

var<private> rng_state: u32;

// PCG (O'Neill), one 32-bit step: a uniform value in [0, 1).
fn next_random() -> f32 {
    rng_state = rng_state * 747796405u + 2891336453u;
    var w = ((rng_state >> ((rng_state >> 28u) + 4u)) ^ rng_state) * 277803737u;
    w = (w >> 22u) ^ w;
    return f32(w >> 8u) / 16777216.0;
}

// A 32-bit integer hash (Wang's), to seed each pixel's and sample's stream.
fn hash_u32(x: u32) -> u32 {
    var h = (x ^ 61u) ^ (x >> 16u);
    h = h * 9u;
    h = h ^ (h >> 4u);
    h = h * 0x27d4eb2du;
    return h ^ (h >> 15u);
}

// The albedo (rgb) and the extinction per world unit (a) at p, volume space.
fn medium_at(p: vec3<f32>) -> vec4<f32> {
    if !kept(p) {
        return vec4<f32>(0.0);
    }
    let s = sample_volume(p);
    var tf: vec4<f32>;
    if CLASSIFY == CLASSIFY_TF2D {
        tf = tf2d_classify(p, s, gradient(p));
    } else {
        tf = lut_at(s * params.lut_scale + params.lut_offset);
    }
    let unit_world = params.step_len_world / params.step_over_unit;
    let a = clamp(tf.a, 0.0, 0.9999);
    return vec4<f32>(tf.rgb, -log(1.0 - a) / unit_world);
}

// A unit vector uniformly on the sphere.
fn uniform_sphere() -> vec3<f32> {
    let z = 1.0 - 2.0 * next_random();
    let r = sqrt(max(0.0, 1.0 - z * z));
    let phi = 2.0 * PI * next_random();
    return vec3<f32>(r * cos(phi), r * sin(phi), z);
}

// A unit vector around n with density cos θ / π (Lambertian reflection).
fn cosine_hemisphere(n: vec3<f32>) -> vec3<f32> {
    // Malley: a point uniform on the disc, lifted onto the hemisphere, in a basis around n.
    let r = sqrt(next_random());
    let phi = 2.0 * PI * next_random();
    let a = select(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 1.0, 0.0), abs(n.x) > 0.9);
    let t = normalize(cross(n, a));
    let b = cross(n, t);
    let z = sqrt(max(0.0, 1.0 - r * r));
    return normalize(t * (r * cos(phi)) + b * (r * sin(phi)) + n * z);
}

// The majorant of the brick the ray o + d·t is in just after t, and where the ray leaves that
// brick (at most t_end, at least a thousandth of a brick on, so every step moves on). The
// brick is looked up that little way ahead of t so that at a brick's exit it is the next one.
fn brick_span(o: vec3<f32>, d: vec3<f32>, t: f32, t_end: f32) -> vec2<f32> {
    let texels = volume_texels();
    let counts = vec3<i32>(textureDimensions(majorants));
    let voxel_world = params.extent_world / texels;
    let ahead = 1e-3 * params.brick_voxels * min(voxel_world.x, min(voxel_world.y, voxel_world.z));
    let q = o + d * (t + ahead);
    let brick = clamp(
        vec3<i32>(floor(q * texels / params.brick_voxels)),
        vec3<i32>(0),
        counts - vec3<i32>(1),
    );
    let lo = vec3<f32>(brick) * params.brick_voxels / texels;
    let hi = vec3<f32>(brick + vec3<i32>(1)) * params.brick_voxels / texels;
    let exit = max(min(ray_box(o, 1.0 / d, lo, hi).y, t_end), t + ahead);
    return vec2<f32>(textureLoad(majorants, brick, 0).r, exit);
}

// A volume-space direction for world direction w, no component exactly 0.
fn volume_direction(w: vec3<f32>) -> vec3<f32> {
    let raw = (params.volume_from_world * vec4<f32>(w, 0.0)).xyz;
    let tiny = vec3<f32>(1e-20);
    return select(raw, tiny, abs(raw) < tiny);
}

// The transmittance from o (volume space) along the world direction w over dist_world, cut at
// the clip box: ratio tracking (Novák et al. 2014) against the brick majorants, each
// tentative collision multiplying in 1 − σ/σ̄; below 0.1 a Russian roulette ends it or
// doubles it, so thick occluders cost few steps and the estimate stays unbiased.
fn transmittance(o: vec3<f32>, w: vec3<f32>, dist_world: f32) -> f32 {
    let d = volume_direction(w);
    let tc = ray_box(o, 1.0 / d, params.clip_lo, params.clip_hi);
    let t_end = min(tc.y, dist_world);
    var t = max(tc.x, 0.0);
    var transmitted = 1.0;
    for (var step = 0u; step < 1000000u; step = step + 1u) {
        let tentative = next_tentative(o, d, t, t_end);
        if tentative.x >= t_end {
            break;
        }
        t = tentative.x;
        transmitted = transmitted * max(1.0 - medium_at(o + d * t).a / tentative.y, 0.0);
        if transmitted < 0.1 {
            if next_random() < 0.5 {
                return 0.0;
            }
            transmitted = transmitted * 2.0;
        }
    }
    return transmitted;
}

// The next tentative collision after t of the ray o + d·t (volume space, t in world units)
// before t_end, brick by brick at each brick's majorant: (where, the majorant there), or
// (t_end, 0) when none comes first. A flight past a brick's exit starts again there
// (memoryless), so an empty brick costs one step. Bounded, whatever the numbers.
fn next_tentative(o: vec3<f32>, d: vec3<f32>, t_start: f32, t_end: f32) -> vec2<f32> {
    var t = t_start;
    for (var step = 0u; step < 1000000u; step = step + 1u) {
        if t >= t_end {
            break;
        }
        let span = brick_span(o, d, t, t_end);
        if span.x <= 0.0 {
            t = span.y;
            continue;
        }
        let t_next = t - log(1.0 - next_random()) / span.x;
        if t_next >= span.y {
            t = span.y;
            continue;
        }
        return vec2<f32>(t_next, span.x);
    }
    return vec2<f32>(t_end, 0.0);
}

// Next-event estimation of the area light from the scattering point x (volume space): a
// point uniform on the disc, its light through the volume (ratio tracking) weighted by the
// scattering's lobe — Lambertian cos θ / π around the normal n for a surface, else 1 / 4π —
// over the point's density in solid angle, distance² / (area · cos θ_light).
fn area_light_at(x: vec3<f32>, n: vec3<f32>, surface: bool) -> vec3<f32> {
    let r = path.light_radius_world * sqrt(next_random());
    let phi = 2.0 * PI * next_random();
    let ln = path.light_normal_world;
    let a = select(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 1.0, 0.0), abs(ln.x) > 0.9);
    let tangent = normalize(cross(ln, a));
    let bitangent = cross(ln, tangent);
    let y = path.light_position_world + r * (cos(phi) * tangent + sin(phi) * bitangent);
    let to_light = y - (x - vec3<f32>(0.5)) * params.extent_world;
    let dist2 = dot(to_light, to_light);
    let dist = sqrt(dist2);
    let wi = to_light / max(dist, 1e-20);
    let cos_light = -dot(wi, ln);
    let f = lobe(n, surface, wi);
    if cos_light <= 0.0 || f <= 0.0 {
        return vec3<f32>(0.0);
    }
    let area = PI * path.light_radius_world * path.light_radius_world;
    let per_solid_angle = area * cos_light / dist2;
    return path.light_radiance * f * per_solid_angle * transmittance(x, wi, dist);
}

// The first index in [first, first + count) whose CDF value exceeds r, minus first (the
// last when none does).
fn cdf_search(first: u32, count: u32, r: f32) -> u32 {
    var lo = 0u;
    var hi = count - 1u;
    for (var k = 0u; k < 32u && lo < hi; k = k + 1u) {
        let mid = (lo + hi) / 2u;
        if environment_cdf[first + mid] > r {
            hi = mid;
        } else {
            lo = mid + 1u;
        }
    }
    return lo;
}

// The step of a CDF at index k of the table starting at first.
fn cdf_step(first: u32, k: u32) -> f32 {
    var below = 0.0;
    if k > 0u {
        below = environment_cdf[first + k - 1u];
    }
    return environment_cdf[first + k] - below;
}

// The solid angle of a texel in row y of the importance tables' map.
fn texel_solid_angle(y: u32) -> f32 {
    let h = f32(path.environment_height);
    return 2.0 * PI / f32(path.environment_width)
        * (cos(PI * f32(y) / h) - cos(PI * f32(y + 1u) / h));
}

// The density per steradian with which `sample_environment` draws world direction w.
fn environment_pdf(w: vec3<f32>) -> f32 {
    let d = vec3<f32>(
        dot(params.environment_x, w),
        dot(params.environment_y, w),
        dot(params.environment_z, w),
    );
    let len = max(length(d), 1e-20);
    let u = 0.5 + atan2(d.x, -d.z) / (2.0 * PI);
    let v = acos(clamp(d.y / len, -1.0, 1.0)) / PI;
    let width = path.environment_width;
    let height = path.environment_height;
    let x = min(u32(max(u * f32(width), 0.0)), width - 1u);
    let y = min(u32(max(v * f32(height), 0.0)), height - 1u);
    return cdf_step(0u, y) * cdf_step(height + y * width, x) / texel_solid_angle(y);
}

// A world direction drawn towards the environment's light (Importance::sample: a texel by
// radiance × solid angle, then uniformly within its solid angle) and its density: xyz, w.
fn sample_environment() -> vec4<f32> {
    let width = path.environment_width;
    let height = path.environment_height;
    let y = cdf_search(0u, height, next_random());
    let x = cdf_search(height + y * width, width, next_random());
    let u = (f32(x) + next_random()) / f32(width);
    let c0 = cos(PI * f32(y) / f32(height));
    let c1 = cos(PI * f32(y + 1u) / f32(height));
    let cos_theta = clamp(mix(c0, c1, next_random()), -1.0, 1.0);
    let sin_theta = sqrt(max(0.0, 1.0 - cos_theta * cos_theta));
    let phi = (u - 0.5) * 2.0 * PI;
    let d = vec3<f32>(sin_theta * sin(phi), cos_theta, -sin_theta * cos(phi));
    // Back to the world: the rows are environment_from_world's, so its transpose.
    let w = params.environment_x * d.x + params.environment_y * d.y + params.environment_z * d.z;
    let pdf = cdf_step(0u, y) * cdf_step(height + y * width, x) / texel_solid_angle(y);
    return vec4<f32>(normalize(w), pdf);
}

// The scattering lobe at a vertex towards w: Lambertian cos θ / π around n for a surface,
// else the isotropic 1 / 4π. Either is also the density with which the path's next
// direction is drawn.
fn lobe(n: vec3<f32>, surface: bool, w: vec3<f32>) -> f32 {
    if surface {
        return max(dot(n, w), 0.0) / PI;
    }
    return 1.0 / (4.0 * PI);
}

// Next-event estimation of the environment from the vertex x (volume space): a direction drawn
// towards its light, the light through the volume (ratio tracking), weighted by the balance
// heuristic against the lobe's own sampling (Veach 1997), which counts the rest when an
// escaping path meets the environment.
fn environment_light_at(x: vec3<f32>, n: vec3<f32>, surface: bool) -> vec3<f32> {
    let drawn = sample_environment();
    let f = lobe(n, surface, drawn.xyz);
    if f <= 0.0 || drawn.w <= 0.0 {
        return vec3<f32>(0.0);
    }
    let light = params.environment_strength * environment_at(drawn.xyz, path.environment_layer);
    if max(light.r, max(light.g, light.b)) <= 0.0 {
        return vec3<f32>(0.0);
    }
    // f · L · T / p_light · p_light / (p_light + p_lobe).
    return light * (f / (drawn.w + f)) * transmittance(x, drawn.xyz, 1e30);
}

// The light one path from origin (volume space) along the world direction brings back.
fn trace_path(origin_volume: vec3<f32>, dir_world_in: vec3<f32>) -> vec3<f32> {
    var throughput = vec3<f32>(1.0);
    var radiance = vec3<f32>(0.0);
    // The density with which the current direction was drawn (after the first scattering).
    var lobe_pdf = 1.0;
    var o = origin_volume;
    var dir_world = dir_world_in;
    for (var bounce = 0u; bounce <= runtime_u32(path.max_bounces); bounce = bounce + 1u) {
        let d = volume_direction(dir_world);
        let tc = ray_box(o, 1.0 / d, params.clip_lo, params.clip_hi);
        var t = max(tc.x, 0.0);
        var collided = false;
        var medium = vec4<f32>(0.0);
        // Delta tracking: each tentative collision is real with probability σ / σ̄.
        for (var step = 0u; step < 1000000u; step = step + 1u) {
            let tentative = next_tentative(o, d, t, tc.y);
            if tentative.x >= tc.y {
                break;
            }
            t = tentative.x;
            medium = medium_at(o + d * t);
            if next_random() * tentative.y < medium.a {
                collided = true;
                break;
            }
        }
        if !collided {
            if bounce == 0u {
                return params.background_rgb;
            }
            // The lobe's share of the environment's light in this direction (the balance
            // heuristic's other half; next-event estimation counted the rest).
            let weight = lobe_pdf / (lobe_pdf + environment_pdf(dir_world));
            return radiance + throughput * weight * params.environment_strength
                * environment_at(dir_world, path.environment_layer);
        }
        if bounce == runtime_u32(path.max_bounces) {
            return radiance;
        }
        let hit = o + d * t;
        throughput = throughput * medium.rgb;
        let g = gradient(hit);
        let g_len = length(g);
        let surface = g_len > 0.0 && next_random() * path.surface_gradient < g_len;
        // World and volume axes are parallel: the gradient's components are world ones.
        var n = g / max(g_len, 1e-30);
        if dot(n, dir_world) > 0.0 {
            n = -n;
        }
        if surface {
            o = hit + (params.volume_from_world * vec4<f32>(n * path.surface_offset_world, 0.0)).xyz;
        } else {
            o = hit;
        }
        if max(throughput.r, max(throughput.g, throughput.b)) > 0.0 {
            radiance = radiance + throughput * environment_light_at(o, n, surface);
            if path.light_on != 0u {
                radiance = radiance + throughput * area_light_at(o, n, surface);
            }
        }
        if surface {
            dir_world = cosine_hemisphere(n);
        } else {
            dir_world = uniform_sphere();
        }
        lobe_pdf = lobe(n, surface, dir_world);
    }
    return radiance;
}

@compute @workgroup_size(8, 8, 1)
fn trace(@builtin(global_invocation_id) global_id: vec3<u32>) {
    // The dispatch is one deep: always 0, unknown to the compiler (params.wgsl).
    opaque_zero = global_id.z;
    let id = vec2<u32>(global_id.x, global_id.y + path.first_row);
    let size = vec2<u32>(params.viewport_px);
    if id.x >= size.x || id.y >= min(size.y, path.end_row) {
        return;
    }
    let pixel = id.y * size.x + id.x;
    var sum = vec3<f32>(0.0);
    let samples = runtime_u32(path.samples);
    for (var k = 0u; k < samples; k = k + 1u) {
        // Seed, sample and pixel each hashed, so no two seeds share a stream.
        rng_state = hash_u32((pixel * 0x9e3779b9u) ^ hash_u32(hash_u32(path.seed) + path.first_sample + k));
        let px = vec2<f32>(id.xy) + vec2<f32>(next_random(), next_random());
        let ray = camera_ray(px);
        let origin = (params.volume_from_world * vec4<f32>(ray.origin_world, 1.0)).xyz;
        sum = sum + trace_path(origin, ray.dir_world);
    }
    accumulated[pixel] = accumulated[pixel] + vec4<f32>(sum, f32(samples));
}

// The mean of each pixel's paths so far into `resolved`.
@compute @workgroup_size(8, 8, 1)
fn resolve(@builtin(global_invocation_id) id: vec3<u32>) {
    opaque_zero = id.z;
    let size = vec2<u32>(params.viewport_px);
    if id.x >= size.x || id.y >= size.y {
        return;
    }
    let s = accumulated[id.y * size.x + id.x];
    let mean = s.rgb / max(s.w, 1.0);
    textureStore(resolved, vec2<i32>(id.xy), vec4<f32>(clamp(mean, vec3<f32>(0.0), vec3<f32>(1.0)), 1.0));
}
