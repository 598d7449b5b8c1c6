//! Record sinks: where time histories go.
//!
//! A stage that produces a time history (the loads of a simulation, the wheel inputs, the
//! road grid) does not write files. It describes its columns once with a [`Schema`] and then
//! hands out column-major [`Chunk`]s of a few thousand rows to every [`RecordSink`] the
//! caller gave it. A sink can be a file writer ([`CsvSink`] here; Parquet or RPC-III writers
//! elsewhere), a figure ([`crate::LoadsPlot`]), or an accumulator (statistics, damage, PSDs).
//!
//! A sink sees exactly: one [`RecordSink::begin`], any number of [`RecordSink::chunk`] calls
//! (rows in order, without gaps), one [`RecordSink::finish`] when the history is complete.
//! When a stage fails midway, `finish` is not called: a file writer must not rename its
//! temporary into place on its own (the caller's [`crate::OutputDir`] commits the whole
//! result at once).
//!
//! ```
//! use haulsim::{Chunk, Column, RecordSink, Result, Schema};
//! /// Peak of one column, by name.
//! struct Peak { name: &'static str, index: usize, peak: f64 }
//! impl RecordSink for Peak {
//!     fn begin(&mut self, schema: &Schema) -> Result<()> {
//!         self.index = schema.require(self.name, "the peak sink")?;
//!         Ok(())
//!     }
//!     fn chunk(&mut self, chunk: &Chunk<'_>) -> Result<()> {
//!         for v in chunk.column(self.index) {
//!             self.peak = self.peak.max(v.abs());
//!         }
//!         Ok(())
//!     }
//!     fn finish(&mut self) -> Result<()> { Ok(()) }
//! }
//! let schema = Schema::new("demo", vec![Column::new("t_s", "s", "time"), Column::new("F_N", "N", "force")]);
//! let mut p = Peak { name: "F_N", index: 0, peak: 0.0 };
//! p.begin(&schema)?;
//! p.chunk(&Chunk::new(0, vec![&[0.0, 0.1], &[3.0, -4.0]]))?;
//! p.finish()?;
//! assert_eq!(p.peak, 4.0);
//! # Ok::<(), haulsim::Error>(())
//! ```

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::error::{Error, Result};

/// How a text writer prints the values of a column. Binary writers ignore it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum NumberFormat {
    /// The shortest decimal that reads back to the same `f64` (round trip, full precision).
    #[default]
    Shortest,
    /// An integer (flags, counts): the value printed without a fractional part.
    Integer,
}

/// One column of a time history.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Column {
    /// Column name, ending in its unit (`t_s`, `FSA_N`, `accA_mps2`; `contact1` has none).
    pub name: String,
    /// SI unit of the values (`s`, `N`, `m/s^2`, `rad`, `-`).
    pub unit: String,
    /// What the column holds.
    pub description: String,
    /// How a text writer prints it.
    pub format: NumberFormat,
}

impl Column {
    /// A real-valued column printed at full precision.
    pub fn new(
        name: impl Into<String>,
        unit: impl Into<String>,
        description: impl Into<String>,
    ) -> Column {
        Column {
            name: name.into(),
            unit: unit.into(),
            description: description.into(),
            format: NumberFormat::Shortest,
        }
    }

    /// An integer-valued column (flags).
    pub fn integer(
        name: impl Into<String>,
        unit: impl Into<String>,
        description: impl Into<String>,
    ) -> Column {
        Column {
            format: NumberFormat::Integer,
            ..Column::new(name, unit, description)
        }
    }
}

/// The columns of a time history, fixed for the whole history.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Schema {
    /// What the history is (`loads`, `wheel_inputs`, `road`), e.g. for a writer's file title.
    pub name: String,
    /// The columns, in order. The first is the abscissa (`t_s` or `x_m`).
    pub columns: Vec<Column>,
    /// Uniform sample rate of the rows when the abscissa is time [Hz]; `None` otherwise
    /// (RPC-III and similar formats need it).
    pub sample_rate_hz: Option<f64>,
    /// Uniform spacing of the rows when the abscissa is a distance [m].
    pub spacing_m: Option<f64>,
}

impl Schema {
    /// A schema without a sample rate or spacing.
    pub fn new(name: impl Into<String>, columns: Vec<Column>) -> Schema {
        Schema {
            name: name.into(),
            columns,
            sample_rate_hz: None,
            spacing_m: None,
        }
    }

