//! The short fuzz run of CI: 1e4 executions of every target, none of which may panic, hang
//! over 1 s or exit with a code outside {0, 2}. The long run (1e6 per target) is documented
//! in docs/reliability.md.

use haulsim_fuzz::{Options, Target, run, targets};

fn short(target: &dyn Target) {
    let out = std::env::temp_dir().join(format!("haulsim-fuzz-short-{}", std::process::id()));
    let opts = Options {
        iterations: 10_000,
        seed: 20_240_601,
        corpus_dir: Some(concat!(env!("CARGO_MANIFEST_DIR"), "/corpus").into()),
        out_dir: out,
        max_len: 1 << 17,
    };
    let r = run(target, &opts);
    assert!(
        r.clean(),
        "{}: {} panics, {} hangs, {} bad exit codes; saved {:?}; first: {:?}",
        r.target,
        r.panics,
        r.hangs,
        r.bad_codes,
        r.saved,
        r.defects.first()
    );
    assert_eq!(r.executions, 10_000);
}

macro_rules! short_tests {
    ($($name:ident => $t:expr),* $(,)?) => {
        $(
            #[test]
            fn $name() {
                haulsim_fuzz::quiet_panics();
                short(&$t);
            }
        )*
    };
}

short_tests! {
    fuzz_short_scenario => targets::ScenarioTarget,
    fuzz_short_run => targets::RunTarget,
    fuzz_short_wheels => targets::WheelsTarget,
    fuzz_short_loads => targets::LoadsTarget,
    fuzz_short_locations => targets::LocationsTarget,
    fuzz_short_npy => targets::NpyTarget,
    fuzz_short_rainflow_csv => targets::RainflowCsvTarget,
    fuzz_short_parquet => targets::ParquetTarget,
    fuzz_short_rpc3 => targets::Rpc3Target,
    fuzz_short_opencrg => targets::OpenCrgTarget,
    fuzz_short_frame => targets::FrameTarget,
}

#[test]
fn every_target_has_a_short_test_and_a_committed_corpus() {
    let names: Vec<&str> = targets::all().iter().map(|t| t.name()).collect();
    assert_eq!(names.len(), 11, "add a short test for the new target");
    for n in names {
        let d = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("corpus")
            .join(n);
        assert!(
            std::fs::read_dir(&d)
                .map(|mut r| r.next().is_some())
                .unwrap_or(false),
            "no committed corpus in {}",
            d.display()
        );
    }
}
