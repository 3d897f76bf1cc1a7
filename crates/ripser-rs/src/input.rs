//! Parsers for Ripser's input formats. Every error names the 1-based line (for the binary
//! formats: the 1-based byte offset) where the input went wrong; parsers never panic. Only with
//! the `cli` feature.

use std::io::BufRead;

use crate::error::RipserError;

/// Ripser's input formats (`--format`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InputFormat {
    /// Lower-triangular distance matrix: row `i` holds `d(i, 0..i)` (first row may be empty).
    LowerDistance,
    /// Upper-triangular distance matrix: row `i` holds `d(i, i+1..n)`.
    UpperDistance,
    /// Full square distance matrix (the lower triangle is used, like Ripser).
    Distance,
    /// One point per line, coordinates separated by commas or whitespace.
    PointCloud,
    /// Sparse triplets `i j d`, one per line.
    Sparse,
    /// DIPHA distance matrix (binary, little-endian).
    Dipha,
    /// Lower-triangular matrix as little-endian `f32` values.
    Binary,
}

/// A parsed input, with values in `f32` like Ripser.
#[derive(Debug, Clone, PartialEq)]
pub enum ParsedInput {
    /// A dense matrix as its lower triangle (`d(i, j)`, `i > j`, at `i (i - 1) / 2 + j`).
    Lower {
        /// Number of points.
        n: usize,
        /// The lower triangle.
        values: Vec<f32>,
    },
    /// A point cloud, row-major.
    Points {
        /// Number of points.
        n: usize,
        /// Ambient dimension.
        dim: usize,
        /// Coordinates.
        coords: Vec<f32>,
    },
    /// A sparse edge list.
    Sparse {
        /// Number of vertices (largest index + 1).
        n: usize,
        /// Edges `(i, j, d)`, `i != j`, as listed (duplicates of equal length kept).
        edges: Vec<(usize, usize, f32)>,
    },
}

fn perr(line: usize, message: impl Into<String>) -> RipserError {
    RipserError::Parse {
        line,
        message: message.into(),
    }
}

/// Non-empty lines as (1-based line number, tokens).
fn tokenized_lines(bytes: &[u8]) -> Result<Vec<(usize, Vec<&str>)>, RipserError> {
    let mut out = Vec::new();
    for (k, raw) in bytes.split(|&b| b == b'\n').enumerate() {
        let line =
            std::str::from_utf8(raw).map_err(|_| perr(k + 1, "input is not valid UTF-8 text"))?;
        let toks: Vec<&str> = line
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|t| !t.is_empty())
            .collect();
        if !toks.is_empty() {
            out.push((k + 1, toks));
        }
    }
    if out.is_empty() {
        return Err(perr(1, "empty input"));
    }
    Ok(out)
}

fn parse_value(tok: &str, line: usize, what: &str) -> Result<f32, RipserError> {
    let v: f32 = tok
        .parse()
        .map_err(|_| perr(line, format!("'{}' is not a number", truncate(tok))))?;
    if v.is_nan() {
        return Err(perr(line, format!("{what} is NaN")));
    }
    if v.is_infinite() {
        return Err(perr(
            line,
            format!("{what} '{}' is not finite", truncate(tok)),
        ));
    }
    Ok(if v == 0.0 { 0.0 } else { v })
}

fn parse_distance(tok: &str, line: usize) -> Result<f32, RipserError> {
    let v = parse_value(tok, line, "distance")?;
    if v < 0.0 {
        return Err(perr(line, format!("negative distance {}", truncate(tok))));
    }
    Ok(v)
}

fn truncate(s: &str) -> String {
    s.chars().take(40).collect()
}

