//! OpenCRG road surfaces (ASAM; `.crg`): a curved regular grid of elevations `z(u, v)` about
//! a reference line, `u` along it, `v` across it (positive to the left).
//!
//! What is read (ASAM OpenCRG 1.2 data format):
//! - the text header: blocks `$NAME ... $` (block names and keys case-insensitive), `*` in
//!   column 1 marks a comment line, `!` an inline comment; `$CT` (free text, kept),
//!   `$ROAD_CRG` (`KEY = value`), `$KD_DEFINITION` (`#:FORMAT`, `U:` virtual and `D:` data
//!   channels), `$ROAD_CRG_OPTS` / `$ROAD_CRG_MODS` (kept as key-values, **not applied**);
//!   `$ROAD_CRG_FILE` references are refused (open the referenced file);
//! - the separator: a line of `$` characters (`$$$$...`), then the data;
//! - data formats `KRBI`/`KDBI` (big-endian f32/f64, 80-byte records filled successively, the
//!   last record padded with NaN) and `LRFI`/`LDFI` (text, 10/20-character fields, 8/4 per
//!   80-character line, each row starting on a new line, a field with `*` is NaN);
//! - channels `reference line phi,rad` and `reference line slope,m/m` (one value per
//!   segment: the first row's value is ignored, as the format defines), `reference line
//!   banking,m/m` (one per cross section), `long section at v = X,m` or `long section N,m`
//!   (positions from `LONG_SECTION_V_RIGHT`/`_LEFT`/`_INCREMENT`); other channels are skipped.
//!
//! The surface elevation is `z(u, v) = z_grid(u, v) + z_ref(u) + banking(u)·v` with `z_ref`
//! the integral of the slope from `REFERENCE_LINE_START_Z` (see [`CrgGrid::surface`]).

use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};

use crate::error::{IoError, Result};
use crate::table::{Chunk, Metadata, Schema, Table};

const FORMAT: &str = "OpenCRG";

/// Data representation of the grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CrgFormat {
    /// Binary big-endian f32.
    Krbi,
    /// Binary big-endian f64.
    Kdbi,
    /// Text, 10-character fields.
    Lrfi,
    /// Text, 20-character fields.
    Ldfi,
}

/// The reference line as the file gives it.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceLine {
    /// Start x [m] (`REFERENCE_LINE_START_X`, default 0).
    pub start_x_m: f64,
    /// Start y [m] (`REFERENCE_LINE_START_Y`, default 0).
    pub start_y_m: f64,
    /// Start heading [rad] (`REFERENCE_LINE_START_PHI`, default 0).
    pub start_phi_rad: f64,
    /// End x [m], if given.
    pub end_x_m: Option<f64>,
    /// End y [m], if given.
    pub end_y_m: Option<f64>,
    /// End heading [rad], if given.
    pub end_phi_rad: Option<f64>,
    /// Heading of each segment `u_{i-1}..u_i` [rad] (`nu - 1` values), when the file has a
    /// `reference line phi` channel.
    pub heading_rad: Option<Vec<f64>>,
    /// Longitudinal slope of each segment [m/m] (`nu - 1` values; constant
    /// `REFERENCE_LINE_START_S` when there is no channel).
    pub slope: Vec<f64>,
    /// Banking (cross slope) of each cross section [m/m] (`nu` values; constant
    /// `REFERENCE_LINE_START_B` when there is no channel).
    pub banking: Vec<f64>,
    /// Elevation of the reference line at each cross section [m] (`nu` values): the slope
    /// integrated from `REFERENCE_LINE_START_Z` (default 0); when `REFERENCE_LINE_END_Z` is
    /// given, a linear correction `i/(nu-1)·(END_Z - integral end)` makes it end there.
    pub z_m: Vec<f64>,
}

