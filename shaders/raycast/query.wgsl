// Volume ray casting, stage 5 of 6: the queries a pipeline may answer besides its
// colour (its QUERY override; QUERY_NONE pipelines, every normal frame, compile them away).
//
// - The visibility histogram (Correa & Ma, "Visibility histograms and visibility-driven
//   transfer functions", IEEE TVCG 2011): per value bin, the sum over the frame's samples of
//   α·T (the sample's opacity times the transparency in front of it), in fixed point: each
//   contribution adds round(α·T · VISIBILITY_SCALE) with atomicAdd. A pixel's contributions sum
//   to its accumulated opacity ≤ 1, so a bin of a frame of P pixels and at most S samples per
//   ray holds at most P · (VISIBILITY_SCALE + S/2) (the rounding): 256² pixels and 4096 samples
//   stay under 2.3·10⁹ < 2³². A pre-integrated segment counts in the bin of its mean value.
// - The probe (one ray, the pass is 1×1 px): the first sample where the accumulated opacity
//   reaches ½, else the sample that contributes most (largest α·T); its value, gradient
//   magnitude, volume-space position and the accumulated opacity there.
//
// imports: raycast/reconstruct.wgsl

override QUERY: u32 = 0u;
const QUERY_NONE: u32 = 0u;
const QUERY_VISIBILITY: u32 = 1u;
const QUERY_PROBE: u32 = 2u;
const VISIBILITY_BINS: u32 = 256u;
const VISIBILITY_SCALE: f32 = 32768.0;
// The probe's kinds (Query.probe_found).
const PROBE_NONE: u32 = 0u;
const PROBE_HALF: u32 = 1u;
const PROBE_MOST: u32 = 2u;

struct Query {
    // A sample's bin is floor(texel · bin_scale + bin_offset), clamped to the bins.
    bin_scale: f32,
    bin_offset: f32,
    // PROBE_NONE, PROBE_HALF or PROBE_MOST.
    probe_found: u32,
    // The probed sample's value, texel units.
    probe_value: f32,
    // Its position, volume space ([0, 1]³).
    probe_position: vec3<f32>,
    // The accumulated opacity after it.
    probe_opacity: f32,
    // Its gradient magnitude, texel units per world unit.
    probe_gradient: f32,
    // Its contribution α·T.
    probe_contribution: f32,
    query_pad: vec2<f32>,
    bins: array<atomic<u32>, 256>,
}

@group(3) @binding(2) var<storage, read_write> query: Query;

// Adds a sample's contribution α·T to its value's bin.
fn visibility_add(s: f32, contribution: f32) {
    let bin = clamp(
        floor(s * query.bin_scale + query.bin_offset),
        0.0,
        f32(VISIBILITY_BINS - 1u),
    );
    atomicAdd(&query.bins[u32(bin)], u32(contribution * VISIBILITY_SCALE + 0.5));
}

// What the probe's ray found so far.
struct ProbeState {
    found: u32,
    value: f32,
    position: vec3<f32>,
    opacity: f32,
    contribution: f32,
}

// The probe after a sample of value s at p contributing `contribution`, the accumulated
// opacity becoming `opacity`: the first sample reaching ½ stays; before one does, the most
// contributing sample so far.
fn probe_step(
    state: ProbeState,
    s: f32,
    p: vec3<f32>,
    contribution: f32,
    opacity: f32,
) -> ProbeState {
    if state.found == PROBE_HALF || contribution <= 0.0 {
        return state;
    }
    if opacity >= 0.5 {
        return ProbeState(PROBE_HALF, s, p, opacity, contribution);
    }
    if contribution > state.contribution {
        return ProbeState(PROBE_MOST, s, p, opacity, contribution);
    }
    return state;
}

// Writes the probe's finding (with the gradient at its sample).
fn probe_write(state: ProbeState) {
    query.probe_found = state.found;
    if state.found == PROBE_NONE {
        return;
    }
    query.probe_value = state.value;
    query.probe_position = state.position;
    query.probe_opacity = state.opacity;
    query.probe_gradient = length(gradient(state.position));
    query.probe_contribution = state.contribution;
}
