//! A table engine for interactive editing: pre-integrated tables computed on one worker
//! thread, so that the thread that edits the TF (the UI thread) never waits for one.
//!
//! # Threading model
//! A [`TableEngine`] owns one worker thread, named `voltf-preint`, and a state shared with it
//! behind one [`Mutex`]: the *pending* request (at most one), the *running* computation (its
//! id and [`Progress`]), the newest finished *result*, a small LRU cache of tables and the
//! counters of [`EngineStats`]. Every method of the engine only takes that lock for a few
//! field updates — the lock is never held while a table is computed — so [`TableEngine::request`],
//! [`TableEngine::poll`] and [`TableEngine::is_busy`] never block on a computation. Two
//! condition variables wake the worker (a new request, or shutdown) and [`TableEngine::wait`]
//! (a new result). The engine is `Send + Sync`: any thread may call any method.
//!
//! # Requests, coalescing and staleness
//! Each [`TableEngine::request`] gets a new [`RequestId`], larger than every earlier one, and
//! becomes the *newest* request. Only the newest request's result is ever returned: while a TF
//! is dragged, the UI submits a snapshot per frame and must never see an older table after a
//! newer one (no flickering back). So a request
//! - is answered at once from the cache when an identical request (same LUT, iso-surfaces and
//!   parameters, bit for bit) was computed before: its result, with the very same
//!   `Arc<PreintTable>` and `from_cache: true`, is ready before `request` returns;
//! - otherwise replaces the pending request, if any (that one is *coalesced*: never computed,
//!   never answered);
//! - cancels the running computation through its [`Progress`] — it is stale now — unless that
//!   computation has exactly the same inputs (and was not cancelled already), in which case it
//!   simply answers the new id (a UI that re-submits an unchanged TF every frame does not
//!   restart it forever);
//! - drops any finished result that [`TableEngine::poll`] has not taken yet.
//!
//! So while requests come faster than a table is computed (a fast drag of a big exact table),
//! no result arrives; the newest one does as soon as the edits pause for one computation,
//! which is the earliest any table of the current TF could be shown. An application that
//! prefers intermediate tables during a drag can lower the table size or use the fast mode
//! while dragging.
//!
//! A computation that finishes after a newer request was made (because it did not check its
//! `Progress` in time) is *discarded*: its table still enters the cache, since it is correct
//! for its inputs and dragging back to them is common, but no result is returned for it. A
//! cancelled computation returns nothing and is not cached. Errors (invalid parameters) are
//! results like tables, `Err` in [`TableResult::table`], and are not cached.
//!
//! # Cache
//! The cache keeps the most recently used tables, at most [`DEFAULT_CACHE_ENTRIES`] of them
//! and [`DEFAULT_CACHE_BYTES`] of table data by default (a 4096² table alone is 256 MiB). It is
//! keyed by a 64-bit hash of every bit of the inputs — the LUT's range and every f32 of its
//! entries, each iso-surface's values, colours and `enabled` flag, and every field of
//! [`PreintParams`] — and a hit is confirmed by comparing those bits, so a hash collision
//! can never return a wrong table. Bits, not values, are compared: −0.0 and 0.0 are different
//! keys (a needless recomputation at worst), and equal inputs always hit.
//!
//! If the worker thread panics (a bug in the computation), it marks itself gone: later
//! requests are still answered from the cache, the others get no result, and
//! [`TableEngine::wait`] returns `None` at once instead of hanging.

use std::collections::hash_map::DefaultHasher;
use std::hash::Hasher;
use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::LinearTf;
use super::{PreintError, PreintParams, PreintTable, PreintegrationMode};
use crate::Progress;
use crate::tf::IsoSurface;

/// Tables the cache keeps by default.
pub const DEFAULT_CACHE_ENTRIES: usize = 8;

/// Bytes of table data (`rgba`) the cache keeps by default: 512 MiB, two 4096² tables (for
/// 1024² tables, 16 MiB each, the entry limit binds first).
pub const DEFAULT_CACHE_BYTES: usize = 512 << 20;

