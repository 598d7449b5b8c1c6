//! Time histories written through `haulsim-io`: Parquet (`.parquet`) and RPC-III (`.rsp`)
//! files as [`RecordSink`]s, and table files read by extension.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::scenario::{FileFormat, Scenario};
use crate::sink::{BackgroundSink, Chunk, CsvSink, RecordSink, Schema};

/// Maps a `haulsim-io` error: OS write failures keep their kind, bad content is an input
/// error naming the file, misuse is internal.
pub fn io_error(e: haulsim_io::IoError) -> Error {
    match e {
        haulsim_io::IoError::Io { path, source } => Error::write(path, source),
        haulsim_io::IoError::Usage { .. } => Error::internal_from("table writer", e),
        other => {
            // the crate's messages begin with the file, which `Error::input` prints itself
            let path = other.path().to_path_buf();
            let text = other.to_string();
            let prefix = format!("{}: ", path.display());
            let message = text
                .strip_prefix(&prefix)
                .map_or(text.clone(), str::to_string);
            Error::input(path, message)
        }
    }
}

/// A [`RecordSink`] writing a table file whose format follows the extension (`.csv`,
/// `.parquet`, `.rsp`/`.rpc`), under a temporary name until [`RecordSink::finish`].
pub struct TableFileSink {
    path: PathBuf,
    metadata: haulsim_io::Metadata,
    options: haulsim_io::WriteOptions,
    inner: Option<Box<dyn haulsim_io::TableSink>>,
    /// The column buffers handed to the writer, reused from chunk to chunk.
    spare: Vec<Vec<f64>>,
}

