//! End-to-end tests of the `haulsim` binary: files, summaries, exit codes, no partial output.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

mod common;

fn haulsim(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_haulsim"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("run haulsim")
}

fn text(o: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// A short road so the end-to-end tests stay fast: 10 sections of 30 m.
const SHORT: &str = "[road]\nlength = 300.0\nseed = 7\n";

fn write(dir: &Path, name: &str, s: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, s).unwrap();
    p
}

#[test]
fn run_on_a_short_road_writes_every_file_and_a_summary() {
    let d = tempfile::tempdir().unwrap();
    write(d.path(), "s.toml", SHORT);
    let o = haulsim(&["run", "--config", "s.toml", "--out", "out"], d.path());
    let (stdout, stderr) = text(&o);
    assert!(o.status.success(), "{stdout}\n{stderr}");
    for f in [
        "scenario.toml",
        "road.csv",
        "wheel_inputs.csv",
        "road.png",
        "loads.csv",
        "loads.png",
        "psd.csv",
        "psd.png",
        "damage.csv",
        "life.png",
        "summary.json",
    ] {
        let p = d.path().join("out").join(f);
        assert!(
            p.metadata().map(|m| m.len() > 0).unwrap_or(false),
            "{f} missing"
        );
    }
    // The printed summary has the stages' figures.
    for want in [
        "RMS left",
        "coherence",
        "bosses: 40 on the road",
        "FSA",
        "tire contact: unilateral",
        "weakest:",
    ] {
        assert!(stdout.contains(want), "summary lacks {want:?}:\n{stdout}");
    }
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.path().join("out/summary.json")).unwrap())
            .unwrap();
    assert_eq!(s["provenance"]["seed"], 7);
    assert!(s["simulation"]["static_loads"]["FSA_N"].as_f64().unwrap() > 0.0);
    assert!(
        s["simulation"]["channels"]["FSC_N"]["rms"]
            .as_f64()
            .unwrap()
            > 0.0
    );
    assert!(s["fatigue"]["worst"][0]["damage"].as_f64().unwrap() > 0.0);
    let resolved = s["provenance"]["scenario_toml"].as_str().unwrap();
    assert!(resolved.contains("length = 300.0"), "{resolved}");
    assert_eq!(
        std::fs::read_to_string(d.path().join("out/scenario.toml")).unwrap(),
        resolved,
        "scenario.toml is the resolved scenario"
    );
    // Every CSV is plain: the header on line 1, no comment lines.
    for (f, first) in [
        ("road.csv", "x_m,"),
        ("loads.csv", "t_s,"),
        ("damage.csv", "location,"),
        ("psd.csv", "f_Hz,"),
        ("wheel_inputs.csv", "t_s,"),
    ] {
        let t = std::fs::read_to_string(d.path().join("out").join(f)).unwrap();
        assert!(t.starts_with(first), "{f}: {}", t.lines().next().unwrap());
        assert!(
            !t.lines().any(|l| l.starts_with('#')),
            "{f} has a comment line"
        );
    }
    // The default structure, the side-rail estimate: 48 locations, one row each.
    let dmg = std::fs::read_to_string(d.path().join("out/damage.csv")).unwrap();
    assert_eq!(dmg.lines().count(), 49);
    // No staging directory is left.
    let names: Vec<String> = std::fs::read_dir(d.path().join("out"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(!names.iter().any(|n| n.starts_with('.')), "{names:?}");

    // `fatigue --loads` on the written loads reproduces the run's damage: loads.csv holds the
    // shortest decimals that read back to the same f64, so the stresses and the damage are
    // the same numbers; 1e-9 relative (reading back must be exact, this only allows for
    // nothing).
    let o = haulsim(
        &[
            "fatigue",
            "--loads",
            "out/loads.csv",
            "--config",
            "s.toml",
            "--out",
            "fat",
        ],
        d.path(),
    );
    assert!(o.status.success(), "{:?}", text(&o));
    let a = std::fs::read_to_string(d.path().join("out/damage.csv")).unwrap();
    let b = std::fs::read_to_string(d.path().join("fat/damage.csv")).unwrap();
    let col = |t: &str| -> Vec<f64> {
        t.lines()
            .filter(|l| !l.starts_with('#'))
            .skip(1)
            .map(|l| l.split(',').nth(5).unwrap().parse().unwrap())
            .collect()
    };
    for (x, y) in col(&a).iter().zip(col(&b)) {
        assert!((x - y).abs() <= 1e-9 * x.abs().max(1e-300), "{x} vs {y}");
    }
}

#[test]
fn same_seed_same_bytes() {
    let d = tempfile::tempdir().unwrap();
    write(d.path(), "s.toml", "[road]\nlength = 120.0\nseed = 3\n");
    for out in ["a", "b"] {
        let o = haulsim(&["simulate", "--config", "s.toml", "--out", out], d.path());
        assert!(o.status.success(), "{:?}", text(&o));
    }
    let a = std::fs::read(d.path().join("a/loads.csv")).unwrap();
    let b = std::fs::read(d.path().join("b/loads.csv")).unwrap();
    assert!(
        a == b,
        "loads.csv differs between two runs with the same seed"
    );
    write(d.path(), "t.toml", "[road]\nlength = 120.0\nseed = 4\n");
    let o = haulsim(&["simulate", "--config", "t.toml", "--out", "c"], d.path());
    assert!(o.status.success());
    assert!(
        std::fs::read(d.path().join("c/loads.csv")).unwrap() != a,
        "another seed, another road"
    );
}

#[test]
fn bad_scenarios_exit_2_name_the_key_and_leave_nothing() {
    let d = tempfile::tempdir().unwrap();
    let cases = [
        ("[road]\nlenght = 10\n", "lenght"),
        ("[road]\nlength = -5.0\n", "road.length"),
        ("[road]\nspacing = 0.0\n", "road.spacing"),
        ("[run]\nspeed = 0.0\n", "run.speed"),
        ("[road]\nn_min = 1.0\nn_max = 0.5\n", "road.n_m"),
        ("[road]\nspacing = 0.5\n", "road.n_max"),
        ("[road]\nclass = \"Q\"\n", "road.class"),
        (
            "[road.coherence]\nmodel = \"none\"\n",
            "road.coherence.model",
        ),
        ("[road.bosses]\nratio = 2.0\n", "road.bosses"),
        (
            "[vehicle.rear_axle]\nmass = -1.0\n",
            "vehicle.rear_axle.mass",
        ),
        (
            "[vehicle.front_axle]\ntire_stiffness = -1.0\n",
            "vehicle.front_axle.tire_stiffness",
        ),
        ("[road\n", "line 1"),
    ];
    for (i, (toml, want)) in cases.iter().enumerate() {
        let cfg = format!("c{i}.toml");
        write(d.path(), &cfg, toml);
        for cmd in ["road", "run"] {
            let out = format!("o{i}{cmd}");
            let o = haulsim(&[cmd, "--config", &cfg, "--out", &out], d.path());
            let (_, stderr) = text(&o);
            assert_eq!(o.status.code(), Some(2), "{toml:?}: {stderr}");
            assert!(stderr.contains(want), "{toml:?}: {stderr}");
            assert!(
                !d.path().join(&out).exists(),
                "{toml:?}: output left behind"
            );
        }
    }
    let o = haulsim(&["road", "--config", "missing.toml"], d.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).1.contains("missing.toml"));
}