/// A snapshot of everything a table depends on. The `Arc`s make a snapshot cheap to take
/// per frame and let the worker read it while the UI goes on editing its own copy.
#[derive(Clone, Debug)]
pub struct TableRequest {
    /// The TF as linear pieces ([`LinearTf::from_tf1d`] for the TF itself), opacities per
    /// `params.opacity_unit_distance`.
    pub tf: Arc<LinearTf>,
    /// Iso-surfaces painted into the table (disabled ones are ignored).
    pub iso: Arc<[IsoSurface]>,
    /// What to compute.
    pub params: PreintParams,
}

/// Identifies one [`TableEngine::request`]; ids of one engine increase with each request.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct RequestId(pub u64);

/// The answer to the newest request.
#[derive(Clone, Debug)]
pub struct TableResult {
    /// The request it answers.
    pub id: RequestId,
    /// The table, or why it could not be computed.
    pub table: Result<Arc<PreintTable>, PreintError>,
    /// Time spent computing it, milliseconds; 0 for a cache hit.
    pub compute_ms: f64,
    /// Whether the table came from the cache (no computation).
    pub from_cache: bool,
}

/// Counters since the engine was created, for tests and for a status line.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct EngineStats {
    /// Calls to [`TableEngine::request`].
    pub requests: u64,
    /// Computations that ran to their end (a table or an error other than cancellation).
    pub computed: u64,
    /// Requests answered from the cache.
    pub cache_hits: u64,
    /// Requests answered by a running computation with the same inputs (not restarted).
    pub joined: u64,
    /// Pending requests replaced by a newer one before they started.
    pub coalesced: u64,
    /// Computations stopped through their `Progress` because a newer request came.
    pub cancelled: u64,
    /// Computations that finished after a newer request came: cached, not returned.
    pub discarded: u64,
}

/// The 64-bit cache key of a request; see the module docs for what it covers.
type Key = u64;

/// A request waiting for the worker.
struct Pending {
    id: RequestId,
    key: Key,
    req: TableRequest,
}

/// The computation the worker is running.
struct Running {
    /// The request whose result it will be: the id it started for, or a newer request with
    /// the same inputs.
    answers: RequestId,
    key: Key,
    req: TableRequest,
    progress: Progress,
}

/// One cached table and the inputs it was computed from (to confirm a hit bit for bit).
struct CacheEntry {
    key: Key,
    req: TableRequest,
    table: Arc<PreintTable>,
}

/// Least recently used first, most recently used last.
struct Cache {
    entries: Vec<CacheEntry>,
    max_entries: usize,
    max_bytes: usize,
}

impl Cache {
    fn table_bytes(table: &PreintTable) -> usize {
        size_of_val(table.rgba.as_slice())
    }

    /// The table for `req`, marked as most recently used.
    fn get(&mut self, key: Key, req: &TableRequest) -> Option<Arc<PreintTable>> {
        let pos = self
            .entries
            .iter()
            .position(|e| e.key == key && same_inputs(&e.req, req))?;
        let entry = self.entries.remove(pos);
        let table = Arc::clone(&entry.table);
        self.entries.push(entry);
        Some(table)
    }

    /// Adds `table`, evicting the least recently used entries until both limits hold; a table
    /// larger than the byte limit alone is not kept.
    fn insert(&mut self, key: Key, req: TableRequest, table: Arc<PreintTable>) {
        self.entries
            .retain(|e| !(e.key == key && same_inputs(&e.req, &req)));
        let bytes = Self::table_bytes(&table);
        if self.max_entries == 0 || bytes > self.max_bytes {
            return;
        }
        let mut total: usize = self
            .entries
            .iter()
            .map(|e| Self::table_bytes(&e.table))
            .sum();
        while !self.entries.is_empty()
            && (self.entries.len() >= self.max_entries || total + bytes > self.max_bytes)
        {
            let evicted = self.entries.remove(0);
            total -= Self::table_bytes(&evicted.table);
        }
        self.entries.push(CacheEntry { key, req, table });
    }
}

