//! STL (binary and ASCII) and OBJ readers, and the exact welding of shared corners.

use super::MeshErrorKind;
use std::borrow::Cow;
use std::collections::HashMap;
use std::io::Cursor;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Format {
    Stl,
    Obj,
}

#[derive(Default)]
pub(super) struct Welder {
    pub(super) vertices: Vec<[f64; 3]>,
    index_of: HashMap<[u64; 3], u32>,
}

impl Welder {
    pub(super) fn index(&mut self, p: [f64; 3]) -> Result<u32, MeshErrorKind> {
        // -0.0 + 0.0 == +0.0, so both zeros get one key; NaNs stay distinct, and check() rejects them anyway.
        let key = p.map(|c| (c + 0.0).to_bits());
        if let Some(&i) = self.index_of.get(&key) {
            return Ok(i);
        }
        let i = u32::try_from(self.vertices.len()).map_err(|_| MeshErrorKind::TooManyVertices)?;
        self.vertices.push(p);
        self.index_of.insert(key, i);
        Ok(i)
    }
}

pub(super) fn obj_index_error(index: u32, vertex_count: usize) -> MeshErrorKind {
    MeshErrorKind::Parse {
        format: "OBJ",
        message: format!("a face refers to vertex {index} of an object with {vertex_count} vertices"),
        location: None,
    }
}

pub(super) fn parse_error(format: &'static str, message: impl Into<String>, location: Option<String>) -> MeshErrorKind {
    MeshErrorKind::Parse { format, message: message.into(), location }
}

pub(super) type Corners = [[f64; 3]; 3];

pub(super) fn read_stl(bytes: Vec<u8>) -> Result<Vec<Corners>, MeshErrorKind> {
    let len = bytes.len() as u64;
    let declared = bytes.get(80..84).map(|c| u64::from(u32::from_le_bytes([c[0], c[1], c[2], c[3]])));
    // Size first: SolidWorks and others start binary headers with "solid", so that word alone does not mean ASCII.
    if declared.is_some_and(|n| 84 + 50 * n == len) || !looks_ascii(&bytes) { read_binary_stl(bytes) } else { read_ascii_stl(&bytes) }
}

pub(super) fn looks_ascii(bytes: &[u8]) -> bool {
    let start = bytes.iter().position(|b| !b.is_ascii_whitespace()).unwrap_or(bytes.len());
    let rest = &bytes[start..];
    rest.starts_with(b"solid") && rest.get(5).is_none_or(|b| b.is_ascii_whitespace())
}

pub(super) fn read_binary_stl(mut bytes: Vec<u8>) -> Result<Vec<Corners>, MeshErrorKind> {
    const FORMAT: &str = "binary STL";
    let len = bytes.len() as u64;
    if len < 84 {
        return Err(parse_error(
            FORMAT,
            format!(
                "the file has {len} bytes, fewer than a binary STL's 84-byte header, and does not start with \"solid\" as an ASCII STL does"
            ),
            None,
        ));
    }
    let n = u64::from(u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]));
    let expected = 84 + 50 * n;
    if len < expected {
        return Err(parse_error(
            FORMAT,
            format!(
                "the file is truncated: its header declares {n} triangles, which take {expected} bytes, but it has {len} (it ends inside triangle {})",
                (len - 84) / 50
            ),
            Some(format!("byte offset {len}")),
        ));
    }
    if len > expected {
        return Err(parse_error(
            FORMAT,
            format!(
                "the file has {} bytes more than the {n} triangles declared in its header take ({expected} bytes): the count is wrong or this is not an STL",
                len - expected
            ),
            Some(format!("byte offset {expected}")),
        ));
    }
    // stl_io decides ASCII vs binary by reading the first line and looking for "solid ". The header is free text,
    // so a newline at byte 0 makes that probe read one byte and fail, whatever the exporter wrote there.
    bytes[0] = b'\n';
    let mut cursor = Cursor::new(bytes);
    let reader = stl_io::create_stl_reader(&mut cursor).map_err(|e| parse_error(FORMAT, e.to_string(), None))?;
    // The count was checked against the file size, so this allocation is bounded by it.
    let mut triangles = Vec::with_capacity(n as usize);
    for (k, t) in reader.enumerate() {
        let t = t.map_err(|e| parse_error(FORMAT, e.to_string(), Some(format!("triangle {k}, byte offset {}", 84 + 50 * k as u64))))?;
        triangles.push(t.vertices.map(|v| v.0.map(f64::from)));
    }
    Ok(triangles)
}

