//! The library pipeline end to end: pinned results, the road generated once, the sink
//! contract, streaming fatigue against fatigue from a written loads file.

use haulsim::{
    Chunk, CsvSink, NoProgress, Pipeline, RecordSink, Result, RunSinks, Scenario, Schema,
    SelectColumns,
};

/// The default scenario (3 km, paper sample 1) with the side-rail estimate, weakest
/// location's damage over the run, pinned to its bits: the value `haulsim run` printed into
/// `damage.csv` before the pipeline became a library (`6.793683438011259e-6` for
/// `L_shaft_bracket_bottom`). Any change of road, simulation, stress or counting changes it.
#[test]
fn regress_default_run_weakest_damage() {
    let scn = Scenario::from_toml(
        "[fatigue]\nstructure = \"rails\"\n[output]\ntime_histories = \"none\"\nroad_files = \"none\"\n",
        "test",
    )
    .unwrap();
    let p = Pipeline::new(scn).unwrap();
    let r = p.run(RunSinks::default(), &NoProgress).unwrap();
    let w = r.damage.weakest().unwrap();
    assert_eq!(w.location, "L_shaft_bracket_bottom");
    assert_eq!(
        w.damage.to_bits(),
        0x3edc_7ea9_7bdf_9a3b,
        "damage {:e} (pinned 6.793683438011259e-6)",
        w.damage
    );
    assert_eq!(p.road_generations(), 1);
}

/// Records what a sink is told.
#[derive(Default)]
struct Recorder {
    begins: usize,
    finishes: usize,
    columns: Vec<String>,
    next_row: u64,
    first_t: Vec<f64>,
}

impl RecordSink for Recorder {
    fn begin(&mut self, schema: &Schema) -> Result<()> {
        self.begins += 1;
        self.columns = schema.names().iter().map(|s| s.to_string()).collect();
        Ok(())
    }
    fn chunk(&mut self, chunk: &Chunk<'_>) -> Result<()> {
        assert_eq!(chunk.start(), self.next_row, "chunks are contiguous");
        assert_eq!(chunk.columns().len(), self.columns.len());
        self.next_row += chunk.len() as u64;
        if self.first_t.len() < 3 {
            self.first_t.extend(chunk.column(0).iter().take(3));
        }
        Ok(())
    }
    fn finish(&mut self) -> Result<()> {
        self.finishes += 1;
        Ok(())
    }
}

#[test]
fn one_road_for_every_stage_and_sinks_see_whole_histories() {
    let scn = Scenario::from_toml("[road]\nlength = 120.0\nseed = 5\n", "test").unwrap();
    let p = Pipeline::new(scn).unwrap();
    assert_eq!(p.road_generations(), 0);
    let (mut loads, mut wheels, mut grid) = (
        Recorder::default(),
        Recorder::default(),
        Recorder::default(),
    );
    let r = p
        .run(
            RunSinks {
                loads: vec![&mut loads],
                wheel_inputs: Some(&mut wheels),
                road: Some(&mut grid),
            },
            &NoProgress,
        )
        .unwrap();
    for (rec, rows) in [
        (&loads, r.simulation.samples as u64),
        (&wheels, r.simulation.samples as u64),
        (&grid, r.road.stats.points as u64),
    ] {
        assert_eq!((rec.begins, rec.finishes), (1, 1));
        assert_eq!(rec.next_row, rows);
    }
    assert_eq!(loads.columns.len(), haulsim::LOAD_COLUMNS.len());
    assert_eq!(&loads.first_t[..2], &[0.0, 0.005]);
    assert_eq!(wheels.columns[1], "q1_m");
    assert_eq!(grid.columns[0], "x_m");
    // More stages on the same pipeline: still one road.
    p.psd(&NoProgress).unwrap();
    p.road_stage(None, None, &NoProgress).unwrap();
    p.study_pass(0, 0, "the base scenario").unwrap();
    assert_eq!(p.road_generations(), 1);
    // The run's PSDs equal those of the psd stage (same road, same passes).
    let psd = p.psd(&NoProgress).unwrap();
    for c in 0..3 {
        assert_eq!(psd.class[c].density, r.psd.class[c].density);
        assert_eq!(psd.long[c].density, r.psd.long[c].density);
    }
    // simulate (streamed road) gives the same loads statistics as run (road in memory).
    let sim = p
        .simulate(haulsim::WheelInput::ScenarioRoad, &mut [], &NoProgress)
        .unwrap();
    for ((n, a), (m, b)) in sim.channels.0.iter().zip(&r.simulation.channels.0) {
        assert_eq!(n, m);
        assert_eq!((a.min, a.max, a.rms), (b.min, b.max, b.rms), "{n}");
    }
}

