//! The haulsim side of the loads-file benchmark of `bench/compare`: the loads of the
//! default truck on a road of L km (simulated once, held in memory), then written through
//! each writer haulsim's `run` uses, timed on their own (best of R):
//!
//! - `csv`: [`haulsim::CsvSink`] (`loads.csv`, shortest round-trip decimals);
//! - `parquet`: [`haulsim::TableFileSink`] with the default options (`loads.parquet`:
//!   lossless DOUBLE columns, PLAIN, the default codec), what `time_histories = "parquet"`
//!   writes;
//! - `csv9`: the CSV haulsim wrote before its exact writer (`{v:.8e}`, 9 significant digits,
//!   relative error <= 5e-9), replicated here, the baseline of the size target;
//! - `parquet_bits27`: `[output] parquet_bits = 27` (relative error <= 3.7e-9, as precise as
//!   `csv9`, with `BYTE_STREAM_SPLIT`), through the options `run` uses;
//! - `rpc3`: [`haulsim::TableFileSink`] to `loads.rsp` (16-bit, two passes over a spool).
//!
//! ```text
//! cargo run --release -p haulsim --example bench_formats -- --km 5 --repeats 3 --out DIR
//! ```
//!
//! Prints one JSON object: rows, columns, per writer the best time [s] and the file size
//! [bytes]; the files stay in DIR for the readers (pandas) to time.

use std::path::PathBuf;
use std::time::Instant;

use haulsim::{
    Chunk, NoProgress, Pipeline, RecordSink, Scenario, Schema, TableFileSink, WheelInput,
};

type Res<T> = Result<T, Box<dyn std::error::Error>>;

/// Keeps a whole time history in memory.
#[derive(Default)]
struct Collect {
    schema: Option<Schema>,
    cols: Vec<Vec<f64>>,
}

impl RecordSink for Collect {
    fn begin(&mut self, schema: &Schema) -> haulsim::Result<()> {
        self.schema = Some(schema.clone());
        self.cols = vec![Vec::new(); schema.columns.len()];
        Ok(())
    }
    fn chunk(&mut self, chunk: &Chunk<'_>) -> haulsim::Result<()> {
        for (c, v) in self.cols.iter_mut().zip(chunk.columns()) {
            c.extend_from_slice(v);
        }
        Ok(())
    }
    fn finish(&mut self) -> haulsim::Result<()> {
        Ok(())
    }
}

/// The CSV of haulsim's first writer: every value as `{v:.8e}` (9 significant digits),
/// contact flags as integers.
fn write_csv9(c: &Collect, path: &std::path::Path) -> Res<()> {
    use std::fmt::Write as _;
    use std::io::Write as _;
    let schema = c.schema.as_ref().expect("collected");
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(f, "{}", schema.names().join(","))?;
    let flags: Vec<bool> = schema
        .columns
        .iter()
        .map(|col| col.name.starts_with("contact"))
        .collect();
    // As the first writer did: each value `write!` into one line `String`, reused.
    let mut line = String::new();
    for i in 0..c.cols[0].len() {
        line.clear();
        for (k, col) in c.cols.iter().enumerate() {
            if k > 0 {
                line.push(',');
            }
            if flags[k] {
                write!(line, "{}", col[i] as i64)?;
            } else {
                write!(line, "{:.8e}", col[i])?;
            }
        }
        line.push('\n');
        f.write_all(line.as_bytes())?;
    }
    f.flush()?;
    Ok(())
}

/// Streams the collected history into `sink` in chunks of 4096 rows (as the pipeline does).
fn replay(c: &Collect, sink: &mut dyn RecordSink) -> haulsim::Result<()> {
    let schema = c.schema.as_ref().expect("collected");
    sink.begin(schema)?;
    let n = c.cols[0].len();
    let mut start = 0;
    while start < n {
        let end = (start + 4096).min(n);
        let cols: Vec<&[f64]> = c.cols.iter().map(|v| &v[start..end]).collect();
        sink.chunk(&Chunk::new(start as u64, cols))?;
        start = end;
    }
    sink.finish()
}

fn main() -> Res<()> {
    let args: Vec<String> = std::env::args().collect();
    let arg = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1).cloned())
    };
    let km: f64 = arg("--km").map_or(Ok(5.0), |s| s.parse())?;
    let repeats: usize = arg("--repeats").map_or(Ok(3), |s| s.parse())?;
    let out = PathBuf::from(arg("--out").unwrap_or_else(|| "target/bench-formats".into()));
    std::fs::create_dir_all(&out)?;
    let scn = Scenario::from_toml(
        &format!("[road]\nlength = {:.1}\n", km * 1000.0),
        "bench_formats",
    )?;
    let p = Pipeline::new(scn)?;
    let mut c = Collect::default();
    p.simulate(WheelInput::ScenarioRoad, &mut [&mut c], &NoProgress)?;
    let rows = c.cols[0].len();
    let meta = haulsim::file_metadata(p.scenario(), "loads");
    let mut rounded = p.scenario().output.clone();
    rounded.parquet_bits = 27;
    let lossy = haulsim::haulsim_io::WriteOptions {
        parquet: rounded.parquet_options(),
        ..Default::default()
    };
    let mut result = serde_json::Map::new();
    result.insert("rows".into(), rows.into());
    result.insert("columns".into(), c.cols.len().into());
    result.insert("km".into(), km.into());
    for (name, file, options) in [
        ("csv", "loads.csv", None),
        ("csv9", "loads_9digits.csv", None),
        ("parquet", "loads.parquet", Some(Default::default())),
        ("parquet_bits27", "loads_bits27.parquet", Some(lossy)),
        ("rpc3", "loads.rsp", Some(Default::default())),
    ] {
        let path = out.join(file);
        let mut best = f64::INFINITY;
        for _ in 0..repeats.max(1) {
            let t0 = Instant::now();
            match &options {
                None if name == "csv9" => write_csv9(&c, &path)?,
                None => replay(&c, &mut haulsim::CsvSink::create(&path)?)?,
                Some(o) => replay(&c, &mut TableFileSink::new(&path, meta.clone(), o.clone())?)?,
            }
            best = best.min(t0.elapsed().as_secs_f64());
        }
        let bytes = std::fs::metadata(&path)?.len();
        result.insert(
            name.into(),
            serde_json::json!({"seconds": best, "bytes": bytes, "file": path.display().to_string()}),
        );
    }
    println!("{}", serde_json::Value::Object(result));
    Ok(())
}