    /// Index of a column by name.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c.name == name)
    }

    /// Index of a column the sink `who` needs; an error lists the columns there are.
    pub fn require(&self, name: &str, who: &str) -> Result<usize> {
        self.index(name).ok_or_else(|| {
            Error::internal(format!(
                "{who} needs the column `{name}`, which the {} history does not have (columns: {})",
                self.name,
                self.names().join(", ")
            ))
        })
    }

    /// The column names.
    pub fn names(&self) -> Vec<&str> {
        self.columns.iter().map(|c| c.name.as_str()).collect()
    }

    /// The schema of the columns `indices` (in that order).
    pub fn select(&self, indices: &[usize]) -> Schema {
        Schema {
            name: self.name.clone(),
            columns: indices
                .iter()
                .filter_map(|&i| self.columns.get(i).cloned())
                .collect(),
            sample_rate_hz: self.sample_rate_hz,
            spacing_m: self.spacing_m,
        }
    }
}

/// A block of consecutive rows, column-major: `column(j)[i]` is row `start + i` of column
/// `j` of the schema. All columns have the same length.
#[derive(Debug, Clone)]
pub struct Chunk<'a> {
    start: u64,
    len: usize,
    columns: Vec<&'a [f64]>,
}

impl<'a> Chunk<'a> {
    /// A chunk starting at row `start` (0-based, counted over the whole history). Columns
    /// longer than the shortest are cut to it.
    pub fn new(start: u64, columns: Vec<&'a [f64]>) -> Chunk<'a> {
        let len = columns.iter().map(|c| c.len()).min().unwrap_or(0);
        let columns = columns.into_iter().map(|c| &c[..len]).collect();
        Chunk {
            start,
            len,
            columns,
        }
    }

    /// Index of the first row in the whole history.
    pub fn start(&self) -> u64 {
        self.start
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the chunk has no rows.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Values of column `j` (empty when there is no such column).
    pub fn column(&self, j: usize) -> &'a [f64] {
        self.columns.get(j).copied().unwrap_or(&[])
    }

    /// All columns.
    pub fn columns(&self) -> &[&'a [f64]] {
        &self.columns
    }

    /// The chunk of columns `indices` (in that order), without copying values.
    pub fn select(&self, indices: &[usize]) -> Chunk<'a> {
        Chunk {
            start: self.start,
            len: self.len,
            columns: indices.iter().map(|&i| self.column(i)).collect(),
        }
    }
}

/// Receives a time history chunk by chunk (see the [module docs](self)).
pub trait RecordSink {
    /// The history starts; its columns are `schema`.
    fn begin(&mut self, schema: &Schema) -> Result<()>;
    /// The next rows.
    fn chunk(&mut self, chunk: &Chunk<'_>) -> Result<()>;
    /// The history is complete.
    fn finish(&mut self) -> Result<()>;
}

/// Forwards only some columns (by name) to another sink.
pub struct SelectColumns<'s> {
    inner: &'s mut dyn RecordSink,
    names: Vec<String>,
    indices: Vec<usize>,
}

impl<'s> SelectColumns<'s> {
    /// Forwards the columns `names` (in that order) to `inner`; [`RecordSink::begin`] fails
    /// with an internal error if the history lacks one (validate names beforehand).
    pub fn new(inner: &'s mut dyn RecordSink, names: Vec<String>) -> SelectColumns<'s> {
        SelectColumns {
            inner,
            names,
            indices: Vec::new(),
        }
    }
}

impl RecordSink for SelectColumns<'_> {
    fn begin(&mut self, schema: &Schema) -> Result<()> {
        self.indices = self
            .names
            .iter()
            .map(|n| schema.require(n, "the column selection"))
            .collect::<Result<_>>()?;
        self.inner.begin(&schema.select(&self.indices))
    }
    fn chunk(&mut self, chunk: &Chunk<'_>) -> Result<()> {
        self.inner.chunk(&chunk.select(&self.indices))
    }
    fn finish(&mut self) -> Result<()> {
        self.inner.finish()
    }
}

/// Writes a time history as a plain CSV file: the header (the column names) on line 1, one
/// row per sample, no comment lines, values at full precision (shortest round-trip
/// decimals), `\n` line ends. Readable with `pandas.read_csv(path)` and the like without
/// options.
pub struct CsvSink {
    path: PathBuf,
    out: Option<BufWriter<File>>,
    formats: Vec<NumberFormat>,
    line: Vec<u8>,
    rows: u64,
}

