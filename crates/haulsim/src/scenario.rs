//! The scenario: one TOML file describes a whole run.
//!
//! Parsing happens in two steps: the text is first read into a *raw* mirror of the file in
//! which every key is optional and unknown keys are rejected by the parser (the message
//! names the key, its line and column); the raw values are then merged over the defaults and
//! validated straight into the library crates' own types ([`RoadParams`] with
//! [`road::RoadClass`] and [`road::CoherenceModel`], [`VehicleParams`], [`vehicle::Hold`],
//! [`vehicle::HorizontalLoad`], [`fatigue::ResidueRule`], [`fatigue::MeanStressCorrection`],
//! [`fatigue::BelowKnee`]). Validation errors name the dotted key and, when the key is in
//! the file, its line; the libraries' own validation errors carry their key as data
//! ([`road::RoadError::key`], [`vehicle::VehicleError::InvalidParameter`],
//! [`fatigue::ParamError::key`]).
//!
//! The *resolved* scenario ([`Scenario::resolved_toml`], [`Scenario::resolved_json`]) has
//! every key with its value after defaults were filled in; parsing it gives the same
//! scenario again, and [`Scenario::content_hash`] is the SHA-256 of its TOML text: the
//! identity of a scenario, independent of the file it came from, its comments and its order.

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use fatigue::detail::{DetailClass, DetailLibrary};
use fatigue::{BelowKnee, MeanStressCorrection, ParamError, ResidueRule, SnCurve, StressMeasure};
use road::{
    BossParams, CoherenceModel, IsoPsd, ProfileInterpolation, RoadClass, RoadError, RoadParams,
};
use vehicle::{AxleParams, Hold, HorizontalLoad, VehicleError, VehicleParams};

/// The commented default scenario (`haulsim config` prints it).
pub const DEFAULT_SCENARIO_TOML: &str = include_str!("default.toml");

/// Where the embedded scenario comes from, for messages.
pub const EMBEDDED_ORIGIN: &str = "embedded default scenario";

