//! The study (the paper's Fig. 9 done with replicates): any grid of scenario keys
//! (`[study] axes`), a reference case, `seeds` replicate road seeds per case, statistics over
//! the seeds, and shards for clusters.
//!
//! The *jobs* of a study are its cases (the reference first, then every combination of the
//! axes' values, the first axis slowest) times its replicates (replicate j drives road seed
//! [`replicate_seed`]`(road.seed, j)` in every case, so the cases of one replicate share
//! their random tracks). Job k is case k / seeds, replicate k % seeds. Jobs run in parallel
//! (rayon) and are collected by index, so the rows are bit-identical for any thread count;
//! a shard `i/n` runs the contiguous jobs `(i-1) k / n .. i k / n` of the k jobs, and
//! [`merge_shards`] joins the shards' rows into exactly the rows of the unsharded run.

use std::ops::Range;
use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::Serialize;

use crate::error::{Error, Result};
use crate::life::{LocationLife, csv_text, ranked};
use crate::progress::Progress;
use crate::scenario::{Scenario, get_dotted, replicate_seed, set_dotted};
use crate::sim_stage::SimReport;
use crate::study_stats::{
    BOOTSTRAP_RESAMPLES, LineFit, line_fit, mean, mean_ci95, median, pearson, pearson_bootstrap,
    std_dev,
};

/// Frame loads whose peaks each row reports.
pub const PEAK_CHANNELS: [&str; 6] = ["FSA_N", "FSB_N", "FSC_N", "FSD_N", "FCH_N", "FDH_N"];

/// The paper's correlations of life with the boss-length ratio per boss height (its Fig. 9):
/// (H [m], r).
pub const PAPER_CORRELATIONS: [(f64, f64); 4] = [
    (0.04, 0.9639),
    (0.08, 0.9776),
    (0.12, 0.9841),
    (0.15, 0.9859),
];

/// The paper's reported lives for H = 0.12 m: (ratio [-], life [km]).
pub const PAPER_POINTS_H012: [(f64, f64); 2] = [(0.06, 1.391e6), (0.24, 9.212e5)];

/// One case of a study.
#[derive(Debug, Clone, Serialize)]
pub struct StudyCase {
    /// Index in the case list (the reference, when there is one, is case 0).
    pub index: usize,
    /// Whether this is the reference case.
    pub reference: bool,
    /// `key = value` of the overrides, e.g. `road.bosses.height = 0.04, road.bosses.ratio = 0.06`.
    pub label: String,
    /// The overrides of the base scenario.
    #[serde(skip)]
    pub sets: Vec<(String, toml::Value)>,
    /// The case scenario's value of every axis key (the reference's too).
    #[serde(skip)]
    pub axis_values: Vec<toml::Value>,
}

impl StudyCase {
    /// The value of axis `a` as a number, if it is one.
    pub fn axis_number(&self, a: usize) -> Option<f64> {
        match self.axis_values.get(a)? {
            toml::Value::Float(f) => Some(*f),
            toml::Value::Integer(i) => Some(*i as f64),
            _ => None,
        }
    }
}

/// The cases and jobs of a study, every case scenario validated up front.
#[derive(Debug, Clone)]
pub struct StudyPlan {
    /// The axis keys, in order.
    pub axes: Vec<String>,
    /// The cases.
    pub cases: Vec<StudyCase>,
    /// Replicates per case.
    pub seeds: usize,
    base: Scenario,
}

fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        toml::Value::Float(f) => format!("{f}"),
        other => other.to_string(),
    }
}

impl StudyPlan {
    /// The plan of `base`'s `[study]`. Every case scenario is built and validated here, so a
    /// bad axis value fails before any work, naming the case and the key.
    pub fn new(base: &Scenario) -> Result<StudyPlan> {
        let st = &base.study;
        let mut sets_list: Vec<(bool, Vec<(String, toml::Value)>)> = Vec::new();
        if !st.reference.is_empty() {
            sets_list.push((true, st.reference.clone()));
        }
        let mut combos: Vec<Vec<(String, toml::Value)>> = vec![Vec::new()];
        for axis in &st.axes {
            let mut next = Vec::new();
            for c in &combos {
                for v in &axis.values {
                    let mut c = c.clone();
                    c.push((axis.key.clone(), v.clone()));
                    next.push(c);
                }
            }
            combos = next;
        }
        sets_list.extend(combos.into_iter().map(|c| (false, c)));
        let axes: Vec<String> = st.axes.iter().map(|a| a.key.clone()).collect();
        let mut cases = Vec::new();
        for (index, (reference, sets)) in sets_list.into_iter().enumerate() {
            let label = sets
                .iter()
                .map(|(k, v)| format!("{k} = {}", value_text(v)))
                .collect::<Vec<_>>()
                .join(", ");
            let mut case = StudyCase {
                index,
                reference,
                label,
                sets,
                axis_values: Vec::new(),
            };
            let scn = case_scenario(base, &case, 0)?;
            let table = scn.resolved_table();
            case.axis_values = axes
                .iter()
                .map(|k| {
                    get_dotted(&table, k)
                        .cloned()
                        .unwrap_or(toml::Value::Float(f64::NAN))
                })
                .collect();
            cases.push(case);
        }
        Ok(StudyPlan {
            axes,
            cases,
            seeds: st.seeds,
            base: base.clone(),
        })
    }

    /// Number of jobs (cases x seeds).
    pub fn jobs(&self) -> usize {
        self.cases.len() * self.seeds
    }

    /// The base scenario.
    pub fn base(&self) -> &Scenario {
        &self.base
    }

    /// The scenario of job `k`.
    pub fn job_scenario(&self, k: usize) -> Result<Scenario> {
        case_scenario(&self.base, &self.cases[k / self.seeds], k % self.seeds)
    }

    /// The reference case, if the study has one.
    pub fn reference(&self) -> Option<&StudyCase> {
        self.cases.first().filter(|c| c.reference)
    }

    /// Whether the grid is the paper's: boss height, then boss-length ratio.
    pub fn is_paper_grid(&self) -> bool {
        self.axes.len() == 2
            && self.axes[0] == "road.bosses.height"
            && self.axes[1] == "road.bosses.ratio"
    }
}

