//! RPC-III time histories (MTS; `.rsp`, `.rpc`, `.tim`), the exchange format of nCode,
//! FEMFAT, Adams and road-simulator rigs.
//!
//! Layout (as MTS defines it and open readers implement it):
//! - a header of 128-byte records, `key` (32 bytes) + `value` (96 bytes), NUL-padded ASCII,
//!   four records per 512-byte block, `NUM_HEADER_BLOCKS` blocks; the first three records are
//!   `FORMAT`, `NUM_HEADER_BLOCKS` and `NUM_PARAMS` (the number of records used), the others in
//!   any order;
//! - then the data, demultiplexed: for each group, for each channel, `PTS_PER_GROUP`
//!   consecutive samples (a group is `PTS_PER_GROUP / PTS_PER_FRAME` frames); `FRAMES` frames
//!   of `PTS_PER_FRAME` points in all;
//! - `DATA_TYPE = SHORT_INTEGER` (little-endian i16, engineering value = integer ×
//!   `SCALE.CHAN_n`) or `FLOATING_POINT` (little-endian f32, the value itself).
//!
//! This writer: `FORMAT = BINARY`, one frame per group (`PTS_PER_FRAME = PTS_PER_GROUP`,
//! 1024 by default), `INT_FULL_SCALE = 32752`, `SCALE.CHAN_n` = max |x| / 32752 of the channel
//! (or a fixed full scale / 32752), the last group padded with each channel's last value,
//! `SAMPLES` = the true number of samples (an extension other readers ignore),
//! `LOWER_LIMIT`/`UPPER_LIMIT` = the channel's min/max. Quantization bound: every
//! SHORT_INTEGER sample reads back within `SCALE/2` of the value written (see docs/io.md);
//! FLOATING_POINT within `|x|·2^-24`.
//!
//! The time column (`t_s` by default) is not a channel: RPC-III time is `i·DELTA_T`. The
//! reader adds `t_s = i·DELTA_T` (from 0) as the first column.

use std::fs::File;
use std::io::{BufReader, BufWriter, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use crate::atomic::{AtomicFile, sibling_temp};
use crate::error::{IoError, Result, RowRef};
use crate::table::{Chunk, Metadata, Schema, TableSink, TableSource, check_width};
use crate::units::{name_suffix, suffix_of_unit, unit_of_name};

const FORMAT: &str = "RPC-III";
const RECORD: usize = 128;
const BLOCK: usize = 512;
const KEY_LEN: usize = 32;
/// Integer full scale written (`INT_FULL_SCALE`); 2^15 - 16, the value MTS programs use.
pub const INT_FULL_SCALE: i32 = 32752;

/// Sample type of the data section.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rpc3DataType {
    /// 16-bit integers scaled by `SCALE.CHAN_n` (what every RPC-III program reads).
    ShortInteger,
    /// 32-bit IEEE floats (not read by RPC III 5.0x programs).
    FloatingPoint,
}

/// Options of [`Rpc3Writer`].
#[derive(Debug, Clone, PartialEq)]
pub struct Rpc3Options {
    /// Sample type.
    pub data_type: Rpc3DataType,
    /// Points per group (= per frame); a power of two in 256..=16384.
    pub pts_per_group: usize,
    /// Fixed full scale (largest |value|) per written channel, in channel order. `None`: the
    /// writer finds max |x| itself, which takes a second pass over a temporary spool file of
    /// 8 bytes per sample beside the output. Values beyond a fixed full scale are an error.
    pub full_scale: Option<Vec<f64>>,
    /// Name of the time column (not written; checked for a uniform step equal to
    /// `DELTA_T`). `None`: every column is a channel.
    pub time_column: Option<String>,
    /// Relative tolerance of the time-step check.
    pub time_tolerance: f64,
}

impl Default for Rpc3Options {
    fn default() -> Self {
        Rpc3Options {
            data_type: Rpc3DataType::ShortInteger,
            pts_per_group: 1024,
            full_scale: None,
            time_column: Some("t_s".into()),
            time_tolerance: 1e-6,
        }
    }
}

/// Header keys the writer sets itself (metadata entries with these keys are not copied).
fn is_structural(key: &str) -> bool {
    const FIXED: &[&str] = &[
        "FORMAT",
        "NUM_HEADER_BLOCKS",
        "NUM_PARAMS",
        "FILE_TYPE",
        "TIME_TYPE",
        "DATA_TYPE",
        "DELTA_T",
        "CHANNELS",
        "PTS_PER_FRAME",
        "PTS_PER_GROUP",
        "FRAMES",
        "INT_FULL_SCALE",
        "SAMPLES",
        "BYPASS_FILTER",
        "HALF_FRAMES",
        "REPEATS",
        "PARTITIONS",
        "OPERATION",
    ];
    FIXED.contains(&key)
        || key.contains(".CHAN_")
        || key.starts_with("PART.")
        || key.starts_with("NCODE_STAT")
}

