//! VTK XML image data (`.vti`): one piece, the point scalars (the `Scalars` the `PointData`
//! names, else its first one-component array) in `ascii`, inline `binary` (base64) or
//! `appended` (raw or base64) form, uncompressed or with `vtkZLibDataCompressor` blocks;
//! `UInt32` or `UInt64` headers, either byte order. `Spacing`, `Origin` and `Direction` give
//! the placement (no patient frame: VTK's world is not anatomical).

use std::io::Read;
use std::path::Path;

use base64::Engine as _;

use super::xml_type;
use crate::io::decode::{Backing, DataSpec, Endian, read_voxels};
use crate::io::paths::file_name;
use crate::io::text::read_text_voxels;
use crate::{Limits, LoadError, Orientation, Problem, Progress, Volume};

/// Reads a `.vti` file.
pub fn read(path: &Path, limits: &Limits, progress: &Progress) -> Result<Volume, LoadError> {
    let err = |problem| LoadError::new(path, problem);
    let header = |message: String| LoadError::header(path, message);
    progress.check().map_err(|c| err(c.into()))?;
    let bytes = std::fs::read(path).map_err(|e| err(Problem::Io(e)))?;
    // Appended raw data is binary after `<AppendedData`: the XML is what comes before it.
    let appended_at = find(&bytes, b"<AppendedData");
    let xml_bytes = &bytes[..appended_at.unwrap_or(bytes.len())];
    let Ok(xml_text) = std::str::from_utf8(xml_bytes) else {
        return Err(header("the XML is not UTF-8".into()));
    };
    let xml = if appended_at.is_some() {
        format!("{xml_text}</VTKFile>")
    } else {
        xml_text.to_owned()
    };
    let doc = roxmltree::Document::parse(&xml).map_err(|e| header(format!("bad XML: {e}")))?;
    let root = doc.root_element();
    if root.tag_name().name() != "VTKFile" || root.attribute("type") != Some("ImageData") {
        return Err(header("not a VTKFile of type ImageData".into()));
    }
    let endian = match root.attribute("byte_order").unwrap_or("LittleEndian") {
        "LittleEndian" => Endian::Little,
        "BigEndian" => Endian::Big,
        other => return Err(header(format!("byte_order {other:?}"))),
    };
    let header_bytes = match root.attribute("header_type").unwrap_or("UInt32") {
        "UInt32" => 4,
        "UInt64" => 8,
        other => return Err(header(format!("header_type {other:?}"))),
    };
    let zlib = match root.attribute("compressor") {
        None | Some("") => false,
        Some("vtkZLibDataCompressor") => true,
        Some(other) => {
            return Err(err(Problem::Unsupported(format!(
                "VTK compressor {other} (voltf reads vtkZLibDataCompressor)"
            ))));
        }
    };
    let image = child(root, "ImageData").ok_or_else(|| header("no ImageData element".into()))?;
    let extent = numbers::<i64>(image.attribute("WholeExtent").unwrap_or(""), 6)
        .ok_or_else(|| header("WholeExtent needs six integers".into()))?;
    let dims: Vec<u64> = (0..3)
        .map(|a| u64::try_from(extent[2 * a + 1] - extent[2 * a] + 1).unwrap_or(0))
        .collect();
    let count = limits.check_dims(&dims).map_err(err)?;
    let spacing =
        optional_numbers::<f64>(image, "Spacing", 3, [1.0; 3].to_vec()).map_err(header)?;
    let origin = optional_numbers::<f64>(image, "Origin", 3, vec![0.0; 3]).map_err(header)?;
    let direction = optional_numbers::<f64>(
        image,
        "Direction",
        9,
        vec![1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
    )
    .map_err(header)?;
    let pieces: Vec<_> = image
        .children()
        .filter(|n| n.has_tag_name("Piece"))
        .collect();
    let [piece] = pieces.as_slice() else {
        return Err(err(Problem::Unsupported(format!(
            "VTK image data in {} pieces (voltf reads one)",
            pieces.len()
        ))));
    };
    let array =
        scalars(*piece).ok_or_else(|| header("no one-component point data array".into()))?;
    let ty_name = array.attribute("type").unwrap_or("");
    let ty = xml_type(ty_name)
        .ok_or_else(|| err(Problem::Unsupported(format!("VTK data type {ty_name:?}"))))?;
    let spec = DataSpec { count, ty, endian };
    spec.check_memory().map_err(err)?;
    let layout = Layout {
        header_bytes,
        endian,
        zlib,
    };
    let data = match array.attribute("format").unwrap_or("ascii") {
        "ascii" => {
            let text = array.text().unwrap_or("");
            read_text_voxels(path, text.as_bytes(), text.len() as u64, &spec, progress)?
        }
        "binary" => {
            let block = base64_block(array.text().unwrap_or(""), &layout).map_err(header)?;
            block.read(path, &spec, progress)?
        }
        "appended" => {
            let Some(at) = appended_at else {
                return Err(header("format=\"appended\" without AppendedData".into()));
            };
            let offset: usize = array
                .attribute("offset")
                .and_then(|o| o.trim().parse().ok())
                .ok_or_else(|| header("appended DataArray without an offset".into()))?;
            let block = appended_block(&bytes[at..], offset, &layout).map_err(header)?;
            block.read(path, &spec, progress)?
        }
        other => return Err(header(format!("DataArray format {other:?}"))),
    };
    let d = |row: usize, col: usize| direction[3 * row + col];
    let orientation = Orientation {
        origin: [origin[0], origin[1], origin[2]],
        directions: [0, 1, 2].map(|axis| [d(0, axis), d(1, axis), d(2, axis)]),
        frame: None,
    };
    let dims = [dims[0] as usize, dims[1] as usize, dims[2] as usize];
    Volume::new(
        file_name(path),
        dims,
        [spacing[0], spacing[1], spacing[2]],
        data,
    )
    .map(|v| v.with_orientation(orientation))
    .map_err(|e| header(e.to_string()))
}

/// The first child element named `name`.
fn child<'a, 'i>(node: roxmltree::Node<'a, 'i>, name: &str) -> Option<roxmltree::Node<'a, 'i>> {
    node.children().find(|n| n.has_tag_name(name))
}

/// The point scalars of a piece.
fn scalars<'a, 'i>(piece: roxmltree::Node<'a, 'i>) -> Option<roxmltree::Node<'a, 'i>> {
    let point_data = child(piece, "PointData")?;
    let arrays = || {
        point_data
            .children()
            .filter(|n| n.has_tag_name("DataArray"))
    };
    let one_component =
        |n: &roxmltree::Node| n.attribute("NumberOfComponents").unwrap_or("1").trim() == "1";
    if let Some(name) = point_data.attribute("Scalars")
        && let Some(named) = arrays().find(|n| n.attribute("Name") == Some(name))
    {
        return one_component(&named).then_some(named);
    }
    arrays().find(one_component)
}

/// Exactly `n` whitespace-separated numbers.
fn numbers<T: std::str::FromStr>(text: &str, n: usize) -> Option<Vec<T>> {
    let values: Vec<T> = text
        .split_whitespace()
        .map(str::parse)
        .collect::<Result<_, _>>()
        .ok()?;
    (values.len() == n).then_some(values)
}

/// An attribute of `n` numbers, `default` when absent.
fn optional_numbers<T: std::str::FromStr>(
    node: roxmltree::Node,
    name: &str,
    n: usize,
    default: Vec<T>,
) -> Result<Vec<T>, String> {
    match node.attribute(name) {
        None => Ok(default),
        Some(text) => numbers(text, n).ok_or_else(|| format!("{name} needs {n} numbers")),
    }
}

fn find(haystack: &[u8], needle: &[u8]) -> Option<usize> {
    haystack.windows(needle.len()).position(|w| w == needle)
}

/// How a binary block is framed.
struct Layout {
    header_bytes: usize,
    endian: Endian,
    zlib: bool,
}

impl Layout {
    fn header_value(&self, bytes: &[u8]) -> u64 {
        let mut b = [0u8; 8];
        let h = self.header_bytes;
        match self.endian {
            Endian::Little => {
                b[..h].copy_from_slice(&bytes[..h]);
                u64::from_le_bytes(b)
            }
            Endian::Big => {
                b[8 - h..].copy_from_slice(&bytes[..h]);
                u64::from_be_bytes(b)
            }
        }
    }

    /// The header words at the start of `bytes`: `[N]` uncompressed, `[blocks, block size,
    /// last size, compressed sizes…]` with zlib. Checked against the bytes there are.
    fn header(&self, bytes: &[u8]) -> Result<Vec<u64>, String> {
        let h = self.header_bytes;
        let word = |k: usize| {
            bytes
                .get(k * h..(k + 1) * h)
                .map(|b| self.header_value(b))
                .ok_or_else(|| "the data ends inside its block header".to_owned())
        };
        if !self.zlib {
            return Ok(vec![word(0)?]);
        }
        let blocks = word(0)?;
        if blocks > (bytes.len() / h) as u64 {
            return Err(format!("{blocks} compressed blocks cannot fit in the file"));
        }
        (0..3 + blocks as usize).map(word).collect()
    }

    /// Bytes of the header that `words` came from.
    fn header_len(&self, words: &[u64]) -> usize {
        words.len() * self.header_bytes
    }
}

/// The bytes of one array: the framing header's words and the data after it.
struct Block<'a> {
    words: Vec<u64>,
    /// Borrowed from the file for raw appended data, decoded for base64.
    data: std::borrow::Cow<'a, [u8]>,
    zlib: bool,
}

