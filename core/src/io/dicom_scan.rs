//! A pre-scan of a DICOM file's element headers, Pixel Data and what follows it included (up to
//! trailing zero padding): every defined value length must fit in the bytes left in the file.
//!
//! dicom-object allocates a value's declared length before it reads the value, so a lying
//! length (4 GiB declared in a 1 kB file) would otherwise make it reserve — and touch — 4 GiB
//! before failing. This walk reads only the element headers (tag, VR, length), steps into
//! sequences and items, and skips every other value; written by hand because no DICOM crate
//! exposes a length check of this kind. An explicit VR that is not one of the standard's is
//! refused too (dicom-object would read a length from the bytes after it and allocate that).

use std::io::{BufRead, Seek};
use std::path::Path;

use crate::LoadError;

/// Transfer syntaxes whose data set is not explicit VR little endian.
const IMPLICIT_VR_LE: &str = "1.2.840.10008.1.2";
const EXPLICIT_VR_BE: &str = "1.2.840.10008.1.2.2";
const DEFLATED: &str = "1.2.840.10008.1.2.1.99";

/// Every value representation of the standard (PS3.5 §6.2). An explicit-VR element with any
/// other two bytes is refused here: dicom-object would otherwise guess a length from them and
/// allocate gigabytes before failing.
const KNOWN_VRS: [&[u8; 2]; 34] = [
    b"AE", b"AS", b"AT", b"CS", b"DA", b"DS", b"DT", b"FD", b"FL", b"IS", b"LO", b"LT", b"OB",
    b"OD", b"OF", b"OL", b"OV", b"OW", b"PN", b"SH", b"SL", b"SQ", b"SS", b"ST", b"SV", b"TM",
    b"UC", b"UI", b"UL", b"UN", b"UR", b"US", b"UT", b"UV",
];

/// VRs whose explicit length field is 4 bytes (after 2 reserved bytes).
const LONG_VRS: [&[u8; 2]; 13] = [
    b"OB", b"OD", b"OF", b"OL", b"OV", b"OW", b"SQ", b"SV", b"UC", b"UN", b"UR", b"UT", b"UV",
];

/// Checks that no element before Pixel Data declares more bytes than the file holds.
/// `reader` is positioned at the `DICM` magic; `file_len` is the file's size in bytes.
pub(crate) fn check_declared_lengths(
    path: &Path,
    mut reader: impl BufRead + Seek,
    file_len: u64,
) -> Result<(), LoadError> {
    let mut walk = Walk {
        reader: &mut reader,
        pos: 0,
        file_len,
    };
    let start = walk.reader.stream_position().map_err(|e| io(path, e))?;
    walk.pos = start;
    let mut magic = [0u8; 4];
    if !walk.read(&mut magic).map_err(|e| io(path, e))? {
        return Ok(());
    }
    // The file meta group (0002,xxxx) is always explicit VR little endian.
    let mut transfer_syntax = String::new();
    loop {
        let Some(tag) = walk.peek_group().map_err(|e| io(path, e))? else {
            return Ok(());
        };
        if tag != 0x0002 {
            break;
        }
        let Some(element) = walk
            .element(Encoding::ExplicitLittle)
            .map_err(|e| io(path, e))?
        else {
            return Ok(());
        };
        walk.check(path, &element)?;
        if element.tag == (0x0002, 0x0010) && element.length <= 64 {
            let mut value = vec![0u8; element.length as usize];
            if !walk.read(&mut value).map_err(|e| io(path, e))? {
                return Ok(());
            }
            String::from_utf8_lossy(&value)
                .trim_end_matches(['\0', ' '])
                .clone_into(&mut transfer_syntax);
        } else {
            walk.skip(&element).map_err(|e| io(path, e))?;
        }
    }
    let encoding = match transfer_syntax.as_str() {
        IMPLICIT_VR_LE => Encoding::ImplicitLittle,
        EXPLICIT_VR_BE => Encoding::ExplicitBig,
        // The data set is compressed as a whole: nothing to walk.
        DEFLATED => return Ok(()),
        _ => Encoding::ExplicitLittle,
    };
    let mut after_pixels = false;
    // Inside encapsulated Pixel Data: items hold compressed fragments, not elements.
    let mut fragments = false;
    while let Some(mut element) = walk.element(encoding).map_err(|e| io(path, e))? {
        if after_pixels && !fragments && element.tag == (0, 0) {
            // Zero padding after the pixel data (real archives carry megabytes of it).
            return Ok(());
        }
        if element.tag == (0x7FE0, 0x0010) {
            after_pixels = true;
            fragments = element.length == u32::MAX;
        } else if fragments {
            match element.tag {
                // A fragment: a value to check and skip, whatever its bytes look like.
                (0xFFFE, 0xE000) => element.descend = false,
                (0xFFFE, 0xE0DD) => fragments = false,
                _ => {}
            }
        }
        // Elements after Pixel Data are walked too: dicom-object parses them as well.
        walk.check(path, &element)?;
        walk.skip(&element).map_err(|e| io(path, e))?;
    }
    Ok(())
}

