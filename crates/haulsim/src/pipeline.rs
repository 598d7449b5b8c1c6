//! The typed pipeline: one [`Pipeline`] per scenario holds the truck model and the road
//! (each built once, shared by every stage that needs them); its stages return typed
//! results and hand time histories to the caller's [`RecordSink`]s.

use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, OnceLock};

use crate::error::{Error, Result};
use crate::life::{DamageResult, FatigueSettings, LifeAccumulator, scenario_table};
use crate::modes_stage::{ModesReport, modes_report};
use crate::progress::{NoProgress, Progress};
use crate::psd_stage::{PsdAccumulator, PsdResult, psd_bosses};
use crate::road_stage::{
    RoadReport, RoadShape, axle_layout, held_rows, read_profile, road_report, streamed_rows,
};
use crate::scenario::{FileFormat, Scenario};
use crate::sim_stage::{SimReport, simulate_pass};
use crate::sink::{Chunk, Column, RecordSink, Schema};
use crate::stress::LocationTable;
use crate::study_stage::StudyRow;
use crate::wheels::{CHUNK, WheelSource, WheelTable};
use road::{
    BossParams, ProfileRoad, RoadSource, SourceGridStream, SourceRoad, WheelInputStream, run_extent,
};
use vehicle::{StaticLoads, TruckModel};

/// What a simulation drives over.
#[derive(Debug, Clone, Copy)]
pub enum WheelInput<'a> {
    /// The scenario's road, streamed tile by tile (bounded memory for any length).
    ScenarioRoad,
    /// Wheel inputs read from a file ([`WheelTable::read`]).
    Table(&'a WheelTable),
}

/// The caller's sinks of [`Pipeline::run`]. Each is optional; the lives, the statistics
/// and the PSDs never need them.
#[derive(Default)]
pub struct RunSinks<'a> {
    /// Receive the loads time history ([`crate::loads_schema`]: all of
    /// [`crate::LOAD_COLUMNS`]; wrap a sink in [`crate::SelectColumns`] for fewer).
    pub loads: Vec<&'a mut dyn RecordSink>,
    /// Receives the six wheel inputs ([`crate::wheel_schema`]).
    pub wheel_inputs: Option<&'a mut dyn RecordSink>,
    /// Receives the road grid ([`crate::road_schema`]).
    pub road: Option<&'a mut dyn RecordSink>,
}

/// Everything [`Pipeline::run`] found.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// The road stage: statistics and check.
    pub road: RoadReport,
    /// The simulation: statistics, lift-off and contact.
    pub simulation: SimReport,
    /// The PSD comparison.
    pub psd: PsdResult,
    /// Damage and life per location.
    pub damage: DamageResult,
}

impl std::fmt::Display for RunResult {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "{}", self.road.stats)?;
        writeln!(f)?;
        writeln!(f, "{}", self.simulation)?;
        writeln!(f)?;
        for w in &self.simulation.warnings {
            writeln!(f, "warning: {w}")?;
        }
        writeln!(f)?;
        write!(f, "{}", self.psd.summary)?;
        writeln!(f)?;
        write!(f, "{}", self.damage)
    }
}

/// Sizes of the time-history files a run would write, by the scenario's `[output]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutputEstimate {
    /// Samples of the run [-].
    pub samples: usize,
    /// Expected bytes of the loads time history.
    pub loads_bytes: u64,
    /// Expected bytes of the road grid and the wheel inputs.
    pub road_bytes: u64,
}

impl OutputEstimate {
    /// Loads and road files together [bytes].
    pub fn total(&self) -> u64 {
        self.loads_bytes + self.road_bytes
    }
}

