//! The targets: each writes its input where haulsim reads it and calls the library the way
//! the command does, returning the exit code the command would have had. A result that would
//! have been written with a non-finite number counts as exit code 1 (a defect).

use std::path::Path;

use rand_chacha::ChaCha8Rng;

use crate::mutate;
use crate::{Outcome, Target};
use haulsim::plausibility::{Budget, Stage};
use haulsim::{Error, NoProgress, Pipeline, RunSinks, Scenario, WheelInput, WheelTable};

fn code_of(e: &Error) -> Outcome {
    Outcome::from_error(e)
}

fn internal(msg: impl Into<String>) -> Outcome {
    Outcome {
        code: 1,
        message: msg.into(),
    }
}

fn write(scratch: &Path, name: &str, data: &[u8]) -> std::path::PathBuf {
    let p = scratch.join(name);
    let _ = std::fs::write(&p, data);
    p
}

/// Structured or byte-level, half and half.
fn text_mutation(
    rng: &mut ChaCha8Rng,
    input: &mut Vec<u8>,
    other: &[u8],
    structured: fn(&mut ChaCha8Rng, &mut Vec<u8>, &[u8]),
    max_len: usize,
) {
    use rand::RngExt;
    if rng.random_bool(0.6) {
        structured(rng, input, other);
    } else {
        mutate::bytes(rng, input, other, max_len);
    }
}

// ---------------------------------------------------------------------------------------------

/// Seed scenarios: the template and short variants.
pub fn scenario_seeds() -> Vec<Vec<u8>> {
    vec![
        haulsim::scenario::DEFAULT_SCENARIO_TOML.as_bytes().to_vec(),
        b"".to_vec(),
        b"[road]\nlength = 300.0\nseed = 7\n".to_vec(),
        b"[road]\nlength = 60.0\n[road.bosses]\nheight = 0.15\nratio = 0.12\n[run]\ncontact = \"linear\"\n"
            .to_vec(),
        b"[road]\nclass = \"D\"\nreference_wavenumber = 0.15915494309189535\npsd_at_reference = 64e-6\n[road.coherence]\nmodel = \"paper-eq4\"\n"
            .to_vec(),
        b"[fatigue]\nmean_stress = \"fkm\"\nresidue = \"repeated\"\n[fatigue.sn]\ncutoff_cycles = 1e8\nminer = \"haibach\"\n"
            .to_vec(),
        b"[vehicle]\nspring_track = 1.2\n[vehicle.front_axle]\nmass = 900.0\ntire_damping = 0.0\n[run]\nsample_rate = 500.0\nhold = \"foh\"\n"
            .to_vec(),
    ]
}

/// `scenario`: a scenario file read, validated, the truck's modes computed (the `modes`
/// command) and the work of `run` estimated.
pub struct ScenarioTarget;

