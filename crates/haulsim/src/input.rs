//! Reading signals and tables: CSV columns and NumPy `.npy` arrays, with errors that name the
//! file, row and column.

use std::path::Path;

use crate::bounded::{ReadProblem, TextReader, quote};
use crate::error::{Error, Result};

/// The error of a bounded read ([`crate::bounded`]) of `path`.
pub(crate) fn read_problem(path: &Path, p: ReadProblem) -> Error {
    match p {
        ReadProblem::Io(e) => Error::read(path, e),
        ReadProblem::NotAFile("a directory") => {
            Error::read(path, std::io::Error::from(std::io::ErrorKind::IsADirectory))
        }
        ReadProblem::LineTooLong { line, .. }
        | ReadProblem::Nul { line, .. }
        | ReadProblem::NotUtf8 { line, .. } => {
            // The message names the line itself.
            let _ = line;
            Error::input(path, p.to_string())
        }
        other => Error::input(path, other.to_string()),
    }
}

/// Opens an input file; a missing file, a directory, a device or an unreadable file is an
/// input error naming it.
pub(crate) fn open_input(path: &Path) -> Result<std::fs::File> {
    crate::bounded::open_input(path)
        .map(|(f, _)| f)
        .map_err(|p| read_problem(path, p))
}

/// Reads a whole UTF-8 text file of at most `limit` bytes (no NUL bytes); the errors name
/// the line. `what` and `hint` word the refusal of a larger file.
pub(crate) fn read_text(
    path: &Path,
    limit: u64,
    what: &'static str,
    hint: &'static str,
) -> Result<String> {
    crate::bounded::read_text(path, limit, what, hint).map_err(|p| read_problem(path, p))
}

/// What a table must satisfy beyond numbers in every cell: the file kind of its value ranges
/// ([`crate::plausibility::COLUMN_RANGES`]) and its time column (strictly increasing and
/// uniform, at least two rows: [`crate::bounded::TimeAxis`]).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct TableChecks {
    /// File kind for the value ranges (`loads`, `wheel inputs`).
    pub kind: Option<&'static str>,
    /// Name of the time column.
    pub time: Option<&'static str>,
}

/// A numeric CSV table: header names and columns of values.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct CsvTable {
    /// Column names, in file order (`1`, `2`, ... for a file without a header).
    pub headers: Vec<String>,
    /// Columns of values, one vector per header.
    pub columns: Vec<Vec<f64>>,
    /// Whether the file had a header line.
    pub has_header: bool,
    /// 1-based file line of each data row (comment lines are skipped).
    pub lines: Vec<usize>,
}

impl CsvTable {
    /// Index of a column by name.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.headers.iter().position(|h| h == name)
    }

    /// A column by name; an error lists the columns there are.
    pub fn column(&self, name: &str, path: &Path) -> Result<&[f64]> {
        self.index(name)
            .map(|i| self.columns[i].as_slice())
            .ok_or_else(|| missing_column(path, name, &self.headers))
    }
}

fn missing_column(path: &Path, name: &str, headers: &[String]) -> Error {
    Error::input_at(
        path,
        None,
        Some(&quote(name)),
        format!(
            "missing column `{}` (columns: {})",
            quote(name),
            quote(&headers.join(", "))
        ),
    )
}

/// Whether the header of a CSV is in the file, or its first row is already data.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Header {
    /// Line 1 is the header.
    Present,
    /// No header: columns are named `1`, `2`, ...
    Absent,
    /// A first row of numbers is data, anything else a header.
    Detect,
}

/// Reads the named columns (all when `None`) of a numeric CSV with a header, with `checks`.
pub(crate) fn read_csv_checked(
    path: &Path,
    wanted: Option<&[&str]>,
    checks: TableChecks,
) -> Result<CsvTable> {
    read_csv_checked_from(open_input(path)?, path, wanted, Header::Present, checks)
}

