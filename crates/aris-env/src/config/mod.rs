//! The environment's configuration: every parameter of the paper's scenario, the reward
//! penalties, the scheme and the seeds. `Default` is the paper (Table II, Section V-A); a TOML
//! file (feature `serde`) overrides any subset. [`EnvConfig::validate`] checks everything once.
//!
//! One file per part: `schema.rs` (the sections and their defaults), `validate.rs`, `memory.rs`
//! (what a configuration allocates, refused over the machine's memory),
//! `phase_search.rs` (`mdp.phase_search` in TOML: a preset's name or a table),
//! `plausible.rs` (the physical ranges), `physics.rs` (the conversion to the physics crates'
//! types) and `toml_io.rs` (TOML files, feature `serde`).

mod memory;
#[cfg(feature = "serde")]
mod phase_search;
mod physics;
mod plausible;
mod schema;
#[cfg(feature = "serde")]
mod toml_io;
mod validate;

pub use memory::{MEMORY_LIMIT_VAR, MemoryEstimate, MemoryLimit, MemoryPart, human_bytes, memory_limit, parse_bytes};
pub use plausible::{PLAUSIBLE_RANGES, PlausibleRange};
pub use schema::*;
pub(crate) use validate::physics_error;
