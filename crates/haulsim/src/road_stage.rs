//! The road stage: statistics of the generated road and its check against the targets
//! (RMS against the PSD integral, Welch PSD and coherence against their targets, bosses),
//! and the road grid as a time history for record sinks.

use serde::Serialize;

use crate::error::{Error, Result};
use crate::scenario::{RoadProfileSpec, Scenario};
use crate::sink::{ChannelStats, Column, ColumnBuffer, RecordSink, Schema};
use crate::wheels::CHUNK;
use road::{AxleLayout, GridRow, MeasuredProfile, RoadError, SourceRoad};

/// Achieved against target coherence in one band.
#[derive(Debug, Clone, Serialize)]
pub struct CoherenceBand {
    /// Lower band edge [cycles/m].
    pub n_lo: f64,
    /// Upper band edge [cycles/m].
    pub n_hi: f64,
    /// Mean estimated magnitude-squared coherence in the band [-].
    pub achieved: f64,
    /// Mean target magnitude-squared coherence in the band [-].
    pub target: f64,
}

/// Statistics of a generated road (`summary.json`'s `road`).
#[derive(Debug, Clone, Serialize)]
pub struct RoadStats {
    /// Road length [m].
    pub length_m: f64,
    /// Grid points per track [-].
    pub points: usize,
    /// RMS of the left track without bosses (the random track, or the profile) [m].
    pub rms_left_m: f64,
    /// RMS of the right track without bosses [m].
    pub rms_right_m: f64,
    /// Square root of the integral of Gd(n) over the band [m].
    pub rms_band_m: f64,
    /// Coherence in a few bands (estimated on the random tracks).
    pub coherence: Vec<CoherenceBand>,
    /// Number of bosses on the whole road [-].
    pub boss_count: usize,
    /// Target boss-length ratio [-].
    pub boss_ratio_target: f64,
    /// Achieved boss-length ratio [-].
    pub boss_ratio_achieved: f64,
    /// Wheel-input samples of a run over the road [-].
    pub wheel_samples: usize,
    /// Simulated distance of the front axle [m].
    pub distance_m: f64,
    /// Welch segments averaged in the coherence estimate (its bias is about 1/segments).
    pub coherence_segments: usize,
    /// Caveats about the road model chosen.
    pub warnings: Vec<String>,
}

/// Welch estimates of a road's random tracks against their targets.
#[derive(Debug, Clone)]
pub struct RoadCheck {
    /// Spatial frequencies of the estimates [cycles/m].
    pub n: Vec<f64>,
    /// Welch PSD of the left random track [m^3].
    pub psd_left: Vec<f64>,
    /// Welch PSD of the right random track [m^3].
    pub psd_right: Vec<f64>,
    /// Estimated magnitude-squared coherence [-].
    pub msc: Vec<f64>,
    /// Target PSD [m^3].
    pub psd_target: Vec<f64>,
    /// Target magnitude-squared coherence [-].
    pub msc_target: Vec<f64>,
    /// Welch segments averaged [-].
    pub segments: usize,
}

/// The first sections of the total profile, for a figure.
#[derive(Debug, Clone, Default)]
pub struct ProfilePreview {
    /// Positions [m].
    pub x: Vec<f64>,
    /// Left track, total (random or profile, + bosses) [m].
    pub left: Vec<f64>,
    /// Right track [m].
    pub right: Vec<f64>,
    /// What the tracks are made of: `random + bosses`, `profile + bosses`, `profile +
    /// random + bosses` (`+ bosses` only when there are some).
    pub what: String,
}

/// The road stage's result.
#[derive(Debug, Clone)]
pub struct RoadReport {
    /// Statistics.
    pub stats: RoadStats,
    /// Spectra against targets.
    pub check: RoadCheck,
    /// The first three sections of the profile (at most the whole road).
    pub preview: ProfilePreview,
}

