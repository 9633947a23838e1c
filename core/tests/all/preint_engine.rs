//! The table engine: results equal direct computation, rapid requests coalesce, repeats hit
//! the cache, requests never wait for a computation, errors come back as results, and drop
//! joins the worker.

#![expect(clippy::float_cmp, reason = "some values are exact by construction")]
#![allow(
    clippy::unwrap_used,
    reason = "tests panic on failure, helpers included"
)]

use std::sync::Arc;
use std::time::{Duration, Instant};

use voltf_core::Progress;
use voltf_core::preint::engine::{EngineStats, TableEngine, TableRequest, TableResult};
use voltf_core::preint::{
    GradientWeighting, LinearTf, PreintError, PreintParams, PreintegrationMode, preintegrate_linear,
};
use voltf_core::tf::{IsoSurface, Lut1d};

/// Long enough for any table in a debug build on a loaded machine.
const PATIENCE: Duration = Duration::from_mins(5);

/// A 256-texel TF with structure everywhere (so that every parameter matters).
fn test_lut() -> Lut1d {
    let n = 256;
    let rgba = (0..n)
        .map(|k| {
            let x = (k as f32 + 0.5) / n as f32;
            [
                x,
                (x * 9.0).sin().abs(),
                1.0 - x,
                0.05 + 0.5 * (x * 13.0).cos().abs(),
            ]
        })
        .collect();
    Lut1d {
        range: [0.0, 100.0],
        rgba,
    }
}

fn iso() -> Vec<IsoSurface> {
    vec![IsoSurface {
        value: 40.0,
        front: [1.0, 0.0, 0.0, 0.8],
        back: [0.0, 0.0, 1.0, 0.8],
        enabled: true,
    }]
}

fn request(lut: &Arc<Lut1d>, size: usize, step: f64) -> TableRequest {
    TableRequest {
        tf: Arc::new(LinearTf::from_lut(lut)),
        iso: iso().into(),
        params: PreintParams::new(size, [0.0, 100.0], step),
    }
}

fn wait(engine: &TableEngine) -> TableResult {
    engine.wait(PATIENCE).expect("a result before the timeout")
}

/// Waits until the worker has nothing left to do.
fn wait_idle(engine: &TableEngine) {
    let start = Instant::now();
    while engine.is_busy() {
        assert!(start.elapsed() < PATIENCE, "the engine stays busy");
        std::thread::sleep(Duration::from_millis(1));
    }
}

/// Waits until the computation for the newest request has started.
fn wait_running(engine: &TableEngine) {
    let start = Instant::now();
    while engine.progress().is_none() {
        assert!(start.elapsed() < PATIENCE, "the computation never starts");
        std::thread::yield_now();
    }
}

/// Every request is accounted for exactly once once the engine is idle.
fn assert_accounted(s: EngineStats) {
    assert_eq!(
        s.requests,
        s.cache_hits + s.joined + s.coalesced + s.computed + s.cancelled,
        "{s:?}"
    );
}

fn same_bits(a: &voltf_core::preint::PreintTable, b: &voltf_core::preint::PreintTable) {
    assert_eq!(a.size, b.size);
    assert_eq!(a.params, b.params);
    assert_eq!(a.bleeding_entries, b.bleeding_entries);
    assert!(a.to_f32_le_bytes() == b.to_f32_le_bytes(), "tables differ");
}

#[test]
fn engine_is_send_and_sync() {
    fn check<T: Send + Sync>() {}
    check::<TableEngine>();
    check::<TableRequest>();
    check::<TableResult>();
}

#[test]
fn result_equals_direct_computation() {
    let engine = TableEngine::new().unwrap();
    let lut = Arc::new(test_lut());
    let mut fast = request(&lut, 64, 0.7);
    fast.params.mode = PreintegrationMode::Fast;
    let mut weighted = request(&lut, 96, 0.3);
    weighted.params.gradient_weighting = Some(GradientWeighting {
        min_weight: 0.2,
        full_at: 10.0,
    });
    for req in [request(&lut, 128, 0.5), fast, weighted] {
        let direct = preintegrate_linear(&req.tf, &req.iso, &req.params, &Progress::new()).unwrap();
        let id = engine.request(req);
        let r = wait(&engine);
        assert_eq!(r.id, id);
        assert!(!r.from_cache);
        assert!(r.compute_ms >= 0.0);
        same_bits(&r.table.unwrap(), &direct);
    }
    assert!(engine.poll().is_none(), "each result is returned once");
    let s = engine.stats();
    assert_eq!((s.requests, s.computed, s.cache_hits), (3, 3, 0));
    assert_accounted(s);
}