impl CsvSink {
    /// Creates (truncates) `path`.
    pub fn create(path: &Path) -> Result<CsvSink> {
        let f = File::create(path).map_err(|e| Error::write(path, e))?;
        Ok(CsvSink {
            path: path.to_path_buf(),
            out: Some(BufWriter::with_capacity(1 << 17, f)),
            formats: Vec::new(),
            line: Vec::with_capacity(1 << 16),
            rows: 0,
        })
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Data rows written so far.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    fn write(&mut self, bytes: &[u8]) -> Result<()> {
        match self.out.as_mut() {
            Some(w) => w.write_all(bytes).map_err(|e| Error::write(&self.path, e)),
            None => Err(Error::internal(format!(
                "{}: written after finish",
                self.path.display()
            ))),
        }
    }
}

/// What the caller of a [`BackgroundSink`] hands to its thread.
enum Handoff {
    Begin(Schema),
    Chunk { start: u64, columns: Vec<Vec<f64>> },
    Finish,
}

/// Runs another sink (a file writer) on a thread of its own: each chunk is copied and
/// handed over (at most two wait), so formatting and writing overlap the simulation and
/// the fatigue counting of the next chunks. The inner sink sees the same calls in the same
/// order, so it writes the same bytes. An error of the inner sink is returned by the next
/// call (at the latest by [`RecordSink::finish`]); dropping the sink without `finish` waits
/// for the thread and leaves the file unfinished (the run's outputs are then discarded).
pub struct BackgroundSink {
    tx: Option<std::sync::mpsc::SyncSender<Handoff>>,
    /// Column buffers back from the thread, for reuse.
    free: std::sync::mpsc::Receiver<Vec<Vec<f64>>>,
    thread: Option<std::thread::JoinHandle<Result<()>>>,
}

impl BackgroundSink {
    /// Starts the thread that drives `inner`.
    pub fn new(mut inner: Box<dyn RecordSink + Send>) -> Result<BackgroundSink> {
        let (tx, rx) = std::sync::mpsc::sync_channel::<Handoff>(2);
        let (free_tx, free) = std::sync::mpsc::channel::<Vec<Vec<f64>>>();
        let thread = std::thread::Builder::new()
            .name("haulsim-writer".into())
            .spawn(move || -> Result<()> {
                while let Ok(msg) = rx.recv() {
                    match msg {
                        Handoff::Begin(schema) => inner.begin(&schema)?,
                        Handoff::Chunk { start, columns } => {
                            let cols: Vec<&[f64]> = columns.iter().map(|c| &c[..]).collect();
                            inner.chunk(&Chunk::new(start, cols))?;
                            // The buffers back (ignored once the caller is gone).
                            let _ = free_tx.send(columns);
                        }
                        Handoff::Finish => return inner.finish(),
                    }
                }
                // The caller went away without `finish`: leave the file unfinished.
                Ok(())
            })
            .map_err(|e| Error::internal(format!("cannot start the writer thread: {e}")))?;
        Ok(BackgroundSink {
            tx: Some(tx),
            free,
            thread: Some(thread),
        })
    }

    /// Hands `msg` to the thread; if the thread has stopped (an error of the inner sink),
    /// its error.
    fn send(&mut self, msg: Handoff) -> Result<()> {
        let sent = self.tx.as_ref().map(|tx| tx.send(msg).is_ok());
        if sent == Some(true) {
            return Ok(());
        }
        self.tx = None;
        match self.join() {
            Err(e) => Err(e),
            Ok(()) => Err(Error::internal("the writer thread stopped early")),
        }
    }

    /// Waits for the thread and returns its result.
    fn join(&mut self) -> Result<()> {
        match self.thread.take() {
            Some(t) => t
                .join()
                .unwrap_or_else(|_| Err(Error::internal("the writer thread panicked"))),
            None => Ok(()),
        }
    }
}

impl RecordSink for BackgroundSink {
    fn begin(&mut self, schema: &Schema) -> Result<()> {
        self.send(Handoff::Begin(schema.clone()))
    }

    fn chunk(&mut self, chunk: &Chunk<'_>) -> Result<()> {
        let mut columns = self.free.try_recv().unwrap_or_default();
        columns.resize_with(chunk.columns().len(), Vec::new);
        for (dst, src) in columns.iter_mut().zip(chunk.columns()) {
            dst.clear();
            dst.extend_from_slice(src);
        }
        self.send(Handoff::Chunk {
            start: chunk.start(),
            columns,
        })
    }