#[test]
fn config_prints_a_scenario_that_parses_back() {
    let d = tempfile::tempdir().unwrap();
    let o = haulsim(&["config"], d.path());
    assert!(o.status.success());
    let (stdout, _) = text(&o);
    for key in [
        "[road]",
        "[road.coherence]",
        "[road.bosses]",
        "[road.tire]",
        "[run]",
        "[vehicle]",
        "[vehicle.front_axle]",
        "[fatigue.sn]",
    ] {
        assert!(stdout.contains(key), "{key}");
    }
    // Every key line has a comment with a unit or a source.
    for l in stdout
        .lines()
        .filter(|l| l.contains(" = ") && !l.starts_with('#'))
    {
        assert!(l.contains('#'), "key without a comment: {l}");
    }
    write(d.path(), "c.toml", &stdout);
    let o = haulsim(&["modes", "--config", "c.toml"], d.path());
    assert!(o.status.success(), "{:?}", text(&o));
}

#[test]
fn modes_json_has_matrices_and_sorted_modes() {
    let d = tempfile::tempdir().unwrap();
    let o = haulsim(&["modes", "--json"], d.path());
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["dofs"].as_array().unwrap().len(), 11);
    for (m, r, c) in [
        ("M", 11, 11),
        ("K", 11, 11),
        ("C_damping", 11, 11),
        ("Kt", 11, 6),
        ("Ct", 11, 6),
        ("A", 22, 22),
        ("B", 22, 6),
        ("B_u", 22, 12),
        ("C_out", 31, 22),
        ("D_out", 31, 12),
    ] {
        let rows = v[m].as_array().unwrap();
        assert_eq!(rows.len(), r, "{m}");
        assert!(
            rows.iter().all(|row| row.as_array().unwrap().len() == c),
            "{m}"
        );
    }
    assert!(v.get("C").is_none(), "no ambiguous `C`");
    assert_eq!(v["state_names"].as_array().unwrap().len(), 22);
    assert_eq!(v["input_names"][6], "dq1_mps");
    assert_eq!(v["output_names"].as_array().unwrap().len(), 31);
    let f: Vec<f64> = v["modes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["frequency_hz"].as_f64().unwrap())
        .collect();
    assert!(!f.is_empty() && f.windows(2).all(|w| w[0] <= w[1]), "{f:?}");
    let o = haulsim(&["modes"], d.path());
    assert!(text(&o).0.contains("zeta"));
}

#[test]
fn simulate_reads_wheel_inputs_and_rejects_bad_ones() {
    let d = tempfile::tempdir().unwrap();
    // A 1 mm step on the front wheels, uniform 5 ms step, no derivative columns.
    let mut s = String::from("t_s,q1_m,q2_m,q3_m,q4_m,q5_m,q6_m\n");
    for i in 0..400 {
        let q = if i >= 100 { 0.001 } else { 0.0 };
        s.push_str(&format!("{},{q},{q},0,0,0,0\n", i as f64 * 0.005));
    }
    write(d.path(), "w.csv", &s);
    let o = haulsim(
        &["simulate", "--wheel-inputs", "w.csv", "--out", "o"],
        d.path(),
    );
    assert!(o.status.success(), "{:?}", text(&o));
    let loads = std::fs::read_to_string(d.path().join("o/loads.csv")).unwrap();
    assert_eq!(loads.lines().filter(|l| !l.starts_with('#')).count(), 401);
    assert!(text(&o).1.contains("first-order hold") || text(&o).0.contains("Foh"));

    let o = haulsim(
        &[
            "simulate",
            "--wheel-inputs",
            "w.csv",
            "--out",
            "so",
            "--stats-only",
        ],
        d.path(),
    );
    assert!(o.status.success());
    assert!(d.path().join("so/summary.json").exists() && !d.path().join("so/loads.csv").exists());

    let bad = [
        (
            "t_s,q1_m,q2_m,q3_m,q4_m,q5_m,q6_m\n0,0,0,0,0,0,0\n0.005,0,0,0,0,0,0\n0.02,0,0,0,0,0,0\n",
            "uniform",
        ),
        (
            "t_s,q1_m,q2_m,q3_m,q4_m,q5_m\n0,0,0,0,0,0\n0.005,0,0,0,0,0\n",
            "q6_m",
        ),
        (
            "t_s,q1_m,q2_m,q3_m,q4_m,q5_m,q6_m\n0,0,0,0,0,0,0\n0.005,0,x,0,0,0,0\n",
            "line 3, column `q2_m`",
        ),
        (
            "t_s,q1_m,q2_m,q3_m,q4_m,q5_m,q6_m\n0,0,0,0,0,0,0\n0.005,0,0,inf,0,0,0\n",
            "finite",
        ),
        (
            "t_s,q1_m,q2_m,q3_m,q4_m,q5_m,q6_m\n0,0,0,0,0,0,0\n",
            "at least 2",
        ),
    ];
    for (i, (csv, want)) in bad.iter().enumerate() {
        let name = format!("b{i}.csv");
        write(d.path(), &name, csv);
        let out = format!("bo{i}");
        let o = haulsim(
            &["simulate", "--wheel-inputs", &name, "--out", &out],
            d.path(),
        );
        let (_, e) = text(&o);
        assert_eq!(o.status.code(), Some(2), "{csv}: {e}");
        assert!(e.contains(want) && e.contains(&name), "{csv}: {e}");
        assert!(!d.path().join(&out).exists());
    }
}

