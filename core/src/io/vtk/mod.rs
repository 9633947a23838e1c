//! VTK image data: XML `.vti` ([`vti`]) and legacy `.vtk` `STRUCTURED_POINTS` ([`legacy`]),
//! ParaView's formats for regular grids.
//!
//! Written here rather than through `vtkio` 0.6 (last released 2022): that crate parses a whole
//! file into its own model, with every array copied and sizes taken from the header before the
//! data is seen; image data is a small layout on top of readers voltf already has (roxmltree for
//! XML, flate2 for zlib blocks, its checked voxel decoders), which keeps the input contract
//! (sizes checked against the bytes that back them before allocating).

pub mod legacy;
pub mod vti;

use super::decode::FileType;

/// A VTK XML `type` attribute (`UInt16`, `Float32`, …) as a file sample type.
fn xml_type(name: &str) -> Option<FileType> {
    Some(match name {
        "Int8" => FileType::I8,
        "UInt8" => FileType::U8,
        "Int16" => FileType::I16,
        "UInt16" => FileType::U16,
        "Int32" => FileType::I32,
        "UInt32" => FileType::U32,
        "Int64" => FileType::I64,
        "UInt64" => FileType::U64,
        "Float32" => FileType::F32,
        "Float64" => FileType::F64,
        _ => return None,
    })
}

/// A legacy `SCALARS` data type (`unsigned_short`, `float`, …) as a file sample type.
fn legacy_type(name: &str) -> Option<FileType> {
    Some(match name.to_ascii_lowercase().as_str() {
        "char" | "signed_char" | "vtktypeint8" => FileType::I8,
        "unsigned_char" | "vtktypeuint8" => FileType::U8,
        "short" | "vtktypeint16" => FileType::I16,
        "unsigned_short" | "vtktypeuint16" => FileType::U16,
        "int" | "vtktypeint32" => FileType::I32,
        "unsigned_int" | "vtktypeuint32" => FileType::U32,
        "long" | "vtktypeint64" | "vtkidtype" => FileType::I64,
        "unsigned_long" | "vtktypeuint64" => FileType::U64,
        "float" | "vtktypefloat32" => FileType::F32,
        "double" | "vtktypefloat64" => FileType::F64,
        _ => return None,
    })
}
