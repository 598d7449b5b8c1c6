//! Plausibility: the valid range of every scenario value, the checks that tie several values
//! together, and the work budgets.
//!
//! Positivity is not enough: a front-axle mass of 1e308 kg is positive, finite and gives
//! eigenvalues that are rounding noise. Every numeric scenario key therefore has a range
//! ([`RANGES`], one table: key, bounds, unit, reason) derived from the physics of haul trucks
//! and roads and from what the program can compute. The same table generates the table in
//! `docs/reliability.md` (a test checks that the two are equal).
//!
//! Checks come in three layers, applied in this order so an error always blames the value
//! that is wrong rather than a quantity derived from it:
//!
//! 1. [`check_toml`]: every number in the file against its range, before anything is derived.
//! 2. The cross checks ([`check_road`], [`check_vehicle`], [`check_run`]): values that are
//!    each in range but do not fit together (a boss section longer than the road, a sample
//!    rate below twice the highest natural frequency, a spring that cannot carry its mass).
//! 3. The budgets ([`Budget`], [`Work`]): work that would take more samples, output bytes or
//!    memory than stated is refused up front with the estimate, unless the user raises the
//!    budget (`[run] max_samples`, `--allow-large`).
//!
//! Results that come out non-finite all the same are refused by [`finite`], which names the
//! stage and the inputs that caused them.

use road::{BossLayout, RoadParams, Tiling};
use vehicle::{Mode, TruckModel, VehicleParams};

/// The valid range of one numeric scenario key.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Dotted key as the TOML file spells it.
    pub key: &'static str,
    /// Lower bound (in the key's unit).
    pub min: f64,
    /// Whether the lower bound itself is excluded.
    pub min_exclusive: bool,
    /// Upper bound, included (in the key's unit).
    pub max: f64,
    /// Unit of the key (`-` for dimensionless).
    pub unit: &'static str,
    /// Why these bounds.
    pub reason: &'static str,
}

impl Range {
    /// Whether `v` lies in the range (NaN never does).
    pub fn contains(&self, v: f64) -> bool {
        let lo = if self.min_exclusive {
            v > self.min
        } else {
            v >= self.min
        };
        lo && v <= self.max
    }

    /// The range as text: `[1, 1e4] m`, `(0, 1] -`.
    pub fn interval(&self) -> String {
        format!(
            "{}{}, {}]{}",
            if self.min_exclusive { "(" } else { "[" },
            fmt_num(self.min),
            fmt_num(self.max),
            unit_suffix(self.unit)
        )
    }
}

fn unit_suffix(unit: &str) -> String {
    if unit == "-" {
        String::new()
    } else {
        format!(" {unit}")
    }
}

/// A number for messages and docs: plain between 1e-3 and 1e5, otherwise in exponent form
/// (`1e12`, `2.5e-5`), so that neither 1e308 nor 1e-300 prints as hundreds of digits.
pub fn fmt_num(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    if !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if (1e-3..1e5).contains(&a) {
        // Shortest round trip, at most 12 significant characters.
        let s = format!("{v}");
        if s.len() <= 12 {
            return s;
        }
        return format!("{v:.6}")
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string();
    }
    format!("{v:e}")
}

/// An estimate with three significant digits (`2.15e8`).
pub fn fmt_estimate(v: f64) -> String {
    if v.is_finite() && v.abs() >= 1e5 {
        format!("{v:.2e}")
    } else {
        fmt_num(v.round())
    }
}

macro_rules! axle_ranges {
    ($axle:literal, $what:literal) => {
        [
            Range {
                key: concat!("vehicle.", $axle, "_axle.mass"),
                min: 10.0,
                min_exclusive: false,
                max: 1e5,
                unit: "kg",
                reason: concat!(
                    "unsprung mass of the ",
                    $what,
                    " axle with wheels: 10 kg (a small trailer axle) to 100 t (beyond the largest mining-truck axle)"
                ),
            },
            Range {
                key: concat!("vehicle.", $axle, "_axle.roll_inertia"),
                min: 1.0,
                min_exclusive: false,
                max: 1e6,
                unit: "kg m^2",
                reason: "axle roll inertia m (B/2)^2 / 2 of the mass range over a 0.5-5 m track, with margin",
            },
            Range {
                key: concat!("vehicle.", $axle, "_axle.spring_stiffness"),
                min: 1e3,
                min_exclusive: false,
                max: 1e8,
                unit: "N/m",
                reason: "suspension springs of road vehicles are 1e4-1e7 N/m; a spring outside [1e3, 1e8] puts the axle mode outside 0.1 Hz-1 kHz for the mass range",
            },
            Range {
                key: concat!("vehicle.", $axle, "_axle.spring_damping"),
                min: 0.0,
                min_exclusive: false,
                max: 1e6,
                unit: "N s/m",
                reason: "0 = undamped; truck dampers are 1e3-1e5 N s/m; 1e6 critically damps the stiffest spring on the heaviest axle",
            },
            Range {
                key: concat!("vehicle.", $axle, "_axle.tire_stiffness"),
                min: 1e4,
                min_exclusive: false,
                max: 1e8,
                unit: "N/m",
                reason: "radial tire stiffness: 2e5 N/m (car) to 1e7 N/m (mining truck), with a decade of margin each way",
            },
            Range {
                key: concat!("vehicle.", $axle, "_axle.tire_damping"),
                min: 0.0,
                min_exclusive: false,
                max: 1e6,
                unit: "N s/m",
                reason: "0 = undamped; tires damp 1e2-1e4 N s/m",
            },
        ]
    };
}

const FRONT: [Range; 6] = axle_ranges!("front", "front");
const MIDDLE: [Range; 6] = axle_ranges!("middle", "middle");
const REAR: [Range; 6] = axle_ranges!("rear", "rear");

