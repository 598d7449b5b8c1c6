//! `haulsim study` on tiny grids: `study.parquet` holding `study.csv`'s values, shards merged
//! byte for byte into the unsharded run (also
//! through scripts/slurm_study.sh and across thread counts), `--set`, and bad input (exit 2,
//! naming the key or the directory, nothing written).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

mod common;

fn haulsim_env(args: &[&str], cwd: &Path, env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_haulsim"));
    c.args(args).current_dir(cwd);
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("run haulsim")
}

fn haulsim(args: &[&str], cwd: &Path) -> Output {
    haulsim_env(args, cwd, &[])
}

fn ok(o: &Output) {
    assert!(
        o.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

fn bad(o: &Output, names: &[&str]) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "exit code; stderr: {err}");
    for n in names {
        assert!(err.contains(n), "the message should name {n}: {err}");
    }
}

fn write(dir: &Path, name: &str, s: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, s).unwrap();
    p
}

/// 7 cases (the reference and 2 heights x 3 ratios) x 2 seeds on a 120 m road: 14 short jobs.
const TINY: &str = "[road]\nlength = 120.0\nseed = 11\n\n[study]\nseeds = 2\naxes = { \"road.bosses.height\" = [0.04, 0.12], \"road.bosses.ratio\" = [0.06, 0.12, 0.24] }\n";

const FILES: [&str; 7] = [
    "study.csv",
    "study.parquet",
    "study_summary.csv",
    "study_trends.csv",
    "study.png",
    "study.svg",
    "scenario.toml",
];

