//! Every invalid field has its own error, and every implausible value is refused naming the
//! field and its range: the cases are data (`tests/data/invalid_configs.txt`), one TOML edit of
//! the paper defaults and its message per line. Needs the `serde` feature (the workspace's
//! tests have it).
#![cfg(feature = "serde")]

use aris_env::{ArisEnv, EnvConfig};

const CASES: &str = include_str!("data/invalid_configs.txt");

/// The paper defaults with one `section.key = value` edit (not validated).
fn edited(edit: &str) -> EnvConfig {
    let (key, value) = edit.split_once(" = ").unwrap_or_else(|| panic!("`{edit}`: no ` = `"));
    let (section, field) = key.split_once('.').unwrap_or_else(|| panic!("`{key}`: no section"));
    toml::from_str(&format!("[{section}]\n{field} = {value}\n")).unwrap_or_else(|e| panic!("`{edit}`: {e}"))
}

/// A case: the edit and the message.
type Case = (&'static str, &'static str);

/// The cases of the data file before and after its `[plausible]` line.
fn cases() -> (Vec<Case>, Vec<Case>) {
    let (mut invalid, mut implausible) = (Vec::new(), Vec::new());
    let mut section = &mut invalid;
    for line in CASES
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
    {
        if line == "[plausible]" {
            section = &mut implausible;
            continue;
        }
        let case = line.split_once(" => ").unwrap_or_else(|| panic!("`{line}`: no ` => `"));
        section.push(case);
    }
    (invalid, implausible)
}

#[test]
fn each_invalid_field_has_its_own_error() {
    let (invalid, _) = cases();
    assert!(invalid.len() >= 29, "{} cases", invalid.len());
    for (edit, message) in invalid {
        let err = ArisEnv::new(edited(edit)).unwrap_err().to_string();
        assert_eq!(err, message, "edit `{edit}`");
    }
    assert!(EnvConfig::default().validate().is_ok());
}

#[test]
fn implausible_values_are_refused_naming_the_field_and_the_range() {
    assert!(EnvConfig::default().check_plausible().is_ok());
    let (_, implausible) = cases();
    assert!(implausible.len() >= 4, "{} cases", implausible.len());
    for (edit, message) in implausible {
        let c = edited(edit);
        let err = c.check_plausible().unwrap_err().to_string();
        assert!(err.starts_with(message), "edit `{edit}`: {err}");
    }
    // The environment computes with a value it finds implausible (validate passes).
    assert!(edited("uav.mass_kg = 1000.0").validate().is_ok());
}