/// Everything the engine and its worker share, behind `Shared::state`.
struct State {
    next_id: u64,
    /// The newest request; only its result is ever stored in `result`.
    newest: Option<RequestId>,
    pending: Option<Pending>,
    running: Option<Running>,
    result: Option<TableResult>,
    cache: Cache,
    stats: EngineStats,
    /// Set by `Drop`: the worker exits at its next look at the state.
    shutdown: bool,
    /// Cleared by the worker when it exits (normally or by a panic).
    worker_alive: bool,
}

struct Shared {
    state: Mutex<State>,
    /// Signalled when a request is pending or on shutdown.
    work: Condvar,
    /// Signalled when a result is stored or the worker exits.
    done: Condvar,
}

impl Shared {
    /// The state, even if a thread panicked while holding the lock: every update of the state
    /// is a few field assignments that leave it consistent, so a poisoned lock is still usable.
    fn lock(&self) -> MutexGuard<'_, State> {
        self.state.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

/// Pre-integrated tables computed off the calling thread, newest request first; see the
/// module docs for the threading and coalescing rules.
pub struct TableEngine {
    shared: Arc<Shared>,
    worker: Option<JoinHandle<()>>,
}

impl std::fmt::Debug for TableEngine {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TableEngine")
            .field("busy", &self.is_busy())
            .field("stats", &self.stats())
            .finish_non_exhaustive()
    }
}

impl TableEngine {
    /// An engine with the default cache ([`DEFAULT_CACHE_ENTRIES`] tables,
    /// [`DEFAULT_CACHE_BYTES`] bytes). Fails only if the worker thread cannot be started.
    pub fn new() -> std::io::Result<Self> {
        Self::with_cache(DEFAULT_CACHE_ENTRIES, DEFAULT_CACHE_BYTES)
    }

    /// An engine whose cache keeps at most `max_entries` tables and `max_bytes` bytes of
    /// table data; `max_entries = 0` disables the cache.
    pub fn with_cache(max_entries: usize, max_bytes: usize) -> std::io::Result<Self> {
        let shared = Arc::new(Shared {
            state: Mutex::new(State {
                next_id: 0,
                newest: None,
                pending: None,
                running: None,
                result: None,
                cache: Cache {
                    entries: Vec::new(),
                    max_entries,
                    max_bytes,
                },
                stats: EngineStats::default(),
                shutdown: false,
                worker_alive: true,
            }),
            work: Condvar::new(),
            done: Condvar::new(),
        });
        let worker_shared = Arc::clone(&shared);
        let worker = std::thread::Builder::new()
            .name("voltf-preint".into())
            .spawn(move || worker_loop(&worker_shared))?;
        Ok(Self {
            shared,
            worker: Some(worker),
        })
    }

    /// Submits `req` and returns its id at once, without waiting for any computation: a cache
    /// hit is answered before this returns, anything else is computed by the worker. Every
    /// earlier request becomes stale (see the module docs).
    pub fn request(&self, req: TableRequest) -> RequestId {
        // Hash outside the lock: it reads every LUT entry.
        let key = request_key(&req);
        let mut state = self.shared.lock();
        let id = RequestId(state.next_id);
        state.next_id += 1;
        state.newest = Some(id);
        state.stats.requests += 1;
        state.result = None;
        if state.pending.take().is_some() {
            state.stats.coalesced += 1;
        }
        if let Some(table) = state.cache.get(key, &req) {
            state.stats.cache_hits += 1;
            if let Some(running) = &state.running {
                running.progress.cancel();
            }
            state.result = Some(TableResult {
                id,
                table: Ok(table),
                compute_ms: 0.0,
                from_cache: true,
            });
            self.shared.done.notify_all();
            return id;
        }
        if let Some(running) = &mut state.running {
            // A computation cancelled earlier (by a cache hit in between) cannot be joined:
            // it may stop without a table.
            if running.key == key
                && !running.progress.is_cancelled()
                && same_inputs(&running.req, &req)
            {
                running.answers = id;
                state.stats.joined += 1;
                return id;
            }
            running.progress.cancel();
        }
        if state.worker_alive {
            state.pending = Some(Pending { id, key, req });
            self.shared.work.notify_one();
        }
        id
    }

    /// The result of the newest request if it is ready and was not taken yet; never blocks.
    /// Each result is returned once.
    pub fn poll(&self) -> Option<TableResult> {
        self.shared.lock().result.take()
    }

