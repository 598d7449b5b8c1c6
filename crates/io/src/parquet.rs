//! Parquet through the `parquet` crate's column API (no Arrow).
//!
//! Written files: one `REQUIRED DOUBLE` column per channel (no logical type), data pages v1
//! (`PARQUET_1_0` writer version), `PLAIN` encoding (dictionary off), column-chunk min/max
//! statistics, the chosen codec (Snappy by default; ZSTD with the `zstd` feature), row groups of
//! [`ParquetOptions::row_group_rows`] rows, and the table's metadata in the footer's key-value
//! metadata. That is the baseline every reader handles: pandas/pyarrow, polars, DuckDB,
//! MATLAB's `parquetread`, Spark.
//!
//! Parquet's own page checksums are optional and the `parquet` crate does not write them, so
//! a flipped bit inside a value would read back silently. The writer therefore adds the
//! footer key [`CRC_KEY`]: for each column the CRC-32 (IEEE) of its name, a NUL byte and its
//! values (little-endian bytes, row order), then one CRC-32 of the other key-value entries
//! (`key NUL value NUL`, in order); 8 hex digits each, comma-separated. The reader checks
//! the names and metadata on open and the values when the last row has been read; other
//! readers ignore the key.
//!
//! [`write_columns`] writes a whole in-memory table of typed columns in the same layout:
//! DOUBLE (NaN and infinities kept), INT64 (signed, or unsigned through the logical type
//! `INTEGER(64, false)`), BOOLEAN and UTF-8 text (`BYTE_ARRAY`, logical type `STRING`), all
//! REQUIRED. Its [`CRC_KEY`] covers numbers and booleans as the f64 values the reader reads
//! and text as each value's 4-byte little-endian length and UTF-8 bytes.
//!
//! The reader takes any flat file whose columns are DOUBLE, FLOAT, INT32, INT64 or BOOLEAN
//! (converted to f64; INT64 must stay within ±2^53), REQUIRED or OPTIONAL without nulls.
//! pandas' `__index_level_N__` index columns are skipped. Chunks are streamed: at most
//! `chunk_rows` rows of every column are decoded at a time, whatever the row-group size.

use std::fs::File;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use parquet::basic::{
    Compression as PqCompression, Encoding, LogicalType, Repetition, Type as PhysicalType,
    ZstdLevel,
};
use parquet::column::reader::ColumnReader;
use parquet::data_type::{BoolType, ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::{EnabledStatistics, WriterProperties, WriterVersion};
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;

use crate::atomic::{AtomicFile, Destination};
use crate::error::{IoError, Result, RowRef};
use crate::table::{Chunk, Metadata, Schema, TableSink, TableSource, check_finite, check_width};

const FORMAT: &str = "Parquet";

/// Footer key of the per-column CRC-32 values (see the module documentation).
pub const CRC_KEY: &str = "haulsim_io.crc32";

/// Compression codec of written files.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Compression {
    /// No compression.
    None,
    /// Snappy (the default: fastest to write and read; 15 % smaller on loads-like f64 data,
    /// much more with `significant_bits` and byte-stream-split).
    Snappy,
    /// Zstandard at the given level (1 = fastest; 1..=22). Needs the crate feature `zstd`
    /// (off by default).
    Zstd(i32),
}

/// Options of [`ParquetWriter`].
#[derive(Debug, Clone, PartialEq)]
pub struct ParquetOptions {
    /// Rows per row group (the writer buffers one row group: `rows × channels × 8` bytes).
    pub row_group_rows: usize,
    /// Codec.
    pub compression: Compression,
    /// Use the `BYTE_STREAM_SPLIT` encoding instead of `PLAIN` (smaller after compression,
    /// read by pyarrow ≥ 2, polars, DuckDB ≥ 1.1; not by every reader, so off by default).
    pub byte_stream_split: bool,
    /// Lossy option: keep this many of the 52 fraction bits of each value, rounded to
    /// nearest (ties to even); the relative error is at most `2^-(bits+1)` for normal
    /// values. `None` (default) stores every value exactly. 30 bits (error ≤ 4.7e-10) are
    /// more precise than 9 significant decimal digits (error ≤ 5e-9); with
    /// `byte_stream_split` the zeroed low bytes then compress away.
    pub significant_bits: Option<u32>,
    /// With `significant_bits`: keep the first column (the time or position axis, `t_s` or
    /// `x_m`, whose uniform step readers check) exact. Default true.
    pub exact_axis: bool,
}

/// `v` rounded to `keep` fraction bits (ties to even); `v` itself when rounding would
/// overflow to infinity.
#[inline]
pub fn round_fraction_bits(v: f64, keep: u32) -> f64 {
    if keep >= 52 {
        return v;
    }
    let drop = 52 - keep;
    let u = v.to_bits();
    let lsb = (u >> drop) & 1;
    let half = 1u64 << (drop - 1);
    let r = (u + half - 1 + lsb) & !((1u64 << drop) - 1);
    let f = f64::from_bits(r);
    if f.is_finite() { f } else { v }
}

