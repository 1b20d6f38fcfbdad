//! The track file parser: a pure function over text, and a line-at-a-time reader for streams.
//!
//! Each line is `frame feature dim value`: `frame` and `feature` non-negative integers below 2³²,
//! `dim` 0 (u) or 1 (v), `value` a finite number. Separators are runs of spaces or tabs with at
//! most one comma. `#` starts a comment; blank lines are ignored; lines may come in any order, but
//! every (frame, feature) needs both dims, each once. Errors carry the 1-based line number.

use super::{Observation, Tracks};
#[allow(unused_imports)]
use crate::prelude::*;

/// Lines longer than this (bytes) are refused rather than buffered.
pub const MAX_LINE_BYTES: usize = 1 << 20;
/// At most this many coordinate lines in a track file: each is held (32 bytes) until the file is
/// read and paired, so this bounds the memory of reading (about 1.3 GB at the limit, with the
/// observations).
pub const MAX_RECORDS: usize = 30_000_000;

/// What is wrong with a track file, and on which line.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("line {line}: {kind}")]
pub struct TrackError {
    /// 1-based line number.
    pub line: u64,
    /// The cause.
    pub kind: TrackErrorKind,
}

impl TrackError {
    /// The message in the `file:line: cause` form of compilers, e.g.
    /// `tracks.txt:17: expected 4 fields (frame feature dim value), found 3`.
    pub fn located(&self, source: &str) -> String {
        format!("{source}:{}: {}", self.line, self.kind)
    }
}

/// The cause of a [`TrackError`].
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TrackErrorKind {
    /// Not four fields.
    #[error("expected 4 fields (frame feature dim value), found {found}")]
    FieldCount {
        /// How many there were.
        found: usize,
    },
    /// Two separators with nothing between them (`1,,0,2`) or a separator at an end.
    #[error("empty field (two commas in a row, or a comma at the start or end)")]
    EmptyField,
    /// `frame` or `feature` is not a non-negative integer.
    #[error("{field}: expected a non-negative integer, found `{text}`")]
    NotAnId {
        /// `frame` or `feature`.
        field: &'static str,
        /// The text found (shortened).
        text: String,
    },
    /// `frame` or `feature` does not fit 32 bits.
    #[error("{field}: {text} is larger than the largest id, 4294967295")]
    IdTooLarge {
        /// `frame` or `feature`.
        field: &'static str,
        /// The text found (shortened).
        text: String,
    },
    /// `dim` is not 0 or 1.
    #[error("dim: expected 0 (u) or 1 (v), found `{text}`")]
    BadDim {
        /// The text found (shortened).
        text: String,
    },
    /// `value` is not a number.
    #[error("value: expected a number, found `{text}`")]
    NotANumber {
        /// The text found (shortened).
        text: String,
    },
    /// `value` is NaN or infinite (or overflows, like `1e999`).
    #[error("value: `{text}` is not finite")]
    NotFinite {
        /// The text found (shortened).
        text: String,
    },
    /// The same (frame, feature, dim) twice.
    #[error("frame {frame} feature {feature} dim {dim} is given twice (first on line {first_line})")]
    Duplicate {
        /// Frame.
        frame: u32,
        /// Feature.
        feature: u32,
        /// Dim.
        dim: u8,
        /// The line of the first occurrence.
        first_line: u64,
    },
    /// One dim of a (frame, feature) without the other.
    #[error("frame {frame} feature {feature} has {present} but no {missing}")]
    MissingDim {
        /// Frame.
        frame: u32,
        /// Feature.
        feature: u32,
        /// `u (dim 0)` or `v (dim 1)`.
        present: &'static str,
        /// The other one.
        missing: &'static str,
    },
    /// The line holds a NUL byte: most likely not a text file.
    #[error("contains a NUL byte (is this a binary file?)")]
    NulByte,
    /// The line is longer than [`MAX_LINE_BYTES`].
    #[error("line is longer than {MAX_LINE_BYTES} bytes")]
    LineTooLong,
    /// The line is not UTF-8 text.
    #[error("is not UTF-8 text (is this a binary file?)")]
    NotText,
    /// More coordinate lines than [`MAX_RECORDS`].
    #[error("more than the limit of {MAX_RECORDS} coordinate lines ({} million observations): split the file", MAX_RECORDS / 2_000_000)]
    TooMany,
    /// The stream could not be read.
    #[error("cannot read: {0}")]
    Read(String),
}