#[test]
fn rainflow_command_counts_csv_and_npy_and_rejects_bad_input() {
    let d = tempfile::tempdir().unwrap();
    write(
        d.path(),
        "a.csv",
        "t,x\n0,-2\n1,1\n2,-3\n3,5\n4,-1\n5,3\n6,-4\n7,4\n8,-2\n",
    );
    let o = haulsim(&["rainflow", "--input", "a.csv", "--column", "x"], d.path());
    assert!(o.status.success(), "{:?}", text(&o));
    let (out, _) = text(&o);
    assert!(out.starts_with("range,mean,count\n"));
    let total: f64 = out
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(2).unwrap().parse::<f64>().unwrap())
        .sum();
    assert_eq!(total, 4.0, "ASTM example: 4 cycles in all\n{out}");
    let o = haulsim(
        &["rainflow", "--input", "a.csv", "--column", "x", "--summary"],
        d.path(),
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["samples"], 9);
    assert_eq!(v["cycles"], 4.0);
    let pd: f64 = [(3.0, 0.5), (4.0, 1.5), (6.0, 0.5), (8.0, 1.0), (9.0, 0.5)]
        .iter()
        .map(|(s, n): &(f64, f64)| n * s.powi(5))
        .sum();
    assert!((v["pseudo_damage"].as_f64().unwrap() - pd).abs() < 1e-9 * pd);
    let o = haulsim(
        &[
            "rainflow", "--input", "a.csv", "--column", "x", "--out", "c.csv",
        ],
        d.path(),
    );
    assert!(o.status.success());
    assert!(
        std::fs::read_to_string(d.path().join("c.csv"))
            .unwrap()
            .starts_with("range,mean,count")
    );

    // .npy input
    let mut npy = b"\x93NUMPY\x01\x00".to_vec();
    let mut h = "{'descr': '<f8', 'fortran_order': False, 'shape': (3,), }".to_string();
    while !(10 + h.len() + 1).is_multiple_of(64) {
        h.push(' ');
    }
    h.push('\n');
    npy.extend_from_slice(&(h.len() as u16).to_le_bytes());
    npy.extend_from_slice(h.as_bytes());
    for x in [0.0f64, 2.0, 0.0] {
        npy.extend_from_slice(&x.to_le_bytes());
    }
    std::fs::write(d.path().join("s.npy"), &npy).unwrap();
    let o = haulsim(&["rainflow", "--input", "s.npy", "--summary"], d.path());
    assert!(o.status.success(), "{:?}", text(&o));
    std::fs::write(d.path().join("bad.npy"), &npy[..npy.len() - 3]).unwrap();

    write(d.path(), "e.csv", "x\n");
    write(d.path(), "n.csv", "x\n1\nabc\n");
    let bad: [(&[&str], &str); 5] = [
        (&["rainflow", "--input", "bad.npy"], "malformed .npy"),
        (
            &["rainflow", "--input", "a.csv", "--column", "y"],
            "missing column `y`",
        ),
        (&["rainflow", "--input", "n.csv"], "line 3"),
        (
            &[
                "rainflow",
                "--input",
                "a.csv",
                "--column",
                "x",
                "--residue",
                "zz",
            ],
            "--residue",
        ),
        (&["rainflow", "--input", "nothere.csv"], "nothere.csv"),
    ];
    for (args, want) in bad {
        let o = haulsim(args, d.path());
        let (_, e) = text(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains(want), "{args:?}: {e}");
    }
    // Empty and constant signals: zero damage, not an error.
    for s in ["x\n", "x\n5\n5\n5\n"] {
        write(d.path(), "z.csv", s);
        let o = haulsim(&["rainflow", "--input", "z.csv", "--summary"], d.path());
        assert!(o.status.success(), "{s:?}: {:?}", text(&o));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(v["pseudo_damage"], 0.0);
    }
}

#[test]
fn fatigue_rejects_mismatched_tables_without_partial_output() {
    let d = tempfile::tempdir().unwrap();
    write(d.path(), "s.toml", "[road]\nlength = 90.0\n");
    let o = haulsim(
        &["simulate", "--config", "s.toml", "--out", "sim"],
        d.path(),
    );
    assert!(o.status.success());
    write(
        d.path(),
        "loc.csv",
        "location,region,x_m,y_m,z_m,FXY_Pa_per_N\na,r,0,0,0,1.0\n",
    );
    let o = haulsim(
        &[
            "fatigue",
            "--loads",
            "sim/loads.csv",
            "--locations",
            "loc.csv",
            "--out",
            "f",
        ],
        d.path(),
    );
    let (_, e) = text(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("FXY_N"), "{e}");
    assert!(!d.path().join("f").exists());
    // A good custom table works and is used.
    write(
        d.path(),
        "ok.csv",
        "location,region,x_m,y_m,z_m,FSA_Pa_per_N,FSC_Pa_per_N\np,front,0,0,0,2000,0\nq,rear,1,0,0,0,3000\n",
    );
    let o = haulsim(
        &[
            "fatigue",
            "--loads",
            "sim/loads.csv",
            "--locations",
            "ok.csv",
            "--out",
            "g",
        ],
        d.path(),
    );
    assert!(o.status.success(), "{:?}", text(&o));
    let dmg = std::fs::read_to_string(d.path().join("g/damage.csv")).unwrap();
    assert_eq!(dmg.lines().filter(|l| !l.starts_with('#')).count(), 3);
    // Bad S-N parameters name the key.
    write(d.path(), "bad.toml", "[fatigue.sn]\nslope = 0.0\n");
    let o = haulsim(
        &[
            "fatigue",
            "--loads",
            "sim/loads.csv",
            "--config",
            "bad.toml",
            "--out",
            "h",
        ],
        d.path(),
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).1.contains("fatigue.sn.slope"));
    assert!(!d.path().join("h").exists());
}

