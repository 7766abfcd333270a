//! The reproduction report: the paper's claims judged on the figures' numbers
//! ([`claims`]) and the Markdown of `docs/reproduction.md` ([`reproduction`]).

mod claims;
pub mod generated;
mod markdown;

pub use claims::{Claim, Infeasible, claims, infeasible_points};
pub use markdown::reproduction;