/// One coordinate line, kept until both dims of its (frame, feature) have been seen.
#[derive(Clone, Copy, Debug)]
struct Record {
    frame: u32,
    feature: u32,
    value: f64,
    line: u64,
    dim: u8,
}

impl Record {
    fn key(&self) -> (u32, u32, u8) {
        (self.frame, self.feature, self.dim)
    }
}

/// Reads a track file line by line (for streams and large files); [`parse_tracks`] wraps it.
///
/// # Example
/// ```
/// use monoslam::tracks::TrackReader;
/// let mut reader = TrackReader::new();
/// for line in "0 7 0 12.5\n0 7 1 40\n".lines() {
///     reader.read_line(line).unwrap();
/// }
/// let tracks = reader.finish().unwrap();
/// assert_eq!(tracks.len(), 1);
/// assert_eq!(tracks.observations()[0].v, 40.0);
/// ```
#[derive(Debug, Default)]
pub struct TrackReader {
    records: Vec<Record>,
    line: u64,
    sorted: bool,
    /// The unfinished last line of the text fed so far (see [`TrackReader::feed`]).
    pending: String,
}

impl TrackReader {
    /// An empty reader at line 0.
    pub fn new() -> Self {
        TrackReader { records: Vec::new(), line: 0, sorted: true, pending: String::new() }
    }

    /// A reader that expects about `bytes` of text: room for its records is reserved at once,
    /// so that a big file does not grow its buffer by doubling (a wasm memory never shrinks).
    pub fn with_size_hint(bytes: usize) -> Self {
        // Real data lines are 20 bytes or more. A reservation that cannot be had (a huge hint,
        // a 32-bit address space) only loses the optimisation: the buffer then grows as needed.
        const MOST: usize = MAX_RECORDS;
        let mut r = TrackReader::new();
        let _ = r.records.try_reserve((bytes / 20).min(MOST));
        r
    }

    /// Reads a chunk of text split anywhere (for streams read in pieces, such as a file read in
    /// slices by the page): complete lines are parsed now, the rest waits for the next chunk or
    /// [`TrackReader::finish`].
    pub fn feed(&mut self, chunk: &str) -> Result<(), TrackError> {
        let at_start = self.line == 0 && self.pending.is_empty();
        let mut rest = if at_start { crate::json::without_bom(chunk) } else { chunk };
        while let Some(i) = rest.find('\n') {
            let (line, tail) = rest.split_at(i);
            if self.pending.is_empty() {
                self.read_line(line)?;
            } else {
                self.pending.push_str(line);
                let whole = core::mem::take(&mut self.pending);
                self.read_line(&whole)?;
            }
            rest = &tail[1..];
        }
        if self.pending.len() + rest.len() > MAX_LINE_BYTES {
            return Err(TrackError { line: self.line + 1, kind: TrackErrorKind::LineTooLong });
        }
        self.pending.push_str(rest);
        Ok(())
    }

    /// The number of lines read so far.
    pub fn lines_read(&self) -> u64 {
        self.line
    }