impl Default for ParquetOptions {
    fn default() -> Self {
        ParquetOptions {
            row_group_rows: 1 << 16,
            compression: Compression::Snappy,
            byte_stream_split: false,
            significant_bits: None,
            exact_axis: true,
        }
    }
}

fn pq_err(path: &Path, e: parquet::errors::ParquetError) -> IoError {
    match e {
        parquet::errors::ParquetError::External(inner) => {
            match inner.downcast::<std::io::Error>() {
                // A read that ends early or finds bytes it cannot decode is the file's content
                // (a truncated or corrupt file), not the operating system refusing the read.
                Ok(io)
                    if matches!(
                        io.kind(),
                        std::io::ErrorKind::UnexpectedEof | std::io::ErrorKind::InvalidData
                    ) =>
                {
                    let why = if io.kind() == std::io::ErrorKind::UnexpectedEof {
                        "the file ends inside a page or its metadata (truncated?)"
                    } else {
                        "bytes that do not decode"
                    };
                    IoError::malformed(path, FORMAT, format!("{why}: {io}"))
                }
                Ok(io) => IoError::io(path, *io),
                Err(other) => IoError::malformed(path, FORMAT, other.to_string()),
            }
        }
        other => IoError::malformed(path, FORMAT, other.to_string()),
    }
}

/// The writer properties shared by [`ParquetWriter`] and [`write_columns`]: data pages v1,
/// no dictionary, column-chunk statistics, the codec and row-group size of `options`, the
/// key-value `metadata` (the caller sets the encoding).
fn writer_properties(
    options: &ParquetOptions,
    metadata: &Metadata,
    path: &Path,
) -> Result<parquet::file::properties::WriterPropertiesBuilder> {
    if options.row_group_rows == 0 {
        return Err(IoError::usage(path, "row_group_rows must be at least 1"));
    }
    if let Some(b) = options.significant_bits
        && !(1..=52).contains(&b)
    {
        return Err(IoError::usage(
            path,
            format!("significant_bits {b}: expected 1..=52"),
        ));
    }
    let compression = match options.compression {
        Compression::None => PqCompression::UNCOMPRESSED,
        Compression::Snappy => PqCompression::SNAPPY,
        Compression::Zstd(_) if !cfg!(feature = "zstd") => {
            return Err(IoError::usage(
                path,
                "ZSTD compression needs the `zstd` feature of haulsim-io",
            ));
        }
        Compression::Zstd(l) => PqCompression::ZSTD(
            ZstdLevel::try_new(l).map_err(|e| IoError::usage(path, e.to_string()))?,
        ),
    };
    let kv: Vec<KeyValue> = metadata
        .entries()
        .iter()
        .map(|(k, v)| KeyValue::new(k.clone(), v.clone()))
        .collect();
    Ok(WriterProperties::builder()
        .set_writer_version(WriterVersion::PARQUET_1_0)
        .set_dictionary_enabled(false)
        .set_compression(compression)
        .set_statistics_enabled(EnabledStatistics::Chunk)
        .set_max_row_group_row_count(Some(options.row_group_rows))
        .set_created_by(format!(
            "haulsim-io {} (parquet-rs)",
            env!("CARGO_PKG_VERSION")
        ))
        .set_key_value_metadata((!kv.is_empty()).then_some(kv)))
}

/// Streaming Parquet writer (a [`TableSink`]).
pub struct ParquetWriter<D: Destination + Send> {
    inner: Option<SerializedFileWriter<D>>,
    schema: Schema,
    path: PathBuf,
    group: Chunk,
    row_group_rows: usize,
    rows: u64,
    crc: Vec<crc32fast::Hasher>,
    meta_crc: u32,
    keep_bits: Option<u32>,
    exact_axis: bool,
}

/// A hasher that has seen `name` and a NUL byte.
fn crc_named(name: &str) -> crc32fast::Hasher {
    let mut h = crc32fast::Hasher::new();
    h.update(name.as_bytes());
    h.update(&[0]);
    h
}

/// CRC-32 of the key-value entries other than [`CRC_KEY`].
fn crc_metadata<'a>(entries: impl Iterator<Item = (&'a str, &'a str)>) -> u32 {
    let mut h = crc32fast::Hasher::new();
    for (k, v) in entries.filter(|(k, _)| *k != CRC_KEY) {
        h.update(k.as_bytes());
        h.update(&[0]);
        h.update(v.as_bytes());
        h.update(&[0]);
    }
    h.finalize()
}

/// Feeds the little-endian bytes of `values` to `h`.
fn crc_update(h: &mut crc32fast::Hasher, values: &[f64]) {
    let mut buf = [0u8; 8 * 512];
    for part in values.chunks(512) {
        for (b, v) in buf.chunks_exact_mut(8).zip(part) {
            b.copy_from_slice(&v.to_le_bytes());
        }
        h.update(&buf[..part.len() * 8]);
    }
}