// ---------------------------------------------------------------------------------------------
// Raw mirror of the file (also the form of the resolved scenario)

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    #[serde(skip_serializing_if = "Option::is_none")]
    road: Option<RawRoad>,
    #[serde(skip_serializing_if = "Option::is_none")]
    run: Option<RawRun>,
    #[serde(skip_serializing_if = "Option::is_none")]
    vehicle: Option<RawVehicle>,
    #[serde(skip_serializing_if = "Option::is_none")]
    fatigue: Option<RawFatigue>,
    #[serde(skip_serializing_if = "Option::is_none")]
    frame: Option<RawFrame>,
    #[serde(skip_serializing_if = "Option::is_none")]
    output: Option<RawOutput>,
    #[serde(skip_serializing_if = "Option::is_none")]
    study: Option<RawStudy>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawStudy {
    seeds: Option<i64>,
    axes: Option<toml::Table>,
    reference: Option<toml::Table>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawRoad {
    class: Option<String>,
    seed: Option<u64>,
    length: Option<f64>,
    spacing: Option<f64>,
    n_min: Option<f64>,
    n_max: Option<f64>,
    reference_wavenumber: Option<f64>,
    waviness: Option<f64>,
    psd_at_reference: Option<f64>,
    profile: Option<String>,
    profile_interpolation: Option<String>,
    superimpose_random: Option<bool>,
    coherence: Option<RawCoherence>,
    bosses: Option<RawBosses>,
    tire: Option<RawTire>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawCoherence {
    model: Option<String>,
    rho: Option<f64>,
    width: Option<f64>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawBosses {
    height: Option<f64>,
    ratio: Option<f64>,
    lift_length: Option<f64>,
    top_length: Option<f64>,
    gap: Option<f64>,
    section_length: Option<f64>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawTire {
    contact_length: Option<f64>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawRun {
    speed: Option<f64>,
    sample_rate: Option<f64>,
    max_samples: Option<f64>,
    hold: Option<String>,
    horizontal_load: Option<String>,
    contact: Option<String>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawVehicle {
    sprung_mass: Option<f64>,
    pitch_inertia: Option<f64>,
    roll_inertia: Option<f64>,
    cg_to_front_axle: Option<f64>,
    cg_to_balance_shaft: Option<f64>,
    tandem_spacing: Option<f64>,
    track: Option<f64>,
    spring_track: Option<f64>,
    balance_beam_inertia: Option<f64>,
    from_frame: Option<bool>,
    front_axle: Option<RawAxle>,
    middle_axle: Option<RawAxle>,
    rear_axle: Option<RawAxle>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawAxle {
    mass: Option<f64>,
    roll_inertia: Option<f64>,
    spring_stiffness: Option<f64>,
    spring_damping: Option<f64>,
    tire_stiffness: Option<f64>,
    tire_damping: Option<f64>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawFatigue {
    structure: Option<String>,
    locations: Option<String>,
    combination: Option<String>,
    residue: Option<String>,
    mean_stress: Option<String>,
    ultimate_strength: Option<f64>,
    yield_strength: Option<f64>,
    mean_stress_sensitivity: Option<f64>,
    hysteresis: Option<f64>,
    sn: Option<RawSn>,
    details: Option<BTreeMap<String, DetailClass>>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawFrame {
    file: Option<String>,
    torsion: Option<String>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawSn {
    reference_range: Option<f64>,
    reference_cycles: Option<f64>,
    slope: Option<f64>,
    knee_cycles: Option<f64>,
    slope_after_knee: Option<f64>,
    cutoff_cycles: Option<f64>,
    miner: Option<String>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawOutput {
    time_histories: Option<String>,
    channels: Option<Vec<String>>,
    road_files: Option<String>,
    parquet_bits: Option<i64>,
}

// ---------------------------------------------------------------------------------------------
// Names of the library enums: one table per enum, used to parse and to write back.

const HOLDS: [(&str, Hold); 2] = [("hermite", Hold::Hermite), ("foh", Hold::Foh)];
const HORIZONTAL: [(&str, HorizontalLoad); 2] = [
    ("total", HorizontalLoad::Total),
    ("dynamic", HorizontalLoad::Dynamic),
];
const CONTACTS: [(&str, ContactMode); 2] = [
    ("unilateral", ContactMode::Unilateral),
    ("linear", ContactMode::Linear),
];
const RESIDUES: [(&str, ResidueRule); 3] = [
    ("half", ResidueRule::HalfCycles),
    ("repeated", ResidueRule::Repeated),
    ("discard", ResidueRule::Discard),
];
const MEAN_STRESS: [&str; 6] = ["none", "goodman", "gerber", "soderberg", "swt", "fkm"];
const MINER: [&str; 4] = ["two-slope", "original", "elementary", "haibach"];
const FORMATS: [(&str, FileFormat); 4] = [
    ("csv", FileFormat::Csv),
    ("parquet", FileFormat::Parquet),
    ("rpc3", FileFormat::Rpc3),
    ("none", FileFormat::None),
];
const STRUCTURES: [(&str, StructureKind); 3] = [
    ("frame", StructureKind::Frame),
    ("rails", StructureKind::Rails),
    ("table", StructureKind::Table),
];
const COMBINATIONS: [(&str, CombinationKind); 4] = [
    ("abs-max-principal", CombinationKind::AbsMaxPrincipal),
    ("signed-von-mises", CombinationKind::SignedVonMises),
    ("normal", CombinationKind::Normal),
    ("critical-plane", CombinationKind::CriticalPlane),
];
const TORSIONS: [(&str, frame::Torsion); 2] = [
    ("vlasov", frame::Torsion::Vlasov),
    ("saint-venant", frame::Torsion::SaintVenant),
];
const INTERPOLATIONS: [(&str, ProfileInterpolation); 2] = [
    ("cubic-spline", ProfileInterpolation::CubicSpline),
    ("pchip", ProfileInterpolation::Pchip),
];

fn name_of<T: PartialEq + Copy>(table: &[(&'static str, T)], v: T) -> &'static str {
    table
        .iter()
        .find(|(_, t)| *t == v)
        .map(|(n, _)| *n)
        .unwrap_or("?")
}

/// The scenario name of a hold (`"hermite"`, `"foh"`).
pub fn hold_name(h: Hold) -> &'static str {
    name_of(&HOLDS, h)
}

/// The scenario name of a horizontal-load rule (`"total"`, `"dynamic"`).
pub fn horizontal_load_name(h: HorizontalLoad) -> &'static str {
    name_of(&HORIZONTAL, h)
}

/// The scenario name of a residue rule (`"half"`, `"repeated"`, `"discard"`).
pub fn residue_name(r: ResidueRule) -> &'static str {
    name_of(&RESIDUES, r)
}

/// The scenario name of a mean-stress correction (`"none"`, `"goodman"`, ...).
pub fn mean_stress_name(m: &MeanStressCorrection) -> &'static str {
    match m {
        MeanStressCorrection::None => "none",
        MeanStressCorrection::Goodman { .. } => "goodman",
        MeanStressCorrection::Gerber { .. } => "gerber",
        MeanStressCorrection::Soderberg { .. } => "soderberg",
        MeanStressCorrection::Swt => "swt",
        MeanStressCorrection::Fkm { .. } => "fkm",
    }
}

/// The scenario name of a Miner rule below the knee (`"two-slope"`, `"original"`, ...).
pub fn miner_name(b: &BelowKnee) -> &'static str {
    match b {
        BelowKnee::Slope(_) => "two-slope",
        BelowKnee::Original => "original",
        BelowKnee::Elementary => "elementary",
        BelowKnee::Haibach => "haibach",
    }
}

// ---------------------------------------------------------------------------------------------
// Validated types owned by this crate

/// Tire contact model: which simulator runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactMode {
    /// Tires that can only push: [`vehicle::ContactSimulator`], exact switched simulation
    /// (the default).
    Unilateral,
    /// The linear model of the paper, [`vehicle::Simulator`]: tires also pull (lift-off is
    /// reported, not modelled).
    Linear,
}

impl ContactMode {
    /// The scenario name (`"unilateral"`, `"linear"`).
    pub fn name(self) -> &'static str {
        name_of(&CONTACTS, self)
    }
}

/// `[fatigue] structure`: where the stress-influence coefficients come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StructureKind {
    /// The 3-D frame FE model (`[frame] file`, or the built-in 6x4 frame): inertia-relief
    /// unit-load cases, normal and shear coefficients, an S-N detail per member.
    Frame,
    /// The side-rail estimate (two free-free rails, [`crate::stress::builtin_table`]).
    Rails,
    /// An external location table (`[fatigue] locations`).
    Table,
}

impl StructureKind {
    /// The scenario name (`"frame"`, `"rails"`, `"table"`).
    pub fn name(self) -> &'static str {
        name_of(&STRUCTURES, self)
    }
}

/// `[fatigue] combination`: how the normal and shear stress of a recovery point become the
/// counted scalar (tables without shear columns count the normal stress whatever is chosen).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CombinationKind {
    /// Signed absolute maximum principal stress (the default).
    AbsMaxPrincipal,
    /// Von Mises stress with the sign of the abs-max principal.
    SignedVonMises,
    /// The normal stress only.
    Normal,
    /// Normal stress on planes every 10 degrees, the plane of largest damage.
    CriticalPlane,
}

impl CombinationKind {
    /// The scenario name (`"abs-max-principal"`, ...).
    pub fn name(self) -> &'static str {
        name_of(&COMBINATIONS, self)
    }

    /// The kernel's combination (`None` for the critical plane).
    pub fn scalar(self) -> Option<fatigue::multiaxial::Combination> {
        use fatigue::multiaxial::Combination as C;
        match self {
            CombinationKind::AbsMaxPrincipal => Some(C::AbsMaxPrincipal),
            CombinationKind::SignedVonMises => Some(C::SignedVonMises),
            CombinationKind::Normal => Some(C::Normal),
            CombinationKind::CriticalPlane => None,
        }
    }
}

/// The scenario name of a torsion theory (`"vlasov"`, `"saint-venant"`).
pub fn torsion_name(t: frame::Torsion) -> &'static str {
    name_of(&TORSIONS, t)
}

/// `[frame]`: the frame FE model used with `[fatigue] structure = "frame"` (and by
/// `[vehicle] from_frame`, `haulsim frame`).
#[derive(Debug, Clone, PartialEq)]
pub struct FrameParams {
    /// Frame file (TOML, `docs/frame.md`); `None` = the built-in 6x4 frame.
    pub file: Option<PathBuf>,
    /// Torsion theory: Vlasov (warping of open sections, the default) or St Venant.
    pub torsion: frame::Torsion,
}

impl Default for FrameParams {
    fn default() -> Self {
        FrameParams {
            file: None,
            torsion: frame::Torsion::Vlasov,
        }
    }
}

/// `[run]`: how the truck drives over the road.
#[derive(Debug, Clone, PartialEq)]
pub struct RunParams {
    /// Vehicle speed [m/s].
    pub speed: f64,
    /// Simulation sample rate [Hz].
    pub sample_rate: f64,
    /// Budget: the most samples a command may simulate, all passes together [-]; work over
    /// it is refused up front with the estimate ([`crate::plausibility::Budget`]).
    pub max_samples: f64,
    /// Input hold between samples.
    pub hold: Hold,
    /// Tire load used for the horizontal balance-shaft loads FCH, FDH.
    pub horizontal_load: HorizontalLoad,
    /// Tire contact model.
    pub contact: ContactMode,
}

impl Default for RunParams {
    fn default() -> Self {
        RunParams {
            speed: 2.78,
            sample_rate: 200.0,
            max_samples: crate::plausibility::DEFAULT_MAX_SAMPLES,
            hold: Hold::Hermite,
            horizontal_load: HorizontalLoad::Total,
            contact: ContactMode::Unilateral,
        }
    }
}

/// `[fatigue.sn]`: the S-N curve, in stress ranges.
#[derive(Debug, Clone, PartialEq)]
pub struct SnParams {
    /// Stress range at `reference_cycles` [Pa].
    pub reference_range: f64,
    /// Cycles at the reference range [-].
    pub reference_cycles: f64,
    /// Slope m1 above the knee [-].
    pub slope: f64,
    /// Cycles at the knee (constant-amplitude fatigue limit) [-].
    pub knee_cycles: f64,
    /// Slope m2 between the knee and the cut-off (`two-slope`) [-].
    pub slope_after_knee: f64,
    /// Cycles at the cut-off limit, below which ranges do no damage (`two-slope` only);
    /// 0 = none [-].
    pub cutoff_cycles: f64,
    /// Damage rule below the knee (`two-slope` is [`BelowKnee::Slope`] of
    /// `slope_after_knee`).
    pub below_knee: BelowKnee,
}

impl Default for SnParams {
    /// EN 1993-1-9 detail category 90 without its cut-off limit (slope 5 continues below the
    /// knee, which equals Miner-Haibach 2 m1 - 1 for m1 = 3).
    fn default() -> Self {
        SnParams {
            reference_range: 90.0e6,
            reference_cycles: 2.0e6,
            slope: 3.0,
            knee_cycles: 5.0e6,
            slope_after_knee: 5.0,
            cutoff_cycles: 0.0,
            below_knee: BelowKnee::Slope(5.0),
        }
    }
}

impl SnParams {
    /// The curve (stress ranges [Pa], lives in cycles); errors name the `fatigue.sn.*` key.
    pub fn curve(&self) -> std::result::Result<SnCurve, ParamError> {
        let curve = SnCurve::from_reference_point(
            StressMeasure::Range,
            self.reference_range,
            self.reference_cycles,
            self.slope,
            self.knee_cycles,
            self.below_knee,
        )
        .map_err(fatigue_key)?;
        if matches!(self.below_knee, BelowKnee::Slope(_)) && self.cutoff_cycles > 0.0 {
            // Cut-off range where the slope-m2 branch reaches the cut-off life.
            let cutoff = curve.knee_stress
                * (self.knee_cycles / self.cutoff_cycles).powf(1.0 / self.slope_after_knee);
            return curve.with_cutoff(cutoff).map_err(fatigue_key);
        }
        Ok(curve)
    }

    /// The curve in words and numbers, e.g. "range 90 MPa at 2e6 cycles, slope 3 to the
    /// knee at 5e6 cycles, then slope 5, no cut-off".
    pub fn describe(&self) -> String {
        let below = match self.below_knee {
            BelowKnee::Slope(m2) => {
                let cut = if self.cutoff_cycles > 0.0 {
                    format!("cut-off at {:e} cycles", self.cutoff_cycles)
                } else {
                    "no cut-off".to_string()
                };
                format!("then slope {m2}, {cut}")
            }
            BelowKnee::Original => "no damage below the knee (Miner original)".to_string(),
            BelowKnee::Elementary => {
                format!(
                    "slope {} continued below the knee (Miner elementary)",
                    self.slope
                )
            }
            BelowKnee::Haibach => format!(
                "slope {} below the knee (Miner-Haibach 2 m1 - 1)",
                2.0 * self.slope - 1.0
            ),
        };
        format!(
            "stress range {} MPa at {:e} cycles, slope {} to the knee at {:e} cycles, {below}",
            self.reference_range / 1e6,
            self.reference_cycles,
            self.slope,
            self.knee_cycles
        )
    }
}

/// Maps a fatigue-crate parameter key (`sn.slope`) to the scenario key
/// (`fatigue.sn.slope`).
fn fatigue_key(mut e: ParamError) -> ParamError {
    let key = match e.key.as_str() {
        "sn.reference_stress" | "sn.knee_stress" => "fatigue.sn.reference_range".to_string(),
        "sn.below_knee.slope" => "fatigue.sn.slope_after_knee".to_string(),
        "sn.cutoff" => "fatigue.sn.cutoff_cycles".to_string(),
        "mean_stress.ultimate_strength" => "fatigue.ultimate_strength".to_string(),
        "mean_stress.yield_strength" => "fatigue.yield_strength".to_string(),
        "mean_stress.sensitivity" => "fatigue.mean_stress_sensitivity".to_string(),
        k if k.starts_with("fatigue.") => k.to_string(),
        k => format!("fatigue.{k}"),
    };
    e.key = key;
    e
}

/// `[fatigue]`: the fatigue chain.
#[derive(Debug, Clone, PartialEq)]
pub struct FatigueParams {
    /// Where the stress coefficients come from.
    pub structure: StructureKind,
    /// Location table CSV (`structure = "table"`).
    pub locations: Option<PathBuf>,
    /// How normal and shear stress become the counted scalar.
    pub combination: CombinationKind,
    /// S-N detail classes: the defaults with `[fatigue.details.<name>]` added or replaced.
    pub details: DetailLibrary,
    /// The `[fatigue.details]` entries as given (written back by the resolved scenario).
    pub detail_overrides: BTreeMap<String, DetailClass>,
    /// Rainflow residue rule.
    pub residue: ResidueRule,
    /// Mean-stress correction, with the strength it uses.
    pub mean_stress: MeanStressCorrection,
    /// Ultimate tensile strength Rm [Pa] (the scenario key; used by Goodman, Gerber, FKM).
    pub ultimate_strength: f64,
    /// Yield strength Re [Pa] (the scenario key; used by Soderberg).
    pub yield_strength: f64,
    /// FKM mean-stress sensitivity M as given [-]; 0 = derived from Rm.
    pub mean_stress_sensitivity: f64,
    /// Rainflow hysteresis gate: reversals smaller than this stress range are dropped [Pa].
    pub hysteresis: f64,
    /// The S-N curve.
    pub sn: SnParams,
}

impl Default for FatigueParams {
    fn default() -> Self {
        FatigueParams {
            structure: StructureKind::Rails,
            locations: None,
            combination: CombinationKind::AbsMaxPrincipal,
            details: DetailLibrary::defaults(),
            detail_overrides: BTreeMap::new(),
            residue: ResidueRule::HalfCycles,
            mean_stress: MeanStressCorrection::None,
            ultimate_strength: 510.0e6,
            yield_strength: 355.0e6,
            mean_stress_sensitivity: 0.0,
            hysteresis: 1.0e5,
            sn: SnParams::default(),
        }
    }
}

/// A file format for time histories and road files (`[output]`), mapped to its writer by
/// the front end that builds the sinks ([`crate::CsvSink`], [`crate::TableFileSink`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum FileFormat {
    /// Plain CSV, header on line 1 ([`crate::CsvSink`]).
    Csv,
    /// Apache Parquet: one DOUBLE column per channel, provenance in the footer's key-value
    /// metadata, written in row groups while streaming (`haulsim_io::ParquetWriter`).
    Parquet,
    /// RPC-III (MTS `.rsp`): 16-bit channels with a scale factor each, every sample within
    /// half a scale step of its value (`haulsim_io::Rpc3Writer`; docs/io.md). A road grid
    /// is a function of distance, not of time, so with `road_files = "rpc3"` the wheel
    /// inputs are `.rsp` and the road grid is written as Parquet.
    Rpc3,
    /// Not written.
    None,
}

impl FileFormat {
    /// The scenario name (`"csv"`, `"parquet"`, `"rpc3"`, `"none"`).
    pub fn name(self) -> &'static str {
        name_of(&FORMATS, self)
    }

    /// The format of a scenario name (case-insensitive), `None` when unknown.
    pub fn from_name(name: &str) -> Option<FileFormat> {
        FORMATS
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(name.trim()))
            .map(|(_, f)| *f)
    }

    /// The scenario names of all formats.
    pub fn names() -> Vec<&'static str> {
        FORMATS.iter().map(|(n, _)| *n).collect()
    }

    /// File extension of the format, `None` for [`FileFormat::None`].
    pub fn extension(self) -> Option<&'static str> {
        match self {
            FileFormat::Csv => Some("csv"),
            FileFormat::Parquet => Some("parquet"),
            FileFormat::Rpc3 => Some("rsp"),
            FileFormat::None => None,
        }
    }

    /// Expected bytes per value of a time history in this format: CSV about 21 (shortest
    /// round-trip decimals of simulated loads), Parquet 8 (DOUBLE; compression of
    /// simulated noise-like signals saves little), RPC-III 2 (16-bit integers), none 0.
    pub fn bytes_per_value(self) -> u64 {
        match self {
            FileFormat::Csv => 21,
            FileFormat::Parquet => 8,
            FileFormat::Rpc3 => 2,
            FileFormat::None => 0,
        }
    }
}

