//! `voltf render --probe X,Y` and `--visibility FILE.json`: the ray caster's queries on the
//! rendered frame (see voltf-render's `query` module), printed or written as JSON; with
//! `--time`, how long each query took (encode, GPU and read-back).

use std::path::Path;
use std::time::Instant;

use anyhow::Context as _;
use serde_json::json;
use voltf_core::Volume;
use voltf_render::passes::query::{ProbeHit, ProbeKind, VisibilityHistogram};
use voltf_render::{RenderParams, Renderer};

use super::common::print_line;

/// Parses `X,Y` (frame pixels from the top-left corner).
pub fn parse_pixel(text: &str) -> Result<[f64; 2], String> {
    let parts: Vec<&str> = text.split(',').collect();
    let [x, y] = parts.as_slice() else {
        return Err(format!("{text:?}: expected X,Y"));
    };
    let parse = |s: &str| -> Result<f64, String> {
        let v: f64 = s.trim().parse().map_err(|e| format!("{s:?}: {e}"))?;
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            Err(format!("{s:?}: a pixel coordinate must be finite and ≥ 0"))
        }
    };
    Ok([parse(x)?, parse(y)?])
}

/// The probe as JSON (`null` when the ray met nothing).
pub fn probe_json(hit: Option<&ProbeHit>) -> serde_json::Value {
    let Some(hit) = hit else {
        return serde_json::Value::Null;
    };
    json!({
        "kind": match hit.kind {
            ProbeKind::HalfOpacity => "half_opacity",
            ProbeKind::MostContributing => "most_contributing",
        },
        "value": hit.value,
        "gradient_magnitude": hit.gradient_magnitude,
        "voxel": hit.voxel,
        "world": hit.world,
        "accumulated_opacity": hit.accumulated_opacity,
        "contribution": hit.contribution,
    })
}

/// The visibility histogram as JSON.
pub fn visibility_json(v: &VisibilityHistogram) -> serde_json::Value {
    json!({
        "range": v.range,
        "bins": v.bins.len(),
        "size": v.size_px,
        "mean_opacity": v.total(),
        "visibility": v.bins,
    })
}

/// The value range the visibility bins span: the volume's finite range (numpy's widening of a
/// single value to ±0.5, as the histograms).
pub fn bin_range(volume: &Volume) -> [f64; 2] {
    let [lo, hi] = volume.range();
    if hi > lo {
        [lo, hi]
    } else {
        [lo - 0.5, hi + 0.5]
    }
}

/// Runs the queries asked for on the frame of `params`.
pub fn run(
    renderer: &mut Renderer,
    volume: &Volume,
    params: &RenderParams,
    probe: Option<[f64; 2]>,
    visibility: Option<&Path>,
    time: bool,
) -> anyhow::Result<()> {
    // With --time each query runs TIMED_RUNS times: the first compiles its pipeline.
    let runs = if time { TIMED_RUNS } else { 1 };
    if let Some(pixel) = probe {
        let mut ms = Vec::with_capacity(runs);
        let mut hit = None;
        for _ in 0..runs {
            let start = Instant::now();
            hit = renderer
                .probe(params, pixel)
                .with_context(|| format!("{}: cannot probe", volume.name()))?;
            ms.push(start.elapsed().as_secs_f64() * 1e3);
        }
        print_line(&json!({ "probe": pixel, "hit": probe_json(hit.as_ref()) }).to_string());
        if time {
            print_line(&format!("query: probe {}", timing_text(&mut ms)));
        }
    }
    if let Some(path) = visibility {
        let mut ms = Vec::with_capacity(runs);
        let mut result = None;
        for _ in 0..runs {
            let start = Instant::now();
            result = Some(
                renderer
                    .visibility(params, bin_range(volume))
                    .with_context(|| format!("{}: cannot compute the visibility", volume.name()))?,
            );
            ms.push(start.elapsed().as_secs_f64() * 1e3);
        }
        let Some(v) = result else {
            anyhow::bail!("no visibility histogram was computed");
        };
        voltf_core::atomic_write::write_bytes(path, visibility_json(&v).to_string().as_bytes())
            .with_context(|| format!("{}: cannot write", path.display()))?;
        if time {
            print_line(&format!(
                "query: visibility {}×{} px {}",
                v.size_px[0],
                v.size_px[1],
                timing_text(&mut ms)
            ));
        }
    }
    Ok(())
}

/// How often `--time` runs each query.
const TIMED_RUNS: usize = 5;

/// "first X ms (pipeline compile), then median Y ms" of `ms` (blocking: encode, GPU, read-back).
fn timing_text(ms: &mut [f64]) -> String {
    let Some((&mut first, rest)) = ms.split_first_mut() else {
        return String::new();
    };
    rest.sort_by(f64::total_cmp);
    match rest.get(rest.len() / 2) {
        Some(median) => format!(
            "first {first:.2} ms (compiles its pipeline), then median {median:.2} ms over {}",
            rest.len()
        ),
        None => format!("{first:.2} ms"),
    }
}