fn fmt_f64(v: f64) -> String {
    zmij::Buffer::new().format(v).to_string()
}

/// How the data section is produced.
enum Mode {
    /// Quantized/converted as it streams; the header is reserved and written at the end.
    Direct { out: AtomicFile, scales: Vec<f64> },
    /// Raw f64 groups spooled to a temporary; converted at the end once max |x| is known.
    Spool {
        spool: BufWriter<File>,
        spool_path: PathBuf,
    },
}

/// Streaming RPC-III writer (a [`TableSink`]); see the module documentation.
pub struct Rpc3Writer {
    path: PathBuf,
    schema: Schema,
    /// Indices of the written channels in the schema.
    chans: Vec<usize>,
    time: Option<usize>,
    dt: Option<f64>,
    opts: Rpc3Options,
    header_blocks: usize,
    meta: Vec<(String, String)>,
    skipped: Vec<String>,
    mode: Option<Mode>,
    group: Vec<Vec<f64>>,
    groups: u64,
    rows: u64,
    min: Vec<f64>,
    max: Vec<f64>,
    last_t: Option<(f64, f64, u64)>,
    buf: Vec<u8>,
}

fn header_param_count(nchan: usize, nmeta: usize) -> usize {
    // FORMAT NUM_HEADER_BLOCKS NUM_PARAMS FILE_TYPE TIME_TYPE DATA_TYPE DELTA_T CHANNELS
    // PTS_PER_FRAME PTS_PER_GROUP FRAMES SAMPLES INT_FULL_SCALE BYPASS_FILTER HALF_FRAMES
    // REPEATS PARTITIONS PART.CHAN_1 PART.NCHAN_1 OPERATION = 20, then 6 per channel.
    20 + 6 * nchan + nmeta
}