const BASE: [Range; 40] = [
    // [road]
    Range {
        key: "road.length",
        min: 10.0,
        min_exclusive: false,
        max: 1e7,
        unit: "m",
        reason: "at least longer than the axle spread plus the contact length (5.9 m + 0.2 m for the default truck); 10 000 km is beyond any durability schedule. The sample, output and memory budgets usually bind first",
    },
    Range {
        key: "road.spacing",
        min: 1e-3,
        min_exclusive: false,
        max: 1.0,
        unit: "m",
        reason: "below 1 mm the grid is finer than any tire resolves (contact length ~0.2 m); must also keep road.n_max at or below the grid's Nyquist wavenumber 1/(2 spacing)",
    },
    Range {
        key: "road.n_min",
        min: 1e-3,
        min_exclusive: false,
        max: 10.0,
        unit: "cycles/m",
        reason: "wavelengths above 1 km are grade, not roughness, and a tile must hold several of them (tile memory grows as 5/(n_min spacing)); must be below road.n_max",
    },
    Range {
        key: "road.n_max",
        min: 1e-2,
        min_exclusive: false,
        max: 100.0,
        unit: "cycles/m",
        reason: "100 cycles/m is a 1 cm wavelength, far inside the tire's contact filter; must exceed road.n_min and stay at or below 1/(2 road.spacing)",
    },
    Range {
        key: "road.reference_wavenumber",
        min: 1e-3,
        min_exclusive: false,
        max: 10.0,
        unit: "cycles/m",
        reason: "n0 anchors the PSD law: ISO 8608 uses 0.1, the paper 1/(2 pi); the range spans the decades of the band",
    },
    Range {
        key: "road.waviness",
        min: 0.5,
        min_exclusive: false,
        max: 5.0,
        unit: "-",
        reason: "ISO 8608: w = 2; measured roads lie between about 1.5 and 3.5",
    },
    Range {
        key: "road.psd_at_reference",
        min: 1e-12,
        min_exclusive: false,
        max: 1e4,
        unit: "m^3",
        reason: "Gd(n0) depends on n0: ISO class A at 0.1 cycles/m is 16e-6 m^3, class H 0.26 m^3; the bounds admit those classes at any n0 in range; the band-RMS check bounds the roughness itself",
    },
    Range {
        key: "road.coherence.rho",
        min: 0.1,
        min_exclusive: false,
        max: 10.0,
        unit: "-",
        reason: "exponent of gamma(n) = exp(-2 pi n^rho d); the paper: 1.5",
    },
    Range {
        key: "road.coherence.width",
        min: 0.1,
        min_exclusive: false,
        max: 10.0,
        unit: "m",
        reason: "lateral distance of the two wheel tracks: 1.5-2.6 m for trucks",
    },
    Range {
        key: "road.bosses.height",
        min: 0.0,
        min_exclusive: false,
        max: 0.5,
        unit: "m",
        reason: "0 = no bosses; the paper's study spans 0.04-0.15 m; a truck does not drive over 0.5 m; must be below road.bosses.lift_length",
    },
    Range {
        key: "road.bosses.ratio",
        min: 0.0,
        min_exclusive: true,
        max: 1.0,
        unit: "-",
        reason: "total boss length of both tracks over the section length; the paper: 0.06-0.24; the group must fit in the section",
    },
    Range {
        key: "road.bosses.lift_length",
        min: 0.05,
        min_exclusive: false,
        max: 10.0,
        unit: "m",
        reason: "horizontal length of the lift arc (paper: 0.6 m); must exceed the height",
    },
    Range {
        key: "road.bosses.top_length",
        min: 0.0,
        min_exclusive: false,
        max: 100.0,
        unit: "m",
        reason: "flat top of a boss (paper: 0.6 m); 0 = no flat top",
    },
    Range {
        key: "road.bosses.gap",
        min: 0.0,
        min_exclusive: false,
        max: 100.0,
        unit: "m",
        reason: "end of one boss to the start of the next (paper: 0.85 m)",
    },
    Range {
        key: "road.bosses.section_length",
        min: 1.0,
        min_exclusive: false,
        max: 1e4,
        unit: "m",
        reason: "one section carries one group of bosses (paper: 30 m); with bosses it must not exceed road.length, or no group is placed",
    },
    Range {
        key: "road.tire.contact_length",
        min: 0.0,
        min_exclusive: false,
        max: 2.0,
        unit: "m",
        reason: "tire contact print for the grounding angle (paper: 0.15-0.25 m); 0 = point contact",
    },
    // [run]
    Range {
        key: "run.speed",
        min: 0.1,
        min_exclusive: false,
        max: 60.0,
        unit: "m/s",
        reason: "haul trucks run at 0-25 m/s (paper: 2.78); 60 m/s = 216 km/h; the run must also last at least two samples",
    },
    Range {
        key: "run.sample_rate",
        min: 1.0,
        min_exclusive: false,
        max: 1e5,
        unit: "Hz",
        reason: "must also be at least twice the highest natural frequency and twice the highest road frequency run.speed x road.n_max; 100 kHz is 1000 times the highest mode of the default truck",
    },
    Range {
        key: "run.max_samples",
        min: 1.0,
        min_exclusive: false,
        max: 1e15,
        unit: "-",
        reason: "budget: the most simulated samples a command may take (default 1e8, about 100 s and 50 GB of loads.csv); raise it to run longer",
    },
    // [vehicle]
    Range {
        key: "vehicle.sprung_mass",
        min: 100.0,
        min_exclusive: false,
        max: 1e6,
        unit: "kg",
        reason: "a light vehicle body to a loaded 600 t mining truck",
    },
    Range {
        key: "vehicle.pitch_inertia",
        min: 10.0,
        min_exclusive: false,
        max: 1e8,
        unit: "kg m^2",
        reason: "m r^2 / 12 of the mass range over 1-50 m body lengths, with margin",
    },
    Range {
        key: "vehicle.roll_inertia",
        min: 1.0,
        min_exclusive: false,
        max: 1e7,
        unit: "kg m^2",
        reason: "m r^2 / 12 of the mass range over 0.5-10 m body widths, with margin",
    },
    Range {
        key: "vehicle.cg_to_front_axle",
        min: 0.1,
        min_exclusive: false,
        max: 20.0,
        unit: "m",
        reason: "a in docs/model.md §2; wheelbases are 2-8 m",
    },
    Range {
        key: "vehicle.cg_to_balance_shaft",
        min: 0.1,
        min_exclusive: false,
        max: 20.0,
        unit: "m",
        reason: "b in docs/model.md §2; wheelbases are 2-8 m",
    },
    Range {
        key: "vehicle.tandem_spacing",
        min: 0.3,
        min_exclusive: false,
        max: 5.0,
        unit: "m",
        reason: "L, middle to rear axle (paper: 1.35 m); tandems are 1.2-1.8 m",
    },
    Range {
        key: "vehicle.track",
        min: 0.5,
        min_exclusive: false,
        max: 5.0,
        unit: "m",
        reason: "B, tire track (paper: 1.85 m); road vehicles 1.2-2.6 m, mining trucks up to 5 m",
    },
    Range {
        key: "vehicle.spring_track",
        min: 0.2,
        min_exclusive: false,
        max: 5.0,
        unit: "m",
        reason: "s, lateral distance of the spring seats; at most about the track",
    },
    Range {
        key: "vehicle.balance_beam_inertia",
        min: 0.1,
        min_exclusive: false,
        max: 1e5,
        unit: "kg m^2",
        reason: "pitch inertia of a balance beam about its shaft (default 25 kg m^2)",
    },
    // [fatigue]
    Range {
        key: "fatigue.ultimate_strength",
        min: 5e7,
        min_exclusive: false,
        max: 3e9,
        unit: "Pa",
        reason: "Rm: aluminium alloys from 100 MPa, frame steels 400-1000 MPa, the strongest steels 2-3 GPa",
    },
    Range {
        key: "fatigue.yield_strength",
        min: 2e7,
        min_exclusive: false,
        max: 3e9,
        unit: "Pa",
        reason: "Re, at most Rm",
    },
    Range {
        key: "fatigue.mean_stress_sensitivity",
        min: 0.0,
        min_exclusive: false,
        max: 1.0,
        unit: "-",
        reason: "FKM M: 0 = derived from Rm; steels 0.05-0.5",
    },
    Range {
        key: "fatigue.hysteresis",
        min: 0.0,
        min_exclusive: false,
        max: 1e8,
        unit: "Pa",
        reason: "rainflow gate (0 = none); a gate above 100 MPa would drop the damaging cycles of any frame steel",
    },
    Range {
        key: "fatigue.sn.reference_range",
        min: 1e6,
        min_exclusive: false,
        max: 5e9,
        unit: "Pa",
        reason: "EN 1993-1-9 detail categories are 36-160 MPa at 2e6 cycles; base material up to a few GPa",
    },
    Range {
        key: "fatigue.sn.reference_cycles",
        min: 1e2,
        min_exclusive: false,
        max: 1e10,
        unit: "-",
        reason: "where the reference range is given (EN 1993-1-9: 2e6)",
    },
    Range {
        key: "fatigue.sn.slope",
        min: 1.0,
        min_exclusive: false,
        max: 30.0,
        unit: "-",
        reason: "m1: welds 3, notched base material 5-15; above 30 the curve is flat and range^m overflows for large ranges",
    },
    Range {
        key: "fatigue.sn.knee_cycles",
        min: 1e2,
        min_exclusive: false,
        max: 1e12,
        unit: "-",
        reason: "constant-amplitude fatigue limit (EN 1993-1-9: 5e6); at least fatigue.sn.reference_cycles",
    },
    Range {
        key: "fatigue.sn.slope_after_knee",
        min: 1.0,
        min_exclusive: false,
        max: 50.0,
        unit: "-",
        reason: "m2 (EN 1993-1-9: 5; Haibach 2 m1 - 1)",
    },
    Range {
        key: "fatigue.sn.cutoff_cycles",
        min: 0.0,
        min_exclusive: false,
        max: 1e15,
        unit: "-",
        reason: "0 = no cut-off; otherwise above fatigue.sn.knee_cycles (EN 1993-1-9: 1e8)",
    },
    Range {
        key: "output.parquet_bits",
        min: 1.0,
        min_exclusive: false,
        max: 52.0,
        unit: "-",
        reason: "fraction bits of an f64 kept in Parquet time histories: 52 = exact; 27 (relative error 3.7e-9) is as precise as a CSV of 9 significant digits; below about 20 bits (1e-6) the rounding shows in the damage",
    },
    Range {
        key: "study.seeds",
        min: 1.0,
        min_exclusive: false,
        max: 1e5,
        unit: "-",
        reason: "replicate road seeds per case of `study`: 1 = one realization (the paper); 10-100 for confidence intervals; 1e5 bounds the case list held in memory",
    },
];