/// The scenario of `case`, replicate `j`: the base's resolved scenario without `[study]`,
/// with the case's overrides and the replicate's road seed.
fn case_scenario(base: &Scenario, case: &StudyCase, j: usize) -> Result<Scenario> {
    let mut table = base.resolved_table();
    table.remove("study");
    for (k, v) in &case.sets {
        set_dotted(&mut table, k, v.clone());
    }
    let seed0 = get_dotted(&table, "road.seed")
        .and_then(|v| v.as_integer())
        .unwrap_or(base.road.seed as i64) as u64;
    let seed = replicate_seed(seed0, j);
    set_dotted(&mut table, "road.seed", toml::Value::Integer(seed as i64));
    let text = toml::to_string(&table)
        .map_err(|e| Error::internal(format!("cannot write a study case scenario: {e}")))?;
    let origin = if case.reference {
        format!("{}, study reference case ({})", base.origin(), case.label)
    } else {
        format!("{}, study case {}", base.origin(), case.label)
    };
    Scenario::from_toml(&text, &origin)
}

/// `--shard i/n`: the i-th (1-based) of n contiguous slices of the jobs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
pub struct Shard {
    /// Slice number, 1..=count.
    pub index: usize,
    /// Number of slices.
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = Error;
    fn from_str(s: &str) -> Result<Shard> {
        let bad = |why: &str| {
            Error::option(
                "--shard",
                format!("expected i/n with 1 <= i <= n (e.g. 2/8), got \"{s}\": {why}"),
            )
        };
        let (i, n) = s.split_once('/').ok_or_else(|| bad("no '/'"))?;
        let i: usize = i
            .trim()
            .parse()
            .map_err(|_| bad("i is not a whole number"))?;
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| bad("n is not a whole number"))?;
        if n == 0 {
            return Err(bad("n must be at least 1"));
        }
        if i == 0 || i > n {
            return Err(bad("i must be between 1 and n"));
        }
        Ok(Shard { index: i, count: n })
    }
}

impl Shard {
    /// The jobs of this slice of `jobs`.
    pub fn range(&self, jobs: usize) -> Range<usize> {
        ((self.index - 1) * jobs / self.count)..(self.index * jobs / self.count)
    }
}

/// One job's result: a row of `study.csv`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StudyRow {
    /// Case index.
    pub case: usize,
    /// Replicate index, 0-based.
    pub replicate: usize,
    /// Road seed of the job.
    pub seed: u64,
    /// The weakest location (shortest life).
    pub weakest_location: String,
    /// Its region.
    pub weakest_region: String,
    /// Its life [km] (infinite: no damage).
    pub weakest_life_km: f64,
    /// Its damage over the run [-].
    pub weakest_damage: f64,
    /// Wheel lift-offs (flights, or negative-load events with the linear model) [-].
    pub lift_off_events: usize,
    /// Largest share of the run time a wheel spent off the ground [-].
    pub lift_off_share: f64,
    /// Lowest total tire load [N].
    pub min_tire_load_n: f64,
    /// Peak |dynamic load| of [`PEAK_CHANNELS`] [N].
    pub peak_n: Vec<f64>,
}

impl StudyRow {
    pub(crate) fn new(
        case: usize,
        replicate: usize,
        seed: u64,
        lives: &[LocationLife],
        pass: &SimReport,
    ) -> StudyRow {
        let w = ranked(lives).first().map(|l| (*l).clone());
        let share = match &pass.contact_per_wheel {
            Some(cs) => cs.iter().map(|c| c.airborne_share).fold(0.0, f64::max),
            None => {
                let mut per = [0.0f64; 6];
                for l in &pass.lift_off {
                    if l.wheel < 6 {
                        per[l.wheel] += l.duration_s;
                    }
                }
                per.iter().fold(0.0f64, |a, b| a.max(*b)) / pass.duration_s.max(f64::MIN_POSITIVE)
            }
        };
        StudyRow {
            case,
            replicate,
            seed,
            weakest_location: w.as_ref().map_or(String::new(), |l| l.location.clone()),
            weakest_region: w.as_ref().map_or(String::new(), |l| l.region.clone()),
            weakest_life_km: w.as_ref().map_or(f64::INFINITY, |l| l.life_km),
            weakest_damage: w.as_ref().map_or(0.0, |l| l.damage),
            lift_off_events: pass.lift_off_count(),
            lift_off_share: share,
            min_tire_load_n: pass.min_total_tire_load_n(),
            peak_n: PEAK_CHANNELS
                .iter()
                .map(|c| {
                    pass.channels
                        .get(c)
                        .map_or(f64::NAN, |s| s.min.abs().max(s.max.abs()))
                })
                .collect(),
        }
    }
}

/// Runs the jobs `range` of `plan` in parallel (collected by index); the budget of
/// `allow_large` is checked for all of them together first.
pub fn run_jobs(
    plan: &StudyPlan,
    range: Range<usize>,
    allow_large: bool,
    progress: &dyn Progress,
) -> Result<Vec<StudyRow>> {
    let base = crate::Pipeline::new(plan.base.clone())?.with_budget(plan.base.budget(allow_large));
    base.check_work(crate::plausibility::Stage::Study { cases: range.len() })?;
    progress.begin("study", range.len() as u64);
    let rows: Vec<Result<StudyRow>> = range
        .into_par_iter()
        .map(|k| {
            let scn = plan.job_scenario(k)?;
            let budget = scn.budget(allow_large);
            let p = crate::Pipeline::new(scn)?.with_budget(budget);
            let r = p.study_pass(
                k / plan.seeds,
                k % plan.seeds,
                &plan.cases[k / plan.seeds].label,
            );
            progress.inc(1);
            r
        })
        .collect();
    progress.end();
    rows.into_iter().collect()
}

/// Shortest round-trip text of a number (ryu), `inf`, `-inf` or `NaN`.
fn num(v: f64) -> String {
    if v.is_finite() {
        ryu::Buffer::new().format_finite(v).to_string()
    } else {
        format!("{v}")
    }
}

fn unit_suffix(key: &str) -> String {
    match crate::plausibility::range_of(key).map(|r| r.unit) {
        Some(u) if !u.is_empty() && u != "-" => {
            format!("_{}", u.replace('/', "p").replace(['^', ' ', '*'], ""))
        }
        _ => String::new(),
    }
}

/// The column name of an axis: the dotted key with its unit (`road.bosses.height_m`).
pub fn axis_column(key: &str) -> String {
    format!("{key}{}", unit_suffix(key))
}