/// An OpenCRG grid.
#[derive(Debug, Clone, PartialEq)]
pub struct CrgGrid {
    /// The file read.
    pub path: PathBuf,
    /// Data representation.
    pub format: CrgFormat,
    /// `u` of the first cross section [m].
    pub u_start_m: f64,
    /// Distance between cross sections [m].
    pub u_increment_m: f64,
    /// Number of cross sections.
    pub nu: usize,
    /// Lateral position of each long section [m], ascending (right to left).
    pub v_m: Vec<f64>,
    /// Grid elevations [m], row-major: `z_m[iu * nv + iv]` (NaN where the file has none).
    pub z_m: Vec<f64>,
    /// The reference line.
    pub reference: ReferenceLine,
    /// `$CT` lines.
    pub comments: Vec<String>,
    /// `$ROAD_CRG` keys (upper case) and values, in file order.
    pub road: Vec<(String, f64)>,
    /// `$ROAD_CRG_OPTS` entries (not applied).
    pub options: Vec<(String, String)>,
    /// `$ROAD_CRG_MODS` entries (not applied).
    pub modifiers: Vec<(String, String)>,
    /// Data channels of the file that are not used (friction, texture...).
    pub other_channels: Vec<String>,
}

/// Left and right wheel tracks: surface elevation along `u` at `v = ±track/2`.
#[derive(Debug, Clone, PartialEq)]
pub struct WheelTracks {
    /// `u` of the first cross section [m] (`x_m` counts from there).
    pub u_start_m: f64,
    /// Distance from the first cross section [m]: `u - u_start`.
    pub x_m: Vec<f64>,
    /// Left track elevation [m] (`v = +track/2`).
    pub left_m: Vec<f64>,
    /// Right track elevation [m] (`v = -track/2`).
    pub right_m: Vec<f64>,
}

impl WheelTracks {
    /// The tracks as a table `x_m, left_m, right_m` (metadata: source file, track, u start).
    pub fn to_table(&self, source: &Path, track_m: f64) -> Table {
        let schema = Schema::new(["x_m", "left_m", "right_m"]).expect("valid names");
        let meta = Metadata::new()
            .with("source", source.display().to_string())
            .with("track_m", format!("{track_m}"))
            .with("u_start_m", format!("{}", self.u_start_m));
        let data = Chunk::from_columns(vec![
            self.x_m.clone(),
            self.left_m.clone(),
            self.right_m.clone(),
        ])
        .expect("equal lengths");
        Table::new(schema, meta, data).expect("width 3")
    }
}

impl CrgGrid {
    /// Number of long sections.
    pub fn nv(&self) -> usize {
        self.v_m.len()
    }

    /// `u` of cross section `iu` [m].
    pub fn u(&self, iu: usize) -> f64 {
        self.u_start_m + iu as f64 * self.u_increment_m
    }

    /// Grid elevation at cross section `iu`, long section `iv` [m].
    pub fn z(&self, iu: usize, iv: usize) -> f64 {
        self.z_m[iu * self.nv() + iv]
    }

    /// Curvature of the reference line at the inner cross sections `1..nu-1` [1/m]: the
    /// heading change between adjacent segments over the increment (wrapped to ±π); `None`
    /// without a heading channel (a straight line).
    pub fn curvature_1pm(&self) -> Option<Vec<f64>> {
        let h = self.reference.heading_rad.as_ref()?;
        Some(
            h.windows(2)
                .map(|w| {
                    let mut d = w[1] - w[0];
                    while d > std::f64::consts::PI {
                        d -= std::f64::consts::TAU;
                    }
                    while d < -std::f64::consts::PI {
                        d += std::f64::consts::TAU;
                    }
                    d / self.u_increment_m
                })
                .collect(),
        )
    }

    /// Surface elevation at cross section `iu` and lateral position `v` [m]: the grid
    /// interpolated linearly in `v` between the two neighbouring long sections (a long
    /// section exactly at `v` is used alone, so a NaN beside it does not matter), plus
    /// `z_ref(u) + banking(u)·v`. Errors: `v` outside the grid, or a NaN grid value that
    /// takes part in the interpolation.
    pub fn surface(&self, iu: usize, v: f64) -> Result<f64> {
        let vs = &self.v_m;
        let nv = vs.len();
        let (lo, hi) = (vs[0], vs[nv - 1]);
        if !(v >= lo && v <= hi) {
            return Err(IoError::malformed(
                &self.path,
                FORMAT,
                format!("v = {v} m lies outside the grid's lateral range {lo} .. {hi} m"),
            ));
        }
        // First index with v_m[j] >= v.
        let j = vs.partition_point(|&x| x < v);
        let zg = if vs[j] == v {
            self.z(iu, j)
        } else {
            let (v0, v1) = (vs[j - 1], vs[j]);
            let (z0, z1) = (self.z(iu, j - 1), self.z(iu, j));
            let w = (v - v0) / (v1 - v0);
            z0 + w * (z1 - z0)
        };
        if !zg.is_finite() {
            return Err(IoError::malformed(
                &self.path,
                FORMAT,
                format!(
                    "no elevation at u = {} m (cross section {}), v = {v} m: the grid has NaN there",
                    self.u(iu),
                    iu + 1
                ),
            ));
        }
        Ok(zg + self.reference.z_m[iu] + self.reference.banking[iu] * v)
    }