    /// Waits up to `timeout` for the result of the newest request and takes it; `None` at
    /// the timeout, or at once when nothing is being computed for the newest request.
    pub fn wait(&self, timeout: Duration) -> Option<TableResult> {
        let state = self.shared.lock();
        let (mut state, _) = self
            .shared
            .done
            .wait_timeout_while(state, timeout, |s| s.result.is_none() && awaits_result(s))
            .unwrap_or_else(PoisonError::into_inner);
        state.result.take()
    }

    /// Whether a request is pending or a computation (possibly a stale one, finishing or
    /// being cancelled) is running.
    pub fn is_busy(&self) -> bool {
        let state = self.shared.lock();
        state.pending.is_some() || state.running.is_some()
    }

    /// Progress in [0, 1] of the computation for the newest request, or `None` when none is
    /// running. It stays 0 for computations that do not report progress.
    pub fn progress(&self) -> Option<f32> {
        let state = self.shared.lock();
        let running = state.running.as_ref()?;
        (Some(running.answers) == state.newest).then(|| running.progress.fraction())
    }

    /// The id of the newest request, `None` before the first.
    pub fn newest(&self) -> Option<RequestId> {
        self.shared.lock().newest
    }

    /// The counters so far.
    pub fn stats(&self) -> EngineStats {
        self.shared.lock().stats
    }
}

impl Drop for TableEngine {
    /// Drops the pending request, cancels the running computation and joins the worker; the
    /// join lasts as long as the computation takes to notice the cancellation.
    fn drop(&mut self) {
        {
            let mut state = self.shared.lock();
            state.shutdown = true;
            state.pending = None;
            if let Some(running) = &state.running {
                running.progress.cancel();
            }
            self.shared.work.notify_all();
        }
        if let Some(worker) = self.worker.take() {
            // A worker that panicked has already marked itself gone; nothing is left to do.
            let _ = worker.join();
        }
    }
}

/// Whether a result for the newest request may still come.
fn awaits_result(state: &State) -> bool {
    state.pending.is_some()
        || state
            .running
            .as_ref()
            .is_some_and(|r| Some(r.answers) == state.newest)
}

/// Marks the worker gone when it exits, including by a panic, so that nobody waits for it.
struct WorkerExit<'a>(&'a Shared);

impl Drop for WorkerExit<'_> {
    fn drop(&mut self) {
        let mut state = self.0.lock();
        state.worker_alive = false;
        state.pending = None;
        state.running = None;
        self.0.done.notify_all();
    }
}

/// The worker: takes the pending request, computes it without the lock, stores the result
/// if its request is still the newest; until shutdown.
fn worker_loop(shared: &Shared) {
    let _exit = WorkerExit(shared);
    loop {
        let (key, req, progress) = {
            let state = shared.lock();
            let mut state = shared
                .work
                .wait_while(state, |s| s.pending.is_none() && !s.shutdown)
                .unwrap_or_else(PoisonError::into_inner);
            if state.shutdown {
                return;
            }
            let Some(Pending { id, key, req }) = state.pending.take() else {
                continue;
            };
            // A stale computation of the same inputs may have filled the cache since the
            // request was made.
            if let Some(table) = state.cache.get(key, &req) {
                state.stats.cache_hits += 1;
                state.result = Some(TableResult {
                    id,
                    table: Ok(table),
                    compute_ms: 0.0,
                    from_cache: true,
                });
                shared.done.notify_all();
                continue;
            }
            let progress = Progress::new();
            state.running = Some(Running {
                answers: id,
                key,
                req: req.clone(),
                progress: progress.clone(),
            });
            (key, req, progress)
        };

        let start = Instant::now();
        let table = super::preintegrate_linear(&req.tf, &req.iso, &req.params, &progress);
        let compute_ms = start.elapsed().as_secs_f64() * 1e3;

        let mut state = shared.lock();
        let Some(running) = state.running.take() else {
            continue;
        };
        if matches!(table, Err(PreintError::Cancelled)) && progress.is_cancelled() {
            state.stats.cancelled += 1;
            continue;
        }
        state.stats.computed += 1;
        let table = table.map(Arc::new);
        if let Ok(table) = &table {
            state.cache.insert(key, req, Arc::clone(table));
        }
        if Some(running.answers) == state.newest {
            state.result = Some(TableResult {
                id: running.answers,
                table,
                compute_ms,
                from_cache: false,
            });
            shared.done.notify_all();
        } else {
            state.stats.discarded += 1;
        }
    }
}