fn triangular_n(count: usize, line: usize) -> Result<usize, RipserError> {
    // n (n - 1) / 2 = count
    let mut n = ((((8 * count as u128 + 1) as f64).sqrt() + 1.0) / 2.0) as usize;
    while n > 1 && (n as u128) * (n as u128 - 1) / 2 > count as u128 {
        n -= 1;
    }
    while ((n + 1) as u128) * (n as u128) / 2 <= count as u128 {
        n += 1;
    }
    if (n as u128) * (n as u128 - 1) / 2 != count as u128 {
        return Err(perr(
            line,
            format!("{count} entries is not a triangular number n(n-1)/2: not a triangular matrix"),
        ));
    }
    Ok(n)
}

/// Parses from a reader; the lower-triangular format is streamed line by line, the others are
/// read into memory first.
pub fn parse_reader<R: BufRead>(
    mut reader: R,
    format: InputFormat,
) -> Result<ParsedInput, RipserError> {
    if format == InputFormat::LowerDistance {
        return parse_lower_stream(reader);
    }
    let mut buf = Vec::new();
    reader
        .read_to_end(&mut buf)
        .map_err(|e| perr(1, format!("read error: {e}")))?;
    parse_input(&buf, format)
}

/// Parses `bytes` in the given format.
pub fn parse_input(bytes: &[u8], format: InputFormat) -> Result<ParsedInput, RipserError> {
    match format {
        InputFormat::LowerDistance => parse_lower(bytes),
        InputFormat::UpperDistance => parse_upper(bytes),
        InputFormat::Distance => parse_full(bytes),
        InputFormat::PointCloud => parse_points(bytes),
        InputFormat::Sparse => parse_sparse(bytes),
        InputFormat::Dipha => parse_dipha(bytes),
        InputFormat::Binary => parse_binary(bytes),
    }
}

fn parse_lower(bytes: &[u8]) -> Result<ParsedInput, RipserError> {
    parse_lower_stream(bytes)
}

/// Streams a lower-triangular matrix (no token buffering: memory is the values only).
fn parse_lower_stream<R: BufRead>(mut r: R) -> Result<ParsedInput, RipserError> {
    let mut line = Vec::new();
    let mut ln = 0usize;
    let mut rows = 0usize;
    let mut last_line = 1usize;
    let mut values = Vec::new();
    let mut pending: Option<RipserError> = None;
    loop {
        line.clear();
        let read = r
            .read_until(b'\n', &mut line)
            .map_err(|e| perr(ln + 1, format!("read error: {e}")))?;
        if read == 0 {
            break;
        }
        ln += 1;
        let text =
            std::str::from_utf8(&line).map_err(|_| perr(ln, "input is not valid UTF-8 text"))?;
        let mut count = 0usize;
        for tok in text
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|t| !t.is_empty())
        {
            values.push(parse_distance(tok, ln)?);
            count += 1;
        }
        if count == 0 {
            continue;
        }
        last_line = ln;
        if count != rows + 1 {
            let e = perr(
                ln,
                format!(
                    "row has {count} entries, expected {} (ragged lower-triangular matrix)",
                    rows + 1
                ),
            );
            if rows == 0 {
                pending = Some(e);
            } else {
                return Err(pending.take().unwrap_or(e));
            }
        }
        rows += 1;
        if rows == 2
            && let Some(e) = pending.take()
        {
            return Err(e);
        }
    }
    if rows == 0 {
        return Err(perr(1, "empty input"));
    }
    let n = triangular_n(values.len(), last_line)?;
    Ok(ParsedInput::Lower { n, values })
}