/// Whether `path` is a binary table file read through `haulsim-io`: Parquet or RPC-III by
/// its first bytes (`PAR1`, `FORMAT`), else by its extension (`.parquet`, `.pq`, `.rsp`,
/// `.rpc`, `.tim`; `haulsim_io::TableFormat::detect`); anything else is read as CSV. This is
/// the one dispatch of every table input (`fatigue --loads`, `simulate --wheel-inputs`,
/// `[road] profile`).
pub(crate) fn is_binary_table(path: &Path) -> bool {
    matches!(
        haulsim_io::TableFormat::detect(path),
        Ok(haulsim_io::TableFormat::Parquet | haulsim_io::TableFormat::Rpc3)
    )
}

/// Reads the named columns (all when `None`) of a table file: CSV as
/// [`read_csv_checked`], Parquet and RPC-III through [`stream_binary_table`].
pub(crate) fn read_table_checked(
    path: &Path,
    wanted: Option<&[&str]>,
    checks: TableChecks,
) -> Result<CsvTable> {
    if !is_binary_table(path) {
        return read_csv_checked(path, wanted, checks);
    }
    let mut headers = Vec::new();
    let mut columns: Vec<Vec<f64>> = Vec::new();
    stream_binary_table(path, wanted, checks, |names, _, cols| {
        if headers.is_empty() {
            headers = names.to_vec();
            columns = vec![Vec::new(); cols.len()];
        }
        for (c, v) in columns.iter_mut().zip(cols) {
            c.extend_from_slice(v);
        }
        Ok(())
    })?;
    Ok(CsvTable {
        headers,
        columns,
        has_header: true,
        lines: Vec::new(),
    })
}

/// Streams the named columns (all when `None`) of a Parquet or RPC-III file through
/// `haulsim-io`, one chunk (at most 65,536 rows) at a time, with the checks of the CSV
/// reader: the columns present, every value finite and in the range of its column, the
/// time column strictly increasing and uniform (relative tolerance 1e-6), at least two
/// rows. `f` gets the picked names, the index of the chunk's first row and its columns.
/// The rows of a binary file are data rows, not lines: the errors carry no line, their
/// message names the data row. Memory: one chunk, whatever the length of the file.
pub(crate) fn stream_binary_table(
    path: &Path,
    wanted: Option<&[&str]>,
    checks: TableChecks,
    mut f: impl FnMut(&[String], u64, &[&[f64]]) -> Result<()>,
) -> Result<u64> {
    open_input(path)?;
    let io = |e: haulsim_io::IoError| match e {
        haulsim_io::IoError::MissingColumn {
            path,
            column,
            available,
        } => missing_column(&path, &column, &available),
        other => crate::table_sink::io_error(other),
    };
    let mut src = haulsim_io::open_table(path).map_err(io)?;
    let names = src.schema().names().to_vec();
    let pick: Vec<usize> = match wanted {
        None => (0..names.len()).collect(),
        Some(w) => w
            .iter()
            .map(|n| {
                src.schema()
                    .index(n)
                    .ok_or_else(|| missing_column(path, n, &names))
            })
            .collect::<Result<_>>()?,
    };
    let picked: Vec<String> = pick.iter().map(|&i| names[i].clone()).collect();
    let validation = haulsim_io::Validation {
        required: Vec::new(),
        time: checks.time.map(|t| haulsim_io::TimeAxis {
            column: t.to_string(),
            rel_tol: 1e-6,
        }),
        min_rows: 2,
    };
    let mut validator = haulsim_io::Validator::new(src.schema(), &validation, path).map_err(io)?;
    let mut start = 0u64;
    while let Some(ch) = src.next_chunk().map_err(io)? {
        validator.check(&ch, None).map_err(io)?;
        if let Some(kind) = checks.kind {
            for &i in &pick {
                for (r, &v) in ch.column(i).iter().enumerate() {
                    if let Err(m) = crate::plausibility::check_column_value(kind, &names[i], v) {
                        return Err(Error::input_at(
                            path,
                            None,
                            Some(&quote(&names[i])),
                            format!("data row {}: {m}", start + r as u64 + 1),
                        ));
                    }
                }
            }
        }
        let cols: Vec<&[f64]> = pick.iter().map(|&i| ch.column(i)).collect();
        f(&picked, start, &cols)?;
        start += ch.rows() as u64;
    }
    validator.finish().map_err(io)?;
    Ok(start)
}