impl Rpc3Writer {
    /// Creates `path` (under a temporary name until [`TableSink::finish`]). `delta_t_s` is the
    /// sample interval [s]; `None` takes the first step of the time column.
    pub fn create(
        path: &Path,
        schema: Schema,
        metadata: &Metadata,
        delta_t_s: Option<f64>,
        options: &Rpc3Options,
    ) -> Result<Rpc3Writer> {
        let ppg = options.pts_per_group;
        if !(256..=16384).contains(&ppg) || !ppg.is_power_of_two() {
            return Err(IoError::usage(
                path,
                format!("pts_per_group {ppg}: expected a power of two in 256..=16384"),
            ));
        }
        if let Some(dt) = delta_t_s
            && !(dt.is_finite() && dt > 0.0)
        {
            return Err(IoError::usage(path, format!("DELTA_T {dt}: expected > 0")));
        }
        let time = match &options.time_column {
            Some(t) => schema.index(t),
            None => None,
        };
        if time.is_none() && delta_t_s.is_none() {
            return Err(IoError::usage(
                path,
                "no time column in the table and no DELTA_T given",
            ));
        }
        let chans: Vec<usize> = (0..schema.len()).filter(|&i| Some(i) != time).collect();
        if chans.is_empty() {
            return Err(IoError::usage(path, "no channel to write besides the time"));
        }
        for &c in &chans {
            let name = &schema.names()[c];
            if name.len() > 95 || !name.is_ascii() {
                return Err(IoError::usage(
                    path,
                    format!("channel `{name}`: RPC-III descriptions are ASCII of at most 95 bytes"),
                ));
            }
        }
        let scales = match &options.full_scale {
            Some(fs) => {
                if fs.len() != chans.len() {
                    return Err(IoError::ChannelCount {
                        path: path.to_path_buf(),
                        found: fs.len(),
                        expected: chans.len(),
                        context: Some("full_scale values, one per written channel".into()),
                    });
                }
                if let Some(v) = fs.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
                    return Err(IoError::usage(
                        path,
                        format!("full scale {v}: expected > 0"),
                    ));
                }
                Some(fs.iter().map(|f| f / f64::from(INT_FULL_SCALE)).collect())
            }
            None => None,
        };
        let mut meta = Vec::new();
        let mut skipped = Vec::new();
        for (k, v) in metadata.entries() {
            let key = k.strip_prefix("rpc3.").unwrap_or(k);
            if is_structural(key) {
                continue;
            }
            let printable = |s: &str| s.bytes().all(|b| (0x20..0x7f).contains(&b));
            if key.is_empty() || key.len() > 31 || v.len() > 95 || !printable(key) || !printable(v)
            {
                skipped.push(k.clone());
            } else {
                meta.push((key.to_string(), v.clone()));
            }
        }
        let nparams = header_param_count(chans.len(), meta.len());
        let header_blocks = nparams.div_ceil(4);
        let mode = match (options.data_type, scales) {
            (Rpc3DataType::ShortInteger, None) => {
                let spool_path = sibling_temp(path, "spool");
                let f = File::create(&spool_path).map_err(|e| IoError::io(path, e))?;
                Mode::Spool {
                    spool: BufWriter::with_capacity(1 << 17, f),
                    spool_path,
                }
            }
            (dt, scales) => {
                let mut out = AtomicFile::create(path)?;
                out.write_all(&vec![0u8; header_blocks * BLOCK])
                    .map_err(|e| IoError::io(path, e))?;
                let scales = match dt {
                    Rpc3DataType::FloatingPoint => vec![1.0; chans.len()],
                    Rpc3DataType::ShortInteger => scales.expect("matched"),
                };
                Mode::Direct { out, scales }
            }
        };
        let n = chans.len();
        Ok(Rpc3Writer {
            path: path.to_path_buf(),
            schema,
            chans,
            time,
            dt: delta_t_s,
            opts: options.clone(),
            header_blocks,
            meta,
            skipped,
            mode: Some(mode),
            group: (0..n).map(|_| Vec::with_capacity(ppg)).collect(),
            groups: 0,
            rows: 0,
            min: vec![f64::INFINITY; n],
            max: vec![f64::NEG_INFINITY; n],
            last_t: None,
            buf: Vec::with_capacity(ppg * 8),
        })
    }

    /// Metadata keys that did not fit an RPC-III header record (key ≤ 31, value ≤ 95
    /// printable ASCII bytes) and were not written.
    pub fn skipped_metadata(&self) -> &[String] {
        &self.skipped
    }

    /// Rows accepted so far.
    pub fn rows_written(&self) -> u64 {
        self.rows
    }

    fn check_time(&mut self, t: f64, row: u64) -> Result<()> {
        let name = || self.schema.names()[self.time.expect("time column")].clone();
        if !t.is_finite() {
            return Err(IoError::NonFinite {
                path: self.path.clone(),
                column: name(),
                at: RowRef::row(row),
                value: format!("{t}"),
            });
        }
        if let Some((prev, _, _)) = self.last_t {
            if t <= prev {
                return Err(IoError::TimeNotIncreasing {
                    path: self.path.clone(),
                    column: name(),
                    at: RowRef::row(row),
                    previous: prev,
                    value: t,
                });
            }
            let step = t - prev;
            let dt = *self.dt.get_or_insert(step);
            let tol = self.opts.time_tolerance * dt + 8.0 * f64::EPSILON * t.abs();
            if (step - dt).abs() > tol {
                return Err(IoError::TimeNotUniform {
                    path: self.path.clone(),
                    column: name(),
                    at: RowRef::row(row),
                    step,
                    mean: dt,
                    tolerance: tol,
                });
            }
        }
        self.last_t = Some((t, 0.0, row));
        Ok(())
    }

    /// Writes the buffered group (padded with each channel's last value).
    fn emit_group(&mut self) -> Result<()> {
        let ppg = self.opts.pts_per_group;
        let path = self.path.clone();
        let mode = self
            .mode
            .as_mut()
            .ok_or_else(|| IoError::usage(&path, "write after finish"))?;
        for (k, g) in self.group.iter_mut().enumerate() {
            let last = g.last().copied().unwrap_or(0.0);
            g.resize(ppg, last);
            self.buf.clear();
            match mode {
                Mode::Spool { spool, .. } => {
                    for v in g.iter() {
                        self.buf.extend_from_slice(&v.to_le_bytes());
                    }
                    spool
                        .write_all(&self.buf)
                        .map_err(|e| IoError::io(&path, e))?;
                }
                Mode::Direct { out, scales } => {
                    match self.opts.data_type {
                        Rpc3DataType::FloatingPoint => {
                            for v in g.iter() {
                                self.buf.extend_from_slice(&(*v as f32).to_le_bytes());
                            }
                        }
                        Rpc3DataType::ShortInteger => {
                            let s = scales[k];
                            for (i, v) in g.iter().enumerate() {
                                let q = quantize(*v, s).ok_or_else(|| IoError::OutOfRange {
                                    path: path.clone(),
                                    column: self.schema.names()[self.chans[k]].clone(),
                                    at: RowRef::row(self.groups * ppg as u64 + i as u64 + 1),
                                    value: *v,
                                    full_scale: s * f64::from(INT_FULL_SCALE),
                                })?;
                                self.buf.extend_from_slice(&q.to_le_bytes());
                            }
                        }
                    }
                    out.write_all(&self.buf)
                        .map_err(|e| IoError::io(&path, e))?;
                }
            }
            g.clear();
        }
        self.groups += 1;
        Ok(())
    }

    fn header(&self, scales: &[f64]) -> Vec<(String, String)> {
        let n = self.chans.len();
        let ppg = self.opts.pts_per_group;
        let mut h: Vec<(String, String)> = vec![
            ("FORMAT".into(), "BINARY".into()),
            ("NUM_HEADER_BLOCKS".into(), self.header_blocks.to_string()),
            (
                "NUM_PARAMS".into(),
                header_param_count(n, self.meta.len()).to_string(),
            ),
            ("FILE_TYPE".into(), "TIME_HISTORY".into()),
            ("TIME_TYPE".into(), "RESPONSE".into()),
            (
                "DATA_TYPE".into(),
                match self.opts.data_type {
                    Rpc3DataType::ShortInteger => "SHORT_INTEGER".into(),
                    Rpc3DataType::FloatingPoint => "FLOATING_POINT".into(),
                },
            ),
            ("DELTA_T".into(), fmt_f64(self.dt.unwrap_or(1.0))),
            ("CHANNELS".into(), n.to_string()),
            ("PTS_PER_FRAME".into(), ppg.to_string()),
            ("PTS_PER_GROUP".into(), ppg.to_string()),
            ("FRAMES".into(), self.groups.to_string()),
            ("SAMPLES".into(), self.rows.to_string()),
            ("INT_FULL_SCALE".into(), INT_FULL_SCALE.to_string()),
            ("BYPASS_FILTER".into(), "0".into()),
            ("HALF_FRAMES".into(), "0".into()),
            ("REPEATS".into(), "1".into()),
            ("PARTITIONS".into(), "1".into()),
            ("PART.CHAN_1".into(), "1".into()),
            ("PART.NCHAN_1".into(), n.to_string()),
            (
                "OPERATION".into(),
                format!("haulsim-io {}", env!("CARGO_PKG_VERSION")),
            ),
        ];
        for (k, &c) in self.chans.iter().enumerate() {
            let i = k + 1;
            let name = &self.schema.names()[c];
            let (lo, hi) = if self.rows == 0 {
                (0.0, 0.0)
            } else {
                (self.min[k], self.max[k])
            };
            h.push((format!("DESC.CHAN_{i}"), name.clone()));
            h.push((format!("UNITS.CHAN_{i}"), unit_of_name(name).to_string()));
            h.push((format!("SCALE.CHAN_{i}"), fmt_f64(scales[k])));
            h.push((format!("LOWER_LIMIT.CHAN_{i}"), fmt_f64(lo)));
            h.push((format!("UPPER_LIMIT.CHAN_{i}"), fmt_f64(hi)));
            h.push((format!("MAP.CHAN_{i}"), i.to_string()));
        }
        h.extend(self.meta.iter().cloned());
        debug_assert_eq!(h.len(), header_param_count(n, self.meta.len()));
        h
    }

    fn header_bytes(&self, scales: &[f64]) -> Vec<u8> {
        let mut out = vec![0u8; self.header_blocks * BLOCK];
        for (i, (k, v)) in self.header(scales).iter().enumerate() {
            let rec = &mut out[i * RECORD..(i + 1) * RECORD];
            let kb = k.as_bytes();
            let vb = v.as_bytes();
            rec[..kb.len().min(KEY_LEN - 1)].copy_from_slice(&kb[..kb.len().min(KEY_LEN - 1)]);
            let vl = vb.len().min(RECORD - KEY_LEN - 1);
            rec[KEY_LEN..KEY_LEN + vl].copy_from_slice(&vb[..vl]);
        }
        out
    }
}