impl Target for ScenarioTarget {
    fn name(&self) -> &'static str {
        "scenario"
    }
    fn seeds(&self) -> Vec<Vec<u8>> {
        scenario_seeds()
    }
    fn mutate(&self, rng: &mut ChaCha8Rng, input: &mut Vec<u8>, other: &[u8]) {
        text_mutation(rng, input, other, mutate::toml, 1 << 16);
    }
    fn exec(&self, input: &[u8], scratch: &Path) -> Outcome {
        let p = write(scratch, "scenario.toml", input);
        let scn = match Scenario::from_file(&p) {
            Ok(s) => s,
            Err(e) => return code_of(&e),
        };
        let pipeline = match Pipeline::new(scn) {
            Ok(p) => p,
            Err(e) => return code_of(&e),
        };
        match pipeline.modes() {
            Err(e) => code_of(&e),
            Ok(r) => {
                for m in &r.modes {
                    if !(m.frequency_hz.is_finite() && m.damping_ratio.is_finite())
                        || m.damping_ratio < -1e-9
                    {
                        return internal(format!(
                            "modes: a mode of a validated scenario is not physical: {} Hz, zeta {}",
                            m.frequency_hz, m.damping_ratio
                        ));
                    }
                }
                // The budget estimate of every stage must be computable.
                for stage in [
                    Stage::Road { files: true },
                    Stage::Simulate { files: true },
                    Stage::Psd,
                    Stage::Run,
                    Stage::Study { cases: 17 },
                ] {
                    let w = haulsim::plausibility::estimate(&pipeline, stage);
                    if w.samples.is_nan() || w.output_bytes.is_nan() || w.memory_bytes.is_nan() {
                        return internal(format!("budget estimate is NaN: {w:?}"));
                    }
                }
                Outcome::ok()
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------

/// Seeds of the `run` target: short roads, so that a valid scenario runs in milliseconds.
pub fn run_seeds() -> Vec<Vec<u8>> {
    // The PSD stage needs 10 s of simulation: 40 m at 2.78 m/s is 12.5 s.
    vec![
        b"[road]\nlength = 40.0\nseed = 3\n[road.bosses]\nsection_length = 20.0\n".to_vec(),
        b"[road]\nlength = 45.0\n[road.bosses]\nheight = 0.15\nsection_length = 20.0\n[run]\ncontact = \"unilateral\"\nspeed = 3.5\n"
            .to_vec(),
        b"[road]\nlength = 40.0\n[road.bosses]\nheight = 0.0\n[run]\ncontact = \"linear\"\nhold = \"foh\"\n[fatigue]\nmean_stress = \"swt\"\n"
            .to_vec(),
        b"[road]\nlength = 42.0\nclass = \"H\"\n[road.bosses]\nsection_length = 15.0\n[fatigue.sn]\ncutoff_cycles = 1e8\n"
            .to_vec(),
        b"[road]\nlength = 40.0\nspacing = 0.1\nn_max = 2.0\n[run]\nsample_rate = 150.0\n[vehicle.rear_axle]\ntire_damping = 20000.0\n"
            .to_vec(),
    ]
}

/// Samples a `run` execution may simulate (a larger run is refused, as the CLI refuses work
/// over its budget, with exit code 2).
pub const RUN_MAX_SAMPLES: usize = 4000;

/// `run`: a scenario driven through road, simulation and fatigue (stats only, no files).
pub struct RunTarget;

impl Target for RunTarget {
    fn name(&self) -> &'static str {
        "run"
    }
    fn seeds(&self) -> Vec<Vec<u8>> {
        run_seeds()
    }
    fn mutate(&self, rng: &mut ChaCha8Rng, input: &mut Vec<u8>, other: &[u8]) {
        // Mostly values: the parser has its own target; here the stages behind it count.
        use rand::RngExt;
        match rng.random_range(0..10) {
            0..=7 => mutate::toml_value(rng, input),
            8 => mutate::toml(rng, input, other),
            _ => mutate::bytes(rng, input, other, 1 << 14),
        }
    }
    fn exec(&self, input: &[u8], scratch: &Path) -> Outcome {
        let p = write(scratch, "run.toml", input);
        match Scenario::from_file(&p) {
            Ok(s) => run_scenario(s),
            Err(e) => code_of(&e),
        }
    }
}

/// The budget of a `run` execution: a larger run is refused, as the command line refuses
/// work over its budget, with exit code 2.
pub fn fuzz_budget() -> Budget {
    Budget {
        max_samples: 2.0 * RUN_MAX_SAMPLES as f64,
        max_output_bytes: f64::INFINITY,
        max_memory_bytes: 64.0 * 1024.0 * 1024.0,
        allow_large: false,
    }
}

/// The whole chain of a scenario in one pass (road check, simulation, PSDs, lives), no files.
pub fn run_scenario(scn: Scenario) -> Outcome {
    let pipeline = match Pipeline::new(scn) {
        Ok(p) => p.with_budget(fuzz_budget()),
        Err(e) => return code_of(&e),
    };
    match pipeline.run(RunSinks::default(), &NoProgress) {
        Err(e) => code_of(&e),
        Ok(r) => {
            for (name, s) in &r.simulation.channels.0 {
                if !(s.rms.is_finite() && s.min.is_finite() && s.max.is_finite()) {
                    return internal(format!("run: channel {name} is not finite"));
                }
            }
            lives_finite(&r.damage.lives)
        }
    }
}

fn lives_finite(lives: &[haulsim::LocationLife]) -> Outcome {
    for l in lives {
        if !(l.damage.is_finite() && l.residue_share.is_finite() && l.damage >= 0.0) {
            return internal(format!(
                "fatigue: location {} has damage {} and residue share {}",
                l.location, l.damage, l.residue_share
            ));
        }
        if l.life_km.is_nan() || l.life_km <= 0.0 {
            return internal(format!(
                "fatigue: location {} has life {} km",
                l.location, l.life_km
            ));
        }
    }
    Outcome::ok()
}

// ---------------------------------------------------------------------------------------------

/// A small wheel-input table: a 1 mm step on the front wheels, 5 ms steps.
pub fn wheel_seed(rows: usize, with_dq: bool) -> Vec<u8> {
    let mut s = String::from("t_s,q1_m,q2_m,q3_m,q4_m,q5_m,q6_m");
    if with_dq {
        s.push_str(",dq1_mps,dq2_mps,dq3_mps,dq4_mps,dq5_mps,dq6_mps");
    }
    s.push('\n');
    for i in 0..rows {
        let q = if i >= rows / 4 { 0.001 } else { 0.0 };
        s.push_str(&format!("{},{q},{q},0,0,{q},0", i as f64 * 0.005));
        if with_dq {
            s.push_str(",0,0,0,0,0,0");
        }
        s.push('\n');
    }
    s.into_bytes()
}

/// `wheels`: a wheel-input CSV read and simulated (`simulate --wheel-inputs`, stats only).
pub struct WheelsTarget;

impl Target for WheelsTarget {
    fn name(&self) -> &'static str {
        "wheels"
    }
    fn seeds(&self) -> Vec<Vec<u8>> {
        vec![
            wheel_seed(40, false),
            wheel_seed(25, true),
            wheel_seed(2, false),
        ]
    }
    fn mutate(&self, rng: &mut ChaCha8Rng, input: &mut Vec<u8>, other: &[u8]) {
        text_mutation(rng, input, other, mutate::csv, 1 << 16);
    }
    fn exec(&self, input: &[u8], scratch: &Path) -> Outcome {
        let p = write(scratch, "wheels.csv", input);
        let table = match WheelTable::read(&p) {
            Ok(t) => t,
            Err(e) => return code_of(&e),
        };
        if table.q.len() > RUN_MAX_SAMPLES {
            return Outcome {
                code: 2,
                message: "fuzz budget".into(),
            };
        }
        let pipeline = match Pipeline::new(Scenario::embedded_default()) {
            Ok(p) => p,
            Err(e) => return internal(e.to_string()),
        };
        let table_lib = match pipeline.location_table() {
            Ok(t) => t,
            Err(e) => return internal(e.to_string()),
        };
        let mut life = match haulsim::LifeAccumulator::new(
            table_lib,
            pipeline.scenario(),
            pipeline.static_loads(),
        ) {
            Ok(l) => l,
            Err(e) => return internal(e.to_string()),
        };
        let report =
            match pipeline.simulate(WheelInput::Table(&table), &mut [&mut life], &NoProgress) {
                Ok(r) => r,
                Err(e) => return code_of(&e),
            };
        for (name, s) in &report.channels.0 {
            if !(s.rms.is_finite() && s.min.is_finite() && s.max.is_finite()) {
                return internal(format!("simulate: channel {name} is not finite"));
            }
        }
        lives_finite(&life.lives(report.distance_m))
    }
}

// ---------------------------------------------------------------------------------------------

/// A loads table as `simulate` writes it (every channel; 100 rows of a damped oscillation).
pub fn loads_seed(rows: usize) -> Vec<u8> {
    let cols = haulsim::LOAD_COLUMNS;
    let mut s = cols.join(",");
    s.push('\n');
    for i in 0..rows {
        let t = i as f64 * 0.005;
        s.push_str(&format!("{t}"));
        for (k, c) in cols.iter().enumerate().skip(1) {
            if c.starts_with("contact") {
                s.push_str(",1");
            } else {
                let v = 1e3 * (k as f64) * (t * (3.0 + k as f64)).sin() * (-t).exp();
                s.push_str(&format!(",{v:.8e}"));
            }
        }
        s.push('\n');
    }
    s.into_bytes()
}

/// `loads`: `fatigue --loads` on a loads table with the built-in locations.
pub struct LoadsTarget;

impl Target for LoadsTarget {
    fn name(&self) -> &'static str {
        "loads"
    }
    fn seeds(&self) -> Vec<Vec<u8>> {
        vec![loads_seed(60), loads_seed(3)]
    }
    fn mutate(&self, rng: &mut ChaCha8Rng, input: &mut Vec<u8>, other: &[u8]) {
        text_mutation(rng, input, other, mutate::csv, 1 << 17);
    }
    fn exec(&self, input: &[u8], scratch: &Path) -> Outcome {
        let p = write(scratch, "loads.csv", input);
        let pipeline = match Pipeline::new(Scenario::embedded_default()) {
            Ok(p) => p,
            Err(e) => return internal(e.to_string()),
        };
        let table = match pipeline.location_table() {
            Ok(t) => t,
            Err(e) => return internal(e.to_string()),
        };
        match pipeline.fatigue_from_loads(&p, table) {
            Err(e) => code_of(&e),
            Ok(s) => lives_finite(&s.lives),
        }
    }
}