/// Drives stl_io once per `solid ... endsolid` block (stl_io stops at the first `endsolid`, and some exporters
/// write one solid per body), and maps its errors to line numbers: stl_io reads exactly seven non-blank lines per
/// facet, so the facet it failed in is known.
pub(super) fn read_ascii_stl(bytes: &[u8]) -> Result<Vec<Corners>, MeshErrorKind> {
    const FORMAT: &str = "ASCII STL";
    let mut lines = Vec::new();
    let mut start = 0;
    for (i, &b) in bytes.iter().enumerate() {
        if b == b'\n' {
            lines.push(start..i + 1);
            start = i + 1;
        }
    }
    if start < bytes.len() {
        lines.push(start..bytes.len());
    }
    let blank = |l: usize| bytes[lines[l].clone()].iter().all(u8::is_ascii_whitespace);
    // Line index of the `count`-th (0-based) non-blank line after line `after`.
    let nonblank_after = |after: usize, count: usize| (after + 1..lines.len()).filter(|&l| !blank(l)).nth(count);
    let at_line = |l: Option<usize>| Some(l.map_or("at the end of the file".to_string(), |l| format!("line {}", l + 1)));
    let binary_hint =
        if bytes.contains(&0) { " (the file contains NUL bytes: it may be a binary STL whose size does not match its header)" } else { "" };

    let mut triangles = Vec::new();
    let mut line = 0;
    loop {
        while line < lines.len() && blank(line) {
            line += 1;
        }
        if line == lines.len() {
            return Ok(triangles);
        }
        let text = &bytes[lines[line].clone()];
        let indent = text.iter().position(|b| !b.is_ascii_whitespace()).unwrap_or(0);
        if !looks_ascii(&text[indent..]) {
            let shown = String::from_utf8_lossy(&text[indent..text.len().min(indent + 40)]).trim_end().to_string();
            return Err(parse_error(
                FORMAT,
                format!("expected \"solid\" or the end of the file, found \"{shown}\"{binary_hint}"),
                at_line(Some(line)),
            ));
        }
        // stl_io wants "solid " at byte 0; a bare "solid" line, or an indented one, is valid STL too. Lines stay aligned.
        // The block ends with the first "endsolid" line (stl_io stops there or fails earlier), which keeps the copy
        // below linear in the file size however many solids there are.
        let keyword_end = lines[line].start + indent + 5;
        let block_end = (line + 1..lines.len())
            .find(|&l| bytes[lines[l].clone()].split(u8::is_ascii_whitespace).find(|t| !t.is_empty()) == Some(b"endsolid"))
            .map_or(bytes.len(), |l| lines[l].end);
        let block: Cow<[u8]> = if indent == 0 && bytes.get(keyword_end) == Some(&b' ') {
            Cow::Borrowed(&bytes[lines[line].start..block_end])
        } else {
            Cow::Owned([b"solid ".as_slice(), &bytes[keyword_end..block_end]].concat())
        };
        let mut cursor = Cursor::new(block.as_ref());
        let reader = stl_io::create_stl_reader(&mut cursor).map_err(|e| parse_error(FORMAT, e.to_string(), at_line(Some(line))))?;
        let mut facets = 0;
        for t in reader {
            match t {
                Ok(t) => triangles.push(t.vertices.map(|v| v.0.map(f64::from))),
                Err(e) => {
                    let location = at_line(nonblank_after(line, 7 * facets)).map(|l| format!("{l}, in facet {} of this solid", facets));
                    return Err(parse_error(FORMAT, format!("{e}{binary_hint}"), location));
                }
            }
            facets += 1;
        }
        // Past this solid's "endsolid" line.
        match nonblank_after(line, 7 * facets) {
            Some(end) => line = end + 1,
            None => return Ok(triangles),
        }
    }
}

pub(super) fn read_obj(bytes: &[u8]) -> Result<Vec<tobj::Model>, MeshErrorKind> {
    #[allow(clippy::needless_update)] // tobj has more fields when its "merging"/"reordering" features are on.
    let options = tobj::LoadOptions {
        triangulate: true,
        // Indices into positions (not per position/normal/uv combination), so shared corners stay shared.
        single_index: false,
        // `p` and `l` elements would otherwise become zero-area triangles.
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    let mut cursor = Cursor::new(bytes);
    // Materials are irrelevant to mass, so referenced .mtl files are not opened.
    let loaded = tobj::load_obj_buf(&mut cursor, &options, |_| Ok(Default::default()));
    match loaded {
        Ok((models, _materials)) => Ok(models),
        Err(e) => {
            // tobj reads line by line through our cursor, so its position is the end of the line that failed.
            let consumed = &bytes[..(cursor.position() as usize).min(bytes.len())];
            let line = consumed.strip_suffix(b"\n").unwrap_or(consumed).iter().filter(|&&b| b == b'\n').count() + 1;
            use tobj::LoadError as E;
            let line_local = matches!(
                e,
                E::PositionParseError
                    | E::NormalParseError
                    | E::TexcoordParseError
                    | E::FaceParseError
                    | E::ColorParseError
                    | E::ScalingByZeroError
                    | E::UnrecognizedCharacter
                    | E::InvalidObjectName
                    | E::ReadError
            );
            // Index errors are found when tobj finishes an object (at the next `o`/`g` line or the end of the file).
            let location = if line_local { format!("line {line}") } else { format!("in the object ending at line {line}") };
            Err(parse_error("OBJ", e.to_string(), Some(location)))
        }
    }
}