    fn finish(&mut self) -> Result<()> {
        self.send(Handoff::Finish)?;
        self.tx = None;
        self.join()
    }
}

impl Drop for BackgroundSink {
    fn drop(&mut self) {
        // Closing the channel ends the thread's loop; wait for it so that no write
        // outlives the sink.
        self.tx = None;
        let _ = self.join();
    }
}

/// Appends `v` to `buf` in `format` (shortest round trip, or an integer).
#[inline]
pub fn push_number(buf: &mut Vec<u8>, v: f64, format: NumberFormat, ryu: &mut ryu::Buffer) {
    match format {
        NumberFormat::Integer if v.fract() == 0.0 && v.abs() < 9.0e15 => {
            let mut b = itoa_buf(v as i64);
            buf.extend_from_slice(b.as_bytes_mut());
        }
        _ => {
            if v.is_finite() {
                buf.extend_from_slice(ryu.format_finite(v).as_bytes());
            } else if v.is_nan() {
                buf.extend_from_slice(b"NaN");
            } else if v > 0.0 {
                buf.extend_from_slice(b"inf");
            } else {
                buf.extend_from_slice(b"-inf");
            }
        }
    }
}

/// A small integer formatter (no dependency).
struct IntBuf {
    bytes: [u8; 24],
    start: usize,
}

impl IntBuf {
    fn as_bytes_mut(&mut self) -> &[u8] {
        &self.bytes[self.start..]
    }
}

fn itoa_buf(v: i64) -> IntBuf {
    let mut bytes = [0u8; 24];
    let mut i = bytes.len();
    let neg = v < 0;
    let mut n = v.unsigned_abs();
    loop {
        i -= 1;
        bytes[i] = b'0' + (n % 10) as u8;
        n /= 10;
        if n == 0 {
            break;
        }
    }
    if neg {
        i -= 1;
        bytes[i] = b'-';
    }
    IntBuf { bytes, start: i }
}

impl RecordSink for CsvSink {
    fn begin(&mut self, schema: &Schema) -> Result<()> {
        self.formats = schema.columns.iter().map(|c| c.format).collect();
        let header = schema.names().join(",") + "\n";
        self.write(header.as_bytes())
    }

    fn chunk(&mut self, chunk: &Chunk<'_>) -> Result<()> {
        let mut ryu = ryu::Buffer::new();
        let cols = chunk.columns();
        let mut line = std::mem::take(&mut self.line);
        line.clear();
        for i in 0..chunk.len() {
            for (j, c) in cols.iter().enumerate() {
                if j > 0 {
                    line.push(b',');
                }
                let f = self.formats.get(j).copied().unwrap_or_default();
                push_number(&mut line, c[i], f, &mut ryu);
            }
            line.push(b'\n');
            if line.len() >= 1 << 16 {
                self.write(&line)?;
                line.clear();
            }
        }
        let r = self.write(&line);
        self.line = line;
        self.rows += chunk.len() as u64;
        r
    }

    fn finish(&mut self) -> Result<()> {
        if let Some(mut w) = self.out.take() {
            w.flush().map_err(|e| Error::write(&self.path, e))?;
        }
        Ok(())
    }
}

/// Running statistics of one channel: min, max, mean, RMS, standard deviation.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct ChannelStats {
    /// Smallest value [unit of the channel].
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// Mean.
    pub mean: f64,
    /// Root mean square (about zero: for a dynamic value, its RMS).
    pub rms: f64,
    /// Standard deviation (population).
    pub std: f64,
    #[serde(skip)]
    n: u64,
    #[serde(skip)]
    m2: f64,
    #[serde(skip)]
    sq: f64,
}

impl Default for ChannelStats {
    fn default() -> Self {
        ChannelStats {
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
            mean: 0.0,
            rms: 0.0,
            std: 0.0,
            n: 0,
            m2: 0.0,
            sq: 0.0,
        }
    }
}

impl ChannelStats {
    /// Adds a value (Welford's update for mean and variance).
    #[inline]
    pub fn push(&mut self, v: f64) {
        self.n += 1;
        self.min = self.min.min(v);
        self.max = self.max.max(v);
        let d = v - self.mean;
        self.mean += d / self.n as f64;
        self.m2 += d * (v - self.mean);
        self.sq += v * v;
    }

    /// Adds a block of values at once: the block's min, max, sum of squares, mean and
    /// squared deviations about that mean (two passes over the block, each sum accumulated
    /// in order), merged into the running values by Chan, Golub and LeVeque's pairwise
    /// update ([`ChannelStats::merge_block`]). Deterministic (no fused operations, fixed
    /// order), the same bits as [`RowStats`] on the same blocks, but rounded differently from
    /// [`ChannelStats::push`], the per-value reference (Welford): the test
    /// `block_statistics_match_the_per_value_reference` bounds the difference.
    pub fn push_slice(&mut self, v: &[f64]) {
        if v.is_empty() {
            return;
        }
        let (mut lo, mut hi, mut sum, mut sq) = (f64::INFINITY, f64::NEG_INFINITY, 0.0, 0.0);
        for &x in v {
            (lo, hi) = (lower(lo, x), higher(hi, x));
            sum += x;
            sq += x * x;
        }
        let mean = sum / v.len() as f64;
        let mut dev = 0.0;
        for &x in v {
            let d = x - mean;
            dev += d * d;
        }
        self.merge_block(v.len(), lo, hi, sq, mean, dev);
    }