/// The header of `study.csv`.
pub fn rows_header(plan: &StudyPlan) -> String {
    let mut h = vec![
        "case".to_string(),
        "reference".into(),
        "replicate".into(),
        "seed".into(),
    ];
    h.extend(plan.axes.iter().map(|k| csv_text(&axis_column(k))));
    h.extend(
        [
            "weakest_location",
            "weakest_region",
            "weakest_life_km",
            "log10_life_km",
            "weakest_damage",
            "lift_off_events",
            "lift_off_share",
            "min_tire_load_N",
        ]
        .map(String::from),
    );
    h.extend(PEAK_CHANNELS.iter().map(|c| format!("peak_{c}")));
    h.join(",") + "\n"
}

/// Rows of `study.csv` (no header): numbers in shortest round-trip notation, so that
/// [`parse_rows`] reads back exactly these values.
pub fn rows_csv(plan: &StudyPlan, rows: &[StudyRow]) -> String {
    let mut s = String::new();
    for r in rows {
        let c = &plan.cases[r.case];
        let mut f = vec![
            r.case.to_string(),
            c.reference.to_string(),
            r.replicate.to_string(),
            r.seed.to_string(),
        ];
        f.extend(c.axis_values.iter().map(|v| csv_text(&value_text(v))));
        f.push(csv_text(&r.weakest_location));
        f.push(csv_text(&r.weakest_region));
        f.push(num(r.weakest_life_km));
        f.push(num(r.weakest_life_km.log10()));
        f.push(num(r.weakest_damage));
        f.push(r.lift_off_events.to_string());
        f.push(num(r.lift_off_share));
        f.push(num(r.min_tire_load_n));
        f.extend(r.peak_n.iter().map(|v| num(*v)));
        s.push_str(&f.join(","));
        s.push('\n');
    }
    s
}

/// The type an axis column has in `study.parquet`, from the axis' values over all cases:
/// INT64 when every value is a TOML integer, DOUBLE when every value is a number, BOOLEAN
/// when every value is a boolean, otherwise UTF-8 text (the text of `study.csv`).
fn axis_values_column(plan: &StudyPlan, a: usize, rows: &[StudyRow]) -> haulsim_io::ColumnValues {
    use haulsim_io::ColumnValues as V;
    let values: Vec<&toml::Value> = rows
        .iter()
        .map(|r| &plan.cases[r.case].axis_values[a])
        .collect();
    let all = |f: fn(&toml::Value) -> bool| values.iter().all(|v| f(v));
    if all(|v| v.is_integer()) {
        V::Int64(values.iter().filter_map(|v| v.as_integer()).collect())
    } else if all(|v| v.is_integer() || v.is_float()) {
        V::Double(
            values
                .iter()
                .map(|v| match v {
                    toml::Value::Integer(i) => *i as f64,
                    toml::Value::Float(f) => *f,
                    _ => f64::NAN,
                })
                .collect(),
        )
    } else if all(|v| v.is_bool()) {
        V::Boolean(values.iter().filter_map(|v| v.as_bool()).collect())
    } else {
        V::Utf8(values.iter().map(|v| value_text(v)).collect())
    }
}

/// The columns of `study.parquet`: those of `study.csv` ([`rows_header`], same names and
/// order, same values), typed: `case`, `replicate`, `lift_off_events` INT64, `seed` unsigned
/// INT64, `reference` BOOLEAN, the location and region UTF-8 text, the axes as
/// [`axis_values_column`] says, every other column DOUBLE (`inf` and `NaN` kept).
pub fn rows_columns(plan: &StudyPlan, rows: &[StudyRow]) -> Vec<haulsim_io::TypedColumn> {
    use haulsim_io::{ColumnValues as V, TypedColumn as C};
    let ints = |f: fn(&StudyRow) -> usize| V::Int64(rows.iter().map(|r| f(r) as i64).collect());
    let text = |f: fn(&StudyRow) -> &str| V::Utf8(rows.iter().map(|r| f(r).to_string()).collect());
    let dbl = |f: &dyn Fn(&StudyRow) -> f64| V::Double(rows.iter().map(f).collect());
    let mut cols = vec![
        C::new("case", ints(|r| r.case)),
        C::new(
            "reference",
            V::Boolean(rows.iter().map(|r| plan.cases[r.case].reference).collect()),
        ),
        C::new("replicate", ints(|r| r.replicate)),
        C::new("seed", V::UInt64(rows.iter().map(|r| r.seed).collect())),
    ];
    for (a, k) in plan.axes.iter().enumerate() {
        cols.push(C::new(axis_column(k), axis_values_column(plan, a, rows)));
    }
    cols.extend([
        C::new("weakest_location", text(|r| &r.weakest_location)),
        C::new("weakest_region", text(|r| &r.weakest_region)),
        C::new("weakest_life_km", dbl(&|r| r.weakest_life_km)),
        C::new("log10_life_km", dbl(&|r| r.weakest_life_km.log10())),
        C::new("weakest_damage", dbl(&|r| r.weakest_damage)),
        C::new("lift_off_events", ints(|r| r.lift_off_events)),
        C::new("lift_off_share", dbl(&|r| r.lift_off_share)),
        C::new("min_tire_load_N", dbl(&|r| r.min_tire_load_n)),
    ]);
    for (i, c) in PEAK_CHANNELS.iter().enumerate() {
        cols.push(C::new(format!("peak_{c}"), dbl(&|r| r.peak_n[i])));
    }
    cols
}