impl Block<'_> {
    fn read(
        &self,
        path: &Path,
        spec: &DataSpec,
        progress: &Progress,
    ) -> Result<crate::VoxelData, LoadError> {
        let header = |message: String| LoadError::header(path, message);
        let expected = spec
            .byte_len()
            .ok_or_else(|| header("voxel data size overflows".into()))?;
        if !self.zlib {
            let n = self.words[0];
            if n != expected {
                return Err(LoadError::new(
                    path,
                    if n < expected {
                        Problem::Truncated { expected, found: n }
                    } else {
                        Problem::SizeMismatch { expected, found: n }
                    },
                ));
            }
            let Some(data) = self.data.get(..n as usize) else {
                return Err(LoadError::new(
                    path,
                    Problem::Truncated {
                        expected,
                        found: self.data.len() as u64,
                    },
                ));
            };
            let backing = Backing::Raw { available: n };
            return read_voxels(path, data, spec, backing, progress);
        }
        let (blocks, block_size, last) = (self.words[0], self.words[1], self.words[2]);
        let last = if last == 0 { block_size } else { last };
        let total = match blocks {
            0 => 0,
            b => (b - 1).saturating_mul(block_size).saturating_add(last),
        };
        if total != expected {
            return Err(header(format!(
                "the compressed blocks hold {total} bytes, the extent needs {expected}"
            )));
        }
        let sizes = &self.words[3..];
        let compressed = sizes.iter().fold(0_u64, |s, &c| s.saturating_add(c));
        if compressed > self.data.len() as u64 {
            return Err(LoadError::new(
                path,
                Problem::Truncated {
                    expected: compressed,
                    found: self.data.len() as u64,
                },
            ));
        }
        // One zlib stream per block, read one after another.
        let mut start = 0;
        let mut chain: Box<dyn Read + '_> = Box::new(std::io::empty());
        for &size in sizes {
            let block = &self.data[start..start + size as usize];
            start += size as usize;
            chain = Box::new(chain.chain(flate2::read::ZlibDecoder::new(block)));
        }
        read_voxels(
            path,
            chain,
            spec,
            Backing::Compressed { compressed },
            progress,
        )
    }
}