/// `round(x / scale)` as i16 when it lies within ±32767 (`None` otherwise).
#[inline]
fn quantize(x: f64, scale: f64) -> Option<i16> {
    let q = (x / scale).round();
    (q.abs() <= 32767.0).then_some(q as i16)
}

impl TableSink for Rpc3Writer {
    fn schema(&self) -> &Schema {
        &self.schema
    }

    fn write_chunk(&mut self, chunk: &Chunk) -> Result<()> {
        if self.mode.is_none() {
            return Err(IoError::usage(&self.path, "write after finish"));
        }
        check_width(chunk, &self.schema, &self.path)?;
        let ppg = self.opts.pts_per_group;
        for r in 0..chunk.rows() {
            let row = self.rows + 1;
            if let Some(t) = self.time {
                self.check_time(chunk.column(t)[r], row)?;
            }
            for (k, &c) in self.chans.iter().enumerate() {
                let v = chunk.column(c)[r];
                if !v.is_finite() {
                    return Err(IoError::NonFinite {
                        path: self.path.clone(),
                        column: self.schema.names()[c].clone(),
                        at: RowRef::row(row),
                        value: format!("{v}"),
                    });
                }
                self.min[k] = self.min[k].min(v);
                self.max[k] = self.max[k].max(v);
                self.group[k].push(v);
            }
            self.rows += 1;
            if self.group[0].len() == ppg {
                self.emit_group()?;
            }
        }
        Ok(())
    }

