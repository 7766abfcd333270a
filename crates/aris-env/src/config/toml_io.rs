//! TOML files (feature `serde`): read over the paper defaults and validated, written whole.

use super::EnvConfig;
use crate::error::ConfigError;

impl EnvConfig {
    /// Parses a TOML text over the paper defaults (any subset of fields) and validates it.
    pub fn from_toml_str(text: &str) -> Result<Self, ConfigError> {
        let cfg: EnvConfig = toml::from_str(text).map_err(|e| ConfigError::Parse(one_line(&e.to_string())))?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Reads and validates a TOML file.
    pub fn from_toml_file(path: impl AsRef<std::path::Path>) -> Result<Self, ConfigError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| ConfigError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_toml_str(&text)
    }

    /// The resolved configuration as TOML (every field).
    pub fn to_toml_string(&self) -> String {
        toml::to_string_pretty(self).expect("the configuration is plain data")
    }
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}