// ---------------------------------------------------------------------------------------------

/// A location table: three locations on two channels.
pub fn locations_seed() -> Vec<u8> {
    b"location,region,x_m,y_m,z_m,FSA_Pa_per_N,FSC_Pa_per_N\np,front,0,0.4,0.15,2000,0\nq,rear,1,-0.4,-0.15,0,3000\nr,mid,0.5,0.4,0.15,1000,1000\n"
        .to_vec()
}

/// `locations`: `fatigue --locations` with a fixed small loads table.
pub struct LocationsTarget;

impl Target for LocationsTarget {
    fn name(&self) -> &'static str {
        "locations"
    }
    fn seeds(&self) -> Vec<Vec<u8>> {
        let builtin = Pipeline::new(Scenario::embedded_default())
            .and_then(|p| p.location_table())
            .map(|t| t.to_csv().into_bytes())
            .unwrap_or_default();
        vec![locations_seed(), builtin]
    }
    fn mutate(&self, rng: &mut ChaCha8Rng, input: &mut Vec<u8>, other: &[u8]) {
        text_mutation(rng, input, other, mutate::csv, 1 << 16);
    }
    fn exec(&self, input: &[u8], scratch: &Path) -> Outcome {
        let loads = scratch.join("fixed-loads.csv");
        if !loads.exists() {
            let _ = std::fs::write(&loads, loads_seed(60));
        }
        let p = write(scratch, "locations.csv", input);
        let table = match haulsim::stress::LocationTable::from_csv(&p) {
            Ok(t) => t,
            Err(e) => return code_of(&e),
        };
        let pipeline = match Pipeline::new(Scenario::embedded_default()) {
            Ok(p) => p,
            Err(e) => return internal(e.to_string()),
        };
        match pipeline.fatigue_from_loads(&loads, table) {
            Err(e) => code_of(&e),
            Ok(s) => lives_finite(&s.lives),
        }
    }
}

