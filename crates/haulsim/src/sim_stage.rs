//! The simulation stage: drive the truck over wheel inputs, chunk by chunk, and hand the
//! loads to record sinks; collect channel statistics, lift-off and contact statistics.

use serde::ser::SerializeMap;
use serde::{Serialize, Serializer};

use crate::error::Result;
use crate::loads::{BEARING_NAMES, LOAD_COLUMNS, loads_schema};
use crate::progress::Progress;
use crate::scenario::{ContactMode, Scenario, hold_name, horizontal_load_name};
use crate::sink::{ChannelStats, ColumnBuffer, RecordSink, RowStats};
use crate::wheels::{CHUNK, WheelSource, wheel_columns, wheel_schema};
use road::WheelChunk;
use vehicle::{
    ContactSimulator, Hold, LiftOffDetector, LiftOffEvent, Record, Simulator, StaticLoads,
    TruckModel, VehicleError, WheelContactStats,
};

/// The truck simulator of either contact model.
enum Truck {
    Linear(Box<Simulator>),
    Unilateral(Box<ContactSimulator>),
}

impl Truck {
    fn start(&mut self, q0: [f64; 6], dq0: [f64; 6]) {
        match self {
            Truck::Linear(s) => s.start(q0, dq0),
            Truck::Unilateral(s) => s.start(q0, dq0),
        }
    }

    fn run(
        &mut self,
        q: &[[f64; 6]],
        dq: &[[f64; 6]],
        slope: &[[f64; 6]],
        sink: &mut impl FnMut(&Record),
    ) -> std::result::Result<(), VehicleError> {
        match self {
            Truck::Linear(s) => s.run_chunk_slopes(q, dq, slope, sink),
            Truck::Unilateral(s) => s.run_chunk_slopes(q, dq, slope, sink),
        }
    }

    fn contact_stats(&self) -> Option<Vec<WheelContactStats>> {
        match self {
            Truck::Linear(_) => None,
            Truck::Unilateral(s) => Some(s.stats().wheels().to_vec()),
        }
    }
}

/// Channel statistics in the order of the loads columns (serialized as a JSON object).
#[derive(Debug, Clone, Default)]
pub struct NamedStats(pub Vec<(String, ChannelStats)>);

impl NamedStats {
    /// Statistics of one channel by name.
    pub fn get(&self, name: &str) -> Option<&ChannelStats> {
        self.0.iter().find(|(n, _)| n == name).map(|(_, s)| s)
    }
}

impl Serialize for NamedStats {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            m.serialize_entry(k, v)?;
        }
        m.end()
    }
}

/// Static loads by name (`FSA_N` .. `FSH_N`, `F1_N` .. `F6_N`) [N].
#[derive(Debug, Clone)]
pub struct NamedStatics(pub StaticLoads);

impl Serialize for NamedStatics {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(14))?;
        for (n, v) in BEARING_NAMES.iter().zip(self.0.fs) {
            m.serialize_entry(&format!("{n}_N"), &v)?;
        }
        for (i, v) in self.0.tire.iter().enumerate() {
            m.serialize_entry(&format!("F{}_N", i + 1), v)?;
        }
        m.end()
    }
}

/// One lift-off event (linear contact: total tire load below zero).
#[derive(Debug, Clone, Serialize)]
pub struct LiftOff {
    /// Wheel 1..6.
    pub wheel: usize,
    /// Start [s].
    pub start_s: f64,
    /// Duration [s].
    pub duration_s: f64,
    /// Lowest total tire load [N].
    #[serde(rename = "min_total_load_N")]
    pub min_total_load_n: f64,
}

impl From<&LiftOffEvent> for LiftOff {
    fn from(e: &LiftOffEvent) -> LiftOff {
        LiftOff {
            wheel: e.wheel,
            start_s: e.start_s,
            duration_s: e.duration_s,
            min_total_load_n: e.min_total_load_n,
        }
    }
}

/// Contact statistics of one wheel (unilateral contact).
#[derive(Debug, Clone, Serialize)]
pub struct WheelContact {
    /// Wheel 1..6.
    pub wheel: usize,
    /// Time in the air [s].
    pub airborne_s: f64,
    /// Share of the run in the air [-].
    pub airborne_share: f64,
    /// Flights [-].
    pub flights: u64,
    /// Landings [-].
    pub landings: u64,
    /// Largest landing load (total) [N].
    #[serde(rename = "largest_landing_load_N")]
    pub largest_landing_load_n: Option<f64>,
    /// Its time [s].
    pub largest_landing_time_s: Option<f64>,
}