#[test]
fn streamed_lives_equal_lives_from_the_written_loads() {
    let dir = std::env::temp_dir().join(format!("haulsim-pipe-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("loads.csv");
    let scn = Scenario::from_toml("[road]\nlength = 150.0\n", "test").unwrap();
    let p = Pipeline::new(scn).unwrap();
    let mut csv = CsvSink::create(&path).unwrap();
    // Only the channels the location table needs, through a column selection.
    let names = ["t_s", "FSA_N", "FSB_N", "FSC_N", "FSD_N", "FCH_N", "FDH_N"];
    let mut sel = SelectColumns::new(&mut csv, names.iter().map(|s| s.to_string()).collect());
    let r = p
        .run(
            RunSinks {
                loads: vec![&mut sel],
                ..RunSinks::default()
            },
            &NoProgress,
        )
        .unwrap();
    let header = std::fs::read_to_string(&path).unwrap();
    assert!(header.starts_with(&(names.join(",") + "\n")));
    let from_file = p
        .fatigue_from_loads(&path, p.location_table().unwrap())
        .unwrap();
    assert_eq!(from_file.distance_m, r.damage.distance_m);
    for (a, b) in r.damage.lives.iter().zip(&from_file.lives) {
        // The CSV holds round-trip decimals: the same numbers, the same damage bits.
        assert_eq!(a.damage.to_bits(), b.damage.to_bits(), "{}", a.location);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A run over a streamed road (generated tile by tile in each pass, bounded memory) gives
/// the same results bit for bit as a run over the road held in memory: same road report,
/// loads statistics, PSDs and damage; the streamed run never holds the road. 14 km is three
/// tiles of the default tiling (2^17 points of 0.05 m), so the crossfades are crossed.
#[test]
fn streamed_and_held_roads_give_identical_runs() {
    let text = "[road]\nlength = 14000.0\nseed = 3\n[run]\nspeed = 10.0\nsample_rate = 130.0\n\
                [fatigue]\nstructure = \"rails\"\n";
    let run = |mode: haulsim::RoadMemory| {
        let p = Pipeline::new(Scenario::from_toml(text, "test").unwrap())
            .unwrap()
            .with_road_memory(mode);
        let mut grid = Recorder::default();
        let r = p
            .run(
                RunSinks {
                    loads: vec![],
                    wheel_inputs: None,
                    road: Some(&mut grid),
                },
                &NoProgress,
            )
            .unwrap();
        (r, grid.next_row, p.road_generations(), p.streams_road())
    };
    let (held, held_rows, held_gen, held_streams) = run(haulsim::RoadMemory::Held);
    let (streamed, streamed_rows, streamed_gen, streams) = run(haulsim::RoadMemory::Streamed);
    assert!(!held_streams && streams);
    assert_eq!((held_gen, streamed_gen), (1, 0));
    assert_eq!(held_rows, streamed_rows);
    assert_eq!(held_rows, 280_001);
    assert_eq!(
        format!("{:?}", held.road.stats),
        format!("{:?}", streamed.road.stats)
    );
    assert_eq!(held.road.check.psd_left, streamed.road.check.psd_left);
    assert_eq!(held.road.check.msc, streamed.road.check.msc);
    assert_eq!(held.road.preview.left, streamed.road.preview.left);
    assert_eq!(
        format!("{:?}", held.simulation.channels),
        format!("{:?}", streamed.simulation.channels)
    );
    for c in 0..3 {
        assert_eq!(held.psd.class[c].density, streamed.psd.class[c].density);
        assert_eq!(held.psd.long[c].density, streamed.psd.long[c].density);
    }
    assert_eq!(held.damage.lives.len(), streamed.damage.lives.len());
    for (a, b) in held.damage.lives.iter().zip(&streamed.damage.lives) {
        assert_eq!(a.damage.to_bits(), b.damage.to_bits(), "{}", a.location);
    }
}