// ---------------------------------------------------------------------------------------------

/// `.npy` (version 1.0) bytes of a 1-D float64 array, as numpy writes them.
pub fn npy_seed(x: &[f64]) -> Vec<u8> {
    let mut header = format!(
        "{{'descr': '<f8', 'fortran_order': False, 'shape': ({},), }}",
        x.len()
    );
    let total = 10 + header.len() + 1;
    header.push_str(&" ".repeat((64 - total % 64) % 64));
    header.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    for v in x {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out
}

fn rainflow_outcome(o: &haulsim::rainflow_cmd::RainflowOptions) -> Outcome {
    match haulsim::rainflow_cmd::rainflow(o) {
        Err(e) => code_of(&e),
        Ok(r) => {
            if !(r.pseudo_damage.is_finite() && r.residue_share.is_finite() && r.count.is_finite())
            {
                return internal(format!(
                    "rainflow: pseudo damage {}, residue share {}",
                    r.pseudo_damage, r.residue_share
                ));
            }
            Outcome::ok()
        }
    }
}

/// `npy`: `rainflow --input x.npy`, summary and cycles.
pub struct NpyTarget;

impl Target for NpyTarget {
    fn name(&self) -> &'static str {
        "npy"
    }
    fn seeds(&self) -> Vec<Vec<u8>> {
        let walk: Vec<f64> = (0..200).map(|i| ((i * 7919) % 113) as f64 - 56.0).collect();
        vec![
            npy_seed(&[-2.0, 1.0, -3.0, 5.0, -1.0, 3.0, -4.0, 4.0, -2.0]),
            npy_seed(&[]),
            npy_seed(&walk),
        ]
    }
    fn mutate(&self, rng: &mut ChaCha8Rng, input: &mut Vec<u8>, other: &[u8]) {
        use rand::RngExt;
        if rng.random_bool(0.6) {
            mutate::npy(rng, input);
        } else {
            mutate::bytes(rng, input, other, 1 << 14);
        }
    }
    fn exec(&self, input: &[u8], scratch: &Path) -> Outcome {
        let p = write(scratch, "signal.npy", input);
        let summary = input.len().is_multiple_of(2);
        rainflow_outcome(&haulsim::rainflow_cmd::RainflowOptions {
            input: p,
            column: None,
            no_header: false,
            residue: "half".into(),
            summary,
            slope: 5.0,
        })
    }
}

