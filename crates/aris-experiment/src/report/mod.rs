//! The reproduction report: the paper's claims judged on the figures' numbers
//! ([`claims`]) and the Markdown of `docs/reproduction.md` ([`reproduction`]).

mod claims;
mod compare;
pub mod generated;
mod judge;
mod markdown;

pub use claims::{Claim, Infeasible, claims, family_size, infeasible_points};
pub use judge::{Comparison, LEVEL};
pub use markdown::reproduction;
