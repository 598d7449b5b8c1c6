//! Tables of f64 channels, time histories and road surfaces, in the file formats durability
//! engineers exchange: Parquet, CSV, RPC-III (`.rsp`) and OpenCRG (`.crg`).
//!
//! The crate knows nothing of what the channels mean. A table is a [`Schema`] of named
//! channels (the unit after the last underscore: `t_s`, `FSA_N`), key-value [`Metadata`]
//! (provenance), and rows handed over in column-major [`Chunk`]s, so a history of any length
//! streams through bounded memory:
//!
//! ```text
//! producer ──Chunk──▶ TableSink ─┬─ CsvWriter      (.csv: shortest round-trip floats)
//!                                ├─ ParquetWriter  (.parquet: REQUIRED DOUBLE columns)
//!                                └─ Rpc3Writer     (.rsp: 16-bit channels + scale)
//! TableSource ──Chunk──▶ consumer   CsvReader / ParquetReader / Rpc3Reader
//! read_crg(.crg) ──▶ CrgGrid ──wheel_tracks──▶ x_m, left_m, right_m
//! ```
//!
//! ```
//! use haulsim_io::{Chunk, Metadata, Schema, TableSink, read_table, ParquetWriter, ParquetOptions};
//! let dir = std::env::temp_dir().join(format!("haulsim-io-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir)?;
//! let path = dir.join("loads.parquet");
//! let schema = Schema::new(["t_s", "FSA_N"])?;
//! let meta = Metadata::new().with("haulsim.scenario", r#"{"seed":1}"#);
//! let mut w = ParquetWriter::create(&path, schema, &meta, &ParquetOptions::default())?;
//! w.write_chunk(&Chunk::from_columns(vec![vec![0.0, 0.005, 0.01], vec![1.0, 2.0, 1.5]]).unwrap())?;
//! w.finish()?;
//! let t = read_table(&path)?;
//! assert_eq!(t.column("FSA_N"), Some(&[1.0, 2.0, 1.5][..]));
//! assert_eq!(t.metadata.get("haulsim.scenario"), Some(r#"{"seed":1}"#));
//! # std::fs::remove_dir_all(&dir)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod atomic;
pub mod csv;
pub mod error;
pub mod opencrg;
pub mod parquet;
pub mod read;
pub mod rpc3;
pub mod table;
pub mod units;

pub use atomic::{AtomicFile, Destination};
pub use csv::{CsvReader, CsvWriter, DEFAULT_CHUNK_ROWS};
pub use error::{IoError, Result, RowRef, SchemaError};
pub use opencrg::{CrgFormat, CrgGrid, ReferenceLine, WheelTracks, read_crg};
pub use parquet::{
    ColumnValues, Compression, ParquetOptions, ParquetReader, ParquetWriter, TypedColumn,
    read_parquet, write_columns, write_columns_file,
};
pub use read::{
    TableFormat, TimeAxis, Validation, Validator, WriteOptions, create_table_writer, open_table,
    read_table, read_table_checked, write_table,
};
pub use rpc3::{Rpc3Channel, Rpc3DataType, Rpc3Options, Rpc3Reader, Rpc3Writer, read_rpc3};
pub use table::{Chunk, Metadata, RowBuffer, Schema, Table, TableSink, TableSource, collect};
