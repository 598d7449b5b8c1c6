//! The frame FE model inside the pipeline: `[fatigue] structure = "frame"`, `[frame]`,
//! `[vehicle] from_frame`, the location table it makes, and pinned weakest regions.

use haulsim::frame_check::{FrameFile, MassProperties};
use haulsim::{NoProgress, Pipeline, RunSinks, Scenario};

const QUIET: &str = "[output]\ntime_histories = \"none\"\nroad_files = \"none\"\n";

fn scenario(extra: &str) -> Scenario {
    Scenario::from_toml(&format!("{extra}\n{QUIET}"), "test").unwrap()
}

/// Weakest location of a 300 m run over bosses of height `h` with the built-in frame.
fn weakest(h: f64, torsion: &str) -> (String, String, f64) {
    let scn = scenario(&format!(
        "[road]\nlength = 300.0\nseed = 7\n[road.bosses]\nheight = {h}\n[fatigue]\nstructure = \"frame\"\n[frame]\ntorsion = \"{torsion}\""
    ));
    let p = Pipeline::new(scn).unwrap();
    let r = p.run(RunSinks::default(), &NoProgress).unwrap();
    println!("{}", r.damage);
    let w = r.damage.weakest().unwrap();
    (w.location.clone(), w.region.clone(), w.damage)
}

/// The default frame's weakest region on a short road (300 m, seed 7: a regression of the
/// whole chain road -> truck -> frame FE -> damage, not a validation) for the boss heights
/// the paper's life contours compare, H = 0.04 m and H = 0.12 m. Pinned: the location and its
/// damage to 1e-9 (the run is bit-reproducible; the tolerance only allows for a different
/// libm on another platform).
#[test]
fn regress_default_frame_weakest_region_h004_h012() {
    let got: Vec<(String, String, f64)> = PINS.iter().map(|p| weakest(p.0, "vlasov")).collect();
    for ((h, loc, region, damage), (l, r, d)) in PINS.iter().zip(&got) {
        assert_eq!(
            (l.as_str(), r.as_str()),
            (*loc, *region),
            "H = {h}: damage {d:e}; all: {got:?}"
        );
        assert!(
            (d / damage - 1.0).abs() < 1e-9,
            "H = {h}: damage {d:e}, pinned {damage:e}; all: {got:?}"
        );
    }
}

/// A study job reports only the weakest location and finds it by screening (an exact damage
/// bound per location, then counting only the locations the bound cannot exclude): its row
/// names the same location with the same damage, bit for bit, as the full `run` that counts
/// all 3716 points, for three boss heights, both torsion models, each residue rule (the
/// repeated one with its own bound, the gate off in one case) and the signed von Mises
/// combination (no coarse bound); the screening left most points out (it would pass
/// vacuously otherwise). With a mean-stress correction there is no bound and every point is
/// counted. With too little room to hold the loads,
/// the accumulator counts every point, streaming, and gives the full run's lives.
#[test]
fn val_study_screening_finds_the_weakest_location_of_the_full_run() {
    // (H, torsion, residue, gate, more [fatigue] keys, whether the bound applies)
    for (h, torsion, residue, gate, extra, screens) in [
        (0.04, "vlasov", "half", 1e5, "", true),
        (0.12, "saint-venant", "repeated", 0.0, "", true),
        (0.08, "vlasov", "discard", 1e6, "", true),
        // no coarse bound for von Mises: every point gets the exact envelope
        (
            0.08,
            "vlasov",
            "half",
            1e5,
            "combination = \"signed-von-mises\"\n",
            true,
        ),
        // no bound with a mean-stress correction: every point is counted
        (
            0.08,
            "vlasov",
            "half",
            1e5,
            "mean_stress = \"goodman\"\n",
            false,
        ),
    ] {
        let scn = scenario(&format!(
            "[road]\nlength = 300.0\nseed = 11\n[road.bosses]\nheight = {h}\n[fatigue]\nstructure = \"frame\"\nresidue = \"{residue}\"\nhysteresis = {gate:?}\n{extra}[frame]\ntorsion = \"{torsion}\""
        ));
        let p = Pipeline::new(scn.clone()).unwrap();
        let r = p.run(RunSinks::default(), &NoProgress).unwrap();
        let w = r.damage.weakest().unwrap();
        let row = p.study_pass(0, 0, "test").unwrap();
        assert_eq!(row.weakest_location, w.location, "H = {h}");
        assert_eq!(row.weakest_region, w.region);
        assert_eq!(row.weakest_damage.to_bits(), w.damage.to_bits(), "H = {h}");
        assert_eq!(row.weakest_life_km.to_bits(), w.life_km.to_bits());
        let screened = |limit: Option<usize>| {
            let table = p.location_table().unwrap();
            let mut life =
                haulsim::LifeAccumulator::for_weakest(table, &scn, p.static_loads(), p.samples())
                    .unwrap();
            if let Some(l) = limit {
                assert!(life.set_held_limit(l));
            }
            let sim = p
                .simulate(
                    haulsim::WheelInput::ScenarioRoad,
                    &mut [&mut life],
                    &NoProgress,
                )
                .unwrap();
            (life.counted(), life.lives(sim.distance_m))
        };
        let (counted, _) = screened(None);
        if screens {
            assert!(
                counted < r.damage.lives.len() / 10,
                "H = {h} {extra}: {counted} of {} counted",
                r.damage.lives.len()
            );
        } else {
            assert_eq!(counted, r.damage.lives.len());
            continue;
        }
        // 50 000 values: about two chunks of the six channels, then streaming.
        let (counted, lives) = screened(Some(50_000));
        assert_eq!(counted, r.damage.lives.len());
        for (a, b) in lives.iter().zip(&r.damage.lives) {
            assert_eq!(a.location, b.location);
            assert_eq!(a.damage.to_bits(), b.damage.to_bits(), "{}", a.location);
        }
    }
}

