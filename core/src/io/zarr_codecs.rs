//! Zarr decompression bounded by what the chunk promises: a chunk never decodes past the byte
//! size its array metadata gives it (the codec's decoded representation), in every path that
//! decodes through `zarrs` — whole reads, boxes, bricks, the streamed pass, the inner chunks of
//! a shard.
//!
//! `zarrs`' own gzip, zlib and zstd decoders read to the end of the stream (or allocate what a
//! zstd frame header claims), so a 1 MB chunk that inflates to 1 GiB is inflated whole before
//! the size check, and a frame header claiming 2⁴⁰ bytes aborts the process on the allocation.
//! No crate offers a limit, so each of those codecs is wrapped here, registered once with
//! `zarrs`' runtime codec registry (which takes precedence over its built-in codecs): the wrapper
//! answers every question as the built-in codec does, and decodes with a limit — gzip and zlib
//! stream into a buffer that stops one byte past it; zstd and Blosc check the size their headers
//! claim first (zstd streams with the limit when no bound is stated). Checksums and shuffles
//! cannot grow their input and are left as they are. Arrays are opened by [`open_array`], which
//! makes every codec through the registry.

use std::borrow::Cow;
use std::io::Read as _;
use std::sync::{Arc, Once};

use zarrs::array::codec::api::{
    ArrayBytesRaw, BytesRepresentation, BytesToBytesCodecTraits, Codec, CodecError,
    CodecMetadataOptions, CodecOptions, CodecRuntimePluginV2, CodecRuntimePluginV3, CodecTraits,
    CodecTraitsV2, CodecTraitsV3, PartialDecoderCapability, PartialEncoderCapability,
    RecommendedConcurrency, register_codec_v2, register_codec_v3,
};
use zarrs::array::codec::{BloscCodec, GzipCodec, ZlibCodec, ZstdCodec};
use zarrs::metadata::Configuration;
use zarrs::plugin::{ExtensionAliases, ExtensionName, PluginCreateError, ZarrVersion};
use zarrs::plugin::{ZarrVersion2, ZarrVersion3};

/// The compressors that are wrapped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Gzip,
    Zlib,
    Zstd,
    Blosc,
}

/// A built-in bytes-to-bytes codec whose decoding is bounded.
#[derive(Debug)]
struct Bounded {
    inner: Arc<dyn BytesToBytesCodecTraits>,
    kind: Kind,
}

/// Opens the array at `path` of `store` with every codec made through the registry, so bounded:
/// `zarrs` builds a Zarr v2 array's Blosc compressor directly, so v2 metadata is converted to
/// v3 (as `zarrs` does internally, chunk keys and all) and the array made from that.
pub fn open_array(
    store: &Arc<dyn zarrs::storage::ReadableStorageTraits>,
    path: &str,
) -> Result<zarrs::array::Array<dyn zarrs::storage::ReadableStorageTraits>, String> {
    register();
    let array = zarrs::array::Array::open(Arc::clone(store), path).map_err(|e| e.to_string())?;
    let zarrs::array::ArrayMetadata::V2(v2) = array.metadata() else {
        return Ok(array);
    };
    let v3 = zarrs::convert::array_metadata_v2_to_v3(v2).map_err(|e| e.to_string())?;
    zarrs::array::Array::new_with_metadata(
        Arc::clone(store),
        path,
        zarrs::array::ArrayMetadata::V3(v3),
    )
    .map_err(|e| e.to_string())
}

/// Registers the bounded codecs, once per process (before the first array is opened).
pub fn register() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        register_kind::<GzipCodec>(Kind::Gzip);
        register_kind::<ZlibCodec>(Kind::Zlib);
        register_kind::<ZstdCodec>(Kind::Zstd);
        register_kind::<BloscCodec>(Kind::Blosc);
    });
}

/// Registers `T` wrapped as `kind` for Zarr V2 and V3 names alike. The registry's handles are
/// dropped: the wrappers stay for the process.
fn register_kind<T>(kind: Kind)
where
    T: ExtensionAliases<ZarrVersion2>
        + ExtensionAliases<ZarrVersion3>
        + CodecTraitsV2
        + CodecTraitsV3
        + 'static,
{
    register_codec_v3(CodecRuntimePluginV3::new(
        <T as ExtensionAliases<ZarrVersion3>>::matches_name,
        move |metadata| wrap(<T as CodecTraitsV3>::create(metadata), kind),
    ));
    register_codec_v2(CodecRuntimePluginV2::new(
        <T as ExtensionAliases<ZarrVersion2>>::matches_name,
        move |metadata| wrap(<T as CodecTraitsV2>::create(metadata), kind),
    ));
}

/// The built-in codec `made`, wrapped.
fn wrap(made: Result<Codec, PluginCreateError>, kind: Kind) -> Result<Codec, PluginCreateError> {
    match made? {
        Codec::BytesToBytes(inner) => Ok(Codec::BytesToBytes(Arc::new(Bounded { inner, kind }))),
        other => Ok(other),
    }
}

