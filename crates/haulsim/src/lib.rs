//! haulsim: from a road to a truck-frame fatigue life, as a typed library pipeline.
//!
//! The chain of Li & Wang (2014) as `docs/model.md` states it:
//!
//! ```text
//! Scenario (validated TOML) -> Pipeline (truck model + road, each built once)
//!    -> road_stage  -> RoadReport     (statistics, PSD/coherence check)
//!    -> simulate    -> SimReport      (channel statistics, lift-off, contact)
//!    -> psd         -> PsdResult      (random road alone vs long-waved road)
//!    -> run         -> RunResult      (all of them, damage per location on the fly)
//!    -> study       -> StudyResult    (any grid of scenario keys x replicate seeds, statistics)
//! ```
//!
//! Stages do not write files. Time histories (loads, wheel inputs, road grid) stream in
//! column chunks into the caller's [`RecordSink`]s: [`CsvSink`] writes plain CSV,
//! [`LoadsPlot`] draws `loads.png`, [`StatisticsSink`], [`LifeAccumulator`] and
//! [`PsdAccumulator`] accumulate; a Parquet or RPC-III writer implements the same three
//! methods. Results are typed (`serde::Serialize` for the summaries); [`OutputDir`] commits
//! a command's files atomically; [`Error::exit_code`] maps errors to exit codes.
//!
//! Run a short scenario and print the weakest location's life:
//!
//! ```
//! use haulsim::{NoProgress, Pipeline, RunSinks, Scenario};
//! let scn = Scenario::from_toml("[road]\nlength = 60.0\n", "example")?;
//! let pipeline = Pipeline::new(scn)?;
//! let result = pipeline.run(RunSinks::default(), &NoProgress)?;
//! let weakest = result.damage.weakest().expect("the built-in table has locations");
//! println!(
//!     "weakest: {} ({}), life {:.3e} km over {:.0} m",
//!     weakest.location, weakest.region, weakest.life_km, result.damage.distance_m
//! );
//! assert!(weakest.life_km > 0.0);
//! assert_eq!(pipeline.road_generations(), 1);
//! # Ok::<(), haulsim::Error>(())
//! ```
//!
//! The physics and the generic algorithms live in their own crates, re-exported here:
//! [`road`] (ISO 8608 tracks, bosses, wheel inputs), [`vehicle`] (the 11-DOF truck and its
//! exact simulation), [`signal`] (Welch PSD, CSD, coherence) and [`fatigue`] (rainflow, S-N,
//! Miner). This crate adds the scenario file, the stress model, the stages, sinks and
//! figures.
//!
//! # Conventions
//! SI units everywhere (column names end in their unit: `t_s`, `FSA_N`, `accA_mps2`); loads
//! positive in compression, dynamic values about static equilibrium; PSDs one-sided
//! densities; coherence magnitude-squared. The full list is in `docs/conventions.md`.

#![warn(missing_docs)]

pub use fatigue;
pub use frame;
pub use haulsim_io;
pub use road;
pub use signal;
pub use vehicle;

pub mod bounded;
pub mod error;
mod figures;
pub mod frame_check;
pub mod frame_plot;
pub mod frame_stage;
mod input;
mod life;
mod loads;
mod modes_stage;
pub mod output;
mod pipeline;
pub mod plausibility;
pub(crate) mod plot;
pub mod progress;
pub mod provenance;
mod psd_stage;
pub mod rainflow_cmd;
pub mod report;
mod road_stage;
pub mod scenario;
mod sha256;
mod sim_stage;
pub mod sink;
pub mod stress;
mod study_stage;
pub mod study_stats;
mod table_sink;
mod wheels;

pub use error::{Error, ErrorKind, Result};
pub use figures::{
    LoadsPlot, PLOT_CHANNELS, life_png, life_svg, psd_png, psd_svg, road_png, road_svg, study_png,
    study_svg,
};
pub use life::{
    DamageResult, FatigueSettings, FatigueSummary, LifeAccumulator, LocationLife, RegionLife,
    WorstLocation, ranked,
};
pub use loads::{BEARING_NAMES, LOAD_COLUMNS, loads_schema, static_value};
pub use modes_stage::{ModesReport, OUTPUT_NAMES, OutputMatrices};
pub use output::{Manifest, OutputDir, write_file_atomic};
pub use pipeline::{OutputEstimate, Pipeline, RoadMemory, RunResult, RunSinks, WheelInput};
pub use progress::{NoProgress, Progress};
pub use provenance::{Provenance, Summary};
pub use psd_stage::{PSD_CHANNELS, PsdAccumulator, PsdResult, PsdSummary};
pub use road_stage::{
    CoherenceBand, ProfilePreview, RoadCheck, RoadReport, RoadStats, road_schema,
};
pub use scenario::{
    CombinationKind, ContactMode, FatigueParams, FileFormat, FrameParams, OutputParams,
    RoadProfileSpec, RunParams, Scenario, SnParams, StructureKind, StudyAxis, StudyParams,
    parse_set, replicate_seed,
};
pub use sha256::sha256_hex;
pub use sim_stage::{LiftOff, NamedStatics, NamedStats, SimReport, WheelContact};
pub use sink::{
    BackgroundSink, ChannelStats, Chunk, Column, CsvSink, NumberFormat, RecordSink, RowStats,
    Schema, SelectColumns, StatisticsSink,
};
pub use study_stage::{
    CaseSummary, HeightFit, PAPER_CORRELATIONS, PAPER_POINTS_H012, PEAK_CHANNELS, Shard, ShardInfo,
    StudyCase, StudyPlan, StudyResult, StudyRow, Trend, Verdict, axis_column, merge_shards,
    parse_rows, rows_csv, rows_header, run_jobs, write_shard, write_study,
};
pub use table_sink::{
    COLUMNS_KEY, TableFileSink, file_metadata, format_sink, io_error, read_table_file,
    write_table_file,
};
pub use wheels::{WheelTable, wheel_schema};