/// `rainflow_csv`: `rainflow --input x.csv [--column x]`.
pub struct RainflowCsvTarget;

impl Target for RainflowCsvTarget {
    fn name(&self) -> &'static str {
        "rainflow_csv"
    }
    fn seeds(&self) -> Vec<Vec<u8>> {
        vec![
            b"t,x\n0,-2\n1,1\n2,-3\n3,5\n4,-1\n5,3\n6,-4\n7,4\n8,-2\n".to_vec(),
            b"x\n1\n2\n1\n".to_vec(),
            b"x,x\n1,2\n3,4\n".to_vec(),
        ]
    }
    fn mutate(&self, rng: &mut ChaCha8Rng, input: &mut Vec<u8>, other: &[u8]) {
        text_mutation(rng, input, other, mutate::csv, 1 << 16);
    }
    fn exec(&self, input: &[u8], scratch: &Path) -> Outcome {
        let p = write(scratch, "signal.csv", input);
        let column = if input.len().is_multiple_of(3) {
            None
        } else {
            Some("x".to_string())
        };
        rainflow_outcome(&haulsim::rainflow_cmd::RainflowOptions {
            input: p,
            column,
            no_header: input.len().is_multiple_of(5),
            residue: ["half", "repeated", "discard"][input.len() % 3].into(),
            summary: input.len().is_multiple_of(2),
            slope: 5.0,
        })
    }
}

// ---------------------------------------------------------------------------------------------

/// Loads as a binary time-history file: the rows of [`loads_seed`], every channel.
fn loads_table(rows: usize) -> Option<haulsim_io::Table> {
    let cols = haulsim::LOAD_COLUMNS;
    let schema = haulsim_io::Schema::new(cols.iter().copied()).ok()?;
    let mut data = haulsim_io::Chunk::new(cols.len());
    let mut row = vec![0.0; cols.len()];
    for i in 0..rows {
        let t = i as f64 * 0.005;
        row[0] = t;
        for (k, c) in cols.iter().enumerate().skip(1) {
            row[k] = if c.starts_with("contact") {
                1.0
            } else {
                1e3 * (k as f64) * (t * (3.0 + k as f64)).sin() * (-t).exp()
            };
        }
        data.push_row(&row);
    }
    let meta = haulsim_io::Metadata::new().with("haulsim.kind", "loads");
    haulsim_io::Table::new(schema, meta, data)
}

