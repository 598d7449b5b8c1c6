//! Wheel inputs for the simulation: from a road generated once and held in memory (shared
//! by every pass that drives over it, with its own bosses: [`WheelInputStream::over_road`]),
//! streamed from the road's tiles for long roads ([`WheelInputStream::from_source`]), or
//! read from a table.

use std::path::{Path, PathBuf};

use crate::error::Result;
use crate::sink::{Column, Schema};
use road::{RoadError, WheelChunk, WheelInputStream};

/// Wheel-input chunk size of the streaming stages [samples].
pub(crate) const CHUNK: usize = 4096;

/// Wheel inputs read from a CSV, Parquet or RPC-III file.
#[derive(Debug, Clone)]
pub struct WheelTable {
    /// The file.
    pub path: PathBuf,
    /// Time step [s].
    pub dt: f64,
    /// Displacements, wheels 1..6 [m].
    pub q: Vec<[f64; 6]>,
    /// Their derivatives [m/s] (given, or central differences of the linear interpolant).
    pub dq: Vec<[f64; 6]>,
    /// Whether the derivatives were in the file.
    pub has_dq: bool,
}

impl WheelTable {
    /// Reads `t_s, q1_m..q6_m` and optionally `dq1_mps..dq6_mps` from a CSV, Parquet or
    /// RPC-III file (by extension); the time step must be uniform. Errors name the file,
    /// row and column.
    pub fn read(path: &Path) -> Result<WheelTable> {
        // Unique column names, values in range, `t_s` strictly increasing and uniform within
        // 1e-6 of its first step, at least two rows (crate::bounded::TimeAxis).
        let table = crate::input::read_table_checked(
            path,
            None,
            crate::input::TableChecks {
                kind: Some("wheel inputs"),
                time: Some("t_s"),
            },
        )?;
        let t = table.column("t_s", path)?;
        let dt = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
        crate::plausibility::check_time_step(path, dt)?;
        let mut q = vec![[0.0; 6]; t.len()];
        for w in 0..6 {
            let c = table.column(&format!("q{}_m", w + 1), path)?;
            for (row, v) in q.iter_mut().zip(c) {
                row[w] = *v;
            }
        }
        let has_dq = table.index("dq1_mps").is_some();
        let mut dq = vec![[0.0; 6]; t.len()];
        if has_dq {
            for w in 0..6 {
                let c = table.column(&format!("dq{}_mps", w + 1), path)?;
                for (row, v) in dq.iter_mut().zip(c) {
                    row[w] = *v;
                }
            }
        } else {
            // The input is read as the piecewise-linear interpolant of the samples; its
            // derivative at a sample is taken as the mean of the two adjacent slopes.
            let n = t.len();
            for (i, d) in dq.iter_mut().enumerate() {
                let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
                let span = (b - a) as f64 * dt;
                for (w, v) in d.iter_mut().enumerate() {
                    *v = (q[b][w] - q[a][w]) / span;
                }
            }
        }
        Ok(WheelTable {
            path: path.to_path_buf(),
            dt,
            q,
            dq,
            has_dq,
        })
    }
}

/// Where the wheel inputs of one pass come from.
pub(crate) enum WheelSource<'r> {
    /// A road: streamed tile by tile (bounded memory for any length), or held in memory and
    /// driven with a boss layout of its own.
    Stream(Box<WheelInputStream>),
    /// A table read from a file.
    Table { table: &'r WheelTable, next: usize },
}