    /// Merges a block of `nb` values with its min `lo`, max `hi`, sum of squares `sq`, mean
    /// `mean_b` and sum of squared deviations about it `m2_b`.
    #[inline]
    fn merge_block(&mut self, nb: usize, lo: f64, hi: f64, sq: f64, mean_b: f64, m2_b: f64) {
        self.min = self.min.min(lo);
        self.max = self.max.max(hi);
        self.sq += sq;
        let nbf = nb as f64;
        if self.n == 0 {
            self.mean = mean_b;
            self.m2 = m2_b;
        } else {
            let na = self.n as f64;
            let n = na + nbf;
            let delta = mean_b - self.mean;
            self.mean += delta * (nbf / n);
            self.m2 += m2_b + delta * delta * (na * nbf / n);
        }
        self.n += nb as u64;
    }

    /// Finalizes RMS and standard deviation (min = max = 0 for an empty channel).
    pub fn finish(&mut self) {
        if self.n > 0 {
            self.rms = (self.sq / self.n as f64).sqrt();
            self.std = (self.m2 / self.n as f64).sqrt();
        } else {
            self.min = 0.0;
            self.max = 0.0;
        }
    }

    /// Number of values.
    pub fn count(&self) -> u64 {
        self.n
    }
}

/// `min(lo, x)` as one comparison (a vector instruction in a loop): the same value as
/// `lo.min(x)` whenever `lo` is not NaN (a NaN `x` is skipped by both); the running minima
/// start at +inf and so are never NaN.
#[inline(always)]
fn lower(lo: f64, x: f64) -> f64 {
    if x < lo { x } else { lo }
}

/// `max(hi, x)`, as [`lower`].
#[inline(always)]
fn higher(hi: f64, x: f64) -> f64 {
    if x > hi { x } else { hi }
}

/// Block statistics of the columns `1..C` of row-major rows `[f64; C]` (column 0, the
/// abscissa, is skipped): per block of rows, the same two passes and the same merge as
/// [`ChannelStats::push_slice`] on each column (bit for bit), with the columns side by side
/// so that the arithmetic runs across columns in vector registers. This is how the
/// simulation accumulates the statistics of its records: per chunk, not per record.
#[derive(Debug, Clone)]
pub struct RowStats<const C: usize> {
    stats: Vec<ChannelStats>,
}

impl<const C: usize> Default for RowStats<C> {
    fn default() -> Self {
        RowStats::new(C)
    }
}

impl<const C: usize> RowStats<C> {
    /// Statistics of the columns `1..columns` (at most `C`; the columns after them, e.g.
    /// flags, are ignored).
    pub fn new(columns: usize) -> Self {
        RowStats {
            stats: vec![ChannelStats::default(); columns.min(C).saturating_sub(1)],
        }
    }

    /// Adds a block of rows (with the widest vector instructions of the CPU: the same
    /// additions, multiplications and comparisons in the same order on every instruction
    /// set, so the same bits).
    pub fn push_rows(&mut self, rows: &[[f64; C]]) {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f") {
                // SAFETY: the CPU has AVX-512F (checked just above).
                return unsafe { self.push_rows_avx512(rows) };
            }
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU has AVX2 (checked just above).
                return unsafe { self.push_rows_avx2(rows) };
            }
        }
        self.push_rows_with(rows);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    fn push_rows_avx512(&mut self, rows: &[[f64; C]]) {
        self.push_rows_with(rows);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn push_rows_avx2(&mut self, rows: &[[f64; C]]) {
        self.push_rows_with(rows);
    }

    /// [`RowStats::push_rows`], inlined into each instruction-set variant.
    #[inline(always)]
    fn push_rows_with(&mut self, rows: &[[f64; C]]) {
        if rows.is_empty() {
            return;
        }
        let mut lo = [f64::INFINITY; C];
        let mut hi = [f64::NEG_INFINITY; C];
        let mut sum = [0.0; C];
        let mut sq = [0.0; C];
        for r in rows {
            for j in 0..C {
                let x = r[j];
                lo[j] = lower(lo[j], x);
                hi[j] = higher(hi[j], x);
                sum[j] += x;
                sq[j] += x * x;
            }
        }
        let nb = rows.len() as f64;
        let mut mean = [0.0; C];
        for (m, s) in mean.iter_mut().zip(&sum) {
            *m = s / nb;
        }
        let mut dev = [0.0; C];
        for r in rows {
            for j in 0..C {
                let d = r[j] - mean[j];
                dev[j] += d * d;
            }
        }
        for (j, s) in self.stats.iter_mut().enumerate() {
            let k = j + 1;
            s.merge_block(rows.len(), lo[k], hi[k], sq[k], mean[k], dev[k]);
        }
    }

    /// The finished statistics of columns `1..C`.
    pub fn finish(mut self) -> Vec<ChannelStats> {
        for s in &mut self.stats {
            s.finish();
        }
        self.stats
    }
}