impl ParquetWriter<AtomicFile> {
    /// Creates `path` (under a temporary name until [`TableSink::finish`]).
    pub fn create(
        path: &Path,
        schema: Schema,
        metadata: &Metadata,
        options: &ParquetOptions,
    ) -> Result<ParquetWriter<AtomicFile>> {
        let f = AtomicFile::create(path)?;
        ParquetWriter::new(f, schema, metadata, options, path)
    }
}

impl<D: Destination + Send> ParquetWriter<D> {
    /// A writer into `dest`; `path` names the file in errors.
    pub fn new(
        dest: D,
        schema: Schema,
        metadata: &Metadata,
        options: &ParquetOptions,
        path: &Path,
    ) -> Result<ParquetWriter<D>> {
        let fields = schema
            .names()
            .iter()
            .map(|n| {
                Type::primitive_type_builder(n, PhysicalType::DOUBLE)
                    .with_repetition(Repetition::REQUIRED)
                    .build()
                    .map(Arc::new)
            })
            .collect::<parquet::errors::Result<Vec<_>>>()
            .map_err(|e| pq_err(path, e))?;
        let root = Type::group_type_builder("schema")
            .with_fields(fields)
            .build()
            .map_err(|e| pq_err(path, e))?;
        let props = writer_properties(options, metadata, path)?
            .set_encoding(if options.byte_stream_split {
                Encoding::BYTE_STREAM_SPLIT
            } else {
                Encoding::PLAIN
            })
            .build();
        let inner = SerializedFileWriter::new(dest, Arc::new(root), Arc::new(props))
            .map_err(|e| pq_err(path, e))?;
        let n = schema.len();
        let cap = options.row_group_rows.min(1 << 20);
        let crc = schema.names().iter().map(|n| crc_named(n)).collect();
        Ok(ParquetWriter {
            inner: Some(inner),
            schema,
            path: path.to_path_buf(),
            group: Chunk::with_capacity(n, cap),
            row_group_rows: options.row_group_rows,
            rows: 0,
            crc,
            keep_bits: options.significant_bits.filter(|&b| b < 52),
            exact_axis: options.exact_axis,
            meta_crc: crc_metadata(
                metadata
                    .entries()
                    .iter()
                    .map(|(k, v)| (k.as_str(), v.as_str())),
            ),
        })
    }

    /// Rows accepted so far.
    pub fn rows_written(&self) -> u64 {
        self.rows
    }

    fn flush_group(&mut self) -> Result<()> {
        if self.group.is_empty() {
            return Ok(());
        }
        let path = &self.path;
        let w = self
            .inner
            .as_mut()
            .ok_or_else(|| IoError::usage(path, "write after finish"))?;
        if let Some(b) = self.keep_bits {
            let first = usize::from(self.exact_axis);
            for c in first..self.group.ncols() {
                for v in self.group.column_mut(c) {
                    *v = round_fraction_bits(*v, b);
                }
            }
        }
        for (h, c) in self.crc.iter_mut().zip(self.group.columns()) {
            crc_update(h, c);
        }
        let mut rg = w.next_row_group().map_err(|e| pq_err(path, e))?;
        for c in 0..self.group.ncols() {
            let mut col = rg
                .next_column()
                .map_err(|e| pq_err(path, e))?
                .ok_or_else(|| IoError::usage(path, "fewer Parquet columns than channels"))?;
            col.typed::<DoubleType>()
                .write_batch(self.group.column(c), None, None)
                .map_err(|e| pq_err(path, e))?;
            col.close().map_err(|e| pq_err(path, e))?;
        }
        rg.close().map_err(|e| pq_err(path, e))?;
        self.group.clear();
        Ok(())
    }
}

impl<D: Destination + Send> TableSink for ParquetWriter<D> {
    fn schema(&self) -> &Schema {
        &self.schema
    }

    fn write_chunk(&mut self, chunk: &Chunk) -> Result<()> {
        if self.inner.is_none() {
            return Err(IoError::usage(&self.path, "write after finish"));
        }
        check_width(chunk, &self.schema, &self.path)?;
        check_finite(chunk, &self.schema, self.rows + 1, &self.path)?;
        let mut start = 0;
        while start < chunk.rows() {
            let room = self.row_group_rows - self.group.rows();
            let end = (start + room).min(chunk.rows());
            if start == 0 && end == chunk.rows() {
                self.group.append(chunk);
            } else {
                let part = Chunk::from_columns(
                    chunk
                        .columns()
                        .iter()
                        .map(|c| c[start..end].to_vec())
                        .collect(),
                )
                .expect("equal lengths");
                self.group.append(&part);
            }
            start = end;
            if self.group.rows() >= self.row_group_rows {
                self.flush_group()?;
            }
        }
        self.rows += chunk.rows() as u64;
        Ok(())
    }