#[test]
fn val_study_reproduces_the_papers_trends_on_a_short_road() {
    let d = tempfile::tempdir().unwrap();
    // One seed of the paper's grid (the default [study]) on one realization, as the paper did,
    // with the side-rail estimate (its study of the balance-shaft area).
    write(
        d.path(),
        "s.toml",
        "[road]\nlength = 300.0\n[fatigue]\nstructure = \"rails\"\n[study]\nseeds = 1\n",
    );
    let o = haulsim(&["study", "--config", "s.toml", "--out", "st"], d.path());
    assert!(o.status.success(), "{:?}", text(&o));
    let csv = std::fs::read_to_string(d.path().join("st/study.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
    };
    let (h_col, r_col, ref_col) = (
        col("road.bosses.height_m"),
        col("road.bosses.ratio"),
        col("reference"),
    );
    let (life_col, lift_col) = (col("weakest_life_km"), col("lift_off_events"));
    let rows: Vec<Vec<String>> = lines
        .map(|l| l.split(',').map(|s| s.to_string()).collect())
        .collect();
    assert_eq!(
        rows.len(),
        17,
        "the random road alone and 4 heights x 4 ratios, one seed each"
    );
    assert_eq!(rows[0][ref_col], "true");
    assert_eq!(rows[0][h_col], "0");
    let find = |h: &str, r: &str| {
        rows.iter()
            .find(|c| c[ref_col] == "false" && c[h_col] == h && c[r_col] == r)
            .unwrap_or_else(|| panic!("no case H = {h}, ratio = {r}"))
    };
    let life = |h: &str, r: &str| -> f64 { find(h, r)[life_col].parse().unwrap() };
    let lift = |h: &str, r: &str| -> usize { find(h, r)[lift_col].parse().unwrap() };
    let reference: f64 = rows[0][life_col].parse().unwrap();
    // docs/model.md §2.4: no lift-off at H = 0.04 m, lift-off from H = 0.08 m on.
    assert_eq!(lift("0.04", "0.24"), 0);
    assert!(lift("0.15", "0.24") > 0);
    // Higher bosses shorten the life at every ratio; bosses shorten it against the random road.
    for r in ["0.06", "0.12", "0.18", "0.24"] {
        assert!(
            life("0.15", r) < life("0.08", r) && life("0.08", r) < life("0.04", r),
            "ratio {r}"
        );
        assert!(life("0.04", r) < reference, "ratio {r}");
    }
    for f in [
        "study.parquet",
        "study.png",
        "study.svg",
        "study_summary.csv",
        "study_trends.csv",
        "summary.json",
        "report.html",
    ] {
        assert!(d.path().join("st").join(f).exists(), "{f}");
    }
}

#[test]
fn unilateral_contact_equals_linear_without_lift_off_and_differs_with_it() {
    let d = tempfile::tempdir().unwrap();
    // H = 0.04 m: no wheel leaves the ground (docs/model.md §2.4), so both models give the same bits.
    write(
        d.path(),
        "u.toml",
        "[road]\nlength = 150.0\n[run]\ncontact = \"unilateral\"\n",
    );
    write(
        d.path(),
        "l.toml",
        "[road]\nlength = 150.0\n[run]\ncontact = \"linear\"\n",
    );
    for (cfg, out) in [("u.toml", "u"), ("l.toml", "l")] {
        let o = haulsim(&["simulate", "--config", cfg, "--out", out], d.path());
        assert!(o.status.success(), "{:?}", text(&o));
    }
    let body = |p: &str| -> Vec<String> {
        std::fs::read_to_string(d.path().join(p))
            .unwrap()
            .lines()
            .filter(|l| !l.starts_with('#'))
            .map(|l| l.to_string())
            .collect()
    };
    let (u, l) = (body("u/loads.csv"), body("l/loads.csv"));
    assert!(u[0].ends_with("contact1,contact2,contact3,contact4,contact5,contact6"));
    assert_eq!(
        u, l,
        "no lift-off: unilateral and linear must agree bit for bit"
    );

    // H = 0.15 m: the rear tires fly; airborne samples carry Fd = -static exactly.
    write(
        d.path(),
        "h.toml",
        "[road]\nlength = 150.0\n[road.bosses]\nheight = 0.15\n[run]\ncontact = \"unilateral\"\n",
    );
    let o = haulsim(&["simulate", "--config", "h.toml", "--out", "h"], d.path());
    assert!(o.status.success(), "{:?}", text(&o));
    assert!(text(&o).0.contains("flights"), "{}", text(&o).0);
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.path().join("h/summary.json")).unwrap())
            .unwrap();
    let wheels = s["simulation"]["contact_per_wheel"].as_array().unwrap();
    let flights: u64 = wheels.iter().map(|w| w["flights"].as_u64().unwrap()).sum();
    assert!(flights > 0);
    let static5 = s["simulation"]["static_loads"]["F5_N"].as_f64().unwrap();
    let rows = body("h/loads.csv");
    let head: Vec<&str> = rows[0].split(',').collect();
    let (ic, ifd) = (
        head.iter().position(|h| *h == "contact5").unwrap(),
        head.iter().position(|h| *h == "Fd5_N").unwrap(),
    );
    let mut airborne = 0;
    for r in &rows[1..] {
        let v: Vec<&str> = r.split(',').collect();
        if v[ic] == "0" {
            airborne += 1;
            let fd: f64 = v[ifd].parse().unwrap();
            // loads.csv holds the exact f64: Fd = -static to the rounding of the subtraction
            // total - static (one ulp of the static load).
            assert!(
                (fd + static5).abs() <= 4.0 * f64::EPSILON * static5,
                "{fd} vs -{static5}"
            );
        }
    }
    assert!(airborne > 0, "wheel 5 never airborne at H = 0.15 m");
}

/// Reads a damage.csv column (`damage`) as numbers.
fn damage_column(path: &Path) -> Vec<f64> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(5).unwrap().parse().unwrap())
        .collect()
}