const N_RANGES: usize = BASE.len() + 3 * 6;

const fn concat_ranges() -> [Range; N_RANGES] {
    let mut out = [BASE[0]; N_RANGES];
    let mut n = 0;
    while n < BASE.len() {
        out[n] = BASE[n];
        n += 1;
    }
    let axles = [FRONT, MIDDLE, REAR];
    let mut a = 0;
    while a < 3 {
        let mut j = 0;
        while j < 6 {
            out[n] = axles[a][j];
            n += 1;
            j += 1;
        }
        a += 1;
    }
    out
}

const ALL: [Range; N_RANGES] = concat_ranges();

/// Every numeric scenario key with its valid range, unit and reason. Validation uses it;
/// `docs/reliability.md` shows it (generated by [`ranges_markdown`]).
pub const RANGES: &[Range] = &ALL;

/// The range of a dotted key, if it has one.
pub fn range_of(key: &str) -> Option<&'static Range> {
    RANGES.iter().find(|r| r.key == key)
}

/// A scenario value that is out of range or does not fit the others.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{key}: {message}")]
pub struct Violation {
    /// The dotted key to blame (the first of [`Violation::keys`]), or a command-line option.
    pub key: String,
    /// Every key the check involved, the blamed one first.
    pub keys: Vec<String>,
    /// What is wrong, with the values and what is expected.
    pub message: String,
}

impl Violation {
    /// A violation blaming `key` (and naming `others` as involved).
    pub fn new(key: &str, others: &[&str], message: impl Into<String>) -> Violation {
        let mut keys = vec![key.to_string()];
        keys.extend(others.iter().map(|k| k.to_string()));
        Violation {
            key: key.to_string(),
            keys,
            message: message.into(),
        }
    }
}

/// Checks one value against its range; keys without a range pass.
pub fn check_value(key: &str, v: f64) -> Result<f64, Violation> {
    match range_of(key) {
        Some(r) if !r.contains(v) => Err(Violation::new(
            key,
            &[],
            format!(
                "{}{} is outside the valid range {}: {}",
                fmt_num(v),
                unit_suffix(r.unit),
                r.interval(),
                r.reason
            ),
        )),
        _ => Ok(v),
    }
}

/// Checks every number of a parsed scenario file against [`RANGES`], in file order, before
/// any value is derived from another. Keys without a range, and values that are not numbers,
/// are left to the scenario parser.
pub fn check_toml(table: &toml::Table) -> Result<(), Violation> {
    fn walk(prefix: &str, t: &toml::Table) -> Result<(), Violation> {
        for (k, v) in t {
            let key = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            match v {
                toml::Value::Table(inner) => walk(&key, inner)?,
                toml::Value::Float(f) => {
                    check_value(&key, *f)?;
                }
                toml::Value::Integer(i) => {
                    check_value(&key, *i as f64)?;
                }
                _ => {}
            }
        }
        Ok(())
    }
    walk("", table)
}

/// Parses scenario text as TOML and checks its numbers ([`check_toml`]); a syntax error is
/// `Ok(())` here (the scenario parser reports it with its line and column).
pub fn check_toml_text(text: &str) -> Result<(), Violation> {
    match text.parse::<toml::Table>() {
        Ok(t) => check_toml(&t),
        Err(_) => Ok(()),
    }
}

/// The time step of a time-history input [s] checked against the range of `run.sample_rate`
/// (a step the simulation could have written): an input error on column `t_s` of `path`.
pub(crate) fn check_time_step(path: &std::path::Path, dt: f64) -> crate::Result<()> {
    let fs = 1.0 / dt;
    if (1.0..=1e5).contains(&fs) {
        return Ok(());
    }
    Err(crate::Error::input_at(
        path,
        None,
        Some("t_s"),
        format!(
            "a time step of {} s is a sample rate of {} Hz, outside the valid range of run.sample_rate [1, 1e5] Hz",
            fmt_num(dt),
            fmt_num(fs)
        ),
    ))
}

// ---------------------------------------------------------------------------------------------
// Data-file columns

/// The valid range of the values of a data-file column.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColumnRange {
    /// The file kind (`loads`, `wheel inputs`, `location table`).
    pub file: &'static str,
    /// Column name; a trailing `*` matches any name with that prefix, a leading `*` any name
    /// with that suffix.
    pub column: &'static str,
    /// Lower bound, included.
    pub min: f64,
    /// Upper bound, included.
    pub max: f64,
    /// Unit.
    pub unit: &'static str,
    /// Why.
    pub reason: &'static str,
}

impl ColumnRange {
    fn matches(&self, file: &str, column: &str) -> bool {
        if self.file != file {
            return false;
        }
        if let Some(p) = self.column.strip_suffix('*') {
            column.starts_with(p)
        } else if let Some(p) = self.column.strip_prefix('*') {
            column.ends_with(p)
        } else {
            self.column == column
        }
    }
}

/// Valid values of the columns of the data files haulsim reads. The time columns are checked
/// separately (strictly increasing, uniform).
pub const COLUMN_RANGES: &[ColumnRange] = &[
    ColumnRange {
        file: "wheel inputs",
        column: "q*",
        min: -10.0,
        max: 10.0,
        unit: "m",
        reason: "road input under a wheel: roughness and bosses are centimetres to decimetres; 10 m is no road",
    },
    ColumnRange {
        file: "wheel inputs",
        column: "dq*",
        min: -1e3,
        max: 1e3,
        unit: "m/s",
        reason: "vertical input velocity: speed x slope; 1 km/s is no road",
    },
    ColumnRange {
        file: "loads",
        column: "*_N",
        min: -1e9,
        max: 1e9,
        unit: "N",
        reason: "a frame or tire load of 1e9 N is the weight of 100 000 t",
    },
    ColumnRange {
        file: "location table",
        column: "*_m",
        min: -100.0,
        max: 100.0,
        unit: "m",
        reason: "a location on a truck frame is within metres of the CG",
    },
    ColumnRange {
        file: "location table",
        column: "*_Pa_per_N",
        min: -1e7,
        max: 1e7,
        unit: "Pa/N",
        reason: "stress of a unit load: 1e7 Pa/N would need a 0.1 mm^2 section (a frame rail gives about 1e4-1e5 Pa/N)",
    },
];