    fn finish(&mut self) -> Result<()> {
        if self.mode.is_none() {
            return Err(IoError::usage(&self.path, "finish called twice"));
        }
        if self.rows == 0 {
            self.mode = None;
            return Err(IoError::usage(&self.path, "no rows written"));
        }
        if !self.group[0].is_empty() {
            self.emit_group()?;
        }
        if self.dt.is_none() {
            return Err(IoError::TooFewRows {
                path: self.path.clone(),
                rows: self.rows,
                min: 2,
            });
        }
        let path = self.path.clone();
        match self.mode.take().expect("checked") {
            Mode::Direct { mut out, scales } => {
                let header = self.header_bytes(&scales);
                out.seek(SeekFrom::Start(0))
                    .and_then(|_| out.write_all(&header))
                    .map_err(|e| IoError::io(&path, e))?;
                out.commit()?;
            }
            Mode::Spool { spool, spool_path } => {
                let result = self.convert_spool(spool, &spool_path);
                let _ = std::fs::remove_file(&spool_path);
                result?;
            }
        }
        Ok(())
    }
}

impl Rpc3Writer {
    fn convert_spool(&self, spool: BufWriter<File>, spool_path: &Path) -> Result<()> {
        let path = &self.path;
        spool
            .into_inner()
            .map_err(|e| IoError::io(path, e.into_error()))?;
        let scales: Vec<f64> = self
            .min
            .iter()
            .zip(&self.max)
            .map(|(lo, hi)| {
                let s = lo.abs().max(hi.abs()) / f64::from(INT_FULL_SCALE);
                if s > 0.0 && s.is_finite() { s } else { 1.0 }
            })
            .collect();
        let mut out = AtomicFile::create(path)?;
        out.write_all(&self.header_bytes(&scales))
            .map_err(|e| IoError::io(path, e))?;
        let f = File::open(spool_path).map_err(|e| IoError::io(path, e))?;
        let mut rd = BufReader::with_capacity(1 << 17, f);
        let ppg = self.opts.pts_per_group;
        let mut raw = vec![0u8; ppg * 8];
        let mut q = Vec::with_capacity(ppg * 2);
        for g in 0..self.groups {
            for (k, &s) in scales.iter().enumerate() {
                rd.read_exact(&mut raw).map_err(|e| IoError::io(path, e))?;
                q.clear();
                for (i, b) in raw.chunks_exact(8).enumerate() {
                    let v = f64::from_le_bytes(b.try_into().expect("8 bytes"));
                    let x = quantize(v, s).ok_or_else(|| IoError::OutOfRange {
                        path: path.clone(),
                        column: self.schema.names()[self.chans[k]].clone(),
                        at: RowRef::row(g * ppg as u64 + i as u64 + 1),
                        value: v,
                        full_scale: s * f64::from(INT_FULL_SCALE),
                    })?;
                    q.extend_from_slice(&x.to_le_bytes());
                }
                out.write_all(&q).map_err(|e| IoError::io(path, e))?;
            }
        }
        out.commit()?;
        Ok(())
    }
}

/// One channel as the header describes it.
#[derive(Debug, Clone, PartialEq)]
pub struct Rpc3Channel {
    /// `DESC.CHAN_n` as written.
    pub description: String,
    /// `UNITS.CHAN_n` as written.
    pub units: String,
    /// `SCALE.CHAN_n` (1 for FLOATING_POINT data, where it is not applied).
    pub scale: f64,
}

/// Streaming RPC-III reader (a [`TableSource`]): one group per chunk.
pub struct Rpc3Reader {
    file: BufReader<File>,
    path: PathBuf,
    schema: Schema,
    metadata: Metadata,
    channels: Vec<Rpc3Channel>,
    header: Vec<(String, String)>,
    dt: f64,
    data_type: Rpc3DataType,
    big_endian: bool,
    ppg: usize,
    /// Points per channel of each group (the last group may be shorter).
    group_points: Vec<usize>,
    next_group: usize,
    samples: u64,
    rows: u64,
    add_time: bool,
    raw: Vec<u8>,
}

fn parse_int(path: &Path, key: &str, v: &str) -> Result<i64> {
    v.trim()
        .parse::<i64>()
        .or_else(|_| {
            // Some writers put integers as reals (`2048.0`).
            v.trim()
                .parse::<f64>()
                .ok()
                .filter(|f| f.fract() == 0.0 && f.abs() < 1e15)
                .map(|f| f as i64)
                .ok_or(())
        })
        .map_err(|_| IoError::malformed(path, FORMAT, format!("{key} = `{v}` is not an integer")))
}