/// The footer metadata of `study.parquet`: [`crate::file_metadata`] of the study's base
/// scenario (kind `study`; nothing of the command line or the shards, so that a merge writes
/// the unsharded run's bytes) and the columns' units and descriptions.
fn rows_metadata(plan: &StudyPlan) -> haulsim_io::Metadata {
    let mut columns = serde_json::Map::new();
    let mut put = |name: String, unit: &str, description: String| {
        columns.insert(
            name,
            serde_json::json!({"unit": unit, "description": description}),
        );
    };
    put(
        "case".into(),
        "-",
        "case index (0: the reference, when there is one)".into(),
    );
    put(
        "reference".into(),
        "-",
        "whether the case is the reference".into(),
    );
    put("replicate".into(), "-", "replicate index, 0-based".into());
    put("seed".into(), "-", "road seed of the job".into());
    for k in &plan.axes {
        let unit = crate::plausibility::range_of(k).map_or("", |r| r.unit);
        put(axis_column(k), unit, format!("the case's value of {k}"));
    }
    put(
        "weakest_location".into(),
        "",
        "location with the shortest life".into(),
    );
    put("weakest_region".into(), "", "its region".into());
    put(
        "weakest_life_km".into(),
        "km",
        "its life (inf: no damage)".into(),
    );
    put(
        "log10_life_km".into(),
        "-",
        "log10 of the life in km".into(),
    );
    put(
        "weakest_damage".into(),
        "-",
        "its damage over the run".into(),
    );
    put("lift_off_events".into(), "-", "wheel lift-offs".into());
    put(
        "lift_off_share".into(),
        "-",
        "largest share of the run time a wheel spent off the ground".into(),
    );
    put(
        "min_tire_load_N".into(),
        "N",
        "lowest total tire load".into(),
    );
    for c in PEAK_CHANNELS {
        put(
            format!("peak_{c}"),
            "N",
            format!("peak |dynamic load| of {c}"),
        );
    }
    let mut m = crate::table_sink::file_metadata(&plan.base, "study");
    m.set(
        crate::table_sink::COLUMNS_KEY,
        serde_json::Value::Object(columns).to_string(),
    );
    m
}

/// `study.parquet` ([`rows_columns`] with [`rows_metadata`]) as bytes.
pub fn rows_parquet(plan: &StudyPlan, rows: &[StudyRow]) -> Result<Vec<u8>> {
    let mut bytes = Vec::new();
    haulsim_io::write_columns(
        &mut bytes,
        Path::new("study.parquet"),
        &rows_columns(plan, rows),
        &rows_metadata(plan),
        &haulsim_io::ParquetOptions::default(),
    )
    .map_err(crate::table_sink::io_error)?;
    Ok(bytes)
}

/// Reads rows written by [`rows_csv`] (with the header of [`rows_header`]) from `path`.
pub fn parse_rows(plan: &StudyPlan, path: &Path) -> Result<Vec<StudyRow>> {
    let text = crate::input::read_text(path, 1 << 30, "a study.csv of a shard", "")?;
    let mut lines = text.lines();
    let header = lines.next().unwrap_or("");
    if format!("{header}\n") != rows_header(plan) {
        return Err(Error::input(
            path,
            format!(
                "the header does not match this scenario's study: expected {}",
                rows_header(plan).trim_end()
            ),
        ));
    }
    let a = plan.axes.len();
    let mut rows = Vec::new();
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(true)
        .from_reader(text.as_bytes());
    for (i, rec) in rdr.records().enumerate() {
        let line = i + 2;
        let rec = rec.map_err(|e| Error::input_at(path, Some(line), None, e.to_string()))?;
        let field = |j: usize| rec.get(j).unwrap_or("");
        let bad = |col: &str| {
            Error::input_at(
                path,
                Some(line),
                Some(col),
                format!(
                    "cannot read the value \"{}\"",
                    rec.iter().collect::<Vec<_>>().join(",")
                ),
            )
        };
        let int = |j: usize, col: &str| field(j).parse::<u64>().map_err(|_| bad(col));
        let flt = |j: usize, col: &str| field(j).parse::<f64>().map_err(|_| bad(col));
        let o = 4 + a;
        rows.push(StudyRow {
            case: int(0, "case")? as usize,
            replicate: int(2, "replicate")? as usize,
            seed: int(3, "seed")?,
            weakest_location: field(o).to_string(),
            weakest_region: field(o + 1).to_string(),
            weakest_life_km: flt(o + 2, "weakest_life_km")?,
            weakest_damage: flt(o + 4, "weakest_damage")?,
            lift_off_events: int(o + 5, "lift_off_events")? as usize,
            lift_off_share: flt(o + 6, "lift_off_share")?,
            min_tire_load_n: flt(o + 7, "min_tire_load_N")?,
            peak_n: (0..PEAK_CHANNELS.len())
                .map(|c| flt(o + 8 + c, "peak"))
                .collect::<Result<_>>()?,
        });
    }
    Ok(rows)
}

// ---------------------------------------------------------------------------------------------
// Statistics

/// Statistics of one case over its seeds (`study_summary.csv`).
#[derive(Debug, Clone, Serialize)]
pub struct CaseSummary {
    /// Case index.
    pub case: usize,
    /// Whether it is the reference case.
    pub reference: bool,
    /// Its overrides.
    pub label: String,
    /// The values of the axis keys.
    pub axis_values: Vec<String>,
    /// Replicates [-].
    pub seeds: usize,
    /// Mean of log10(life [km]) over the seeds.
    pub mean_log10_life: f64,
    /// Sample standard deviation of log10 life.
    pub sd_log10_life: f64,
    /// Lower bound of the 95 % Student-t confidence interval of the mean log10 life.
    pub ci95_low_log10_life: f64,
    /// Upper bound.
    pub ci95_high_log10_life: f64,
    /// Median of log10 life.
    pub median_log10_life: f64,
    /// 10^mean log10 life: the geometric mean life [km].
    pub geometric_mean_life_km: f64,
    /// The region that is weakest in most seeds (first in table order on a tie).
    pub weakest_region: String,
    /// Share of the seeds in which it is the weakest [-].
    pub weakest_region_share: f64,
    /// Mean over seeds of the largest airborne share of a wheel [-].
    pub mean_lift_off_share: f64,
}

/// Correlation of life with the trend axis in one group of cases (per H in the paper).
#[derive(Debug, Clone, Serialize)]
pub struct Trend {
    /// The group: the values of the other axes (`road.bosses.height = 0.04`).
    pub group: String,
    /// The first axis' value of the group, if numeric (H [m]).
    pub group_value: Option<f64>,
    /// The trend axis' values (the ratios).
    pub x: Vec<f64>,
    /// Pearson r of the mean life with x [-].
    pub pearson_life: f64,
    /// Its 95 % bootstrap interval (low, high).
    pub pearson_life_ci95: (f64, f64),
    /// Pearson r of the mean log10 life with x [-].
    pub pearson_log_life: f64,
    /// Its 95 % bootstrap interval (low, high).
    pub pearson_log_life_ci95: (f64, f64),
    /// The range of r on life over single seeds (min, max): what one realization shows.
    pub single_seed_range: (f64, f64),
    /// The paper's r for this height, if it has one.
    pub paper_r: Option<f64>,
}

