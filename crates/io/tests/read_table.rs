//! `read_table` dispatch and the validation hooks: each error names file, column, row (and
//! line for CSV).

mod common;

use common::{TempDir, loads_like};
use haulsim_io::{
    Chunk, IoError, Metadata, Table, TimeAxis, Validation, WriteOptions, read_table,
    read_table_checked, write_table,
};

fn csv(dir: &TempDir, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn csv_validation_errors_name_file_column_row_and_line() {
    let d = TempDir::new("val");
    let v = Validation::time_history(&["F_N"]);
    // Missing column.
    let p = csv(&d, "a.csv", "t_s,G_N\n0,1\n0.1,2\n");
    match read_table_checked(&p, &v).unwrap_err() {
        IoError::MissingColumn { column, path, .. } => {
            assert_eq!(column, "F_N");
            assert_eq!(path, p);
        }
        e => panic!("{e}"),
    }
    // Duplicate names.
    let p = csv(&d, "b.csv", "t_s,F_N,F_N\n0,1,1\n0.1,2,2\n");
    let e = read_table_checked(&p, &v).unwrap_err();
    assert!(
        e.to_string().contains("`F_N` appears more than once"),
        "{e}"
    );
    assert!(e.to_string().contains("b.csv"));
    // Time going back (line 4 = data row 3).
    let p = csv(&d, "c.csv", "t_s,F_N\n0,1\n0.1,2\n0.05,3\n");
    match read_table_checked(&p, &v).unwrap_err() {
        IoError::TimeNotIncreasing { at, column, .. } => {
            assert_eq!((at.row, at.line), (3, Some(4)));
            assert_eq!(column, "t_s");
        }
        e => panic!("{e}"),
    }
    // Non-uniform step, after a blank line and a comment line (row 4 is line 7).
    let p = csv(
        &d,
        "d.csv",
        "t_s,F_N\n0,1\n0.1,2\n\n# note\n0.2,3\n0.31,4\n",
    );
    match read_table_checked(&p, &v).unwrap_err() {
        IoError::TimeNotUniform { at, step, mean, .. } => {
            assert_eq!((at.row, at.line), (4, Some(7)));
            assert!((step - 0.11).abs() < 1e-12 && (mean - 0.1).abs() < 1e-12);
        }
        e => panic!("{e}"),
    }
    // Decimal time stamps with rounding pass: 0.1 steps printed to 15 digits.
    let text: String = (0..1000)
        .map(|i| format!("{:.15},{i}\n", i as f64 * 0.1))
        .collect();
    let p = csv(&d, "e.csv", &format!("t_s,F_N\n{text}"));
    assert_eq!(read_table_checked(&p, &v).unwrap().rows(), 1000);
    // Too few rows.
    let p = csv(&d, "f.csv", "t_s,F_N\n0,1\n");
    assert!(matches!(
        read_table_checked(&p, &v).unwrap_err(),
        IoError::TooFewRows {
            rows: 1,
            min: 2,
            ..
        }
    ));
    // NaN and inf.
    let p = csv(&d, "g.csv", "t_s,F_N\n0,1\n0.1,NaN\n");
    let e = read_table(&p).unwrap_err();
    assert!(matches!(e, IoError::NonFinite { .. }), "{e}");
    assert_eq!(
        e.to_string(),
        format!(
            "{}: data row 2 (line 3), column `F_N`: NaN is not a finite number",
            p.display()
        )
    );
    let p = csv(&d, "h.csv", "t_s,F_N\n0,1\n0.1,-inf\n");
    assert!(matches!(
        read_table(&p).unwrap_err(),
        IoError::NonFinite { .. }
    ));
    // Unsupported extension.
    let e = read_table(&d.join("x.xlsx")).unwrap_err();
    assert!(matches!(e, IoError::UnsupportedFormat { .. }), "{e}");
}

#[test]
fn binary_formats_validate_with_row_numbers() {
    let d = TempDir::new("val-bin");
    let schema = haulsim_io::Schema::new(["t_s", "F_N"]).unwrap();
    let data =
        Chunk::from_columns(vec![vec![0.0, 0.1, 0.2, 0.4], vec![1.0, 2.0, 3.0, 4.0]]).unwrap();
    let t = Table::new(schema, Metadata::new(), data).unwrap();
    let p = d.join("t.parquet");
    write_table(&p, &t, &WriteOptions::default()).unwrap();
    match read_table_checked(&p, &Validation::time_history(&[])).unwrap_err() {
        IoError::TimeNotUniform { at, .. } => assert_eq!((at.row, at.line), (4, None)),
        e => panic!("{e}"),
    }
    let v = Validation {
        time: Some(TimeAxis {
            column: "t_s".into(),
            rel_tol: 2.0,
        }),
        ..Validation::default()
    };
    assert_eq!(read_table_checked(&p, &v).unwrap().rows(), 4);
}

/// One table written as CSV, Parquet and RPC-III reads back alike through `read_table`
/// (CSV and Parquet bit for bit; RPC-III within half a scale step).
#[test]
fn regress_same_table_three_formats() {
    let d = TempDir::new("val-3");
    let (schema, data) = loads_like(5000, 5, 21);
    let t = Table::new(schema, Metadata::new().with("k", "v"), data).unwrap();
    let v = Validation::time_history(&["c1_rad"]);
    for ext in ["csv", "parquet", "rsp"] {
        let p = d.join(&format!("t.{ext}"));
        write_table(&p, &t, &WriteOptions::default()).unwrap();
        let back = read_table_checked(&p, &v).unwrap();
        assert_eq!(back.schema, t.schema, "{ext}");
        for c in 0..t.schema.len() {
            let m = t.data.column(c).iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let tol = if ext == "rsp" && c > 0 {
                m / 32752.0 / 2.0 * (1.0 + 1e-10)
            } else {
                0.0
            };
            for (a, b) in back.data.column(c).iter().zip(t.data.column(c)) {
                assert!((a - b).abs() <= tol, "{ext} column {c}: {a} vs {b}");
            }
        }
    }
}

/// Readers dispatch on the content before the extension: a Parquet or RPC-III file under
/// another name (`.dat`, `.csv`) reads as what it is, bit for bit (Parquet) or equal to the
/// same file under its own name (RPC-III); a text file keeps the extension rule.
#[test]
fn regress_format_detected_by_content() {
    let d = TempDir::new("detect");
    let (schema, data) = loads_like(3000, 4, 5);
    let t = Table::new(schema, Metadata::new(), data).unwrap();
    for ext in ["parquet", "rsp"] {
        let p = d.join(&format!("t.{ext}"));
        write_table(&p, &t, &WriteOptions::default()).unwrap();
        let want = read_table(&p).unwrap();
        for other in ["dat", "csv"] {
            let q = d.join(&format!("{ext}-as.{other}"));
            std::fs::copy(&p, &q).unwrap();
            let got = read_table(&q).unwrap_or_else(|e| panic!("{ext} as .{other}: {e}"));
            assert_eq!(got.schema, want.schema, "{ext} as .{other}");
            for c in 0..t.schema.len() {
                assert_eq!(got.data.column(c), want.data.column(c), "{ext} as .{other}");
            }
        }
    }
    assert_eq!(
        haulsim_io::TableFormat::detect(&d.join("parquet-as.dat")).unwrap(),
        haulsim_io::TableFormat::Parquet
    );
    // A text file named .dat: no magic, and the extension names no format.
    let p = csv(&d, "x.dat", "t_s,F_N\n0,1\n0.1,2\n");
    assert!(matches!(
        read_table(&p).unwrap_err(),
        IoError::UnsupportedFormat { .. }
    ));
}