#[test]
fn rapid_requests_coalesce_to_the_last() {
    let engine = TableEngine::new().unwrap();
    let lut = Arc::new(test_lut());
    let steps: Vec<f64> = (0..20).map(|k| 0.1 + 0.01 * f64::from(k)).collect();
    let ids: Vec<_> = steps
        .iter()
        .map(|&step| engine.request(request(&lut, 512, step)))
        .collect();
    let last = *ids.last().unwrap();
    assert!(ids.windows(2).all(|w| w[0] < w[1]), "ids increase");
    assert_eq!(engine.newest(), Some(last));

    let r = wait(&engine);
    assert_eq!(r.id, last, "only the newest request is answered");
    let req = request(&lut, 512, steps[19]);
    same_bits(
        &r.table.unwrap(),
        &preintegrate_linear(&req.tf, &req.iso, &req.params, &Progress::new()).unwrap(),
    );
    // Stale computations still finishing never produce a result.
    wait_idle(&engine);
    assert!(engine.poll().is_none());

    let s = engine.stats();
    assert_eq!(s.requests, 20);
    assert!(
        s.computed + s.cancelled < 20,
        "every request was computed: {s:?}"
    );
    assert!(s.coalesced > 0, "{s:?}");
    assert!(s.computed >= 1);
    assert_accounted(s);
}

#[test]
fn repeating_a_request_hits_the_cache() {
    let engine = TableEngine::new().unwrap();
    let lut = Arc::new(test_lut());
    engine.request(request(&lut, 128, 0.5));
    let first = wait(&engine);
    engine.request(request(&lut, 128, 0.25));
    let second = wait(&engine);
    assert!(!first.from_cache && !second.from_cache);

    // Equal inputs in fresh allocations: answered before `request` returns, same Arc.
    let fresh = TableRequest {
        tf: Arc::new(LinearTf::from_lut(&test_lut())),
        ..request(&lut, 128, 0.5)
    };
    let id = engine.request(fresh);
    assert!(!engine.is_busy());
    let hit = engine.poll().expect("a cache hit is ready at once");
    assert_eq!(hit.id, id);
    assert!(hit.from_cache);
    assert_eq!(hit.compute_ms, 0.0);
    assert!(Arc::ptr_eq(
        hit.table.as_ref().unwrap(),
        first.table.as_ref().unwrap()
    ));
    assert!(engine.poll().is_none());
    assert!(
        engine.wait(Duration::from_millis(1)).is_none(),
        "nothing more to come"
    );

    let s = engine.stats();
    assert_eq!((s.computed, s.cache_hits), (2, 1));
    assert_accounted(s);
}

#[test]
fn every_input_is_in_the_cache_key() {
    let engine = TableEngine::new().unwrap();
    let lut = Arc::new(test_lut());
    let base = request(&lut, 64, 0.5);
    engine.request(base.clone());
    assert!(!wait(&engine).from_cache);

    let mut one_bit = (*lut).clone();
    one_bit.rgba[100][3] = f32::from_bits(one_bit.rgba[100][3].to_bits() ^ 1);
    let mut range = (*lut).clone();
    range.range[1] = 100.5;
    let mut iso_off = iso();
    iso_off[0].enabled = false;
    let mut iso_colour = iso();
    iso_colour[0].back[1] = 0.5;

    let mut variants: Vec<TableRequest> = Vec::new();
    let with = |f: &dyn Fn(&mut TableRequest)| {
        let mut r = base.clone();
        f(&mut r);
        r
    };
    variants.push(with(&|r| r.tf = Arc::new(LinearTf::from_lut(&one_bit))));
    variants.push(with(&|r| r.tf = Arc::new(LinearTf::from_lut(&range))));
    variants.push(with(&|r| r.iso = iso_off.clone().into()));
    variants.push(with(&|r| r.iso = iso_colour.clone().into()));
    variants.push(with(&|r| r.iso = Vec::new().into()));
    variants.push(with(&|r| r.params.size = 65));
    variants.push(with(&|r| r.params.range = [0.0, 99.0]));
    variants.push(with(&|r| {
        r.params.step_len_world = f64::from_bits(0.5f64.to_bits() + 1);
    }));
    variants.push(with(&|r| r.params.opacity_unit_distance = 2.0));
    variants.push(with(&|r| r.params.mode = PreintegrationMode::Fast));
    variants.push(with(&|r| {
        r.params.mode = PreintegrationMode::Fast;
        r.params.clamp_fast = true;
    }));
    variants.push(with(&|r| {
        r.params.gradient_weighting = Some(GradientWeighting {
            min_weight: 0.0,
            full_at: 1.0,
        });
    }));
    variants.push(with(&|r| {
        r.params.gradient_weighting = Some(GradientWeighting {
            min_weight: 0.0,
            full_at: 2.0,
        });
    }));
    let count = variants.len() as u64;
    for v in variants {
        let direct = preintegrate_linear(&v.tf, &v.iso, &v.params, &Progress::new()).unwrap();
        let id = engine.request(v);
        let r = wait(&engine);
        assert_eq!(r.id, id);
        assert!(!r.from_cache, "request {id:?} hit the cache");
        same_bits(&r.table.unwrap(), &direct);
    }
    // The cache holds 8 tables: the base request was evicted by the 13 variants, the last one
    // is still there.
    engine.request(base);
    assert!(!wait(&engine).from_cache);
    let s = engine.stats();
    assert_eq!((s.computed, s.cache_hits), (count + 2, 0));
}