/// A block inside `<AppendedData>` (from the element's start) at `offset`: raw bytes after
/// `_`, or base64 text whose characters `offset` counts.
fn appended_block<'a>(
    bytes: &'a [u8],
    offset: usize,
    layout: &Layout,
) -> Result<Block<'a>, String> {
    let open_end = find(bytes, b">").ok_or("AppendedData is not closed")?;
    let open = String::from_utf8_lossy(&bytes[..open_end]);
    let base64 = open.contains("encoding=\"base64\"");
    let underscore = bytes[open_end..]
        .iter()
        .position(|&b| b == b'_')
        .ok_or("AppendedData without its `_` marker")?;
    let data_start = open_end + underscore + 1;
    let data = bytes
        .get(data_start.saturating_add(offset)..)
        .ok_or("an appended offset past the end of the file")?;
    if base64 {
        let end = data.iter().position(|&b| b == b'<').unwrap_or(data.len());
        let text = std::str::from_utf8(&data[..end]).map_err(|_| "base64 data is not text")?;
        return base64_block(text, layout);
    }
    let words = layout.header(data)?;
    let skip = layout.header_len(&words);
    Ok(Block {
        words,
        data: std::borrow::Cow::Borrowed(&data[skip..]),
        zlib: layout.zlib,
    })
}

