//! `haulsim`: from a road to a truck-frame fatigue life.
//!
//! A thin front end: it parses arguments, builds the sinks (CSV files, plots) the scenario's
//! `[output]` asks for, calls the `haulsim` pipeline, prints the summaries, and exits with
//! the error's exit code (0 ok, 2 bad input, 1 internal failure, 3 output failure).

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Mutex;

use clap::{Parser, Subcommand};
use haulsim::{
    Error, FileFormat, LoadsPlot, OutputDir, Pipeline, Progress, Provenance, RecordSink, RunSinks,
    Scenario, SelectColumns, Summary, WheelInput, WheelTable,
};
use indicatif::{ProgressBar, ProgressStyle};

#[derive(Parser)]
#[command(
    name = "haulsim",
    version,
    about = "Road to truck-frame fatigue life: ISO 8608 roads with long-waved bosses, the 11-DOF dump truck, frame loads, rainflow and Miner damage",
    long_about = None
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Lift the work budgets ([run] max_samples, 16 GiB of output, 2 GiB of memory, 64 MiB location tables): run work that would otherwise be refused up front.
    #[arg(long, global = true)]
    allow_large: bool,
    /// Override a scenario key: --set road.bosses.height=0.12 (repeatable; the value is TOML: 0.12, true, "B", or a bare word as a string; unknown keys and wrong types are errors).
    #[arg(long = "set", global = true, value_name = "KEY=VALUE")]
    sets: Vec<String>,
}

/// Overrides of the scenario's `[output]` keys for the commands that write time histories.
#[derive(clap::Args, Debug, Default)]
struct OutputFlags {
    /// Format of the loads time history, overriding `[output] time_histories`: csv (loads.csv), parquet (loads.parquet), rpc3 (loads.rsp, 16-bit) or none (lives, statistics and PSDs need no stored history).
    #[arg(long, value_name = "FMT")]
    time_histories: Option<String>,
    /// Format of the road grid and the wheel inputs, overriding `[output] road_files`: csv, parquet, rpc3 (wheel_inputs.rsp; the grid as road.parquet) or none.
    #[arg(long, value_name = "FMT")]
    road_files: Option<String>,
    /// Loads channels to write, comma-separated, overriding `[output] channels` (t_s is always first), e.g. --channels FSA_N,FSB_N,FCH_N.
    #[arg(long, value_name = "A,B,...", value_delimiter = ',')]
    channels: Option<Vec<String>>,
}

impl OutputFlags {
    /// The scenario with the flags applied; a bad value is an input error naming the flag.
    fn apply(&self, mut scn: Scenario) -> Result<Scenario, Error> {
        let format = |flag: &str, v: &str| {
            FileFormat::from_name(v).ok_or_else(|| {
                Error::option(
                    flag,
                    format!(
                        "unknown format \"{v}\", expected one of {}",
                        FileFormat::names().join(", ")
                    ),
                )
            })
        };
        if let Some(v) = &self.time_histories {
            scn.output.time_histories = format("--time-histories", v)?;
        }
        if let Some(v) = &self.road_files {
            scn.output.road_files = format("--road-files", v)?;
        }
        if let Some(list) = &self.channels {
            scn.output.channels = haulsim::OutputParams::channel_list(list)
                .map_err(|m| Error::option("--channels", m))?;
        }
        Ok(scn)
    }
}