fn parse_real(path: &Path, key: &str, v: &str) -> Result<f64> {
    let t = v.trim().replace(['D', 'd'], "E");
    t.parse::<f64>()
        .ok()
        .filter(|f| f.is_finite())
        .ok_or_else(|| IoError::malformed(path, FORMAT, format!("{key} = `{v}` is not a number")))
}

fn field_text(b: &[u8]) -> String {
    let end = b.iter().position(|&c| c == 0).unwrap_or(b.len());
    // ISO 8859-1: every byte is a character.
    b[..end].iter().map(|&c| c as char).collect::<String>()
}

/// Column name of channel `n` (1-based) from its description and unit: the description,
/// made safe for a [`Schema`], with the unit suffix appended unless it already ends in it.
fn channel_name(n: usize, desc: &str, units: &str) -> String {
    let d = desc.trim().trim_matches('"').trim();
    let mut name: String = d
        .chars()
        .map(|c| {
            if c == ',' || c == '"' || c.is_control() {
                '_'
            } else {
                c
            }
        })
        .collect();
    if name.is_empty() {
        name = format!("chan{n}");
    }
    let suffix = suffix_of_unit(units);
    if !suffix.is_empty() && name_suffix(&name) != Some(suffix.as_str()) {
        name = format!("{name}_{suffix}");
    }
    name
}