fn same_files(a: &Path, b: &Path) {
    for f in FILES {
        let (x, y) = (
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
        );
        assert!(
            x == y,
            "{f} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
    let study = |d: &Path| -> serde_json::Value {
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap())
                .unwrap();
        v["study"].clone()
    };
    assert_eq!(study(a), study(b), "summary.json's study");
}

/// `study.parquet` in `dir` holds the columns of `study.csv` in its order, typed, with the
/// same values, and the scenario's provenance in its footer.
fn parquet_matches_csv(dir: &Path) {
    let facts =
        common::assert_parquet_matches_csv(&dir.join("study.parquet"), &dir.join("study.csv"));
    let kv = |k: &str| facts.metadata.get(k).cloned();
    assert_eq!(kv("haulsim.kind").as_deref(), Some("study"));
    let toml = std::fs::read_to_string(dir.join("scenario.toml")).unwrap();
    assert_eq!(kv("haulsim.scenario_toml").as_deref(), Some(toml.as_str()));
    assert!(kv("haulsim.scenario_sha256").is_some());
    for (n, t) in [
        ("case", "Long"),
        ("reference", "Bool"),
        ("seed", "ULong"),
        ("road.bosses.height_m", "Double"),
        ("weakest_location", "Str"),
        ("weakest_region", "Str"),
        ("weakest_life_km", "Double"),
        ("lift_off_events", "Long"),
        ("peak_FSA_N", "Double"),
    ] {
        assert!(
            facts.types.contains(&(n.to_string(), t.to_string())),
            "{n}: {t} in {:?}",
            facts.types
        );
    }
}

#[test]
fn regress_study_shards_merge_into_the_unsharded_files_byte_for_byte() {
    let d = tempfile::tempdir().unwrap();
    let w = d.path();
    write(w, "s.toml", TINY);
    ok(&haulsim_env(
        &["study", "--config", "s.toml", "--out", "whole"],
        w,
        &[("RAYON_NUM_THREADS", "1")],
    ));
    let csv = std::fs::read_to_string(w.join("whole/study.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 14, "header and 7 cases x 2 seeds");
    // Column order: the axes in the order written, the first slowest.
    let second: Vec<&str> = csv.lines().nth(3).unwrap().split(',').collect();
    assert_eq!(&second[..6], &["1", "false", "0", "11", "0.04", "0.06"]);
    parquet_matches_csv(&w.join("whole"));
    // 3 uneven shards (14 jobs: 4 + 5 + 5) on 2 threads, merged in another order.
    for i in 1..=3 {
        let o = haulsim_env(
            &[
                "study",
                "--config",
                "s.toml",
                "--shard",
                &format!("{i}/3"),
                "--out",
                &format!("sh{i}"),
            ],
            w,
            &[("RAYON_NUM_THREADS", "2")],
        );
        ok(&o);
    }
    ok(&haulsim(
        &["merge", "sh3", "sh1", "sh2", "--out", "merged"],
        w,
    ));
    same_files(&w.join("whole"), &w.join("merged"));

    // The Slurm script's two steps, run by hand (as an array task and as the merge job).
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scripts/slurm_study.sh");
    let bin = env!("CARGO_BIN_EXE_haulsim");
    for i in ["1", "2"] {
        let o = Command::new("bash")
            .args([script, "shard", "s.toml", "slurm", "2"])
            .env("SLURM_ARRAY_TASK_ID", i)
            .env("HAULSIM", bin)
            .current_dir(w)
            .output()
            .unwrap();
        ok(&o);
    }
    let o = Command::new("bash")
        .args([script, "merge", "s.toml", "slurm", "2"])
        .env("HAULSIM", bin)
        .current_dir(w)
        .output()
        .unwrap();
    ok(&o);
    same_files(&w.join("whole"), &w.join("slurm/study"));

    // Merging refuses a missing slice, a repeated slice and a shard of another scenario.
    bad(
        &haulsim(&["merge", "sh1", "sh2", "--out", "m2"], w),
        &["missing shard", "3/3"],
    );
    bad(
        &haulsim(&["merge", "sh1", "sh2", "sh2", "sh3", "--out", "m3"], w),
        &["sh2", "twice"],
    );
    write(w, "other.toml", &TINY.replace("seed = 11", "seed = 12"));
    ok(&haulsim(
        &[
            "study",
            "--config",
            "other.toml",
            "--shard",
            "2/3",
            "--out",
            "other2",
        ],
        w,
    ));
    bad(
        &haulsim(&["merge", "sh1", "other2", "sh3", "--out", "m4"], w),
        &["other2", "another scenario"],
    );
    for m in ["m2", "m3", "m4"] {
        assert!(!w.join(m).exists(), "{m}: nothing is merged");
    }
}

#[test]
fn set_overrides_scenario_keys_and_study_seeds() {
    let d = tempfile::tempdir().unwrap();
    let w = d.path();
    write(w, "s.toml", TINY);
    ok(&haulsim(
        &[
            "study",
            "--config",
            "s.toml",
            "--set",
            "study.seeds=1",
            "--set",
            "road.seed=5",
            "--out",
            "a",
        ],
        w,
    ));
    let csv = std::fs::read_to_string(w.join("a/study.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 7, "one seed per case");
    let row: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(row[3], "5", "replicate 0 drives road.seed itself");
    let scn = std::fs::read_to_string(w.join("a/scenario.toml")).unwrap();
    assert!(scn.contains("seed = 5"), "{scn}");
}

#[test]
fn bad_study_input_exits_2_naming_it() {
    let d = tempfile::tempdir().unwrap();
    let w = d.path();
    let cases = [
        (
            "unknown.toml",
            "[study]\naxes = { \"road.bosses.hight\" = [0.04] }\n",
            vec!["study.axes", "road.bosses.hight"],
        ),
        (
            "type.toml",
            "[study]\naxes = { \"road.bosses.height\" = [\"high\"] }\n",
            vec!["study.axes", "road.bosses.height", "expected a number"],
        ),
        (
            "empty.toml",
            "[study]\naxes = { \"road.bosses.height\" = [] }\n",
            vec!["study.axes", "road.bosses.height", "empty"],
        ),
        ("noaxes.toml", "[study]\naxes = {}\n", vec!["study.axes"]),
        ("seeds.toml", "[study]\nseeds = 0\n", vec!["study.seeds"]),
        (
            "range.toml",
            "[study]\naxes = { \"road.bosses.height\" = [0.04, 7.0] }\n",
            vec!["road.bosses.height"],
        ),
        (
            "refkey.toml",
            "[study]\nreference = { \"road.nope\" = 1 }\n",
            vec!["study.reference", "road.nope"],
        ),
        ("extra.toml", "[study]\nsteps = 3\n", vec!["steps"]),
    ];
    for (name, text, names) in &cases {
        write(w, name, text);
        let o = haulsim(&["study", "--config", name, "--out", "o"], w);
        bad(&o, names);
        assert!(!w.join("o").exists(), "{name}: no output");
    }
    for shard in ["3/2", "0/2", "1/0", "2", "a/b"] {
        bad(
            &haulsim(&["study", "--shard", shard, "--out", "o"], w),
            &["--shard"],
        );
    }
    bad(
        &haulsim(&["run", "--set", "road.nope=1", "--out", "o"], w),
        &["--set", "road.nope"],
    );
    bad(
        &haulsim(&["road", "--set", "road.length=long", "--out", "o"], w),
        &["--set", "road.length", "expected a number"],
    );
    bad(
        &haulsim(&["study", "--set", "road.length", "--out", "o"], w),
        &["--set", "key=value"],
    );
    bad(
        &haulsim(&["merge", "nowhere", "--out", "o"], w),
        &["nowhere"],
    );
    assert!(!w.join("o").exists());
}