/// Checks one value of a data-file column; columns without a range pass.
pub fn check_column_value(file: &str, column: &str, v: f64) -> Result<(), String> {
    match COLUMN_RANGES.iter().find(|r| r.matches(file, column)) {
        Some(r) if !(v >= r.min && v <= r.max) => Err(format!(
            "{}{} is outside the valid range [{}, {}]{}: {}",
            fmt_num(v),
            unit_suffix(r.unit),
            fmt_num(r.min),
            fmt_num(r.max),
            unit_suffix(r.unit),
            r.reason
        )),
        _ => Ok(()),
    }
}

// ---------------------------------------------------------------------------------------------
// Cross checks

/// Largest and smallest RMS of the random profile over the band [m].
pub const BAND_RMS_RANGE: (f64, f64) = (1e-6, 2.0);

/// Largest static deflection of a spring or tire [m].
pub const MAX_STATIC_DEFLECTION: f64 = 0.5;

/// The checks that involve several values, for the docs: (keys, rule).
pub const RULES: &[(&str, &str)] = &[
    ("road.n_min, road.n_max", "road.n_min < road.n_max"),
    (
        "road.n_max, road.spacing",
        "road.n_max <= 1 / (2 road.spacing), the grid's Nyquist wavenumber",
    ),
    (
        "road.psd_at_reference, road.class, road.waviness, road.n_min, road.n_max",
        "the RMS of the random profile over the band, sqrt(integral of Gd), lies in [1e-6, 2] m (ISO class A over the paper's band: 5.6 mm, class H: 0.72 m)",
    ),
    (
        "road.bosses.section_length, road.length",
        "with bosses (height > 0): road.bosses.section_length <= road.length, and at least one boss fits on the road",
    ),
    (
        "road.bosses.height, road.bosses.lift_length",
        "road.bosses.height < road.bosses.lift_length (the arc rises monotonically)",
    ),
    (
        "road.bosses.ratio, road.bosses.section_length",
        "at least one boss per section, and the group of bosses with its gaps fits in the section",
    ),
    (
        "road.tire.contact_length, road.length",
        "road.tire.contact_length < road.length, and the road is longer than the axle spread plus the contact length",
    ),
    (
        "vehicle.tandem_spacing, vehicle.cg_to_front_axle, vehicle.cg_to_balance_shaft",
        "tandem_spacing / 2 < cg_to_front_axle + cg_to_balance_shaft (the middle axle is behind the front axle)",
    ),
    (
        "vehicle.*",
        "every tire and spring deflects statically by at most 0.5 m under its share of the weight (a stiffer spring is needed to carry the mass)",
    ),
    (
        "vehicle.*",
        "every natural mode is computable: finite positive frequency, finite damping ratio >= 0",
    ),
    (
        "run.sample_rate, vehicle.*",
        "run.sample_rate >= 2 x the highest natural frequency (otherwise the mode aliases and the contact simulator cannot step)",
    ),
    (
        "run.sample_rate, run.speed, road.n_max",
        "run.sample_rate >= 2 x run.speed x road.n_max, the road band's highest temporal frequency",
    ),
    (
        "run.speed, road.length",
        "the run lasts at least two samples",
    ),
    (
        "fatigue.sn.knee_cycles, fatigue.sn.reference_cycles",
        "knee_cycles >= reference_cycles",
    ),
    (
        "fatigue.sn.cutoff_cycles, fatigue.sn.knee_cycles",
        "cutoff_cycles = 0 or cutoff_cycles > knee_cycles",
    ),
    (
        "fatigue.yield_strength, fatigue.ultimate_strength",
        "yield_strength <= ultimate_strength",
    ),
];

/// Cross checks of the road: band RMS, bosses against section and road length.
pub fn check_road(road: &RoadParams) -> Result<(), Violation> {
    let rms = road.psd.band_variance().sqrt();
    let (lo, hi) = BAND_RMS_RANGE;
    if !(rms.is_finite() && (lo..=hi).contains(&rms)) {
        return Err(Violation::new(
            "road.psd_at_reference",
            &["road.class", "road.waviness", "road.n_min", "road.n_max"],
            format!(
                "Gd(n0) = {} m^3 at n0 = {} cycles/m with waviness {} over {}-{} cycles/m gives a \
                 profile RMS of {} m, outside [{}, {}] m (ISO class A over the paper's band: \
                 5.6e-3 m, class H: 0.72 m)",
                fmt_num(road.psd.gd_n0),
                fmt_num(road.psd.n0),
                fmt_num(road.psd.waviness),
                fmt_num(road.psd.n_min),
                fmt_num(road.psd.n_max),
                fmt_num(rms),
                fmt_num(lo),
                fmt_num(hi)
            ),
        ));
    }
    let b = &road.bosses;
    if b.enabled() {
        if b.section_length > road.length {
            return Err(Violation::new(
                "road.bosses.section_length",
                &["road.length"],
                format!(
                    "{} m is longer than the road (road.length = {} m): no section is complete, \
                     so the target ratio {} cannot be placed; shorten the section or lengthen \
                     the road",
                    fmt_num(b.section_length),
                    fmt_num(road.length),
                    fmt_num(b.ratio)
                ),
            ));
        }
        if let Ok(layout) = BossLayout::new(b, road.length)
            && layout.count() == 0
        {
            return Err(Violation::new(
                "road.bosses.section_length",
                &["road.length", "road.bosses.ratio"],
                format!(
                    "no boss fits on the road (road.length = {} m, section {} m, boss {} m): \
                     the target ratio {} is not met; set road.bosses.height = 0 for no bosses",
                    fmt_num(road.length),
                    fmt_num(b.section_length),
                    fmt_num(b.boss_length()),
                    fmt_num(b.ratio)
                ),
            ));
        }
    }
    Ok(())
}

fn axle_key(axle: usize, field: &str) -> String {
    let name = ["front", "middle", "rear"][axle.min(2)];
    format!("vehicle.{name}_axle.{field}")
}