#[test]
fn lru_keeps_the_recently_used() {
    let engine = TableEngine::with_cache(2, usize::MAX).unwrap();
    let lut = Arc::new(test_lut());
    let a = request(&lut, 32, 0.1);
    let b = request(&lut, 32, 0.2);
    let c = request(&lut, 32, 0.3);
    for r in [&a, &b, &a, &c, &a, &b] {
        engine.request(r.clone());
        wait(&engine);
    }
    // a b (miss miss), a (hit), c (miss, evicts b), a (hit), b (miss, evicts c).
    let s = engine.stats();
    assert_eq!((s.computed, s.cache_hits), (4, 2));

    let no_cache = TableEngine::with_cache(0, usize::MAX).unwrap();
    for _ in 0..2 {
        no_cache.request(a.clone());
        assert!(!wait(&no_cache).from_cache);
    }
    // A byte limit below one table keeps nothing.
    let small = TableEngine::with_cache(8, 32 * 32 * 16 - 1).unwrap();
    for _ in 0..2 {
        small.request(a.clone());
        assert!(!wait(&small).from_cache);
    }
}

#[test]
fn request_does_not_wait_for_a_big_computation() {
    let engine = TableEngine::new().unwrap();
    let lut = Arc::new(test_lut());
    engine.request(request(&lut, 2048, 0.5));
    wait_running(&engine);

    let start = Instant::now();
    let mut fast = request(&lut, 2048, 0.25);
    fast.params.mode = PreintegrationMode::Fast;
    let id = engine.request(fast);
    let request_ms = start.elapsed().as_secs_f64() * 1e3;
    assert!(engine.is_busy());
    assert!(
        engine.poll().is_none(),
        "request returned only after a table was ready"
    );

    let r = wait(&engine);
    assert_eq!(r.id, id);
    assert!(!r.from_cache);
    assert!(
        request_ms < r.compute_ms,
        "request took {request_ms} ms, the table {} ms",
        r.compute_ms
    );
    wait_idle(&engine);
    let s = engine.stats();
    // The first computation was either cancelled or finished and was discarded.
    assert_eq!(s.cancelled + s.discarded, 1, "{s:?}");
    assert_accounted(s);
}

#[test]
fn an_identical_request_joins_the_running_computation() {
    let engine = TableEngine::new().unwrap();
    let lut = Arc::new(test_lut());
    engine.request(request(&lut, 512, 0.5));
    let id = engine.request(TableRequest {
        tf: Arc::new(LinearTf::from_lut(&test_lut())),
        ..request(&lut, 512, 0.5)
    });
    let r = wait(&engine);
    assert_eq!(r.id, id);
    assert!(r.table.is_ok());
    wait_idle(&engine);
    let s = engine.stats();
    // Joined while running, or replaced while still pending: computed once either way.
    assert_eq!((s.computed, s.cancelled, s.discarded), (1, 0, 0), "{s:?}");
    assert_eq!(s.joined + s.coalesced, 1);
    assert_accounted(s);
}