fn parse_upper(bytes: &[u8]) -> Result<ParsedInput, RipserError> {
    let lines = tokenized_lines(bytes)?;
    let mut flat = Vec::new();
    let mut starts = Vec::new();
    let first_len = lines[0].1.len();
    let multi = lines.len() > 1;
    for (row, (ln, toks)) in lines.iter().enumerate() {
        if multi && toks.len() + row != first_len {
            return Err(perr(
                *ln,
                format!(
                    "row has {} entries, expected {} (ragged upper-triangular matrix)",
                    toks.len(),
                    first_len.saturating_sub(row)
                ),
            ));
        }
        starts.push(*ln);
        for t in toks {
            flat.push(parse_distance(t, *ln)?);
        }
    }
    let last = lines.last().map_or(1, |l| l.0);
    let n = triangular_n(flat.len(), last)?;
    // Upper order: (0,1), (0,2), ..., (0,n-1), (1,2), ...
    let mut values = vec![0.0f32; flat.len()];
    let mut k = 0;
    for i in 0..n {
        for j in i + 1..n {
            values[j * (j - 1) / 2 + i] = flat[k];
            k += 1;
        }
    }
    Ok(ParsedInput::Lower { n, values })
}

fn parse_full(bytes: &[u8]) -> Result<ParsedInput, RipserError> {
    let lines = tokenized_lines(bytes)?;
    let n = lines.len();
    // Bounded by the input's size: the rows are checked only as they are read.
    let mut values =
        Vec::with_capacity((n.saturating_mul(n.saturating_sub(1)) / 2).min(bytes.len() / 2));
    for (i, (ln, toks)) in lines.iter().enumerate() {
        if toks.len() != n {
            return Err(perr(
                *ln,
                format!(
                    "row has {} entries, expected {n} (distance matrix must be square)",
                    toks.len()
                ),
            ));
        }
        for (j, t) in toks.iter().enumerate() {
            let v = parse_distance(t, *ln)?;
            if j < i {
                values.push(v);
            }
        }
    }
    Ok(ParsedInput::Lower { n, values })
}

fn parse_points(bytes: &[u8]) -> Result<ParsedInput, RipserError> {
    let lines = tokenized_lines(bytes)?;
    let dim = lines[0].1.len();
    // Bounded by the input's size: the rows are checked only as they are read.
    let mut coords = Vec::with_capacity(lines.len().saturating_mul(dim).min(bytes.len() / 2));
    for (ln, toks) in &lines {
        if toks.len() != dim {
            return Err(perr(
                *ln,
                format!("point has {} coordinates, expected {dim}", toks.len()),
            ));
        }
        for t in toks {
            coords.push(parse_value(t, *ln, "coordinate")?);
        }
    }
    Ok(ParsedInput::Points {
        n: lines.len(),
        dim,
        coords,
    })
}

fn parse_sparse(bytes: &[u8]) -> Result<ParsedInput, RipserError> {
    let lines = tokenized_lines(bytes)?;
    let mut edges = Vec::with_capacity(lines.len());
    let mut keyed: Vec<(usize, usize, f32, usize)> = Vec::with_capacity(lines.len());
    let mut n = 0usize;
    for (ln, toks) in &lines {
        if toks.len() != 3 {
            return Err(perr(
                *ln,
                format!("expected 3 entries 'i j d', found {}", toks.len()),
            ));
        }
        let idx = |t: &str| -> Result<usize, RipserError> {
            let v: usize = t
                .parse()
                .map_err(|_| perr(*ln, format!("'{}' is not a vertex index", truncate(t))))?;
            if v >= (1usize << 32) {
                return Err(perr(*ln, format!("vertex index {v} is too large")));
            }
            Ok(v)
        };
        let (i, j) = (idx(toks[0])?, idx(toks[1])?);
        let d = parse_distance(toks[2], *ln)?;
        n = n.max(i + 1).max(j + 1);
        if i != j {
            edges.push((i, j, d));
            keyed.push((i.min(j), i.max(j), d, *ln));
        }
    }
    // Duplicate edges must agree.
    keyed.sort_by_key(|a| (a.0, a.1, a.3));
    for w in keyed.windows(2) {
        if w[0].0 == w[1].0 && w[0].1 == w[1].1 && w[0].2 != w[1].2 {
            return Err(perr(
                w[1].3,
                format!(
                    "edge ({}, {}) listed again with a different length",
                    w[1].0, w[1].1
                ),
            ));
        }
    }
    Ok(ParsedInput::Sparse { n, edges })
}

