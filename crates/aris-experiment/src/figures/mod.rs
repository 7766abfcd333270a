//! The paper's figures as sets of independent training runs and reference evaluations.
//!
//! - [`catalog`](self): what each figure is ([`FigureId`], [`figure`]): points of a
//!   [`Series`] at an x value, each training runs, one per seed (the recipe at a [`Budget`](crate::budget::Budget)
//!   with typed [`Edit`]s) or a [`Reference`](aris_env::references::Reference).
//! - `cache`: where results live. A run's directory `results/runs/{key}` is named by a hash of
//!   its resolved configuration, so a run is trained once and reused by every figure and every
//!   later call that needs it; a reference's evaluation is cached the same way. [`emit_jobs`]
//!   writes one self-contained command per missing run instead of training.
//! - `runner`: [`run_figure`] trains what is missing (several runs at once with `jobs > 1`),
//!   evaluates, and writes `results/{id}/{id}.csv` and `{id}.png`/`.svg`; with `collect_only`
//!   it builds the figure from the run directories the emitted jobs left.
//!
//! - `points` (what a figure is made of: [`Series`], [`Point`], [`Source`], [`FigureId`]) and
//!   `edit` ([`Edit`]) are the catalog's vocabulary.
//!
//! The modules import one way: points, edit ← catalog ← cache ← runner ← carry (runs kept
//! over sittings) ← plan (the cost of what is missing).

mod cache;
mod carry;
mod catalog;
mod edit;
pub mod plan;
mod points;
mod runner;

pub use cache::{Rekeyed, emit_jobs, missing_runs, reference_cache, rekey_runs, run_dir, run_key};
pub use carry::{Carried, carry_runs, recover_from_tables};
pub use catalog::{figure, figure_on};
pub use edit::{Edit, edited};
pub use points::{Arm, FIGURE_REFERENCES, Figure, FigureId, FigureKind, Point, SAC_PER, SAC_PER_FIXED, Series, Source};
pub use runner::{
    FigureResult, curves_csv, evals_csv, export_policies, feasible, figure_csv, kernel_note, policies_dir,
    read_figure_csv, run_figure, seed_row, seed_rows_of_runs, seeds_csv,
};