/// Cross checks of the vehicle: static deflections and computable modes. Returns the modes.
pub fn check_vehicle(v: &VehicleParams) -> Result<Vec<Mode>, Violation> {
    let model = TruckModel::new(v).map_err(|e| {
        let msg = e.to_string();
        let key = msg
            .split(':')
            .next()
            .unwrap_or("vehicle")
            .trim()
            .to_string();
        Violation::new(
            if key.starts_with("vehicle.") {
                &key
            } else {
                "vehicle"
            },
            &[],
            msg,
        )
    })?;
    if 0.5 * v.tandem_spacing >= v.cg_to_front_axle + v.cg_to_balance_shaft {
        return Err(Violation::new(
            "vehicle.tandem_spacing",
            &["vehicle.cg_to_front_axle", "vehicle.cg_to_balance_shaft"],
            format!(
                "L/2 = {} m reaches the front axle (a + b = {} m): the middle axle must be \
                 behind the front axle",
                fmt_num(0.5 * v.tandem_spacing),
                fmt_num(v.cg_to_front_axle + v.cg_to_balance_shaft)
            ),
        ));
    }
    let s = model.static_loads(vehicle::STANDARD_GRAVITY);
    let axles = [&v.front_axle, &v.middle_axle, &v.rear_axle];
    // Tires: wheel 2 i + 1 is on axle i.
    for (i, axle) in axles.iter().enumerate() {
        let load = s.tire[2 * i];
        let d = load / axle.tire_stiffness;
        if !(d.is_finite() && d <= MAX_STATIC_DEFLECTION) {
            let key = axle_key(i, "tire_stiffness");
            return Err(Violation::new(
                &key,
                &["vehicle.sprung_mass", &axle_key(i, "mass")],
                format!(
                    "{} N/m deflects {} m under its static load of {} N, more than {} m: \
                     the tire cannot carry that mass",
                    fmt_num(axle.tire_stiffness),
                    fmt_num(d),
                    fmt_num(load),
                    fmt_num(MAX_STATIC_DEFLECTION)
                ),
            ));
        }
    }
    // Springs: front springs carry FSA/FSB, the balanced-suspension springs the beam ends.
    let spring_loads = [s.fs[0], s.fs[4], s.fs[6]];
    for (i, axle) in axles.iter().enumerate() {
        let d = spring_loads[i] / axle.spring_stiffness;
        if !(d.is_finite() && d <= MAX_STATIC_DEFLECTION) {
            let key = axle_key(i, "spring_stiffness");
            return Err(Violation::new(
                &key,
                &["vehicle.sprung_mass"],
                format!(
                    "{} N/m deflects {} m under its static load of {} N, more than {} m: \
                     the spring cannot carry the body",
                    fmt_num(axle.spring_stiffness),
                    fmt_num(d),
                    fmt_num(spring_loads[i]),
                    fmt_num(MAX_STATIC_DEFLECTION)
                ),
            ));
        }
    }
    let modes = model.modes();
    if modes.is_empty() {
        return Err(Violation::new(
            "vehicle",
            &[],
            "the eigen-solution of these vehicle parameters gave no modes",
        ));
    }
    for (i, m) in modes.iter().enumerate() {
        let ok = m.frequency_hz.is_finite()
            && m.frequency_hz > 0.0
            && m.damping_ratio.is_finite()
            && m.damping_ratio >= -1e-9
            && m.eigenvalue_re <= 1e-9 * m.frequency_hz.max(1.0);
        if !ok {
            return Err(Violation::new(
                "vehicle",
                &[],
                format!(
                    "mode {} of these vehicle parameters is not physical (frequency {} Hz, \
                     damping ratio {}): the masses, inertias and stiffnesses are too far apart \
                     for the eigen-solution",
                    i + 1,
                    fmt_num(m.frequency_hz),
                    fmt_num(m.damping_ratio)
                ),
            ));
        }
    }
    Ok(modes)
}

/// Figures of a run that passed [`check_run`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunFigures {
    /// Wheel-input samples of one pass over the road [-].
    pub samples: f64,
    /// Duration of one pass [s].
    pub duration_s: f64,
    /// Highest natural frequency [Hz].
    pub f_max_hz: f64,
}

/// Wheel-input samples of one pass (the formula of [`road::WheelInputStream`]): the front
/// axle starts at `spread + Lc/2` and stops at `length - Lc/2` [-].
pub fn wheel_samples(road: &RoadParams, speed: f64, sample_rate: f64, spread: f64) -> f64 {
    let lc = road.contact_length;
    let run = road.length - 0.5 * lc - (spread + 0.5 * lc);
    if run < 0.0 {
        return 0.0;
    }
    (run * sample_rate / speed + 1e-9).floor() + 1.0
}

/// Highest natural frequency of `modes` [Hz] (0 for none).
pub fn highest_frequency(modes: &[Mode]) -> f64 {
    modes.iter().map(|m| m.frequency_hz).fold(0.0, f64::max)
}

/// The sample rate must be at least twice the highest natural frequency: otherwise the
/// mode aliases, and the exact contact simulator cannot step. The message starts with the
/// rate (`200 Hz is below ...`).
pub fn check_rate_against_modes(modes: &[Mode], sample_rate: f64) -> Result<(), String> {
    let (imax, fmax) = modes
        .iter()
        .enumerate()
        .map(|(i, m)| (i, m.frequency_hz))
        .fold((0, 0.0f64), |a, b| if b.1 > a.1 { b } else { a });
    if sample_rate >= 2.0 * fmax {
        return Ok(());
    }
    let dom = modes
        .get(imax)
        .map(|m| vehicle::describe(&m.dominant))
        .unwrap_or_default();
    Err(format!(
        "{} Hz is below twice the highest natural frequency ({} Hz, mode {}: {}): the mode \
         aliases and the exact contact simulation cannot step; use at least {} Hz or softer \
         springs and tires",
        fmt_num(sample_rate),
        fmt_num(fmax),
        imax + 1,
        dom,
        fmt_num((2.0 * fmax).ceil())
    ))
}

/// Cross checks of the run: sample rate against the modes and the road band, at least two
/// samples. `spread` is the front-to-rear axle distance [m].
pub fn check_run(
    road: &RoadParams,
    modes: &[Mode],
    speed: f64,
    sample_rate: f64,
    spread: f64,
) -> Result<RunFigures, Violation> {
    let fmax = highest_frequency(modes);
    check_rate_against_modes(modes, sample_rate)
        .map_err(|m| Violation::new("run.sample_rate", &["vehicle"], m))?;
    let f_road = speed * road.psd.n_max;
    if sample_rate < 2.0 * f_road {
        return Err(Violation::new(
            "run.sample_rate",
            &["run.speed", "road.n_max"],
            format!(
                "{} Hz is below twice the road band's highest frequency run.speed x road.n_max \
                 = {} m/s x {} cycles/m = {} Hz: the wheel inputs alias; use at least {} Hz",
                fmt_num(sample_rate),
                fmt_num(speed),
                fmt_num(road.psd.n_max),
                fmt_num(f_road),
                fmt_num((2.0 * f_road).ceil())
            ),
        ));
    }
    let samples = wheel_samples(road, speed, sample_rate, spread);
    if samples < 2.0 {
        return Err(Violation::new(
            "run.speed",
            &["road.length", "run.sample_rate"],
            format!(
                "at {} m/s the truck crosses the usable {} m of road (road.length less the axle \
                 spread {} m and the contact length) in fewer than two samples at {} Hz",
                fmt_num(speed),
                fmt_num((road.length - spread - road.contact_length).max(0.0)),
                fmt_num(spread),
                fmt_num(sample_rate)
            ),
        ));
    }
    Ok(RunFigures {
        samples,
        duration_s: (samples - 1.0) / sample_rate,
        f_max_hz: fmax,
    })
}

// ---------------------------------------------------------------------------------------------
// Budgets

/// Default of `[run] max_samples`: 1e8 samples, about 100 s of simulation and 50 GB of
/// `loads.csv` at the default output [-].
pub const DEFAULT_MAX_SAMPLES: f64 = 1e8;
/// Default output budget: 16 GiB of files per command [bytes].
pub const DEFAULT_MAX_OUTPUT_BYTES: f64 = 16.0 * 1024.0 * 1024.0 * 1024.0;
/// Default memory budget: 2 GiB of working memory per command [bytes].
pub const DEFAULT_MAX_MEMORY_BYTES: f64 = 2.0 * 1024.0 * 1024.0 * 1024.0;

/// Upper bound of the bytes of one `loads.csv` row: 34 values of at most 16 bytes
/// (`-1.23456789e-100,`) and 6 contact flags [bytes].
pub const LOADS_ROW_BYTES: f64 = 34.0 * 17.0 + 6.0 * 2.0;
/// Upper bound of the bytes of one `wheel_inputs.csv` row (25 values) [bytes].
pub const WHEEL_ROW_BYTES: f64 = 25.0 * 17.0;
/// Upper bound of the bytes of one `road.csv` row (5 values) [bytes].
pub const ROAD_ROW_BYTES: f64 = 5.0 * 25.0;
/// Working memory per grid point of a road held in memory (the `road` command): nodes,
/// the grid copy, the two tracks for the spectra and the plot [bytes].
pub const ROAD_POINT_BYTES: f64 = 128.0;
/// Working memory per point of a streamed tile (two tiles are alive: nodes and the FFT
/// buffers of both tracks) [bytes]. Measured peak resident memory: 94 bytes per road point
/// (a 100 km road at 0.05 m: 203 MB) and about 54 bytes per tile point (2^21-point tiles);
/// the constants are upper bounds with margin.
pub const TILE_POINT_BYTES: f64 = 64.0;

