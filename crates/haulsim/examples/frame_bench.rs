//! Benchmark of the frame FE inside the run, side by side in one process:
//!
//! 1. parsing, assembling, factoring and solving every inertia-relief unit case of the
//!    built-in frame plus the stress-influence table (target < 100 ms);
//! 2. the default `run` (the embedded scenario, time histories off) with
//!    `structure = "frame"` against `structure = "rails"` (target: at most 1.5x).
//!
//! `cargo run --release -p haulsim --example frame_bench -- [REPEATS] [ROAD_LENGTH_M]`
//! (defaults 5 and the default scenario's 3000 m). Prints the medians; no assertions.

use std::time::Instant;

use haulsim::frame_stage::{FrameAnalysis, FrameSource};
use haulsim::{NoProgress, Pipeline, RunSinks, Scenario};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let repeats: usize = args.get(1).map(|s| s.parse()).transpose()?.unwrap_or(5);
    let length: Option<f64> = args.get(2).map(|s| s.parse()).transpose()?;
    let mut fe = Vec::new();
    let mut info = String::new();
    for _ in 0..repeats.max(3) {
        let t = Instant::now();
        let f = FrameAnalysis::new(FrameSource::of(None)?, frame::Torsion::Vlasov)?;
        fe.push(t.elapsed().as_secs_f64());
        info = format!(
            "{} elements, {} DOFs, {} channels, {} recovery points",
            f.structure.elements.len(),
            f.structure.n_dofs(),
            f.stress.channels.len(),
            f.stress.locations.len()
        );
    }
    let road = length.map_or(String::new(), |l| format!("[road]\nlength = {l}\n"));
    let mut times = Vec::new();
    for structure in ["rails", "frame"] {
        let text = format!(
            "{road}[fatigue]\nstructure = \"{structure}\"\n[output]\ntime_histories = \"none\"\nroad_files = \"none\"\n"
        );
        let mut t_run = Vec::new();
        for _ in 0..repeats.max(1) {
            let scn = Scenario::from_toml(&text, structure)?;
            let t = Instant::now();
            let p = Pipeline::new(scn)?;
            let r = p.run(RunSinks::default(), &NoProgress)?;
            t_run.push(t.elapsed().as_secs_f64());
            std::hint::black_box(r);
        }
        times.push((structure, median(t_run)));
    }
    println!("| work item | time | target |");
    println!("|---|---|---|");
    println!(
        "| built-in frame: parse, assemble, factor, solve all unit cases, stress table ({info}) | {:.1} ms | < 100 ms |",
        1e3 * median(fe)
    );
    for (s, t) in &times {
        println!("| default run, structure = \"{s}\" | {t:.3} s | |");
    }
    println!(
        "| ratio frame / rails | {:.2} | <= 1.5 |",
        times[1].1 / times[0].1
    );
    Ok(())
}
