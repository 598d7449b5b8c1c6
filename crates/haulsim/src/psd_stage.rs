//! The PSD stage (the paper's Fig. 8 for simulations): PSDs of the front wheel load Fd1, the
//! front axle acceleration (AccF, axle end 1) and the balance-shaft seat acceleration (AccBS,
//! seat C), on the random road alone against the long-waved road.

use std::fmt::Write as _;

use serde::Serialize;

use crate::error::{Error, Result};
use crate::scenario::Scenario;
use crate::sink::{Chunk, RecordSink, Schema};
use signal::{Spectrum, WelchConfig, WelchStream};

/// The three channels of Fig. 8: (name, loads column, unit of the PSD).
pub const PSD_CHANNELS: [(&str, &str, &str); 3] = [
    ("Fd1", "Fd1_N", "N^2/Hz"),
    ("AccF", "acc1_mps2", "(m/s^2)^2/Hz"),
    ("AccBS", "accC_mps2", "(m/s^2)^2/Hz"),
];

/// Column-name units of `psd.csv`.
const PSD_CSV_UNITS: [&str; 3] = ["N2perHz", "m2ps4perHz", "m2ps4perHz"];

/// Streaming Welch PSDs of the Fig. 8 channels, as a [`RecordSink`] of load chunks.
pub struct PsdAccumulator {
    streams: Vec<WelchStream>,
    index: [usize; 3],
}

impl PsdAccumulator {
    /// Segments of 10 s (0.1 Hz resolution) at `fs` [Hz], Hann window, 50 % overlap.
    pub fn new(fs: f64) -> Result<PsdAccumulator> {
        let seg = ((10.0 * fs).round() as usize).max(16);
        let cfg = WelchConfig::hann(fs, seg);
        let streams = (0..3)
            .map(|_| WelchStream::new(cfg))
            .collect::<std::result::Result<Vec<_>, _>>()
            .map_err(|e| Error::internal_from("PSD", e))?;
        Ok(PsdAccumulator {
            streams,
            index: [0; 3],
        })
    }

    /// The PSDs; an input error naming `road.length` when the run was shorter than one
    /// segment.
    pub fn spectra(&self, scn: &Scenario) -> Result<Vec<Spectrum>> {
        self.streams
            .iter()
            .map(|s| {
                s.finish().map_err(|e| {
                    scn.config_error(
                        "road.length",
                        format!(
                            "the PSD needs at least one 10 s segment of simulation ({e}); lengthen road.length"
                        ),
                    )
                })
            })
            .collect()
    }
}

impl RecordSink for PsdAccumulator {
    fn begin(&mut self, schema: &Schema) -> Result<()> {
        for (k, (_, col, _)) in PSD_CHANNELS.iter().enumerate() {
            self.index[k] = schema.require(col, "the PSD")?;
        }
        Ok(())
    }
    fn chunk(&mut self, chunk: &Chunk<'_>) -> Result<()> {
        for (s, &i) in self.streams.iter_mut().zip(&self.index) {
            s.push(chunk.column(i))
                .map_err(|e| Error::internal_from("PSD", e))?;
        }
        Ok(())
    }
    fn finish(&mut self) -> Result<()> {
        Ok(())
    }
}

/// RMS per channel from a PSD (rectangle rule).
fn rms(s: &Spectrum) -> f64 {
    signal::rms_from_psd(s).unwrap_or(f64::NAN)
}

fn peak(s: &Spectrum) -> f64 {
    let mut best = (0.0, f64::NEG_INFINITY);
    for (f, d) in s.freq.iter().zip(&s.density) {
        if *f > 0.2 && *d > best.1 {
            best = (*f, *d);
        }
    }
    best.0
}

/// What the PSD stage found (`summary.json`'s `psd`).
#[derive(Debug, Clone, Serialize)]
pub struct PsdSummary {
    /// Boss height of the long-waved road [m].
    pub boss_height_m: f64,
    /// Boss ratio of the long-waved road [-].
    pub boss_ratio: f64,
    /// RMS on the random road alone, per channel (Fd1 [N], AccF, AccBS [m/s^2]).
    pub rms_class: [f64; 3],
    /// RMS on the long-waved road, per channel.
    pub rms_long: [f64; 3],
    /// Frequency of the PSD peak (above 0.2 Hz) on the random road alone [Hz].
    pub peak_hz_class: [f64; 3],
    /// Frequency of the PSD peak on the long-waved road [Hz].
    pub peak_hz_long: [f64; 3],
}