/// What a command may use. `--allow-large` lifts every limit; `[run] max_samples` sets the
/// sample limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Budget {
    /// Simulated samples (all passes of the command) [-].
    pub max_samples: f64,
    /// Bytes written [bytes].
    pub max_output_bytes: f64,
    /// Working memory [bytes].
    pub max_memory_bytes: f64,
    /// Whether `--allow-large` was given (the message then does not suggest it).
    pub allow_large: bool,
}

impl Default for Budget {
    fn default() -> Self {
        Budget {
            max_samples: DEFAULT_MAX_SAMPLES,
            max_output_bytes: DEFAULT_MAX_OUTPUT_BYTES,
            max_memory_bytes: DEFAULT_MAX_MEMORY_BYTES,
            allow_large: false,
        }
    }
}

impl Budget {
    /// The budget with every limit lifted (`--allow-large`), except `max_samples` when the
    /// scenario sets it.
    pub fn unlimited() -> Budget {
        Budget {
            max_samples: f64::INFINITY,
            max_output_bytes: f64::INFINITY,
            max_memory_bytes: f64::INFINITY,
            allow_large: true,
        }
    }
}

/// The estimated work of a command.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Work {
    /// Simulated samples, all passes [-].
    pub samples: f64,
    /// Bytes to be written [bytes].
    pub output_bytes: f64,
    /// Peak working memory [bytes].
    pub memory_bytes: f64,
    /// How the estimate was made (shown in the refusal).
    pub detail: String,
}

/// Bytes in human units: `1.5 GiB`.
pub fn fmt_bytes(b: f64) -> String {
    let units = ["bytes", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"];
    let mut v = b;
    let mut u = 0;
    while v >= 1024.0 && u + 1 < units.len() {
        v /= 1024.0;
        u += 1;
    }
    if u == 0 {
        format!("{} bytes", fmt_num(b))
    } else {
        format!("{v:.1} {}", units[u])
    }
}

/// Refuses work over the budget, with the estimate.
pub fn check_budget(work: &Work, budget: &Budget) -> Result<(), Violation> {
    let raise = if budget.allow_large {
        String::new()
    } else {
        " or pass --allow-large".to_string()
    };
    if work.samples.is_nan() || work.samples > budget.max_samples {
        return Err(Violation::new(
            "run.max_samples",
            &["road.length", "run.speed", "run.sample_rate"],
            format!(
                "the command would simulate {} samples ({}), more than the budget of {}; raise \
                 [run] max_samples{raise}",
                fmt_estimate(work.samples),
                work.detail,
                fmt_num(budget.max_samples)
            ),
        ));
    }
    if work.output_bytes.is_nan() || work.output_bytes > budget.max_output_bytes {
        return Err(Violation::new(
            "--allow-large",
            &["road.length", "run.speed", "run.sample_rate"],
            format!(
                "the command would write about {} ({}), more than the output budget of {}; \
                 shorten the road, lower the sample rate, write fewer time histories{raise}",
                fmt_bytes(work.output_bytes),
                work.detail,
                fmt_bytes(budget.max_output_bytes)
            ),
        ));
    }
    if work.memory_bytes.is_nan() || work.memory_bytes > budget.max_memory_bytes {
        return Err(Violation::new(
            "--allow-large",
            &["road.length", "road.spacing", "road.n_min"],
            format!(
                "the command would need about {} of memory ({}), more than the budget of {}; \
                 shorten the road or coarsen road.spacing{raise}",
                fmt_bytes(work.memory_bytes),
                work.detail,
                fmt_bytes(budget.max_memory_bytes)
            ),
        ));
    }
    Ok(())
}

/// Grid points of the road, `length / spacing + 1` [-].
pub fn grid_points(road: &RoadParams) -> f64 {
    (road.length / road.spacing).ceil() + 1.0
}

/// Points per tile of the road's default tiling (the road itself when it is one tile) [-].
pub fn tile_points(road: &RoadParams) -> f64 {
    let t = Tiling::for_band(road.psd.n_min, road.spacing).tile_points as f64;
    t.min(grid_points(road))
}

/// Working memory of streaming the road (two tiles alive) [bytes].
pub fn stream_memory(road: &RoadParams) -> f64 {
    2.0 * tile_points(road) * TILE_POINT_BYTES
}

/// Working memory of a road held in memory (the `road` command) [bytes].
pub fn in_memory_road(road: &RoadParams) -> f64 {
    grid_points(road) * ROAD_POINT_BYTES + stream_memory(road)
}

// ---------------------------------------------------------------------------------------------
// Results

/// A result that came out non-finite: the stage, the quantity and the inputs behind it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("stage `{stage}`: {what} is {value}, not a finite number; it comes from {inputs}")]
pub struct NonFinite {
    /// The stage that produced it (`modes`, `simulate`, `fatigue`, `rainflow`, ...).
    pub stage: &'static str,
    /// The quantity (`damage at location R1`, `pseudo damage`).
    pub what: String,
    /// The value (NaN or infinite).
    pub value: f64,
    /// The inputs that caused it (keys, file and column).
    pub inputs: String,
}

/// Checks a result before it is written.
pub fn finite(
    stage: &'static str,
    what: impl FnOnce() -> String,
    value: f64,
    inputs: impl FnOnce() -> String,
) -> Result<f64, NonFinite> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(NonFinite {
            stage,
            what: what(),
            value,
            inputs: inputs(),
        })
    }
}

// ---------------------------------------------------------------------------------------------
// Wiring: the scenario, the pipeline's stages, their results

use crate::error::Error;
use crate::scenario::Scenario;

/// Front-to-rear axle distance of the scenario's truck, `a + b + L/2` [m].
pub fn axle_spread(v: &VehicleParams) -> f64 {
    v.cg_to_front_axle + v.cg_to_balance_shaft + 0.5 * v.tandem_spacing
}

/// The cross checks of a scenario whose values are each in range ([`check_road`],
/// [`check_vehicle`], [`check_run`]); `Scenario::from_toml` calls it.
pub fn check_scenario(scn: &Scenario) -> Result<(), Violation> {
    check_road(&scn.road)?;
    let modes = check_vehicle(&scn.vehicle)?;
    check_run(
        &scn.road,
        &modes,
        scn.run.speed,
        scn.run.sample_rate,
        axle_spread(&scn.vehicle),
    )?;
    Ok(())
}

impl Scenario {
    /// A plausibility violation as an error: a scenario key with its line, or a command-line
    /// option (`--allow-large`).
    pub fn violation_error(&self, v: Violation) -> Error {
        if v.key.starts_with("--") {
            Error::option(&v.key, v.message)
        } else {
            self.config_error(&v.key, v.message)
        }
    }

    /// The budget of the scenario: `[run] max_samples` and the default output and memory
    /// budgets; `allow_large` (`--allow-large`) lifts them all.
    pub fn budget(&self, allow_large: bool) -> Budget {
        if allow_large {
            Budget::unlimited()
        } else {
            Budget {
                max_samples: self.run.max_samples,
                ..Budget::default()
            }
        }
    }
}

/// The work of a stage, for [`estimate`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// `road`: the road (held, or streamed when long), its grid and wheel inputs written
    /// when `files`.
    Road {
        /// Whether `road.csv` and `wheel_inputs.csv` are written.
        files: bool,
    },
    /// `simulate` over the scenario's road (streamed), loads written when `files`.
    Simulate {
        /// Whether the loads time history is written.
        files: bool,
    },
    /// `psd`: two passes over the road (held, or streamed when long).
    Psd,
    /// `run`: two passes (the scenario's road and the comparison road), files by `[output]`.
    Run,
    /// `study`: one pass per case.
    Study {
        /// Number of cases.
        cases: usize,
    },
}