fn read_i64(bytes: &[u8], at: usize) -> Result<i64, RipserError> {
    bytes
        .get(at..at + 8)
        .and_then(|s| <[u8; 8]>::try_from(s).ok())
        .map(i64::from_le_bytes)
        .ok_or_else(|| perr(at + 1, "unexpected end of DIPHA file"))
}

fn parse_dipha(bytes: &[u8]) -> Result<ParsedInput, RipserError> {
    if bytes.is_empty() {
        return Err(perr(1, "empty input"));
    }
    if read_i64(bytes, 0)? != 8_067_171_840 {
        return Err(perr(
            1,
            "input is not a Dipha file (magic number: 8067171840)",
        ));
    }
    if read_i64(bytes, 8)? != 7 {
        return Err(perr(
            9,
            "input is not a Dipha distance matrix (file type: 7)",
        ));
    }
    let n = read_i64(bytes, 16)?;
    if n <= 0 || n > (1 << 24) {
        return Err(perr(17, format!("invalid number of points {n}")));
    }
    let n = n as usize;
    let need = 24 + 8 * n * n;
    if bytes.len() != need {
        return Err(perr(
            bytes.len().min(need) + 1,
            format!(
                "DIPHA file has {} bytes, expected {need} for {n} points",
                bytes.len()
            ),
        ));
    }
    let mut values = Vec::with_capacity(n * (n - 1) / 2);
    for i in 0..n {
        for j in 0..i {
            let at = 24 + 8 * (i * n + j);
            let v = f64::from_bits(read_i64(bytes, at)? as u64) as f32;
            if v.is_nan() || v.is_infinite() || v < 0.0 {
                return Err(perr(at + 1, format!("invalid distance {v} at ({i}, {j})")));
            }
            values.push(if v == 0.0 { 0.0 } else { v });
        }
    }
    Ok(ParsedInput::Lower { n, values })
}