/// Fits of life against the first axis (H) at one value of the trend axis (ratio).
#[derive(Debug, Clone, Serialize)]
pub struct HeightFit {
    /// The trend axis' value (`road.bosses.ratio = 0.06`).
    pub at: String,
    /// The first axis' values (H [m]).
    pub x: Vec<f64>,
    /// log10 life = a + b H.
    pub exponential: LineFit,
    /// log10 life = a + b log10 H (power law).
    pub power_law: LineFit,
    /// life = a + b ln H (the paper's "logarithmic"), life = geometric mean [km].
    pub logarithmic: LineFit,
}

/// The verdict on the paper's two claims (only for the paper's grid).
#[derive(Debug, Clone, Serialize)]
pub struct Verdict {
    /// "Life is linear in the ratio with r = 0.96-0.99": holds at every height.
    pub linear_in_ratio: bool,
    /// "Life is logarithmic in H": R^2 of life = a + b ln H >= 0.95 at every ratio.
    pub logarithmic_in_height: bool,
    /// The statements with their numbers.
    pub lines: Vec<String>,
}

/// The study's result (`summary.json`'s `study`, `study_summary.csv`, the printed summary).
#[derive(Debug, Clone, Serialize)]
pub struct StudyResult {
    /// Axis keys.
    pub axes: Vec<String>,
    /// Replicates per case.
    pub seeds: usize,
    /// Bootstrap resamples of the correlation intervals.
    pub bootstrap_resamples: usize,
    /// Per case.
    pub cases: Vec<CaseSummary>,
    /// Per group (per H).
    pub trends: Vec<Trend>,
    /// Per trend value (per ratio).
    pub fits: Vec<HeightFit>,
    /// The paper's claims, for the paper's grid.
    pub verdict: Option<Verdict>,
}

impl StudyResult {
    /// The statistics of `rows` (every job of `plan`, in job order).
    pub fn new(plan: &StudyPlan, rows: &[StudyRow]) -> StudyResult {
        let n = plan.seeds;
        let per_case: Vec<&[StudyRow]> = (0..plan.cases.len())
            .map(|c| &rows[c * n..(c + 1) * n])
            .collect();
        let logs = |c: usize| -> Vec<f64> {
            per_case[c]
                .iter()
                .map(|r| r.weakest_life_km.log10())
                .collect()
        };
        let cases: Vec<CaseSummary> = plan
            .cases
            .iter()
            .map(|c| {
                let l = logs(c.index);
                let (m, lo, hi) = mean_ci95(&l);
                let mut regions: Vec<(String, usize)> = Vec::new();
                for r in per_case[c.index] {
                    match regions.iter_mut().find(|x| x.0 == r.weakest_region) {
                        Some(x) => x.1 += 1,
                        None => regions.push((r.weakest_region.clone(), 1)),
                    }
                }
                let best = regions
                    .iter()
                    .fold(None::<&(String, usize)>, |b, x| match b {
                        Some(b) if b.1 >= x.1 => Some(b),
                        _ => Some(x),
                    })
                    .cloned()
                    .unwrap_or_default();
                CaseSummary {
                    case: c.index,
                    reference: c.reference,
                    label: c.label.clone(),
                    axis_values: c.axis_values.iter().map(value_text).collect(),
                    seeds: n,
                    mean_log10_life: m,
                    sd_log10_life: std_dev(&l),
                    ci95_low_log10_life: lo,
                    ci95_high_log10_life: hi,
                    median_log10_life: median(&l),
                    geometric_mean_life_km: 10f64.powf(m),
                    weakest_region: best.0,
                    weakest_region_share: best.1 as f64 / n as f64,
                    mean_lift_off_share: mean(
                        &per_case[c.index]
                            .iter()
                            .map(|r| r.lift_off_share)
                            .collect::<Vec<_>>(),
                    ),
                }
            })
            .collect();
        // Trends: group the grid cases by every axis but the second; x = the second axis.
        let mut trends = Vec::new();
        let mut fits = Vec::new();
        let grid: Vec<&StudyCase> = plan.cases.iter().filter(|c| !c.reference).collect();
        let trend_axis = if plan.axes.len() >= 2 { 1 } else { 0 };
        let numeric = |a: usize| {
            grid.iter()
                .all(|c| c.axis_number(a).is_some_and(f64::is_finite))
        };
        if !plan.axes.is_empty() && numeric(trend_axis) {
            let groups = group_by(&grid, trend_axis, plan);
            for (gi, (label, members)) in groups.iter().enumerate() {
                let x: Vec<f64> = members
                    .iter()
                    .filter_map(|c| c.axis_number(trend_axis))
                    .collect();
                if x.len() < 3 {
                    continue;
                }
                let life: Vec<Vec<f64>> = members
                    .iter()
                    .map(|c| {
                        per_case[c.index]
                            .iter()
                            .map(|r| r.weakest_life_km)
                            .collect()
                    })
                    .collect();
                let log: Vec<Vec<f64>> = members.iter().map(|c| logs(c.index)).collect();
                let seed = crate::scenario::splitmix64(plan.base.road.seed.wrapping_add(gi as u64));
                let (r, lo, hi) = pearson_bootstrap(&x, &life, BOOTSTRAP_RESAMPLES, seed);
                let (rl, llo, lhi) = pearson_bootstrap(&x, &log, BOOTSTRAP_RESAMPLES, seed ^ 1);
                let single: Vec<f64> = (0..n)
                    .map(|j| pearson(&x, &life.iter().map(|v| v[j]).collect::<Vec<_>>()))
                    .filter(|v| v.is_finite())
                    .collect();
                let group_value = if trend_axis == 1 {
                    members[0].axis_number(0)
                } else {
                    None
                };
                let paper_r = match (plan.is_paper_grid(), group_value) {
                    (true, Some(h)) => PAPER_CORRELATIONS
                        .iter()
                        .find(|p| (p.0 - h).abs() < 1e-12)
                        .map(|p| p.1),
                    _ => None,
                };
                trends.push(Trend {
                    group: label.clone(),
                    group_value,
                    x,
                    pearson_life: r,
                    pearson_life_ci95: (lo, hi),
                    pearson_log_life: rl,
                    pearson_log_life_ci95: (llo, lhi),
                    single_seed_range: (
                        single.iter().copied().fold(f64::INFINITY, f64::min),
                        single.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                    ),
                    paper_r,
                });
            }
        }
        // Fits of life against the first axis, per value of the others.
        if plan.axes.len() >= 2
            && numeric(0)
            && grid
                .iter()
                .all(|c| c.axis_number(0).is_some_and(|h| h > 0.0))
        {
            for (label, members) in group_by(&grid, 0, plan) {
                let h: Vec<f64> = members.iter().filter_map(|c| c.axis_number(0)).collect();
                if h.len() < 3 {
                    continue;
                }
                let ml: Vec<f64> = members
                    .iter()
                    .map(|c| cases[c.index].mean_log10_life)
                    .collect();
                let gm: Vec<f64> = ml.iter().map(|m| 10f64.powf(*m)).collect();
                let lh10: Vec<f64> = h.iter().map(|v| v.log10()).collect();
                let lhe: Vec<f64> = h.iter().map(|v| v.ln()).collect();
                fits.push(HeightFit {
                    at: label,
                    x: h.clone(),
                    exponential: line_fit(&h, &ml),
                    power_law: line_fit(&lh10, &ml),
                    logarithmic: line_fit(&lhe, &gm),
                });
            }
        }
        let verdict = plan.is_paper_grid().then(|| verdict(&trends, &fits, n));
        StudyResult {
            axes: plan.axes.clone(),
            seeds: n,
            bootstrap_resamples: BOOTSTRAP_RESAMPLES,
            cases,
            trends,
            fits,
            verdict,
        }
    }

