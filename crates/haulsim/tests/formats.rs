//! Binary time histories and measured roads through the pipeline: loads and wheel inputs
//! written as Parquet and RPC-III and read back by `fatigue_from_loads` and
//! `WheelTable::read`, road profiles from Parquet and OpenCRG, and the bad files of each.

use std::path::{Path, PathBuf};

use haulsim::road::Track;
use haulsim::{
    Error, FileFormat, NoProgress, Pipeline, RecordSink, RunSinks, Scenario, WheelInput, WheelTable,
};

/// A fresh directory under the system temp dir for one test.
fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("haulsim-formats-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

fn reference(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../reference")
        .join(rel)
}

/// A short road (300 m, the default truck and bosses).
fn short() -> Scenario {
    Scenario::from_toml("[road]\nlength = 300.0\nseed = 7\n", "short.toml").expect("scenario")
}

/// Runs `scn`, writing the loads and the wheel inputs in `format` into `d`; returns the run.
fn run_writing(p: &Pipeline, d: &Path, format: FileFormat) -> haulsim::RunResult {
    let scn = p.scenario();
    let mut loads = haulsim::format_sink(
        &d.join("loads"),
        format,
        haulsim::file_metadata(scn, "loads"),
        &scn.output.parquet_options(),
    )
    .expect("sink")
    .expect("a format that writes");
    let mut wheels = haulsim::format_sink(
        &d.join("wheel_inputs"),
        format,
        haulsim::file_metadata(scn, "wheel_inputs"),
        &scn.output.parquet_options(),
    )
    .expect("sink")
    .expect("a format that writes");
    let sinks = RunSinks {
        loads: vec![loads.as_mut() as &mut dyn RecordSink],
        wheel_inputs: Some(wheels.as_mut()),
        road: None,
    };
    p.run(sinks, &NoProgress).expect("run")
}

/// The lives a `run` computes while streaming equal those of `fatigue_from_loads` on the
/// loads it wrote: exactly for CSV (shortest round-trip decimals) and Parquet (f64 as is),
/// to 1e-9 relative (the distance is computed from the time column in one and from the
/// sample count in the other, which may differ in the last bit). RPC-III stores 16-bit
/// integers: every sample within SCALE/2 = max|F|/65504 of its value, which moves each
/// cycle range by at most max|F|/32752; the test asks for the same weakest location and
/// its damage within 1 % (a sanity check of the reading, not a bound on the damage).
#[test]
fn val_streamed_lives_equal_fatigue_from_written_loads_in_every_format() {
    let d = dir("lives");
    let p = Pipeline::new(short()).expect("pipeline");
    for format in [FileFormat::Csv, FileFormat::Parquet, FileFormat::Rpc3] {
        let sub = d.join(format.name());
        std::fs::create_dir_all(&sub).unwrap();
        let run = run_writing(&p, &sub, format);
        let file = sub.join(format!("loads.{}", format.extension().unwrap()));
        let back = p
            .fatigue_from_loads(&file, p.location_table().unwrap())
            .unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        assert_eq!(back.lives.len(), run.damage.lives.len());
        assert!(
            (back.distance_m - run.damage.distance_m).abs() <= 1e-9 * run.damage.distance_m,
            "{format:?}: {} vs {}",
            back.distance_m,
            run.damage.distance_m
        );
        if format == FileFormat::Rpc3 {
            let (a, b) = (run.damage.weakest().unwrap(), back.weakest().unwrap());
            assert_eq!(a.location, b.location);
            let rel = (a.damage - b.damage).abs() / a.damage;
            println!(
                "RPC-III: weakest damage {} vs {} (rel {rel:.2e})",
                a.damage, b.damage
            );
            assert!(rel < 0.01, "{rel}");
        } else {
            for (a, b) in run.damage.lives.iter().zip(&back.lives) {
                assert_eq!(a.location, b.location);
                assert!(
                    (a.damage - b.damage).abs() <= 1e-9 * a.damage.abs(),
                    "{format:?} {}: {} vs {}",
                    a.location,
                    a.damage,
                    b.damage
                );
            }
        }
        // The wheel inputs read back and drive the same truck: the same loads as the run
        // (Parquet: the same values; RPC-III within its quantization).
        let w = sub.join(format!("wheel_inputs.{}", format.extension().unwrap()));
        let table = WheelTable::read(&w).unwrap_or_else(|e| panic!("{}: {e}", w.display()));
        assert_eq!(table.q.len(), run.simulation.samples);
        assert!(table.has_dq);
        let sim = p
            .simulate(WheelInput::Table(&table), &mut [], &NoProgress)
            .expect("simulate");
        let (a, b) = (
            run.simulation.channels.get("FSA_N").unwrap(),
            sim.channels.get("FSA_N").unwrap(),
        );
        let tol = if format == FileFormat::Rpc3 {
            1e-2
        } else {
            1e-9
        };
        assert!(
            (a.rms - b.rms).abs() <= tol * a.rms,
            "{format:?}: {a:?} vs {b:?}"
        );
    }
    std::fs::remove_dir_all(&d).unwrap();
}

/// The Parquet footer carries the provenance and the units; readers see the channels.
#[test]
fn parquet_loads_carry_provenance_and_units() {
    let d = dir("meta");
    let p = Pipeline::new(short()).expect("pipeline");
    run_writing(&p, &d, FileFormat::Parquet);
    let t = haulsim::read_table_file(&d.join("loads.parquet"), &Default::default()).unwrap();
    assert_eq!(t.schema.names().len(), haulsim::LOAD_COLUMNS.len());
    assert_eq!(t.metadata.get("haulsim.kind"), Some("loads"));
    assert_eq!(
        t.metadata.get("haulsim.scenario_sha256"),
        Some(p.scenario().content_hash().as_str())
    );
    let cols: serde_json::Value =
        serde_json::from_str(t.metadata.get(haulsim::COLUMNS_KEY).unwrap()).unwrap();
    assert_eq!(cols["FSA_N"]["unit"], "N");
    assert_eq!(cols["accA_mps2"]["unit"], "m/s^2");
    std::fs::remove_dir_all(&d).unwrap();
}

/// Writes the 200 m two-wave profile (with a 10 mm step on the right) as CSV and Parquet.
fn write_profiles(d: &Path) {
    let mut text = String::from("x_m,left_m,right_m\n");
    let (mut x, mut l, mut r) = (vec![], vec![], vec![]);
    for i in 0..=4000 {
        let xi = 0.05 * i as f64;
        let li = 0.01 * (0.3 * xi).sin() + 0.002 * (5.0 * xi).sin();
        let ri = 0.008 * (0.2 * xi).cos() + if xi > 100.0 { 0.01 } else { 0.0 };
        text.push_str(&format!("{xi},{li},{ri}\n"));
        x.push(xi);
        l.push(li);
        r.push(ri);
    }
    std::fs::write(d.join("p.csv"), text).unwrap();
    write_parquet(
        &d.join("p.parquet"),
        &["x_m", "left_m", "right_m"],
        vec![x, l, r],
    );
}

fn write_parquet(path: &Path, names: &[&str], cols: Vec<Vec<f64>>) {
    use haulsim::haulsim_io::{Chunk, Metadata, Schema, Table};
    let t = Table::new(
        Schema::new(names.iter().copied()).unwrap(),
        Metadata::new(),
        Chunk::from_columns(cols).unwrap(),
    )
    .unwrap();
    haulsim::write_table_file(path, &t).expect("write parquet");
}

fn profile_scenario(file: &Path, extra: &str) -> Scenario {
    Scenario::from_toml(
        &format!(
            "[road]\nprofile = \"{}\"\n{extra}\n[run]\nsample_rate = 200.0\n",
            file.display()
        ),
        "s.toml",
    )
    .expect("valid scenario")
}

/// A Parquet profile drives the truck exactly as the same profile in CSV, and the
/// horizontal loads keep their grounding angles (FCH, FDH are not zero).
#[test]
fn parquet_profile_equals_csv_profile_and_keeps_the_grounding_angles() {
    let d = dir("pq-profile");
    write_profiles(&d);
    let stats = |f: &str| {
        let p = Pipeline::new(profile_scenario(&d.join(f), "")).expect("pipeline");
        p.simulate(WheelInput::ScenarioRoad, &mut [], &NoProgress)
            .expect("simulate")
    };
    let (a, b) = (stats("p.csv"), stats("p.parquet"));
    assert_eq!(format!("{:?}", a.channels), format!("{:?}", b.channels));
    for ch in ["FCH_N", "FDH_N"] {
        let s = b.channels.get(ch).unwrap();
        assert!(s.rms > 1.0, "{ch}: {s:?}");
    }
    std::fs::remove_dir_all(&d).unwrap();
}

/// OpenCRG files written by pyopencrg (reference/opencrg/make_profile_road.py): the wheel
/// tracks the pipeline drives are pyopencrg's `uv_to_z(u, ±track/2)` to 1e-12 m (both decode
/// the same f32 or 10-digit decimal and add reference elevation and banking in f64); bosses
/// and superposed roughness are added on top of the profile; FCH and FDH are not zero.
#[test]
fn val_crg_profile_matches_pyopencrg() {
    let golden: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(reference("opencrg/profile_road_golden.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(golden["track"].as_f64(), Some(1.85));
    let nums = |v: &serde_json::Value| -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    for name in ["profile_road_krbi.crg", "profile_road_lrfi.crg"] {
        let file = reference(&format!("opencrg/{name}"));
        let g = &golden[name];
        let p = Pipeline::new(profile_scenario(&file, "[road.bosses]\nheight = 0.0"))
            .expect("pipeline");
        let prof = p.source().profile().expect("a profile");
        let (x, l, r) = (nums(&g["x"]), nums(&g["left"]), nums(&g["right"]));
        assert_eq!(prof.len(), x.len(), "{name}");
        for i in 0..x.len() {
            assert!((prof.positions()[i] - x[i]).abs() < 1e-12, "{name} x[{i}]");
            assert!(
                (prof.values(Track::Left)[i] - l[i]).abs() < 1e-12,
                "{name} left[{i}]: {} vs {}",
                prof.values(Track::Left)[i],
                l[i]
            );
            assert!(
                (prof.values(Track::Right)[i] - r[i]).abs() < 1e-12,
                "{name} right[{i}]"
            );
        }
        let plain = p
            .simulate(WheelInput::ScenarioRoad, &mut [], &NoProgress)
            .expect("simulate");
        for ch in ["FCH_N", "FDH_N"] {
            assert!(plain.channels.get(ch).unwrap().rms > 1.0, "{name} {ch}");
        }
        let rms = |extra: &str| {
            let p = Pipeline::new(profile_scenario(&file, extra)).expect("pipeline");
            p.simulate(WheelInput::ScenarioRoad, &mut [], &NoProgress)
                .expect("simulate")
                .channels
                .get("FSA_N")
                .unwrap()
                .rms
        };
        let base = plain.channels.get("FSA_N").unwrap().rms;
        let bossed = rms("[road.bosses]\nheight = 0.08\nratio = 0.24");
        let rough = rms("superimpose_random = true\n[road.bosses]\nheight = 0.0");
        assert!(bossed > 1.2 * base, "{name}: bosses {bossed} vs {base}");
        assert!(rough > 1.05 * base, "{name}: roughness {rough} vs {base}");
    }
}

fn expect_input_error(e: Error, file: &str, what: &str) {
    assert_eq!(e.exit_code(), 2, "{e}");
    let m = e.to_string();
    assert!(m.contains(file), "{m}");
    assert!(m.to_lowercase().contains(&what.to_lowercase()), "{m}");
}

/// Bad binary inputs are input errors naming the file and what is wrong.
#[test]
fn bad_binary_inputs_name_the_file_and_the_problem() {
    let d = dir("bad");
    let p = Pipeline::new(short()).expect("pipeline");
    run_writing(&p, &d, FileFormat::Parquet);
    let table = || p.location_table().unwrap();
    // truncated Parquet loads
    let bytes = std::fs::read(d.join("loads.parquet")).unwrap();
    std::fs::write(d.join("cut.parquet"), &bytes[..bytes.len() / 2]).unwrap();
    let e = p
        .fatigue_from_loads(&d.join("cut.parquet"), table())
        .unwrap_err();
    expect_input_error(e, "cut.parquet", "");
    // a corrupt byte in the middle of the data: a typed error or (bytes that carry no
    // data) the same lives, never a panic
    let mut flipped = bytes.clone();
    let mid = flipped.len() / 3;
    flipped[mid] ^= 0x10;
    std::fs::write(d.join("flip.parquet"), &flipped).unwrap();
    if let Err(e) = p.fatigue_from_loads(&d.join("flip.parquet"), table()) {
        expect_input_error(e, "flip.parquet", "");
    }
    // loads without the table's channels
    write_parquet(
        &d.join("few.parquet"),
        &["t_s", "FSA_N"],
        vec![vec![0.0, 0.005, 0.01], vec![1.0, 2.0, 3.0]],
    );
    let e = p
        .fatigue_from_loads(&d.join("few.parquet"), table())
        .unwrap_err();
    expect_input_error(e, "few.parquet", "missing column");
    assert!(e_text(&p, &d.join("few.parquet")).contains("location table"));
    // truncated RPC-III loads
    let sub = d.join("rsp");
    std::fs::create_dir_all(&sub).unwrap();
    run_writing(&p, &sub, FileFormat::Rpc3);
    let bytes = std::fs::read(sub.join("loads.rsp")).unwrap();
    std::fs::write(d.join("cut.rsp"), &bytes[..bytes.len() - 1000]).unwrap();
    let e = p
        .fatigue_from_loads(&d.join("cut.rsp"), table())
        .unwrap_err();
    expect_input_error(e, "cut.rsp", "truncated");
    // wheel inputs with five wheels (a wrong channel count)
    let t: Vec<f64> = (0..100).map(|i| i as f64 / 200.0).collect();
    let mut names = vec!["t_s".to_string()];
    let mut cols = vec![t.clone()];
    for w in 1..=5 {
        names.push(format!("q{w}_m"));
        cols.push(vec![0.0; 100]);
    }
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    write_parquet(&d.join("five.parquet"), &names, cols);
    let e = WheelTable::read(&d.join("five.parquet")).unwrap_err();
    expect_input_error(e, "five.parquet", "q6_m");
    // wheel inputs as a truncated RPC-III file
    let bytes = std::fs::read(sub.join("wheel_inputs.rsp")).unwrap();
    std::fs::write(d.join("wcut.rsp"), &bytes[..600]).unwrap();
    let e = WheelTable::read(&d.join("wcut.rsp")).unwrap_err();
    expect_input_error(e, "wcut.rsp", "");
    std::fs::remove_dir_all(&d).unwrap();
}

fn e_text(p: &Pipeline, f: &Path) -> String {
    p.fatigue_from_loads(f, p.location_table().unwrap())
        .unwrap_err()
        .to_string()
}

/// Bad profiles in Parquet and OpenCRG: a non-monotonic x (the data row named), a
/// profile shorter than the truck (the key named), a corrupt OpenCRG file, a NaN on a
/// wheel track of an OpenCRG text file.
#[test]
fn bad_binary_profiles_exit_2() {
    let d = dir("bad-profile");
    write_parquet(
        &d.join("back.parquet"),
        &["x_m", "left_m", "right_m"],
        vec![vec![0.0, 1.0, 0.5, 2.0], vec![0.0; 4], vec![0.0; 4]],
    );
    let e = Pipeline::new(profile_scenario(&d.join("back.parquet"), "")).unwrap_err();
    expect_input_error(e, "back.parquet", "data row 3");
    write_parquet(
        &d.join("short.parquet"),
        &["x_m", "left_m", "right_m"],
        vec![vec![0.0, 4.0], vec![0.0; 2], vec![0.0; 2]],
    );
    let e = Pipeline::new(profile_scenario(&d.join("short.parquet"), "")).unwrap_err();
    assert_eq!(e.exit_code(), 2);
    assert_eq!(e.key(), Some("road.profile"), "{e}");
    let e = Pipeline::new(profile_scenario(
        &reference("opencrg/damaged_crlf_krbi.crg"),
        "",
    ))
    .unwrap_err();
    expect_input_error(e, "damaged_crlf_krbi.crg", "");
    // a NaN field (`*`) in the long section beside the left track, cross section 101
    let text = std::fs::read_to_string(reference("opencrg/profile_road_lrfi.crg")).unwrap();
    let sep = text.find("\n$$$$").unwrap();
    let data_start = sep + 1 + text[sep + 1..].find('\n').unwrap() + 1;
    let mut lines: Vec<String> = text[data_start..].lines().map(str::to_string).collect();
    // 16 values per cross section (phi, slope, banking, 13 long sections), 8 per line:
    // v = 0.75 m is value 3 + 9 = 12, on the second line, field 4.
    let line = &mut lines[2 * 100 + 1];
    line.replace_range(40..50, "**********");
    let damaged = format!("{}{}\n", &text[..data_start], lines.join("\n"));
    std::fs::write(d.join("nan.crg"), damaged).unwrap();
    let e = Pipeline::new(profile_scenario(&d.join("nan.crg"), "")).unwrap_err();
    expect_input_error(e, "nan.crg", "NaN");
    std::fs::remove_dir_all(&d).unwrap();
}

/// `[output] parquet_bits = 27`: every value of the loads file within its rounding bound
/// 2^-28 (3.7e-9) relative of the exact file's, and the file smaller. The damage of the
/// weakest location from the rounded loads: each stress range moves by at most about 2 x
/// 2^-28 of the largest stresses, so the damage (a power 3-5 of the ranges) by at most
/// about 5 x 2 x 3.7e-9 = 4e-8 relative; asked within 1e-7.
#[test]
fn val_parquet_bits_round_within_the_bound() {
    let d = dir("bits");
    let exact = Pipeline::new(short()).expect("pipeline");
    let scn = Scenario::from_toml(
        "[road]\nlength = 300.0\nseed = 7\n[output]\nparquet_bits = 27\n",
        "bits.toml",
    )
    .expect("scenario");
    let rounded = Pipeline::new(scn).expect("pipeline");
    let (de, dr) = (d.join("exact"), d.join("rounded"));
    std::fs::create_dir_all(&de).unwrap();
    std::fs::create_dir_all(&dr).unwrap();
    run_writing(&exact, &de, FileFormat::Parquet);
    run_writing(&rounded, &dr, FileFormat::Parquet);
    let (fe, fr) = (de.join("loads.parquet"), dr.join("loads.parquet"));
    let a = haulsim::read_table_file(&fe, &Default::default()).unwrap();
    let b = haulsim::read_table_file(&fr, &Default::default()).unwrap();
    let bound = 2f64.powi(-28);
    let mut worst = 0f64;
    for name in a.schema.names() {
        for (x, y) in a.column(name).unwrap().iter().zip(b.column(name).unwrap()) {
            let rel = if *x == 0.0 {
                y.abs()
            } else {
                ((x - y) / x).abs()
            };
            assert!(rel <= bound, "{name}: {x} vs {y} (rel {rel:e})");
            worst = worst.max(rel);
        }
    }
    assert!(worst > 0.0, "the values were rounded");
    let (se, sr) = (
        std::fs::metadata(&fe).unwrap().len(),
        std::fs::metadata(&fr).unwrap().len(),
    );
    assert!(sr < se, "{sr} vs {se} bytes");
    let table = exact.location_table().unwrap();
    let (le, lr) = (
        exact.fatigue_from_loads(&fe, table.clone()).unwrap(),
        exact.fatigue_from_loads(&fr, table).unwrap(),
    );
    let (we, wr) = (le.weakest().unwrap(), lr.weakest().unwrap());
    assert_eq!(we.location, wr.location);
    let rel = (we.damage - wr.damage).abs() / we.damage;
    assert!(
        rel < 1e-7,
        "weakest damage {} vs {} ({rel:e})",
        we.damage,
        wr.damage
    );
    std::fs::remove_dir_all(&d).unwrap();
}