/// `[output]`: which files a run writes.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputParams {
    /// Format of the loads time history (`loads.csv`).
    pub time_histories: FileFormat,
    /// Channels of the loads time history, in order; `t_s` is always first (the full list
    /// of [`crate::LOAD_COLUMNS`] by default).
    pub channels: Vec<String>,
    /// Format of the road grid and the wheel inputs (`road.csv`, `wheel_inputs.csv`).
    pub road_files: FileFormat,
    /// Fraction bits kept of each value in the Parquet time histories [-]: 52 (the
    /// default) stores every f64 exactly; fewer round each value to nearest (relative
    /// error at most 2^-(bits+1)) and write the `BYTE_STREAM_SPLIT` encoding, so that the
    /// zeroed low bytes compress away. 27 bits (3.7e-9) is as precise as a CSV with 9
    /// significant digits (5e-9).
    pub parquet_bits: u32,
}

/// Fraction bits of an f64: `[output] parquet_bits` at this value stores values exactly.
pub const EXACT_PARQUET_BITS: u32 = 52;

impl Default for OutputParams {
    fn default() -> Self {
        OutputParams {
            time_histories: FileFormat::Csv,
            channels: crate::LOAD_COLUMNS.iter().map(|s| s.to_string()).collect(),
            road_files: FileFormat::Csv,
            parquet_bits: EXACT_PARQUET_BITS,
        }
    }
}

impl OutputParams {
    /// The Parquet options of the time histories: Snappy, PLAIN and exact by default;
    /// rounded to `parquet_bits` with `BYTE_STREAM_SPLIT` when fewer than 52.
    pub fn parquet_options(&self) -> haulsim_io::ParquetOptions {
        let d = haulsim_io::ParquetOptions::default();
        if self.parquet_bits >= EXACT_PARQUET_BITS {
            return d;
        }
        haulsim_io::ParquetOptions {
            byte_stream_split: true,
            significant_bits: Some(self.parquet_bits),
            ..d
        }
    }

    /// The format of the road grid: that of `road_files`, except that RPC-III (a format of
    /// time histories) writes the grid, a function of distance, as Parquet.
    pub fn grid_format(&self) -> FileFormat {
        match self.road_files {
            FileFormat::Rpc3 => FileFormat::Parquet,
            f => f,
        }
    }

    /// The loads channels of a list as `[output] channels` (or `--channels`) gives it:
    /// `t_s` first (added when absent), each name a column of [`crate::LOAD_COLUMNS`], no
    /// repeats. The error says what is wrong.
    pub fn channel_list<S: AsRef<str>>(list: &[S]) -> std::result::Result<Vec<String>, String> {
        let mut out = vec!["t_s".to_string()];
        for c in list {
            let c = c.as_ref().trim().to_string();
            if !crate::LOAD_COLUMNS.contains(&c.as_str()) {
                return Err(format!(
                    "unknown channel \"{c}\", expected columns of the loads: {}",
                    crate::LOAD_COLUMNS.join(", ")
                ));
            }
            if out.contains(&c) {
                if c == "t_s" {
                    continue;
                }
                return Err(format!("channel \"{c}\" repeated"));
            }
            out.push(c);
        }
        Ok(out)
    }
}

/// `[road] profile`: a measured road profile to drive instead of the synthesized road.
#[derive(Debug, Clone, PartialEq)]
pub struct RoadProfileSpec {
    /// CSV file with the columns `x_m, left_m, right_m` (docs/roads.md), as given in the
    /// scenario (relative paths are relative to the working directory).
    pub path: PathBuf,
    /// Interpolation between the samples (`road.profile_interpolation`).
    pub interpolation: ProfileInterpolation,
    /// Add the random ISO 8608 roughness of `[road]` to the profile
    /// (`road.superimpose_random`).
    pub superimpose_random: bool,
}

#[derive(Debug, Clone)]
struct Source {
    origin: String,
    text: String,
}

/// A validated scenario.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// `[road]`: the synthesized road, or what is added to a profile (bosses, contact
    /// length, the random roughness when superposed) and the spacing of the road grid.
    pub road: RoadParams,
    /// `[road] profile`: the measured profile driven instead of the random road, if any.
    pub road_profile: Option<RoadProfileSpec>,
    /// The ISO 8608 class named by `road.class` (the PSD level itself is
    /// `road.psd.gd_n0`, which `road.psd_at_reference` overrides).
    pub road_class: RoadClass,
    /// `[vehicle]`.
    pub vehicle: VehicleParams,
    /// `[run]`.
    pub run: RunParams,
    /// `[fatigue]`.
    pub fatigue: FatigueParams,
    /// `[frame]`.
    pub frame: FrameParams,
    /// `[vehicle] from_frame`: the sprung mass, CG and pitch and roll inertia were taken
    /// from the frame model.
    pub vehicle_from_frame: bool,
    /// `[output]`.
    pub output: OutputParams,
    /// `[study]`: the grid of the `study` command.
    pub study: StudyParams,
    source: Source,
}

impl Default for Scenario {
    /// The embedded default scenario (the paper's long-waved road sample 1, 3 km).
    fn default() -> Scenario {
        Scenario::embedded_default()
    }
}

impl Scenario {
    /// The embedded default scenario.
    pub fn embedded_default() -> Scenario {
        // The embedded text is checked by a test to parse into the defaults, so this cannot
        // fail at run time; fall back to the plain defaults all the same rather than panic.
        Scenario::from_toml(DEFAULT_SCENARIO_TOML, EMBEDDED_ORIGIN).unwrap_or_else(|_| Scenario {
            road: RoadParams::default(),
            road_profile: None,
            road_class: RoadClass::B,
            vehicle: VehicleParams::default(),
            run: RunParams::default(),
            fatigue: FatigueParams::default(),
            frame: FrameParams::default(),
            vehicle_from_frame: false,
            output: OutputParams::default(),
            study: StudyParams::default(),
            source: Source {
                origin: EMBEDDED_ORIGIN.to_string(),
                text: DEFAULT_SCENARIO_TOML.to_string(),
            },
        })
    }

    /// Reads and validates a scenario file. A file that does not exist, is a directory or
    /// is not UTF-8 is an input error naming it.
    pub fn from_file(path: &std::path::Path) -> Result<Scenario> {
        let text = crate::input::read_text(
            path,
            crate::bounded::MAX_CONFIG_BYTES,
            "a scenario file",
            "",
        )?;
        Scenario::from_toml(&text, &path.display().to_string())
    }