/// Whether `run` and `road` hold the road in memory or stream it.
///
/// Held, the random tracks are generated once and shared by every stage of the pipeline
/// (128 bytes per grid point); streamed, each pass generates the tiles it needs (two tiles
/// alive, memory independent of the road's length) and the road is generated once per pass.
/// The results are the same bit for bit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RoadMemory {
    /// Held up to [`RoadMemory::HELD_MAX_POINTS`] grid points, streamed beyond.
    #[default]
    Auto,
    /// Always held in memory.
    Held,
    /// Always streamed.
    Streamed,
}

impl RoadMemory {
    /// Largest grid `Auto` holds in memory: 2^19 points (26 km at the default 0.05 m
    /// spacing, about 67 MB of nodes and grid) [-].
    pub const HELD_MAX_POINTS: usize = 1 << 19;
}

/// A scenario with its truck model and road, built once and shared by the stages.
///
/// ```no_run
/// # fn main() -> haulsim::Result<()> {
/// let pipeline = haulsim::Pipeline::new(haulsim::Scenario::default())?;
/// let result = pipeline.run(Default::default(), &haulsim::NoProgress)?;
/// let weakest = result.damage.weakest().expect("locations");
/// println!("{}: {:.3e} km", weakest.location, weakest.life_km);
/// # Ok(()) }
/// ```
pub struct Pipeline {
    budget: crate::plausibility::Budget,
    scenario: Scenario,
    model: TruckModel,
    statics: StaticLoads,
    source: RoadSource,
    road: OnceLock<Arc<SourceRoad>>,
    road_generations: AtomicUsize,
    road_memory: RoadMemory,
    frame: OnceLock<crate::frame_stage::FrameAnalysis>,
}

impl std::fmt::Debug for Pipeline {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Pipeline")
            .field("scenario", &self.scenario.origin())
            .field("road_generated", &self.road.get().is_some())
            .finish_non_exhaustive()
    }
}

impl Pipeline {
    /// Builds the truck model of `scenario`, reads its measured road profile if it has one
    /// (errors name the file, line and column) and checks that a run over its road is
    /// possible (errors name the scenario key).
    pub fn new(scenario: Scenario) -> Result<Pipeline> {
        let model = TruckModel::new(&scenario.vehicle).map_err(|e| scenario.vehicle_error(e))?;
        let statics = model.static_loads(vehicle::STANDARD_GRAVITY);
        let source = match &scenario.road_profile {
            None => RoadSource::Random(scenario.road),
            Some(spec) => RoadSource::Profile(ProfileRoad::new(
                Arc::new(read_profile(spec, scenario.vehicle.track)?),
                scenario.road,
                spec.superimpose_random,
            )),
        };
        run_extent(
            &source,
            scenario.run.speed,
            scenario.run.sample_rate,
            &axle_layout(&scenario),
        )
        .map_err(|e| scenario.road_error(e))?;
        source.validate().map_err(|e| scenario.road_error(e))?;
        Ok(Pipeline {
            budget: scenario.budget(false),
            scenario,
            model,
            statics,
            source,
            road: OnceLock::new(),
            road_generations: AtomicUsize::new(0),
            road_memory: RoadMemory::Auto,
            frame: OnceLock::new(),
        })
    }

    /// Chooses whether `run` and `road` hold the road in memory or stream it (the default:
    /// [`RoadMemory::Auto`]).
    pub fn with_road_memory(mut self, mode: RoadMemory) -> Pipeline {
        self.road_memory = mode;
        self
    }

    /// Whether `run` and `road` stream the road (by [`RoadMemory`] and the grid size).
    pub fn streams_road(&self) -> bool {
        match self.road_memory {
            RoadMemory::Held => false,
            RoadMemory::Streamed => true,
            RoadMemory::Auto => {
                self.road.get().is_none()
                    && self.source.length() / self.scenario.road.spacing
                        > RoadMemory::HELD_MAX_POINTS as f64
            }
        }
    }