#[derive(Subcommand)]
enum Command {
    /// Print the full default scenario (TOML), with a comment and unit on every key.
    Config,
    /// Generate the road: road.csv, wheel_inputs.csv (or .parquet/.rsp by [output] road_files), road.png and a check against the targets.
    Road {
        /// Scenario file (TOML); the embedded default when absent.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Output directory (replaced as a whole when the command succeeds).
        #[arg(long, default_value = "haulsim-out")]
        out: PathBuf,
        #[command(flatten)]
        output: OutputFlags,
    },
    /// Natural frequencies, damping ratios and dominant DOFs of the truck.
    Modes {
        /// Scenario file (TOML).
        #[arg(long)]
        config: Option<PathBuf>,
        /// Print one JSON object (matrices, state space with load outputs C_out, D_out, modes) instead of the table.
        #[arg(long)]
        json: bool,
    },
    /// Drive the truck over the scenario's road (or given wheel inputs): loads.csv (or .parquet/.rsp), summary.json, loads.png.
    Simulate {
        /// Scenario file (TOML).
        #[arg(long)]
        config: Option<PathBuf>,
        /// Wheel inputs (t_s, q1_m..q6_m, optional dq1_mps..dq6_mps) instead of the road: .csv, .parquet or .rsp (RPC-III).
        #[arg(long)]
        wheel_inputs: Option<PathBuf>,
        /// Output directory (replaced as a whole when the command succeeds).
        #[arg(long, default_value = "haulsim-out")]
        out: PathBuf,
        /// Compute the summary only; do not write the time history.
        #[arg(long)]
        stats_only: bool,
        #[command(flatten)]
        output: OutputFlags,
    },
    /// PSDs of Fd1, front axle and balance-shaft seat accelerations: class B road vs the long-waved road (the paper's Fig. 8).
    Psd {
        /// Scenario file (TOML).
        #[arg(long)]
        config: Option<PathBuf>,
        /// Output directory (replaced as a whole when the command succeeds).
        #[arg(long, default_value = "haulsim-out")]
        out: PathBuf,
    },
    /// Rainflow-count one signal (a CSV column or a 1-D float32/float64 .npy) per ASTM E1049-85.
    Rainflow {
        /// Input: a CSV file or a .npy file (1-D float32 or float64, either byte order).
        #[arg(long)]
        input: PathBuf,
        /// CSV column, by header name or 1-based number; required when the file has more than one column.
        #[arg(long)]
        column: Option<String>,
        /// The CSV has no header line (without this flag a first row of numbers is taken as data).
        #[arg(long)]
        no_header: bool,
        /// Residue rule: half (ASTM), repeated (ISO 12110-2), discard.
        #[arg(long, default_value = "half")]
        residue: String,
        /// Write the cycles (range,mean,count) to this file (with a FILE.json provenance sidecar) instead of stdout.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print one JSON summary instead of the cycles.
        #[arg(long)]
        summary: bool,
        /// Slope k of the pseudo-damage sum(count * range^k).
        #[arg(long, default_value_t = 5.0)]
        slope: f64,
    },
    /// Damage and life in km at frame locations from a loads file (.csv, .parquet or .rsp).
    Fatigue {
        /// Loads written by `simulate` or `run`: .csv, .parquet or .rsp (RPC-III).
        #[arg(long)]
        loads: PathBuf,
        /// Location table CSV (default: the scenario's, else the built-in side-rail table).
        #[arg(long)]
        locations: Option<PathBuf>,
        /// Scenario file (TOML): S-N curve, residue, mean stress, static loads.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Output directory (replaced as a whole when the command succeeds).
        #[arg(long, default_value = "haulsim-out")]
        out: PathBuf,
    },
    /// The study of [study] (default: the paper's Fig. 9, 4 heights x 4 ratios + the random road alone, 10 seeds): study.csv, study.parquet, study_summary.csv, study.png, report.html.
    Study {
        /// Scenario file (TOML) with its [study] grid; the embedded default when absent.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Output directory (replaced as a whole when the command succeeds).
        #[arg(long, default_value = "haulsim-out")]
        out: PathBuf,
        /// Run only slice i of n of the case x seed jobs (e.g. 3/8) and write its rows for `haulsim merge`.
        #[arg(long, value_name = "I/N")]
        shard: Option<String>,
    },
    /// Join the directories of `study --shard i/n` (all n slices of one scenario) into the files of the unsharded study.
    Merge {
        /// Shard directories.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output directory (replaced as a whole when the command succeeds).
        #[arg(long, default_value = "haulsim-out")]
        out: PathBuf,
    },
    /// The frame FE model ([frame] file or the built-in 6x4 frame): frame.png with its regions, mass and CG against the truck, modes, worst unit-load stress per region, locations.csv.
    Frame {
        /// Scenario file (TOML): [frame] file and torsion, the truck to compare with.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Output directory (replaced as a whole when the command succeeds).
        #[arg(long, default_value = "haulsim-out")]
        out: PathBuf,
        /// Print the solved model as one JSON object (nodes, members, sections, masses, modes_hz, cases) instead of the report.
        #[arg(long)]
        json: bool,
    },
    /// The whole chain: road, simulation, loads, PSDs, fatigue life (the README's main command).
    Run {
        /// Scenario file (TOML); the embedded default when absent.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Output directory (replaced as a whole when the command succeeds).
        #[arg(long, default_value = "haulsim-out")]
        out: PathBuf,
        #[command(flatten)]
        output: OutputFlags,
    },
}