    /// Parses and validates scenario text; `origin` names it in messages.
    pub fn from_toml(text: &str, origin: &str) -> Result<Scenario> {
        let syntax = |e: toml::de::Error| {
            let (line, column) = e
                .span()
                .map(|s| line_col(text, s.start))
                .map_or((None, None), |(l, c)| (Some(l), Some(c)));
            Error::ConfigSyntax {
                origin: origin.to_string(),
                line,
                column,
                message: e.message().trim_end().to_string(),
            }
        };
        let raw: RawScenario = toml::from_str(text).map_err(syntax)?;
        // The range checks read the text as a TOML table; a text that the typed parse takes but
        // a table cannot hold (an integer beyond i64, read into an f64 field) would escape
        // them, so it is refused here (a fuzz finding: such a section length looped).
        text.parse::<toml::Table>().map_err(syntax)?;
        let source = Source {
            origin: origin.to_string(),
            text: text.to_string(),
        };
        let ctx = Ctx { source: &source };
        // Every number against its valid range first, so that no value derived from a bad
        // one takes the blame (docs/reliability.md).
        crate::plausibility::check_toml_text(text).map_err(|v| ctx.err(&v.key, v.message))?;
        let raw_vehicle = raw.vehicle.unwrap_or_default();
        let vehicle_from_frame = raw_vehicle.from_frame.unwrap_or(false);
        let mut vehicle = build_vehicle(raw_vehicle);
        let raw_road = raw.road.unwrap_or_default();
        let road_profile = build_profile(&raw_road, &ctx)?;
        let (road, road_class) = build_road(raw_road, &vehicle, &ctx)?;
        let run = build_run(raw.run.unwrap_or_default(), &ctx)?;
        let fatigue = build_fatigue(raw.fatigue.unwrap_or_default(), &ctx)?;
        let frame = build_frame(raw.frame.unwrap_or_default(), &ctx)?;
        if vehicle_from_frame {
            // The four rigid-body values of the frame model; the wheelbase a + b stays.
            let f = crate::frame_stage::FrameSource::of(frame.file.as_deref())?;
            let p = f.mass_properties()?;
            let base = vehicle.cg_to_front_axle + vehicle.cg_to_balance_shaft;
            vehicle.sprung_mass = p.mass;
            vehicle.cg_to_front_axle = p.cg[0];
            vehicle.cg_to_balance_shaft = base - p.cg[0];
            vehicle.pitch_inertia = p.pitch_inertia();
            vehicle.roll_inertia = p.roll_inertia();
            crate::plausibility::check_vehicle(&vehicle).map_err(|v| {
                ctx.err(
                    "vehicle.from_frame",
                    format!("the frame {}'s mass properties: {}", f.origin, v.message),
                )
            })?;
        }
        let output = build_output(raw.output.unwrap_or_default(), &ctx)?;
        let study = build_study(raw.study.unwrap_or_default(), &ctx)?;
        let scn = Scenario {
            road,
            road_profile,
            road_class,
            vehicle,
            run,
            fatigue,
            frame,
            vehicle_from_frame,
            output,
            study,
            source,
        };
        scn.road.validate().map_err(|e| scn.road_error(e))?;
        scn.vehicle.validate().map_err(|e| scn.vehicle_error(e))?;
        crate::plausibility::check_scenario(&scn).map_err(|v| scn.violation_error(v))?;
        Ok(scn)
    }

    /// Where the scenario came from (a file path or [`EMBEDDED_ORIGIN`]); kept for
    /// messages and `summary.json`, never written into data files.
    pub fn origin(&self) -> &str {
        &self.source.origin
    }

    /// The scenario text as given.
    pub fn text(&self) -> &str {
        &self.source.text
    }

    /// The road seed [-].
    pub fn seed(&self) -> u64 {
        self.road.seed
    }

    /// A configuration error for `key`, located in the scenario text.
    pub fn config_error(&self, key: &str, message: impl Into<String>) -> Error {
        Ctx {
            source: &self.source,
        }
        .err(key, message)
    }

    /// A road-crate error: validation errors name their key (with its line here), others
    /// are internal.
    pub fn road_error(&self, e: RoadError) -> Error {
        match e.key() {
            Some(key) => {
                let message = match &e {
                    RoadError::Invalid { message, .. } => message.clone(),
                    other => other.to_string(),
                };
                let mut err = self.config_error(key, message);
                if let Error::Config { source, .. } = &mut err {
                    *source = Some(Box::new(e));
                }
                err
            }
            None => Error::internal_from("road", e),
        }
    }

    /// A vehicle-crate error: parameter errors name their key, others are internal.
    pub fn vehicle_error(&self, e: VehicleError) -> Error {
        match &e {
            VehicleError::InvalidParameter {
                key,
                value,
                expected,
            } => {
                let mut err = self.config_error(key, format!("expected {expected}, got {value}"));
                if let Error::Config { source, .. } = &mut err {
                    *source = Some(Box::new(e.clone()));
                }
                err
            }
            _ => Error::internal_from("vehicle", e),
        }
    }

    /// A fatigue-crate parameter error, naming its scenario key.
    pub fn fatigue_error(&self, e: ParamError) -> Error {
        let e = fatigue_key(e);
        let mut err = self.config_error(&e.key, format!("expected {}", e.expected));
        if let Error::Config { source, .. } = &mut err {
            *source = Some(Box::new(e));
        }
        err
    }

    /// The resolved scenario as TOML: every key, defaults filled in. Parsing it gives this
    /// scenario again.
    pub fn resolved_toml(&self) -> String {
        let header =
            "# haulsim resolved scenario: every key with its value after defaults were filled in\n";
        match toml::to_string(&self.to_raw()) {
            Ok(t) => format!("{header}{t}"),
            Err(e) => format!("{header}# cannot serialize: {e}\n"),
        }
    }

    /// The resolved scenario as JSON (the same keys and values as [`Scenario::resolved_toml`]).
    pub fn resolved_json(&self) -> serde_json::Value {
        serde_json::to_value(self.to_raw()).unwrap_or_default()
    }

    /// SHA-256 of [`Scenario::resolved_toml`] (64 hex digits): two scenarios with the same
    /// values have the same hash, whatever file, comments or key order they came from.
    pub fn content_hash(&self) -> String {
        crate::sha256::sha256_hex(self.resolved_toml().as_bytes())
    }

    /// A short identification for figure captions: `scenario <first 12 hex digits of the
    /// hash>, seed <seed>` (no path: the same scenario gives the same figure anywhere).
    pub fn id(&self) -> String {
        format!(
            "scenario {}, seed {}",
            &self.content_hash()[..12],
            self.road.seed
        )
    }

    fn to_raw(&self) -> RawScenario {
        let r = &self.road;
        let (model, rho, width) = match r.coherence {
            CoherenceModel::Exponential { rho, width }
            | CoherenceModel::PaperEq4 { rho, width } => (r.coherence.name(), rho, width),
            CoherenceModel::Isotropic { width } => (r.coherence.name(), 1.5, width),
            _ => (r.coherence.name(), 1.5, self.vehicle.track),
        };
        let b = &r.bosses;
        let v = &self.vehicle;
        let axle = |a: &AxleParams| {
            Some(RawAxle {
                mass: Some(a.mass),
                roll_inertia: Some(a.roll_inertia),
                spring_stiffness: Some(a.spring_stiffness),
                spring_damping: Some(a.spring_damping),
                tire_stiffness: Some(a.tire_stiffness),
                tire_damping: Some(a.tire_damping),
            })
        };
        let f = &self.fatigue;
        let s = &f.sn;
        RawScenario {
            road: Some(RawRoad {
                class: Some(self.road_class.to_string()),
                seed: Some(r.seed),
                length: Some(r.length),
                spacing: Some(r.spacing),
                n_min: Some(r.psd.n_min),
                n_max: Some(r.psd.n_max),
                reference_wavenumber: Some(r.psd.n0),
                waviness: Some(r.psd.waviness),
                psd_at_reference: Some(r.psd.gd_n0),
                profile: Some(
                    self.road_profile
                        .as_ref()
                        .map(|p| p.path.display().to_string())
                        .unwrap_or_default(),
                ),
                profile_interpolation: Some(
                    name_of(
                        &INTERPOLATIONS,
                        self.road_profile
                            .as_ref()
                            .map_or(ProfileInterpolation::default(), |p| p.interpolation),
                    )
                    .to_string(),
                ),
                superimpose_random: Some(
                    self.road_profile
                        .as_ref()
                        .is_some_and(|p| p.superimpose_random),
                ),
                coherence: Some(RawCoherence {
                    model: Some(model.to_string()),
                    rho: Some(rho),
                    width: Some(width),
                }),
                bosses: Some(RawBosses {
                    height: Some(b.height),
                    ratio: Some(b.ratio),
                    lift_length: Some(b.lift_length),
                    top_length: Some(b.top_length),
                    gap: Some(b.gap),
                    section_length: Some(b.section_length),
                }),
                tire: Some(RawTire {
                    contact_length: Some(r.contact_length),
                }),
            }),
            run: Some(RawRun {
                speed: Some(self.run.speed),
                sample_rate: Some(self.run.sample_rate),
                max_samples: Some(self.run.max_samples),
                hold: Some(hold_name(self.run.hold).to_string()),
                horizontal_load: Some(horizontal_load_name(self.run.horizontal_load).to_string()),
                contact: Some(self.run.contact.name().to_string()),
            }),
            vehicle: Some(RawVehicle {
                sprung_mass: Some(v.sprung_mass),
                pitch_inertia: Some(v.pitch_inertia),
                roll_inertia: Some(v.roll_inertia),
                cg_to_front_axle: Some(v.cg_to_front_axle),
                cg_to_balance_shaft: Some(v.cg_to_balance_shaft),
                tandem_spacing: Some(v.tandem_spacing),
                track: Some(v.track),
                spring_track: Some(v.spring_track_or_track()),
                balance_beam_inertia: Some(v.balance_beam_inertia),
                from_frame: Some(self.vehicle_from_frame),
                front_axle: axle(&v.front_axle),
                middle_axle: axle(&v.middle_axle),
                rear_axle: axle(&v.rear_axle),
            }),
            fatigue: Some(RawFatigue {
                structure: Some(f.structure.name().to_string()),
                combination: Some(f.combination.name().to_string()),
                details: Some(f.detail_overrides.clone()),
                locations: Some(
                    f.locations
                        .as_ref()
                        .map(|p| p.display().to_string())
                        .unwrap_or_default(),
                ),
                residue: Some(residue_name(f.residue).to_string()),
                mean_stress: Some(mean_stress_name(&f.mean_stress).to_string()),
                ultimate_strength: Some(f.ultimate_strength),
                yield_strength: Some(f.yield_strength),
                mean_stress_sensitivity: Some(f.mean_stress_sensitivity),
                hysteresis: Some(f.hysteresis),
                sn: Some(RawSn {
                    reference_range: Some(s.reference_range),
                    reference_cycles: Some(s.reference_cycles),
                    slope: Some(s.slope),
                    knee_cycles: Some(s.knee_cycles),
                    slope_after_knee: Some(s.slope_after_knee),
                    cutoff_cycles: Some(s.cutoff_cycles),
                    miner: Some(miner_name(&s.below_knee).to_string()),
                }),
            }),
            frame: Some(RawFrame {
                file: Some(
                    self.frame
                        .file
                        .as_ref()
                        .map(|p| p.display().to_string())
                        .unwrap_or_default(),
                ),
                torsion: Some(torsion_name(self.frame.torsion).to_string()),
            }),
            output: Some(RawOutput {
                time_histories: Some(self.output.time_histories.name().to_string()),
                channels: Some(self.output.channels.clone()),
                road_files: Some(self.output.road_files.name().to_string()),
                parquet_bits: Some(i64::from(self.output.parquet_bits)),
            }),
            study: Some(RawStudy {
                seeds: Some(self.study.seeds as i64),
                axes: Some(
                    self.study
                        .axes
                        .iter()
                        .map(|a| (a.key.clone(), toml::Value::Array(a.values.clone())))
                        .collect(),
                ),
                reference: Some(self.study.reference.iter().cloned().collect()),
            }),
        }
    }