impl std::fmt::Display for RoadStats {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "road: {:.1} m, {} points per track",
            self.length_m, self.points
        )?;
        writeln!(
            f,
            "  RMS left {:.3} mm, right {:.3} mm; sqrt(integral of Gd over the band) {:.3} mm ({:+.2} %, {:+.2} %)",
            self.rms_left_m * 1e3,
            self.rms_right_m * 1e3,
            self.rms_band_m * 1e3,
            100.0 * (self.rms_left_m / self.rms_band_m - 1.0),
            100.0 * (self.rms_right_m / self.rms_band_m - 1.0),
        )?;
        writeln!(
            f,
            "  left/right magnitude-squared coherence, achieved vs target (Welch, {} segments: estimator bias about {:.3}):",
            self.coherence_segments,
            1.0 / self.coherence_segments.max(1) as f64
        )?;
        for b in &self.coherence {
            writeln!(
                f,
                "    {:>6.3}-{:<6.3} cycles/m  {:.3} vs {:.3}",
                b.n_lo, b.n_hi, b.achieved, b.target
            )?;
        }
        writeln!(
            f,
            "  bosses: {} on the road, length ratio {:.2} % (target {:.2} %)",
            self.boss_count,
            100.0 * self.boss_ratio_achieved,
            100.0 * self.boss_ratio_target
        )?;
        write!(
            f,
            "  wheel inputs: {} samples, {:.1} m travelled",
            self.wheel_samples, self.distance_m
        )?;
        for w in &self.warnings {
            write!(f, "\n  warning: {w}")?;
        }
        Ok(())
    }
}

/// Axle offsets behind the front axle from the vehicle geometry: L1 = a + b - L/2,
/// L2 = a + b + L/2 [m].
pub fn axle_layout(scn: &Scenario) -> AxleLayout {
    let v = &scn.vehicle;
    let ab = v.cg_to_front_axle + v.cg_to_balance_shaft;
    AxleLayout {
        offsets: [
            0.0,
            ab - v.tandem_spacing / 2.0,
            ab + v.tandem_spacing / 2.0,
        ],
    }
}

fn segment_len(points: usize, spacing: f64) -> usize {
    // About 400 m segments (resolution 0.0025 cycles/m, below n_min = 0.005) when the road is
    // long enough for several of them; otherwise an eighth of the road.
    let want = (400.0 / spacing) as usize;
    let cap = (points / 8).max(16);
    want.min(cap).next_power_of_two().min(points.max(2))
}

/// Whether the file at `path` begins with `$`.
fn starts_with_dollar(path: &std::path::Path) -> bool {
    use std::io::Read;
    let mut b = [0u8; 1];
    std::fs::File::open(path).is_ok_and(|mut f| matches!(f.read(&mut b), Ok(1)) && b[0] == b'$')
}

/// Reads the scenario's measured profile: a CSV or Parquet file with the columns `x_m,
/// left_m, right_m` [m], or an OpenCRG file (`.crg`, text or binary) whose wheel tracks are
/// taken at `v = ±track_m/2` from the reference line (docs/roads.md). Errors name the file,
/// its line (CSV) or data row, and the column.
pub fn read_profile(spec: &RoadProfileSpec, track_m: f64) -> Result<MeasuredProfile> {
    let path = &spec.path;
    // OpenCRG by extension or by content: its files begin with a `$` block keyword
    // (`$CT`, `$ROAD_CRG`), which no CSV or Parquet file does.
    let is_crg = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("crg"))
        || starts_with_dollar(path);
    let (x, left, right, lines) = if is_crg {
        crate::input::open_input(path)?;
        let grid = haulsim_io::read_crg(path).map_err(crate::table_sink::io_error)?;
        let tracks = grid
            .wheel_tracks(track_m)
            .map_err(crate::table_sink::io_error)?;
        (tracks.x_m, tracks.left_m, tracks.right_m, Vec::new())
    } else {
        let t = crate::input::read_table_checked(
            path,
            Some(&["x_m", "left_m", "right_m"]),
            crate::input::TableChecks::default(),
        )?;
        let mut cols = t.columns.into_iter();
        let (Some(x), Some(left), Some(right)) = (cols.next(), cols.next(), cols.next()) else {
            return Err(Error::internal(
                "profile columns missing after reading them",
            ));
        };
        (x, left, right, t.lines)
    };
    let binary = lines.is_empty();
    MeasuredProfile::with_interpolation(x, left, right, spec.interpolation).map_err(|e| match e {
        RoadError::Profile {
            column,
            row,
            message,
        } => {
            let line = row.and_then(|r| lines.get(r.wrapping_sub(1)).copied());
            let message = match row {
                Some(r) if binary => {
                    let what = if is_crg { "cross section" } else { "data row" };
                    format!("{what} {r}: {message}")
                }
                _ => message,
            };
            Error::input_at(path, line, Some(column), message)
        }
        other => Error::internal_from("road profile", other),
    })
}