impl WheelSource<'_> {
    /// Fills `chunk` with the next samples; 0 at the end.
    pub fn fill(
        &mut self,
        chunk: &mut WheelChunk,
        max: usize,
    ) -> std::result::Result<usize, RoadError> {
        match self {
            WheelSource::Stream(s) => s.fill_chunk(chunk, max),
            WheelSource::Table { table, next } => {
                chunk.clear();
                let end = (*next + max).min(table.q.len());
                for i in *next..end {
                    chunk.t.push(i as f64 * table.dt);
                    chunk.q.push(table.q[i]);
                    chunk.dq.push(table.dq[i]);
                    chunk.angle.push([0.0; 6]);
                    chunk.slope.push([0.0; 6]);
                }
                let n = end - *next;
                *next = end;
                Ok(n)
            }
        }
    }

    /// Total samples.
    pub fn samples(&self) -> usize {
        match self {
            WheelSource::Stream(s) => s.n_samples(),
            WheelSource::Table { table, .. } => table.q.len(),
        }
    }

    /// Time step [s].
    pub fn dt(&self, sample_rate: f64) -> f64 {
        match self {
            WheelSource::Table { table, .. } => table.dt,
            _ => 1.0 / sample_rate,
        }
    }
}

/// The columns of `wheel_inputs.csv`: `t_s, q1_m..q6_m, dq1_mps..dq6_mps`.
pub fn wheel_schema(sample_rate: f64) -> Schema {
    let mut cols = vec![Column::new("t_s", "s", "time from the first sample")];
    for i in 1..=6 {
        cols.push(Column::new(
            format!("q{i}_m"),
            "m",
            format!("road input under wheel {i} (random + bosses), up positive"),
        ));
    }
    for i in 1..=6 {
        cols.push(Column::new(
            format!("dq{i}_mps"),
            "m/s",
            format!("time derivative of q{i}"),
        ));
    }
    let mut s = Schema::new("wheel_inputs", cols);
    s.sample_rate_hz = Some(sample_rate);
    s
}

/// Transposes a wheel chunk into the 13 columns of [`wheel_schema`].
pub(crate) fn wheel_columns(chunk: &WheelChunk, buf: &mut crate::sink::ColumnBuffer) {
    buf.clear();
    buf.cols[0].extend_from_slice(&chunk.t);
    for (q, dq) in chunk.q.iter().zip(&chunk.dq) {
        for w in 0..6 {
            buf.cols[1 + w].push(q[w]);
            buf.cols[7 + w].push(dq[w]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use road::{AxleLayout, BossParams, RoadSource, SourceRoad};
    use std::sync::Arc;

    fn compare(params: &road::RoadParams, speed: f64, fs: f64) {
        let axles = AxleLayout {
            offsets: [0.0, 3.8, 5.15],
        };
        let road = Arc::new(SourceRoad::new(&RoadSource::Random(*params)).unwrap());
        let mut a = WheelInputStream::over_road(road, &params.bosses, speed, fs, axles).unwrap();
        let mut b = WheelInputStream::new(params, speed, fs, axles).unwrap();
        assert_eq!(a.n_samples(), b.n_samples());
        let mut ca = WheelChunk::default();
        let mut cb = WheelChunk::default();
        let mut total = 0;
        loop {
            let na = a.fill_chunk(&mut ca, 1000).unwrap();
            let nb = b.fill_chunk(&mut cb, 1000).unwrap();
            assert_eq!(na, nb);
            if na == 0 {
                break;
            }
            total += na;
            // Bit for bit.
            assert!(ca == cb, "chunk differs at sample {total}");
        }
        assert_eq!(total, b.n_samples());
    }

    #[test]
    fn regress_memory_wheels_equal_the_stream_bit_for_bit() {
        // One tile, default bosses; a road length that is not a multiple of the spacing;
        // no contact length; no bosses.
        let p = road::RoadParams {
            length: 300.0,
            ..Default::default()
        };
        compare(&p, 2.78, 200.0);
        compare(
            &road::RoadParams {
                length: 123.456,
                contact_length: 0.0,
                ..p
            },
            3.1,
            150.0,
        );
        compare(
            &road::RoadParams {
                bosses: BossParams::none(),
                ..p
            },
            2.78,
            200.0,
        );
    }

    #[test]
    fn regress_memory_wheels_equal_the_stream_on_a_tiled_road() {
        let p = road::RoadParams {
            length: 8000.0,
            ..Default::default()
        };
        compare(&p, 10.0, 100.0);
    }
}
