//! `mdp.phase_search` in TOML (feature `serde`): a preset's name (`"structured"`,
//! `"issue21"`, also read as `"issue-21"`) or the search's parameters as a table,
//!
//! ```toml
//! [mdp.phase_search]
//! levels = 8
//! sweeps = 1
//! refine = 0
//! starts = 0
//! warm = false
//! evaluation = "structured"   # or "full"
//! order = "grid-then-refine"  # "per-coordinate", "refine-best-3", "screen-best-3"
//! ```
//!
//! A field the table leaves out is the structured search's (`[mdp.phase_search]` with
//! `starts = 2` alone is the structured search from fewer random starts). A search equal to a
//! preset is written as its name, so a configuration's text (and the run key hashed from it)
//! does not change with this form.

use super::PhaseSearchPreset;
use crate::env::{PhaseEvaluation, PhaseSearch, SearchOrder};
use serde::de::{self, MapAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// The table form; a field it leaves out is the structured search's.
#[derive(Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
struct SearchTable {
    levels: usize,
    sweeps: usize,
    refine: usize,
    starts: usize,
    warm: bool,
    evaluation: String,
    order: String,
}

fn evaluation_name(e: PhaseEvaluation) -> &'static str {
    match e {
        PhaseEvaluation::Full => "full",
        PhaseEvaluation::Structured => "structured",
    }
}

fn order_name(o: SearchOrder) -> String {
    match o {
        SearchOrder::GridThenRefine => "grid-then-refine".into(),
        SearchOrder::PerCoordinate => "per-coordinate".into(),
        SearchOrder::RefineBest(n) => format!("refine-best-{n}"),
        SearchOrder::ScreenBest(n) => format!("screen-best-{n}"),
    }
}

fn parse_order(s: &str) -> Option<SearchOrder> {
    let count = |rest: &str| rest.parse::<usize>().ok().filter(|&n| n >= 1);
    match s {
        "grid-then-refine" => Some(SearchOrder::GridThenRefine),
        "per-coordinate" => Some(SearchOrder::PerCoordinate),
        _ => {
            if let Some(rest) = s.strip_prefix("refine-best-") {
                count(rest).map(SearchOrder::RefineBest)
            } else {
                count(s.strip_prefix("screen-best-")?).map(SearchOrder::ScreenBest)
            }
        }
    }
}

impl Default for SearchTable {
    fn default() -> Self {
        let s = PhaseSearch::structured();
        Self {
            levels: s.levels,
            sweeps: s.sweeps,
            refine: s.refine,
            starts: s.starts,
            warm: s.warm,
            evaluation: evaluation_name(s.evaluation).into(),
            order: order_name(s.order),
        }
    }
}

impl SearchTable {
    fn search<E: de::Error>(self) -> Result<PhaseSearch, E> {
        let evaluation = match self.evaluation.as_str() {
            "full" => PhaseEvaluation::Full,
            "structured" => PhaseEvaluation::Structured,
            other => {
                return Err(E::custom(format!(
                    "`mdp.phase_search.evaluation` = {other:?} must be \"full\" or \"structured\""
                )));
            }
        };
        let order = parse_order(&self.order).ok_or_else(|| {
            E::custom(format!(
                "`mdp.phase_search.order` = {:?} must be \"grid-then-refine\", \"per-coordinate\", \
                 \"refine-best-N\" or \"screen-best-N\" (N >= 1)",
                self.order
            ))
        })?;
        Ok(PhaseSearch {
            levels: self.levels,
            sweeps: self.sweeps,
            refine: self.refine,
            starts: self.starts,
            warm: self.warm,
            evaluation,
            order,
        })
    }
}

