//! Parquet: round trips, streaming by row group, footer metadata, schema checks, and
//! corrupt or truncated files (typed errors, never a panic).

mod common;

use common::{TempDir, loads_like};
use haulsim_io::{
    Chunk, Compression, IoError, Metadata, ParquetOptions, ParquetReader, ParquetWriter, Schema,
    TableSink, TableSource, read_parquet, read_table,
};

fn write(path: &std::path::Path, schema: &Schema, data: &Chunk, opts: &ParquetOptions) {
    let meta = Metadata::new()
        .with("haulsim.scenario", r#"{"seed": 7, "road": {"class": "B"}}"#)
        .with("haulsim.version", "0.1.0");
    let mut w = ParquetWriter::create(path, schema.clone(), &meta, opts).unwrap();
    // Chunks of uneven sizes across row-group boundaries.
    let mut start = 0;
    for (k, n) in [1usize, 999, 4096, 70_000, 7].iter().cycle().enumerate() {
        if start >= data.rows() {
            break;
        }
        let end = (start + n + k).min(data.rows());
        let part = Chunk::from_columns(
            data.columns()
                .iter()
                .map(|c| c[start..end].to_vec())
                .collect(),
        )
        .unwrap();
        w.write_chunk(&part).unwrap();
        start = end;
    }
    w.finish().unwrap();
}

#[test]
fn regress_round_trip_bit_exact_every_codec() {
    let dir = TempDir::new("pq");
    let (schema, data) = loads_like(150_001, 8, 3);
    for (i, comp) in [Compression::None, Compression::Snappy, Compression::Zstd(1)]
        .into_iter()
        .enumerate()
        .filter(|(_, c)| cfg!(feature = "zstd") || !matches!(c, Compression::Zstd(_)))
    {
        for bss in [false, true] {
            let p = dir.join(&format!("t{i}{bss}.parquet"));
            let opts = ParquetOptions {
                row_group_rows: 1 << 16,
                compression: comp,
                byte_stream_split: bss,
                significant_bits: None,
                exact_axis: true,
            };
            write(&p, &schema, &data, &opts);
            let r = ParquetReader::open(&p).unwrap();
            assert_eq!(r.num_rows(), 150_001);
            assert_eq!(r.num_row_groups(), 3, "65536 + 65536 + 18929 rows");
            let t = read_parquet(&p).unwrap();
            assert_eq!(t.schema, schema);
            assert_eq!(
                t.metadata.get("haulsim.scenario"),
                Some(r#"{"seed": 7, "road": {"class": "B"}}"#)
            );
            for c in 0..schema.len() {
                let same = t
                    .data
                    .column(c)
                    .iter()
                    .zip(data.column(c))
                    .all(|(a, b)| a.to_bits() == b.to_bits());
                assert!(same, "{comp:?} bss={bss} column {c}");
            }
        }
    }
}

/// The lossy option: every value comes back as `round_fraction_bits(x, 30)`, within the
/// stated relative bound 2^-31 of the original, and the bound is reached (not loose).
#[test]
fn val_significant_bits_bound() {
    let dir = TempDir::new("pq-bits");
    let (schema, data) = loads_like(20_000, 5, 9);
    let p = dir.join("b.parquet");
    let opts = ParquetOptions {
        byte_stream_split: true,
        significant_bits: Some(30),
        ..ParquetOptions::default()
    };
    write(&p, &schema, &data, &opts);
    let t = read_parquet(&p).unwrap();
    let mut worst = 0.0f64;
    // The first column (the axis) is kept exact.
    for (a, x) in t.data.column(0).iter().zip(data.column(0)) {
        assert_eq!(a.to_bits(), x.to_bits());
    }
    for c in 1..schema.len() {
        for (a, x) in t.data.column(c).iter().zip(data.column(c)) {
            assert_eq!(
                a.to_bits(),
                haulsim_io::parquet::round_fraction_bits(*x, 30).to_bits()
            );
            if *x != 0.0 {
                let e = ((a - x) / x).abs();
                assert!(e <= 2f64.powi(-31), "{x} -> {a}");
                worst = worst.max(e);
            }
        }
    }
    assert!(worst > 0.5 * 2f64.powi(-31), "worst {worst}");
    // Ties go to even, and a carry into the exponent is exact.
    let r = |x: f64| haulsim_io::parquet::round_fraction_bits(x, 1);
    assert_eq!(r(1.25), 1.0);
    assert_eq!(r(1.75), 2.0);
    assert_eq!(r(-1.75), -2.0);
    assert_eq!(r(f64::MAX), f64::MAX, "no overflow to infinity");
}

#[test]
fn streamed_chunks_are_bounded() {
    let dir = TempDir::new("pq-stream");
    let (schema, data) = loads_like(200_000, 3, 4);
    let p = dir.join("big_groups.parquet");
    let opts = ParquetOptions {
        row_group_rows: 150_000,
        ..ParquetOptions::default()
    };
    write(&p, &schema, &data, &opts);
    let mut r = ParquetReader::open(&p).unwrap().with_chunk_rows(10_000);
    let mut rows = 0;
    let mut max = 0;
    while let Some(ch) = r.next_chunk().unwrap() {
        assert_eq!(ch.column(0)[0].to_bits(), data.column(0)[rows].to_bits());
        rows += ch.rows();
        max = max.max(ch.rows());
    }
    assert_eq!(rows, 200_000);
    assert_eq!(
        max, 10_000,
        "a 150000-row group is read 10000 rows at a time"
    );
}

#[test]
fn nan_is_rejected_on_write_naming_row_and_column() {
    let dir = TempDir::new("pq-nan");
    let schema = Schema::new(["t_s", "a_N"]).unwrap();
    let mut w = ParquetWriter::create(
        &dir.join("x.parquet"),
        schema,
        &Metadata::new(),
        &ParquetOptions::default(),
    )
    .unwrap();
    let ch = Chunk::from_columns(vec![vec![0.0, 1.0, 2.0], vec![1.0, 2.0, f64::INFINITY]]).unwrap();
    match w.write_chunk(&ch).unwrap_err() {
        IoError::NonFinite { column, at, .. } => {
            assert_eq!(column, "a_N");
            assert_eq!(at.row, 3);
        }
        e => panic!("{e}"),
    }
    drop(w);
    assert!(
        !dir.join("x.parquet").exists(),
        "nothing left under the final name"
    );
    let wrong = Chunk::from_columns(vec![vec![0.0]]).unwrap();
    let mut w = ParquetWriter::create(
        &dir.join("y.parquet"),
        Schema::new(["t_s", "a_N"]).unwrap(),
        &Metadata::new(),
        &ParquetOptions::default(),
    )
    .unwrap();
    assert!(matches!(
        w.write_chunk(&wrong),
        Err(IoError::ChannelCount {
            found: 1,
            expected: 2,
            ..
        })
    ));
}

/// Truncations at many lengths and single-bit flips all over the file: the reader returns a
/// typed error naming the file, or (a flip in bytes that do not carry data: statistics,
/// the `created_by` text) the original data bit for bit — never a panic, never altered
/// values (the per-column CRC-32 catches flips inside values).
#[test]
fn fuzz_truncations_and_bit_flips_never_panic() {
    let dir = TempDir::new("pq-fuzz");
    let (schema, data) = loads_like(3000, 4, 5);
    let good = dir.join("good.parquet");
    let opts = ParquetOptions {
        row_group_rows: 1000,
        ..ParquetOptions::default()
    };
    write(&good, &schema, &data, &opts);
    let bytes = std::fs::read(&good).unwrap();
    let bad = dir.join("bad.parquet");
    let mut errors = 0;
    let mut silent = 0;
    let mut cases = Vec::new();
    for k in 0..60 {
        cases.push(("trunc", bytes.len() * k / 60, 0u8));
    }
    let mut x = 0x9e37_79b9_7f4a_7c15u64;
    for _ in 0..300 {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        cases.push(("flip", (x as usize) % bytes.len(), 1u8 << (x >> 60 & 7)));
    }
    // Flips concentrated in the footer (the last 2 KiB) where the schema and offsets live.
    for i in 0..200 {
        let pos = bytes.len() - 1 - (i * 7) % 2048.min(bytes.len());
        cases.push(("flip", pos, 1u8 << (i % 8)));
    }
    for (kind, pos, bit) in cases {
        let mut b = bytes.clone();
        if kind == "trunc" {
            b.truncate(pos);
        } else {
            b[pos] ^= bit;
        }
        std::fs::write(&bad, &b).unwrap();
        let r = std::panic::catch_unwind(|| read_table(&bad));
        let r = r.unwrap_or_else(|_| panic!("panic on {kind} at {pos}"));
        match r {
            Err(e) => {
                errors += 1;
                let msg = e.to_string();
                assert!(msg.contains("bad.parquet"), "error names the file: {msg}");
                assert!(e.is_bad_input() || matches!(e, IoError::Io { .. }), "{msg}");
            }
            Ok(t) => {
                silent += 1;
                assert_eq!(t.schema, schema, "{kind} at {pos}");
                assert_eq!(t.data, data, "{kind} at {pos}: data must be intact");
            }
        }
    }
    assert!(
        errors >= 60,
        "every truncation is an error ({errors} errors)"
    );
    eprintln!("parquet fuzz: {errors} typed errors, {silent} harmless flips (data intact)");
}

#[test]
fn not_parquet_and_empty_files_are_typed_errors() {
    let dir = TempDir::new("pq-bad");
    let p = dir.join("x.parquet");
    std::fs::write(&p, b"t_s,a\n1,2\n").unwrap();
    let e = read_table(&p).unwrap_err();
    assert!(
        matches!(
            e,
            IoError::Malformed {
                format: "Parquet",
                ..
            }
        ),
        "{e}"
    );
    std::fs::write(&p, b"").unwrap();
    assert!(matches!(
        read_table(&p).unwrap_err(),
        IoError::Malformed { .. }
    ));
    let missing = dir.join("missing.parquet");
    assert!(matches!(
        read_table(&missing).unwrap_err(),
        IoError::Io { .. }
    ));
}

#[test]
fn footer_metadata_and_types_as_other_readers_see_them() {
    // The written schema: REQUIRED DOUBLE, no logical type; PLAIN encoding; Snappy.
    use parquet::file::reader::{FileReader, SerializedFileReader};
    let dir = TempDir::new("pq-meta");
    let (schema, data) = loads_like(1000, 3, 6);
    let p = dir.join("m.parquet");
    write(&p, &schema, &data, &ParquetOptions::default());
    let r = SerializedFileReader::new(std::fs::File::open(&p).unwrap()).unwrap();
    let md = r.metadata();
    for c in md.file_metadata().schema_descr().columns() {
        assert_eq!(c.physical_type(), parquet::basic::Type::DOUBLE);
        assert_eq!(c.max_def_level(), 0, "REQUIRED");
        assert!(c.logical_type_ref().is_none());
    }
    let cc = md.row_group(0).column(1);
    assert!(
        cc.encodings().all(|e| e == parquet::basic::Encoding::PLAIN),
        "only PLAIN pages"
    );
    assert_eq!(cc.compression(), parquet::basic::Compression::SNAPPY);
}

/// pandas, polars, pyarrow and DuckDB read our files with no options, bit for bit
/// (reference/parquet/check_read.py; skipped with a note when /work/venv is missing).
#[test]
fn val_python_readers_read_our_files() {
    let zstd = if cfg!(feature = "zstd") {
        Compression::Zstd(1)
    } else {
        Compression::None
    };
    let Some(py) = common::venv_python(&["numpy", "pandas", "polars", "pyarrow", "duckdb"]) else {
        eprintln!(
            "SKIPPED val_python_readers_read_our_files: no /work/venv with pandas, polars, pyarrow, duckdb"
        );
        return;
    };
    let dir = TempDir::new("pq-py");
    let (schema, data) = loads_like(100_000, 6, 8);
    for (tag, opts) in [
        ("default", ParquetOptions::default()),
        (
            "zstd_or_none",
            ParquetOptions {
                compression: zstd,
                row_group_rows: 30_000,
                ..ParquetOptions::default()
            },
        ),
        (
            "bss",
            ParquetOptions {
                byte_stream_split: true,
                ..ParquetOptions::default()
            },
        ),
    ] {
        let p = dir.join(&format!("{tag}.parquet"));
        write(&p, &schema, &data, &opts);
        let c = dir.join(&format!("{tag}.csv"));
        let mut w = haulsim_io::CsvWriter::create(&c, schema.clone()).unwrap();
        w.write_chunk(&data).unwrap();
        w.finish().unwrap();
        let out = std::process::Command::new(&py)
            .arg(common::repo_root().join("reference/parquet/check_read.py"))
            .arg(&p)
            .arg(&c)
            .arg("haulsim.version=0.1.0")
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout);
        eprintln!("{tag}: {text}");
        assert!(
            out.status.success(),
            "{tag}: {text} {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

/// A file written by pandas with its defaults (OPTIONAL columns, float32 and int64 columns,
/// an index column): read by name, converted to f64; a null is an error naming the row.
#[test]
fn val_reads_pandas_files() {
    let Some(py) = common::venv_python(&["numpy", "pandas", "pyarrow"]) else {
        eprintln!("SKIPPED val_reads_pandas_files: no /work/venv with pandas, pyarrow");
        return;
    };
    let dir = TempDir::new("pq-pandas");
    let p = dir.join("pandas.parquet");
    let st = std::process::Command::new(&py)
        .arg(common::repo_root().join("reference/parquet/check_read.py"))
        .arg("--write-pandas")
        .arg(&p)
        .status()
        .unwrap();
    assert!(st.success());
    let t = read_table(&p).unwrap();
    assert_eq!(
        t.schema.names(),
        ["t_s", "a_N", "b_N", "k"],
        "index column skipped"
    );
    assert_eq!(t.column("b_N").unwrap()[3], 0.75, "float32 3/4 exactly");
    assert_eq!(t.column("k").unwrap()[9], 27.0);
    assert_eq!(t.column("a_N").unwrap()[9], 1.0);
    assert!(
        t.metadata.get("pandas").is_some(),
        "pandas' own footer key is kept"
    );
    let nulls = dir.join("pandas_nulls.parquet");
    match read_table(&nulls).unwrap_err() {
        IoError::NonFinite {
            column, at, value, ..
        } => {
            assert_eq!(
                (column.as_str(), at.row, value.as_str()),
                ("b_N", 3, "null")
            );
        }
        e => panic!("{e}"),
    }
}

/// Typed columns (`write_columns`): DOUBLE with NaN and infinities, INT64, unsigned INT64,
/// BOOLEAN and UTF-8 text, over several row groups, read back value for value through the
/// parquet crate's own reader with the types other readers see; a file without text
/// columns also through `read_parquet`, its CRC-32s checked.
#[test]
fn typed_columns_round_trip_through_the_parquet_reader() {
    use haulsim_io::{ColumnValues as V, TypedColumn, write_columns_file};
    use parquet::basic::{LogicalType, Type as Physical};
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use parquet::record::RowAccessor;
    let dir = TempDir::new("pq-typed");
    let text: Vec<String> = [
        "WLS",
        "",
        "mid-span, left \"side\"",
        "Längsträger ≥ 2",
        "a\nb",
        "x",
        "tail",
    ]
    .map(String::from)
    .to_vec();
    let n = text.len();
    let dbl = vec![
        1.5,
        f64::INFINITY,
        f64::NAN,
        -0.0,
        1e-300,
        f64::NEG_INFINITY,
        2.0,
    ];
    let i64s: Vec<i64> = vec![0, -1, i64::MIN, i64::MAX, 42, 7, 3];
    let u64s: Vec<u64> = vec![0, 1, u64::MAX, 1 << 63, 11, 12, 13];
    let bools = vec![true, false, false, true, true, false, true];
    let cols = vec![
        TypedColumn::new("case", V::Int64(i64s.clone())),
        TypedColumn::new("seed", V::UInt64(u64s.clone())),
        TypedColumn::new("reference", V::Boolean(bools.clone())),
        TypedColumn::new("weakest_location", V::Utf8(text.clone())),
        TypedColumn::new("weakest_life_km", V::Double(dbl.clone())),
    ];
    let meta = Metadata::new().with("haulsim.kind", "study");
    let opts = ParquetOptions {
        row_group_rows: 3,
        ..ParquetOptions::default()
    };
    let p = dir.join("typed.parquet");
    write_columns_file(&p, &cols, &meta, &opts).unwrap();
    let r = SerializedFileReader::new(std::fs::File::open(&p).unwrap()).unwrap();
    let md = r.metadata();
    assert_eq!(md.file_metadata().num_rows(), n as i64);
    assert_eq!(md.num_row_groups(), 3, "3 + 3 + 1 rows");
    let types: Vec<(String, Physical, Option<LogicalType>, i16)> = md
        .file_metadata()
        .schema_descr()
        .columns()
        .iter()
        .map(|c| {
            (
                c.name().to_string(),
                c.physical_type(),
                c.logical_type_ref().cloned(),
                c.max_def_level(),
            )
        })
        .collect();
    assert_eq!(
        types,
        vec![
            ("case".into(), Physical::INT64, None, 0),
            (
                "seed".into(),
                Physical::INT64,
                Some(LogicalType::integer(64, false)),
                0
            ),
            ("reference".into(), Physical::BOOLEAN, None, 0),
            (
                "weakest_location".into(),
                Physical::BYTE_ARRAY,
                Some(LogicalType::String),
                0
            ),
            ("weakest_life_km".into(), Physical::DOUBLE, None, 0),
        ]
    );
    let kv: Vec<(String, String)> = md
        .file_metadata()
        .key_value_metadata()
        .unwrap()
        .iter()
        .map(|k| (k.key.clone(), k.value.clone().unwrap_or_default()))
        .collect();
    assert_eq!(kv[0], ("haulsim.kind".into(), "study".into()));
    assert_eq!(kv[1].0, haulsim_io::parquet::CRC_KEY);
    assert_eq!(kv[1].1.split(',').count(), cols.len() + 1);
    let rows: Vec<parquet::record::Row> =
        r.get_row_iter(None).unwrap().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), n);
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(row.get_long(0).unwrap(), i64s[i]);
        assert_eq!(row.get_ulong(1).unwrap(), u64s[i]);
        assert_eq!(row.get_bool(2).unwrap(), bools[i]);
        assert_eq!(row.get_string(3).unwrap(), &text[i]);
        assert_eq!(
            row.get_double(4).unwrap().to_bits(),
            dbl[i].to_bits(),
            "row {i}"
        );
    }
    // Without text columns (and with exact f64 integers) the crate's reader reads the file
    // and its CRC-32s match.
    let numeric = vec![
        TypedColumn::new("case", V::Int64(vec![0, -3, 1 << 52])),
        TypedColumn::new("seed", V::UInt64(vec![0, 11, 1 << 53])),
        TypedColumn::new("reference", V::Boolean(vec![true, false, true])),
        TypedColumn::new("life_km", V::Double(vec![1.5, 2.5e6, -7.0])),
    ];
    let q = dir.join("numeric.parquet");
    write_columns_file(&q, &numeric, &meta, &ParquetOptions::default()).unwrap();
    let t = read_parquet(&q).unwrap();
    assert_eq!(t.column("case"), Some(&[0.0, -3.0, 2f64.powi(52)][..]));
    assert_eq!(t.column("seed"), Some(&[0.0, 11.0, 2f64.powi(53)][..]));
    assert_eq!(t.column("reference"), Some(&[1.0, 0.0, 1.0][..]));
    assert_eq!(t.column("life_km"), Some(&[1.5, 2.5e6, -7.0][..]));
    assert_eq!(t.metadata.get("haulsim.kind"), Some("study"));
    // A text column is refused by name by the f64 reader.
    let e = read_parquet(&p).unwrap_err();
    assert!(
        matches!(&e, IoError::ColumnType { column, .. } if column == "weakest_location"),
        "{e}"
    );
}

/// Bad typed tables are refused before anything is written, leaving no file (not even a
/// temporary) behind: no column, duplicate or invalid names, unequal lengths.
#[test]
fn typed_columns_bad_input_writes_nothing() {
    use haulsim_io::{ColumnValues as V, TypedColumn, write_columns_file};
    let dir = TempDir::new("pq-typed-bad");
    let p = dir.join("bad.parquet");
    let meta = Metadata::new();
    let opts = ParquetOptions::default();
    let e = write_columns_file(&p, &[], &meta, &opts).unwrap_err();
    assert!(matches!(e, IoError::Schema { .. }), "{e}");
    let dup = [
        TypedColumn::new("a", V::Int64(vec![1])),
        TypedColumn::new("a", V::Double(vec![1.0])),
    ];
    let e = write_columns_file(&p, &dup, &meta, &opts).unwrap_err();
    assert!(matches!(e, IoError::Schema { .. }), "{e}");
    assert!(e.to_string().contains('a'), "{e}");
    let ragged = [
        TypedColumn::new("a", V::Int64(vec![1, 2])),
        TypedColumn::new("b", V::Utf8(vec!["x".into()])),
    ];
    let e = write_columns_file(&p, &ragged, &meta, &opts).unwrap_err();
    assert!(matches!(e, IoError::Usage { .. }), "{e}");
    assert!(e.to_string().contains("`b`"), "{e}");
    let zero = ParquetOptions {
        row_group_rows: 0,
        ..ParquetOptions::default()
    };
    let one = [TypedColumn::new("a", V::Int64(vec![1]))];
    assert!(matches!(
        write_columns_file(&p, &one, &meta, &zero).unwrap_err(),
        IoError::Usage { .. }
    ));
    assert_eq!(
        std::fs::read_dir(&dir.0).unwrap().count(),
        0,
        "no file and no temporary left"
    );
}