const PINS: [(f64, &str, &str, f64); 2] = [
    (
        0.04,
        "subframe_R_10/1/j/tip_top",
        "subframe",
        7.570909629536986e-4,
    ),
    (
        0.12,
        "subframe_R_10/1/j/tip_top",
        "subframe",
        1.2637508135000065e-2,
    ),
];

/// The frame's location table written as CSV (`haulsim frame` writes it as locations.csv)
/// and read back as `structure = "table"` gives the same lives: the table file is the whole
/// interface, detail and shear columns included.
#[test]
fn frame_table_file_reproduces_the_frame_run() {
    let dir = std::env::temp_dir().join(format!("haulsim-frame-table-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let road = "[road]\nlength = 120.0\nseed = 3\n";
    let frame =
        Pipeline::new(scenario(&format!("{road}[fatigue]\nstructure = \"frame\""))).unwrap();
    let table = frame.location_table().unwrap();
    assert!(table.has_shear() && table.has_details());
    let path = dir.join("locations.csv");
    std::fs::write(&path, table.to_csv()).unwrap();
    let back = haulsim::stress::LocationTable::from_csv(&path).unwrap();
    assert_eq!(back.locations.len(), table.locations.len());
    for (a, b) in back.locations.iter().zip(&table.locations) {
        assert_eq!(
            (&a.name, &a.region, &a.detail),
            (&b.name, &b.region, &b.detail)
        );
        // `{:e}` prints the shortest representation that reads back exactly.
        assert_eq!(a.coeff, b.coeff);
        assert_eq!(a.shear, b.shear);
    }
    let a = frame.run(RunSinks::default(), &NoProgress).unwrap();
    let t = Pipeline::new(scenario(&format!(
        "{road}[fatigue]\nstructure = \"table\"\nlocations = \"{}\"",
        path.display()
    )))
    .unwrap();
    let b = t.run(RunSinks::default(), &NoProgress).unwrap();
    assert_eq!(a.damage.lives.len(), b.damage.lives.len());
    for (x, y) in a.damage.lives.iter().zip(&b.damage.lives) {
        assert_eq!(x.damage.to_bits(), y.damage.to_bits(), "{}", x.location);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `[vehicle] from_frame = true` takes the sprung mass, CG and pitch and roll inertia from
/// the frame's mass model (the wheelbase a + b is kept).
#[test]
fn vehicle_from_frame_takes_the_four_values() {
    let d = Scenario::embedded_default();
    let s = scenario("[vehicle]\nfrom_frame = true\npitch_inertia = 50000.0");
    let p = MassProperties::of(&FrameFile::builtin_6x4().unwrap());
    assert_eq!(s.vehicle.sprung_mass, p.mass);
    assert_eq!(s.vehicle.cg_to_front_axle, p.cg[0]);
    assert_eq!(s.vehicle.pitch_inertia, p.pitch_inertia());
    assert_eq!(s.vehicle.roll_inertia, p.roll_inertia());
    let base = d.vehicle.cg_to_front_axle + d.vehicle.cg_to_balance_shaft;
    assert!((s.vehicle.cg_to_front_axle + s.vehicle.cg_to_balance_shaft - base).abs() < 1e-12);
    // The resolved scenario reads back to the same values (it states the spring track, which
    // the source left to default to the track).
    let again = Scenario::from_toml(&s.resolved_toml(), "resolved").unwrap();
    assert!(again.vehicle_from_frame);
    assert_eq!(
        (
            again.vehicle.sprung_mass,
            again.vehicle.cg_to_front_axle,
            again.vehicle.cg_to_balance_shaft,
            again.vehicle.pitch_inertia,
            again.vehicle.roll_inertia
        ),
        (
            s.vehicle.sprung_mass,
            s.vehicle.cg_to_front_axle,
            s.vehicle.cg_to_balance_shaft,
            s.vehicle.pitch_inertia,
            s.vehicle.roll_inertia
        )
    );
    assert_eq!(again.content_hash(), s.content_hash());
}

/// The new keys are checked and name themselves.
#[test]
fn frame_keys_are_checked() {
    for (text, key) in [
        ("[fatigue]\nstructure = \"beams\"", "fatigue.structure"),
        ("[fatigue]\nstructure = \"table\"", "fatigue.locations"),
        (
            "[fatigue]\nstructure = \"frame\"\nlocations = \"x.csv\"",
            "fatigue.locations",
        ),
        ("[fatigue]\ncombination = \"tresca\"", "fatigue.combination"),
        ("[frame]\ntorsion = \"warping\"", "frame.torsion"),
        (
            "[fatigue.details.\"bolted\"]\ndirect_mpa = 5.0\nshear_mpa = 100.0",
            "fatigue.details.bolted.direct_mpa",
        ),
    ] {
        let e = Scenario::from_toml(text, "t.toml").unwrap_err();
        assert_eq!(e.exit_code(), 2, "{text}: {e}");
        assert!(e.to_string().contains(key), "{text}: {e}");
    }
    for text in [
        "[frame]\nfile = \"x.toml\"\nshape = 1",
        "[fatigue.details.x]\ndirect_mpa = 90.0\nshear_mpa = 100.0\nslope = 3.0",
    ] {
        let e = Scenario::from_toml(text, "t.toml").unwrap_err();
        assert_eq!(e.exit_code(), 2, "{text}: {e}");
    }
    // A frame file that does not exist, and one with a channel that is not a load.
    let scn =
        scenario("[fatigue]\nstructure = \"frame\"\n[frame]\nfile = \"/nonexistent/frame.toml\"");
    let e = Pipeline::new(scn).unwrap().location_table().unwrap_err();
    assert_eq!(e.exit_code(), 2, "{e}");
    assert!(e.to_string().contains("/nonexistent/frame.toml"), "{e}");
    let dir = std::env::temp_dir().join(format!("haulsim-frame-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        haulsim::frame_check::BUILTIN_FRAME_6X4.replace("channel = \"FCH\"", "channel = \"FXX\""),
    )
    .unwrap();
    let scn = scenario(&format!(
        "[fatigue]\nstructure = \"frame\"\n[frame]\nfile = \"{}\"",
        bad.display()
    ));
    let e = Pipeline::new(scn).unwrap().location_table().unwrap_err();
    assert_eq!(e.exit_code(), 2, "{e}");
    assert!(e.to_string().contains("FXX"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The combination methods on a table with shear columns: with zero shear every method
/// counts the normal stress (abs-max principal = signed von Mises = normal for a uniaxial
/// state; the critical plane's worst plane is the one normal to the axis), so the damages
/// agree; with shear the normal-only damage is the smallest.
#[test]
fn combinations_on_a_table_with_shear() {
    let dir = std::env::temp_dir().join(format!("haulsim-comb-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("t.csv");
    std::fs::write(
        &path,
        "location,region,x_m,y_m,z_m,detail,FSA_Pa_per_N,FSC_Pa_per_N,FSA_shear_Pa_per_N,FSC_shear_Pa_per_N\n\
         p,front,0,0,0,bolted,2000,0,0,0\n\
         q,rear,1,0,0,bolted,0,3000,0,1500\n",
    )
    .unwrap();
    let dmg = |comb: &str| {
        let s = scenario(&format!(
            "[road]\nlength = 150.0\nseed = 2\n[fatigue]\nstructure = \"table\"\nlocations = \"{}\"\ncombination = \"{comb}\"",
            path.display()
        ));
        let r = Pipeline::new(s)
            .unwrap()
            .run(RunSinks::default(), &NoProgress)
            .unwrap();
        (r.damage.lives[0].damage, r.damage.lives[1].damage)
    };
    let n = dmg("normal");
    let a = dmg("abs-max-principal");
    let v = dmg("signed-von-mises");
    let c = dmg("critical-plane");
    for (name, x) in [("abs-max", a), ("von mises", v), ("critical plane", c)] {
        assert!(
            (x.0 / n.0 - 1.0).abs() < 1e-12,
            "{name}: uniaxial point {:e} vs {:e}",
            x.0,
            n.0
        );
        assert!(
            x.1 > n.1,
            "{name}: shear adds damage: {:e} vs {:e}",
            x.1,
            n.1
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