/// The estimated work of `stage` on `p`'s scenario.
pub fn estimate(p: &crate::Pipeline, stage: Stage) -> Work {
    let s = p.scenario();
    let n = p.samples() as f64;
    let est = p.output_estimate();
    // A held road is generated once and shared; a streamed one (long roads, see
    // `RoadMemory`) keeps two tiles per concurrent pass (two passes in `psd` and `run`).
    let streamed = p.streams_road();
    let road_mem = |passes: f64| {
        if streamed {
            passes * stream_memory(&s.road)
        } else {
            in_memory_road(&s.road)
        }
    };
    let (samples, output, memory, what) = match stage {
        Stage::Road { files } => (
            if files { n } else { 0.0 },
            if files { est.road_bytes as f64 } else { 0.0 },
            road_mem(1.0),
            "road",
        ),
        Stage::Simulate { files } => (
            n,
            if files { est.loads_bytes as f64 } else { 0.0 },
            stream_memory(&s.road),
            "simulate",
        ),
        Stage::Psd => (2.0 * n, 0.0, road_mem(2.0), "psd"),
        Stage::Run => (2.0 * n, est.total() as f64, road_mem(2.0), "run"),
        Stage::Study { cases } => {
            // Each job in flight may hold its location table's loads for the screened
            // assessment (`LifeAccumulator::for_weakest`; six channels for the built-in
            // tables), at most MAX_HELD_LOAD_VALUES of them.
            let jobs = rayon::current_num_threads().min(cases).max(1) as f64;
            let held = (6.0 * n).min(crate::life::MAX_HELD_LOAD_VALUES as f64) * 8.0;
            (
                cases as f64 * n,
                0.0,
                in_memory_road(&s.road) + jobs * held,
                "study",
            )
        }
    };
    Work {
        samples,
        output_bytes: output,
        memory_bytes: memory,
        detail: format!(
            "{what}: {} samples per pass = (road.length {} m - axle spread and contact length) / run.speed {} m/s x run.sample_rate {} Hz; {} grid points of road.spacing {} m",
            fmt_estimate(n),
            fmt_num(s.road.length),
            fmt_num(s.run.speed),
            fmt_num(s.run.sample_rate),
            fmt_estimate(grid_points(&s.road)),
            fmt_num(s.road.spacing)
        ),
    }
}

/// Refuses a result with a NaN or infinite damage, residue share or life, naming the
/// location; `inputs` names what it came from.
pub fn check_lives(
    stage: &'static str,
    lives: &[crate::LocationLife],
    inputs: impl Fn() -> String,
) -> Result<(), NonFinite> {
    for l in lives {
        for (what, v) in [
            ("damage", l.damage),
            ("residue share", l.residue_share),
            ("lowest stress", l.min_stress_pa),
            ("highest stress", l.max_stress_pa),
        ] {
            finite(
                stage,
                || {
                    format!(
                        "the {what} at location `{}`",
                        crate::bounded::quote(&l.location)
                    )
                },
                v,
                &inputs,
            )?;
        }
    }
    Ok(())
}

/// Refuses channel statistics with a NaN or infinite value (the simulation overflowed).
pub fn check_channels(
    stage: &'static str,
    channels: &crate::NamedStats,
    inputs: impl Fn() -> String,
) -> Result<(), NonFinite> {
    for (name, c) in &channels.0 {
        for (what, v) in [
            ("mean", c.mean),
            ("RMS", c.rms),
            ("min", c.min),
            ("max", c.max),
        ] {
            finite(stage, || format!("the {what} of `{name}`"), v, &inputs)?;
        }
    }
    Ok(())
}

/// Maps an error of the vehicle simulators: a time step the contact simulator cannot take
/// names `run.sample_rate` (or the time column of the wheel-input file), a chattering contact
/// names the tire damping; anything else is internal.
pub fn simulation_error(
    scn: &Scenario,
    table: Option<&std::path::Path>,
    e: vehicle::VehicleError,
) -> Error {
    use vehicle::VehicleError as V;
    match &e {
        V::Numerical(m) if m.contains("time step") || m.contains("sample rate") => match table {
            Some(p) => Error::input_at(
                p,
                None,
                Some("t_s"),
                format!("stage `simulate`: {e}: the file's time step is too long for this truck"),
            ),
            None => scn.config_error(
                "run.sample_rate",
                format!(
                    "stage `simulate`: {e} ({} Hz)",
                    fmt_num(scn.run.sample_rate)
                ),
            ),
        },
        V::ContactChatter { .. } => scn.config_error(
            "run.contact",
            format!(
                "stage `simulate`: {e}; the tire damping is too high for the axle masses \
                 (vehicle.*_axle.tire_damping, vehicle.*_axle.mass), or use run.contact = \"linear\""
            ),
        ),
        V::NonFiniteInput { .. } => match table {
            Some(p) => Error::input(p, format!("stage `simulate`: {e}")),
            None => scn.config_error("road", format!("stage `simulate`: {e}")),
        },
        _ => Error::internal_from("simulation", e),
    }
}

// ---------------------------------------------------------------------------------------------
// Docs

/// Marker lines around the generated table in `docs/reliability.md`.
pub const DOCS_BEGIN: &str =
    "<!-- ranges: generated by haulsim::plausibility::ranges_markdown; do not edit -->";
/// End marker.
pub const DOCS_END: &str = "<!-- ranges: end -->";