    /// `study_summary.csv`: one row per case.
    pub fn summary_csv(&self) -> String {
        let mut h = vec!["case".to_string(), "reference".into()];
        h.extend(self.axes.iter().map(|k| csv_text(&axis_column(k))));
        h.extend(
            [
                "seeds",
                "mean_log10_life_km",
                "sd_log10_life_km",
                "ci95_low_log10_life_km",
                "ci95_high_log10_life_km",
                "median_log10_life_km",
                "geometric_mean_life_km",
                "weakest_region",
                "weakest_region_share",
                "mean_lift_off_share",
            ]
            .map(String::from),
        );
        let mut s = h.join(",") + "\n";
        for c in &self.cases {
            let mut f = vec![c.case.to_string(), c.reference.to_string()];
            f.extend(c.axis_values.iter().map(|v| csv_text(v)));
            f.push(c.seeds.to_string());
            for v in [
                c.mean_log10_life,
                c.sd_log10_life,
                c.ci95_low_log10_life,
                c.ci95_high_log10_life,
                c.median_log10_life,
                c.geometric_mean_life_km,
            ] {
                f.push(num(v));
            }
            f.push(csv_text(&c.weakest_region));
            f.push(num(c.weakest_region_share));
            f.push(num(c.mean_lift_off_share));
            s.push_str(&f.join(","));
            s.push('\n');
        }
        s
    }

    /// `study_trends.csv`: the correlation per group, next to the paper's.
    pub fn trends_csv(&self) -> String {
        let mut s = String::from(
            "group,pearson_life,pearson_life_ci95_low,pearson_life_ci95_high,pearson_log10_life,pearson_log10_life_ci95_low,pearson_log10_life_ci95_high,single_seed_min,single_seed_max,paper_r\n",
        );
        for t in &self.trends {
            s.push_str(&format!(
                "{},{},{},{},{},{},{},{},{},{}\n",
                csv_text(&t.group),
                num(t.pearson_life),
                num(t.pearson_life_ci95.0),
                num(t.pearson_life_ci95.1),
                num(t.pearson_log_life),
                num(t.pearson_log_life_ci95.0),
                num(t.pearson_log_life_ci95.1),
                num(t.single_seed_range.0),
                num(t.single_seed_range.1),
                t.paper_r.map_or(String::new(), num)
            ));
        }
        s
    }
}

fn group_by<'a>(
    grid: &[&'a StudyCase],
    skip: usize,
    plan: &StudyPlan,
) -> Vec<(String, Vec<&'a StudyCase>)> {
    let mut groups: Vec<(String, Vec<&StudyCase>)> = Vec::new();
    for c in grid {
        let label = plan
            .axes
            .iter()
            .enumerate()
            .filter(|(a, _)| *a != skip)
            .map(|(a, k)| format!("{k} = {}", value_text(&c.axis_values[a])))
            .collect::<Vec<_>>()
            .join(", ");
        match groups.iter_mut().find(|g| g.0 == label) {
            Some(g) => g.1.push(c),
            None => groups.push((label, vec![*c])),
        }
    }
    groups
}

/// The |r| interval of a bootstrap interval of r.
fn abs_interval((lo, hi): (f64, f64)) -> (f64, f64) {
    if lo > 0.0 || hi < 0.0 {
        (lo.abs().min(hi.abs()), lo.abs().max(hi.abs()))
    } else {
        (0.0, lo.abs().max(hi.abs()))
    }
}

/// A bootstrap interval for the printed summary: `lo<sep>hi`, or a word when it is undefined
/// (one seed: nothing to resample; the CSV keeps the empty value as NaN).
fn interval_text(ci: (f64, f64), sep: &str) -> String {
    if ci.0.is_finite() && ci.1.is_finite() {
        format!("{:+.4}{sep}{:+.4}", ci.0, ci.1)
    } else {
        "n/a (one seed)".to_string()
    }
}

/// [`interval_text`] in brackets: `[lo, hi]`.
fn bracketed(ci: (f64, f64)) -> String {
    if ci.0.is_finite() && ci.1.is_finite() {
        format!("[{}]", interval_text(ci, ", "))
    } else {
        interval_text(ci, ", ")
    }
}

