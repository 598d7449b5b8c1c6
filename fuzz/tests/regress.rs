//! Inputs the fuzzer found before the fixes, replayed: each made haulsim exit with code 1,
//! print an infinite or negative life, or loop for ever; each must now be refused with exit
//! code 2 (an input that loops again would stall this test, and CI's time limit). The file names say what each one did (`fuzz/regress/<target>/`).

use haulsim_fuzz::{replay, targets};

#[test]
fn regress_fuzz_findings_are_refused_with_exit_code_2() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("regress");
    let mut replayed = 0;
    for t in targets::all() {
        let dir = root.join(t.name());
        if !dir.is_dir() {
            continue;
        }
        for (file, outcome) in replay(t.as_ref(), &dir) {
            replayed += 1;
            assert_eq!(
                outcome.code,
                2,
                "{}: {}: {}",
                t.name(),
                file.display(),
                outcome.message
            );
            assert!(!outcome.message.is_empty(), "{}", file.display());
        }
    }
    assert!(replayed >= 20, "only {replayed} inputs replayed");
}