/// Reads a numeric CSV whose header may be absent.
pub(crate) fn read_csv_header(path: &Path, header: Header) -> Result<CsvTable> {
    read_csv_from(open_input(path)?, path, None, header)
}

fn is_number(s: &str) -> bool {
    s.trim().parse::<f64>().is_ok()
}

pub(crate) fn read_csv_from<R: std::io::Read>(
    r: R,
    path: &Path,
    wanted: Option<&[&str]>,
    header: Header,
) -> Result<CsvTable> {
    read_csv_checked_from(r, path, wanted, header, TableChecks::default())
}

/// The reader behind every CSV input: text through [`TextReader`] (no NUL byte, lines of
/// at most [`crate::bounded::MAX_LINE_BYTES`]), unique column names, every cell a finite
/// number in the range of its column, the time column checked; errors name the file line
/// and the column and quote at most 200 characters of the input.
pub(crate) fn read_csv_checked_from<R: std::io::Read>(
    r: R,
    path: &Path,
    wanted: Option<&[&str]>,
    header: Header,
    checks: TableChecks,
) -> Result<CsvTable> {
    let r = TextReader::new(r);
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .has_headers(false)
        .flexible(true)
        .from_reader(r);
    let mut rec = csv::StringRecord::new();
    let row_error = |e: csv::Error, fallback: usize| -> Error {
        let row = e.position().map_or(fallback, |p| p.line() as usize);
        match e.kind() {
            csv::ErrorKind::Utf8 { .. } => Error::input_at(path, Some(row), None, "not UTF-8 text"),
            csv::ErrorKind::Io(io) => match ReadProblem::from_io(io) {
                Some(p) => Error::input(path, p.to_string()),
                None => Error::read(path, std::io::Error::new(io.kind(), io.to_string())),
            },
            _ => Error::input_at(path, Some(row), None, quote(&e.to_string())),
        }
    };
    let first = match rdr.read_record(&mut rec) {
        Ok(true) => Some(rec.clone()),
        Ok(false) => None,
        Err(e) => return Err(row_error(e, 1)),
    };
    let Some(first) = first else {
        return Err(Error::input(path, "empty file: expected a header line"));
    };
    let first_line = first.position().map_or(1, |p| p.line() as usize);
    let has_header = match header {
        Header::Present => true,
        Header::Absent => false,
        Header::Detect => !first.iter().all(is_number),
    };
    let headers: Vec<String> = if has_header {
        first.iter().map(|s| s.to_string()).collect()
    } else {
        (1..=first.len()).map(|i| i.to_string()).collect()
    };
    if headers.is_empty() || headers.iter().all(|h| h.is_empty()) {
        return Err(Error::input(path, "empty file: expected a header line"));
    }
    if has_header {
        crate::bounded::unique_headers(&headers)
            .map_err(|m| Error::input_at(path, Some(first_line), None, m))?;
    }
    let pick: Vec<usize> = match wanted {
        None => (0..headers.len()).collect(),
        Some(w) => w
            .iter()
            .map(|name| {
                headers
                    .iter()
                    .position(|h| h == name)
                    .ok_or_else(|| missing_column(path, name, &headers))
            })
            .collect::<Result<_>>()?,
    };
    let time_index = checks
        .time
        .and_then(|t| pick.iter().position(|&i| headers[i] == t));
    let mut axis = crate::bounded::TimeAxis::new();
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); pick.len()];
    let mut lines = Vec::new();
    let mut push = |rec: &csv::StringRecord, row: usize| -> Result<()> {
        if rec.len() != headers.len() {
            return Err(Error::input_at(
                path,
                Some(row),
                None,
                format!(
                    "{} fields, expected {} ({})",
                    rec.len(),
                    headers.len(),
                    quote(&headers.join(", "))
                ),
            ));
        }
        for (k, &i) in pick.iter().enumerate() {
            let cell = rec.get(i).unwrap_or("");
            let v: f64 = cell.parse().map_err(|_| {
                Error::input_at(
                    path,
                    Some(row),
                    Some(&quote(&headers[i])),
                    format!("`{}` is not a number", quote(cell)),
                )
            })?;
            if !v.is_finite() {
                return Err(Error::input_at(
                    path,
                    Some(row),
                    Some(&quote(&headers[i])),
                    format!("{} is not a finite number", quote(cell)),
                ));
            }
            if let Some(kind) = checks.kind {
                crate::plausibility::check_column_value(kind, &headers[i], v)
                    .map_err(|m| Error::input_at(path, Some(row), Some(&quote(&headers[i])), m))?;
            }
            if time_index == Some(k) {
                axis.push(v, row).map_err(|p| {
                    Error::input_at(path, p.line(), Some(&headers[i]), p.to_string())
                })?;
            }
            columns[k].push(v);
        }
        lines.push(row);
        Ok(())
    };
    if !has_header {
        push(&first, first_line)?;
    }
    let mut last_line = first_line;
    loop {
        match rdr.read_record(&mut rec) {
            Ok(false) => break,
            Ok(true) => {}
            Err(e) => return Err(row_error(e, last_line + 1)),
        }
        let row = rec.position().map_or(last_line + 1, |p| p.line() as usize);
        last_line = row;
        push(&rec, row)?;
    }
    if let Some(t) = checks.time {
        if time_index.is_none() {
            return Err(missing_column(path, t, &headers));
        }
        axis.finish()
            .map_err(|p| Error::input_at(path, None, Some(t), p.to_string()))?;
    }
    let headers = pick.iter().map(|&i| headers[i].clone()).collect();
    Ok(CsvTable {
        headers,
        columns,
        has_header,
        lines,
    })
}

