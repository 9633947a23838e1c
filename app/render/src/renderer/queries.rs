//! [`Renderer`]'s queries: started and polled without waiting, or blocking
//! ([`Renderer::visibility`], [`Renderer::probe`]).

use std::sync::{Arc, PoisonError};

use super::query::{Decode, InFlight, MapResult, QueryPass, QueryRequest, QueryResult, QuerySlot};
use super::{PassOptions, Recorded, Renderer};
use crate::error::{RenderError, captured};
use crate::passes::query::{
    ProbeFrame, ProbeHit, VISIBILITY_MAX_SAMPLES, VisibilityHistogram, visibility_size,
};
use crate::scene::params::RenderParams;

impl Renderer {
    /// Whether a query of `request`'s kind is in flight (a new one of that kind must wait).
    pub fn query_in_flight(&self, request: QueryRequest) -> bool {
        self.queries.slot(request.kind()).in_flight.is_some()
    }

    /// Records and submits `request` for the frame `params` would draw, and starts mapping
    /// its read-back; never waits. `tag` comes back with the result from
    /// [`Renderer::poll_queries`]. `Ok(false)` when that kind's previous query is still in
    /// flight or its pipeline is still compiling on a worker thread (nothing is started; ask
    /// again later). An intensity projection answers an empty probe and
    /// visibility histogram.
    pub fn start_query(
        &mut self,
        params: &RenderParams,
        request: QueryRequest,
        tag: u64,
    ) -> Result<bool, RenderError> {
        let kind = request.kind();
        if self.queries.slot(kind).in_flight.is_some() {
            return Ok(false);
        }
        let (pass_params, target_size, decode) = match request {
            QueryRequest::Visibility { range } => {
                if !(range[0].is_finite() && range[1].is_finite() && range[0] < range[1]) {
                    return Err(RenderError::Params(format!(
                        "visibility histogram range [{}, {}] is not finite with low < high",
                        range[0], range[1]
                    )));
                }
                let size_px = visibility_size(params.size);
                let diagonal = glam::DVec3::from_array(self.gpu.texture.extent_world).length();
                if diagonal / params.step_len_world > VISIBILITY_MAX_SAMPLES {
                    return Err(RenderError::Params(format!(
                        "step {} world units: more than {VISIBILITY_MAX_SAMPLES} samples per \
                         ray could overflow the visibility histogram",
                        params.step_len_world
                    )));
                }
                (
                    RenderParams {
                        size: size_px,
                        ..*params
                    },
                    size_px,
                    Decode::Visibility { range, size_px },
                )
            }
            QueryRequest::Probe { pixel } => {
                if !(pixel[0].is_finite() && pixel[1].is_finite()) {
                    return Err(RenderError::Params(format!(
                        "probe pixel {pixel:?} is not finite"
                    )));
                }
                let t = &self.gpu.texture;
                let frame = ProbeFrame {
                    extent_world: t.extent_world,
                    spacing_world: t.spacing.map(|s| s / f64::from(t.downsample)),
                    value_per_texel: t.value_per_texel,
                };
                (*params, [1, 1], Decode::Probe(frame))
            }
        };
        let decode = if params.technique.is_intensity_projection() {
            match decode {
                Decode::Visibility { .. } => decode,
                _ => Decode::Nothing,
            }
        } else {
            decode
        };
        let pass = QueryPass {
            kind,
            target_size,
            request,
            frame_size: params.size,
        };
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("raycast query"),
            });
        // A query reads the light grids the frames drew with (it builds them only when no
        // frame has), leaving a rebuild under way alone.
        let options = PassOptions {
            query: Some(&pass),
            light_budget: (!self.lighting.is_empty()).then_some(0),
            ..PassOptions::default()
        };
        if matches!(
            self.encode_pass(&mut encoder, &pass_params, &options)?,
            Recorded::NotYet
        ) {
            // Its pipeline is compiling (on a worker thread): ask again on a later frame.
            return Ok(false);
        }
        captured(&self.device, || self.queue.submit([encoder.finish()]))
            .map_err(|e| RenderError::Params(format!("the device refused the query: {e}")))?;
        let mapped = MapResult::default();
        let sender = Arc::clone(&mapped);
        let slot = self.queries.slot_mut(kind);
        slot.readback
            .slice(..)
            .map_async(wgpu::MapMode::Read, move |result| {
                *sender.lock().unwrap_or_else(PoisonError::into_inner) = Some(result);
            });
        slot.in_flight = Some(InFlight {
            tag,
            decode,
            mapped,
        });
        Ok(true)
    }

    /// The queries whose read-back is mapped by now, with their tags; never waits (the
    /// mapping callbacks run when the device is polled, e.g. by the host each frame).
    pub fn poll_queries(&mut self) -> Vec<(u64, Result<QueryResult, RenderError>)> {
        [&mut self.queries.visibility, &mut self.queries.probe]
            .into_iter()
            .filter_map(QuerySlot::try_finish)
            .collect()
    }

    /// Runs `request` and waits for it (the CLI and the tests).
    fn query_blocking(
        &mut self,
        params: &RenderParams,
        request: QueryRequest,
    ) -> Result<QueryResult, RenderError> {
        let kind = request.kind();
        // A query of this kind still in flight is waited for and dropped first.
        if self.queries.slot(kind).in_flight.is_some() {
            self.wait()?;
            let _ = self.queries.slot_mut(kind).try_finish();
        }
        // The first query of a variant waits here for its pipeline's worker thread.
        while !self.start_query(params, request, 0)? {
            std::thread::sleep(std::time::Duration::from_millis(2));
        }
        self.wait()?;
        match self.queries.slot_mut(kind).try_finish() {
            Some((_, result)) => result,
            None => Err(RenderError::Readback(
                "the query's read-back did not finish".to_owned(),
            )),
        }
    }

    pub(super) fn wait(&self) -> Result<(), RenderError> {
        self.device
            .poll(wgpu::PollType::Wait {
                submission_index: None,
                timeout: None,
            })
            .map(|_| ())
            .map_err(|e| RenderError::Readback(e.to_string()))
    }

    /// The visibility histogram of the frame `params` draws, over `range` (data units), and
    /// waits for it (see [`QueryRequest::Visibility`]).
    pub fn visibility(
        &mut self,
        params: &RenderParams,
        range: [f64; 2],
    ) -> Result<VisibilityHistogram, RenderError> {
        match self.query_blocking(params, QueryRequest::Visibility { range })? {
            QueryResult::Visibility(v) => Ok(v),
            QueryResult::Probe(_) => Err(RenderError::Readback("not a visibility result".into())),
        }
    }

    /// The probe of the ray through `pixel` of the frame `params` draws, and waits for it
    /// (see [`QueryRequest::Probe`]).
    pub fn probe(
        &mut self,
        params: &RenderParams,
        pixel: [f64; 2],
    ) -> Result<Option<ProbeHit>, RenderError> {
        match self.query_blocking(params, QueryRequest::Probe { pixel })? {
            QueryResult::Probe(p) => Ok(p),
            QueryResult::Visibility(_) => Err(RenderError::Readback("not a probe result".into())),
        }
    }
}