    fn finish(&mut self) -> Result<()> {
        if self.inner.is_none() {
            return Err(IoError::usage(&self.path, "finish called twice"));
        }
        self.flush_group()?;
        let mut crc: Vec<String> = self
            .crc
            .iter()
            .map(|h| format!("{:08x}", h.clone().finalize()))
            .collect();
        crc.push(format!("{:08x}", self.meta_crc));
        let mut w = self.inner.take().expect("checked above");
        w.append_key_value_metadata(KeyValue::new(CRC_KEY.to_string(), crc.join(",")));
        let mut dest = w.into_inner().map_err(|e| pq_err(&self.path, e))?;
        dest.close().map_err(|e| IoError::io(&self.path, e))
    }
}

/// Values of one column of a typed table ([`write_columns`]).
#[derive(Debug, Clone, PartialEq)]
pub enum ColumnValues {
    /// `REQUIRED DOUBLE`, no logical type. Any f64: NaN and the infinities are stored as
    /// they are (unlike [`ParquetWriter`], which refuses them).
    Double(Vec<f64>),
    /// `REQUIRED INT64`, no logical type (pandas/polars int64, DuckDB BIGINT).
    Int64(Vec<i64>),
    /// `REQUIRED INT64` with logical type `INTEGER(64, unsigned)` (pandas uint64, polars
    /// UInt64, DuckDB UBIGINT).
    UInt64(Vec<u64>),
    /// `REQUIRED BOOLEAN`.
    Boolean(Vec<bool>),
    /// `REQUIRED BYTE_ARRAY` with logical type `STRING` (UTF-8; pandas object/str, polars
    /// String, DuckDB VARCHAR).
    Utf8(Vec<String>),
}

impl ColumnValues {
    /// Number of values.
    pub fn len(&self) -> usize {
        match self {
            ColumnValues::Double(v) => v.len(),
            ColumnValues::Int64(v) => v.len(),
            ColumnValues::UInt64(v) => v.len(),
            ColumnValues::Boolean(v) => v.len(),
            ColumnValues::Utf8(v) => v.len(),
        }
    }

    /// Whether there are no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn physical(&self) -> (PhysicalType, Option<LogicalType>) {
        match self {
            ColumnValues::Double(_) => (PhysicalType::DOUBLE, None),
            ColumnValues::Int64(_) => (PhysicalType::INT64, None),
            ColumnValues::UInt64(_) => (PhysicalType::INT64, Some(LogicalType::integer(64, false))),
            ColumnValues::Boolean(_) => (PhysicalType::BOOLEAN, None),
            ColumnValues::Utf8(_) => (PhysicalType::BYTE_ARRAY, Some(LogicalType::String)),
        }
    }

    /// Feeds rows `r` to the column's [`CRC_KEY`] hasher: numbers and booleans as the f64
    /// values [`ParquetReader`] reads (so that it checks files without text columns),
    /// text as a 4-byte little-endian length and the UTF-8 bytes of each value.
    fn crc_update(&self, h: &mut crc32fast::Hasher, r: Range<usize>) {
        let as_f64 = |h: &mut crc32fast::Hasher, it: &mut dyn Iterator<Item = f64>| {
            for v in it {
                h.update(&v.to_le_bytes());
            }
        };
        match self {
            ColumnValues::Double(v) => crc_update(h, &v[r]),
            ColumnValues::Int64(v) => as_f64(h, &mut v[r].iter().map(|x| *x as f64)),
            ColumnValues::UInt64(v) => as_f64(h, &mut v[r].iter().map(|x| *x as f64)),
            ColumnValues::Boolean(v) => {
                as_f64(h, &mut v[r].iter().map(|x| f64::from(u8::from(*x))))
            }
            ColumnValues::Utf8(v) => {
                for s in &v[r] {
                    h.update(&(s.len() as u32).to_le_bytes());
                    h.update(s.as_bytes());
                }
            }
        }
    }
}

/// A named column of a typed table ([`write_columns`]).
#[derive(Debug, Clone, PartialEq)]
pub struct TypedColumn {
    /// Column name (the rules of [`Schema`]: unique, non-empty, no commas, quotes or
    /// control characters).
    pub name: String,
    /// Its values.
    pub values: ColumnValues,
}

impl TypedColumn {
    /// A column `name` of `values`.
    pub fn new(name: impl Into<String>, values: ColumnValues) -> TypedColumn {
        TypedColumn {
            name: name.into(),
            values,
        }
    }
}

