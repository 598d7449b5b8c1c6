//! Helpers shared by the cli test binaries (each binary uses a part of them).
#![allow(dead_code)]

use std::collections::BTreeMap;
use std::path::Path;

/// What [`assert_parquet_matches_csv`] read besides the cells.
pub struct ParquetFacts {
    /// The footer's key-value metadata.
    pub metadata: BTreeMap<String, String>,
    /// Per column its name and the type of its first row's field (`Str`, `Double`, `Long`,
    /// `ULong`, `Bool`).
    pub types: Vec<(String, String)>,
}

/// Asserts that the Parquet file `parquet` holds the table of the CSV file `csv`: the same
/// column names in order, as many rows, and every cell equal (text as text, integers and
/// booleans as their decimal text, doubles bit for bit, NaN as NaN).
pub fn assert_parquet_matches_csv(parquet: &Path, csv: &Path) -> ParquetFacts {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use parquet::record::Field;
    let mut reader = csv::Reader::from_path(csv).unwrap();
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    let records: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
    let pq = SerializedFileReader::new(std::fs::File::open(parquet).unwrap()).unwrap();
    let fmd = pq.metadata().file_metadata();
    let names: Vec<&str> = fmd
        .schema_descr()
        .columns()
        .iter()
        .map(|c| c.name())
        .collect();
    assert_eq!(names, header, "the columns of {}, in order", csv.display());
    let metadata = fmd
        .key_value_metadata()
        .map(|kv| {
            kv.iter()
                .filter_map(|e| Some((e.key.clone(), e.value.clone()?)))
                .collect()
        })
        .unwrap_or_default();
    let rows: Vec<parquet::record::Row> =
        pq.get_row_iter(None).unwrap().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), records.len());
    assert!(!rows.is_empty(), "{}: no rows", parquet.display());
    for (i, (row, rec)) in rows.iter().zip(&records).enumerate() {
        for (j, (name, field)) in row.get_column_iter().enumerate() {
            let text = &rec[j];
            let same = match field {
                Field::Long(v) => text == v.to_string(),
                Field::ULong(v) => text == v.to_string(),
                Field::Bool(v) => text == v.to_string(),
                Field::Str(v) => text == v.as_str(),
                Field::Double(v) => {
                    let t: f64 = text.parse().unwrap();
                    t.to_bits() == v.to_bits() || (t.is_nan() && v.is_nan())
                }
                other => panic!("{name}: unexpected type {other:?}"),
            };
            assert!(same, "row {i}, {name}: parquet {field:?}, csv {text:?}");
        }
    }
    let types = rows[0]
        .get_column_iter()
        .map(|(name, f)| {
            let t = format!("{f:?}");
            (
                name.clone(),
                t.split('(').next().unwrap_or_default().to_string(),
            )
        })
        .collect();
    ParquetFacts { metadata, types }
}