/// A base64 block: VTK encodes the header and the data separately, so the header is decoded
/// from its own characters (padding included) before the data's.
fn base64_block(text: &str, layout: &Layout) -> Result<Block<'static>, String> {
    let chars: Vec<u8> = text.bytes().filter(|b| !b.is_ascii_whitespace()).collect();
    let engine = base64::engine::general_purpose::STANDARD;
    let decode = |c: &[u8]| {
        engine
            .decode(c)
            .map_err(|e| format!("bad base64 data: {e}"))
    };
    let encoded_len = |bytes: usize| bytes.div_ceil(3) * 4;
    // The first header word tells how long the header is.
    let first = encoded_len(layout.header_bytes);
    let head = chars
        .get(..first)
        .ok_or("the data ends inside its block header")?;
    let head_bytes = decode(head)?;
    let words_needed = if layout.zlib {
        let blocks = layout.header_value(&head_bytes);
        if blocks > chars.len() as u64 {
            return Err(format!("{blocks} compressed blocks cannot fit in the file"));
        }
        3 + blocks as usize
    } else {
        1
    };
    let header_len = words_needed * layout.header_bytes;
    let header_chars = encoded_len(header_len);
    let separate = header_len.is_multiple_of(3) || chars.get(header_chars - 1) == Some(&b'=');
    let (header, data) = if separate {
        let header_text = chars
            .get(..header_chars)
            .ok_or("the data ends inside its block header")?;
        (decode(header_text)?, decode(&chars[header_chars..])?)
    } else {
        // Header and data in one base64 stream.
        let mut all = decode(&chars)?;
        if all.len() < header_len {
            return Err("the data ends inside its block header".into());
        }
        let data = all.split_off(header_len);
        (all, data)
    };
    let words = layout.header(&header)?;
    Ok(Block {
        words,
        data: std::borrow::Cow::Owned(data),
        zlib: layout.zlib,
    })
}

#[cfg(test)]
mod tests {
    use super::numbers;

    #[test]
    fn numbers_need_the_count() {
        assert_eq!(
            numbers::<i64>("0 9 0 7 0 5", 6),
            Some(vec![0, 9, 0, 7, 0, 5])
        );
        assert_eq!(numbers::<i64>("0 9 0 7 0", 6), None);
        assert_eq!(numbers::<f64>("1 x 2", 3), None);
    }
}