/// The error of a chunk that decodes past `limit` bytes.
fn too_large(kind: Kind, claimed: Option<u64>, limit: u64) -> CodecError {
    let claim = claimed.map_or_else(
        || "decompresses to".to_owned(),
        |n| format!("claims {n} bytes,"),
    );
    CodecError::Other(format!(
        "a {kind:?} chunk {claim} more than the {limit} bytes its array metadata allow"
    ))
}

/// Reads `reader` to its end into a buffer, failing once it passes `limit` bytes.
fn read_bounded(reader: impl std::io::Read, kind: Kind, limit: u64) -> Result<Vec<u8>, CodecError> {
    let mut out = Vec::new();
    reader
        .take(limit.saturating_add(1))
        .read_to_end(&mut out)
        .map_err(|e| CodecError::IOError(Arc::new(e)))?;
    if out.len() as u64 > limit {
        return Err(too_large(kind, None, limit));
    }
    Ok(out)
}

/// The uncompressed size a Blosc (1.x) header states: bytes 4..8, little-endian.
fn blosc_nbytes(encoded: &[u8]) -> Option<u64> {
    let bytes: [u8; 4] = encoded.get(4..8)?.try_into().ok()?;
    Some(u64::from(u32::from_le_bytes(bytes)))
}

impl ExtensionName for Bounded {
    fn name(&self, version: ZarrVersion) -> Option<Cow<'static, str>> {
        self.inner.name(version)
    }
}

impl CodecTraits for Bounded {
    fn as_any(&self) -> &dyn std::any::Any {
        self
    }

    fn configuration(
        &self,
        version: ZarrVersion,
        options: &CodecMetadataOptions,
    ) -> Option<Configuration> {
        self.inner.configuration(version, options)
    }

    fn partial_decoder_capability(&self) -> PartialDecoderCapability {
        // Partial reads go through `decode` (the default partial decoder), so they are bounded.
        PartialDecoderCapability {
            partial_read: false,
            partial_decode: false,
        }
    }

    fn partial_encoder_capability(&self) -> PartialEncoderCapability {
        self.inner.partial_encoder_capability()
    }
}

impl BytesToBytesCodecTraits for Bounded {
    fn into_dyn(self: Arc<Self>) -> Arc<dyn BytesToBytesCodecTraits> {
        self
    }

    fn recommended_concurrency(
        &self,
        decoded_representation: &BytesRepresentation,
    ) -> Result<RecommendedConcurrency, CodecError> {
        self.inner.recommended_concurrency(decoded_representation)
    }

    fn encoded_representation(
        &self,
        decoded_representation: &BytesRepresentation,
    ) -> BytesRepresentation {
        self.inner.encoded_representation(decoded_representation)
    }

    fn encode<'a>(
        &self,
        decoded_value: ArrayBytesRaw<'a>,
        options: &CodecOptions,
    ) -> Result<ArrayBytesRaw<'a>, CodecError> {
        self.inner.encode(decoded_value, options)
    }

    fn decode<'a>(
        &self,
        encoded_value: ArrayBytesRaw<'a>,
        decoded_representation: &BytesRepresentation,
        options: &CodecOptions,
    ) -> Result<ArrayBytesRaw<'a>, CodecError> {
        let Some(limit) = decoded_representation.size() else {
            // Variable-length data (which voltf does not read) promises no size.
            return self
                .inner
                .decode(encoded_value, decoded_representation, options);
        };
        let encoded: &[u8] = &encoded_value;
        let decoded = match self.kind {
            Kind::Gzip => read_bounded(flate2::read::GzDecoder::new(encoded), self.kind, limit)?,
            Kind::Zlib => read_bounded(flate2::read::ZlibDecoder::new(encoded), self.kind, limit)?,
            Kind::Zstd => {
                // What `zarrs` allocates for a bulk decode: the frames' stated sizes, or a
                // bound from their block count.
                match zstd::bulk::Decompressor::upper_bound(encoded) {
                    Some(bound) if bound as u64 <= limit => {
                        return self
                            .inner
                            .decode(encoded_value, decoded_representation, options);
                    }
                    _ => {
                        let decoder = zstd::stream::read::Decoder::new(encoded)
                            .map_err(|e| CodecError::IOError(Arc::new(e)))?;
                        read_bounded(decoder, self.kind, limit)?
                    }
                }
            }
            Kind::Blosc => {
                let claimed = blosc_nbytes(encoded);
                if claimed.is_none_or(|n| n > limit) {
                    return Err(too_large(self.kind, claimed, limit));
                }
                return self
                    .inner
                    .decode(encoded_value, decoded_representation, options);
            }
        };
        Ok(Cow::Owned(decoded))
    }
}
