//! What a configuration will allocate, estimated before anything is: [`MemoryEstimate`], and
//! the refusal of one over the machine's memory ([`MemoryEstimate::check`]).
//!
//! The sizes come from the fields alone (floating point, so no size overflows), and mirror the
//! buffers the environment allocates: the channel workspace of `aris-channel` (G, h and the
//! sub-surface cascade B per ARIS, the direct and cascaded channels), the zero-forcing
//! workspace of `aris-beamforming` and the environment's own vectors. A test against a counting
//! allocator (tests/tests/no_alloc.rs) holds the estimate within a factor of the bytes
//! [`crate::ArisEnv::new`] allocates. Upper layers add their own parts (the learner's replay
//! buffer and networks) with [`MemoryEstimate::push`].

use super::EnvConfig;
use crate::error::{ConfigError, MemoryRefusal};
use crate::scheme::Scheme;

/// Bytes of one complex value (`num_complex::Complex<f64>`).
const COMPLEX: f64 = 16.0;
/// Bytes of one `f64`.
const REAL: f64 = 8.0;

/// Estimates under this size are never checked against the machine (no file is read).
const CHECK_ABOVE_BYTES: f64 = 256.0 * 1024.0 * 1024.0;

/// The environment variable that sets the memory limit (e.g. `64GiB`, `500MB`, `8e9`).
pub const MEMORY_LIMIT_VAR: &str = "ARIS_MEMORY_LIMIT";

/// One part of a configuration's memory.
#[derive(Debug, Clone, PartialEq)]
pub struct MemoryPart {
    /// What it holds (`the sub-surface cascade B`).
    pub what: &'static str,
    /// The field that sizes it most (a dotted path), and its value.
    pub field: &'static str,
    /// The value of `field`.
    pub value: f64,
    /// How its size is made (`scenario.k_users (100000) × N̄ (4) × … complex values`).
    pub sizes: String,
    /// Its bytes.
    pub bytes: f64,
}

/// The memory a configuration needs, part by part.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MemoryEstimate {
    /// The parts, in the order they were added.
    pub parts: Vec<MemoryPart>,
}

/// The memory a configuration may use, and where that limit comes from.
#[derive(Debug, Clone, PartialEq)]
pub struct MemoryLimit {
    /// Bytes.
    pub bytes: f64,
    /// `ARIS_MEMORY_LIMIT`, `available memory` or `the cgroup's memory limit`.
    pub source: &'static str,
}

/// A field and its value, as a part's size names it.
fn named(field: &str, value: f64) -> String {
    format!("{field} ({value})")
}

impl MemoryEstimate {
    /// Adds a part.
    pub fn push(&mut self, part: MemoryPart) {
        self.parts.push(part);
    }

    /// Every part `times` over: `times` of `what` at once (`the training and evaluation
    /// environments`, `members of a population`).
    pub fn times(mut self, times: usize, what: &str) -> Self {
        for p in &mut self.parts {
            p.bytes *= times as f64;
            if times > 1 {
                p.sizes = format!("{}, × {times} ({what})", p.sizes);
            }
        }
        self
    }

    /// The total, bytes.
    pub fn bytes(&self) -> f64 {
        self.parts.iter().map(|p| p.bytes).sum()
    }

    /// The largest part.
    pub fn largest(&self) -> Option<&MemoryPart> {
        self.parts.iter().max_by(|a, b| a.bytes.total_cmp(&b.bytes))
    }

    /// Refuses an estimate over the limit ([`memory_limit`]) with [`ConfigError::TooLarge`],
    /// which names the largest part's field, its value and the estimate. Estimates under
    /// 256 MiB pass without reading the limit.
    pub fn check(&self) -> Result<(), ConfigError> {
        if self.bytes() <= CHECK_ABOVE_BYTES {
            return Ok(());
        }
        match memory_limit()? {
            Some(limit) => self.check_against(&limit),
            None => Ok(()),
        }
    }