/// The grid rows of a road as `(without bosses, total)`, from a road held in memory or
/// streamed ([`road::SourceGridStream`]): the same rows bit for bit either way.
pub(crate) type GridRows<'a> =
    Box<dyn Iterator<Item = std::result::Result<(GridRow, GridRow), RoadError>> + 'a>;

/// The rows of a road held in memory.
pub(crate) fn held_rows(road: &SourceRoad) -> GridRows<'_> {
    Box::new(road.row_pairs().map(Ok))
}

/// The rows of a streamed road.
pub(crate) fn streamed_rows(mut stream: road::SourceGridStream) -> GridRows<'static> {
    Box::new(std::iter::from_fn(move || stream.next_rows().transpose()))
}

/// Coherence bands reported in the summary [cycles/m].
pub const COHERENCE_BANDS: [(f64, f64); 5] = [
    (0.01, 0.05),
    (0.05, 0.1),
    (0.1, 0.2),
    (0.2, 0.5),
    (0.5, 1.0),
];

/// Caveats of the chosen road model.
pub fn road_warnings(scn: &Scenario) -> Vec<String> {
    let mut w = Vec::new();
    if let Some(p) = &scn.road_profile {
        w.push(format!(
            "road.profile = \"{}\": the RMS, PSD and coherence of the road report are the \
             profile's{}, compared with the targets of road.class for reference",
            p.path.display(),
            if p.superimpose_random {
                " with the random roughness superposed"
            } else {
                ""
            }
        ));
    }
    if matches!(scn.road.coherence, road::CoherenceModel::PaperEq4 { .. })
        && scn
            .road_profile
            .as_ref()
            .is_none_or(|p| p.superimpose_random)
    {
        w.push(
            "road.coherence.model = \"paper-eq4\" is the paper's Eq. 4 as printed: it mixes phase angles, so the \
             coherence is far below its target (about 0.27 for a target of 0.5), the phases are not uniform and the \
             right track is not stationary (a dip at the start of the road, about 15 % less power in mid band); \
             use it only to reproduce the paper"
                .to_string(),
        );
    }
    w
}

/// What [`road_report`] needs to know of a road besides its rows.
pub(crate) struct RoadShape<'a> {
    /// Grid rows [-].
    pub rows: usize,
    /// Grid spacing [m].
    pub spacing: f64,
    /// Road length [m].
    pub length: f64,
    /// The bosses.
    pub bosses: &'a road::BossLayout,
}