/// What a simulation pass found: the typed content of `summary.json`'s `simulation`.
#[derive(Debug, Clone, Serialize)]
pub struct SimReport {
    /// What was driven over: `scenario road` or the wheel-input file.
    pub input: String,
    /// Sign conventions of the values.
    pub conventions: String,
    /// Samples simulated [-].
    pub samples: usize,
    /// Simulated time [s].
    pub duration_s: f64,
    /// Distance travelled [m] (speed x duration).
    pub distance_m: f64,
    /// Input hold used (`hermite`, `foh`).
    pub hold: String,
    /// Tire load of FCH/FDH (`total`, `dynamic`).
    pub horizontal_load: String,
    /// Contact model (`unilateral`, `linear`).
    pub contact: String,
    /// Static loads [N].
    pub static_loads: NamedStatics,
    /// Statistics of every dynamic channel (all loads columns but `t_s` and the contact
    /// flags).
    pub channels: NamedStats,
    /// Lift-off events (negative total tire load; with the linear model the model does not
    /// hold there).
    pub lift_off: Vec<LiftOff>,
    /// Per wheel contact statistics (unilateral contact only).
    pub contact_per_wheel: Option<Vec<WheelContact>>,
    /// Warnings (sample rate, lift-off, input caveats).
    pub warnings: Vec<String>,
}