/// Element type of a `.npy` array: 4- or 8-byte IEEE float, little- or big-endian.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct NpyFloat {
    /// Bytes per element (4 or 8).
    pub size: usize,
    /// Big-endian (`>`) storage.
    pub big_endian: bool,
}

impl NpyFloat {
    #[inline]
    fn decode(self, b: &[u8]) -> f64 {
        match (self.size, self.big_endian) {
            (4, false) => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            (4, true) => f32::from_be_bytes([b[0], b[1], b[2], b[3]]) as f64,
            (_, false) => f64::from_le_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]),
            (_, true) => f64::from_be_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]),
        }
    }
}

/// Streams a 1-D float `.npy` file in chunks of at most `chunk` values, with bounded
/// memory. The header and the file length are checked before the first chunk is handed on.
pub(crate) fn stream_npy(
    path: &Path,
    chunk: usize,
    mut f: impl FnMut(&[f64]) -> Result<()>,
) -> Result<usize> {
    use std::io::{Read, Seek, SeekFrom};
    let bad = |m: String| Error::input(path, format!("malformed .npy: {m}"));
    let mut file = open_input(path)?;
    let len = file.metadata().map_err(|e| Error::read(path, e))?.len();
    let mut head = vec![0u8; 12];
    let got = read_full(&mut file, &mut head).map_err(|e| Error::read(path, e))?;
    head.truncate(got);
    let hlen = header_length(&head).map_err(bad)?;
    // The header length comes from the file: check it against the file before allocating.
    crate::bounded::check_npy_sizes(len, hlen as u64, None).map_err(bad)?;
    let mut header = vec![0u8; hlen];
    file.seek(SeekFrom::Start(0))
        .map_err(|e| Error::read(path, e))?;
    let got = read_full(&mut file, &mut header).map_err(|e| Error::read(path, e))?;
    header.truncate(got);
    let (offset, n, dtype) = parse_npy_header(&header).map_err(bad)?;
    crate::bounded::check_npy_sizes(len, offset as u64, Some((n as u64, dtype.size as u64)))
        .map_err(bad)?;
    file.seek(SeekFrom::Start(offset as u64))
        .map_err(|e| Error::read(path, e))?;
    let mut reader = std::io::BufReader::with_capacity(1 << 20, file);
    let chunk = chunk.max(1);
    let mut bytes = vec![0u8; dtype.size * chunk];
    let mut vals = Vec::with_capacity(chunk);
    let mut done = 0usize;
    while done < n {
        let m = chunk.min(n - done);
        reader
            .read_exact(&mut bytes[..dtype.size * m])
            .map_err(|e| Error::read(path, e))?;
        vals.clear();
        for (k, c) in bytes[..dtype.size * m].chunks_exact(dtype.size).enumerate() {
            let v = dtype.decode(c);
            if v.is_nan() {
                return Err(bad(format!("element {} is NaN", done + k)));
            }
            vals.push(v);
        }
        f(&vals)?;
        done += m;
    }
    Ok(n)
}

