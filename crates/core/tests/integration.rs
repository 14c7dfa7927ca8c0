//! The integration tests of `ratefuse-core`, one test binary: each module below is one file of
//! this folder (named in the docs as `crates/core/tests/<module>.rs`). One binary links the
//! crate and instantiates its generics once, not once a file (the workspace's tests rebuilt
//! after a change to the core, on 2 cores: 492 s as 28 binaries, 288 s as 2). Run one file's
//! tests with a filter:
//! `cargo test --release -p ratefuse-core --test integration <module>::`.

mod common;
mod estimation;

mod argmin_agreement;
mod bad_input;
mod count_table;
mod efficiency;
mod estimators;
mod grouped;
mod invariance;
mod iterations;
mod kernel_properties;
mod kernel_vectors;
mod plateau;
mod precision;
mod reference_packages;
mod robustness;
mod sliding;
mod solver;
mod steady;

/// With `autotests = false` a new file of `tests/` runs only if it is declared above: every
/// `tests/*.rs` is.
#[test]
fn every_test_file_is_a_module_of_this_binary() {
    let root = include_str!("integration.rs");
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests");
    let mut missing = Vec::new();
    for entry in std::fs::read_dir(dir).expect("the tests folder") {
        let path = entry.expect("an entry of the tests folder").path();
        let Some(stem) = path.file_stem().and_then(|s| s.to_str()) else { continue };
        if path.extension().is_some_and(|e| e == "rs")
            && stem != "integration"
            && !root.lines().any(|l| l == format!("mod {stem};"))
        {
            missing.push(stem.to_owned());
        }
    }
    assert!(missing.is_empty(), "tests/ files not declared in tests/integration.rs: {missing:?}");
}