/// Progress bars on stderr (hidden when stderr is not a terminal).
struct Bars {
    bar: Mutex<Option<ProgressBar>>,
}

impl Bars {
    fn new() -> Bars {
        Bars {
            bar: Mutex::new(None),
        }
    }
}

impl Progress for Bars {
    fn begin(&self, stage: &str, total: u64) {
        let pb = ProgressBar::new(total);
        if let Ok(style) = ProgressStyle::with_template(
            "{prefix:>10} [{bar:40}] {percent:>3}% {elapsed_precise} eta {eta}",
        ) {
            pb.set_style(style.progress_chars("=> "));
        }
        pb.set_prefix(stage.to_string());
        if let Ok(mut b) = self.bar.lock() {
            *b = Some(pb);
        }
    }
    fn inc(&self, n: u64) {
        if let Ok(b) = self.bar.lock()
            && let Some(pb) = b.as_ref()
        {
            pb.inc(n);
        }
    }
    fn end(&self) {
        if let Ok(mut b) = self.bar.lock()
            && let Some(pb) = b.take()
        {
            pb.finish_and_clear();
        }
    }
    fn warn(&self, message: &str) {
        let line = format!("warning: {message}");
        match self.bar.lock().ok().and_then(|b| b.clone()) {
            Some(pb) => pb.println(line),
            None => eprintln!("{line}"),
        }
    }
}

fn load_scenario(config: Option<&Path>, sets: &[String]) -> Result<Scenario, Error> {
    let sets = sets
        .iter()
        .map(|s| haulsim::parse_set(s))
        .collect::<Result<Vec<_>, _>>()?;
    match config {
        Some(p) if sets.is_empty() => Scenario::from_file(p),
        Some(p) => {
            // Read like from_file (bounded, UTF-8), then override.
            let s = Scenario::from_file(p)?;
            Scenario::from_toml_with(s.text(), s.origin(), &sets)
        }
        None => Scenario::from_toml_with(
            haulsim::scenario::DEFAULT_SCENARIO_TOML,
            haulsim::scenario::EMBEDDED_ORIGIN,
            &sets,
        ),
    }
}

/// Writes to stdout; a closed pipe (`haulsim ... | head`) ends the output quietly.
fn say(s: &str) {
    use std::io::Write;
    let mut o = std::io::stdout().lock();
    let _ = o.write_all(s.as_bytes()).and_then(|_| o.flush());
}

fn print_files(files: &[PathBuf]) {
    let mut s = String::from("wrote:\n");
    for f in files {
        s.push_str(&format!("  {}\n", f.display()));
    }
    say(&s);
}

fn command_line() -> Vec<String> {
    std::env::args().collect()
}

/// The sink of the time history `name` in the staging directory in `format` (`name.csv`,
/// `name.parquet`, `name.rsp`), `None` for "none"; binary files carry the scenario's
/// provenance in their metadata.
fn sink_for(
    out: &OutputDir,
    scn: &Scenario,
    name: &str,
    format: FileFormat,
) -> Result<Option<Box<dyn RecordSink>>, Error> {
    haulsim::format_sink(
        &out.path(name),
        format,
        haulsim::file_metadata(scn, name),
        &scn.output.parquet_options(),
    )
}

fn caption(cmd: &str, scn: &Scenario) -> String {
    format!("haulsim {cmd}: {}", scn.id())
}

