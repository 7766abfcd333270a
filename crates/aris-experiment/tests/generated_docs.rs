//! The numbers README.md and docs/*.md quote from results are the committed files' (their
//! generated blocks), and docs/reproduction.md is the report of the committed figures:
//! `cargo xtask docs` regenerates them, and this test fails while any is stale.

use aris_experiment::report::generated::stale;
use std::path::Path;

#[test]
fn generated_numbers_in_the_docs_are_up_to_date() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let stale = stale(&root).expect("the docs and results are readable");
    let names: Vec<String> = stale.iter().map(|(p, _)| p.display().to_string()).collect();
    assert!(
        names.is_empty(),
        "stale generated numbers in {} (run `cargo xtask docs`)",
        names.join(", ")
    );
}