/// The range table and the cross checks as Markdown (the text between the markers of
/// `docs/reliability.md`).
pub fn ranges_markdown() -> String {
    let mut s = String::new();
    s.push_str("| key | valid range | unit | reason |\n|---|---|---|---|\n");
    for r in RANGES {
        s.push_str(&format!(
            "| `{}` | {}{}, {}] | {} | {} |\n",
            r.key,
            if r.min_exclusive { "(" } else { "[" },
            fmt_num(r.min),
            fmt_num(r.max),
            r.unit,
            r.reason.replace('|', "/")
        ));
    }
    s.push_str("\nValues of data-file columns:\n\n| file | column | valid range | unit | reason |\n|---|---|---|---|---|\n");
    for r in COLUMN_RANGES {
        s.push_str(&format!(
            "| {} | `{}` | [{}, {}] | {} | {} |\n",
            r.file,
            r.column,
            fmt_num(r.min),
            fmt_num(r.max),
            r.unit,
            r.reason
        ));
    }
    s.push_str("\nChecks that involve several values:\n\n| keys | rule |\n|---|---|\n");
    for (k, rule) in RULES {
        s.push_str(&format!("| {k} | {rule} |\n"));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_has_unique_keys_and_sane_bounds() {
        assert_eq!(RANGES.len(), 58);
        for (i, r) in RANGES.iter().enumerate() {
            assert!(!r.key.is_empty(), "entry {i} empty");
            assert!(
                r.min.is_finite() && r.max.is_finite() && r.min < r.max,
                "{}",
                r.key
            );
            assert!(!r.reason.is_empty() && !r.unit.is_empty(), "{}", r.key);
            assert!(
                RANGES[i + 1..].iter().all(|o| o.key != r.key),
                "duplicate {}",
                r.key
            );
        }
    }

    #[test]
    fn every_default_is_in_range_and_every_key_has_a_range() {
        let t: toml::Table = crate::scenario::DEFAULT_SCENARIO_TOML.parse().unwrap();
        check_toml(&t).expect("defaults in range");
        // Every numeric key of the template (commented-out keys included) has a range.
        let mut keys = Vec::new();
        let mut table = String::new();
        for line in crate::scenario::DEFAULT_SCENARIO_TOML.lines() {
            let l = line.trim_start_matches('#').trim();
            if let Some(h) = l.strip_prefix('[') {
                table = h.split(']').next().unwrap_or("").to_string();
                continue;
            }
            if let Some((k, rest)) = l.split_once(" = ") {
                let k = k.trim();
                let v = rest.split('#').next().unwrap_or("").trim();
                if k.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
                    && !table.is_empty()
                    // `[fatigue.details.<name>]` is an example of a user-named table;
                    // `build_fatigue` checks its categories (10-1000 MPa).
                    && !table.starts_with("fatigue.details.")
                    && v.parse::<f64>().is_ok()
                    && k != "seed"
                {
                    keys.push(format!("{table}.{k}"));
                }
            }
        }
        assert!(keys.len() > 40, "{keys:?}");
        for k in &keys {
            assert!(range_of(k).is_some(), "no range for {k}");
        }
    }

    #[test]
    fn docs_table_equals_the_code_table() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/reliability.md");
        let doc = std::fs::read_to_string(path).expect("docs/reliability.md");
        if std::env::var_os("HAULSIM_BLESS").is_some() {
            let begin = doc.find(DOCS_BEGIN).expect("begin marker") + DOCS_BEGIN.len();
            let end = doc.find(DOCS_END).expect("end marker");
            let new = format!(
                "{}\n\n{}\n{}",
                &doc[..begin],
                ranges_markdown().trim(),
                &doc[end..]
            );
            std::fs::write(path, new).expect("write docs/reliability.md");
            return;
        }
        let begin = doc.find(DOCS_BEGIN).expect("begin marker") + DOCS_BEGIN.len();
        let end = doc.find(DOCS_END).expect("end marker");
        assert_eq!(
            doc[begin..end].trim(),
            ranges_markdown().trim(),
            "docs/reliability.md is out of date: paste ranges_markdown() between the markers"
        );
    }

    #[test]
    fn out_of_range_values_name_key_value_and_range() {
        let e = check_toml_text("[road.bosses]\nsection_length = 1e12\n").unwrap_err();
        assert_eq!(e.key, "road.bosses.section_length");
        assert!(
            e.message.contains("1e12 m") && e.message.contains("[1, 10000] m"),
            "{e}"
        );
        let e = check_toml_text("[vehicle.front_axle]\nmass = 1e308\n").unwrap_err();
        assert_eq!(e.key, "vehicle.front_axle.mass");
        assert!(e.message.contains("1e308 kg"), "{e}");
        let e = check_toml_text("[road]\nn_min = 1e-300\n").unwrap_err();
        assert!(e.message.contains("1e-300"), "{e}");
        let e = check_toml_text("[run]\nsample_rate = nan\n").unwrap_err();
        assert_eq!(e.key, "run.sample_rate");
        // Integers are numbers too; keys without a range and non-numbers pass.
        assert!(check_toml_text("[run]\nspeed = 100\n").is_err());
        assert!(check_toml_text("[road]\nseed = 5\nclass = \"C\"\n").is_ok());
        assert!(check_toml_text("[road\n").is_ok());
    }

    #[test]
    fn column_ranges_match_by_prefix_and_suffix() {
        assert!(check_column_value("loads", "FSA_N", 1e6).is_ok());
        let e = check_column_value("loads", "FSA_N", 1e300).unwrap_err();
        assert!(e.contains("1e300 N") && e.contains("[-1e9, 1e9] N"), "{e}");
        assert!(check_column_value("loads", "contact1", 7.0).is_ok());
        assert!(check_column_value("wheel inputs", "q3_m", 11.0).is_err());
        assert!(check_column_value("wheel inputs", "dq3_mps", 11.0).is_ok());
        assert!(check_column_value("location table", "FSA_Pa_per_N", 1e308).is_err());
        assert!(check_column_value("location table", "x_m", -5.0).is_ok());
        assert!(check_column_value("rainflow", "x", 1e300).is_ok());
    }

    #[test]
    fn fmt_num_is_short() {
        assert_eq!(fmt_num(1e12), "1e12");
        assert_eq!(fmt_num(1e-300), "1e-300");
        assert_eq!(fmt_num(30.0), "30");
        assert_eq!(fmt_num(0.24), "0.24");
        assert_eq!(fmt_num(f64::NAN), "NaN");
        assert!(fmt_num(1.0 / 3.0).len() <= 12);
    }

    #[test]
    fn cross_checks_of_the_defaults_pass() {
        let road = RoadParams::default();
        check_road(&road).unwrap();
        let modes = check_vehicle(&VehicleParams::default()).unwrap();
        let f = check_run(&road, &modes, 2.78, 200.0, 3.8 + 1.35).unwrap();
        // 3000 m - 0.2 m - 5.15 m at 2.78 m/s and 200 Hz.
        let want = ((3000.0 - 0.2 - 5.15) * 200.0 / 2.78_f64).floor() + 1.0;
        assert_eq!(f.samples, want);
    }

    #[test]
    fn section_longer_than_the_road_is_refused() {
        let mut road = RoadParams {
            length: 300.0,
            ..RoadParams::default()
        };
        road.bosses.section_length = 1000.0;
        let e = check_road(&road).unwrap_err();
        assert_eq!(e.key, "road.bosses.section_length");
        assert!(e.message.contains("longer than the road"), "{e}");
        road.bosses.height = 0.0;
        check_road(&road).unwrap();
    }

    #[test]
    fn soft_springs_and_coarse_sample_rates_are_refused() {
        let mut v = VehicleParams::default();
        v.front_axle.tire_stiffness = 1e4;
        let e = check_vehicle(&v).unwrap_err();
        assert_eq!(e.key, "vehicle.front_axle.tire_stiffness");
        let mut v = VehicleParams::default();
        v.rear_axle.spring_stiffness = 1e3;
        assert_eq!(
            check_vehicle(&v).unwrap_err().key,
            "vehicle.rear_axle.spring_stiffness"
        );
        let road = RoadParams::default();
        let modes = check_vehicle(&VehicleParams::default()).unwrap();
        let e = check_run(&road, &modes, 2.78, 100.0, 5.15).unwrap_err();
        assert_eq!(e.key, "run.sample_rate");
        assert!(e.message.contains("highest natural frequency"), "{e}");
        let e = check_run(&road, &modes, 60.0, 150.0, 5.15).unwrap_err();
        assert!(e.message.contains("road band"), "{e}");
    }

    #[test]
    fn budgets_refuse_with_the_estimate() {
        let w = Work {
            samples: 1e12,
            output_bytes: 0.0,
            memory_bytes: 0.0,
            detail: "x".into(),
        };
        let e = check_budget(&w, &Budget::default()).unwrap_err();
        assert_eq!(e.key, "run.max_samples");
        assert!(
            e.message.contains("1.00e12") && e.message.contains("--allow-large"),
            "{e}"
        );
        check_budget(&w, &Budget::unlimited()).unwrap();
        let w = Work {
            output_bytes: 1e12,
            ..Work::default()
        };
        let e = check_budget(&w, &Budget::default()).unwrap_err();
        assert!(e.message.contains("931.3 GiB"), "{e}");
    }

    #[test]
    fn non_finite_results_name_stage_and_inputs() {
        let e = finite(
            "rainflow",
            || "pseudo damage".into(),
            f64::INFINITY,
            || "x.csv column `x`".into(),
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "stage `rainflow`: pseudo damage is inf, not a finite number; it comes from x.csv column `x`"
        );
    }
}