/// Statistics and check of a road (built from the scenario's road source) in one pass over
/// its grid `rows` (bounded memory: one Welch segment and one chunk), the total profile
/// streamed into `grid` on the way when given; `wheel_samples` and `distance_m` describe
/// the run over it.
pub(crate) fn road_report(
    scn: &Scenario,
    shape: &RoadShape<'_>,
    rows: GridRows<'_>,
    mut grid: Option<&mut dyn RecordSink>,
    wheel_samples: usize,
    distance_m: f64,
) -> Result<RoadReport> {
    let fs = 1.0 / shape.spacing;
    let cfg = signal::WelchConfig::hann(fs, segment_len(shape.rows, scn.road.spacing));
    let e = |e: signal::SignalError| Error::internal_from("road spectrum", e);
    let mut welch = signal::CrossWelchStream::new(cfg).map_err(e)?;
    let span = (3.0 * scn.road.bosses.section_length).min(shape.length);
    let mut what = match &scn.road_profile {
        None => "random".to_string(),
        Some(p) if p.superimpose_random => "profile + random".to_string(),
        Some(_) => "profile".to_string(),
    };
    if shape.bosses.count() > 0 {
        what.push_str(" + bosses");
    }
    let mut preview = ProfilePreview {
        what,
        ..ProfilePreview::default()
    };
    if let Some(g) = grid.as_deref_mut() {
        g.begin(&road_schema(shape.spacing))?;
    }
    let (mut stats_l, mut stats_r) = (ChannelStats::default(), ChannelStats::default());
    let (mut bl, mut br) = (Vec::with_capacity(CHUNK), Vec::with_capacity(CHUNK));
    let mut buf = ColumnBuffer::new(5, CHUNK);
    let mut start = 0u64;
    let mut rows = rows.peekable();
    while rows.peek().is_some() {
        bl.clear();
        br.clear();
        buf.clear();
        buf.start = start;
        for row in rows.by_ref().take(CHUNK) {
            let (base, r) = row.map_err(|e| scn.road_error(e))?;
            bl.push(base.left);
            br.push(base.right);
            if r.x <= span {
                preview.x.push(r.x);
                preview.left.push(r.left);
                preview.right.push(r.right);
            }
            if grid.is_some() {
                buf.push_row(&[r.x, r.left, r.right, r.left_slope, r.right_slope]);
            }
        }
        welch.push(&bl, &br).map_err(e)?;
        stats_l.push_slice(&bl);
        stats_r.push_slice(&br);
        if let Some(g) = grid.as_deref_mut() {
            g.chunk(&buf.chunk())?;
        }
        start += bl.len() as u64;
    }
    if let Some(g) = grid {
        g.finish()?;
    }
    stats_l.finish();
    stats_r.finish();
    let cross = welch.finish().map_err(e)?;
    let pl = cross.psd_x();
    let pr = cross.psd_y();
    let coh = cross.coherence();
    let psd_target = pl.freq.iter().map(|&n| scn.road.psd.gd(n)).collect();
    let msc_target = pl
        .freq
        .iter()
        .map(|&n| scn.road.coherence.target_msc(n, &scn.road.psd))
        .collect();
    let check = RoadCheck {
        n: pl.freq.clone(),
        psd_left: pl.density,
        psd_right: pr.density,
        msc: coh.density,
        psd_target,
        msc_target,
        segments: welch.segments(),
    };
    let coherence = COHERENCE_BANDS
        .iter()
        .filter_map(|&(lo, hi)| {
            let idx: Vec<usize> = (0..check.n.len())
                .filter(|&i| check.n[i] >= lo && check.n[i] < hi && check.msc[i].is_finite())
                .collect();
            if idx.is_empty() {
                return None;
            }
            let k = idx.len() as f64;
            Some(CoherenceBand {
                n_lo: lo,
                n_hi: hi,
                achieved: idx.iter().map(|&i| check.msc[i]).sum::<f64>() / k,
                target: idx.iter().map(|&i| check.msc_target[i]).sum::<f64>() / k,
            })
        })
        .collect();
    Ok(RoadReport {
        stats: RoadStats {
            length_m: shape.length,
            points: shape.rows,
            rms_left_m: stats_l.std,
            rms_right_m: stats_r.std,
            rms_band_m: scn.road.psd.band_variance().sqrt(),
            coherence,
            boss_count: shape.bosses.count(),
            boss_ratio_target: scn.road.bosses.ratio,
            boss_ratio_achieved: shape.bosses.achieved_ratio(),
            wheel_samples,
            distance_m,
            coherence_segments: check.segments,
            warnings: road_warnings(scn),
        },
        check,
        preview,
    })
}

/// The columns of `road.csv`: `x_m, left_m, right_m, left_slope, right_slope`.
pub fn road_schema(spacing: f64) -> Schema {
    let mut s = Schema::new(
        "road",
        vec![
            Column::new("x_m", "m", "position along the road"),
            Column::new("left_m", "m", "left track, random + bosses, up positive"),
            Column::new("right_m", "m", "right track, random + bosses"),
            Column::new("left_slope", "-", "slope dq/dx of the left track"),
            Column::new("right_slope", "-", "slope dq/dx of the right track"),
        ],
    );
    s.spacing_m = Some(spacing);
    s
}