/// The pipeline of `scn` with the budget of the command line.
fn pipeline(scn: Scenario, allow_large: bool) -> Result<Pipeline, Error> {
    let budget = scn.budget(allow_large);
    Ok(Pipeline::new(scn)?.with_budget(budget))
}

/// `life.png`: the frame's life contour with `structure = "frame"` (and the scenario's own
/// table), else the location dots.
fn life_figure(
    p: &Pipeline,
    scenario_table: bool,
    r: &haulsim::DamageResult,
    path: &Path,
    title: &str,
) -> Result<(), Error> {
    if scenario_table && p.scenario().fatigue.structure == haulsim::StructureKind::Frame {
        let f = p.frame_analysis()?;
        let title = format!(
            "{title}; life of the worst recovery point per element, {}",
            f.describe()
        );
        let d = f.life_drawing(&title, &r.lives);
        haulsim::frame_plot::draw_life(&d, path)
    } else {
        haulsim::life_png(r, path, title)
    }
}

/// With `structure = "frame"`: warns when the frame's mass properties are more than 5 % off
/// the truck's.
fn frame_warnings(p: &Pipeline, bars: &Bars) -> Result<(), Error> {
    let scn = p.scenario();
    if scn.fatigue.structure != haulsim::StructureKind::Frame {
        return Ok(());
    }
    let f = p.frame_analysis()?;
    if let Some(m) = f.mass_check(&scn.vehicle) {
        for r in m.outside(haulsim::frame_stage::MASS_WARN_TOL) {
            bars.warn(&format!(
                "frame {}: {} {:.4} {} against the truck's {:.4} ({:+.1} %, more than 5 %); [vehicle] from_frame = true takes the frame's values",
                f.source.origin,
                r.quantity,
                r.frame,
                r.unit,
                r.vehicle,
                100.0 * r.rel_diff
            ));
        }
    }
    Ok(())
}