    /// The resolved scenario as a TOML table (every key; [`Scenario::resolved_toml`]).
    pub fn resolved_table(&self) -> toml::Table {
        toml::Table::try_from(self.to_raw()).unwrap_or_default()
    }

    /// Parses `text` like [`Scenario::from_toml`] after applying the command line's
    /// `--set key=value` overrides (`sets`, checked by [`parse_set`]) to it. Without
    /// overrides this is [`Scenario::from_toml`]; with them, messages name the origin
    /// "`origin` with --set ...".
    pub fn from_toml_with(
        text: &str,
        origin: &str,
        sets: &[(String, toml::Value)],
    ) -> Result<Scenario> {
        if sets.is_empty() {
            return Scenario::from_toml(text, origin);
        }
        let mut table: toml::Table = match text.parse() {
            Ok(t) => t,
            // The parser reports the syntax error with its line and column.
            Err(_) => return Scenario::from_toml(text, origin),
        };
        for (k, v) in sets {
            set_dotted(&mut table, k, v.clone());
        }
        let shown: Vec<String> = sets.iter().map(|(k, v)| format!("{k}={v}")).collect();
        let text = toml::to_string(&table)
            .map_err(|e| Error::internal(format!("cannot write the overridden scenario: {e}")))?;
        Scenario::from_toml(
            &text,
            &format!("{origin} with --set {}", shown.join(" --set ")),
        )
    }
}

// ---------------------------------------------------------------------------------------------
// `[study]` and `--set`: dotted scenario keys with values

/// `[study]`: the grid of the `study` command.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyParams {
    /// The axes, in order: every combination of their values is a case (the first axis
    /// varies slowest). The first axis groups the cases of the trend analysis, the second is
    /// its abscissa (the paper: boss height, then boss-length ratio).
    pub axes: Vec<StudyAxis>,
    /// Overrides of the reference case (the random road alone by default:
    /// `road.bosses.height = 0`); empty = no reference case.
    pub reference: Vec<(String, toml::Value)>,
    /// Replicates per case: seeds derived from the base seed ([`replicate_seed`]) [-].
    pub seeds: usize,
}

/// One axis of a study: a dotted scenario key and its values.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyAxis {
    /// Dotted scenario key (`road.bosses.height`).
    pub key: String,
    /// Its values, each of the key's type.
    pub values: Vec<toml::Value>,
}

/// The paper's boss heights [m].
pub const PAPER_HEIGHTS: [f64; 4] = [0.04, 0.08, 0.12, 0.15];
/// The paper's boss-length ratios [-].
pub const PAPER_RATIOS: [f64; 4] = [0.06, 0.12, 0.18, 0.24];
/// Most replicates per case [-].
pub const MAX_SEEDS: usize = 100_000;

impl Default for StudyParams {
    /// The paper's grid (4 heights x 4 ratios), the random road alone as reference, 10 seeds.
    fn default() -> StudyParams {
        let floats = |v: &[f64]| v.iter().map(|x| toml::Value::Float(*x)).collect();
        StudyParams {
            axes: vec![
                StudyAxis {
                    key: "road.bosses.height".into(),
                    values: floats(&PAPER_HEIGHTS),
                },
                StudyAxis {
                    key: "road.bosses.ratio".into(),
                    values: floats(&PAPER_RATIOS),
                },
            ],
            reference: vec![("road.bosses.height".into(), toml::Value::Float(0.0))],
            seeds: 10,
        }
    }
}

/// The seed of replicate `j` of a case whose scenario has `base` as its road seed: `base`
/// itself for replicate 0, otherwise 53 bits of SplitMix64 of `base` and `j` (so a study of
/// one seed is the plain run, and every seed fits TOML and JSON integers exactly).
pub fn replicate_seed(base: u64, j: usize) -> u64 {
    if j == 0 {
        return base;
    }
    splitmix64(base ^ (j as u64).wrapping_mul(0xD1B5_4A32_D192_ED03)) >> 11
}

/// SplitMix64 (Steele, Lea and Flood 2014): one step from `x`.
pub fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn plain_defaults_table() -> &'static toml::Table {
    static T: std::sync::OnceLock<toml::Table> = std::sync::OnceLock::new();
    T.get_or_init(|| {
        let mut t = Scenario {
            road: RoadParams::default(),
            road_profile: None,
            road_class: RoadClass::B,
            vehicle: VehicleParams::default(),
            run: RunParams::default(),
            fatigue: FatigueParams::default(),
            frame: FrameParams::default(),
            vehicle_from_frame: false,
            output: OutputParams::default(),
            study: StudyParams::default(),
            source: Source {
                origin: String::new(),
                text: String::new(),
            },
        }
        .resolved_table();
        // Of [study], only `seeds` is a plain key (axes and reference are tables of keys).
        if let Some(toml::Value::Table(st)) = t.get_mut("study") {
            st.remove("axes");
            st.remove("reference");
        }
        t
    })
}

/// The value of a dotted key in a TOML table (`None` when a part is missing).
pub fn get_dotted<'a>(table: &'a toml::Table, key: &str) -> Option<&'a toml::Value> {
    let mut parts = key.split('.');
    let first = parts.next()?;
    let mut v = table.get(first)?;
    for p in parts {
        v = v.as_table()?.get(p)?;
    }
    Some(v)
}

/// Sets a dotted key in a TOML table, creating the tables on the way.
pub fn set_dotted(table: &mut toml::Table, key: &str, value: toml::Value) {
    let parts: Vec<&str> = key.split('.').collect();
    let mut t = table;
    for p in &parts[..parts.len() - 1] {
        let entry = t
            .entry(p.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        if !entry.is_table() {
            *entry = toml::Value::Table(toml::Table::new());
        }
        t = match entry.as_table_mut() {
            Some(t) => t,
            None => return,
        };
    }
    t.insert(parts[parts.len() - 1].to_string(), value);
}

fn type_name(v: &toml::Value) -> &'static str {
    match v {
        toml::Value::String(_) => "a string",
        toml::Value::Integer(_) => "an integer",
        toml::Value::Float(_) => "a number",
        toml::Value::Boolean(_) => "true or false",
        toml::Value::Datetime(_) => "a date",
        toml::Value::Array(_) => "a list",
        toml::Value::Table(_) => "a table",
    }
}