    /// The left (`v = +track/2`) and right (`v = -track/2`) wheel tracks at every cross
    /// section, linear interpolation across `v` (see [`CrgGrid::surface`]).
    pub fn wheel_tracks(&self, track_m: f64) -> Result<WheelTracks> {
        if !(track_m.is_finite() && track_m >= 0.0) {
            return Err(IoError::usage(&self.path, format!("track {track_m} m")));
        }
        let half = track_m / 2.0;
        let mut t = WheelTracks {
            u_start_m: self.u_start_m,
            x_m: Vec::with_capacity(self.nu),
            left_m: Vec::with_capacity(self.nu),
            right_m: Vec::with_capacity(self.nu),
        };
        for iu in 0..self.nu {
            t.x_m.push(iu as f64 * self.u_increment_m);
            t.left_m.push(self.surface(iu, half)?);
            t.right_m.push(self.surface(iu, -half)?);
        }
        Ok(t)
    }
}

/// A parsed header.
#[derive(Default)]
struct Header {
    blocks: Vec<(String, Vec<String>)>,
}

impl Header {
    fn block(&self, name: &str) -> Option<&[String]> {
        self.blocks
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, l)| l.as_slice())
    }
}

fn latin1(b: &[u8]) -> String {
    b.iter().map(|&c| c as char).collect()
}

fn is_separator(line: &str, in_block: bool) -> bool {
    let t = line.trim_end();
    let all_dollars = t.len() >= 4 && t.bytes().all(|b| b == b'$');
    all_dollars || (!in_block && t.starts_with("$$"))
}

/// Reads header lines up to and including the separator. Returns the header.
fn read_header(rd: &mut impl BufRead, path: &Path) -> Result<Header> {
    let mut h = Header::default();
    let mut current: Option<(String, Vec<String>)> = None;
    let mut line = Vec::new();
    let mut total = 0usize;
    loop {
        line.clear();
        let n = rd
            .read_until(b'\n', &mut line)
            .map_err(|e| IoError::io(path, e))?;
        if n == 0 {
            return Err(IoError::malformed(
                path,
                FORMAT,
                "no `$$$$` separator line before the end of the file (not an OpenCRG file, or truncated header)",
            ));
        }
        total += n;
        if total > 64 << 20 {
            return Err(IoError::malformed(
                path,
                FORMAT,
                "no `$$$$` separator line in the first 64 MiB",
            ));
        }
        let text = latin1(&line);
        let text = text.trim_end_matches(['\n', '\r']);
        if is_separator(text, current.is_some()) {
            if let Some(b) = current.take() {
                h.blocks.push(b);
            }
            return Ok(h);
        }
        if let Some(rest) = text.strip_prefix('$') {
            let name: String = rest
                .chars()
                .take_while(|c| !c.is_whitespace() && *c != '!')
                .collect();
            if let Some(b) = current.take() {
                h.blocks.push(b);
            }
            if !name.is_empty() {
                current = Some((name.to_ascii_uppercase(), Vec::new()));
            }
            continue;
        }
        if text.starts_with('*') {
            continue;
        }
        match &mut current {
            Some((_, lines)) => lines.push(text.to_string()),
            None => {
                if !text.trim().is_empty() {
                    return Err(IoError::malformed(
                        path,
                        FORMAT,
                        format!(
                            "header line `{}` is outside any `$BLOCK` (not an OpenCRG file?)",
                            text.chars().take(60).collect::<String>()
                        ),
                    ));
                }
            }
        }
    }
}