fn run(cli: Cli) -> Result<(), Error> {
    let bars = Bars::new();
    let allow_large = cli.allow_large;
    let sets = cli.sets.clone();
    match cli.command {
        Command::Config => {
            say(haulsim::scenario::DEFAULT_SCENARIO_TOML);
        }
        Command::Road {
            config,
            out,
            output,
        } => {
            let scn = output.apply(load_scenario(config.as_deref(), &sets)?)?;
            let p = pipeline(scn, allow_large)?;
            let scn = p.scenario();
            let out = OutputDir::create(&out, "road")?;
            let mut grid = sink_for(&out, scn, "road", scn.output.grid_format())?;
            let mut wheels = sink_for(&out, scn, "wheel_inputs", scn.output.road_files)?;
            let report = p.road_stage(
                grid.as_deref_mut().map(|s| s as &mut dyn RecordSink),
                wheels.as_deref_mut().map(|s| s as &mut dyn RecordSink),
                &bars,
            )?;
            haulsim::road_png(
                &report,
                scn.road.psd.n_max,
                &out.path("road.png"),
                &caption("road", scn),
            )?;
            let mut summary = Summary::new(Provenance::of(scn, command_line()));
            summary.road = Some(report.stats.clone());
            out.write("summary.json", summary.to_json().as_bytes())?;
            let files = out.commit()?;
            say(&format!("{}\n", report.stats));
            print_files(&files);
        }
        Command::Modes { config, json } => {
            let scn = load_scenario(config.as_deref(), &sets)?;
            let report = pipeline(scn, allow_large)?.modes()?;
            if json {
                say(&format!("{}\n", report.to_json()));
            } else {
                say(&format!("{report}\n"));
            }
        }
        Command::Simulate {
            config,
            wheel_inputs,
            out,
            stats_only,
            output,
        } => {
            let scn = output.apply(load_scenario(config.as_deref(), &sets)?)?;
            let p = pipeline(scn, allow_large)?;
            let scn = p.scenario();
            let table = wheel_inputs.as_deref().map(WheelTable::read).transpose()?;
            let input = table
                .as_ref()
                .map_or(WheelInput::ScenarioRoad, WheelInput::Table);
            let out = OutputDir::create(&out, "simulate")?;
            let format = if stats_only {
                FileFormat::None
            } else {
                scn.output.time_histories
            };
            let mut file = sink_for(&out, scn, "loads", format)?;
            let mut select = file
                .as_deref_mut()
                .map(|c| SelectColumns::new(c, scn.output.channels.clone()));
            let mut plot = LoadsPlot::new(&out.path("loads.png"), caption("simulate", scn));
            let mut sinks: Vec<&mut dyn RecordSink> = Vec::new();
            if let Some(s) = select.as_mut() {
                sinks.push(s);
            }
            if !stats_only {
                sinks.push(&mut plot);
            }
            let report = p.simulate(input, &mut sinks, &bars)?;
            let mut summary = Summary::new(match &wheel_inputs {
                Some(w) => Provenance::of(scn, command_line()).with_input(w),
                None => Provenance::of(scn, command_line()),
            });
            summary.simulation = Some(report.clone());
            out.write("summary.json", summary.to_json().as_bytes())?;
            let files = out.commit()?;
            for w in &report.warnings {
                bars.warn(w);
            }
            say(&format!("{report}\n"));
            print_files(&files);
        }
        Command::Psd { config, out } => {
            let scn = load_scenario(config.as_deref(), &sets)?;
            let p = pipeline(scn, allow_large)?;
            let scn = p.scenario();
            let out = OutputDir::create(&out, "psd")?;
            let r = p.psd(&bars)?;
            out.write("psd.csv", r.to_csv().as_bytes())?;
            if scn.output.time_histories == FileFormat::Parquet {
                haulsim::write_table_file(&out.path("psd.parquet"), &r.to_table()?)?;
            }
            haulsim::psd_png(
                &r,
                25.0f64.min(scn.run.sample_rate / 2.0),
                &out.path("psd.png"),
                &caption("psd (paper Fig. 8)", scn),
            )?;
            let mut summary = Summary::new(Provenance::of(scn, command_line()));
            summary.psd = Some(r.summary.clone());
            out.write("summary.json", summary.to_json().as_bytes())?;
            let files = out.commit()?;
            say(&format!("{}\n", r.summary));
            print_files(&files);
        }
        Command::Rainflow {
            input,
            column,
            no_header,
            residue,
            out,
            summary,
            slope,
        } => {
            let opts = haulsim::rainflow_cmd::RainflowOptions {
                input: input.clone(),
                column,
                no_header,
                residue,
                summary,
                slope,
            };
            let result = haulsim::rainflow_cmd::rainflow(&opts)?;
            if summary {
                say(&format!("{}\n", result.summary_json()));
            } else {
                match out {
                    Some(p) => {
                        #[derive(serde::Serialize)]
                        struct Sidecar {
                            provenance: Provenance,
                            summary: haulsim::rainflow_cmd::RainflowSummary,
                        }
                        let side = Sidecar {
                            provenance: Provenance::bare(command_line()).with_input(&input),
                            summary: result.summary(),
                        };
                        let text = serde_json::to_string_pretty(&side)
                            .map_err(|e| Error::internal_from("sidecar", e))?;
                        let mut sidecar = p.as_os_str().to_owned();
                        sidecar.push(".json");
                        haulsim::write_file_atomic(&p, result.cycles_csv().as_bytes())?;
                        haulsim::write_file_atomic(Path::new(&sidecar), (text + "\n").as_bytes())?;
                    }
                    None => say(&result.cycles_csv()),
                }
            }
        }
        Command::Fatigue {
            loads,
            locations,
            config,
            out,
        } => {
            let scn = load_scenario(config.as_deref(), &sets)?;
            let p = pipeline(scn, allow_large)?;
            let scn = p.scenario();
            let table = match &locations {
                Some(l) => haulsim::stress::LocationTable::from_csv_limited(l, allow_large)?,
                None => p.location_table()?,
            };
            if locations.is_none() {
                frame_warnings(&p, &bars)?;
            }
            let out = OutputDir::create(&out, "fatigue")?;
            bars.begin("fatigue", 1);
            let r = p.fatigue_from_loads(&loads, table)?;
            bars.end();
            out.write("damage.csv", r.to_csv().as_bytes())?;
            if scn.output.time_histories == FileFormat::Parquet {
                out.write("damage.parquet", &r.to_parquet(scn)?)?;
            }
            out.write("regions.csv", r.regions_csv().as_bytes())?;
            let title = format!("{}; {:.2} km", caption("fatigue", scn), r.distance_m / 1e3);
            life_figure(&p, locations.is_none(), &r, &out.path("life.png"), &title)?;
            let mut summary = Summary::new(Provenance::of(scn, command_line()).with_input(&loads));
            summary.fatigue = Some(r.summary());
            out.write("summary.json", summary.to_json().as_bytes())?;
            let files = out.commit()?;
            say(&format!("{r}\n"));
            print_files(&files);
        }
        Command::Frame { config, out, json } => {
            let scn = load_scenario(config.as_deref(), &sets)?;
            let p = pipeline(scn, allow_large)?;
            let scn = p.scenario();
            let report = p.frame_report()?;
            let out = OutputDir::create(&out, "frame")?;
            let drawing = report.analysis.drawing(&format!(
                "{}: {}",
                caption("frame", scn),
                report.analysis.describe()
            ));
            haulsim::frame_plot::draw_regions(&drawing, &out.path("frame.png"))?;
            out.write(
                "locations.csv",
                report.analysis.location_table().to_csv().as_bytes(),
            )?;
            out.write("frame.json", (report.to_json() + "\n").as_bytes())?;
            let files = out.commit()?;
            if json {
                say(&format!("{}\n", report.to_json()));
            } else {
                say(&format!("{report}\n"));
                print_files(&files);
            }
            for w in &report.warnings {
                bars.warn(w);
            }
        }
        Command::Study { config, out, shard } => {
            let shard = shard
                .as_deref()
                .map(str::parse::<haulsim::Shard>)
                .transpose()?;
            let scn = load_scenario(config.as_deref(), &sets)?;
            let plan = haulsim::StudyPlan::new(&scn)?;
            let range = shard.map_or(0..plan.jobs(), |s| s.range(plan.jobs()));
            let rows = haulsim::run_jobs(&plan, range.clone(), allow_large, &bars)?;
            match shard {
                Some(sh) => {
                    let out = OutputDir::create(&out, "study-shard")?;
                    haulsim::write_shard(&out, &plan, sh, range, &rows)?;
                    let files = out.commit()?;
                    say(&format!(
                        "shard {}/{}: {} of {} jobs ({} cases x {} seeds); join all shards with `haulsim merge`\n",
                        sh.index,
                        sh.count,
                        rows.len(),
                        plan.jobs(),
                        plan.cases.len(),
                        plan.seeds
                    ));
                    print_files(&files);
                }
                None => {
                    let out = OutputDir::create(&out, "study")?;
                    let r = haulsim::write_study(
                        &out,
                        &plan,
                        &rows,
                        Provenance::of(&scn, command_line()),
                    )?;
                    let files = out.commit()?;
                    say(&format!("{r}\n"));
                    print_files(&files);
                }
            }
        }
        Command::Merge { dirs, out } => {
            let (plan, rows) = haulsim::merge_shards(&dirs)?;
            let out = OutputDir::create(&out, "study")?;
            let mut prov = Provenance::of(plan.base(), command_line());
            for d in &dirs {
                prov = prov.with_input(&d.join("shard.json"));
            }
            let r = haulsim::write_study(&out, &plan, &rows, prov)?;
            let files = out.commit()?;
            say(&format!("{r}\n"));
            print_files(&files);
        }
        Command::Run {
            config,
            out,
            output,
        } => {
            let scn = output.apply(load_scenario(config.as_deref(), &sets)?)?;
            let p = pipeline(scn, allow_large)?;
            let scn = p.scenario();
            p.check_work(haulsim::plausibility::Stage::Run)?;
            let est = p.output_estimate();
            if est.total() > 1_000_000_000 {
                bars.warn(&format!(
                    "this run will write about {:.1} GB of time histories ({:.1} GB loads, {:.1} GB road and wheel inputs); the lives do not need them: set [output] time_histories = \"none\" and road_files = \"none\" (or pass --time-histories none --road-files none), write Parquet or RPC-III instead of CSV (\"parquet\", \"rpc3\"), or list fewer output.channels (--channels FSA_N,FSB_N,...)",
                    est.total() as f64 / 1e9,
                    est.loads_bytes as f64 / 1e9,
                    est.road_bytes as f64 / 1e9
                ));
            }
            let out = OutputDir::create(&out, "run")?;
            out.write("scenario.toml", scn.resolved_toml().as_bytes())?;
            let mut loads = sink_for(&out, scn, "loads", scn.output.time_histories)?;
            let mut select = loads
                .as_deref_mut()
                .map(|c| SelectColumns::new(c, scn.output.channels.clone()));
            let mut grid = sink_for(&out, scn, "road", scn.output.grid_format())?;
            let mut wheels = sink_for(&out, scn, "wheel_inputs", scn.output.road_files)?;
            let mut plot = LoadsPlot::new(&out.path("loads.png"), caption("run", scn));
            let mut sinks = RunSinks {
                loads: vec![&mut plot],
                wheel_inputs: wheels.as_deref_mut().map(|s| s as &mut dyn RecordSink),
                road: grid.as_deref_mut().map(|s| s as &mut dyn RecordSink),
            };
            if let Some(s) = select.as_mut() {
                sinks.loads.push(s);
            }
            frame_warnings(&p, &bars)?;
            let r = p.run(sinks, &bars)?;
            haulsim::road_png(
                &r.road,
                scn.road.psd.n_max,
                &out.path("road.png"),
                &caption("road", scn),
            )?;
            out.write("psd.csv", r.psd.to_csv().as_bytes())?;
            if scn.output.time_histories == FileFormat::Parquet {
                haulsim::write_table_file(&out.path("psd.parquet"), &r.psd.to_table()?)?;
            }
            haulsim::psd_png(
                &r.psd,
                25.0f64.min(scn.run.sample_rate / 2.0),
                &out.path("psd.png"),
                &caption("psd (paper Fig. 8)", scn),
            )?;
            out.write("damage.csv", r.damage.to_csv().as_bytes())?;
            if scn.output.time_histories == FileFormat::Parquet {
                out.write("damage.parquet", &r.damage.to_parquet(scn)?)?;
            }
            out.write("regions.csv", r.damage.regions_csv().as_bytes())?;
            let title = format!(
                "{}; {:.2} km",
                caption("fatigue", scn),
                r.damage.distance_m / 1e3
            );
            life_figure(&p, true, &r.damage, &out.path("life.png"), &title)?;
            let mut summary = Summary::new(Provenance::of(scn, command_line()));
            summary.road = Some(r.road.stats.clone());
            summary.simulation = Some(r.simulation.clone());
            summary.psd = Some(r.psd.summary.clone());
            summary.fatigue = Some(r.damage.summary());
            out.write("summary.json", summary.to_json().as_bytes())?;
            let figures = haulsim::report::RunFigures {
                road: haulsim::road_svg(&r.road, scn.road.psd.n_max, &caption("road", scn))?,
                psd: haulsim::psd_svg(
                    &r.psd,
                    25.0f64.min(scn.run.sample_rate / 2.0),
                    &caption("psd (paper Fig. 8)", scn),
                )?,
                life: haulsim::life_svg(
                    &r.damage,
                    &format!(
                        "{}; {:.2} km",
                        caption("fatigue", scn),
                        r.damage.distance_m / 1e3
                    ),
                )?,
            };
            let html = haulsim::report::run_html(&summary, &r.damage, &figures)?;
            out.write("report.html", html.as_bytes())?;
            let files = out.commit()?;
            say(&format!("{r}\n"));
            print_files(&files);
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // A file that failed in the staging directory is named as the output file.
            eprintln!("error: {}", haulsim::output::unstage(&e.to_string()));
            ExitCode::from(e.exit_code())
        }
    }
}