fn io(path: &Path, e: std::io::Error) -> LoadError {
    LoadError::new(path, crate::Problem::Io(e))
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Encoding {
    ExplicitLittle,
    ExplicitBig,
    ImplicitLittle,
}

/// One element header.
struct Element {
    tag: (u16, u16),
    length: u32,
    /// A sequence, an item or an undefined length: its contents are elements to walk into,
    /// not a value to skip.
    descend: bool,
    /// The explicit VR when it is not one of the standard's ([`KNOWN_VRS`]).
    unknown_vr: Option<[u8; 2]>,
}

struct Walk<'r, R> {
    reader: &'r mut R,
    pos: u64,
    file_len: u64,
}

impl<R: BufRead + Seek> Walk<'_, R> {
    /// Reads exactly `buf.len()` bytes; `false` at the end of the file.
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<bool> {
        match self.reader.read_exact(buf) {
            Ok(()) => {
                self.pos += buf.len() as u64;
                Ok(true)
            }
            Err(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => Ok(false),
            Err(e) => Err(e),
        }
    }

    /// The group of the next tag (little endian, for the meta group), without consuming it.
    fn peek_group(&mut self) -> std::io::Result<Option<u16>> {
        let buf = self.reader.fill_buf()?;
        Ok((buf.len() >= 2).then(|| u16::from_le_bytes([buf[0], buf[1]])))
    }

    fn element(&mut self, encoding: Encoding) -> std::io::Result<Option<Element>> {
        let big = encoding == Encoding::ExplicitBig;
        let u16_at = |b: [u8; 2]| {
            if big {
                u16::from_be_bytes(b)
            } else {
                u16::from_le_bytes(b)
            }
        };
        let u32_at = |b: [u8; 4]| {
            if big {
                u32::from_be_bytes(b)
            } else {
                u32::from_le_bytes(b)
            }
        };
        let mut tag = [0u8; 4];
        if !self.read(&mut tag)? {
            return Ok(None);
        }
        let group = u16_at([tag[0], tag[1]]);
        let elem = u16_at([tag[2], tag[3]]);
        let mut four = [0u8; 4];
        if group == 0xFFFE {
            // Item and delimiters: always a 4-byte length and no VR; an item's contents are
            // elements.
            if !self.read(&mut four)? {
                return Ok(None);
            }
            return Ok(Some(Element {
                tag: (group, elem),
                length: u32_at(four),
                descend: true,
                unknown_vr: None,
            }));
        }
        let mut unknown_vr = None;
        let (length, sequence) = if encoding == Encoding::ImplicitLittle {
            if !self.read(&mut four)? {
                return Ok(None);
            }
            (u32_at(four), false)
        } else {
            let mut vr = [0u8; 2];
            if !self.read(&mut vr)? {
                return Ok(None);
            }
            if !KNOWN_VRS.contains(&&vr) {
                unknown_vr = Some(vr);
            }
            if LONG_VRS.contains(&&vr) {
                let mut reserved_and_length = [0u8; 6];
                if !self.read(&mut reserved_and_length)? {
                    return Ok(None);
                }
                let l = [
                    reserved_and_length[2],
                    reserved_and_length[3],
                    reserved_and_length[4],
                    reserved_and_length[5],
                ];
                (u32_at(l), &vr == b"SQ")
            } else {
                let mut l = [0u8; 2];
                if !self.read(&mut l)? {
                    return Ok(None);
                }
                (u32::from(u16_at(l)), false)
            }
        };
        Ok(Some(Element {
            tag: (group, elem),
            length,
            descend: sequence || length == u32::MAX,
            unknown_vr,
        }))
    }

    fn check(&self, path: &Path, element: &Element) -> Result<(), LoadError> {
        if let Some(vr) = element.unknown_vr {
            let (g, e) = element.tag;
            return Err(LoadError::header(
                path,
                format!(
                    "element ({g:04X},{e:04X}) has an unknown value representation {:?}",
                    String::from_utf8_lossy(&vr)
                ),
            ));
        }
        if element.descend {
            return Ok(());
        }
        let left = self.file_len.saturating_sub(self.pos);
        if u64::from(element.length) > left {
            let (g, e) = element.tag;
            return Err(LoadError::header(
                path,
                format!(
                    "element ({g:04X},{e:04X}) declares {} bytes but only {left} remain in the file",
                    element.length
                ),
            ));
        }
        Ok(())
    }

    fn skip(&mut self, element: &Element) -> std::io::Result<()> {
        if element.descend {
            return Ok(());
        }
        self.reader.seek_relative(i64::from(element.length))?;
        self.pos += u64::from(element.length);
        Ok(())
    }
}