/// Checks that `key` is a scenario key (every key of the resolved scenario except
/// `[study]`'s) and that `value` has its type; an integer is taken for a number. Returns the
/// value in the key's type, or the message of what is wrong.
pub fn check_scenario_value(
    key: &str,
    value: toml::Value,
) -> std::result::Result<toml::Value, String> {
    let defaults = plain_defaults_table();
    let Some(expected) = get_dotted(defaults, key).filter(|v| !v.is_table()) else {
        let mut near: Vec<String> = Vec::new();
        collect_keys("", defaults, &mut near);
        let last = key.rsplit('.').next().unwrap_or(key);
        let like: Vec<&String> = near
            .iter()
            .filter(|k| k.rsplit('.').next() == Some(last) || k.starts_with(key))
            .take(4)
            .collect();
        let hint = if like.is_empty() {
            "expected a dotted scenario key such as road.bosses.height (`haulsim config` lists them all)".to_string()
        } else {
            format!(
                "expected a dotted scenario key; did you mean {}?",
                like.iter()
                    .map(|k| k.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        };
        return Err(format!("unknown scenario key \"{key}\": {hint}"));
    };
    match (expected, value) {
        (toml::Value::Float(_), toml::Value::Integer(i)) => Ok(toml::Value::Float(i as f64)),
        (e, v) if std::mem::discriminant(e) == std::mem::discriminant(&v) => Ok(v),
        (e, v) => Err(format!(
            "expected {} (like the default {e}), got {} {v}",
            type_name(e),
            type_name(&v)
        )),
    }
}

fn collect_keys(prefix: &str, t: &toml::Table, out: &mut Vec<String>) {
    for (k, v) in t {
        let key = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            toml::Value::Table(inner) => collect_keys(&key, inner, out),
            _ => out.push(key),
        }
    }
}

/// Parses one `--set key=value`: the value as a TOML value (`0.12`, `"B"`, `true`,
/// `["FSA_N"]`), or a bare word as a string (`--set road.class=C`); the key must be a
/// scenario key and the value of its type. Errors name the option and the key (exit 2).
pub fn parse_set(arg: &str) -> Result<(String, toml::Value)> {
    let Some((k, v)) = arg.split_once('=') else {
        return Err(Error::option(
            "--set",
            format!("expected key=value (e.g. --set road.bosses.height=0.12), got \"{arg}\""),
        ));
    };
    let key = k.trim().to_string();
    let v = v.trim();
    let value = match format!("v = {v}").parse::<toml::Table>() {
        Ok(mut t) => t.remove("v").unwrap_or(toml::Value::String(v.to_string())),
        Err(_) => toml::Value::String(v.to_string()),
    };
    let value =
        check_scenario_value(&key, value).map_err(|m| Error::option(&format!("--set {key}"), m))?;
    Ok((key, value))
}

fn build_study(raw: RawStudy, ctx: &Ctx) -> Result<StudyParams> {
    let d = StudyParams::default();
    let seeds = match raw.seeds {
        None => d.seeds,
        Some(n) if n >= 1 && n as u64 <= MAX_SEEDS as u64 => n as usize,
        Some(n) => {
            return Err(ctx.err(
                "study.seeds",
                format!("expected a number of replicates 1..={MAX_SEEDS}, got {n}"),
            ));
        }
    };
    let axes = match raw.axes {
        None => d.axes,
        Some(t) => {
            if t.is_empty() {
                return Err(ctx.err(
                    "study.axes",
                    "expected at least one axis, e.g. { \"road.bosses.height\" = [0.04, 0.08] }",
                ));
            }
            let mut axes = Vec::new();
            for (key, v) in t {
                let at = format!("study.axes.{key}");
                let toml::Value::Array(values) = v else {
                    return Err(ctx.err(
                        "study.axes",
                        format!(
                            "axis \"{key}\": expected a list of values, got {}",
                            type_name(&v)
                        ),
                    ));
                };
                if values.is_empty() {
                    return Err(ctx.err(
                        "study.axes",
                        format!("axis \"{key}\" is empty: expected at least one value"),
                    ));
                }
                if key.starts_with("study.") || key == "study" {
                    return Err(ctx.err(
                        "study.axes",
                        format!("axis \"{key}\": a study cannot vary [study]"),
                    ));
                }
                let mut out = Vec::new();
                for (i, x) in values.into_iter().enumerate() {
                    let x = check_scenario_value(&key, x).map_err(|m| {
                        let mut e = ctx.err(
                            "study.axes",
                            format!("axis \"{key}\", value {}: {m}", i + 1),
                        );
                        if let Error::Config { key: k, .. } = &mut e {
                            *k = at.clone();
                        }
                        e
                    })?;
                    if out.contains(&x) {
                        return Err(
                            ctx.err("study.axes", format!("axis \"{key}\": value {x} repeated"))
                        );
                    }
                    out.push(x);
                }
                axes.push(StudyAxis { key, values: out });
            }
            axes
        }
    };
    let reference = match raw.reference {
        None => d.reference,
        Some(t) => {
            let mut out = Vec::new();
            for (key, v) in t {
                let v = check_scenario_value(&key, v)
                    .map_err(|m| ctx.err("study.reference", format!("\"{key}\": {m}")))?;
                out.push((key, v));
            }
            out
        }
    };
    Ok(StudyParams {
        axes,
        reference,
        seeds,
    })
}

/// 1-based line and column of a byte offset.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

struct Ctx<'a> {
    source: &'a Source,
}

impl Ctx<'_> {
    fn err(&self, key: &str, message: impl Into<String>) -> Error {
        Error::Config {
            origin: self.source.origin.clone(),
            key: key.to_string(),
            line: locate_key(&self.source.text, key),
            message: message.into(),
            source: None,
        }
    }

    fn positive(&self, key: &str, v: f64) -> Result<f64> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(self.err(key, format!("expected a finite number > 0, got {v}")))
        }
    }

    fn non_negative(&self, key: &str, v: f64) -> Result<f64> {
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            Err(self.err(key, format!("expected a finite number >= 0, got {v}")))
        }
    }

    fn choice<T: Copy>(&self, key: &str, v: &str, options: &[(&str, T)]) -> Result<T> {
        options
            .iter()
            .find(|(name, _)| name.eq_ignore_ascii_case(v.trim()))
            .map(|(_, t)| *t)
            .ok_or_else(|| {
                let names: Vec<String> = options.iter().map(|(n, _)| format!("\"{n}\"")).collect();
                self.err(
                    key,
                    format!(
                        "unknown value \"{v}\", expected one of {}",
                        names.join(", ")
                    ),
                )
            })
    }

    fn name<'n>(&self, key: &str, v: &str, options: &[&'n str]) -> Result<&'n str> {
        let table: Vec<(&str, &'n str)> = options.iter().map(|n| (*n, *n)).collect();
        self.choice(key, v, &table)
    }
}

/// 1-based line of a dotted key (`road.bosses.height`) in TOML text, found by tracking the
/// current table header. Handles `[a.b]` headers and `key = value` lines; keys written with
/// dotted or inline-table syntax are not located (the message then has no line).
pub fn locate_key(text: &str, dotted: &str) -> Option<usize> {
    let (table, key) = match dotted.rfind('.') {
        Some(i) => (&dotted[..i], &dotted[i + 1..]),
        None => ("", dotted),
    };
    let mut current = String::new();
    for (i, line) in text.lines().enumerate() {
        let l = line.trim();
        if l.starts_with('#') || l.is_empty() {
            continue;
        }
        if let Some(h) = l.strip_prefix('[') {
            if let Some(end) = h.find(']') {
                current = h[..end].trim().to_string();
                if current == dotted {
                    return Some(i + 1);
                }
            }
            continue;
        }
        if current == table
            && let Some(eq) = l.find('=')
            && l[..eq].trim() == key
        {
            return Some(i + 1);
        }
    }
    None
}

/// `road.profile` (a path; empty = none), `road.profile_interpolation` and
/// `road.superimpose_random` (only with a profile).
fn build_profile(raw: &RawRoad, ctx: &Ctx) -> Result<Option<RoadProfileSpec>> {
    let interpolation = match &raw.profile_interpolation {
        Some(i) => ctx.choice("road.profile_interpolation", i, &INTERPOLATIONS)?,
        None => ProfileInterpolation::default(),
    };
    let superimpose_random = raw.superimpose_random.unwrap_or(false);
    match raw
        .profile
        .as_deref()
        .map(str::trim)
        .filter(|p| !p.is_empty())
    {
        Some(path) => Ok(Some(RoadProfileSpec {
            path: PathBuf::from(path),
            interpolation,
            superimpose_random,
        })),
        None if superimpose_random => Err(ctx.err(
            "road.superimpose_random",
            "applies to a measured profile only: set road.profile, or leave it false (the \
             synthesized road is random already)",
        )),
        None => Ok(None),
    }
}