impl Rpc3Reader {
    /// Opens `path`, reads and checks the header and the data size.
    pub fn open(path: &Path) -> Result<Rpc3Reader> {
        let f = File::open(path).map_err(|e| IoError::io(path, e))?;
        let file_len = f.metadata().map_err(|e| IoError::io(path, e))?.len();
        let mut file = BufReader::with_capacity(1 << 17, f);
        let bad = |what: String| IoError::malformed(path, FORMAT, what);
        if file_len < BLOCK as u64 {
            return Err(bad(format!(
                "{file_len} bytes: shorter than one 512-byte header block"
            )));
        }
        let mut block = vec![0u8; BLOCK];
        file.read_exact(&mut block)
            .map_err(|e| IoError::io(path, e))?;
        let rec = |b: &[u8], i: usize| {
            (
                field_text(&b[i * RECORD..i * RECORD + KEY_LEN]),
                field_text(&b[i * RECORD + KEY_LEN..(i + 1) * RECORD]),
            )
        };
        let expect = ["FORMAT", "NUM_HEADER_BLOCKS", "NUM_PARAMS"];
        let mut first = Vec::new();
        for (i, want) in expect.iter().enumerate() {
            let (k, v) = rec(&block, i);
            if k.trim() != *want {
                return Err(bad(format!(
                    "header record {} is `{}`, expected `{want}` (not an RPC-III file?)",
                    i + 1,
                    k.trim().chars().take(32).collect::<String>()
                )));
            }
            first.push(v.trim().to_string());
        }
        let big_endian = match first[0].as_str() {
            "BINARY" | "BINARY_IEEE_LITTLE_END" => false,
            "BINARY_IEEE_BIG_END" => true,
            other => {
                return Err(bad(format!(
                    "FORMAT = `{other}`: only BINARY, BINARY_IEEE_LITTLE_END and BINARY_IEEE_BIG_END are read"
                )));
            }
        };
        let blocks = parse_int(path, "NUM_HEADER_BLOCKS", &first[1])?;
        let nparams = parse_int(path, "NUM_PARAMS", &first[2])?;
        if !(1..=1 << 16).contains(&blocks) {
            return Err(bad(format!("NUM_HEADER_BLOCKS = {blocks}")));
        }
        if nparams < 3 || nparams > blocks * 4 {
            return Err(bad(format!(
                "NUM_PARAMS = {nparams} does not fit {blocks} header blocks of 4 records"
            )));
        }
        let header_len = blocks as u64 * BLOCK as u64;
        if file_len < header_len {
            return Err(bad(format!(
                "{file_len} bytes: shorter than its {blocks} header blocks ({header_len} bytes): truncated file"
            )));
        }
        let mut rest = vec![0u8; (header_len as usize) - BLOCK];
        file.read_exact(&mut rest)
            .map_err(|e| IoError::io(path, e))?;
        block.extend_from_slice(&rest);
        let mut header: Vec<(String, String)> = Vec::with_capacity(nparams as usize);
        for i in 0..nparams as usize {
            let (k, v) = rec(&block, i);
            let (k, v) = (k.trim().to_string(), v.trim().to_string());
            if k.is_empty() {
                continue;
            }
            if header.iter().any(|(h, _)| *h == k) {
                return Err(bad(format!("header key `{k}` appears twice")));
            }
            header.push((k, v));
        }
        let get = |k: &str| header.iter().find(|(h, _)| h == k).map(|(_, v)| v.as_str());
        let need = |k: &str| {
            get(k).ok_or_else(|| bad(format!("the mandatory header key `{k}` is missing")))
        };
        if let Some(ft) = get("FILE_TYPE")
            && ft != "TIME_HISTORY"
        {
            return Err(bad(format!(
                "FILE_TYPE = `{ft}`: only TIME_HISTORY files hold time histories"
            )));
        }
        let nch = parse_int(path, "CHANNELS", need("CHANNELS")?)?;
        if !(1..=4096).contains(&nch) {
            return Err(bad(format!("CHANNELS = {nch}")));
        }
        let nch = nch as usize;
        let dt = parse_real(path, "DELTA_T", need("DELTA_T")?)?;
        if dt <= 0.0 {
            return Err(bad(format!("DELTA_T = {dt}: expected > 0")));
        }
        let ppf = parse_int(path, "PTS_PER_FRAME", need("PTS_PER_FRAME")?)?;
        let ppg = parse_int(path, "PTS_PER_GROUP", need("PTS_PER_GROUP")?)?;
        let frames = parse_int(path, "FRAMES", need("FRAMES")?)?;
        if !(1..=1 << 20).contains(&ppf) || ppg < ppf || ppg > 1 << 24 || ppg % ppf != 0 {
            return Err(bad(format!(
                "PTS_PER_FRAME = {ppf}, PTS_PER_GROUP = {ppg}: the group must be a whole number of frames"
            )));
        }
        if frames < 0 {
            return Err(bad(format!("FRAMES = {frames}")));
        }
        let (ppf, ppg, frames) = (ppf as u64, ppg as u64, frames as u64);
        let data_type = match get("DATA_TYPE").unwrap_or("SHORT_INTEGER") {
            "SHORT_INTEGER" => Rpc3DataType::ShortInteger,
            "FLOATING_POINT" => Rpc3DataType::FloatingPoint,
            other => {
                return Err(bad(format!(
                    "DATA_TYPE = `{other}`: expected SHORT_INTEGER or FLOATING_POINT"
                )));
            }
        };
        // The channel records must describe exactly CHANNELS channels.
        let described = header
            .iter()
            .filter_map(|(k, _)| {
                let (what, n) = k.rsplit_once(".CHAN_")?;
                matches!(what, "DESC" | "SCALE" | "UNITS")
                    .then(|| n.parse::<usize>().ok())
                    .flatten()
            })
            .max()
            .unwrap_or(0);
        if described > 0 && described != nch {
            return Err(IoError::ChannelCount {
                path: path.to_path_buf(),
                found: described,
                expected: nch,
                context: Some(format!(
                    "DESC/SCALE/UNITS.CHAN_n records describe {described} channels, CHANNELS = {nch}"
                )),
            });
        }
        let mut channels = Vec::with_capacity(nch);
        let mut names = Vec::with_capacity(nch + 1);
        for n in 1..=nch {
            let desc = get(&format!("DESC.CHAN_{n}")).unwrap_or("").to_string();
            let units = get(&format!("UNITS.CHAN_{n}")).unwrap_or("").to_string();
            let scale = match (data_type, get(&format!("SCALE.CHAN_{n}"))) {
                (Rpc3DataType::FloatingPoint, _) => 1.0,
                (Rpc3DataType::ShortInteger, Some(s)) => {
                    let s = parse_real(path, &format!("SCALE.CHAN_{n}"), s)?;
                    if s == 0.0 {
                        return Err(bad(format!("SCALE.CHAN_{n} = 0")));
                    }
                    s
                }
                (Rpc3DataType::ShortInteger, None) => {
                    return Err(bad(format!(
                        "SCALE.CHAN_{n} is missing (needed for SHORT_INTEGER data)"
                    )));
                }
            };
            names.push(channel_name(n, &desc, &units));
            channels.push(Rpc3Channel {
                description: desc,
                units,
                scale,
            });
        }
        let add_time = !names.iter().any(|n| n == "t_s");
        if add_time {
            names.insert(0, "t_s".into());
        }
        let schema = Schema::new(names).map_err(|e| IoError::schema(path, e))?;
        // Data size: full groups, or a last group holding only the remaining frames.
        let bytes = match data_type {
            Rpc3DataType::ShortInteger => 2u64,
            Rpc3DataType::FloatingPoint => 4u64,
        };
        let fpg = ppg / ppf;
        let full_groups = frames.div_ceil(fpg);
        let last_frames = frames - (full_groups.saturating_sub(1)) * fpg;
        let data_len = file_len - header_len;
        let full_len = full_groups
            .checked_mul(ppg)
            .and_then(|v| v.checked_mul(nch as u64 * bytes))
            .ok_or_else(|| bad("the header's data size overflows".into()))?;
        let short_len = full_len - (fpg - last_frames.min(fpg)) * ppf * nch as u64 * bytes;
        // The sizes are checked against the file before the group table is allocated: a
        // header claiming 1e10 frames must not allocate for them.
        let short_last = if data_len == full_len {
            false
        } else if data_len == short_len && full_groups > 0 {
            true
        } else {
            return Err(bad(format!(
                "{data_len} data bytes after the header, expected {full_len} ({frames} frames of {ppf} points in groups of {ppg}, {nch} channels, {bytes}-byte samples){}",
                if data_len < full_len {
                    ": truncated file"
                } else {
                    ": extra bytes or a wrong CHANNELS/FRAMES"
                }
            )));
        };
        let mut group_points = vec![ppg as usize; full_groups as usize];
        if short_last {
            *group_points.last_mut().expect("non-empty") = (last_frames * ppf) as usize;
        }
        let total = frames * ppf;
        let samples = match get("SAMPLES") {
            Some(s) => {
                let s = parse_int(path, "SAMPLES", s)?;
                if s < 0 || s as u64 > total {
                    return Err(bad(format!(
                        "SAMPLES = {s} exceeds the {total} points of {frames} frames"
                    )));
                }
                s as u64
            }
            None => total,
        };
        let mut metadata = Metadata::new();
        for (k, v) in &header {
            metadata.set(format!("rpc3.{k}"), v.clone());
        }
        Ok(Rpc3Reader {
            file,
            path: path.to_path_buf(),
            schema,
            metadata,
            channels,
            header,
            dt,
            data_type,
            big_endian,
            ppg: ppg as usize,
            group_points,
            next_group: 0,
            samples,
            rows: 0,
            add_time,
            raw: Vec::new(),
        })
    }