impl TableFileSink {
    /// A sink for `path`; `metadata` goes to the file (Parquet footer, RPC-III header).
    pub fn new(
        path: &Path,
        metadata: haulsim_io::Metadata,
        options: haulsim_io::WriteOptions,
    ) -> Result<TableFileSink> {
        haulsim_io::TableFormat::from_path(path).map_err(io_error)?;
        Ok(TableFileSink {
            path: path.to_path_buf(),
            metadata,
            options,
            inner: None,
            spare: Vec::new(),
        })
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl RecordSink for TableFileSink {
    fn begin(&mut self, schema: &Schema) -> Result<()> {
        let names = haulsim_io::Schema::new(schema.names())
            .map_err(|e| Error::internal_from("table schema", e))?;
        let mut options = self.options.clone();
        if options.delta_t_s.is_none() {
            options.delta_t_s = schema.sample_rate_hz.map(|f| 1.0 / f);
        }
        let mut metadata = self.metadata.clone();
        if metadata.get(COLUMNS_KEY).is_none() {
            let columns: serde_json::Map<String, serde_json::Value> = schema
                .columns
                .iter()
                .map(|c| {
                    (
                        c.name.clone(),
                        serde_json::json!({"unit": c.unit, "description": c.description}),
                    )
                })
                .collect();
            metadata.set(COLUMNS_KEY, serde_json::Value::Object(columns).to_string());
        }
        if let Some(f) = schema.sample_rate_hz {
            metadata.set("haulsim.sample_rate_hz", f.to_string());
        }
        if let Some(dx) = schema.spacing_m {
            metadata.set("haulsim.spacing_m", dx.to_string());
        }
        self.inner = Some(
            haulsim_io::create_table_writer(&self.path, names, &metadata, &options)
                .map_err(io_error)?,
        );
        Ok(())
    }

    fn chunk(&mut self, chunk: &Chunk<'_>) -> Result<()> {
        let w = self
            .inner
            .as_mut()
            .ok_or_else(|| Error::internal("table sink: chunk before begin"))?;
        let mut cols = std::mem::take(&mut self.spare);
        cols.resize_with(chunk.columns().len(), Vec::new);
        for (dst, src) in cols.iter_mut().zip(chunk.columns()) {
            dst.clear();
            dst.extend_from_slice(src);
        }
        let ch = haulsim_io::Chunk::from_columns(cols)
            .ok_or_else(|| Error::internal("table sink: ragged chunk"))?;
        let r = w.write_chunk(&ch).map_err(io_error);
        self.spare = ch.into_columns();
        r
    }

    fn finish(&mut self) -> Result<()> {
        let mut w = self
            .inner
            .take()
            .ok_or_else(|| Error::internal("table sink: finish before begin"))?;
        w.finish().map_err(io_error)
    }
}

/// Footer key of the column units and descriptions (JSON object `{name: {unit,
/// description}}`).
pub const COLUMNS_KEY: &str = "haulsim.columns";

/// The key-value metadata haulsim writes into Parquet footers and RPC-III headers: what the
/// file holds and the scenario that made it. Only what the scenario determines goes in (no
/// command line, no scenario path), so the same scenario and seed give the same file
/// wherever it is run (RPC-III keeps the entries that fit its 96-byte records).
pub fn file_metadata(scn: &Scenario, kind: &str) -> haulsim_io::Metadata {
    haulsim_io::Metadata::new()
        .with("haulsim.kind", kind)
        .with("haulsim.version", crate::provenance::VERSION)
        .with("haulsim.git_commit", crate::provenance::GIT_COMMIT)
        .with("haulsim.seed", scn.seed().to_string())
        .with("haulsim.scenario_sha256", scn.content_hash())
        .with("haulsim.scenario_toml", scn.resolved_toml())
}

/// A sink writing the time history `stem` (`loads`, `wheel_inputs`, `road`) in `format`
/// beside `stem`: `stem.csv` through [`CsvSink`], `stem.parquet` / `stem.rsp` through
/// [`TableFileSink`] with `metadata` and the Parquet options `parquet`
/// ([`crate::OutputParams::parquet_options`]); `None` for [`FileFormat::None`].
pub fn format_sink(
    stem: &Path,
    format: FileFormat,
    metadata: haulsim_io::Metadata,
    parquet: &haulsim_io::ParquetOptions,
) -> Result<Option<Box<dyn RecordSink>>> {
    let Some(ext) = format.extension() else {
        return Ok(None);
    };
    let path = stem.with_extension(ext);
    Ok(Some(match format {
        // CSV formatting (the costly writer) on a thread of its own, overlapping the
        // simulation and the fatigue counting (the same bytes).
        FileFormat::Csv => Box::new(BackgroundSink::new(Box::new(CsvSink::create(&path)?))?),
        _ => Box::new(TableFileSink::new(
            &path,
            metadata,
            haulsim_io::WriteOptions {
                parquet: parquet.clone(),
                ..haulsim_io::WriteOptions::default()
            },
        )?),
    }))
}

/// Writes a whole in-memory table (the PSDs) to `path`, format by extension.
pub fn write_table_file(path: &Path, table: &haulsim_io::Table) -> Result<()> {
    haulsim_io::write_table(path, table, &haulsim_io::WriteOptions::default()).map_err(io_error)
}

/// Reads a whole table file by extension (`.csv`, `.parquet`, `.rsp`/`.rpc`) with the
/// checks of `validation` (see `haulsim_io::read_table_checked`).
pub fn read_table_file(
    path: &Path,
    validation: &haulsim_io::Validation,
) -> Result<haulsim_io::Table> {
    haulsim_io::read_table_checked(path, validation).map_err(|e| match e {
        // An input the system refuses to read (missing, a directory, no permission) is the
        // input's fault (exit code 2), not a failure to write the output.
        haulsim_io::IoError::Io { path, source } => {
            Error::input(path, format!("cannot read: {source}"))
        }
        other => io_error(other),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sink::Column;

    #[test]
    fn parquet_and_rpc3_sinks_round_trip() {
        let dir = std::env::temp_dir().join(format!("haulsim-tsink-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut schema = Schema::new(
            "loads",
            vec![
                Column::new("t_s", "s", "time"),
                Column::new("FSA_N", "N", "spring force"),
            ],
        );
        schema.sample_rate_hz = Some(200.0);
        let t: Vec<f64> = (0..3000).map(|i| i as f64 / 200.0).collect();
        let f: Vec<f64> = (0..3000).map(|i| (i as f64 * 0.01).sin() * 1e4).collect();
        for name in ["loads.parquet", "loads.rsp"] {
            let p = dir.join(name);
            let mut s = TableFileSink::new(
                &p,
                haulsim_io::Metadata::new().with("k", "v"),
                haulsim_io::WriteOptions::default(),
            )
            .unwrap();
            s.begin(&schema).unwrap();
            for start in (0..3000).step_by(1000) {
                s.chunk(&Chunk::new(
                    start as u64,
                    vec![&t[start..start + 1000], &f[start..start + 1000]],
                ))
                .unwrap();
            }
            s.finish().unwrap();
            let back =
                read_table_file(&p, &haulsim_io::Validation::time_history(&["FSA_N"])).unwrap();
            assert_eq!(back.rows(), 3000, "{name}");
            let tol = if name.ends_with("rsp") {
                1e4 / 32752.0 / 2.0 * 1.000001
            } else {
                0.0
            };
            for (a, b) in back.column("FSA_N").unwrap().iter().zip(&f) {
                assert!((a - b).abs() <= tol, "{name}: {a} vs {b}");
            }
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