impl SimReport {
    /// Lowest total tire load over the run and the wheels [N].
    pub fn min_total_tire_load_n(&self) -> f64 {
        (0..6)
            .map(|i| {
                let s = self
                    .channels
                    .get(&format!("Fd{}_N", i + 1))
                    .map_or(0.0, |s| s.min);
                self.static_loads.0.tire[i] + s
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// Wheel lift-offs: flights of the unilateral contact model, or events of negative
    /// total tire load with the linear model.
    pub fn lift_off_count(&self) -> usize {
        match &self.contact_per_wheel {
            Some(cs) => cs.iter().map(|w| w.flights as usize).sum(),
            None => self.lift_off.len(),
        }
    }
}

/// Runs one simulation pass over `source`: every chunk of loads goes to `sinks` (in the
/// schema of [`loads_schema`]); the wheel inputs go to `wheel_sink` when given.
#[allow(clippy::too_many_arguments)]
pub(crate) fn simulate_pass(
    scn: &Scenario,
    model: &TruckModel,
    statics: &StaticLoads,
    mut source: WheelSource<'_>,
    input_label: &str,
    sinks: &mut [&mut dyn RecordSink],
    mut wheel_sink: Option<&mut dyn RecordSink>,
    progress: &dyn Progress,
) -> Result<SimReport> {
    let dt = source.dt(scn.run.sample_rate);
    let mut warnings = Vec::new();
    for w in vehicle::check_sample_rate(model, 1.0 / dt) {
        warnings.push(w.message);
    }
    let hold = match &source {
        WheelSource::Table { table, .. } if !table.has_dq => {
            warnings.push(format!(
                "{}: no dq columns: the input is the linear interpolant of the samples, simulated with the first-order hold (exact for it)",
                table.path.display()
            ));
            Hold::Foh
        }
        _ => scn.run.hold,
    };
    if let WheelSource::Table { table, .. } = &source {
        warnings.push(format!(
            "{}: no road geometry: grounding angles are 0, so FCH and FDH are 0",
            table.path.display()
        ));
    }
    let table_path = match &source {
        WheelSource::Table { table, .. } => Some(table.path.clone()),
        _ => None,
    };
    let sim_err =
        |e: VehicleError| crate::plausibility::simulation_error(scn, table_path.as_deref(), e);
    let mut sim = match scn.run.contact {
        ContactMode::Linear => Truck::Linear(Box::new(
            Simulator::new(model, dt, hold, scn.run.horizontal_load).map_err(sim_err)?,
        )),
        ContactMode::Unilateral => Truck::Unilateral(Box::new(
            ContactSimulator::new(model, dt, hold, scn.run.horizontal_load).map_err(sim_err)?,
        )),
    };
    let schema = loads_schema(dt);
    for s in sinks.iter_mut() {
        s.begin(&schema)?;
    }
    if let Some(w) = wheel_sink.as_deref_mut() {
        w.begin(&wheel_schema(1.0 / dt))?;
    }
    let total = source.samples();
    let mut stats = RowStats::<{ vehicle::N_CSV_COLUMNS_CONTACT }>::new(vehicle::N_CSV_COLUMNS);
    let mut rows: Vec<[f64; vehicle::N_CSV_COLUMNS_CONTACT]> = Vec::with_capacity(CHUNK);
    let mut lift = LiftOffDetector::new(statics);
    let mut buf = ColumnBuffer::new(LOAD_COLUMNS.len(), CHUNK);
    let mut wbuf = ColumnBuffer::new(13, CHUNK);
    let mut samples = 0usize;
    let mut last_t = 0.0;
    progress.begin("simulate", total as u64);
    let mut first = true;
    // The wheel inputs of the next chunks are produced on a thread of their own while the
    // truck is simulated over the current one. The stream is sequential and deterministic,
    // so the chunks, and every result, are the same as when they are produced in line; at
    // most two chunks wait, and their buffers are recycled.
    type Filled = std::result::Result<WheelChunk, road::RoadError>;
    let (full_tx, full_rx) = std::sync::mpsc::sync_channel::<Filled>(2);
    let (empty_tx, empty_rx) = std::sync::mpsc::channel::<WheelChunk>();
    std::thread::scope(|scope| -> Result<()> {
        // Owned here, so that an early return drops it and ends the producer.
        let full_rx = full_rx;
        scope.spawn(move || {
            loop {
                let mut chunk = empty_rx.try_recv().unwrap_or_default();
                let msg = match source.fill(&mut chunk, CHUNK) {
                    Ok(0) => return,
                    Ok(_) => Ok(chunk),
                    Err(e) => Err(e),
                };
                let failed = msg.is_err();
                if full_tx.send(msg).is_err() || failed {
                    return;
                }
            }
        });
        while let Ok(msg) = full_rx.recv() {
            let wheels = msg.map_err(|e| scn.road_error(e))?;
            let n = wheels.len();
            if first {
                if let (Some(q0), Some(dq0)) = (wheels.q.first(), wheels.dq.first()) {
                    sim.start(*q0, *dq0);
                }
                first = false;
            }
            if let Some(w) = wheel_sink.as_deref_mut() {
                wheel_columns(&wheels, &mut wbuf);
                wbuf.start = samples as u64;
                w.chunk(&wbuf.chunk())?;
            }
            // The chord slopes (tan of the grounding angles) are passed as such: no `tan` of
            // an `atan` per step, and the horizontal loads do not depend on the platform's
            // libm. The records go into a row buffer (one block copy per record); the
            // statistics are accumulated per chunk across the columns (RowStats), not per
            // record, and the columns for the sinks are transposed from the rows only when a
            // sink listens.
            rows.clear();
            sim.run(&wheels.q, &wheels.dq, &wheels.slope, &mut |rec: &Record| {
                rows.push(rec.csv_values_contact());
                lift.push(rec);
                last_t = rec.t;
            })
            .map_err(sim_err)?;
            stats.push_rows(&rows);
            if !sinks.is_empty() {
                buf.clear();
                buf.start = samples as u64;
                buf.push_rows(&rows);
                let chunk = buf.chunk();
                for s in sinks.iter_mut() {
                    s.chunk(&chunk)?;
                }
            }
            samples += n;
            progress.inc(n as u64);
            // the buffer back to the producer (gone at the end of the stream)
            let _ = empty_tx.send(wheels);
        }
        Ok(())
    })?;
    progress.end();
    for s in sinks.iter_mut() {
        s.finish()?;
    }
    if let Some(w) = wheel_sink {
        w.finish()?;
    }
    lift.finish();
    let stats = stats.finish();
    let lift_off = lift.into_events();
    let contact_stats = sim.contact_stats();
    if let Some(cs) = &contact_stats {
        let flights: u64 = cs.iter().map(|w| w.flights).sum();
        if flights > 0 {
            let worst = cs
                .iter()
                .filter_map(|w| w.largest_landing_load_n)
                .fold(0.0f64, f64::max);
            warnings.push(format!(
                "wheels left the ground {flights} times (unilateral contact, simulated exactly); largest landing load {:.1} kN",
                worst / 1e3
            ));
        }
    }
    if !lift_off.is_empty() {
        let worst = lift_off
            .iter()
            .map(|e| e.min_total_load_n)
            .fold(f64::INFINITY, f64::min);
        warnings.push(format!(
            "wheel lift-off: {} events (lowest total tire load {:.1} kN): the linear model does not hold there (docs/model.md §2.4)",
            lift_off.len(),
            worst / 1e3
        ));
    }
    let duration_s = if samples > 1 { last_t } else { 0.0 };
    Ok(SimReport {
        input: input_label.to_string(),
        conventions: "dynamic values about static equilibrium; loads positive in compression (Fd = kt (q - z) + ct (q' - z')); FCH/FDH positive rearwards; docs/conventions.md".into(),
        samples,
        duration_s,
        distance_m: duration_s * scn.run.speed,
        hold: hold_name(hold).to_string(),
        horizontal_load: horizontal_load_name(scn.run.horizontal_load).to_string(),
        contact: scn.run.contact.name().to_string(),
        static_loads: NamedStatics(*statics),
        channels: NamedStats(
            LOAD_COLUMNS[1..vehicle::N_CSV_COLUMNS]
                .iter()
                .map(|s| s.to_string())
                .zip(stats)
                .collect(),
        ),
        lift_off: lift_off.iter().map(LiftOff::from).collect(),
        contact_per_wheel: contact_stats.map(|cs| {
            cs.iter()
                .enumerate()
                .map(|(i, w)| WheelContact {
                    wheel: i + 1,
                    airborne_s: w.airborne_s,
                    airborne_share: w.airborne_share,
                    flights: w.flights,
                    landings: w.landings,
                    largest_landing_load_n: w.largest_landing_load_n,
                    largest_landing_time_s: w.largest_landing_time_s,
                })
                .collect()
        }),
        warnings,
    })
}

impl std::fmt::Display for SimReport {
    /// Static loads, dynamic RMS and peaks, lift-off.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "simulated {} samples, {:.1} s, {:.1} m (hold: {})",
            self.samples, self.duration_s, self.distance_m, self.hold
        )?;
        writeln!(
            f,
            "{:>7} {:>11} {:>11} {:>11} {:>11}",
            "load", "static kN", "RMS kN", "min kN", "max kN"
        )?;
        let find = |n: &str| self.channels.get(n).copied().unwrap_or_default();
        let st = &self.static_loads.0;
        let mut row = |name: String, stat: f64, s: ChannelStats| {
            writeln!(
                f,
                "{:>7} {:>11.2} {:>11.3} {:>11.3} {:>11.3}",
                name,
                stat / 1e3,
                s.rms / 1e3,
                s.min / 1e3,
                s.max / 1e3
            )
        };
        for (i, n) in BEARING_NAMES.iter().enumerate().take(4) {
            row(n.to_string(), st.fs[i], find(&format!("{n}_N")))?;
        }
        for n in ["FCH", "FDH"] {
            row(n.to_string(), 0.0, find(&format!("{n}_N")))?;
        }
        for w in 0..6 {
            row(
                format!("Fd{}", w + 1),
                st.tire[w],
                find(&format!("Fd{}_N", w + 1)),
            )?;
        }
        if let Some(cs) = &self.contact_per_wheel {
            writeln!(
                f,
                "tire contact: unilateral (tires only push; switched linear model, events located exactly)"
            )?;
            if cs.iter().all(|w| w.flights == 0) {
                write!(f, "  every tire stayed on the ground")?;
            } else {
                writeln!(
                    f,
                    "{:>7} {:>11} {:>9} {:>8} {:>20}",
                    "wheel", "airborne s", "share", "flights", "largest landing kN"
                )?;
                for w in cs {
                    writeln!(
                        f,
                        "{:>7} {:>11.3} {:>8.2}% {:>8} {:>20}",
                        w.wheel,
                        w.airborne_s,
                        100.0 * w.airborne_share,
                        w.flights,
                        w.largest_landing_load_n
                            .map(|v| format!("{:.2}", v / 1e3))
                            .unwrap_or_else(|| "-".into())
                    )?;
                }
            }
            return Ok(());
        }
        if self.lift_off.is_empty() {
            write!(
                f,
                "wheel lift-off: none (every total tire load stayed positive)"
            )?;
        } else {
            writeln!(
                f,
                "wheel lift-off: {} events (the linear model does not hold there):",
                self.lift_off.len()
            )?;
            let mut per = [(0usize, 0.0f64, 0.0f64); 6];
            for e in &self.lift_off {
                let w = e.wheel.clamp(1, 6) - 1;
                per[w].0 += 1;
                per[w].1 += e.duration_s;
                per[w].2 = per[w].2.min(e.min_total_load_n);
            }
            for (w, (n, d, m)) in per.iter().enumerate() {
                if *n > 0 {
                    writeln!(
                        f,
                        "  wheel {}: {} events, {:.3} s in all ({:.2} % of the time), lowest total load {:.2} kN",
                        w + 1,
                        n,
                        d,
                        100.0 * d / self.duration_s.max(f64::MIN_POSITIVE),
                        m / 1e3
                    )?;
                }
            }
        }
        Ok(())
    }
}