    /// The channels as the header describes them (without the added time column).
    pub fn channels(&self) -> &[Rpc3Channel] {
        &self.channels
    }

    /// The header records in file order (key, value), blanks trimmed.
    pub fn header(&self) -> &[(String, String)] {
        &self.header
    }

    /// `DELTA_T` [s].
    pub fn delta_t(&self) -> f64 {
        self.dt
    }

    /// Number of samples per channel that will be read.
    pub fn samples(&self) -> u64 {
        self.samples
    }

    /// The sample type.
    pub fn data_type(&self) -> Rpc3DataType {
        self.data_type
    }

    /// Points per group.
    pub fn pts_per_group(&self) -> usize {
        self.ppg
    }
}

impl TableSource for Rpc3Reader {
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
        if self.next_group >= self.group_points.len() || self.rows >= self.samples {
            return Ok(None);
        }
        let pts = self.group_points[self.next_group];
        self.next_group += 1;
        let keep = (pts as u64).min(self.samples - self.rows) as usize;
        let bytes = match self.data_type {
            Rpc3DataType::ShortInteger => 2,
            Rpc3DataType::FloatingPoint => 4,
        };
        let mut cols = Vec::with_capacity(self.schema.len());
        if self.add_time {
            cols.push(
                (0..keep)
                    .map(|i| (self.rows + i as u64) as f64 * self.dt)
                    .collect(),
            );
        }
        self.raw.resize(pts * bytes, 0);
        for (k, ch) in self.channels.iter().enumerate() {
            self.file
                .read_exact(&mut self.raw)
                .map_err(|e| IoError::io(&self.path, e))?;
            let mut col = Vec::with_capacity(keep);
            match self.data_type {
                Rpc3DataType::ShortInteger => {
                    for b in self.raw.chunks_exact(2).take(keep) {
                        let b = [b[0], b[1]];
                        let q = if self.big_endian {
                            i16::from_be_bytes(b)
                        } else {
                            i16::from_le_bytes(b)
                        };
                        col.push(f64::from(q) * ch.scale);
                    }
                }
                Rpc3DataType::FloatingPoint => {
                    for (i, b) in self.raw.chunks_exact(4).take(keep).enumerate() {
                        let b = [b[0], b[1], b[2], b[3]];
                        let v = if self.big_endian {
                            f32::from_be_bytes(b)
                        } else {
                            f32::from_le_bytes(b)
                        };
                        if !v.is_finite() {
                            let c = k + usize::from(self.add_time);
                            return Err(IoError::NonFinite {
                                path: self.path.clone(),
                                column: self.schema.names()[c].clone(),
                                at: RowRef::row(self.rows + i as u64 + 1),
                                value: format!("{v}"),
                            });
                        }
                        col.push(f64::from(v));
                    }
                }
            }
            cols.push(col);
        }
        self.rows += keep as u64;
        Ok(Some(Chunk::from_columns(cols).expect("equal lengths")))
    }
}

/// Reads a whole RPC-III file.
pub fn read_rpc3(path: &Path) -> Result<crate::table::Table> {
    crate::table::collect(Rpc3Reader::open(path)?)
}