#[test]
fn streamed_lives_without_time_histories_equal_fatigue_from_the_written_loads() {
    let d = tempfile::tempdir().unwrap();
    write(
        d.path(),
        "none.toml",
        "[road]\nlength = 300.0\nseed = 7\n[output]\ntime_histories = \"none\"\nroad_files = \"none\"\n",
    );
    write(d.path(), "csv.toml", SHORT);
    let o = haulsim(&["run", "--config", "none.toml", "--out", "a"], d.path());
    assert!(o.status.success(), "{:?}", text(&o));
    for f in ["loads.csv", "road.csv", "wheel_inputs.csv"] {
        assert!(!d.path().join("a").join(f).exists(), "{f} written");
    }
    let o = haulsim(&["run", "--config", "csv.toml", "--out", "b"], d.path());
    assert!(o.status.success(), "{:?}", text(&o));
    let o = haulsim(
        &[
            "fatigue",
            "--loads",
            "b/loads.csv",
            "--config",
            "csv.toml",
            "--out",
            "f",
        ],
        d.path(),
    );
    assert!(o.status.success(), "{:?}", text(&o));
    let (a, f) = (
        damage_column(&d.path().join("a/damage.csv")),
        damage_column(&d.path().join("f/damage.csv")),
    );
    // Every location of the default structure (the 48 of the side-rail estimate), both runs.
    assert_eq!(a.len(), f.len());
    assert_eq!(a.len(), 48);
    // loads.csv holds round-trip decimals, so the lives are the same numbers; 1e-9 relative.
    for (x, y) in a.iter().zip(&f) {
        assert!((x - y).abs() <= 1e-9 * x.abs(), "{x} vs {y}");
    }
    // The fatigue result records where its loads came from: the run's provenance.
    let prov = |p: &str| -> serde_json::Value {
        serde_json::from_str::<serde_json::Value>(
            &std::fs::read_to_string(d.path().join(p)).unwrap(),
        )
        .unwrap()["provenance"]
            .clone()
    };
    let (run, fat) = (prov("b/summary.json"), prov("f/summary.json"));
    assert_eq!(fat["inputs"][0]["file"], "b/loads.csv");
    assert_eq!(fat["inputs"][0]["provenance"], run);
    // A loads file without a summary: provenance unknown, by name.
    std::fs::copy(d.path().join("b/loads.csv"), d.path().join("loose.csv")).unwrap();
    let o = haulsim(
        &[
            "fatigue",
            "--loads",
            "loose.csv",
            "--config",
            "csv.toml",
            "--out",
            "g",
        ],
        d.path(),
    );
    assert!(o.status.success(), "{:?}", text(&o));
    assert_eq!(
        prov("g/summary.json")["inputs"][0]["provenance"],
        "unknown: loose.csv"
    );
    // An unknown format names the key.
    write(
        d.path(),
        "bad.toml",
        "[output]\ntime_histories = \"xlsx\"\n",
    );
    let o = haulsim(&["run", "--config", "bad.toml", "--out", "c"], d.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o).1.contains("output.time_histories"),
        "{:?}",
        text(&o)
    );
}

#[test]
fn provenance_is_in_the_summary_and_data_files_do_not_depend_on_the_config_path() {
    let d = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(d.path().join("x/y")).unwrap();
    write(d.path(), "s.toml", "[road]\nlength = 120.0\nseed = 3\n");
    // The same values from another path, other comments, other key order.
    write(
        d.path(),
        "x/y/t.toml",
        "# copy\n[road]\nseed = 3 # same\nlength = 120.0\n",
    );
    let o = haulsim(&["run", "--config", "s.toml", "--out", "a"], d.path());
    assert!(o.status.success(), "{:?}", text(&o));
    let o = haulsim(&["run", "--config", "x/y/t.toml", "--out", "x/b"], d.path());
    assert!(o.status.success(), "{:?}", text(&o));
    let mut names: Vec<String> = std::fs::read_dir(d.path().join("a"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert!(names.contains(&"manifest.json".to_string()));
    for n in &names {
        // summary.json and report.html hold the config path and the command line; the
        // manifest their sizes.
        if n == "summary.json" || n == "manifest.json" || n == "report.html" {
            continue;
        }
        let a = std::fs::read(d.path().join("a").join(n)).unwrap();
        let b = std::fs::read(d.path().join("x/b").join(n)).unwrap();
        assert!(a == b, "{n} differs between the two config paths");
    }
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.path().join("a/summary.json")).unwrap())
            .unwrap();
    let p = &s["provenance"];
    assert!(!p["haulsim_version"].as_str().unwrap().is_empty());
    let commit = p["git_commit"].as_str().unwrap();
    assert!(
        commit == "unknown"
            || (commit.len() == 40 && commit.chars().all(|c| c.is_ascii_hexdigit())),
        "{commit}"
    );
    assert_eq!(p["command_line"][1], "run");
    assert_eq!(p["scenario_file"], "s.toml");
    assert_eq!(p["seed"], 3);
    assert_eq!(p["scenario_sha256"].as_str().unwrap().len(), 64);
    assert_eq!(p["scenario"]["road"]["length"], 120.0);
    assert_eq!(p["scenario"]["fatigue"]["sn"]["miner"], "two-slope");
    let b: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.path().join("x/b/summary.json")).unwrap())
            .unwrap();
    assert_eq!(b["provenance"]["scenario_sha256"], p["scenario_sha256"]);
    // Settings in words and numbers, no Rust Debug text.
    let all = std::fs::read_to_string(d.path().join("a/summary.json")).unwrap()
        + &std::fs::read_to_string(d.path().join("a/damage.csv")).unwrap();
    for debug in [
        "SnParams",
        "Slope(",
        "HalfCycles",
        "TwoSlope",
        "Some(",
        " { ",
    ] {
        assert!(!all.contains(debug), "Debug text {debug:?} in the outputs");
    }
    assert!(
        s["fatigue"]["settings"]["sn_curve"]
            .as_str()
            .unwrap()
            .contains("90 MPa")
    );
}

#[test]
fn exit_codes_for_unreadable_inputs_and_unusable_outputs() {
    let d = tempfile::tempdir().unwrap();
    std::fs::create_dir(d.path().join("adir")).unwrap();
    std::fs::write(
        d.path().join("latin1.toml"),
        b"[road]\n# caf\xe9\nlength = 100.0\n",
    )
    .unwrap();
    std::fs::write(d.path().join("afile"), b"x").unwrap();
    write(d.path(), "s.toml", "[road]\nlength = 90.0\n");
    let cases: [(&[&str], i32, &str); 6] = [
        (&["road", "--config", "adir"], 2, "is a directory"),
        (&["road", "--config", "latin1.toml"], 2, "UTF-8"),
        (&["simulate", "--wheel-inputs", "adir"], 2, "adir"),
        (
            &["run", "--config", "s.toml", "--out", "afile"],
            2,
            "is not a directory",
        ),
        (&["rainflow", "--input", "adir"], 2, "is a directory"),
        // A directory that cannot be created: an output failure.
        (
            &[
                "road",
                "--config",
                "s.toml",
                "--out",
                "/proc/haulsim-no/out",
            ],
            3,
            "/proc/haulsim-no",
        ),
    ];
    for (args, code, want) in cases {
        let o = haulsim(args, d.path());
        let (_, e) = text(&o);
        assert_eq!(o.status.code(), Some(code), "{args:?}: {e}");
        assert!(e.contains(want), "{args:?}: {e}");
    }
    assert_eq!(std::fs::read(d.path().join("afile")).unwrap(), b"x");
    // More than 1 GB of time histories: a warning before writing, with the way out.
    write(
        d.path(),
        "big.toml",
        "[road]\nlength = 120.0\n[run]\nsample_rate = 30000.0\n",
    );
    let o = haulsim(
        &[
            "run",
            "--config",
            "big.toml",
            "--out",
            "/proc/haulsim-no/out",
        ],
        d.path(),
    );
    let (_, e) = text(&o);
    assert_eq!(o.status.code(), Some(3), "{e}");
    assert!(
        e.contains("GB of time histories") && e.contains("time_histories = \"none\""),
        "{e}"
    );
}