/// Statistics of every column but the first (the abscissa) of a history.
#[derive(Debug, Default)]
pub struct StatisticsSink {
    names: Vec<String>,
    stats: Vec<ChannelStats>,
}

impl StatisticsSink {
    /// An empty accumulator.
    pub fn new() -> StatisticsSink {
        StatisticsSink::default()
    }

    /// The statistics per column name (available after [`RecordSink::finish`]).
    pub fn into_stats(self) -> Vec<(String, ChannelStats)> {
        self.names.into_iter().zip(self.stats).collect()
    }
}

impl RecordSink for StatisticsSink {
    fn begin(&mut self, schema: &Schema) -> Result<()> {
        self.names = schema
            .columns
            .iter()
            .skip(1)
            .map(|c| c.name.clone())
            .collect();
        self.stats = vec![ChannelStats::default(); self.names.len()];
        Ok(())
    }
    fn chunk(&mut self, chunk: &Chunk<'_>) -> Result<()> {
        for (s, c) in self.stats.iter_mut().zip(chunk.columns().iter().skip(1)) {
            s.push_slice(c);
        }
        Ok(())
    }
    fn finish(&mut self) -> Result<()> {
        for s in &mut self.stats {
            s.finish();
        }
        Ok(())
    }
}

/// Column-major buffers for one chunk of a history, reused from chunk to chunk.
#[derive(Debug, Clone)]
pub(crate) struct ColumnBuffer {
    pub cols: Vec<Vec<f64>>,
    pub start: u64,
}

impl ColumnBuffer {
    pub fn new(ncols: usize, capacity: usize) -> ColumnBuffer {
        ColumnBuffer {
            cols: (0..ncols).map(|_| Vec::with_capacity(capacity)).collect(),
            start: 0,
        }
    }

    pub fn clear(&mut self) {
        for c in &mut self.cols {
            c.clear();
        }
    }

    /// Appends row-major rows (column `j` of every row to column buffer `j`).
    pub fn push_rows<const C: usize>(&mut self, rows: &[[f64; C]]) {
        for (j, c) in self.cols.iter_mut().enumerate().take(C) {
            c.extend(rows.iter().map(|r| r[j]));
        }
    }

    #[inline]
    pub fn push_row(&mut self, values: &[f64]) {
        for (c, v) in self.cols.iter_mut().zip(values) {
            c.push(*v);
        }
    }