fn build_road(raw: RawRoad, vehicle: &VehicleParams, ctx: &Ctx) -> Result<(RoadParams, RoadClass)> {
    let d = RoadParams::default();
    let class = match &raw.class {
        Some(c) => c.parse::<RoadClass>().map_err(|e| {
            let mut err = ctx.err(
                "road.class",
                format!("unknown class \"{c}\", expected \"A\"..\"H\""),
            );
            if let Error::Config { source, .. } = &mut err {
                *source = Some(Box::new(e));
            }
            err
        })?,
        None => RoadClass::B,
    };
    let n_min = raw.n_min.unwrap_or(d.psd.n_min);
    let n_max = raw.n_max.unwrap_or(d.psd.n_max);
    let n0 = ctx.positive(
        "road.reference_wavenumber",
        raw.reference_wavenumber.unwrap_or(d.psd.n0),
    )?;
    let w = ctx.positive("road.waviness", raw.waviness.unwrap_or(d.psd.waviness))?;
    // Without an override, Gd(n0) is the ISO class line (defined at 0.1 cycles/m) evaluated
    // at the chosen reference wavenumber, so changing n0 alone does not change the road.
    let iso = IsoPsd::from_class(class, n_min, n_max);
    let gd_n0 = match raw.psd_at_reference {
        Some(g) => ctx.positive("road.psd_at_reference", g)?,
        None => iso.gd_n0 * (n0 / iso.n0).powf(-w),
    };
    let psd = IsoPsd {
        n0,
        gd_n0,
        waviness: w,
        n_min,
        n_max,
    };
    let coh = raw.coherence.unwrap_or_default();
    let width = match coh.width {
        Some(wd) => ctx.positive("road.coherence.width", wd)?,
        None => vehicle.track,
    };
    let rho = coh.rho.unwrap_or(1.5);
    let model_name = coh.model.unwrap_or_else(|| "exponential".to_string());
    let coherence = CoherenceModel::from_name(&model_name, rho, width).map_err(|e| {
        let mut err = ctx.err(
            "road.coherence.model",
            format!(
                "unknown value \"{model_name}\", expected one of {}",
                CoherenceModel::NAMES
                    .iter()
                    .map(|n| format!("\"{n}\""))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        );
        if let Error::Config { source, .. } = &mut err {
            *source = Some(Box::new(e));
        }
        err
    })?;
    let b = raw.bosses.unwrap_or_default();
    let bosses = BossParams {
        height: b.height.unwrap_or(d.bosses.height),
        ratio: b.ratio.unwrap_or(d.bosses.ratio),
        lift_length: b.lift_length.unwrap_or(d.bosses.lift_length),
        top_length: b.top_length.unwrap_or(d.bosses.top_length),
        gap: b.gap.unwrap_or(d.bosses.gap),
        section_length: b.section_length.unwrap_or(d.bosses.section_length),
    };
    Ok((
        RoadParams {
            psd,
            coherence,
            seed: raw.seed.unwrap_or(d.seed),
            length: raw.length.unwrap_or(d.length),
            spacing: raw.spacing.unwrap_or(d.spacing),
            bosses,
            contact_length: raw
                .tire
                .and_then(|t| t.contact_length)
                .unwrap_or(d.contact_length),
        },
        class,
    ))
}

fn build_run(raw: RawRun, ctx: &Ctx) -> Result<RunParams> {
    let d = RunParams::default();
    let hold = match raw.hold {
        Some(h) => ctx.choice("run.hold", &h, &HOLDS)?,
        None => d.hold,
    };
    let horizontal_load = match raw.horizontal_load {
        Some(h) => ctx.choice("run.horizontal_load", &h, &HORIZONTAL)?,
        None => d.horizontal_load,
    };
    let contact = match raw.contact {
        Some(c) => ctx.choice("run.contact", &c, &CONTACTS)?,
        None => d.contact,
    };
    Ok(RunParams {
        contact,
        speed: ctx.positive("run.speed", raw.speed.unwrap_or(d.speed))?,
        sample_rate: ctx.positive("run.sample_rate", raw.sample_rate.unwrap_or(d.sample_rate))?,
        max_samples: ctx.positive("run.max_samples", raw.max_samples.unwrap_or(d.max_samples))?,
        hold,
        horizontal_load,
    })
}

fn build_axle(raw: Option<RawAxle>, d: &AxleParams) -> AxleParams {
    let r = raw.unwrap_or_default();
    AxleParams {
        mass: r.mass.unwrap_or(d.mass),
        roll_inertia: r.roll_inertia.unwrap_or(d.roll_inertia),
        spring_stiffness: r.spring_stiffness.unwrap_or(d.spring_stiffness),
        spring_damping: r.spring_damping.unwrap_or(d.spring_damping),
        tire_stiffness: r.tire_stiffness.unwrap_or(d.tire_stiffness),
        tire_damping: r.tire_damping.unwrap_or(d.tire_damping),
    }
}

fn build_vehicle(raw: RawVehicle) -> VehicleParams {
    let d = VehicleParams::default();
    VehicleParams {
        sprung_mass: raw.sprung_mass.unwrap_or(d.sprung_mass),
        pitch_inertia: raw.pitch_inertia.unwrap_or(d.pitch_inertia),
        roll_inertia: raw.roll_inertia.unwrap_or(d.roll_inertia),
        cg_to_front_axle: raw.cg_to_front_axle.unwrap_or(d.cg_to_front_axle),
        cg_to_balance_shaft: raw.cg_to_balance_shaft.unwrap_or(d.cg_to_balance_shaft),
        tandem_spacing: raw.tandem_spacing.unwrap_or(d.tandem_spacing),
        track: raw.track.unwrap_or(d.track),
        spring_track: raw.spring_track.or(d.spring_track),
        balance_beam_inertia: raw.balance_beam_inertia.unwrap_or(d.balance_beam_inertia),
        front_axle: build_axle(raw.front_axle, &d.front_axle),
        middle_axle: build_axle(raw.middle_axle, &d.middle_axle),
        rear_axle: build_axle(raw.rear_axle, &d.rear_axle),
    }
}

fn build_fatigue(raw: RawFatigue, ctx: &Ctx) -> Result<FatigueParams> {
    let d = FatigueParams::default();
    let residue = match raw.residue {
        Some(r) => ctx.choice("fatigue.residue", &r, &RESIDUES)?,
        None => d.residue,
    };
    let rs = raw.sn.unwrap_or_default();
    let ds = &d.sn;
    let slope_after_knee = ctx.positive(
        "fatigue.sn.slope_after_knee",
        rs.slope_after_knee.unwrap_or(ds.slope_after_knee),
    )?;
    let below_knee = match rs.miner.as_deref() {
        Some(m) => match ctx.name("fatigue.sn.miner", m, &MINER)? {
            "original" => BelowKnee::Original,
            "elementary" => BelowKnee::Elementary,
            "haibach" => BelowKnee::Haibach,
            _ => BelowKnee::Slope(slope_after_knee),
        },
        None => BelowKnee::Slope(slope_after_knee),
    };
    let sn = SnParams {
        reference_range: ctx.positive(
            "fatigue.sn.reference_range",
            rs.reference_range.unwrap_or(ds.reference_range),
        )?,
        reference_cycles: ctx.positive(
            "fatigue.sn.reference_cycles",
            rs.reference_cycles.unwrap_or(ds.reference_cycles),
        )?,
        slope: ctx.positive("fatigue.sn.slope", rs.slope.unwrap_or(ds.slope))?,
        knee_cycles: ctx.positive(
            "fatigue.sn.knee_cycles",
            rs.knee_cycles.unwrap_or(ds.knee_cycles),
        )?,
        slope_after_knee,
        cutoff_cycles: ctx.non_negative(
            "fatigue.sn.cutoff_cycles",
            rs.cutoff_cycles.unwrap_or(ds.cutoff_cycles),
        )?,
        below_knee,
    };
    if sn.knee_cycles < sn.reference_cycles {
        return Err(ctx.err(
            "fatigue.sn.knee_cycles",
            format!(
                "expected knee_cycles >= reference_cycles ({}), got {}",
                sn.reference_cycles, sn.knee_cycles
            ),
        ));
    }
    if sn.cutoff_cycles != 0.0 && sn.cutoff_cycles <= sn.knee_cycles {
        return Err(ctx.err(
            "fatigue.sn.cutoff_cycles",
            format!(
                "expected 0 or a value > knee_cycles ({}), got {}",
                sn.knee_cycles, sn.cutoff_cycles
            ),
        ));
    }
    let ultimate_strength = ctx.positive(
        "fatigue.ultimate_strength",
        raw.ultimate_strength.unwrap_or(d.ultimate_strength),
    )?;
    let yield_strength = ctx.positive(
        "fatigue.yield_strength",
        raw.yield_strength.unwrap_or(d.yield_strength),
    )?;
    if yield_strength > ultimate_strength {
        return Err(ctx.err(
            "fatigue.yield_strength",
            format!("expected yield strength <= ultimate strength ({ultimate_strength}), got {yield_strength}"),
        ));
    }
    let mss = ctx.non_negative(
        "fatigue.mean_stress_sensitivity",
        raw.mean_stress_sensitivity
            .unwrap_or(d.mean_stress_sensitivity),
    )?;
    if mss >= 1.0 {
        return Err(ctx.err(
            "fatigue.mean_stress_sensitivity",
            format!("expected 0 <= M < 1, got {mss}"),
        ));
    }
    let mean_stress = match raw.mean_stress.as_deref() {
        None => d.mean_stress,
        Some(m) => match ctx.name("fatigue.mean_stress", m, &MEAN_STRESS)? {
            "goodman" => MeanStressCorrection::Goodman { ultimate_strength },
            "gerber" => MeanStressCorrection::Gerber { ultimate_strength },
            "soderberg" => MeanStressCorrection::Soderberg { yield_strength },
            "swt" => MeanStressCorrection::Swt,
            "fkm" => MeanStressCorrection::Fkm {
                sensitivity: if mss > 0.0 {
                    mss
                } else {
                    fatigue::fkm_sensitivity_steel(ultimate_strength).max(0.0)
                },
            },
            _ => MeanStressCorrection::None,
        },
    };
    let hysteresis =
        ctx.non_negative("fatigue.hysteresis", raw.hysteresis.unwrap_or(d.hysteresis))?;
    let locations = raw
        .locations
        .filter(|s| !s.trim().is_empty())
        .map(PathBuf::from);
    let structure = match raw.structure.as_deref() {
        Some(v) => ctx.choice("fatigue.structure", v, &STRUCTURES)?,
        // A table file given without a structure means the table (as before the key existed).
        None if locations.is_some() => StructureKind::Table,
        None => d.structure,
    };
    match (structure, &locations) {
        (StructureKind::Table, None) => {
            return Err(ctx.err(
                "fatigue.locations",
                "structure = \"table\" needs the location table file (fatigue.locations)",
            ));
        }
        (StructureKind::Frame | StructureKind::Rails, Some(_)) => {
            return Err(ctx.err(
                "fatigue.locations",
                format!(
                    "a location table is used with structure = \"table\" only (structure is \"{}\")",
                    structure.name()
                ),
            ));
        }
        _ => {}
    }
    let combination = match raw.combination.as_deref() {
        Some(v) => ctx.choice("fatigue.combination", v, &COMBINATIONS)?,
        None => d.combination,
    };
    let detail_overrides = raw.details.unwrap_or_default();
    for (name, c) in &detail_overrides {
        for (k, v) in [("direct_mpa", c.direct_mpa), ("shear_mpa", c.shear_mpa)] {
            if !(v.is_finite() && (10.0..=1000.0).contains(&v)) {
                return Err(ctx.err(
                    &format!("fatigue.details.{name}.{k}"),
                    format!(
                        "expected a detail category between 10 and 1000 MPa (EN 1993-1-9 has 36-160 for direct, 80-100 for shear stress), got {v}"
                    ),
                ));
            }
        }
    }
    let details = DetailLibrary::with_overrides(detail_overrides.clone()).map_err(|e| {
        ctx.err(
            &format!("fatigue.{}", e.key),
            format!("expected {}", e.expected),
        )
    })?;
    let fat = FatigueParams {
        structure,
        locations,
        combination,
        details,
        detail_overrides,
        residue,
        mean_stress,
        ultimate_strength,
        yield_strength,
        mean_stress_sensitivity: mss,
        hysteresis,
        sn,
    };
    // The libraries' own checks, with their keys.
    let located = |e: ParamError| {
        let e = fatigue_key(e);
        let mut err = ctx.err(&e.key, format!("expected {}", e.expected));
        if let Error::Config { source, .. } = &mut err {
            *source = Some(Box::new(e));
        }
        err
    };
    fat.sn.curve().map_err(located)?;
    fat.mean_stress.validate().map_err(located)?;
    Ok(fat)
}

fn build_frame(raw: RawFrame, ctx: &Ctx) -> Result<FrameParams> {
    let d = FrameParams::default();
    Ok(FrameParams {
        file: raw.file.filter(|s| !s.trim().is_empty()).map(PathBuf::from),
        torsion: match raw.torsion.as_deref() {
            Some(t) => ctx.choice("frame.torsion", t, &TORSIONS)?,
            None => d.torsion,
        },
    })
}

fn build_output(raw: RawOutput, ctx: &Ctx) -> Result<OutputParams> {
    let d = OutputParams::default();
    let time_histories = match raw.time_histories {
        Some(f) => ctx.choice("output.time_histories", &f, &FORMATS)?,
        None => d.time_histories,
    };
    let road_files = match raw.road_files {
        Some(f) => ctx.choice("output.road_files", &f, &FORMATS)?,
        None => d.road_files,
    };
    let channels = match raw.channels {
        None => d.channels,
        Some(list) => {
            OutputParams::channel_list(&list).map_err(|m| ctx.err("output.channels", m))?
        }
    };
    let parquet_bits = match raw.parquet_bits {
        None => d.parquet_bits,
        Some(b) if (1..=i64::from(EXACT_PARQUET_BITS)).contains(&b) => b as u32,
        Some(b) => {
            return Err(ctx.err(
                "output.parquet_bits",
                format!(
                    "expected the fraction bits to keep, 1..={EXACT_PARQUET_BITS} \
                     ({EXACT_PARQUET_BITS} = exact), got {b}"
                ),
            ));
        }
    };
    Ok(OutputParams {
        time_histories,
        channels,
        road_files,
        parquet_bits,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_template_parses_to_the_library_defaults() {
        let s = Scenario::from_toml(DEFAULT_SCENARIO_TOML, "t").expect("template parses");
        // The template is the documentation of the defaults; the defaults are the code's.
        // Compare through Debug, which prints every field with full precision.
        assert_eq!(
            format!("{:?}", s.road),
            format!("{:?}", RoadParams::default())
        );
        assert_eq!(
            format!("{:?}", s.vehicle),
            format!("{:?}", VehicleParams::default())
        );
        assert_eq!(s.run, RunParams::default());
        assert_eq!(s.fatigue, FatigueParams::default());
        assert_eq!(s.output, OutputParams::default());
    }

    #[test]
    fn empty_file_gives_defaults() {
        let s = Scenario::from_toml("", "t").expect("empty parses");
        assert_eq!(
            format!("{:?}", s.road),
            format!("{:?}", RoadParams::default())
        );
        assert_eq!(
            s.content_hash(),
            Scenario::embedded_default().content_hash()
        );
    }

    #[test]
    fn resolved_scenario_has_every_key_and_parses_back() {
        let text = "[road]\nlength = 300.0\n[fatigue]\nmean_stress = \"fkm\"\n[fatigue.sn]\nminer = \"haibach\"\n[output]\nchannels = [\"FSA_N\"]\n";
        let s = Scenario::from_toml(text, "a.toml").unwrap();
        let r = s.resolved_toml();
        let back = Scenario::from_toml(&r, "b.toml").unwrap();
        assert_eq!(back.resolved_toml(), r, "resolving is idempotent");
        assert_eq!(back.content_hash(), s.content_hash());
        assert_eq!(
            format!("{:?}", back.road),
            format!("{:?}", s.road),
            "same road"
        );
        assert_eq!(back.fatigue, s.fatigue);
        assert_eq!(back.output.channels, vec!["t_s", "FSA_N"]);
        // Every key of the documented template is in the resolved text.
        let resolved = Scenario::embedded_default().resolved_toml();
        let mut table = String::new();
        for line in DEFAULT_SCENARIO_TOML.lines() {
            let l = line.trim_start_matches('#').trim();
            if l.starts_with('[') {
                table = l
                    .trim_matches(|c| c == '[' || c == ']')
                    .split(']')
                    .next()
                    .unwrap()
                    .to_string();
                // `[fatigue.details.<name>]` is a commented example of a user-named table
                // (the defaults have none; `resolved_toml` writes the ones given).
                if !table.starts_with("fatigue.details.") {
                    assert!(resolved.contains(&format!("[{table}]")), "{table}");
                }
            } else if table.starts_with("fatigue.details.") {
                continue;
            } else if let Some((k, _)) = l.split_once(" = ") {
                let k = k.trim();
                if !k.contains(' ') {
                    assert!(
                        locate_key(&resolved, &format!("{table}.{k}")).is_some(),
                        "{table}.{k} missing from\n{resolved}"
                    );
                }
            }
        }
        // Same values from another text: same hash; another value: another hash.
        let t2 = "[output]\nchannels = [\"FSA_N\"]\n[fatigue.sn]\nminer = \"haibach\"\n[fatigue]\nmean_stress = \"fkm\"\n[road]\nlength = 300.0 # m\n";
        assert_eq!(
            Scenario::from_toml(t2, "c").unwrap().content_hash(),
            s.content_hash()
        );
        let t3 = text.replace("300.0", "301.0");
        assert_ne!(
            Scenario::from_toml(&t3, "c").unwrap().content_hash(),
            s.content_hash()
        );
        // No Rust Debug text in the resolved scenario.
        assert!(
            !r.contains("Slope(") && !r.contains("HalfCycles") && !r.contains('{'),
            "{r}"
        );
    }

    #[test]
    fn unknown_key_is_an_error_naming_key_and_line() {
        let e = Scenario::from_toml("[road]\nlength = 10.0\nlenght = 3\n", "f.toml").unwrap_err();
        let m = e.to_string();
        assert!(m.contains("lenght") && m.contains("line 3"), "{m}");
        assert!(e.is_input_error());
        let e = Scenario::from_toml("[roads]\n", "f.toml").unwrap_err();
        assert!(e.to_string().contains("roads"), "{e}");
    }

    #[test]
    fn bad_values_name_key_and_line() {
        let cases = [
            ("[road]\n\nlength = -1.0\n", "road.length", 3),
            ("[road]\nspacing = 0.0\n", "road.spacing", 2),
            ("[run]\nspeed = 0.0\n", "run.speed", 2),
            ("[road]\nclass = \"Z\"\n", "road.class", 2),
            (
                "[road.coherence]\nmodel = \"magic\"\n",
                "road.coherence.model",
                2,
            ),
            ("[fatigue]\nresidue = \"x\"\n", "fatigue.residue", 2),
            ("[run]\ncontact = \"sticky\"\n", "run.contact", 2),
            ("[fatigue.sn]\nslope = -3\n", "fatigue.sn.slope", 2),
            ("[road]\nn_min = 2.0\nn_max = 1.0\n", "road.n_m", 0),
            ("[road]\nspacing = 0.5\n", "road.n_max", 0),
            (
                "[vehicle.front_axle]\nmass = 0.0\n",
                "vehicle.front_axle.mass",
                2,
            ),
            ("[vehicle]\nsprung_mass = -5.0\n", "vehicle.sprung_mass", 2),
            ("[road.bosses]\nratio = 5.0\n", "road.bosses", 0),
            (
                "[output]\ntime_histories = \"xlsx\"\n",
                "output.time_histories",
                2,
            ),
            ("[output]\nroad_files = \"hdf5\"\n", "output.road_files", 2),
            ("[output]\nchannels = [\"FSX_N\"]\n", "output.channels", 2),
            (
                "[fatigue]\nmean_stress = \"fkm\"\nmean_stress_sensitivity = 1.5\n",
                "fatigue.mean_stress_sensitivity",
                3,
            ),
        ];
        for (text, key, line) in cases {
            let e = Scenario::from_toml(text, "f.toml").expect_err(text);
            let m = e.to_string();
            assert!(m.contains(key), "{text:?} -> {m}");
            assert!(
                e.key().is_some_and(|k| k.starts_with(key)),
                "{text:?} -> {e:?}"
            );
            if line > 0 {
                assert!(m.contains(&format!("line {line}")), "{text:?} -> {m}");
            }
            assert_eq!(e.exit_code(), 2);
        }
    }

    #[test]
    fn malformed_toml_is_a_syntax_error() {
        let e = Scenario::from_toml("[road\nlength = ", "f.toml").unwrap_err();
        assert!(
            matches!(e, Error::ConfigSyntax { line: Some(1), .. }),
            "{e:?}"
        );
        assert!(e.to_string().contains("line 1"), "{e}");
    }

    #[test]
    fn locate_key_finds_table_keys() {
        let t = "# c\n[road]\nlength = 1\n[road.bosses]\nheight = 2\n";
        assert_eq!(locate_key(t, "road.length"), Some(3));
        assert_eq!(locate_key(t, "road.bosses.height"), Some(5));
        assert_eq!(locate_key(t, "road.bosses"), Some(4));
        assert_eq!(locate_key(t, "road.seed"), None);
    }

    #[test]
    fn paper_psd_variant_is_reachable() {
        let s = Scenario::from_toml(
            "[road]\nreference_wavenumber = 0.15915494309189535\npsd_at_reference = 64e-6\n",
            "t",
        )
        .unwrap();
        assert_eq!(s.road.psd.gd_n0, 64e-6);
        // Changing n0 alone keeps the ISO class line: Gd at 0.1 is still 64e-6.
        let s = Scenario::from_toml("[road]\nreference_wavenumber = 0.2\n", "t").unwrap();
        let gd01 = s.road.psd.gd_n0 * (0.1_f64 / 0.2).powf(-2.0);
        assert!((gd01 - 64e-6).abs() < 1e-18);
    }
}
