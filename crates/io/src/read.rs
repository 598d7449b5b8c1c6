//! Format dispatch by file extension, and the validation a pipeline input needs.

use std::path::Path;

use crate::csv::{CsvReader, CsvWriter};
use crate::error::{IoError, Result, RowRef};
use crate::parquet::{ParquetOptions, ParquetReader, ParquetWriter};
use crate::rpc3::{Rpc3Options, Rpc3Reader, Rpc3Writer};
use crate::table::{Chunk, Metadata, Schema, Table, TableSink, TableSource};

/// A table file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TableFormat {
    /// `.csv`
    Csv,
    /// `.parquet` / `.pq`
    Parquet,
    /// `.rsp` / `.rpc` / `.tim` (RPC-III)
    Rpc3,
}

const EXPECTED: &str = ".csv, .parquet, .rsp or .rpc";

impl TableFormat {
    /// The format named by the file extension (case-insensitive).
    pub fn from_path(path: &Path) -> Result<TableFormat> {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        match ext.as_str() {
            "csv" => Ok(TableFormat::Csv),
            "parquet" | "pq" => Ok(TableFormat::Parquet),
            "rsp" | "rpc" | "tim" => Ok(TableFormat::Rpc3),
            _ => Err(IoError::UnsupportedFormat {
                path: path.to_path_buf(),
                ext,
                expected: EXPECTED,
            }),
        }
    }
}

impl TableFormat {
    /// The format of an existing file by its content, else by its extension: a file that
    /// begins with Parquet's magic `PAR1` is Parquet, one that begins with the RPC-III
    /// header's first key `FORMAT` is RPC-III, whatever its name; otherwise
    /// [`TableFormat::from_path`]. A file that cannot be opened is left to the reader (which
    /// reports it); a truncated or damaged beginning falls back to the extension, whose
    /// reader then names what is wrong.
    pub fn detect(path: &Path) -> Result<TableFormat> {
        use std::io::Read;
        let mut head = [0u8; 6];
        let mut n = 0;
        if let Ok(mut f) = std::fs::File::open(path) {
            while n < head.len() {
                match f.read(&mut head[n..]) {
                    Ok(0) | Err(_) => break,
                    Ok(k) => n += k,
                }
            }
        }
        if n >= 4 && &head[..4] == b"PAR1" {
            return Ok(TableFormat::Parquet);
        }
        if n == 6 && &head == b"FORMAT" {
            return Ok(TableFormat::Rpc3);
        }
        TableFormat::from_path(path)
    }
}

/// Opens a table file for streaming; the format by content, else by extension
/// ([`TableFormat::detect`]).
pub fn open_table(path: &Path) -> Result<Box<dyn TableSource>> {
    Ok(match TableFormat::detect(path)? {
        TableFormat::Csv => Box::new(CsvReader::open(path)?),
        TableFormat::Parquet => Box::new(ParquetReader::open(path)?),
        TableFormat::Rpc3 => Box::new(Rpc3Reader::open(path)?),
    })
}

/// Options of [`create_table_writer`].
#[derive(Debug, Clone, Default)]
pub struct WriteOptions {
    /// Parquet options.
    pub parquet: ParquetOptions,
    /// RPC-III options.
    pub rpc3: Rpc3Options,
    /// RPC-III `DELTA_T` [s]; `None` takes the first step of the time column.
    pub delta_t_s: Option<f64>,
}

/// Creates a writer for `path` by extension (written under a temporary name and renamed on
/// `finish`). CSV files carry no metadata.
pub fn create_table_writer(
    path: &Path,
    schema: Schema,
    metadata: &Metadata,
    options: &WriteOptions,
) -> Result<Box<dyn TableSink>> {
    Ok(match TableFormat::from_path(path)? {
        TableFormat::Csv => Box::new(CsvWriter::create(path, schema)?),
        TableFormat::Parquet => Box::new(ParquetWriter::create(
            path,
            schema,
            metadata,
            &options.parquet,
        )?),
        TableFormat::Rpc3 => Box::new(Rpc3Writer::create(
            path,
            schema,
            metadata,
            options.delta_t_s,
            &options.rpc3,
        )?),
    })
}

/// Writes a whole table to `path` (format by extension).
pub fn write_table(path: &Path, table: &Table, options: &WriteOptions) -> Result<()> {
    let mut w = create_table_writer(path, table.schema.clone(), &table.metadata, options)?;
    w.write_chunk(&table.data)?;
    w.finish()
}

/// The time-axis check of [`Validation`].
#[derive(Debug, Clone, PartialEq)]
pub struct TimeAxis {
    /// The time column.
    pub column: String,
    /// Relative tolerance: a step may differ from the mean of the steps before it by
    /// `rel_tol × mean + 8 ε |t|` (the second term admits the rounding of the time stamps).
    pub rel_tol: f64,
}