    /// Reads the next line (without its line terminator; a trailing `\r` is allowed).
    pub fn read_line(&mut self, line: &str) -> Result<(), TrackError> {
        self.line += 1;
        let at = self.line;
        let err = |kind| TrackError { line: at, kind };
        if line.len() > MAX_LINE_BYTES {
            return Err(err(TrackErrorKind::LineTooLong));
        }
        if line.as_bytes().contains(&0) {
            return Err(err(TrackErrorKind::NulByte));
        }
        let content = match line.find('#') {
            Some(i) => &line[..i],
            None => line,
        };
        let mut fields = [""; 4];
        let count = split_fields(content, &mut fields).map_err(err)?;
        if count == 0 {
            return Ok(());
        }
        if count != 4 {
            return Err(err(TrackErrorKind::FieldCount { found: count }));
        }
        let frame = parse_id("frame", fields[0]).map_err(err)?;
        let feature = parse_id("feature", fields[1]).map_err(err)?;
        let dim = match fields[2] {
            "0" => 0,
            "1" => 1,
            other => {
                return Err(err(TrackErrorKind::BadDim { text: shorten(other) }));
            }
        };
        let value: f64 = fields[3].parse().map_err(|_| err(TrackErrorKind::NotANumber { text: shorten(fields[3]) }))?;
        if !value.is_finite() {
            return Err(err(TrackErrorKind::NotFinite { text: shorten(fields[3]) }));
        }
        if self.records.len() >= MAX_RECORDS {
            return Err(err(TrackErrorKind::TooMany));
        }
        let record = Record { frame, feature, value, line: at, dim };
        if let Some(last) = self.records.last()
            && record.key() < last.key()
        {
            self.sorted = false;
        }
        self.records.push(record);
        Ok(())
    }

    /// Pairs the dims into observations. On several pairing errors, reports the one on the
    /// earliest line.
    pub fn finish(mut self) -> Result<Tracks, TrackError> {
        if !self.pending.is_empty() {
            let last = core::mem::take(&mut self.pending);
            self.read_line(&last)?;
        }
        if !self.sorted {
            self.records.sort_unstable_by_key(|r| (r.frame, r.feature, r.dim, r.line));
        }
        let mut observations = Vec::with_capacity(self.records.len() / 2);
        let mut first_error: Option<TrackError> = None;
        let mut note = |e: TrackError| {
            if first_error.as_ref().is_none_or(|f| e.line < f.line) {
                first_error = Some(e);
            }
        };
        for group in self.records.chunk_by(|a, b| (a.frame, a.feature) == (b.frame, b.feature)) {
            // Sorted by dim then line: a duplicate is adjacent to its first occurrence.
            for w in group.windows(2) {
                if w[0].dim == w[1].dim {
                    note(TrackError {
                        line: w[1].line,
                        kind: TrackErrorKind::Duplicate {
                            frame: w[1].frame,
                            feature: w[1].feature,
                            dim: w[1].dim,
                            first_line: w[0].line,
                        },
                    });
                }
            }
            let u = group.iter().find(|r| r.dim == 0);
            let v = group.iter().find(|r| r.dim == 1);
            match (u, v) {
                (Some(u), Some(v)) => {
                    observations.push(Observation { frame: u.frame, feature: u.feature, u: u.value, v: v.value })
                }
                (Some(r), None) | (None, Some(r)) => {
                    let (present, missing) =
                        if r.dim == 0 { ("u (dim 0)", "v (dim 1)") } else { ("v (dim 1)", "u (dim 0)") };
                    note(TrackError {
                        line: r.line,
                        kind: TrackErrorKind::MissingDim { frame: r.frame, feature: r.feature, present, missing },
                    });
                }
                (None, None) => unreachable!("a group has at least one record"),
            }
        }
        if let Some(e) = first_error {
            return Err(e);
        }
        Ok(Tracks::new(observations).expect("pairing leaves one observation per (frame, feature)"))
    }
}

/// Parses a whole track file.
///
/// # Example
/// ```
/// use monoslam::tracks::parse_tracks;
/// let t = parse_tracks("# frame feature dim value\n3,1,1,20.5\n3,1,0,10\n").unwrap();
/// assert_eq!((t.observations()[0].u, t.observations()[0].v), (10.0, 20.5));
/// let e = parse_tracks("0 1 0 5\n0 1 1\n").unwrap_err();
/// assert_eq!(e.located("tracks.txt"), "tracks.txt:2: expected 4 fields (frame feature dim value), found 3");
/// ```
pub fn parse_tracks(text: &str) -> Result<Tracks, TrackError> {
    let mut reader = TrackReader::new();
    for line in crate::json::without_bom(text).lines() {
        reader.read_line(line)?;
    }
    reader.finish()
}

