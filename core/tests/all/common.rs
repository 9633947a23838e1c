//! Helpers of the OME-Zarr tests: a static file server on 127.0.0.1 and an OME-Zarr v0.5
//! writer (through `zarrs`, chunk by chunk from a formula, so no volume is held in memory).

#![allow(clippy::unwrap_used, reason = "test helpers: a panic is a failure")]

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use voltf_core::{Volume, VoxelData};

/// A static file server for `root` on 127.0.0.1 (404 for what is not there), counting the
/// requests it answers.
pub struct Server {
    pub url: String,
    pub requests: Arc<AtomicUsize>,
}

pub fn serve(root: PathBuf) -> Server {
    let server = tiny_http::Server::http("127.0.0.1:0").unwrap();
    let port = server.server_addr().to_ip().unwrap().port();
    let requests = Arc::new(AtomicUsize::new(0));
    let counter = requests.clone();
    let serve_files = move || {
        for request in server.incoming_requests() {
            counter.fetch_add(1, Ordering::SeqCst);
            let path = request.url().split('?').next().unwrap_or("").to_owned();
            let file = root.join(path.trim_start_matches('/'));
            let response = match std::fs::read(&file) {
                Ok(bytes) if file.is_file() => tiny_http::Response::from_data(bytes),
                _ => tiny_http::Response::from_data(Vec::new()).with_status_code(404),
            };
            let _ = request.respond(response);
        }
    };
    std::thread::Builder::new()
        .name("zarr-http-server".into())
        .spawn(serve_files)
        .unwrap();
    Server {
        url: format!("http://127.0.0.1:{port}"),
        requests,
    }
}

/// The volume `value` describes, in memory.
pub fn in_memory(
    dims: [u64; 3],
    spacing: [f64; 3],
    value: impl Fn(u64, u64, u64) -> u16,
) -> Volume {
    let mut data = Vec::with_capacity(dims.iter().product::<u64>() as usize);
    for z in 0..dims[2] {
        for y in 0..dims[1] {
            for x in 0..dims[0] {
                data.push(value(x, y, z));
            }
        }
    }
    Volume::new(
        "reference",
        dims.map(|d| d as usize),
        spacing,
        VoxelData::U16(data),
    )
    .unwrap()
}

/// Writes an OME-Zarr v0.5 image with one u16 dataset `0` of `dims` (x, y, z) in chunks of
/// `chunk` (x, y, z), voxel (x, y, z) = `value(x, y, z)`, spacing `spacing`; chunks are written
/// in parallel, each computed on its own.
pub fn write_ome_zarr_u16(
    root: &Path,
    dims: [u64; 3],
    chunk: [u64; 3],
    spacing: [f64; 3],
    value: impl Fn(u64, u64, u64) -> u16 + Sync,
) {
    write_ome_zarr_u16_sharded(root, dims, chunk, None, spacing, value);
}

/// As [`write_ome_zarr_u16`], the chunks optionally shards of `subchunk` (x, y, z) inner
/// chunks (Zarr v3 `sharding_indexed`).
pub fn write_ome_zarr_u16_sharded(
    root: &Path,
    dims: [u64; 3],
    chunk: [u64; 3],
    subchunk: Option<[u64; 3]>,
    spacing: [f64; 3],
    value: impl Fn(u64, u64, u64) -> u16 + Sync,
) {
    use rayon::prelude::*;
    use zarrs::array::{ArrayBuilder, data_type};
    std::fs::create_dir_all(root).unwrap();
    let group = serde_json::json!({
        "zarr_format": 3,
        "node_type": "group",
        "attributes": {"ome": {"version": "0.5", "multiscales": [{
            "axes": [
                {"name": "z", "type": "space"},
                {"name": "y", "type": "space"},
                {"name": "x", "type": "space"}
            ],
            "datasets": [{"path": "0", "coordinateTransformations": [
                {"type": "scale", "scale": [spacing[2], spacing[1], spacing[0]]}
            ]}]
        }]}}
    });
    std::fs::write(root.join("zarr.json"), group.to_string()).unwrap();
    let store = Arc::new(zarrs::filesystem::FilesystemStore::new(root).unwrap());
    let array = ArrayBuilder::new(
        vec![dims[2], dims[1], dims[0]],
        vec![chunk[2], chunk[1], chunk[0]],
        data_type::uint16(),
        0u16,
    )
    .subchunk_shape(subchunk.map(|s| vec![s[2], s[1], s[0]]))
    .build(store, "/0")
    .unwrap();
    array.store_metadata().unwrap();
    let grid: [u64; 3] = std::array::from_fn(|a| dims[a].div_ceil(chunk[a]));
    let chunks: Vec<[u64; 3]> = (0..grid[2])
        .flat_map(|k| (0..grid[1]).flat_map(move |j| (0..grid[0]).map(move |i| [i, j, k])))
        .collect();
    chunks.par_iter().for_each(|&[i, j, k]| {
        let mut data = Vec::with_capacity((chunk[0] * chunk[1] * chunk[2]) as usize);
        for z in k * chunk[2]..(k + 1) * chunk[2] {
            for y in j * chunk[1]..(j + 1) * chunk[1] {
                for x in i * chunk[0]..(i + 1) * chunk[0] {
                    let inside = x < dims[0] && y < dims[1] && z < dims[2];
                    data.push(if inside { value(x, y, z) } else { 0 });
                }
            }
        }
        array.store_chunk(&[k, j, i], data).unwrap();
    });
}

/// Copies the folder `from` to `to`, recursively.
pub fn copy_folder(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_folder(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), target).unwrap();
        }
    }
}