fn strip_comment(line: &str) -> &str {
    line.split('!').next().unwrap_or("").trim()
}

fn parse_number(s: &str) -> Option<f64> {
    let t = s.trim().replace(['D', 'd'], "E");
    t.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// `KEY = value` lines of a block (keys upper case), numbers parsed where `numeric`.
fn key_values(lines: &[String]) -> Vec<(String, String)> {
    lines
        .iter()
        .filter_map(|l| {
            let l = strip_comment(l);
            let (k, v) = l.split_once('=')?;
            Some((k.trim().to_ascii_uppercase(), v.trim().to_string()))
        })
        .collect()
}

enum Channel {
    Phi,
    Slope,
    Banking,
    ByPosition(f64),
    ByNumber(usize),
    Other,
}

fn parse_channel(def: &str, path: &Path) -> Result<Channel> {
    let (name, unit) = match def.rsplit_once(',') {
        Some((n, u)) => (n.trim(), u.trim()),
        None => (def.trim(), ""),
    };
    let lname = name.to_ascii_lowercase();
    let need_unit = |want: &str, ch: Channel| {
        if unit == want {
            Ok(ch)
        } else {
            Err(IoError::malformed(
                path,
                FORMAT,
                format!("channel `D:{def}`: unit `{unit}`, expected `{want}`"),
            ))
        }
    };
    if lname == "reference line phi" {
        return need_unit("rad", Channel::Phi);
    }
    if lname == "reference line slope" {
        return need_unit("m/m", Channel::Slope);
    }
    if lname == "reference line banking" {
        return need_unit("m/m", Channel::Banking);
    }
    if let Some(rest) = lname.strip_prefix("long section") {
        let rest = rest.trim();
        let ch = if let Some(pos) = rest.strip_prefix("at v") {
            let pos = pos.trim_start().strip_prefix('=').unwrap_or(pos).trim();
            Channel::ByPosition(parse_number(pos).ok_or_else(|| {
                IoError::malformed(path, FORMAT, format!("channel `D:{def}`: bad position"))
            })?)
        } else {
            let n = rest
                .parse::<usize>()
                .ok()
                .filter(|&n| n >= 1)
                .ok_or_else(|| {
                    IoError::malformed(
                        path,
                        FORMAT,
                        format!("channel `D:{def}`: bad section number"),
                    )
                })?;
            Channel::ByNumber(n)
        };
        return need_unit("m", ch);
    }
    Ok(Channel::Other)
}

/// Reads the data section: `nc` values per row. Returns row-major values.
fn read_data(rd: &mut impl BufRead, format: CrgFormat, nc: usize, path: &Path) -> Result<Vec<f64>> {
    let bad = |what: String| IoError::malformed(path, FORMAT, what);
    match format {
        CrgFormat::Krbi | CrgFormat::Kdbi => {
            let size = if format == CrgFormat::Krbi { 4 } else { 8 };
            let mut bytes = Vec::new();
            rd.read_to_end(&mut bytes)
                .map_err(|e| IoError::io(path, e))?;
            // A few trailing white-space bytes (an editor's final newline) are tolerated.
            let mut len = bytes.len();
            while len % 80 != 0 && len > 0 && bytes[len - 1].is_ascii_whitespace() {
                len -= 1;
            }
            if len % 80 != 0 {
                return Err(bad(format!(
                    "{} data bytes: not a whole number of 80-byte records (truncated file?)",
                    bytes.len()
                )));
            }
            let per_record = 80 / size;
            let nval = len / size;
            let mut vals: Vec<f64> = Vec::with_capacity(nval);
            for b in bytes[..len].chunks_exact(size) {
                vals.push(if size == 4 {
                    f64::from(f32::from_be_bytes([b[0], b[1], b[2], b[3]]))
                } else {
                    f64::from_be_bytes(b.try_into().expect("8 bytes"))
                });
            }
            // Padding: the NaNs after the last row, less than one record.
            let mut rows = nval / nc;
            while rows > 0 && nval - (rows - 1) * nc < per_record {
                let r = &vals[(rows - 1) * nc..rows * nc];
                if r.iter().all(|v| v.is_nan()) {
                    rows -= 1;
                } else {
                    break;
                }
            }
            let pad = &vals[rows * nc..];
            if pad.len() >= per_record || pad.iter().any(|v| !v.is_nan()) {
                return Err(bad(format!(
                    "the binary data ends inside row {} ({} of {nc} values; the padding must be NaN): truncated or corrupt file",
                    rows + 1,
                    pad.len() % nc
                )));
            }
            vals.truncate(rows * nc);
            Ok(vals)
        }
        CrgFormat::Lrfi | CrgFormat::Ldfi => {
            let width = if format == CrgFormat::Lrfi { 10 } else { 20 };
            let per_line = 80 / width;
            let lines_per_row = nc.div_ceil(per_line);
            let mut vals = Vec::new();
            let mut line = Vec::new();
            let mut line_no = 0u64;
            let mut in_row = 0usize;
            loop {
                line.clear();
                let n = rd
                    .read_until(b'\n', &mut line)
                    .map_err(|e| IoError::io(path, e))?;
                if n == 0 {
                    break;
                }
                line_no += 1;
                let last_line = line.last() != Some(&b'\n');
                let text = latin1(&line);
                let text = text.trim_end_matches(['\n', '\r']);
                if text.trim().is_empty() {
                    continue;
                }
                let fields = if in_row + 1 == lines_per_row {
                    nc - in_row * per_line
                } else {
                    per_line
                };
                let chars: Vec<char> = text.chars().collect();
                for f in 0..fields {
                    let a = f * width;
                    if a >= chars.len() {
                        return Err(bad(format!(
                            "data line {line_no} (row {}): {} fields of {width} characters, expected {fields}",
                            vals.len() / nc + 1,
                            chars.len().div_ceil(width)
                        )));
                    }
                    if last_line && f + 1 == fields && chars.len() < a + width {
                        // Numbers fill their fields right-aligned: a short last field at an
                        // end of file without a line end is a cut-off number.
                        return Err(bad(format!(
                            "data line {line_no} (row {}) ends inside a field: truncated file",
                            vals.len() / nc + 1
                        )));
                    }
                    let cell: String = chars[a..(a + width).min(chars.len())].iter().collect();
                    let v = if cell.contains('*') {
                        f64::NAN
                    } else {
                        parse_number(&cell).ok_or_else(|| {
                            bad(format!(
                                "data line {line_no}, field {}: `{}` is not a number",
                                f + 1,
                                cell.trim()
                            ))
                        })?
                    };
                    vals.push(v);
                }
                in_row = (in_row + 1) % lines_per_row;
            }
            if in_row != 0 {
                return Err(bad(format!(
                    "the text data ends inside row {} (truncated file?)",
                    vals.len() / nc + 1
                )));
            }
            Ok(vals)
        }
    }
}

/// A number for a message: plain when moderate, else in exponent form.
fn short(v: f64) -> String {
    if v == 0.0 || (1e-4..1e6).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Valid range of `REFERENCE_LINE_INCREMENT` [m]: a micrometre (texture scans) to 10 km.
pub const U_INC_RANGE: (f64, f64) = (1e-6, 1e4);
/// Largest `|u|` of a cross section [m] (a million km: far beyond any road, far from the
/// precision limit of the `u - u_start` distances).
pub const U_ABS_MAX: f64 = 1e9;
/// Valid range of `LONG_SECTION_V_INCREMENT` [m].
pub const V_INC_RANGE: (f64, f64) = (1e-6, 1e3);
/// Largest `|v|` of a long section [m].
pub const V_ABS_MAX: f64 = 1e3;

/// Reads an OpenCRG file (see the module documentation).
pub fn read_crg(path: &Path) -> Result<CrgGrid> {
    let f = File::open(path).map_err(|e| IoError::io(path, e))?;
    let mut rd = BufReader::with_capacity(1 << 17, f);
    let header = read_header(&mut rd, path)?;
    let bad = |what: String| IoError::malformed(path, FORMAT, what);
    if header.block("ROAD_CRG_FILE").is_some() {
        return Err(bad(
            "`$ROAD_CRG_FILE` refers to another file: read the referenced data file instead".into(),
        ));
    }
    let kd = header
        .block("KD_DEFINITION")
        .ok_or_else(|| bad("no `$KD_DEFINITION` block".into()))?;
    let mut format = CrgFormat::Krbi;
    let mut defs = Vec::new();
    let mut u_virtual: Option<(Option<f64>, Option<f64>)> = None;
    for l in kd {
        let l = strip_comment(l);
        if let Some(f) = l.strip_prefix("#:") {
            format = match f.trim().to_ascii_uppercase().as_str() {
                "KRBI" => CrgFormat::Krbi,
                "KDBI" => CrgFormat::Kdbi,
                "LRFI" => CrgFormat::Lrfi,
                "LDFI" => CrgFormat::Ldfi,
                other => {
                    return Err(bad(format!(
                        "data format `#:{other}`: expected KRBI, KDBI, LRFI or LDFI"
                    )));
                }
            };
        } else if let Some(d) = l.strip_prefix("D:").or_else(|| l.strip_prefix("d:")) {
            defs.push(d.trim().to_string());
        } else if let Some(u) = l.strip_prefix("U:").or_else(|| l.strip_prefix("u:")) {
            let items: Vec<&str> = u.split(',').map(str::trim).collect();
            if items.first().map(|s| s.to_ascii_lowercase()) == Some("reference line u".into())
                && items.get(1) == Some(&"m")
            {
                u_virtual = Some((
                    items.get(2).and_then(|s| parse_number(s)),
                    items.get(3).and_then(|s| parse_number(s)),
                ));
            }
        }
    }
    if defs.is_empty() {
        return Err(bad("no data channel (`D:`) in `$KD_DEFINITION`".into()));
    }
    let road_lines = header
        .block("ROAD_CRG")
        .ok_or_else(|| bad("no `$ROAD_CRG` block".into()))?;
    let mut road: Vec<(String, f64)> = Vec::new();
    for (k, v) in key_values(road_lines) {
        let first = v.split_whitespace().next().unwrap_or("");
        let x = parse_number(first)
            .ok_or_else(|| bad(format!("`$ROAD_CRG` key {k} = `{v}` is not a number")))?;
        if !road.iter().any(|(h, _)| *h == k) {
            road.push((k, x));
        }
    }
    let get = |k: &str| road.iter().find(|(h, _)| h == k).map(|(_, v)| *v);

    // Channels.
    let mut chans = Vec::with_capacity(defs.len());
    let mut other = Vec::new();
    for d in &defs {
        let c = parse_channel(d, path)?;
        if matches!(c, Channel::Other) {
            other.push(d.clone());
        }
        chans.push(c);
    }
    let find = |want: fn(&Channel) -> bool| -> Result<Option<usize>> {
        let idx: Vec<usize> = chans
            .iter()
            .enumerate()
            .filter(|(_, c)| want(c))
            .map(|(i, _)| i)
            .collect();
        if idx.len() > 1 {
            return Err(IoError::malformed(
                path,
                FORMAT,
                format!("channel `D:{}` is defined twice", defs[idx[1]]),
            ));
        }
        Ok(idx.first().copied())
    };
    let i_phi = find(|c| matches!(c, Channel::Phi))?;
    let i_slope = find(|c| matches!(c, Channel::Slope))?;
    let i_bank = find(|c| matches!(c, Channel::Banking))?;
    let by_pos: Vec<(f64, usize)> = chans
        .iter()
        .enumerate()
        .filter_map(|(i, c)| match c {
            Channel::ByPosition(v) => Some((*v, i)),
            _ => None,
        })
        .collect();
    let by_num: Vec<(usize, usize)> = chans
        .iter()
        .enumerate()
        .filter_map(|(i, c)| match c {
            Channel::ByNumber(n) => Some((*n, i)),
            _ => None,
        })
        .collect();
    if !by_pos.is_empty() && !by_num.is_empty() {
        return Err(bad(
            "long sections are defined both by position and by number".into(),
        ));
    }
    let mut sections: Vec<(f64, usize)> = if !by_pos.is_empty() {
        by_pos
    } else {
        let n = by_num.len();
        let mut nums: Vec<usize> = by_num.iter().map(|(k, _)| *k).collect();
        nums.sort_unstable();
        if nums.iter().enumerate().any(|(i, &k)| k != i + 1) {
            return Err(bad(format!(
                "long sections by number must be numbered 1..{n} once each"
            )));
        }
        if n >= 2 {
            let right = get("LONG_SECTION_V_RIGHT");
            let left = get("LONG_SECTION_V_LEFT");
            let inc = match (get("LONG_SECTION_V_INCREMENT"), right, left) {
                (Some(i), _, _) => i,
                (None, Some(r), Some(l)) => (l - r) / (n - 1) as f64,
                _ => {
                    return Err(bad(
                        "long sections by number need LONG_SECTION_V_INCREMENT (or both LONG_SECTION_V_RIGHT and _LEFT) in `$ROAD_CRG`".into(),
                    ));
                }
            };
            if !(V_INC_RANGE.0..=V_INC_RANGE.1).contains(&inc) {
                return Err(bad(format!(
                    "LONG_SECTION_V_INCREMENT = {}: expected {:e} to {} m",
                    short(inc),
                    V_INC_RANGE.0,
                    V_INC_RANGE.1
                )));
            }
            let span = inc * (n - 1) as f64;
            let vmin = match (right, left) {
                (Some(r), _) => r,
                (None, Some(l)) => l - span,
                (None, None) => -span / 2.0,
            };
            if let (Some(r), Some(l)) = (right, left)
                && ((r + span) - l).abs() > 1e-3 * inc
            {
                return Err(bad(format!(
                    "LONG_SECTION_V_LEFT = {l} differs from LONG_SECTION_V_RIGHT + ({n} - 1) × LONG_SECTION_V_INCREMENT = {}",
                    r + span
                )));
            }
            by_num
                .iter()
                .map(|&(k, i)| (vmin + (k - 1) as f64 * inc, i))
                .collect()
        } else {
            Vec::new()
        }
    };
    if sections.len() < 2 {
        return Err(bad(format!(
            "{} long section(s): at least 2 are needed",
            sections.len()
        )));
    }
    if let Some(&(v, _)) = sections
        .iter()
        .find(|(v, _)| v.is_nan() || v.abs() > V_ABS_MAX)
    {
        return Err(bad(format!(
            "a long section at v = {} m: expected |v| <= {V_ABS_MAX} m (a road is metres wide)",
            short(v)
        )));
    }
    sections.sort_by(|a, b| a.0.total_cmp(&b.0));
    if let Some(w) = sections.windows(2).find(|w| w[0].0 == w[1].0) {
        return Err(bad(format!("two long sections at v = {}", w[0].0)));
    }

    // Data.
    let nc = defs.len();
    let vals = read_data(&mut rd, format, nc, path)?;
    let nu = vals.len() / nc;
    if nu < 2 {
        return Err(bad(format!("{nu} cross section(s): at least 2 are needed")));
    }

    // u axis.
    let u_start = get("REFERENCE_LINE_START_U")
        .or(u_virtual.and_then(|u| u.0))
        .unwrap_or(0.0);
    let u_end = get("REFERENCE_LINE_END_U");
    let u_inc = match (
        get("REFERENCE_LINE_INCREMENT"),
        u_virtual.and_then(|u| u.1),
        u_end,
    ) {
        (Some(i), _, _) | (None, Some(i), _) => i,
        (None, None, Some(e)) => (e - u_start) / (nu - 1) as f64,
        _ => {
            return Err(bad(
                "REFERENCE_LINE_INCREMENT is missing from `$ROAD_CRG`".into()
            ));
        }
    };
    if !(U_INC_RANGE.0..=U_INC_RANGE.1).contains(&u_inc) {
        return Err(bad(format!(
            "REFERENCE_LINE_INCREMENT = {}: expected {:e} to {} m",
            short(u_inc),
            U_INC_RANGE.0,
            U_INC_RANGE.1
        )));
    }
    let u_last = u_start + (nu - 1) as f64 * u_inc;
    if u_start.is_nan() || u_start.abs() > U_ABS_MAX || u_last.is_nan() || u_last.abs() > U_ABS_MAX
    {
        return Err(bad(format!(
            "REFERENCE_LINE_START_U = {} m with {nu} cross sections of {} m: the road must lie within |u| <= {U_ABS_MAX:e} m",
            short(u_start),
            short(u_inc)
        )));
    }
    if let Some(e) = u_end {
        let expect = (e - u_start) / u_inc + 1.0;
        if (expect - nu as f64).abs() > 1e-3 {
            return Err(bad(format!(
                "{nu} cross sections, but REFERENCE_LINE_START_U = {u_start}, _END_U = {e} and _INCREMENT = {u_inc} give {expect}: truncated file or inconsistent header"
            )));
        }
    }

    // Grid, v ascending.
    let nv = sections.len();
    let mut z = Vec::with_capacity(nu * nv);
    for r in 0..nu {
        let row = &vals[r * nc..(r + 1) * nc];
        z.extend(sections.iter().map(|&(_, c)| row[c]));
    }
    let column = |c: usize| -> Vec<f64> { (0..nu).map(|r| vals[r * nc + c]).collect() };
    let per_segment = |c: usize, what: &str| -> Result<Vec<f64>> {
        let v: Vec<f64> = column(c)[1..].to_vec();
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            return Err(IoError::malformed(
                path,
                FORMAT,
                format!("reference line {what} is NaN at cross section {}", i + 2),
            ));
        }
        Ok(v)
    };
    let constant = |start: &str, end: &str| -> Result<f64> {
        let s = get(start).unwrap_or(0.0);
        if let Some(e) = get(end)
            && (e - s).abs() > 1e-6
        {
            return Err(bad(format!(
                "{end} = {e} differs from {start} = {s} but the file has no channel for it"
            )));
        }
        Ok(s)
    };
    let heading = i_phi.map(|c| per_segment(c, "phi")).transpose()?;
    let slope = match i_slope {
        Some(c) => per_segment(c, "slope")?,
        None => vec![constant("REFERENCE_LINE_START_S", "REFERENCE_LINE_END_S")?; nu - 1],
    };
    let banking = match i_bank {
        Some(c) => {
            let b = column(c);
            if let Some(i) = b.iter().position(|x| !x.is_finite()) {
                return Err(bad(format!(
                    "reference line banking is NaN at cross section {}",
                    i + 1
                )));
            }
            b
        }
        None => vec![constant("REFERENCE_LINE_START_B", "REFERENCE_LINE_END_B")?; nu],
    };
    let z0 = get("REFERENCE_LINE_START_Z").unwrap_or(0.0);
    let mut zr = Vec::with_capacity(nu);
    zr.push(z0);
    for s in &slope {
        let last = *zr.last().expect("non-empty");
        zr.push(last + u_inc * s);
    }
    if let Some(ze) = get("REFERENCE_LINE_END_Z") {
        let miss = ze - zr[nu - 1];
        let length = u_inc * (nu - 1) as f64;
        if miss.abs() > 1e-3 * (1.0 + length) {
            return Err(bad(format!(
                "REFERENCE_LINE_END_Z = {ze} m, but the slopes integrate to {} m",
                zr[nu - 1]
            )));
        }
        for (i, z) in zr.iter_mut().enumerate() {
            *z += miss * i as f64 / (nu - 1) as f64;
        }
    }
    let reference = ReferenceLine {
        start_x_m: get("REFERENCE_LINE_START_X").unwrap_or(0.0),
        start_y_m: get("REFERENCE_LINE_START_Y").unwrap_or(0.0),
        start_phi_rad: get("REFERENCE_LINE_START_PHI").unwrap_or(0.0),
        end_x_m: get("REFERENCE_LINE_END_X"),
        end_y_m: get("REFERENCE_LINE_END_Y"),
        end_phi_rad: get("REFERENCE_LINE_END_PHI"),
        heading_rad: heading,
        slope,
        banking,
        z_m: zr,
    };
    Ok(CrgGrid {
        path: path.to_path_buf(),
        format,
        u_start_m: u_start,
        u_increment_m: u_inc,
        nu,
        v_m: sections.iter().map(|s| s.0).collect(),
        z_m: z,
        reference,
        comments: header
            .block("CT")
            .map(<[String]>::to_vec)
            .unwrap_or_default(),
        road,
        options: header
            .block("ROAD_CRG_OPTS")
            .map(key_values)
            .unwrap_or_default(),
        modifiers: header
            .block("ROAD_CRG_MODS")
            .map(key_values)
            .unwrap_or_default(),
        other_channels: other,
    })
}