/// The bytes of a loads table written in the format of `ext` (`parquet` or `rsp`).
fn binary_loads_seed(ext: &str, rows: usize) -> Vec<u8> {
    let dir = std::env::temp_dir().join(format!("haulsim-fuzz-seed-{}", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    let p = dir.join(format!("loads-{rows}.{ext}"));
    let bytes = loads_table(rows)
        .and_then(|t| haulsim_io::write_table(&p, &t, &haulsim_io::WriteOptions::default()).ok())
        .and_then(|_| std::fs::read(&p).ok())
        .unwrap_or_default();
    let _ = std::fs::remove_file(&p);
    bytes
}

/// A table file read the way `fatigue --loads` reads one: the reader with its checks, then,
/// when it reads, the fatigue chain on it. Read values must be finite or refused.
fn table_file_outcome(p: &Path) -> Outcome {
    let v = haulsim_io::Validation::default();
    // The reader by itself (every format's checks), then the command's own reading.
    if let Err(e) = haulsim::read_table_file(p, &v) {
        return code_of(&e);
    }
    let pipeline = match Pipeline::new(Scenario::embedded_default()) {
        Ok(p) => p,
        Err(e) => return internal(e.to_string()),
    };
    let table = match pipeline.location_table() {
        Ok(t) => t,
        Err(e) => return internal(e.to_string()),
    };
    match pipeline.fatigue_from_loads(p, table) {
        Err(e) => code_of(&e),
        Ok(s) => lives_finite(&s.lives),
    }
}

/// Byte-level mutation of a binary file, with a bias to small, local edits (one byte, a run of
/// bytes, a truncation) so that most inputs stay close to a valid file.
fn binary_mutation(rng: &mut ChaCha8Rng, input: &mut Vec<u8>, other: &[u8], max_len: usize) {
    use rand::RngExt;
    if input.is_empty() {
        mutate::bytes(rng, input, other, max_len);
        return;
    }
    match rng.random_range(0..6) {
        0 => {
            let i = rng.random_range(0..input.len());
            input[i] = rng.random();
        }
        1 => {
            let i = rng.random_range(0..input.len());
            input[i] ^= 1 << rng.random_range(0..8);
        }
        2 => {
            let n = rng.random_range(0..input.len());
            input.truncate(n);
        }
        3 => {
            // An interesting integer (a length, a count, an offset) at a random place.
            let vals: [u32; 8] = [0, 1, 0x7f, 0xff, 0xffff, 0x7fff_ffff, 0xffff_ffff, 1 << 20];
            let v = *mutate::pick(rng, &vals);
            let i = rng.random_range(0..input.len());
            for (k, b) in v.to_le_bytes().iter().enumerate() {
                if let Some(x) = input.get_mut(i + k) {
                    *x = *b;
                }
            }
        }
        _ => mutate::bytes(rng, input, other, max_len),
    }
}

/// `parquet`: `fatigue --loads loads.parquet` (the Parquet reader and what follows it).
pub struct ParquetTarget;

impl Target for ParquetTarget {
    fn name(&self) -> &'static str {
        "parquet"
    }
    fn seeds(&self) -> Vec<Vec<u8>> {
        vec![
            binary_loads_seed("parquet", 60),
            binary_loads_seed("parquet", 3),
            binary_loads_seed("parquet", 400),
        ]
    }
    fn mutate(&self, rng: &mut ChaCha8Rng, input: &mut Vec<u8>, other: &[u8]) {
        use rand::RngExt;
        // Half the time an edit in place that keeps the length and the 8-byte tail (footer
        // length and magic), so the metadata decoder and the page checks behind it are reached.
        if rng.random_bool(0.5) && input.len() > 16 {
            let i = rng.random_range(0..input.len() - 8);
            match rng.random_range(0..3) {
                0 => input[i] ^= 1 << rng.random_range(0..8),
                1 => input[i] = rng.random(),
                _ => {
                    let v: [u8; 4] =
                        *mutate::pick(rng, &[[0xff; 4], [0; 4], [0x7f, 0xff, 0xff, 0xff]]);
                    for (k, b) in v.iter().enumerate() {
                        if i + k < input.len() - 8 {
                            input[i + k] = *b;
                        }
                    }
                }
            }
        } else {
            binary_mutation(rng, input, other, 1 << 17);
        }
    }
    fn exec(&self, input: &[u8], scratch: &Path) -> Outcome {
        table_file_outcome(&write(scratch, "loads.parquet", input))
    }
}

/// `rpc3`: `fatigue --loads loads.rsp` (the RPC-III reader and what follows it).
pub struct Rpc3Target;

impl Target for Rpc3Target {
    fn name(&self) -> &'static str {
        "rpc3"
    }
    fn seeds(&self) -> Vec<Vec<u8>> {
        vec![
            binary_loads_seed("rsp", 60),
            binary_loads_seed("rsp", 3),
            include_bytes!("../../reference/rpc3/ncode_test1.rsp").to_vec(),
        ]
    }
    fn mutate(&self, rng: &mut ChaCha8Rng, input: &mut Vec<u8>, other: &[u8]) {
        use rand::RngExt;
        // The header is 128-byte ASCII records: edit a value there half the time.
        if rng.random_bool(0.5) && input.len() > 512 {
            let rec = rng.random_range(0..input.len().min(8192) / 128);
            // A record is a 32-byte key and a 96-byte value: replace the whole value by a
            // number (padded as the format pads) most of the time, else write one inside it.
            let whole = rng.random_bool(0.75);
            let at = rec * 128 + 32 + if whole { 0 } else { rng.random_range(0..96) };
            let cur = input
                .get(rec * 128 + 32..rec * 128 + 128)
                .and_then(|v| std::str::from_utf8(v).ok())
                .and_then(|v| v.trim_matches(|c: char| c == '\0' || c == ' ').parse().ok());
            let mut s = mutate::number(rng, cur).into_bytes();
            if whole {
                s.resize(96, 0);
            }
            for (k, b) in s.iter().enumerate() {
                if let Some(x) = input.get_mut(at + k) {
                    *x = *b;
                }
            }
        } else {
            binary_mutation(rng, input, other, 1 << 17);
        }
    }
    fn exec(&self, input: &[u8], scratch: &Path) -> Outcome {
        table_file_outcome(&write(scratch, "loads.rsp", input))
    }
}