    pub fn chunk(&self) -> Chunk<'_> {
        Chunk::new(self.start, self.cols.iter().map(|c| c.as_slice()).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sink that records its calls and fails on the chunk starting at `fail_at`.
    struct Recorder {
        calls: std::sync::Arc<std::sync::Mutex<Vec<String>>>,
        fail_at: Option<u64>,
    }

    impl RecordSink for Recorder {
        fn begin(&mut self, schema: &Schema) -> Result<()> {
            self.calls
                .lock()
                .unwrap()
                .push(format!("begin {}", schema.names().join(",")));
            Ok(())
        }
        fn chunk(&mut self, chunk: &Chunk<'_>) -> Result<()> {
            if Some(chunk.start()) == self.fail_at {
                return Err(Error::internal(format!("refused chunk {}", chunk.start())));
            }
            let first: Vec<String> = chunk.columns().iter().map(|c| format!("{:?}", c)).collect();
            self.calls
                .lock()
                .unwrap()
                .push(format!("chunk {} {}", chunk.start(), first.join(";")));
            Ok(())
        }
        fn finish(&mut self) -> Result<()> {
            self.calls.lock().unwrap().push("finish".into());
            Ok(())
        }
    }

    #[test]
    fn background_sink_writes_the_same_bytes_and_passes_errors_on() {
        let dir = std::env::temp_dir().join(format!("haulsim-bg-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let schema = Schema::new(
            "t",
            vec![
                Column::new("t_s", "s", "time"),
                Column::new("F_N", "N", "force"),
            ],
        );
        let t: Vec<f64> = (0..5000).map(|i| i as f64 * 0.005).collect();
        let f: Vec<f64> = (0..5000).map(|i| (i as f64 * 0.37).sin() * 1e4).collect();
        let write = |sink: &mut dyn RecordSink| {
            sink.begin(&schema).unwrap();
            for start in (0..t.len()).step_by(700) {
                let end = (start + 700).min(t.len());
                sink.chunk(&Chunk::new(
                    start as u64,
                    vec![&t[start..end], &f[start..end]],
                ))
                .unwrap();
            }
            sink.finish().unwrap();
        };
        let (a, b) = (dir.join("direct.csv"), dir.join("background.csv"));
        write(&mut CsvSink::create(&a).unwrap());
        write(&mut BackgroundSink::new(Box::new(CsvSink::create(&b).unwrap())).unwrap());
        assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());

        // The inner sink sees the same calls in order; its error reaches the caller.
        let calls = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
        let mut ok = BackgroundSink::new(Box::new(Recorder {
            calls: calls.clone(),
            fail_at: None,
        }))
        .unwrap();
        ok.begin(&schema).unwrap();
        ok.chunk(&Chunk::new(0, vec![&t[..2], &f[..2]])).unwrap();
        ok.chunk(&Chunk::new(2, vec![&t[2..3], &f[2..3]])).unwrap();
        ok.finish().unwrap();
        let got = calls.lock().unwrap().clone();
        assert_eq!(got.len(), 4);
        assert_eq!(got[0], "begin t_s,F_N");
        assert!(got[1].starts_with("chunk 0 [0.0, 0.005]"), "{}", got[1]);
        assert!(got[2].starts_with("chunk 2 [0.01]"), "{}", got[2]);
        assert_eq!(got[3], "finish");

        let mut bad = BackgroundSink::new(Box::new(Recorder {
            calls: std::sync::Arc::new(std::sync::Mutex::new(Vec::new())),
            fail_at: Some(1),
        }))
        .unwrap();
        bad.begin(&schema).unwrap();
        bad.chunk(&Chunk::new(0, vec![&t[..1], &f[..1]])).unwrap();
        // The failing chunk is handed over; its error comes with a later call at the latest.
        let mut seen = bad.chunk(&Chunk::new(1, vec![&t[1..2], &f[1..2]])).err();
        for k in 2..10u64 {
            if seen.is_some() {
                break;
            }
            seen = bad.chunk(&Chunk::new(k, vec![&t[..1], &f[..1]])).err();
        }
        let e = seen
            .or_else(|| bad.finish().err())
            .expect("the inner error");
        assert!(e.to_string().contains("refused chunk 1"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn csv_sink_writes_a_plain_table_that_round_trips() {
        let dir = std::env::temp_dir().join(format!("haulsim-csv-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.csv");
        let schema = Schema::new(
            "t",
            vec![
                Column::new("t_s", "s", "time"),
                Column::new("F_N", "N", "force"),
                Column::integer("flag", "-", "flag"),
            ],
        );
        let vals = [0.1 + 0.2, -1.0e-300, 12345.678901234567, 0.0, -0.0];
        let mut s = CsvSink::create(&p).unwrap();
        s.begin(&schema).unwrap();
        let t = [0.0, 0.005, 0.01, 0.015, 0.02];
        let flags = [1.0, 0.0, 1.0, 1.0, 0.0];
        s.chunk(&Chunk::new(0, vec![&t[..2], &vals[..2], &flags[..2]]))
            .unwrap();
        s.chunk(&Chunk::new(2, vec![&t[2..], &vals[2..], &flags[2..]]))
            .unwrap();
        s.finish().unwrap();
        let text = std::fs::read_to_string(&p).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some("t_s,F_N,flag"));
        for (i, l) in lines.enumerate() {
            let f: Vec<&str> = l.split(',').collect();
            assert_eq!(f[0].parse::<f64>().unwrap(), t[i]);
            assert_eq!(f[1].parse::<f64>().unwrap().to_bits(), vals[i].to_bits());
            assert_eq!(f[2], if flags[i] == 1.0 { "1" } else { "0" });
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// Neumaier's compensated sum (error about one rounding of the result, independent of n).
    fn compensated(v: impl Iterator<Item = f64>) -> f64 {
        let (mut s, mut c) = (0.0f64, 0.0f64);
        for x in v {
            let t = s + x;
            c += if s.abs() >= x.abs() {
                (s - t) + x
            } else {
                (x - t) + s
            };
            s = t;
        }
        s + c
    }

    /// The block update against the per-value Welford reference and against an accurate
    /// two-pass value (compensated sums), on data with a large mean and a small spread (the
    /// hard case for a variance: mean / std = 1.4e4), split into blocks of several sizes.
    /// Min, max and count exact; mean and RMS within 1e-13 relative; the standard deviation
    /// within 1e-10 relative of the accurate value for both methods (the bound of a
    /// backward-stable update is about n eps mean/std = 1e5 x 1.1e-16 x 1.4e4 = 1.6e-7 in the
    /// worst case; the errors measured are far below it, see `max_err` in the message).
    #[test]
    fn block_statistics_match_the_per_value_reference() {
        let mut u = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            u ^= u << 13;
            u ^= u >> 7;
            u ^= u << 17;
            (u >> 11) as f64 / (1u64 << 53) as f64
        };
        let v: Vec<f64> = (0..100_003)
            .map(|i| 1.0e4 + (i as f64 * 0.01).sin() + 1e-3 * next())
            .collect();
        let n = v.len() as f64;
        let mean = compensated(v.iter().copied()) / n;
        let std = (compensated(v.iter().map(|x| (x - mean) * (x - mean))) / n).sqrt();
        let rms = (compensated(v.iter().map(|x| x * x)) / n).sqrt();
        let mut reference = ChannelStats::default();
        for &x in &v {
            reference.push(x);
        }
        reference.finish();
        let rel = |a: f64, b: f64| ((a - b) / b).abs();
        let check = |s: &ChannelStats, what: &str| {
            assert!(
                rel(s.mean, mean) < 1e-13,
                "{what}: mean {:e}",
                rel(s.mean, mean)
            );
            assert!(rel(s.rms, rms) < 1e-13, "{what}: rms {:e}", rel(s.rms, rms));
            assert!(rel(s.std, std) < 1e-10, "{what}: std {:e}", rel(s.std, std));
        };
        check(&reference, "per-value reference");
        for block in [1usize, 3, 4, 7, 4096, 100_003] {
            let mut s = ChannelStats::default();
            for c in v.chunks(block) {
                s.push_slice(c);
            }
            s.push_slice(&[]);
            s.finish();
            assert_eq!(s.count(), reference.count());
            assert_eq!(s.min.to_bits(), reference.min.to_bits());
            assert_eq!(s.max.to_bits(), reference.max.to_bits());
            check(&s, &format!("blocks of {block}"));
        }
    }

    /// The row-major block statistics equal the per-column ones bit for bit.
    #[test]
    fn row_statistics_equal_column_statistics_bitwise() {
        let rows: Vec<[f64; 5]> = (0..10_001)
            .map(|i| {
                let x = i as f64;
                [
                    x,
                    (0.1 * x).sin(),
                    1e3 + (0.37 * x).cos(),
                    -x * x,
                    (i % 7) as f64,
                ]
            })
            .collect();
        let mut r = RowStats::<5>::default();
        // the baseline instruction set, against the widest of this CPU in `r`
        let mut base = RowStats::<5>::default();
        let mut c = vec![ChannelStats::default(); 4];
        for block in rows.chunks(4096) {
            r.push_rows(block);
            base.push_rows_with(block);
            for (j, s) in c.iter_mut().enumerate() {
                let col: Vec<f64> = block.iter().map(|row| row[j + 1]).collect();
                s.push_slice(&col);
            }
        }
        let r = r.finish();
        let base = base.finish();
        for (a, b) in r.iter().zip(&base) {
            for (x, y) in [
                (a.min, b.min),
                (a.max, b.max),
                (a.mean, b.mean),
                (a.rms, b.rms),
                (a.std, b.std),
            ] {
                assert_eq!(x.to_bits(), y.to_bits());
            }
        }
        for (a, mut b) in r.iter().zip(c) {
            b.finish();
            for (x, y) in [
                (a.min, b.min),
                (a.max, b.max),
                (a.mean, b.mean),
                (a.rms, b.rms),
                (a.std, b.std),
            ] {
                assert_eq!(x.to_bits(), y.to_bits());
            }
            assert_eq!(a.count(), b.count());
        }
    }

    #[test]
    fn integers_format() {
        for v in [0i64, 7, -12, 1234567890123] {
            let mut b = itoa_buf(v);
            assert_eq!(
                std::str::from_utf8(b.as_bytes_mut()).unwrap(),
                v.to_string()
            );
        }
    }
}