fn verdict(trends: &[Trend], fits: &[HeightFit], seeds: usize) -> Verdict {
    let mut lines = Vec::new();
    let mut linear = !trends.is_empty();
    for t in trends {
        let (lo, hi) = abs_interval(t.pearson_life_ci95);
        let Some(p) = t.paper_r else { continue };
        let ok = t.pearson_life.abs() >= p || (lo <= p && p <= hi);
        linear &= ok;
        lines.push(format!(
            "{}: r(life, ratio) = {:+.4} (95 % bootstrap {}; single seeds {:+.3} .. {:+.3}), paper {p:.4}: {}",
            t.group,
            t.pearson_life,
            interval_text(t.pearson_life_ci95, " .. "),
            t.single_seed_range.0,
            t.single_seed_range.1,
            if ok { "consistent" } else { "not consistent" }
        ));
    }
    let sign = if trends.iter().all(|t| t.pearson_life < 0.0) {
        "life falls as the ratio grows"
    } else if trends.iter().all(|t| t.pearson_life > 0.0) {
        "life grows with the ratio"
    } else {
        "the sign of the trend differs between heights"
    };
    lines.insert(
        0,
        format!(
            "claim 1, life linear in the boss-length ratio with |r| = 0.96-0.99: {} on {seeds} seed(s) per case ({sign}; |r| counts as consistent when it reaches the paper's or the paper's lies in the bootstrap interval of |r|)",
            if trends.iter().all(|t| t.paper_r.is_none()) {
                "CANNOT BE JUDGED on this grid (no height of the paper's with a trend over the ratio)"
            } else if linear {
                "HOLDS"
            } else {
                "DOES NOT HOLD"
            }
        ),
    );
    let min_log = fits
        .iter()
        .map(|f| f.logarithmic.r2)
        .fold(f64::INFINITY, f64::min);
    let min_pow = fits
        .iter()
        .map(|f| f.power_law.r2)
        .fold(f64::INFINITY, f64::min);
    let min_exp = fits
        .iter()
        .map(|f| f.exponential.r2)
        .fold(f64::INFINITY, f64::min);
    let logarithmic = !fits.is_empty() && min_log >= 0.95;
    if fits.is_empty() {
        lines.push(
            "claim 2, life logarithmic in H (life = a + b ln H): CANNOT BE JUDGED on this grid (it needs several heights at a ratio)"
                .to_string(),
        );
    } else {
        lines.push(format!(
            "claim 2, life logarithmic in H (life = a + b ln H): {}: R^2 >= {min_log:.4} over the ratios (criterion R^2 >= 0.95); power law log10 life = a + b log10 H: R^2 >= {min_pow:.4}; exponential log10 life = a + b H: R^2 >= {min_exp:.4}",
            if logarithmic { "HOLDS" } else { "DOES NOT HOLD" }
        ));
    }
    for f in fits {
        lines.push(format!(
            "  {}: ln fit R^2 {:.4}, power law R^2 {:.4} (exponent {:.3}), exponential R^2 {:.4}",
            f.at, f.logarithmic.r2, f.power_law.r2, f.power_law.slope, f.exponential.r2
        ));
    }
    Verdict {
        linear_in_ratio: linear,
        logarithmic_in_height: logarithmic,
        lines,
    }
}

impl std::fmt::Display for StudyResult {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "life of the weakest location over {} seed(s) per case (log10 of km; 95 % Student-t interval of the mean):",
            self.seeds
        )?;
        writeln!(
            f,
            "{:<52} {:>9} {:>19} {:>9} {:>11}  weakest region (share)",
            "case", "mean", "95 % CI", "median", "life [km]"
        )?;
        for c in &self.cases {
            let label = if c.reference {
                format!("reference: {}", c.label)
            } else {
                c.label.clone()
            };
            writeln!(
                f,
                "{:<52} {:>9.4} {:>19} {:>9.4} {:>11.4e}  {} ({:.0} %)",
                label,
                c.mean_log10_life,
                if c.ci95_low_log10_life.is_finite() && c.ci95_high_log10_life.is_finite() {
                    format!(
                        "{:.4}..{:.4}",
                        c.ci95_low_log10_life, c.ci95_high_log10_life
                    )
                } else {
                    "n/a (one seed)".to_string()
                },
                c.median_log10_life,
                c.geometric_mean_life_km,
                c.weakest_region,
                100.0 * c.weakest_region_share
            )?;
        }
        if !self.trends.is_empty() {
            writeln!(
                f,
                "correlation of life with {} (bootstrap over seeds, {} resamples):",
                self.axes.get(1).unwrap_or(&self.axes[0]),
                self.bootstrap_resamples
            )?;
            for t in &self.trends {
                writeln!(
                    f,
                    "  {}: r(life) = {:+.4} {}, r(log10 life) = {:+.4} {}{}",
                    t.group,
                    t.pearson_life,
                    bracketed(t.pearson_life_ci95),
                    t.pearson_log_life,
                    bracketed(t.pearson_log_life_ci95),
                    t.paper_r
                        .map_or(String::new(), |p| format!(", paper {p:.4}"))
                )?;
            }
        }
        if let Some(v) = &self.verdict {
            writeln!(f, "the paper's claims on these replicates:")?;
            for l in &v.lines {
                writeln!(f, "  {l}")?;
            }
        }
        write!(
            f,
            "lift-off share: largest share of the run a wheel is off the ground (unilateral contact), or below zero load (linear)"
        )
    }
}

/// `shard.json`: which slice of which study a shard directory holds.
#[derive(Debug, Clone, Serialize, serde::Deserialize, PartialEq)]
pub struct ShardInfo {
    /// The slice.
    pub shard: Shard,
    /// Its jobs [start, end).
    pub jobs: (usize, usize),
    /// Jobs of the whole study.
    pub total_jobs: usize,
    /// SHA-256 of the resolved scenario (with `[study]`).
    pub scenario_sha256: String,
    /// haulsim version that ran it.
    pub haulsim_version: String,
}

/// A shard read back for [`merge_shards`].
#[derive(Debug)]
pub struct ShardData {
    /// Its directory.
    pub dir: PathBuf,
    /// `shard.json`.
    pub info: ShardInfo,
    /// Its rows.
    pub rows: Vec<StudyRow>,
}