fn read_full(r: &mut impl std::io::Read, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut got = 0;
    while got < buf.len() {
        match r.read(&mut buf[got..])? {
            0 => break,
            k => got += k,
        }
    }
    Ok(got)
}

/// Total header length (magic, version, length field and header text) of `.npy` bytes.
fn header_length(bytes: &[u8]) -> std::result::Result<usize, String> {
    if bytes.len() < 10 || &bytes[..6] != b"\x93NUMPY" {
        return Err("missing the \\x93NUMPY magic string".into());
    }
    match bytes[6] {
        1 => Ok(10 + u16::from_le_bytes([bytes[8], bytes[9]]) as usize),
        2 | 3 => {
            if bytes.len() < 12 {
                return Err("truncated header".into());
            }
            Ok(12 + u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize)
        }
        v => Err(format!("unsupported format version {v}")),
    }
}

/// Parses a `.npy` header of a 1-D float array: (data offset, number of elements, dtype).
fn parse_npy_header(bytes: &[u8]) -> std::result::Result<(usize, usize, NpyFloat), String> {
    let end = header_length(bytes)?;
    let start = if bytes[6] == 1 { 10 } else { 12 };
    let header = bytes.get(start..end).ok_or("truncated header")?;
    let header = std::str::from_utf8(header).map_err(|_| "header is not text")?;
    let field = |name: &str| -> std::result::Result<String, String> {
        let key = format!("'{name}':");
        let i = header.find(&key).ok_or(format!("header has no '{name}'"))?;
        Ok(header[i + key.len()..].trim_start().to_string())
    };
    let descr = field("descr")?;
    let d: String = descr
        .trim_start_matches('\'')
        .chars()
        .take_while(|c| *c != '\'')
        .collect();
    let dtype = match d.as_str() {
        "<f4" => NpyFloat {
            size: 4,
            big_endian: false,
        },
        ">f4" => NpyFloat {
            size: 4,
            big_endian: true,
        },
        "<f8" => NpyFloat {
            size: 8,
            big_endian: false,
        },
        ">f8" => NpyFloat {
            size: 8,
            big_endian: true,
        },
        other => {
            return Err(format!(
                "dtype '{other}' is not supported: expected float32 or float64 of either byte order ('<f4', '>f4', '<f8', '>f8'); convert with numpy: x.astype('<f8')"
            ));
        }
    };
    let shape = field("shape")?;
    let inner = shape
        .strip_prefix('(')
        .and_then(|s| s.split(')').next())
        .ok_or("shape is not a tuple")?;
    let dims: Vec<&str> = inner
        .split(',')
        .map(|s| s.trim())
        .filter(|s| !s.is_empty())
        .collect();
    if dims.len() != 1 {
        return Err(format!("shape ({inner}) is not 1-D"));
    }
    // A 1-D array is laid out the same in C and Fortran order, so fortran_order is moot.
    let n: usize = dims[0]
        .parse()
        .map_err(|_| format!("shape ({inner}) is not a number"))?;
    Ok((end, n, dtype))
}