/// Writes a whole in-memory table of typed columns (f64, integers, booleans, UTF-8 text)
/// into `dest` as one Parquet file with the `metadata` in its footer; `path` names the file
/// in errors. The file is laid out as [`ParquetWriter`]'s (data pages v1, no dictionary,
/// column-chunk statistics, `options`' codec and row groups; `byte_stream_split` and
/// `significant_bits` apply to the DOUBLE columns, `significant_bits` to their finite
/// values only) and carries the [`CRC_KEY`] footer key. [`ParquetReader`] reads such a file
/// when it has no text column; every other reader reads it as it is.
///
/// Errors: no column, invalid or duplicate names ([`IoError::Schema`]), columns of unequal
/// length or bad `options` ([`IoError::Usage`]), a failed write ([`IoError::Io`]).
pub fn write_columns<D: Destination + Send>(
    dest: D,
    path: &Path,
    columns: &[TypedColumn],
    metadata: &Metadata,
    options: &ParquetOptions,
) -> Result<()> {
    let schema = Schema::new(columns.iter().map(|c| c.name.clone()))
        .map_err(|e| IoError::schema(path, e))?;
    let rows = columns.first().map_or(0, |c| c.values.len());
    if let Some(c) = columns.iter().find(|c| c.values.len() != rows) {
        return Err(IoError::usage(
            path,
            format!(
                "column `{}` has {} values, column `{}` {rows}",
                c.name,
                c.values.len(),
                columns[0].name
            ),
        ));
    }
    let mut props = writer_properties(options, metadata, path)?.set_encoding(Encoding::PLAIN);
    let mut fields = Vec::with_capacity(columns.len());
    for c in columns {
        let (physical, logical) = c.values.physical();
        if options.byte_stream_split && physical == PhysicalType::DOUBLE {
            props = props.set_column_encoding(
                parquet::schema::types::ColumnPath::from(c.name.as_str()),
                Encoding::BYTE_STREAM_SPLIT,
            );
        }
        fields.push(Arc::new(
            Type::primitive_type_builder(&c.name, physical)
                .with_repetition(Repetition::REQUIRED)
                .with_logical_type(logical)
                .build()
                .map_err(|e| pq_err(path, e))?,
        ));
    }
    let root = Type::group_type_builder("schema")
        .with_fields(fields)
        .build()
        .map_err(|e| pq_err(path, e))?;
    let mut w = SerializedFileWriter::new(dest, Arc::new(root), Arc::new(props.build()))
        .map_err(|e| pq_err(path, e))?;
    let keep = options.significant_bits.filter(|&b| b < 52);
    let rounded: Vec<Option<Vec<f64>>> = columns
        .iter()
        .map(|c| match (&c.values, keep) {
            (ColumnValues::Double(v), Some(b)) => Some(
                v.iter()
                    .map(|x| {
                        if x.is_finite() {
                            round_fraction_bits(*x, b)
                        } else {
                            *x
                        }
                    })
                    .collect(),
            ),
            _ => None,
        })
        .collect();
    let mut crc: Vec<crc32fast::Hasher> = schema.names().iter().map(|n| crc_named(n)).collect();
    let mut start = 0;
    while start < rows {
        let end = (start + options.row_group_rows).min(rows);
        let mut rg = w.next_row_group().map_err(|e| pq_err(path, e))?;
        for ((c, h), r) in columns.iter().zip(&mut crc).zip(&rounded) {
            let mut col = rg
                .next_column()
                .map_err(|e| pq_err(path, e))?
                .ok_or_else(|| IoError::usage(path, "fewer Parquet columns than columns"))?;
            let written = match (&c.values, r) {
                (_, Some(v)) => {
                    crc_update(h, &v[start..end]);
                    col.typed::<DoubleType>()
                        .write_batch(&v[start..end], None, None)
                }
                (ColumnValues::Double(v), None) => {
                    c.values.crc_update(h, start..end);
                    col.typed::<DoubleType>()
                        .write_batch(&v[start..end], None, None)
                }
                (ColumnValues::Int64(v), None) => {
                    c.values.crc_update(h, start..end);
                    col.typed::<Int64Type>()
                        .write_batch(&v[start..end], None, None)
                }
                (ColumnValues::UInt64(v), None) => {
                    c.values.crc_update(h, start..end);
                    // INT64 holds the bits; the logical type says they are unsigned.
                    let bits: Vec<i64> = v[start..end].iter().map(|x| *x as i64).collect();
                    col.typed::<Int64Type>().write_batch(&bits, None, None)
                }
                (ColumnValues::Boolean(v), None) => {
                    c.values.crc_update(h, start..end);
                    col.typed::<BoolType>()
                        .write_batch(&v[start..end], None, None)
                }
                (ColumnValues::Utf8(v), None) => {
                    c.values.crc_update(h, start..end);
                    let bytes: Vec<ByteArray> = v[start..end]
                        .iter()
                        .map(|s| ByteArray::from(s.as_str()))
                        .collect();
                    col.typed::<ByteArrayType>().write_batch(&bytes, None, None)
                }
            };
            written.map_err(|e| pq_err(path, e))?;
            col.close().map_err(|e| pq_err(path, e))?;
        }
        rg.close().map_err(|e| pq_err(path, e))?;
        start = end;
    }
    let mut sums: Vec<String> = crc
        .into_iter()
        .map(|h| format!("{:08x}", h.finalize()))
        .collect();
    sums.push(format!(
        "{:08x}",
        crc_metadata(
            metadata
                .entries()
                .iter()
                .map(|(k, v)| (k.as_str(), v.as_str()))
        )
    ));
    w.append_key_value_metadata(KeyValue::new(CRC_KEY.to_string(), sums.join(",")));
    let mut dest = w.into_inner().map_err(|e| pq_err(path, e))?;
    dest.close().map_err(|e| IoError::io(path, e))
}