    /// The wheel inputs with `bosses` over the road, streamed (two tiles alive) or over the
    /// road held in memory by [`Pipeline::streams_road`].
    fn pass_wheels(&self, bosses: &BossParams) -> Result<WheelSource<'_>> {
        if !self.streams_road() {
            return self.road_wheels(self.road()?, bosses);
        }
        let s = &self.scenario;
        let source = self.source.with_bosses(bosses);
        let w =
            WheelInputStream::from_source(&source, s.run.speed, s.run.sample_rate, axle_layout(s))
                .map_err(|e| s.road_error(e))?;
        Ok(WheelSource::Stream(Box::new(w.with_angles(false))))
    }

    /// The road report (and the grid into `grid`) in one pass over the road, streamed or
    /// held by [`Pipeline::streams_road`].
    fn report_road(
        &self,
        grid: Option<&mut dyn RecordSink>,
        samples: usize,
        distance: f64,
    ) -> Result<RoadReport> {
        let s = &self.scenario;
        if self.streams_road() {
            let stream = SourceGridStream::new(&self.source).map_err(|e| s.road_error(e))?;
            let layout = stream.boss_layout().clone();
            let shape = RoadShape {
                rows: stream.rows(),
                spacing: stream.spacing(),
                length: stream.length(),
                bosses: &layout,
            };
            road_report(s, &shape, streamed_rows(stream), grid, samples, distance)
        } else {
            let road = self.road()?;
            let shape = RoadShape {
                rows: road.grid_row_count(),
                spacing: road.grid_spacing(),
                length: road.length(),
                bosses: road.boss_layout(),
            };
            road_report(s, &shape, held_rows(road), grid, samples, distance)
        }
    }

    /// What the truck drives on: the random road of `[road]`, or the measured profile with
    /// what `[road]` adds to it.
    pub fn source(&self) -> &RoadSource {
        &self.source
    }

    /// The scenario.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// Sets the budget of the stages (default: [`Scenario::budget`] without
    /// `--allow-large`): work over it is refused up front with the estimate.
    pub fn with_budget(mut self, budget: crate::plausibility::Budget) -> Pipeline {
        self.budget = budget;
        self
    }

    /// The budget of the stages.
    pub fn budget(&self) -> &crate::plausibility::Budget {
        &self.budget
    }

    /// Refuses `stage` when its estimated work exceeds the budget.
    pub fn check_work(&self, stage: crate::plausibility::Stage) -> Result<()> {
        let work = crate::plausibility::estimate(self, stage);
        crate::plausibility::check_budget(&work, &self.budget)
            .map_err(|v| self.scenario.violation_error(v))
    }

    /// The truck model (all tires in contact).
    pub fn model(&self) -> &TruckModel {
        &self.model
    }

    /// Static loads under standard gravity [N].
    pub fn static_loads(&self) -> &StaticLoads {
        &self.statics
    }

    /// The scenario's road, generated on first use and then shared (random tracks held in
    /// memory: 32 bytes per grid point, 1.9 MB for the default 3 km; a measured profile 40
    /// bytes per sample).
    pub fn road(&self) -> Result<&Arc<SourceRoad>> {
        if let Some(r) = self.road.get() {
            return Ok(r);
        }
        self.road_generations.fetch_add(1, Ordering::Relaxed);
        let road = SourceRoad::new(&self.source).map_err(|e| self.scenario.road_error(e))?;
        Ok(self.road.get_or_init(|| Arc::new(road)))
    }

    /// How many times the road's random tracks were generated by this pipeline (1 after any
    /// number of stages that use the road; 0 before the first).
    pub fn road_generations(&self) -> usize {
        self.road_generations.load(Ordering::Relaxed)
    }

    /// The scenario's location table by `[fatigue] structure`: the frame FE model's (solved
    /// once per pipeline), the side-rail estimate, or the table file.
    pub fn location_table(&self) -> Result<LocationTable> {
        match self.scenario.fatigue.structure {
            crate::scenario::StructureKind::Frame => Ok(self.frame_analysis()?.location_table()),
            crate::scenario::StructureKind::Table => match &self.scenario.fatigue.locations {
                Some(p) => LocationTable::from_csv_limited(p, self.budget.allow_large),
                None => scenario_table(&self.scenario, None),
            },
            crate::scenario::StructureKind::Rails => scenario_table(&self.scenario, None),
        }
    }

    /// The scenario's frame (`[frame]`), parsed and solved for its unit-load cases on the
    /// first call.
    pub fn frame_analysis(&self) -> Result<&crate::frame_stage::FrameAnalysis> {
        if let Some(f) = self.frame.get() {
            return Ok(f);
        }
        let s = &self.scenario;
        let src = crate::frame_stage::FrameSource::of(s.frame.file.as_deref())?;
        let f = crate::frame_stage::FrameAnalysis::new(src, s.frame.torsion)?;
        Ok(self.frame.get_or_init(|| f))
    }

    /// The report of `haulsim frame`: the scenario's frame against its truck, modes,
    /// unit-load stresses.
    pub fn frame_report(&self) -> Result<crate::frame_stage::FrameReport> {
        crate::frame_stage::FrameReport::new(&self.scenario, &self.model)
    }

    /// The wheel inputs over the road held in memory with `bosses` (the chord slopes only:
    /// the simulation does not use the grounding angles).
    fn road_wheels(&self, road: &Arc<SourceRoad>, bosses: &BossParams) -> Result<WheelSource<'_>> {
        let s = &self.scenario;
        let w = WheelInputStream::over_road(
            road.clone(),
            bosses,
            s.run.speed,
            s.run.sample_rate,
            axle_layout(s),
        )
        .map_err(|e| s.road_error(e))?;
        Ok(WheelSource::Stream(Box::new(w.with_angles(false))))
    }

    /// Samples of a run over the scenario's road [-].
    pub fn samples(&self) -> usize {
        let s = &self.scenario;
        run_extent(
            &self.source,
            s.run.speed,
            s.run.sample_rate,
            &axle_layout(s),
        )
        .map_or(0, |(n, _)| n)
    }

    /// Expected sizes of the time-history files of [`Pipeline::run`] with the scenario's
    /// `[output]` settings: CSV at full precision about 21 bytes per value (2 per contact
    /// flag), Parquet 8, RPC-III 2 ([`FileFormat::bytes_per_value`]).
    pub fn output_estimate(&self) -> OutputEstimate {
        let samples = self.samples();
        let s = &self.scenario;
        let th = s.output.time_histories;
        let per_row: u64 = s
            .output
            .channels
            .iter()
            .map(|c| {
                if th == FileFormat::Csv && c.starts_with("contact") {
                    2
                } else {
                    th.bytes_per_value()
                }
            })
            .sum();
        let loads_bytes = samples as u64 * per_row;
        let road_bytes = match s.output.road_files {
            FileFormat::None => 0,
            f => {
                let rows = (self.source.length() / s.road.spacing).max(0.0) as u64 + 1;
                samples as u64 * 13 * f.bytes_per_value()
                    + rows * 5 * s.output.grid_format().bytes_per_value()
            }
        };
        OutputEstimate {
            samples,
            loads_bytes,
            road_bytes,
        }
    }

    /// The road stage: statistics and check of the generated road; the road grid and the
    /// wheel inputs go to `grid` and `wheels` when given.
    pub fn road_stage(
        &self,
        grid: Option<&mut dyn RecordSink>,
        wheels: Option<&mut dyn RecordSink>,
        progress: &dyn Progress,
    ) -> Result<RoadReport> {
        self.check_work(crate::plausibility::Stage::Road {
            files: grid.is_some() || wheels.is_some(),
        })?;
        let s = &self.scenario;
        let mut rw = self.pass_wheels(&s.road.bosses)?;
        let samples = rw.samples();
        let distance = s.run.speed * ((samples - 1) as f64 / s.run.sample_rate);
        let report = self.report_road(grid, samples, distance)?;
        if let Some(w) = wheels {
            let schema = crate::wheels::wheel_schema(s.run.sample_rate);
            w.begin(&schema)?;
            let mut chunk = road::WheelChunk::default();
            let mut buf = crate::sink::ColumnBuffer::new(13, CHUNK);
            progress.begin("wheels", samples as u64);
            let mut start = 0u64;
            loop {
                let n = rw.fill(&mut chunk, CHUNK).map_err(|e| s.road_error(e))?;
                if n == 0 {
                    break;
                }
                crate::wheels::wheel_columns(&chunk, &mut buf);
                buf.start = start;
                w.chunk(&buf.chunk())?;
                start += n as u64;
                progress.inc(n as u64);
            }
            progress.end();
            w.finish()?;
        }
        Ok(report)
    }

    /// Simulates the truck over `input`; the loads go to `sinks`.
    pub fn simulate(
        &self,
        input: WheelInput<'_>,
        sinks: &mut [&mut dyn RecordSink],
        progress: &dyn Progress,
    ) -> Result<SimReport> {
        let s = &self.scenario;
        let (source, label) = match input {
            WheelInput::ScenarioRoad => {
                self.check_work(crate::plausibility::Stage::Simulate {
                    files: !sinks.is_empty(),
                })?;
                let stream = WheelInputStream::from_source(
                    &self.source,
                    s.run.speed,
                    s.run.sample_rate,
                    axle_layout(s),
                )
                .map_err(|e| s.road_error(e))?
                .with_angles(false);
                (
                    WheelSource::Stream(Box::new(stream)),
                    "scenario road".to_string(),
                )
            }
            WheelInput::Table(t) => {
                crate::plausibility::check_rate_against_modes(&self.model.modes(), 1.0 / t.dt)
                    .map_err(|m| {
                        Error::input_at(
                            &t.path,
                            None,
                            Some("t_s"),
                            format!("a time step of {} s is a sample rate of {m}", t.dt),
                        )
                    })?;
                (
                    WheelSource::Table { table: t, next: 0 },
                    t.path.display().to_string(),
                )
            }
        };
        let report = simulate_pass(
            s,
            &self.model,
            &self.statics,
            source,
            &label,
            sinks,
            None,
            progress,
        )?;
        crate::plausibility::check_channels("simulate", &report.channels, || {
            format!("{label} with the scenario's vehicle and run keys")
        })?;
        Ok(report)
    }

    /// One pass over the generated road with `bosses`, PSDs only.
    fn psd_pass(&self, bosses: &BossParams) -> Result<Vec<signal::Spectrum>> {
        let s = &self.scenario;
        let mut acc = PsdAccumulator::new(s.run.sample_rate)?;
        let source = self.pass_wheels(bosses)?;
        simulate_pass(
            s,
            &self.model,
            &self.statics,
            source,
            "comparison road",
            &mut [&mut acc],
            None,
            &NoProgress,
        )?;
        acc.spectra(s)
    }

    /// The PSD comparison (the paper's Fig. 8): the random road alone against the
    /// long-waved road, both on the same random tracks (generated once), in parallel.
    pub fn psd(&self, _progress: &dyn Progress) -> Result<PsdResult> {
        self.check_work(crate::plausibility::Stage::Psd)?;
        if !self.streams_road() {
            self.road()?;
        }
        let (class_b, long_b) = psd_bosses(&self.scenario);
        let (a, b) = rayon::join(|| self.psd_pass(&class_b), || self.psd_pass(&long_b));
        Ok(PsdResult::new(&long_b, a?, b?))
    }

    /// Damage and life at the locations of `table` from a loads file: CSV, Parquet or
    /// RPC-III by extension (`t_s` and the table's channels `<CHANNEL>_N`, dynamic values
    /// as `simulate` and `run` write them).
    pub fn fatigue_from_loads(&self, loads: &Path, table: LocationTable) -> Result<DamageResult> {
        let s = &self.scenario;
        let cols: Vec<String> = table.channels.iter().map(|c| format!("{c}_N")).collect();
        let mut wanted: Vec<&str> = vec!["t_s"];
        wanted.extend(cols.iter().map(|c| c.as_str()));
        // Unique names, loads within their range, `t_s` strictly increasing and uniform with
        // at least two rows (docs/reliability.md).
        let checks = crate::input::TableChecks {
            kind: Some("loads"),
            time: Some("t_s"),
        };
        let source = table.source.clone();
        let located = |e: Error| match e {
            Error::Input {
                path,
                row: None,
                column: Some(c),
                message,
            } if message.starts_with("missing column") => Error::Input {
                path,
                row: None,
                message: format!(
                    "{message}; the location table ({source}) needs the channels {}",
                    cols.join(", ")
                ),
                column: Some(c),
            },
            e => e,
        };
        let schema = Schema::new(
            "loads",
            wanted.iter().map(|n| Column::new(*n, "", "")).collect(),
        );
        let settings = FatigueSettings::of_table(&s.fatigue, &table);
        let mut acc = LifeAccumulator::new(table, s, &self.statics)?;
        acc.begin(&schema)?;
        // (first, last) time stamp [s] and the number of rows
        let (t0, t1, rows) = if crate::input::is_binary_table(loads) {
            // Parquet and RPC-III stream chunk by chunk: memory does not grow with the file.
            let mut t = (f64::NAN, f64::NAN, 0usize);
            crate::input::stream_binary_table(loads, Some(&wanted), checks, |_, start, c| {
                if start == 0 {
                    t.0 = c[0][0];
                }
                t.1 = c[0][c[0].len() - 1];
                t.2 = start as usize + c[0].len();
                acc.chunk(&Chunk::new(start, c.to_vec()))
            })
            .map_err(located)?;
            t
        } else {
            let data =
                crate::input::read_csv_checked(loads, Some(&wanted), checks).map_err(located)?;
            let t = &data.columns[0];
            let mut start = 0;
            while start < t.len() {
                let end = (start + CHUNK).min(t.len());
                let cols: Vec<&[f64]> = data.columns.iter().map(|c| &c[start..end]).collect();
                acc.chunk(&Chunk::new(start as u64, cols))?;
                start = end;
            }
            (t[0], t[t.len() - 1], t.len())
        };
        acc.finish()?;
        // The time step must be one the simulation could have written (the range of
        // run.sample_rate): a step of 1e-300 s would make the distance 0 and the life 0 km.
        let dt = (t1 - t0) / (rows.max(2) - 1) as f64;
        crate::plausibility::check_time_step(loads, dt)?;
        let distance_m = (t1 - t0) * s.run.speed;
        let lives = acc.lives(distance_m);
        crate::plausibility::check_lives("fatigue", &lives, || {
            format!(
                "{} (channels {}) with the location table {}",
                loads.display(),
                cols.join(", "),
                source
            )
        })?;
        Ok(DamageResult {
            lives,
            distance_m,
            table: source,
            settings,
        })
    }

    /// The whole chain in one streaming pass over the road (generated once): road check,
    /// simulation, loads statistics, PSDs, damage and life per location computed on the
    /// fly; the PSD comparison road (the same random tracks with other bosses) is simulated
    /// at the same time on a second thread. Time histories go to `sinks`.
    pub fn run(&self, sinks: RunSinks<'_>, progress: &dyn Progress) -> Result<RunResult> {
        self.check_work(crate::plausibility::Stage::Run)?;
        let s = &self.scenario;
        let RunSinks {
            mut loads,
            wheel_inputs,
            road: road_sink,
        } = sinks;
        let main = self.pass_wheels(&s.road.bosses)?;
        let samples = main.samples();
        let distance = s.run.speed * ((samples - 1) as f64 / s.run.sample_rate);
        let road_report = self.report_road(road_sink, samples, distance)?;
        let (class_b, long_b) = psd_bosses(s);
        let has_bosses = s.road.bosses.height > 0.0 && s.road.bosses.ratio > 0.0;
        let other_bosses = if has_bosses { class_b } else { long_b };
        let table = self.location_table()?;
        let table_source = table.source.clone();
        let settings = FatigueSettings::of_table(&s.fatigue, &table);
        let mut life = LifeAccumulator::new(table, s, &self.statics)?;
        let mut psd = PsdAccumulator::new(s.run.sample_rate)?;
        let parallel = rayon::current_num_threads() > 1;
        let main_pass = |loads: &mut Vec<&mut dyn RecordSink>,
                         life: &mut LifeAccumulator,
                         psd: &mut PsdAccumulator,
                         wheel_inputs: Option<&mut dyn RecordSink>|
         -> Result<SimReport> {
            let mut all: Vec<&mut dyn RecordSink> = vec![life, psd];
            all.extend(loads.iter_mut().map(|s| &mut **s as &mut dyn RecordSink));
            simulate_pass(
                s,
                &self.model,
                &self.statics,
                main,
                "scenario road",
                &mut all,
                wheel_inputs,
                progress,
            )
        };
        let (sim, other) = if parallel {
            std::thread::scope(|scope| {
                let other = scope.spawn(|| self.psd_pass(&other_bosses));
                let sim = main_pass(&mut loads, &mut life, &mut psd, wheel_inputs);
                let other = other
                    .join()
                    .unwrap_or_else(|_| Err(Error::internal("the comparison pass panicked")));
                (sim, other)
            })
        } else {
            let sim = main_pass(&mut loads, &mut life, &mut psd, wheel_inputs);
            (sim, self.psd_pass(&other_bosses))
        };
        let sim = sim?;
        let other = other?;
        let inputs = || "the scenario's road, vehicle, run and fatigue keys".to_string();
        crate::plausibility::check_channels("run", &sim.channels, inputs)?;
        let main_psd = psd.spectra(s)?;
        let psd = if has_bosses {
            PsdResult::new(&long_b, other, main_psd)
        } else {
            PsdResult::new(&long_b, main_psd, other)
        };
        let lives = life.lives(sim.distance_m);
        crate::plausibility::check_lives("run", &lives, inputs)?;
        let damage = DamageResult {
            lives,
            distance_m: sim.distance_m,
            table: table_source,
            settings,
        };
        Ok(RunResult {
            road: road_report,
            simulation: sim,
            psd,
            damage,
        })
    }

    /// One job of a study: a stats-only pass over this pipeline's own road (its seed and
    /// bosses), with the fatigue accumulators; returns the weakest location and the pass
    /// statistics as a row of [`crate::StudyRows`] (case and replicate filled in by the
    /// caller).
    pub fn study_pass(&self, case: usize, replicate: usize, label: &str) -> Result<StudyRow> {
        let s = &self.scenario;
        let road = self.road()?;
        let table = self.location_table()?;
        // Only the weakest location is reported: the screened assessment.
        let mut life = LifeAccumulator::for_weakest(table, s, &self.statics, self.samples())?;
        let pass = simulate_pass(
            s,
            &self.model,
            &self.statics,
            self.road_wheels(road, &s.road.bosses)?,
            "study case",
            &mut [&mut life],
            None,
            &NoProgress,
        )?;
        let lives = life.lives(pass.distance_m);
        crate::plausibility::check_lives("study", &lives, || {
            format!("the study case {label} with road.seed = {}", s.road.seed)
        })?;
        Ok(StudyRow::new(case, replicate, s.road.seed, &lives, &pass))
    }

    /// Natural frequencies, damping ratios and dominant DOFs of the truck, with its state
    /// space and output matrices.
    pub fn modes(&self) -> Result<ModesReport> {
        modes_report(&self.model)
    }
}