/// Parses `.npy` bytes holding a 1-D float32 or float64 array.
#[cfg(test)]
pub(crate) fn parse_npy(bytes: &[u8]) -> std::result::Result<Vec<f64>, String> {
    let (end, n, dtype) = parse_npy_header(bytes)?;
    let data = &bytes[end..];
    let need = n.checked_mul(dtype.size).ok_or("array too large")?;
    if data.len() != need {
        return Err(format!(
            "{n} elements need {need} data bytes, file has {}",
            data.len()
        ));
    }
    let mut out = Vec::with_capacity(n);
    for (i, c) in data.chunks_exact(dtype.size).enumerate() {
        let v = dtype.decode(c);
        if v.is_nan() {
            return Err(format!("element {i} is NaN"));
        }
        out.push(v);
    }
    Ok(out)
}

/// Writes a 1-D float64 array as `.npy` (version 1.0) bytes.
#[cfg(test)]
pub(crate) fn npy_bytes(x: &[f64]) -> Vec<u8> {
    npy_bytes_as(x, "<f8")
}

/// Writes a 1-D array as `.npy` (version 1.0) bytes of dtype `<f8`, `>f8`, `<f4` or `>f4`.
#[cfg(test)]
pub(crate) fn npy_bytes_as(x: &[f64], descr: &str) -> Vec<u8> {
    let mut header = format!(
        "{{'descr': '{descr}', 'fortran_order': False, 'shape': ({},), }}",
        x.len()
    );
    // Pad so that the data starts on a 64-byte boundary, ending the header with '\n'.
    let total = 10 + header.len() + 1;
    let pad = (64 - total % 64) % 64;
    header.push_str(&" ".repeat(pad));
    header.push('\n');
    let mut out = Vec::with_capacity(10 + header.len() + 8 * x.len());
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    for v in x {
        match descr {
            "<f4" => out.extend_from_slice(&(*v as f32).to_le_bytes()),
            ">f4" => out.extend_from_slice(&(*v as f32).to_be_bytes()),
            ">f8" => out.extend_from_slice(&v.to_be_bytes()),
            _ => out.extend_from_slice(&v.to_le_bytes()),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn npy_roundtrip_and_errors() {
        let x = vec![1.0, -2.5, 3.25];
        assert_eq!(parse_npy(&npy_bytes(&x)).unwrap(), x);
        assert_eq!(parse_npy(&npy_bytes(&[])).unwrap(), Vec::<f64>::new());
        // float32 and big-endian arrays (values exact in float32).
        for d in ["<f4", ">f4", ">f8"] {
            assert_eq!(parse_npy(&npy_bytes_as(&x, d)).unwrap(), x, "{d}");
        }
        let mut b = npy_bytes(&x);
        b.pop();
        assert!(parse_npy(&b).unwrap_err().contains("data bytes"));
        assert!(parse_npy(b"hello world").unwrap_err().contains("magic"));
        // Edit the header in place (same length) to make other dtypes and shapes.
        let edit = |from: &str, to: &str| {
            let mut b = npy_bytes(&x);
            let pos = b
                .windows(from.len())
                .position(|w| w == from.as_bytes())
                .unwrap();
            b[pos..pos + from.len()].copy_from_slice(to.as_bytes());
            b
        };
        let e = parse_npy(&edit("<f8", "<i8")).unwrap_err();
        assert!(
            e.contains("'<i8'") && e.contains("float32 or float64"),
            "{e}"
        );
        assert!(
            parse_npy(&edit("(3,), ", "(3,1),"))
                .unwrap_err()
                .contains("1-D")
        );
        // Streaming gives the same values in chunks of any size.
        let dir = std::env::temp_dir().join(format!("haulsim-npy-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("x.npy");
        let y: Vec<f64> = (0..1000).map(|i| (i as f64).sin()).collect();
        std::fs::write(&p, npy_bytes(&y)).unwrap();
        for chunk in [1, 7, 1000, 4096] {
            let mut got = Vec::new();
            let n = stream_npy(&p, chunk, |c| {
                got.extend_from_slice(c);
                Ok(())
            })
            .unwrap();
            assert_eq!((n, &got), (1000, &y));
        }
        // float32 streams as the exact f64 of each float32.
        std::fs::write(&p, npy_bytes_as(&y, ">f4")).unwrap();
        let mut got = Vec::new();
        stream_npy(&p, 64, |c| {
            got.extend_from_slice(c);
            Ok(())
        })
        .unwrap();
        let want: Vec<f64> = y.iter().map(|v| *v as f32 as f64).collect();
        assert_eq!(got, want);
        let mut short = npy_bytes(&y);
        short.truncate(short.len() - 8);
        std::fs::write(&p, &short).unwrap();
        assert!(stream_npy(&p, 64, |_| Ok(())).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
        // Never panics on truncations of a valid file.
        let good = npy_bytes(&x);
        for n in 0..good.len() {
            let _ = parse_npy(&good[..n]);
        }
    }

    #[test]
    fn csv_errors_name_row_and_column() {
        let p = Path::new("in.csv");
        let rd = |s: &str, w: Option<&[&str]>| read_csv_from(s.as_bytes(), p, w, Header::Present);
        let t = rd("# c\na,b\n1,2\n3,4\n", None).unwrap();
        assert_eq!(t.columns, vec![vec![1.0, 3.0], vec![2.0, 4.0]]);
        let e = rd("a,b\n1,2\n3,x\n", None).unwrap_err();
        assert!(e.to_string().contains("line 3, column `b`"), "{e}");
        let e = rd("a,b\n1,NaN\n", None).unwrap_err();
        assert!(e.to_string().contains("not a finite"), "{e}");
        let e = rd("a,b\n1\n", None).unwrap_err();
        assert!(e.to_string().contains("line 2"), "{e}");
        let e = rd("a,b\n1,2\n", Some(&["c"])).unwrap_err();
        assert!(e.to_string().contains("missing column `c`"), "{e}");
        let e = rd("", None).unwrap_err();
        assert!(e.is_input_error());
        let e = read_csv_from(&b"a,b\n1,\xff\n"[..], p, None, Header::Present).unwrap_err();
        assert!(
            e.to_string().contains("UTF-8") && e.to_string().contains("line 2"),
            "{e}"
        );
    }

    #[test]
    fn headerless_numeric_csv_keeps_its_first_sample() {
        let p = Path::new("in.csv");
        let t = read_csv_from("1.5\n-2\n3\n".as_bytes(), p, None, Header::Detect).unwrap();
        assert!(!t.has_header);
        assert_eq!(t.columns, vec![vec![1.5, -2.0, 3.0]]);
        let t = read_csv_from("x\n1\n".as_bytes(), p, None, Header::Detect).unwrap();
        assert!(t.has_header);
        assert_eq!(t.columns, vec![vec![1.0]]);
        // Forced: a non-numeric first row is then an error naming it.
        let e = read_csv_from("x\n1\n".as_bytes(), p, None, Header::Absent).unwrap_err();
        assert!(e.to_string().contains("line 1"), "{e}");
    }
}