/// [`write_columns`] into the file `path`, under a temporary name until it is complete
/// (see [`AtomicFile`]).
pub fn write_columns_file(
    path: &Path,
    columns: &[TypedColumn],
    metadata: &Metadata,
    options: &ParquetOptions,
) -> Result<()> {
    write_columns(AtomicFile::create(path)?, path, columns, metadata, options)
}

/// How a file column becomes f64.
#[derive(Debug, Clone, Copy)]
enum Kind {
    Double,
    Float,
    Int32,
    Int64,
    Bool,
}

/// One column of the file that becomes a table channel.
#[derive(Debug, Clone)]
struct Col {
    leaf: usize,
    kind: Kind,
    max_def: i16,
}

/// Streaming Parquet reader (a [`TableSource`]).
pub struct ParquetReader {
    file: SerializedFileReader<File>,
    schema: Schema,
    metadata: Metadata,
    path: PathBuf,
    cols: Vec<Col>,
    chunk_rows: usize,
    next_group: usize,
    open: Vec<ColumnReader>,
    left_in_group: u64,
    rows: u64,
    total_rows: u64,
    crc: Option<(Vec<u32>, Vec<crc32fast::Hasher>)>,
}

impl ParquetReader {
    /// Opens `path`, reads and checks its footer and schema.
    pub fn open(path: &Path) -> Result<ParquetReader> {
        let f = File::open(path).map_err(|e| IoError::io(path, e))?;
        let file_len = f.metadata().map_err(|e| IoError::io(path, e))?.len();
        let file = guard(path, || {
            SerializedFileReader::new(f).map_err(|e| pq_err(path, e))
        })?;
        let md = file.metadata();
        let fmd = md.file_metadata();
        let descr = fmd.schema_descr();
        for field in descr.root_schema().get_fields() {
            if field.is_group() {
                return Err(IoError::ColumnType {
                    path: path.to_path_buf(),
                    column: field.name().to_string(),
                    found: "a nested (group) column".into(),
                });
            }
        }
        let mut names = Vec::new();
        let mut cols = Vec::new();
        for (leaf, c) in descr.columns().iter().enumerate() {
            let name = c.name().to_string();
            if name.starts_with("__index_level_") && name.ends_with("__") {
                continue;
            }
            let bad = |found: String| IoError::ColumnType {
                path: path.to_path_buf(),
                column: name.clone(),
                found,
            };
            if c.max_rep_level() > 0 {
                return Err(bad("a repeated column".into()));
            }
            let logical_ok = match c.logical_type_ref() {
                None => true,
                Some(LogicalType::Integer { .. }) => true,
                Some(_) => false,
            };
            if !logical_ok {
                return Err(bad(format!(
                    "logical type {:?}",
                    c.logical_type_ref().expect("checked")
                )));
            }
            let kind = match c.physical_type() {
                PhysicalType::DOUBLE => Kind::Double,
                PhysicalType::FLOAT => Kind::Float,
                PhysicalType::INT32 => Kind::Int32,
                PhysicalType::INT64 => Kind::Int64,
                PhysicalType::BOOLEAN => Kind::Bool,
                other => return Err(bad(format!("physical type {other}"))),
            };
            names.push(name.clone());
            cols.push(Col {
                leaf,
                kind,
                max_def: c.max_def_level(),
            });
        }
        if names.is_empty() {
            return Err(IoError::malformed(
                path,
                FORMAT,
                "the file has no data column",
            ));
        }
        let schema = Schema::new(names).map_err(|e| IoError::schema(path, e))?;
        let mut metadata = Metadata::new();
        for kv in fmd.key_value_metadata().into_iter().flatten() {
            metadata.set(kv.key.clone(), kv.value.clone().unwrap_or_default());
        }
        // Sanity of the footer before any page is read: row counts add up, every column
        // chunk lies inside the file.
        if fmd.num_rows() < 0 {
            return Err(IoError::malformed(
                path,
                FORMAT,
                format!("negative row count {}", fmd.num_rows()),
            ));
        }
        let mut sum = 0i64;
        for (g, rg) in md.row_groups().iter().enumerate() {
            if rg.num_rows() < 0 || rg.num_columns() != descr.num_columns() {
                return Err(IoError::malformed(
                    path,
                    FORMAT,
                    format!("row group {g}: inconsistent row or column count"),
                ));
            }
            sum = sum.saturating_add(rg.num_rows());
            for (c, cc) in rg.columns().iter().enumerate() {
                // (Not `byte_range()`: it panics on negative offsets.)
                let start = cc
                    .dictionary_page_offset()
                    .unwrap_or_else(|| cc.data_page_offset());
                let len = cc.compressed_size();
                let inside = start >= 0
                    && len >= 0
                    && (start as u64)
                        .checked_add(len as u64)
                        .is_some_and(|end| end <= file_len);
                if !inside {
                    return Err(IoError::malformed(
                        path,
                        FORMAT,
                        format!(
                            "row group {g}, column `{}`: data at bytes {start}+{len} lies beyond the end of the file ({file_len} bytes): truncated file?",
                            descr.column(c).name()
                        ),
                    ));
                }
            }
        }
        if sum != fmd.num_rows() {
            return Err(IoError::malformed(
                path,
                FORMAT,
                format!(
                    "the row groups hold {sum} rows, the footer says {}",
                    fmd.num_rows()
                ),
            ));
        }
        let total_rows = fmd.num_rows() as u64;
        let crc = match metadata.get(CRC_KEY) {
            None => None,
            Some(text) => {
                let want: Option<Vec<u32>> = text
                    .split(',')
                    .map(|h| u32::from_str_radix(h.trim(), 16).ok())
                    .collect();
                match want {
                    Some(mut w) if w.len() == cols.len() + 1 => {
                        let m = w.pop().expect("non-empty");
                        let got = crc_metadata(
                            metadata
                                .entries()
                                .iter()
                                .map(|(k, v)| (k.as_str(), v.as_str())),
                        );
                        if got != m {
                            return Err(IoError::malformed(
                                path,
                                FORMAT,
                                "the key-value metadata does not match its CRC-32 (corrupt footer)",
                            ));
                        }
                        Some((w, schema.names().iter().map(|n| crc_named(n)).collect()))
                    }
                    _ => {
                        return Err(IoError::malformed(
                            path,
                            FORMAT,
                            format!(
                                "footer key {CRC_KEY} does not hold {} checksums (corrupt footer)",
                                cols.len() + 1
                            ),
                        ));
                    }
                }
            }
        };
        Ok(ParquetReader {
            file,
            schema,
            metadata,
            path: path.to_path_buf(),
            cols,
            chunk_rows: crate::csv::DEFAULT_CHUNK_ROWS,
            next_group: 0,
            open: Vec::new(),
            left_in_group: 0,
            rows: 0,
            total_rows,
            crc,
        })
    }