#[cfg(feature = "std")]
/// Reads a whole track file from a stream, line by line: memory holds the parsed observations,
/// never the text; a line longer than [`MAX_LINE_BYTES`] is refused before it is buffered.
pub fn read_tracks<R: std::io::BufRead>(input: R) -> Result<Tracks, TrackError> {
    read_tracks_sized(input, 0)
}

#[cfg(feature = "std")]
/// [`read_tracks`] for a stream of about `size_hint` bytes (see [`TrackReader::with_size_hint`]).
pub fn read_tracks_sized<R: std::io::BufRead>(mut input: R, size_hint: usize) -> Result<Tracks, TrackError> {
    let mut reader = TrackReader::with_size_hint(size_hint);
    let mut line: Vec<u8> = Vec::with_capacity(256);
    loop {
        line.clear();
        let at = reader.lines_read() + 1;
        let err = |kind| TrackError { line: at, kind };
        // read_until, but stopping once the line is too long.
        let mut done = false;
        loop {
            let buf = input.fill_buf().map_err(|e| err(TrackErrorKind::Read(e.to_string())))?;
            if buf.is_empty() {
                done = true;
                break;
            }
            let (take, end) = match buf.iter().position(|&b| b == b'\n') {
                Some(i) => (i + 1, true),
                None => (buf.len(), false),
            };
            if line.len() + take > MAX_LINE_BYTES + 1 {
                return Err(err(TrackErrorKind::LineTooLong));
            }
            line.extend_from_slice(&buf[..take]);
            input.consume(take);
            if end {
                break;
            }
        }
        if line.last() == Some(&b'\n') {
            line.pop();
            if line.last() == Some(&b'\r') {
                line.pop();
            }
        }
        if !(done && line.is_empty()) {
            let text = core::str::from_utf8(&line).map_err(|_| err(TrackErrorKind::NotText))?;
            reader.read_line(if at == 1 { crate::json::without_bom(text) } else { text })?;
        }
        if done {
            return reader.finish();
        }
    }
}

fn is_blank(b: u8) -> bool {
    b == b' ' || b == b'\t' || b == b'\r'
}

/// Splits `content` into at most 4 fields (counting any beyond); returns the count.
fn split_fields<'a>(content: &'a str, out: &mut [&'a str; 4]) -> Result<usize, TrackErrorKind> {
    let bytes = content.as_bytes();
    let mut i = 0;
    while i < bytes.len() && is_blank(bytes[i]) {
        i += 1;
    }
    if i == bytes.len() {
        return Ok(0);
    }
    let mut count = 0;
    loop {
        if bytes[i] == b',' {
            return Err(TrackErrorKind::EmptyField);
        }
        let start = i;
        while i < bytes.len() && !is_blank(bytes[i]) && bytes[i] != b',' {
            i += 1;
        }
        if count < 4 {
            out[count] = &content[start..i];
        }
        count += 1;
        // The separator: blanks, at most one comma, blanks.
        let mut comma = false;
        while i < bytes.len() && (is_blank(bytes[i]) || (bytes[i] == b',' && !comma)) {
            comma |= bytes[i] == b',';
            i += 1;
        }
        if i == bytes.len() {
            return if comma { Err(TrackErrorKind::EmptyField) } else { Ok(count) };
        }
    }
}

fn parse_id(field: &'static str, text: &str) -> Result<u32, TrackErrorKind> {
    if text.is_empty() || !text.bytes().all(|b| b.is_ascii_digit()) {
        return Err(TrackErrorKind::NotAnId { field, text: shorten(text) });
    }
    text.parse().map_err(|_| TrackErrorKind::IdTooLarge { field, text: shorten(text) })
}

/// The text of a field for an error message, cut to 40 characters.
fn shorten(text: &str) -> String {
    crate::json::clip(text, 40)
}

#[cfg(test)]
mod tests;