#[test]
fn returning_to_a_cancelled_computation_still_answers() {
    let engine = TableEngine::new().unwrap();
    let lut = Arc::new(test_lut());
    let small = request(&lut, 32, 0.5);
    engine.request(small.clone());
    wait(&engine);

    let big = request(&lut, 1024, 0.5);
    engine.request(big.clone());
    wait_running(&engine);
    engine.request(small); // a cache hit: cancels the big computation
    assert!(engine.poll().unwrap().from_cache);
    let id = engine.request(big.clone()); // must not join the cancelled computation
    let r = wait(&engine);
    assert_eq!(r.id, id);
    same_bits(
        &r.table.unwrap(),
        &preintegrate_linear(&big.tf, &big.iso, &big.params, &Progress::new()).unwrap(),
    );
    wait_idle(&engine);
    assert_accounted(engine.stats());
}

#[test]
fn drop_while_busy_joins_the_worker() {
    let lut = Arc::new(test_lut());
    let engine = TableEngine::new().unwrap();
    engine.request(request(&lut, 2048, 0.5));
    wait_running(&engine);
    engine.request(request(&lut, 2048, 0.4)); // pending, never started
    assert!(engine.is_busy());
    drop(engine);

    // Dropping an idle engine, and one that never got a request.
    let engine = TableEngine::new().unwrap();
    engine.request(request(&lut, 16, 0.5));
    wait(&engine);
    drop(engine);
    drop(TableEngine::new().unwrap());
}

#[test]
fn used_from_several_threads() {
    let engine = Arc::new(TableEngine::new().unwrap());
    let lut = Arc::new(test_lut());
    std::thread::scope(|scope| {
        for t in 0..4 {
            let engine = Arc::clone(&engine);
            let lut = Arc::clone(&lut);
            scope.spawn(move || {
                for k in 0..10 {
                    engine.request(request(&lut, 64, 0.1 + 0.01 * f64::from(t * 10 + k)));
                    let _ = engine.poll();
                }
            });
        }
    });
    let newest = engine.newest().unwrap();
    // The newest result may have been taken by a thread's poll; ask again to get one.
    let last = request(&lut, 64, 1.0);
    let id = engine.request(last);
    assert!(id > newest);
    assert_eq!(wait(&engine).id, id);
    wait_idle(&engine);
    assert_accounted(engine.stats());
}

#[test]
fn errors_are_results() {
    let engine = TableEngine::new().unwrap();
    let lut = Arc::new(test_lut());
    let cases: [(TableRequest, PreintError); 4] = [
        (request(&lut, 1, 0.5), PreintError::Size(1)),
        (request(&lut, 4097, 0.5), PreintError::Size(4097)),
        (
            TableRequest {
                params: PreintParams::new(64, [5.0, 5.0], 0.5),
                ..request(&lut, 64, 0.5)
            },
            PreintError::Range(5.0, 5.0),
        ),
        (
            TableRequest {
                tf: Arc::new(LinearTf::from_lut(&Lut1d {
                    range: [0.0, 1.0],
                    rgba: Vec::new(),
                })),
                ..request(&lut, 64, 0.5)
            },
            PreintError::EmptyTf,
        ),
    ];
    for (req, expected) in cases {
        // Twice: errors are not cached.
        for _ in 0..2 {
            let id = engine.request(req.clone());
            let r = wait(&engine);
            assert_eq!(r.id, id);
            assert!(!r.from_cache);
            assert_eq!(r.table.unwrap_err(), expected);
        }
    }
    let bad_step = engine.request(request(&lut, 64, f64::NAN));
    let r = wait(&engine);
    assert_eq!(r.id, bad_step);
    assert!(matches!(
        r.table,
        Err(PreintError::Length {
            what: "step length",
            ..
        })
    ));
    // The worker survives errors.
    engine.request(request(&lut, 64, 0.5));
    assert!(wait(&engine).table.is_ok());
    let s = engine.stats();
    assert_eq!((s.computed, s.cache_hits), (10, 0));
}

#[test]
fn wait_returns_at_once_when_nothing_is_coming() {
    let engine = TableEngine::new().unwrap();
    let start = Instant::now();
    assert!(engine.wait(PATIENCE).is_none());
    assert!(engine.poll().is_none());
    assert!(!engine.is_busy());
    assert_eq!(engine.progress(), None);
    assert_eq!(engine.newest(), None);
    assert!(start.elapsed() < PATIENCE / 2);
    assert_eq!(engine.stats(), EngineStats::default());
}