    /// Sets the rows per chunk (at least 1).
    pub fn with_chunk_rows(mut self, rows: usize) -> Self {
        self.chunk_rows = rows.max(1);
        self
    }

    /// Total rows according to the footer.
    pub fn num_rows(&self) -> u64 {
        self.total_rows
    }

    /// Number of row groups.
    pub fn num_row_groups(&self) -> usize {
        self.file.metadata().num_row_groups()
    }

    fn open_group(&mut self) -> Result<bool> {
        let md = self.file.metadata();
        while self.next_group < md.num_row_groups() {
            let g = self.next_group;
            self.next_group += 1;
            let n = md.row_group(g).num_rows() as u64;
            if n == 0 {
                continue;
            }
            let path = &self.path;
            let rg = guard(path, || {
                self.file.get_row_group(g).map_err(|e| pq_err(path, e))
            })?;
            self.open.clear();
            for c in &self.cols {
                let r = guard(path, || {
                    rg.get_column_reader(c.leaf).map_err(|e| pq_err(path, e))
                })?;
                self.open.push(r);
            }
            self.left_in_group = n;
            return Ok(true);
        }
        Ok(false)
    }
}

/// Runs a call into the parquet crate, turning a panic on malformed input into an error (the
/// crate is meant not to panic on any input; this is the last line of defence).
fn guard<T>(path: &Path, f: impl FnOnce() -> Result<T>) -> Result<T> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(p) => {
            let msg = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "unknown".into());
            Err(IoError::malformed(
                path,
                FORMAT,
                format!("the decoder failed ({msg})"),
            ))
        }
    }
}