/// `opencrg`: an OpenCRG road file read (ASCII or binary data) and its wheel tracks taken.
pub struct OpenCrgTarget;

impl Target for OpenCrgTarget {
    fn name(&self) -> &'static str {
        "opencrg"
    }
    fn seeds(&self) -> Vec<Vec<u8>> {
        vec![
            include_bytes!("../../reference/opencrg/asam_handmade_straight_minimalist.crg")
                .to_vec(),
            include_bytes!("../../reference/opencrg/asam_handmade_curved_banked_sloped.crg")
                .to_vec(),
            include_bytes!("../../reference/opencrg/pyopencrg_curved_banked_sloped_krbi.crg")
                .to_vec(),
            include_bytes!("../../reference/opencrg/pyopencrg_synthetic_krbi.crg").to_vec(),
            include_bytes!("../../reference/opencrg/pyopencrg_synthetic_kdbi.crg").to_vec(),
        ]
    }
    fn mutate(&self, rng: &mut ChaCha8Rng, input: &mut Vec<u8>, other: &[u8]) {
        use rand::RngExt;
        // The header is text up to the `$$$$` line; the data after it is text or binary.
        let head = input
            .windows(4)
            .position(|w| w == b"$$$$")
            .unwrap_or(input.len());
        match rng.random_range(0..10) {
            0..=3 => {
                if !mutate::number_token(rng, input) {
                    binary_mutation(rng, input, other, 1 << 17);
                }
            }
            4..=5 => mutate::lines(rng, input, head),
            6 => mutate::csv(rng, input, other),
            _ => binary_mutation(rng, input, other, 1 << 17),
        }
    }
    fn exec(&self, input: &[u8], scratch: &Path) -> Outcome {
        let p = write(scratch, "road.crg", input);
        let grid = match haulsim_io::read_crg(&p) {
            Ok(g) => g,
            Err(e) => return code_of(&haulsim::io_error(e)),
        };
        let track = 2.0;
        match grid.wheel_tracks(track) {
            Err(e) => code_of(&haulsim::io_error(e)),
            Ok(w) => {
                let t = w.to_table(&p, track);
                if t.data.columns().iter().flatten().any(|v| !v.is_finite()) {
                    return internal("opencrg: a table value is not finite");
                }
                if w.x_m
                    .iter()
                    .chain(&w.left_m)
                    .chain(&w.right_m)
                    .any(|v| !v.is_finite())
                {
                    return internal("opencrg: a wheel track is not finite");
                }
                Outcome::ok()
            }
        }
    }
}

/// A small ladder frame: two rails, two crossmembers, a load on each rail.
pub fn frame_seed() -> Vec<u8> {
    b"[material]\nE = 2.1e11\nG = 8.08e10\ndensity = 7850.0\n\n\
[[section]]\nname = \"rail\"\nshape = \"channel\"\nh = 0.3\nb = 0.08\nt_web = 0.008\nt_flange = 0.008\n\n\
[[section]]\nname = \"cross\"\nshape = \"tube\"\nd = 0.1\nt = 0.006\n\n\
[[node]]\nid = \"L0\"\nx = 0.0\ny = 0.45\nz = 0.0\n\
[[node]]\nid = \"L1\"\nx = 2.0\ny = 0.45\nz = 0.0\n\
[[node]]\nid = \"R0\"\nx = 0.0\ny = -0.45\nz = 0.0\n\
[[node]]\nid = \"R1\"\nx = 2.0\ny = -0.45\nz = 0.0\n\n\
[[member]]\nid = \"rl\"\nfrom = \"L0\"\nto = \"L1\"\nsection = \"rail\"\nup = [0.0, 0.0, 1.0]\ndivisions = 2\n\
[[member]]\nid = \"rr\"\nfrom = \"R0\"\nto = \"R1\"\nsection = \"rail\"\nup = [0.0, 0.0, 1.0]\ndivisions = 2\n\
[[member]]\nid = \"c0\"\nfrom = \"L0\"\nto = \"R0\"\nsection = \"cross\"\nup = [0.0, 0.0, 1.0]\n\
[[member]]\nid = \"c1\"\nfrom = \"L1\"\nto = \"R1\"\nsection = \"cross\"\nup = [0.0, 0.0, 1.0]\n\n\
[[mass]]\nnode = \"L1\"\nmass = 100.0\n\n\
[[load]]\nchannel = \"FSA\"\nnode = \"L0\"\ndirection = [0.0, 0.0, 1.0]\n\
[[load]]\nchannel = \"FSB\"\nnode = \"R1\"\ndirection = [0.0, 0.0, 1.0]\n"
        .to_vec()
}