#[test]
fn rainflow_csv_header_detection_columns_and_float32_npy() {
    let d = tempfile::tempdir().unwrap();
    let summary = |args: &[&str]| -> serde_json::Value {
        let o = haulsim(args, d.path());
        assert!(o.status.success(), "{args:?}: {:?}", text(&o));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    // A headerless numeric file keeps its first sample (ASTM history, 4 cycles).
    write(d.path(), "h.csv", "-2\n1\n-3\n5\n-1\n3\n-4\n4\n-2\n");
    let v = summary(&["rainflow", "--input", "h.csv", "--summary"]);
    assert_eq!(
        (v["samples"].as_u64(), v["cycles"].as_f64()),
        (Some(9), Some(4.0))
    );
    let v = summary(&["rainflow", "--input", "h.csv", "--no-header", "--summary"]);
    assert_eq!(v["samples"], 9);
    // With a header the header is not a sample; --no-header on it is an error at line 1.
    write(d.path(), "x.csv", "x\n-2\n1\n-3\n5\n-1\n3\n-4\n4\n-2\n");
    assert_eq!(
        summary(&["rainflow", "--input", "x.csv", "--summary"])["samples"],
        9
    );
    let o = haulsim(&["rainflow", "--input", "x.csv", "--no-header"], d.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).1.contains("line 1"), "{:?}", text(&o));
    // Two columns: --column is required (by name or number), as the help says.
    write(
        d.path(),
        "two.csv",
        "0,-2\n1,1\n2,-3\n3,5\n4,-1\n5,3\n6,-4\n7,4\n8,-2\n",
    );
    let o = haulsim(&["rainflow", "--input", "two.csv"], d.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).1.contains("--column"), "{:?}", text(&o));
    let v = summary(&[
        "rainflow",
        "--input",
        "two.csv",
        "--column",
        "2",
        "--summary",
    ]);
    assert_eq!(
        (v["samples"].as_u64(), v["cycles"].as_f64()),
        (Some(9), Some(4.0))
    );
    let help = haulsim(&["rainflow", "--help"], d.path());
    let h = text(&help).0;
    assert!(
        h.contains("required when the file has more than one column"),
        "{h}"
    );
    // float32 .npy (both byte orders) and a clear message for other dtypes.
    let npy = |descr: &str, vals: &[f64], f32s: bool, big: bool| -> Vec<u8> {
        let mut h = format!(
            "{{'descr': '{descr}', 'fortran_order': False, 'shape': ({},), }}",
            vals.len()
        );
        while !(10 + h.len() + 1).is_multiple_of(64) {
            h.push(' ');
        }
        h.push('\n');
        let mut b = b"\x93NUMPY\x01\x00".to_vec();
        b.extend_from_slice(&(h.len() as u16).to_le_bytes());
        b.extend_from_slice(h.as_bytes());
        for v in vals {
            match (f32s, big) {
                (true, false) => b.extend_from_slice(&(*v as f32).to_le_bytes()),
                (true, true) => b.extend_from_slice(&(*v as f32).to_be_bytes()),
                (false, true) => b.extend_from_slice(&v.to_be_bytes()),
                (false, false) => b.extend_from_slice(&v.to_le_bytes()),
            }
        }
        b
    };
    let x = [-2.0, 1.0, -3.0, 5.0, -1.0, 3.0, -4.0, 4.0, -2.0];
    for (descr, f32s, big) in [
        ("<f4", true, false),
        (">f4", true, true),
        (">f8", false, true),
    ] {
        std::fs::write(d.path().join("s.npy"), npy(descr, &x, f32s, big)).unwrap();
        let v = summary(&["rainflow", "--input", "s.npy", "--summary"]);
        assert_eq!(v["cycles"], 4.0, "{descr}");
    }
    std::fs::write(d.path().join("i.npy"), npy("<i8", &x, false, false)).unwrap();
    let o = haulsim(&["rainflow", "--input", "i.npy"], d.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).1.contains("'<i8'") && text(&o).1.contains("float32 or float64"));
    // --out writes the cycles and a provenance sidecar.
    let o = haulsim(
        &["rainflow", "--input", "h.csv", "--out", "c.csv"],
        d.path(),
    );
    assert!(o.status.success());
    let side: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.path().join("c.csv.json")).unwrap())
            .unwrap();
    assert_eq!(side["summary"]["cycles"], 4.0);
    assert_eq!(
        side["provenance"]["inputs"][0]["provenance"],
        "unknown: h.csv"
    );
}

/// A tiny deterministic generator for the kill moments (no dependency).
fn lcg(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*state >> 11) as f64 / (1u64 << 53) as f64
}

/// Whether `dir` holds exactly what its manifest lists, and which scenario it came from.
fn complete_result(dir: &Path) -> Option<String> {
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).ok()?).ok()?;
    let mut listed: Vec<(String, u64)> = m["files"]
        .as_array()?
        .iter()
        .map(|f| {
            (
                f["name"].as_str().unwrap().to_string(),
                f["bytes"].as_u64().unwrap(),
            )
        })
        .collect();
    listed.sort();
    let mut found: Vec<(String, u64)> = std::fs::read_dir(dir)
        .ok()?
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                e.metadata().unwrap().len(),
            )
        })
        .filter(|(n, _)| n != "manifest.json")
        .collect();
    found.sort();
    (listed == found).then(|| std::fs::read_to_string(dir.join("scenario.toml")).unwrap())
}