/// Reads `want` records of one column into `out` (as f64), checking nulls.
fn read_column(
    reader: &mut ColumnReader,
    col: &Col,
    want: usize,
    out: &mut Vec<f64>,
    defs: &mut Vec<i16>,
) -> parquet::errors::Result<std::result::Result<(), usize>> {
    macro_rules! read_typed {
        ($r:expr, $buf:expr, $conv:expr) => {{
            let mut buf = $buf;
            let mut got = 0usize;
            while got < want {
                defs.clear();
                buf.clear();
                let d = if col.max_def > 0 {
                    Some(&mut *defs)
                } else {
                    None
                };
                let (recs, vals, levels) = $r.read_records(want - got, d, None, &mut buf)?;
                if recs == 0 {
                    break;
                }
                if col.max_def > 0 && vals < levels {
                    let first = defs.iter().position(|&l| l < col.max_def).unwrap_or(0);
                    return Ok(Err(got + first));
                }
                out.extend(buf.iter().map($conv));
                got += recs;
            }
            Ok(Ok(()))
        }};
    }
    match reader {
        // REQUIRED DOUBLE (what the writer writes): decoded straight into `out`.
        ColumnReader::DoubleColumnReader(r) if col.max_def == 0 => {
            let mut got = 0usize;
            while got < want {
                let (recs, _, _) = r.read_records(want - got, None, None, out)?;
                if recs == 0 {
                    break;
                }
                got += recs;
            }
            Ok(Ok(()))
        }
        ColumnReader::DoubleColumnReader(r) => read_typed!(r, Vec::<f64>::new(), |v: &f64| *v),
        ColumnReader::FloatColumnReader(r) => {
            read_typed!(r, Vec::<f32>::new(), |v: &f32| f64::from(*v))
        }
        ColumnReader::Int32ColumnReader(r) => {
            read_typed!(r, Vec::<i32>::new(), |v: &i32| f64::from(*v))
        }
        ColumnReader::Int64ColumnReader(r) => {
            read_typed!(r, Vec::<i64>::new(), |v: &i64| *v as f64)
        }
        ColumnReader::BoolColumnReader(r) => {
            read_typed!(r, Vec::<bool>::new(), |v: &bool| f64::from(u8::from(*v)))
        }
        _ => Err(parquet::errors::ParquetError::General(
            "unexpected column reader type".into(),
        )),
    }
}

impl TableSource for ParquetReader {
    fn schema(&self) -> &Schema {
        &self.schema
    }

    fn metadata(&self) -> &Metadata {
        &self.metadata
    }

    fn path(&self) -> &Path {
        &self.path
    }

    fn next_chunk(&mut self) -> Result<Option<Chunk>> {
        if self.left_in_group == 0 && !self.open_group()? {
            if self.rows != self.total_rows {
                return Err(IoError::malformed(
                    &self.path,
                    FORMAT,
                    format!(
                        "{} rows read, the footer says {}",
                        self.rows, self.total_rows
                    ),
                ));
            }
            if let Some((want, got)) = self.crc.take() {
                for (i, (w, h)) in want.iter().zip(got).enumerate() {
                    let g = h.finalize();
                    if g != *w {
                        return Err(IoError::malformed(
                            &self.path,
                            FORMAT,
                            format!(
                                "column `{}`: CRC-32 of the name and values is {g:08x}, the writer recorded {w:08x}: the file was corrupted after it was written",
                                self.schema.names()[i]
                            ),
                        ));
                    }
                }
            }
            return Ok(None);
        }
        let want = (self.left_in_group.min(self.chunk_rows as u64)) as usize;
        let mut cols = Vec::with_capacity(self.cols.len());
        let mut defs = Vec::new();
        for (i, col) in self.cols.iter().enumerate() {
            let mut out = Vec::with_capacity(want);
            let path = &self.path;
            let reader = &mut self.open[i];
            let r = guard(path, || {
                read_column(reader, col, want, &mut out, &mut defs).map_err(|e| pq_err(path, e))
            })?;
            let name = &self.schema.names()[i];
            if let Err(at) = r {
                return Err(IoError::NonFinite {
                    path: self.path.clone(),
                    column: name.clone(),
                    at: RowRef::row(self.rows + at as u64 + 1),
                    value: "null".into(),
                });
            }
            if out.len() != want {
                return Err(IoError::malformed(
                    &self.path,
                    FORMAT,
                    format!(
                        "column `{name}`: {} values where the row group holds {want} more rows (truncated or corrupt column chunk)",
                        out.len()
                    ),
                ));
            }
            if matches!(col.kind, Kind::Int64)
                && let Some(r) = out.iter().position(|v| v.abs() > 9_007_199_254_740_992.0)
            {
                return Err(IoError::ColumnType {
                    path: self.path.clone(),
                    column: name.clone(),
                    found: format!(
                        "INT64 value {} at data row {} is beyond ±2^53 and has no exact f64",
                        out[r],
                        self.rows + r as u64 + 1
                    ),
                });
            }
            cols.push(out);
        }
        let chunk = Chunk::from_columns(cols).expect("equal lengths checked");
        check_finite(&chunk, &self.schema, self.rows + 1, &self.path)?;
        if let Some((_, hs)) = &mut self.crc {
            for (h, c) in hs.iter_mut().zip(chunk.columns()) {
                crc_update(h, c);
            }
        }
        self.left_in_group -= want as u64;
        self.rows += want as u64;
        Ok(Some(chunk))
    }
}

/// Reads a whole Parquet file.
pub fn read_parquet(path: &Path) -> Result<crate::table::Table> {
    crate::table::collect(ParquetReader::open(path)?)
}