    /// [`MemoryEstimate::check`] against a given limit.
    pub fn check_against(&self, limit: &MemoryLimit) -> Result<(), ConfigError> {
        let total = self.bytes();
        if total <= limit.bytes {
            return Ok(());
        }
        let part = self.largest().expect("a total over a limit has a part");
        Err(ConfigError::TooLarge(Box::new(MemoryRefusal {
            field: part.field,
            value: part.value.to_string(),
            estimate: human_bytes(total),
            part: format!("{}: {} = {}", part.what, part.sizes, human_bytes(part.bytes)),
            limit: human_bytes(limit.bytes),
            limit_from: limit.source,
        })))
    }
}

impl EnvConfig {
    /// Entries per ARIS in the action: the three attitude steps unless the scheme keeps its
    /// attitude, and the N̄ phases under the `learned` phase design.
    pub fn action_dim_per_aris(&self) -> usize {
        let attitude = if self.scheme.name.controls_attitude() {
            crate::env::ATTITUDE_ACTIONS
        } else {
            0
        };
        attitude
            + if self.mdp.phases.in_action() {
                self.n_subsurfaces()
            } else {
                0
            }
    }

    /// The memory an environment of this configuration allocates (both channel workspaces for
    /// an evaluated `ignore-tilt`, which designs its phases on a level RIS's channel).
    pub fn memory_estimate(&self) -> MemoryEstimate {
        let s = &self.scenario;
        let (n, m, k) = (s.n_elements as f64, s.m_antennas as f64, s.k_users as f64);
        let (i, n_sub) = (self.scheme.n_aris as f64, self.n_subsurfaces() as f64);
        let workspaces = if self.scheme.name == Scheme::IgnoreTilt {
            2.0
        } else {
            1.0
        };
        let n_f = named("scenario.n_elements", n);
        let m_f = named("scenario.m_antennas", m);
        let k_f = named("scenario.k_users", k);
        let i_f = named("scheme.n_aris", i);
        let nsub_f = named("N̄ = scenario.n_elements / scenario.elements_per_subsurface", n_sub);
        // The field that sizes a part most: the one furthest above the paper's value.
        let paper = EnvConfig::default();
        let paper_of = |field: &str| match field {
            "scenario.n_elements" => paper.scenario.n_elements as f64,
            "scenario.m_antennas" => paper.scenario.m_antennas as f64,
            "scenario.k_users" => paper.scenario.k_users as f64,
            "mdp.phase_search.starts" => paper.mdp.phase_search.starts as f64,
            _ => paper.scheme.n_aris as f64,
        };
        let part = |what, fields: &[(&'static str, f64)], sizes: String, bytes: f64| {
            let (field, value) = *fields
                .iter()
                .max_by(|a, b| (a.1 / paper_of(a.0)).total_cmp(&(b.1 / paper_of(b.0))))
                .expect("a part has a field");
            MemoryPart {
                what,
                field,
                value,
                sizes,
                bytes,
            }
        };
        let mut e = MemoryEstimate::default();
        e.push(part(
            "the BS-RIS channels G",
            &[
                ("scenario.n_elements", n),
                ("scenario.m_antennas", m),
                ("scheme.n_aris", i),
            ],
            format!("{n_f} × {m_f} × {i_f} complex values"),
            workspaces * i * n * m * COMPLEX,
        ));
        e.push(part(
            "the RIS-user channels h",
            &[
                ("scenario.n_elements", n),
                ("scenario.k_users", k),
                ("scheme.n_aris", i),
            ],
            format!("{n_f} × {k_f} × {i_f} complex values"),
            workspaces * i * n * k * COMPLEX,
        ));
        e.push(part(
            "the sub-surface cascade B",
            &[
                ("scenario.k_users", k),
                ("scenario.m_antennas", m),
                ("scenario.n_elements", n),
                ("scheme.n_aris", i),
            ],
            format!("{k_f} × {nsub_f} × {m_f} × {i_f} complex values"),
            workspaces * i * k * n_sub * m * COMPLEX,
        ));
        // The direct channel and V (per workspace), and the zero-forcing precoder W (M×K).
        e.push(part(
            "the direct and cascaded channels and the precoder",
            &[("scenario.k_users", k), ("scenario.m_antennas", m)],
            format!("{} × {k_f} × {m_f} complex values", 2.0 * workspaces + 1.0),
            (2.0 * workspaces + 1.0) * k * m * COMPLEX,
        ));
        // Zero forcing's Gram matrix, its factor, scratch and inverse (K×K each), built as
        // the slot's first solve runs.
        e.push(part(
            "the zero-forcing Gram matrices",
            &[("scenario.k_users", k)],
            format!("4 × {k_f}² complex values"),
            4.0 * k * k * COMPLEX,
        ));
        // A phase search's slot terms (env/phase_terms.rs): U_q and U_q U_qᴴ of every
        // sub-surface, D, V and V without the open coordinate, and six K×K buffers; built by
        // the first search (the optimized design's slots, and every phase-optimized reference).
        e.push(part(
            "the phase search's slot terms",
            &[
                ("scenario.k_users", k),
                ("scenario.m_antennas", m),
                ("scenario.n_elements", n),
                ("scheme.n_aris", i),
            ],
            format!("{i_f} × {nsub_f} × {k_f} × ({m_f} + K) + 3 × K × M + 6 × K² complex values"),
            (i * n_sub * k * (m + k) + 3.0 * k * m + 6.0 * k * k) * COMPLEX,
        ));
        // The starts a screening search keeps for its best ones (`refine-best-N`,
        // `screen-best-N`): each start's phases and rate.
        let search = &self.mdp.phase_search;
        if matches!(
            search.order,
            crate::SearchOrder::RefineBest(_) | crate::SearchOrder::ScreenBest(_)
        ) {
            let starts = search.starts as f64;
            e.push(part(
                "the phase search's kept starts",
                &[("mdp.phase_search.starts", starts.max(1.0)), ("scheme.n_aris", i)],
                format!(
                    "({} + 2) × ({i_f} × {nsub_f} + 1) reals",
                    named("mdp.phase_search.starts", starts)
                ),
                (starts + 2.0) * (i * n_sub + 1.0) * REAL,
            ));
        }
        // Steering vectors (N, M), the phases, the phase search's scratch and the info.
        e.push(part(
            "the phase and steering vectors",
            &[("scenario.n_elements", n)],
            format!("{n_f} complex values and 6 × {i_f} × {nsub_f} reals"),
            workspaces * (n + m) * COMPLEX + 6.0 * i * n_sub * REAL,
        ));
        e
    }
}

/// The limit a configuration's memory is checked against: `ARIS_MEMORY_LIMIT` when set, else
/// the smaller of the machine's available memory (`MemAvailable`) and the room left under the
/// cgroup's limit; `None` where neither can be read (no check).
pub fn memory_limit() -> Result<Option<MemoryLimit>, ConfigError> {
    if let Ok(text) = std::env::var(MEMORY_LIMIT_VAR) {
        let bytes = parse_bytes(&text).ok_or_else(|| ConfigError::Invalid {
            field: MEMORY_LIMIT_VAR,
            value: text.clone(),
            rule: "must be a size such as 64GiB, 500MB or 8e9 (bytes)".into(),
        })?;
        return Ok(Some(MemoryLimit {
            bytes,
            source: MEMORY_LIMIT_VAR,
        }));
    }
    let available = std::fs::read_to_string("/proc/meminfo").ok().and_then(|t| {
        t.lines()
            .find_map(|l| l.strip_prefix("MemAvailable:"))
            .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
            .map(|kib| kib * 1024.0)
    });
    let cgroup = (|| {
        let max = std::fs::read_to_string("/sys/fs/cgroup/memory.max").ok()?;
        let used = std::fs::read_to_string("/sys/fs/cgroup/memory.current").ok()?;
        Some(max.trim().parse::<f64>().ok()? - used.trim().parse::<f64>().ok()?)
    })();
    let available = available.map(|bytes| MemoryLimit {
        bytes,
        source: "available memory",
    });
    let cgroup = cgroup.map(|bytes| MemoryLimit {
        bytes,
        source: "the cgroup's memory limit",
    });
    Ok([available, cgroup]
        .into_iter()
        .flatten()
        .min_by(|a, b| a.bytes.total_cmp(&b.bytes)))
}

/// A size in bytes: a number (`8e9`) with an optional unit, decimal (`kB`, `MB`, `GB`, `TB`)
/// or binary (`KiB`, `MiB`, `GiB`, `TiB`), case-insensitive.
pub fn parse_bytes(text: &str) -> Option<f64> {
    let t = text.trim();
    let split = t
        .find(|c: char| c.is_ascii_alphabetic() && c != 'e' && c != 'E')
        .unwrap_or(t.len());
    let (number, unit) = t.split_at(split);
    let number: f64 = number.trim().parse().ok()?;
    let scale = match unit.trim().to_ascii_lowercase().as_str() {
        "" | "b" => 1.0,
        "k" | "kb" => 1e3,
        "m" | "mb" => 1e6,
        "g" | "gb" => 1e9,
        "t" | "tb" => 1e12,
        "kib" => 1024.0,
        "mib" => 1024f64.powi(2),
        "gib" => 1024f64.powi(3),
        "tib" => 1024f64.powi(4),
        _ => return None,
    };
    (number.is_finite() && number > 0.0).then_some(number * scale)
}

/// Bytes as the largest decimal unit under them (`640.0 GB`).
pub fn human_bytes(bytes: f64) -> String {
    let units = ["B", "kB", "MB", "GB", "TB", "PB", "EB"];
    let mut v = bytes;
    let mut u = 0;
    while v >= 1000.0 && u + 1 < units.len() {
        v /= 1000.0;
        u += 1;
    }
    if u == 0 {
        format!("{v:.0} B")
    } else {
        format!("{v:.1} {}", units[u])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_in_decimal_and_binary_units() {
        assert_eq!(parse_bytes("8e9"), Some(8e9));
        assert_eq!(parse_bytes("500MB"), Some(5e8));
        assert_eq!(parse_bytes("64GiB"), Some(64.0 * 1024f64.powi(3)));
        assert_eq!(parse_bytes(" 2 gib "), Some(2.0 * 1024f64.powi(3)));
        for bad in ["", "GB", "-1GB", "0", "1 parsec", "nan"] {
            assert_eq!(parse_bytes(bad), None, "{bad:?}");
        }
        assert_eq!(human_bytes(640e9), "640.0 GB");
        assert_eq!(human_bytes(12.0), "12 B");
    }

    #[test]
    fn the_paper_fits_and_a_huge_configuration_is_refused_naming_its_field() {
        let paper = EnvConfig::default();
        let e = paper.memory_estimate();
        assert!(e.bytes() < 1e6, "the paper's environment needs {} bytes", e.bytes());
        assert!(e.check().is_ok());

        let mut huge = EnvConfig::default();
        huge.scenario.k_users = 50_000;
        huge.scenario.m_antennas = 100_000;
        let e = huge.memory_estimate();
        let part = e.largest().unwrap();
        assert_eq!(
            (part.what, part.field),
            ("the phase search's slot terms", "scenario.m_antennas")
        );
        // 4 sub-surfaces × K (M + K) + 3 K M + 6 K² complex values of 16 bytes.
        assert_eq!(human_bytes(part.bytes), "960.0 GB");
        let limit = MemoryLimit {
            bytes: 24e9,
            source: "available memory",
        };
        let msg = e.check_against(&limit).unwrap_err().to_string();
        for needed in [
            "`scenario.m_antennas` (100000)",
            "scenario.k_users (50000)",
            "960.0 GB",
            "24.0 GB",
            "available memory",
        ] {
            assert!(msg.contains(needed), "{needed:?} missing from: {msg}");
        }

        let mut wide = EnvConfig::default();
        wide.scenario.n_elements = 1_000_000_000;
        let e = wide.memory_estimate();
        assert_eq!(e.largest().unwrap().field, "scenario.n_elements");
        assert!(e.bytes() > 1e11);
        // Sizes far past any machine stay finite numbers.
        wide.scenario.m_antennas = usize::MAX;
        assert!(wide.memory_estimate().bytes().is_finite());
    }
}