/// Reads the shard directories and joins them: every shard must come from the same
/// scenario (its `scenario.toml`) and the same slicing, and the slices 1..n must all be
/// there once. Returns the plan and all rows in job order; any problem is an input error
/// naming the directory (nothing is merged).
pub fn merge_shards(dirs: &[PathBuf]) -> Result<(StudyPlan, Vec<StudyRow>)> {
    if dirs.is_empty() {
        return Err(Error::option(
            "merge",
            "expected at least one shard directory",
        ));
    }
    let mut plan: Option<StudyPlan> = None;
    let mut shards: Vec<ShardData> = Vec::new();
    for d in dirs {
        let info_path = d.join("shard.json");
        let text = crate::input::read_text(
            &info_path,
            1 << 20,
            "shard.json of a `study --shard` directory",
            "",
        )?;
        let info: ShardInfo = serde_json::from_str(&text)
            .map_err(|e| Error::input(&info_path, format!("not a shard description: {e}")))?;
        let scn_path = d.join("scenario.toml");
        let scn = Scenario::from_file(&scn_path)?;
        if scn.content_hash() != info.scenario_sha256 {
            return Err(Error::input(
                &scn_path,
                "does not match the scenario_sha256 of shard.json beside it",
            ));
        }
        if let Some(first) = shards.first() {
            if info.scenario_sha256 != first.info.scenario_sha256 {
                return Err(Error::input(
                    &scn_path,
                    format!(
                        "a shard of another scenario (sha256 {}…) than {} (sha256 {}…): shards of different studies cannot be merged",
                        &info.scenario_sha256[..12],
                        first.dir.display(),
                        &first.info.scenario_sha256[..12]
                    ),
                ));
            }
            if info.shard.count != first.info.shard.count
                || info.total_jobs != first.info.total_jobs
            {
                return Err(Error::input(
                    &info_path,
                    format!(
                        "shard {}/{} does not belong to the {} shards of {}",
                        info.shard.index,
                        info.shard.count,
                        first.info.shard.count,
                        first.dir.display()
                    ),
                ));
            }
        }
        if plan.is_none() {
            plan = Some(StudyPlan::new(&scn)?);
        }
        let p = plan.as_ref().ok_or_else(|| Error::internal("no plan"))?;
        if p.jobs() != info.total_jobs
            || info.shard.range(info.total_jobs) != (info.jobs.0..info.jobs.1)
        {
            return Err(Error::input(
                &info_path,
                "its job range does not match its scenario's study",
            ));
        }
        if let Some(dup) = shards
            .iter()
            .find(|s| s.info.shard.index == info.shard.index)
        {
            return Err(Error::input(
                &info_path,
                format!(
                    "shard {}/{} is given twice (also {})",
                    info.shard.index,
                    info.shard.count,
                    dup.dir.display()
                ),
            ));
        }
        let rows = parse_rows(p, &d.join("study.csv"))?;
        let want: Vec<(usize, usize)> = (info.jobs.0..info.jobs.1)
            .map(|k| (k / p.seeds, k % p.seeds))
            .collect();
        let got: Vec<(usize, usize)> = rows.iter().map(|r| (r.case, r.replicate)).collect();
        if want != got {
            return Err(Error::input(
                d.join("study.csv"),
                format!(
                    "expected the rows of jobs {}..{} ({} rows), found {} rows that do not match",
                    info.jobs.0,
                    info.jobs.1,
                    want.len(),
                    rows.len()
                ),
            ));
        }
        shards.push(ShardData {
            dir: d.clone(),
            info,
            rows,
        });
    }
    let plan = plan.ok_or_else(|| Error::internal("no plan"))?;
    let n = shards[0].info.shard.count;
    let missing: Vec<String> = (1..=n)
        .filter(|i| !shards.iter().any(|s| s.info.shard.index == *i))
        .map(|i| format!("{i}/{n}"))
        .collect();
    if !missing.is_empty() {
        return Err(Error::input(
            &shards[0].dir,
            format!(
                "missing shard(s) {}: a merge needs all {n} slices",
                missing.join(", ")
            ),
        ));
    }
    shards.sort_by_key(|s| s.info.shard.index);
    let rows: Vec<StudyRow> = shards.into_iter().flat_map(|s| s.rows).collect();
    Ok((plan, rows))
}

/// Writes a shard's files into `out`: `study.csv` (its rows), `shard.json` and the
/// resolved `scenario.toml` that [`merge_shards`] checks.
pub fn write_shard(
    out: &crate::OutputDir,
    plan: &StudyPlan,
    shard: Shard,
    range: Range<usize>,
    rows: &[StudyRow],
) -> Result<()> {
    out.write(
        "study.csv",
        (rows_header(plan) + &rows_csv(plan, rows)).as_bytes(),
    )?;
    out.write("scenario.toml", plan.base.resolved_toml().as_bytes())?;
    let info = ShardInfo {
        shard,
        jobs: (range.start, range.end),
        total_jobs: plan.jobs(),
        scenario_sha256: plan.base.content_hash(),
        haulsim_version: crate::provenance::VERSION.to_string(),
    };
    let text =
        serde_json::to_string_pretty(&info).map_err(|e| Error::internal_from("shard.json", e))?;
    out.write("shard.json", (text + "\n").as_bytes())
}

/// Writes the files of a whole study into `out` from all its rows (in job order): the
/// same files, byte for byte, whether the rows come from one process or from
/// [`merge_shards`] (only `summary.json` and `report.html` carry the command line).
pub fn write_study(
    out: &crate::OutputDir,
    plan: &StudyPlan,
    rows: &[StudyRow],
    provenance: crate::Provenance,
) -> Result<StudyResult> {
    if rows.len() != plan.jobs() {
        return Err(Error::internal(format!(
            "{} study rows for {} jobs",
            rows.len(),
            plan.jobs()
        )));
    }
    let r = StudyResult::new(plan, rows);
    let scn = &plan.base;
    out.write("scenario.toml", scn.resolved_toml().as_bytes())?;
    out.write(
        "study.csv",
        (rows_header(plan) + &rows_csv(plan, rows)).as_bytes(),
    )?;
    out.write("study.parquet", &rows_parquet(plan, rows)?)?;
    out.write("study_summary.csv", r.summary_csv().as_bytes())?;
    out.write("study_trends.csv", r.trends_csv().as_bytes())?;
    let caption = format!("haulsim study: {}", scn.id());
    crate::study_png(&r, plan, &out.path("study.png"), &caption)?;
    let svg = crate::study_svg(&r, plan, &caption)?;
    out.write("study.svg", svg.as_bytes())?;
    let mut summary = crate::Summary::new(provenance);
    summary.study = Some(r.clone());
    let json = summary.to_json();
    out.write("summary.json", json.as_bytes())?;
    let html = crate::report::study_html(&summary, plan, &r, &svg)?;
    out.write("report.html", html.as_bytes())?;
    Ok(r)
}