/// The PSD stage's result: both sets of spectra and their summary.
#[derive(Debug, Clone)]
pub struct PsdResult {
    /// Summary figures.
    pub summary: PsdSummary,
    /// One-sided Welch PSDs on the random road alone (bosses removed), order of
    /// [`PSD_CHANNELS`].
    pub class: Vec<Spectrum>,
    /// PSDs on the long-waved road (the scenario's bosses, or the paper's sample 1 when it
    /// has none).
    pub long: Vec<Spectrum>,
}

impl PsdResult {
    pub(crate) fn new(
        long_bosses: &road::BossParams,
        class: Vec<Spectrum>,
        long: Vec<Spectrum>,
    ) -> Self {
        let arr = |v: &[Spectrum], f: fn(&Spectrum) -> f64| [f(&v[0]), f(&v[1]), f(&v[2])];
        PsdResult {
            summary: PsdSummary {
                boss_height_m: long_bosses.height,
                boss_ratio: long_bosses.ratio,
                rms_class: arr(&class, rms),
                rms_long: arr(&long, rms),
                peak_hz_class: arr(&class, peak),
                peak_hz_long: arr(&long, peak),
            },
            class,
            long,
        }
    }

    /// The columns of `psd.csv` as a table (`psd.parquet`): `f_Hz` and per channel the PSD
    /// on both roads, the same values in f64.
    pub fn to_table(&self) -> Result<haulsim_io::Table> {
        let mut names = vec!["f_Hz".to_string()];
        let mut cols = vec![self.class[0].freq.clone()];
        for (c, ((n, _, _), u)) in PSD_CHANNELS.iter().zip(PSD_CSV_UNITS).enumerate() {
            names.push(format!("{n}_class_{u}"));
            names.push(format!("{n}_long_{u}"));
            cols.push(self.class[c].density.clone());
            cols.push(self.long[c].density.clone());
        }
        let e = |what: &str| crate::Error::internal(format!("psd table: {what}"));
        let schema = haulsim_io::Schema::new(names).map_err(|_| e("column names"))?;
        let data = haulsim_io::Chunk::from_columns(cols).ok_or_else(|| e("ragged columns"))?;
        let meta = haulsim_io::Metadata::new()
            .with("haulsim.kind", "psd")
            .with(
                "haulsim.boss_height_m",
                self.summary.boss_height_m.to_string(),
            )
            .with("haulsim.boss_ratio", self.summary.boss_ratio.to_string());
        haulsim_io::Table::new(schema, meta, data).ok_or_else(|| e("width"))
    }

    /// `psd.csv`: `f_Hz` and per channel the PSD on both roads, header on line 1.
    pub fn to_csv(&self) -> String {
        let mut csv = String::from("f_Hz");
        for ((n, _, _), u) in PSD_CHANNELS.iter().zip(PSD_CSV_UNITS) {
            let _ = write!(csv, ",{n}_class_{u},{n}_long_{u}");
        }
        csv.push('\n');
        let freq = &self.class[0].freq;
        for (k, f) in freq.iter().enumerate() {
            let _ = write!(csv, "{f}");
            for c in 0..3 {
                let _ = write!(
                    csv,
                    ",{:e},{:e}",
                    self.class[c].density[k], self.long[c].density[k]
                );
            }
            csv.push('\n');
        }
        csv
    }
}

impl std::fmt::Display for PsdSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "PSDs, random road alone vs long-waved road (H = {} m, ratio {:.0} %):",
            self.boss_height_m,
            100.0 * self.boss_ratio
        )?;
        for (i, (n, _, _)) in PSD_CHANNELS.iter().enumerate() {
            writeln!(
                f,
                "  {n:>5}: RMS {:.4e} vs {:.4e}; peak at {:.2} Hz vs {:.2} Hz",
                self.rms_class[i], self.rms_long[i], self.peak_hz_class[i], self.peak_hz_long[i]
            )?;
        }
        Ok(())
    }
}

/// The bosses of the comparison: the random road alone (`height = 0`) and the long-waved
/// road (the scenario's bosses, or the paper's sample 1, H = 0.04 m at 24 %, when it has
/// none). Both on the same random tracks.
pub(crate) fn psd_bosses(scn: &Scenario) -> (road::BossParams, road::BossParams) {
    let mut class = scn.road.bosses;
    class.height = 0.0;
    let mut long = scn.road.bosses;
    if long.height == 0.0 || long.ratio == 0.0 {
        long.height = 0.04;
        long.ratio = 0.24;
    }
    (class, long)
}