impl Serialize for PhaseSearch {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match PhaseSearchPreset::of(self) {
            Some(preset) => preset.serialize(s),
            None => SearchTable {
                levels: self.levels,
                sweeps: self.sweeps,
                refine: self.refine,
                starts: self.starts,
                warm: self.warm,
                evaluation: evaluation_name(self.evaluation).into(),
                order: order_name(self.order),
            }
            .serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for PhaseSearch {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Either;
        impl<'de> Visitor<'de> for Either {
            type Value = PhaseSearch;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a preset's name (\"structured\", \"issue-21\") or a table of the search's parameters")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<PhaseSearch, E> {
                // The file's spelling (`issue21`, serde's, which run keys hash) or the
                // command line's (`issue-21`).
                PhaseSearchPreset::deserialize(de::value::StrDeserializer::<E>::new(v))
                    .or_else(|_| v.parse::<PhaseSearchPreset>())
                    .map(PhaseSearchPreset::search)
                    .map_err(|e| E::custom(e.to_string()))
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<PhaseSearch, A::Error> {
                SearchTable::deserialize(de::value::MapAccessDeserializer::new(map))?.search()
            }
        }
        d.deserialize_any(Either)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::EnvConfig;

    #[test]
    fn presets_are_written_as_names_and_other_searches_as_tables() {
        let mut c = EnvConfig::default();
        assert!(c.to_toml_string().contains("phase_search = \"structured\""));
        c.mdp.phase_search = PhaseSearch::issue_21();
        let text = c.to_toml_string();
        assert!(text.contains("phase_search = \"issue21\""), "{text}");
        for name in ["issue21", "issue-21"] {
            let read = EnvConfig::from_toml_str(&format!("[mdp]\nphase_search = \"{name}\"")).unwrap();
            assert_eq!(read.mdp.phase_search, PhaseSearch::issue_21());
        }
        for search in [
            PhaseSearch::grid(8, 1),
            PhaseSearch::fine(),
            PhaseSearch {
                order: SearchOrder::RefineBest(2),
                evaluation: PhaseEvaluation::Full,
                ..PhaseSearch::structured()
            },
            PhaseSearch {
                order: SearchOrder::PerCoordinate,
                ..PhaseSearch::grid(3, 2)
            },
        ] {
            c.mdp.phase_search = search;
            let text = c.to_toml_string();
            assert!(text.contains("[mdp.phase_search]"), "{text}");
            assert_eq!(EnvConfig::from_toml_str(&text).unwrap(), c);
        }
    }

    #[test]
    fn a_partial_table_is_the_structured_search_with_its_fields_changed() {
        let c = EnvConfig::from_toml_str("[mdp.phase_search]\nstarts = 2\nwarm = false").unwrap();
        let want = PhaseSearch {
            starts: 2,
            warm: false,
            ..PhaseSearch::structured()
        };
        assert_eq!(c.mdp.phase_search, want);
        let c = EnvConfig::from_toml_str("[mdp.phase_search]").unwrap();
        assert_eq!(c.mdp.phase_search, PhaseSearch::structured());
    }

    #[test]
    fn an_override_sets_the_search_whole() {
        let set = |key: &str, value: &str| {
            EnvConfig::default().with_overrides(None, &[(key.to_string(), value.to_string())], false)
        };
        let c = set("mdp.phase_search", "{ levels = 8, starts = 2 }").unwrap();
        assert_eq!((c.mdp.phase_search.levels, c.mdp.phase_search.starts), (8, 2));
        assert_eq!(
            set("mdp.phase_search", "issue-21").unwrap().mdp.phase_search,
            PhaseSearch::issue_21()
        );
        // Into a preset's name there is no field to set: the error says to set it whole.
        let e = set("mdp.phase_search.levels", "8").unwrap_err().to_string();
        assert!(
            e.contains("`mdp.phase_search` holds \"structured\", not a table"),
            "{e}"
        );
    }

    #[test]
    fn bad_searches_name_the_field() {
        let bad = |body: &str| EnvConfig::from_toml_str(body).unwrap_err().to_string();
        assert!(bad("[mdp]\nphase_search = \"fast\"").contains("mdp.phase_search"));
        let table = "[mdp.phase_search]\nlevels = 4\nsweeps = 1\nrefine = 0\nstarts = 0\nwarm = false\n";
        let e = bad(&format!("{table}evaluation = \"full\"\norder = \"screen-best-0\""));
        assert!(e.contains("mdp.phase_search.order"), "{e}");
        let e = bad(&format!("{table}evaluation = \"fast\"\norder = \"per-coordinate\""));
        assert!(e.contains("mdp.phase_search.evaluation"), "{e}");
        let e = bad(&format!(
            "{}evaluation = \"full\"\norder = \"per-coordinate\"",
            table.replace("levels = 4", "levels = 0")
        ));
        assert!(e.contains("mdp.phase_search.levels"), "{e}");
    }
}