/// Every parameter as 64-bit words, each field by its bits; the destructuring is exhaustive
/// so that a new field of [`PreintParams`] cannot be forgotten in the key.
fn params_words(params: &PreintParams) -> [u64; 10] {
    let PreintParams {
        size,
        range: [lo, hi],
        step_len_world,
        opacity_unit_distance,
        mode,
        clamp_fast,
        gradient_weighting,
    } = *params;
    let mode = match mode {
        PreintegrationMode::Exact => 0,
        PreintegrationMode::Fast => 1,
    };
    let [has_weighting, min_weight, full_at] = match gradient_weighting {
        None => [0, 0, 0],
        Some(super::GradientWeighting {
            min_weight,
            full_at,
        }) => [1, min_weight.to_bits(), full_at.to_bits()],
    };
    [
        size as u64,
        lo.to_bits(),
        hi.to_bits(),
        step_len_world.to_bits(),
        opacity_unit_distance.to_bits(),
        mode,
        u64::from(clamp_fast),
        has_weighting,
        min_weight,
        full_at,
    ]
}

/// One iso-surface as 64-bit words (exhaustive, as in [`params_words`]).
fn iso_words(iso: &IsoSurface) -> [u64; 10] {
    let IsoSurface {
        value,
        front: [fr, fg, fb, fa],
        back: [br, bg, bb, ba],
        enabled,
    } = *iso;
    let [v, fr, fg, fb, fa, br, bg, bb, ba] =
        [value, fr, fg, fb, fa, br, bg, bb, ba].map(f64::to_bits);
    [v, fr, fg, fb, fa, br, bg, bb, ba, u64::from(enabled)]
}

/// The bits of one knot: position and RGBA.
fn knot_bits(x: f64, rgba: &[f64; 4]) -> [u64; 5] {
    [x, rgba[0], rgba[1], rgba[2], rgba[3]].map(f64::to_bits)
}

/// Every knot's bits, in order.
fn tf_bits(tf: &LinearTf) -> impl Iterator<Item = [u64; 5]> + '_ {
    tf.positions()
        .iter()
        .zip(tf.knot_rgba())
        .map(|(&x, rgba)| knot_bits(x, rgba))
}

/// The cache key: a hash of every bit of the request's inputs, lengths included so that
/// different splits of the same bits hash differently.
fn request_key(req: &TableRequest) -> Key {
    let mut h = DefaultHasher::new();
    h.write_usize(req.tf.len());
    h.write_u8(u8::from(req.tf.texel_width().is_some()));
    for bits in tf_bits(&req.tf) {
        for word in bits {
            h.write_u64(word);
        }
    }
    h.write_usize(req.iso.len());
    for iso in req.iso.iter() {
        for word in iso_words(iso) {
            h.write_u64(word);
        }
    }
    for word in params_words(&req.params) {
        h.write_u64(word);
    }
    h.finish()
}

/// Whether two requests have the same inputs bit for bit (what [`request_key`] hashes).
fn same_inputs(a: &TableRequest, b: &TableRequest) -> bool {
    let same_tf = Arc::ptr_eq(&a.tf, &b.tf)
        || (a.tf.len() == b.tf.len()
            && a.tf.texel_width().map(f64::to_bits) == b.tf.texel_width().map(f64::to_bits)
            && tf_bits(&a.tf).eq(tf_bits(&b.tf)));
    let same_iso = Arc::ptr_eq(&a.iso, &b.iso)
        || (a.iso.len() == b.iso.len()
            && a.iso
                .iter()
                .zip(b.iso.iter())
                .all(|(x, y)| iso_words(x) == iso_words(y)));
    same_tf && same_iso && params_words(&a.params) == params_words(&b.params)
}