#[test]
fn killed_runs_leave_the_old_or_the_new_complete_result() {
    let d = tempfile::tempdir().unwrap();
    write(d.path(), "old.toml", "[road]\nlength = 150.0\nseed = 1\n");
    write(d.path(), "new.toml", "[road]\nlength = 150.0\nseed = 2\n");
    let o = haulsim(&["run", "--config", "old.toml", "--out", "out"], d.path());
    assert!(o.status.success());
    let old = complete_result(&d.path().join("out")).expect("old result complete");
    // How long a run takes here, to spread the kills over it.
    let t0 = std::time::Instant::now();
    let o = haulsim(&["run", "--config", "new.toml", "--out", "ref"], d.path());
    assert!(o.status.success());
    let runtime = t0.elapsed().as_secs_f64();
    let new = complete_result(&d.path().join("ref")).expect("new result complete");
    assert_ne!(old, new);
    let mut seed = 12345u64;
    let (mut saw_old, mut saw_new) = (0, 0);
    for _ in 0..10 {
        let mut child = Command::new(env!("CARGO_BIN_EXE_haulsim"))
            .args(["run", "--config", "new.toml", "--out", "out"])
            .current_dir(d.path())
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_secs_f64(
            lcg(&mut seed) * 1.1 * runtime,
        ));
        let _ = child.kill(); // SIGKILL
        let _ = child.wait();
        match complete_result(&d.path().join("out")) {
            Some(s) if s == old => saw_old += 1,
            Some(s) if s == new => saw_new += 1,
            other => panic!("out is neither the old nor the new result: {other:?}"),
        }
        // Put the old result back for the next round.
        let o = haulsim(&["run", "--config", "old.toml", "--out", "out"], d.path());
        assert!(o.status.success());
    }
    eprintln!("killed runs: {saw_old} left the old result, {saw_new} the new one");
    assert!(saw_old + saw_new == 10, "{saw_old} old, {saw_new} new");
    // Stale staging directories of the killed processes are gone after the next run.
    let leftovers: Vec<String> = std::fs::read_dir(d.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(".haulsim-"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    // A staging directory of a dead process is cleaned at the next start.
    std::fs::create_dir(d.path().join(".haulsim-staging-out-999999999")).unwrap();
    let o = haulsim(
        &["road", "--config", "old.toml", "--out", "other"],
        d.path(),
    );
    assert!(o.status.success());
    assert!(!d.path().join(".haulsim-staging-out-999999999").exists());
}

#[test]
fn measured_profile_road_runs_and_bad_profile_exits_2() {
    let d = tempfile::tempdir().unwrap();
    let mut csv = String::from("x_m,left_m,right_m\n");
    for i in 0..=2000 {
        let x = 0.1 * i as f64;
        csv.push_str(&format!(
            "{x},{},{}\n",
            0.01 * (0.3 * x).sin(),
            0.01 * (0.2 * x).cos()
        ));
    }
    write(d.path(), "p.csv", &csv);
    write(
        d.path(),
        "s.toml",
        "[road]\nprofile = \"p.csv\"\nsuperimpose_random = true\n",
    );
    let o = haulsim(&["run", "--config", "s.toml", "--out", "out"], d.path());
    let (stdout, stderr) = text(&o);
    assert!(o.status.success(), "{stdout}\n{stderr}");
    for f in ["road.csv", "wheel_inputs.csv", "loads.csv", "summary.json"] {
        assert!(d.path().join("out").join(f).exists(), "{f} missing");
    }
    assert!(stdout.contains("road.profile"), "{stdout}");
    // a repeated position: exit 2, the message names the file, line and column
    write(
        d.path(),
        "p.csv",
        "x_m,left_m,right_m\n0,0,0\n1,0,0\n1,0,0\n",
    );
    let o = haulsim(
        &["simulate", "--config", "s.toml", "--out", "bad"],
        d.path(),
    );
    assert_eq!(o.status.code(), Some(2));
    let (_, stderr) = text(&o);
    assert!(
        stderr.contains("p.csv") && stderr.contains("line 4") && stderr.contains("x_m"),
        "{stderr}"
    );
    assert!(!d.path().join("bad").join("loads.csv").exists());
}

/// A small frame file for `haulsim frame`: an L of two channels, one load channel.
const SMALL_FRAME: &str = r#"
[material]
E = 2.1e11
G = 8.08e10
density = 7850.0
[[section]]
name = "rail"
shape = "channel"
h = 0.300
b = 0.080
t_web = 0.008
t_flange = 0.008
[[node]]
id = "A"
x = 0.0
y = 0.0
z = 0.0
[[node]]
id = "B"
x = 2.0
y = 0.0
z = 0.0
[[node]]
id = "C"
x = 2.0
y = 1.0
z = 0.0
[[member]]
id = "m1"
from = "A"
to = "B"
section = "rail"
region = "side rail"
[[member]]
id = "m2"
from = "B"
to = "C"
section = "rail"
region = "crossmember"
[[load]]
channel = "FSA"
node = "A"
direction = [0.0, 0.0, 1.0]
"#;

/// `haulsim frame` with a user frame: the report, `--json` with the structure the docs give,
/// and every item of the bad-input list refused with exit 2, naming the item.
#[test]
fn frame_command_reports_and_refuses_bad_frames() {
    let d = tempfile::tempdir().unwrap();
    write(d.path(), "f.toml", SMALL_FRAME);
    write(d.path(), "s.toml", "[frame]\nfile = \"f.toml\"\n");
    let o = haulsim(
        &["frame", "--config", "s.toml", "--out", "fr", "--json"],
        d.path(),
    );
    let (stdout, stderr) = text(&o);
    assert!(o.status.success(), "{stdout}\n{stderr}");
    // The frame's mass is far from the truck's: warned on stderr.
    assert!(stderr.contains("more than 5 %"), "{stderr}");
    let j: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    for k in [
        "nodes", "members", "sections", "masses", "modes_hz", "cases",
    ] {
        assert!(j.get(k).is_some(), "--json lacks {k}");
    }
    let case = &j["cases"][0];
    assert_eq!(case["channel"], "FSA");
    // [ux, uy, uz, rx, ry, rz]; [N, Vy, Vz, T, My, Mz, B] (the channel carries warping).
    assert_eq!(case["displacements"]["A"].as_array().unwrap().len(), 6);
    assert_eq!(case["end_forces"]["m1"]["i"].as_array().unwrap().len(), 7);
    for f in ["frame.png", "locations.csv", "frame.json"] {
        assert!(d.path().join("fr").join(f).exists(), "{f}");
    }
    for (from, to, named) in [
        (
            "region = \"side rail\"",
            "region = \"side rail\"\ncolour = 1",
            "colour",
        ),
        ("to = \"B\"", "to = \"X\"", "X"),
        ("y = 1.0", "y = 0.0", "m2"),
        (
            "region = \"side rail\"",
            "region = \"side rail\"\nup = [1.0, 0.0, 0.0]",
            "m1",
        ),
        ("t_web = 0.008", "t_web = -0.008", "t_web"),
        ("channel = \"FSA\"", "channel = \"FXX\"", "FXX"),
    ] {
        let bad = SMALL_FRAME.replacen(from, to, 1);
        assert_ne!(bad, SMALL_FRAME);
        write(d.path(), "f.toml", &bad);
        let o = haulsim(&["frame", "--config", "s.toml", "--out", "bad"], d.path());
        let (_, stderr) = text(&o);
        assert_eq!(o.status.code(), Some(2), "{to}: {stderr}");
        assert!(stderr.contains(named), "{to}: {stderr}");
        assert!(stderr.contains("f.toml"), "{to}: {stderr}");
    }
}

/// `damage.parquet` in `dir` holds the columns of `damage.csv` in its order with the same
/// values (text as text, numbers bit for bit) and the damage kind in its footer.
fn damage_parquet_matches_csv(dir: &Path) {
    let facts =
        common::assert_parquet_matches_csv(&dir.join("damage.parquet"), &dir.join("damage.csv"));
    assert_eq!(
        facts.metadata.get("haulsim.kind").map(String::as_str),
        Some("damage")
    );
}

/// `--time-histories` / `--road-files` write Parquet and RPC-III; `fatigue --loads` and
/// `simulate --wheel-inputs` read them; the lives from the Parquet loads equal the streamed
/// ones (1e-9 relative); bad files exit 2 naming the file and leave no output directory.
#[test]
fn parquet_and_rpc3_outputs_round_trip_through_fatigue_and_simulate() {
    let d = tempfile::tempdir().unwrap();
    write(d.path(), "s.toml", SHORT);
    let o = haulsim(
        &[
            "run",
            "--config",
            "s.toml",
            "--out",
            "pq",
            "--time-histories",
            "parquet",
            "--road-files",
            "parquet",
        ],
        d.path(),
    );
    assert!(o.status.success(), "{:?}", text(&o));
    for f in [
        "loads.parquet",
        "road.parquet",
        "wheel_inputs.parquet",
        "psd.parquet",
        "psd.csv",
        "damage.csv",
        "damage.parquet",
    ] {
        assert!(d.path().join("pq").join(f).exists(), "{f} missing");
    }
    damage_parquet_matches_csv(&d.path().join("pq"));
    for f in ["loads.csv", "road.csv", "wheel_inputs.csv"] {
        assert!(!d.path().join("pq").join(f).exists(), "{f} written");
    }
    let o = haulsim(
        &[
            "fatigue",
            "--loads",
            "pq/loads.parquet",
            "--config",
            "s.toml",
            "--out",
            "f",
        ],
        d.path(),
    );
    assert!(o.status.success(), "{:?}", text(&o));
    let (a, f) = (
        damage_column(&d.path().join("pq/damage.csv")),
        damage_column(&d.path().join("f/damage.csv")),
    );
    assert_eq!(a.len(), f.len());
    for (x, y) in a.iter().zip(&f) {
        assert!((x - y).abs() <= 1e-9 * x.abs(), "{x} vs {y}");
    }
    let o = haulsim(
        &[
            "simulate",
            "--config",
            "s.toml",
            "--wheel-inputs",
            "pq/wheel_inputs.parquet",
            "--out",
            "w",
        ],
        d.path(),
    );
    assert!(o.status.success(), "{:?}", text(&o));
    // RPC-III, with a channel selection
    let o = haulsim(
        &[
            "run",
            "--config",
            "s.toml",
            "--out",
            "rsp",
            "--time-histories",
            "rpc3",
            "--road-files",
            "rpc3",
            "--channels",
            "FSA_N,FSB_N,FSC_N,FSD_N,FCH_N,FDH_N",
        ],
        d.path(),
    );
    assert!(o.status.success(), "{:?}", text(&o));
    for f in ["loads.rsp", "wheel_inputs.rsp", "road.parquet"] {
        assert!(d.path().join("rsp").join(f).exists(), "{f} missing");
    }
    for (args, out) in [
        (
            vec!["fatigue", "--loads", "rsp/loads.rsp", "--config", "s.toml"],
            "g",
        ),
        (
            vec![
                "simulate",
                "--config",
                "s.toml",
                "--wheel-inputs",
                "rsp/wheel_inputs.rsp",
            ],
            "h",
        ),
    ] {
        let mut args = args.clone();
        args.extend(["--out", out]);
        let o = haulsim(&args, d.path());
        assert!(o.status.success(), "{args:?}: {:?}", text(&o));
    }
    // bad values and bad files: exit 2, nothing written
    let o = haulsim(
        &[
            "run",
            "--config",
            "s.toml",
            "--out",
            "x",
            "--time-histories",
            "xlsx",
        ],
        d.path(),
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).1.contains("--time-histories"), "{:?}", text(&o));
    let o = haulsim(
        &[
            "run",
            "--config",
            "s.toml",
            "--out",
            "x",
            "--channels",
            "FSX_N",
        ],
        d.path(),
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).1.contains("--channels"), "{:?}", text(&o));
    let bytes = std::fs::read(d.path().join("pq/loads.parquet")).unwrap();
    std::fs::write(d.path().join("cut.parquet"), &bytes[..bytes.len() / 2]).unwrap();
    let bytes = std::fs::read(d.path().join("rsp/wheel_inputs.rsp")).unwrap();
    std::fs::write(d.path().join("cut.rsp"), &bytes[..bytes.len() - 4096]).unwrap();
    for args in [
        vec!["fatigue", "--loads", "cut.parquet", "--config", "s.toml"],
        vec![
            "simulate",
            "--config",
            "s.toml",
            "--wheel-inputs",
            "cut.rsp",
        ],
        vec![
            "fatigue",
            "--loads",
            "pq/wheel_inputs.parquet",
            "--config",
            "s.toml",
        ],
    ] {
        let mut args = args.clone();
        args.extend(["--out", "x"]);
        let o = haulsim(&args, d.path());
        assert_eq!(o.status.code(), Some(2), "{args:?}: {:?}", text(&o));
        let file = args[2].rsplit('/').next().unwrap().to_string();
        let file = if args[0] == "simulate" {
            args[4]
        } else {
            &file
        };
        assert!(text(&o).1.contains(file), "{args:?}: {:?}", text(&o));
        assert!(!d.path().join("x").exists(), "{args:?}: output written");
    }
}