/// `frame`: a frame description read, the FE model built and factorised, every unit-load
/// case solved with inertia relief and the stress table formed (`haulsim frame`).
pub struct FrameTarget;

impl Target for FrameTarget {
    fn name(&self) -> &'static str {
        "frame"
    }
    fn seeds(&self) -> Vec<Vec<u8>> {
        vec![frame_seed()]
    }
    fn mutate(&self, rng: &mut ChaCha8Rng, input: &mut Vec<u8>, other: &[u8]) {
        use rand::RngExt;
        match rng.random_range(0..10) {
            0..=2 => mutate::toml_value(rng, input),
            3..=5 => {
                if !mutate::number_token(rng, input) {
                    mutate::toml_value(rng, input);
                }
            }
            6..=7 => mutate::toml(rng, input, other),
            _ => mutate::bytes(rng, input, other, 1 << 15),
        }
    }
    fn exec(&self, input: &[u8], _scratch: &Path) -> Outcome {
        let text = match std::str::from_utf8(input) {
            Ok(t) => t,
            Err(_) => {
                return Outcome {
                    code: 2,
                    message: "frame: not UTF-8".into(),
                };
            }
        };
        let model = match frame::Model::from_toml_str(text, "frame.toml") {
            Ok(m) => m,
            Err(e) => return frame_outcome(&e),
        };
        // A fuzzed frame may subdivide into many elements: the budget of one execution.
        let elements: usize = model.members.iter().map(|m| m.divisions.max(1)).sum();
        if elements > 400 {
            return Outcome {
                code: 2,
                message: "fuzz budget".into(),
            };
        }
        let s = match frame::Structure::new(&model) {
            Ok(s) => s,
            Err(e) => return frame_outcome(&e),
        };
        let unit = match s.unit_cases() {
            Ok(u) => u,
            Err(e) => return frame_outcome(&e),
        };
        let table = frame::StressTable::new(&s, &unit.cases);
        let finite = table.locations.iter().all(|l| {
            l.pos
                .iter()
                .chain(&l.normal)
                .chain(&l.shear)
                .all(|v| v.is_finite())
        });
        if !finite {
            return internal("frame: a stress coefficient is not finite");
        }
        // The table as `fatigue --locations` reads it: written, then read back with its checks
        // (a coefficient out of the plausible range is refused there, with code 2).
        match haulsim::stress::LocationTable::parse(&table.to_csv(), Path::new("locations.csv")) {
            Ok(_) => Outcome::ok(),
            Err(e) => code_of(&e),
        }
    }
}

/// Every frame error is caused by the frame description (a parse error, an item that is not
/// valid, a structure that is a mechanism): exit code 2.
fn frame_outcome(e: &frame::Error) -> Outcome {
    Outcome {
        code: 2,
        message: e.to_string(),
    }
}

/// Every target, in report order.
pub fn all() -> Vec<Box<dyn Target>> {
    vec![
        Box::new(ScenarioTarget),
        Box::new(RunTarget),
        Box::new(WheelsTarget),
        Box::new(LoadsTarget),
        Box::new(LocationsTarget),
        Box::new(NpyTarget),
        Box::new(RainflowCsvTarget),
        Box::new(ParquetTarget),
        Box::new(Rpc3Target),
        Box::new(OpenCrgTarget),
        Box::new(FrameTarget),
    ]
}
