//! Dotted-key overrides of a configuration (`scenario.n_elements=80`), the one implementation
//! behind `cargo xtask train --set` and the Python package's `config` dict: a configuration
//! is turned into a TOML table, files are merged over it, each override replaces one value,
//! and the table is deserialized and validated again, so every error names the dotted field.

use crate::config::EnvConfig;
use crate::error::ConfigError;

/// The environment's sections; a key may start with `env.` or drop it.
pub const ENV_SECTIONS: [&str; 7] = ["scenario", "uav", "channel", "reward", "scheme", "seeds", "mdp"];

/// Merges `from` into `into`, table by table (values of `from` win).
pub fn merge(into: &mut toml::Table, from: toml::Table) {
    for (k, v) in from {
        match (into.get_mut(&k), v) {
            (Some(toml::Value::Table(a)), toml::Value::Table(b)) => merge(a, b),
            (_, v) => {
                into.insert(k, v);
            }
        }
    }
}

/// A value as TOML (`80`, `1e-3`, `[64, 64]`, `"no-tilt"`); a bare word is taken as a string.
pub fn parse_value(text: &str) -> toml::Value {
    let doc = format!("v = {text}");
    match doc.parse::<toml::Table>() {
        Ok(mut t) => t.remove("v").unwrap_or_else(|| toml::Value::String(text.into())),
        Err(_) => toml::Value::String(text.into()),
    }
}

/// The value at the dotted `key` (`sac.lr_actor`), if every part of it exists.
pub fn get_path<'t>(table: &'t toml::Table, key: &str) -> Option<&'t toml::Value> {
    let (parents, last) = key.rsplit_once('.').map_or(("", key), |(p, l)| (p, l));
    let mut t = table;
    for p in parents.split('.').filter(|p| !p.is_empty()) {
        t = t.get(p)?.as_table()?;
    }
    t.get(last)
}

/// Sets the value at `path` (its parents must exist as tables; the last key may be new, and
/// the deserializer then rejects a name that does not exist). The error is the rule the key
/// breaks: a parent that does not exist, or one that holds a value rather than a table (a
/// search given by its preset's name, `mdp.phase_search = "structured"`, is set whole).
pub fn set_path(table: &mut toml::Table, path: &[&str], value: toml::Value) -> Result<(), String> {
    let (last, parents) = path
        .split_last()
        .ok_or_else(|| "unknown configuration key (no key)".to_string())?;
    let mut t = table;
    for (depth, p) in parents.iter().enumerate() {
        t = match t.get_mut(*p) {
            Some(toml::Value::Table(inner)) => inner,
            Some(v) => {
                let at = path[..=depth].join(".");
                return Err(format!(
                    "`{at}` holds {v}, not a table: set it whole (e.g. `{at}={{ {last} = ... }}`)"
                ));
            }
            None => return Err(format!("unknown configuration key (no `{p}`)")),
        };
    }
    t.insert((*last).to_string(), value);
    Ok(())
}

/// A TOML parse or deserialization error on one line: its location and reason.
pub fn one_line(e: &toml::de::Error) -> String {
    let text = e.to_string();
    let lines: Vec<&str> = text.lines().map(str::trim).filter(|l| !l.is_empty()).collect();
    match (lines.first(), lines.last()) {
        (Some(first), Some(last)) if lines.len() > 1 => format!("{first}: {last}"),
        _ => lines.join(" "),
    }
}

impl EnvConfig {
    /// This configuration with an environment file's text merged over it (`configs/paper.toml`
    /// style: sections at the top level) and then `overrides` (`(dotted key, value)`, keys
    /// with or without the `env.` prefix, values as in [`parse_value`]), validated, and
    /// checked against the physical ranges unless `allow_unphysical`.
    pub fn with_overrides(
        &self,
        text: Option<&str>,
        overrides: &[(String, String)],
        allow_unphysical: bool,
    ) -> Result<EnvConfig, ConfigError> {
        let mut table = toml::Table::try_from(self).map_err(|e| ConfigError::Parse(e.to_string()))?;
        if let Some(text) = text {
            let given: toml::Table = text
                .parse()
                .map_err(|e: toml::de::Error| ConfigError::Parse(one_line(&e)))?;
            merge(&mut table, given);
        }
        for (key, value) in overrides {
            let mut path: Vec<&str> = key.trim().split('.').collect();
            if path.first() == Some(&"env") {
                path.remove(0);
            }
            let refused = |rule: &str| ConfigError::Parse(format!("`{}` ({}) {rule}", key.trim(), value.trim()));
            if path.is_empty() || !ENV_SECTIONS.contains(&path[0]) {
                let at = path.first().copied().unwrap_or("");
                return Err(refused(&format!("unknown configuration key (no `{at}`)")));
            }
            set_path(&mut table, &path, parse_value(value.trim())).map_err(|rule| refused(&rule))?;
        }
        let config: EnvConfig = table
            .try_into()
            .map_err(|e: toml::de::Error| ConfigError::Parse(one_line(&e)))?;
        config.validate()?;
        if !allow_unphysical {
            config.check_plausible()?;
        }
        Ok(config)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set(pairs: &[(&str, &str)]) -> Vec<(String, String)> {
        pairs.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect()
    }

    #[test]
    fn a_dotted_key_is_found_only_where_every_part_exists() {
        let t: toml::Table = "top = 1\n[a.b]\nc = 2.5\n".parse().unwrap();
        assert_eq!(get_path(&t, "top"), Some(&toml::Value::Integer(1)));
        assert_eq!(get_path(&t, "a.b.c"), Some(&toml::Value::Float(2.5)));
        assert!(get_path(&t, "a.b").is_some_and(|v| v.is_table()));
        assert_eq!(get_path(&t, "a.x.c"), None);
        assert_eq!(get_path(&t, "top.c"), None, "a value is no table");
    }

    #[test]
    fn overrides_reach_their_field_with_or_without_the_env_prefix() {
        let d = EnvConfig::default();
        let c = d
            .with_overrides(
                None,
                &set(&[("scenario.n_elements", "80"), ("env.scheme.name", "no-tilt")]),
                false,
            )
            .unwrap();
        assert_eq!(c.scenario.n_elements, 80);
        assert_eq!(c.scheme.name, crate::Scheme::NoTilt);
        let f = d
            .with_overrides(Some("[scenario]\nheight_m = 150.0\n"), &[], false)
            .unwrap();
        assert_eq!(f.scenario.height_m, 150.0);
    }

    #[test]
    fn bad_keys_and_values_are_named() {
        let d = EnvConfig::default();
        let err = |k: &str, v: &str| d.with_overrides(None, &set(&[(k, v)]), false).unwrap_err().to_string();
        assert!(err("nosuch.key", "1").contains("`nosuch.key` (1) unknown configuration key"));
        assert!(
            err("scenario.k_users", "0").contains("scenario.k_users"),
            "{}",
            err("scenario.k_users", "0")
        );
        assert!(err("scenario.n_elementz", "40").contains("n_elementz"));
        let e = err("uav.mass_kg", "1000");
        assert!(
            e.contains("`uav.mass_kg` (1000) lies outside the physical range"),
            "{e}"
        );
        assert!(d.with_overrides(None, &set(&[("uav.mass_kg", "1000")]), true).is_ok());
    }
}