fn parse_binary(bytes: &[u8]) -> Result<ParsedInput, RipserError> {
    if bytes.is_empty() {
        return Err(perr(1, "empty input"));
    }
    if !bytes.len().is_multiple_of(4) {
        return Err(perr(
            bytes.len() + 1,
            "binary input length is not a multiple of 4 bytes",
        ));
    }
    let mut values = Vec::with_capacity(bytes.len() / 4);
    for (k, c) in bytes.chunks_exact(4).enumerate() {
        let v = f32::from_le_bytes([c[0], c[1], c[2], c[3]]);
        if v.is_nan() || v.is_infinite() || v < 0.0 {
            return Err(perr(4 * k + 1, format!("invalid distance {v} (value {k})")));
        }
        values.push(if v == 0.0 { 0.0 } else { v });
    }
    let n = triangular_n(values.len(), bytes.len())?;
    Ok(ParsedInput::Lower { n, values })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line_of(e: RipserError) -> usize {
        match e {
            RipserError::Parse { line, .. } => line,
            other => panic!("unexpected {other:?}"),
        }
    }

    #[test]
    fn lower_ok_and_errors() {
        let p = parse_input(b"\n1\n2,3\n", InputFormat::LowerDistance).unwrap();
        assert_eq!(
            p,
            ParsedInput::Lower {
                n: 3,
                values: vec![1.0, 2.0, 3.0]
            }
        );
        let p = parse_input(b"1 2 3", InputFormat::LowerDistance).unwrap();
        assert_eq!(
            p,
            ParsedInput::Lower {
                n: 3,
                values: vec![1.0, 2.0, 3.0]
            }
        );
        assert_eq!(
            line_of(parse_input(b"\n1\n2\n", InputFormat::LowerDistance).unwrap_err()),
            3
        );
        assert_eq!(
            line_of(parse_input(b"1\n2,x\n", InputFormat::LowerDistance).unwrap_err()),
            2
        );
        assert_eq!(
            line_of(parse_input(b"1\n2,-1\n", InputFormat::LowerDistance).unwrap_err()),
            2
        );
        assert_eq!(
            line_of(parse_input(b"1\n2,nan\n", InputFormat::LowerDistance).unwrap_err()),
            2
        );
        assert_eq!(
            line_of(parse_input(b"1 2", InputFormat::LowerDistance).unwrap_err()),
            1
        );
        assert!(parse_input(b"  \n\n", InputFormat::LowerDistance).is_err());
    }

    #[test]
    fn upper_full_points_sparse() {
        let p = parse_input(b"1,2\n3\n", InputFormat::UpperDistance).unwrap();
        // d(0,1)=1, d(0,2)=2, d(1,2)=3 -> lower order d(1,0), d(2,0), d(2,1)
        assert_eq!(
            p,
            ParsedInput::Lower {
                n: 3,
                values: vec![1.0, 2.0, 3.0]
            }
        );
        let p = parse_input(b"0 1 2\n1 0 3\n2 3 0\n", InputFormat::Distance).unwrap();
        assert_eq!(
            p,
            ParsedInput::Lower {
                n: 3,
                values: vec![1.0, 2.0, 3.0]
            }
        );
        assert_eq!(
            line_of(parse_input(b"0 1\n1 0 3\n", InputFormat::Distance).unwrap_err()),
            2
        );
        let p = parse_input(b"0,0\n1,0\n", InputFormat::PointCloud).unwrap();
        assert_eq!(
            p,
            ParsedInput::Points {
                n: 2,
                dim: 2,
                coords: vec![0.0, 0.0, 1.0, 0.0]
            }
        );
        assert_eq!(
            line_of(parse_input(b"0,0\n\n1\n", InputFormat::PointCloud).unwrap_err()),
            3
        );
        let p = parse_input(b"0 1 0.5\n2 1 1\n1 1 0\n", InputFormat::Sparse).unwrap();
        assert_eq!(
            p,
            ParsedInput::Sparse {
                n: 3,
                edges: vec![(0, 1, 0.5), (2, 1, 1.0)]
            }
        );
        assert_eq!(
            line_of(parse_input(b"0 1 0.5\n1 0 0.7\n", InputFormat::Sparse).unwrap_err()),
            2
        );
        assert_eq!(
            line_of(parse_input(b"0 1\n", InputFormat::Sparse).unwrap_err()),
            1
        );
        assert_eq!(
            line_of(parse_input(b"0 -1 2\n", InputFormat::Sparse).unwrap_err()),
            1
        );
    }

    #[test]
    fn binary_formats() {
        let mut b = Vec::new();
        for v in [1.0f32, 2.0, 3.0] {
            b.extend_from_slice(&v.to_le_bytes());
        }
        assert_eq!(
            parse_input(&b, InputFormat::Binary).unwrap(),
            ParsedInput::Lower {
                n: 3,
                values: vec![1.0, 2.0, 3.0]
            }
        );
        assert!(parse_input(&b[..5], InputFormat::Binary).is_err());
        let mut d = Vec::new();
        d.extend_from_slice(&8_067_171_840i64.to_le_bytes());
        d.extend_from_slice(&7i64.to_le_bytes());
        d.extend_from_slice(&2i64.to_le_bytes());
        for v in [0.0f64, 1.5, 1.5, 0.0] {
            d.extend_from_slice(&v.to_le_bytes());
        }
        assert_eq!(
            parse_input(&d, InputFormat::Dipha).unwrap(),
            ParsedInput::Lower {
                n: 2,
                values: vec![1.5]
            }
        );
        assert!(parse_input(&d[..30], InputFormat::Dipha).is_err());
        assert!(parse_input(b"garbage!garbage!", InputFormat::Dipha).is_err());
    }
}