/// Checks on a table read as a pipeline input. Non-finite values and duplicate names are
/// always errors; these are the checks on top.
#[derive(Debug, Clone, PartialEq)]
pub struct Validation {
    /// Columns that must exist.
    pub required: Vec<String>,
    /// A time column that must increase strictly with a uniform step.
    pub time: Option<TimeAxis>,
    /// Least number of data rows.
    pub min_rows: u64,
}

impl Default for Validation {
    fn default() -> Self {
        Validation {
            required: Vec::new(),
            time: None,
            min_rows: 2,
        }
    }
}

impl Validation {
    /// A time history: `t_s` increasing with a uniform step (relative tolerance 1e-6), the
    /// given columns required, at least 2 rows.
    pub fn time_history(required: &[&str]) -> Validation {
        let mut req: Vec<String> = vec!["t_s".into()];
        req.extend(required.iter().map(|s| s.to_string()));
        Validation {
            required: req,
            time: Some(TimeAxis {
                column: "t_s".into(),
                rel_tol: 1e-6,
            }),
            min_rows: 2,
        }
    }
}

/// Streaming validator: feed it the chunks of a source in order.
pub struct Validator {
    time_col: Option<(usize, String, f64)>,
    path: std::path::PathBuf,
    rows: u64,
    t0: f64,
    last: f64,
    min_rows: u64,
}

impl Validator {
    /// Checks the required columns of `schema` and prepares the time check.
    pub fn new(schema: &Schema, v: &Validation, path: &Path) -> Result<Validator> {
        for r in &v.required {
            schema.require(r, path)?;
        }
        let time_col = match &v.time {
            Some(t) => Some((
                schema.require(&t.column, path)?,
                t.column.clone(),
                t.rel_tol,
            )),
            None => None,
        };
        Ok(Validator {
            time_col,
            path: path.to_path_buf(),
            rows: 0,
            t0: 0.0,
            last: 0.0,
            min_rows: v.min_rows,
        })
    }

    /// Checks the next chunk; `lines` are the file lines of its rows (CSV).
    pub fn check(&mut self, chunk: &Chunk, lines: Option<&[u64]>) -> Result<()> {
        if let Some((c, name, rel)) = &self.time_col {
            for (i, &t) in chunk.column(*c).iter().enumerate() {
                let row = self.rows + i as u64 + 1;
                let at = RowRef {
                    row,
                    line: lines.and_then(|l| l.get(i).copied()).filter(|&l| l > 0),
                };
                if row == 1 {
                    self.t0 = t;
                } else {
                    if t <= self.last {
                        return Err(IoError::TimeNotIncreasing {
                            path: self.path.clone(),
                            column: name.clone(),
                            at,
                            previous: self.last,
                            value: t,
                        });
                    }
                    if row > 2 {
                        let mean = (self.last - self.t0) / (row - 2) as f64;
                        let step = t - self.last;
                        let tol = rel * mean + 8.0 * f64::EPSILON * t.abs();
                        if (step - mean).abs() > tol {
                            return Err(IoError::TimeNotUniform {
                                path: self.path.clone(),
                                column: name.clone(),
                                at,
                                step,
                                mean,
                                tolerance: tol,
                            });
                        }
                    }
                }
                self.last = t;
            }
        }
        self.rows += chunk.rows() as u64;
        Ok(())
    }

    /// Checks the row count at the end.
    pub fn finish(&self) -> Result<()> {
        if self.rows < self.min_rows {
            return Err(IoError::TooFewRows {
                path: self.path.clone(),
                rows: self.rows,
                min: self.min_rows,
            });
        }
        Ok(())
    }
}

/// Reads a whole table (format by content, else extension: `.csv`, `.parquet`, `.rsp`/`.rpc`), rejecting
/// non-finite values and duplicate names, with at least 2 rows.
pub fn read_table(path: &Path) -> Result<Table> {
    read_table_checked(path, &Validation::default())
}

/// [`read_table`] with the checks of `validation`.
pub fn read_table_checked(path: &Path, validation: &Validation) -> Result<Table> {
    let mut src = open_table(path)?;
    let schema = src.schema().clone();
    let metadata = src.metadata().clone();
    let mut v = Validator::new(&schema, validation, path)?;
    let mut data = Chunk::new(schema.len());
    while let Some(ch) = src.next_chunk()? {
        v.check(&ch, src.last_chunk_lines())?;
        data.append(&ch);
    }
    v.finish()?;
    Ok(Table {
        schema,
        metadata,
        data,
    })
}
