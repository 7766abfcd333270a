//! The fused update: SAC's gradient step written by hand over the networks' values on the
//! host, a few passes per layer (one product with its bias and ReLU forward, two products
//! backward) over the population's `[members, batch, ·]` data, no allocation once its buffers
//! have their sizes.
//!
//! burn stays the definition, the initialization and the record of the networks: a learner
//! copies their values here when it is built or loaded (`aris_mlp::HostMlp`), trains them here, and
//! writes them back into its modules only to save them. The autodiff update (burn's backward
//! pass) is the other [`UpdatePath`], and the reference the tests hold this one to
//! (`tests/fused.rs`: the same batch gives every parameter and loss within 1e-5).
//!
//! Its sums are its own (`aris_mlp::matmul`'s order, the same on every CPU), so a run on
//! the fused path is another trajectory than the same seed on the autodiff path: the path is
//! part of the learner's configuration, and so of every run's key.

pub(crate) mod sac;

pub(crate) use aris_mlp::{HostMlp, Input, Scratch, Tape};

/// How a learner computes its gradient step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum UpdatePath {
    /// The update written by hand over the host values (this module).
    #[default]
    Fused,
    /// burn's autodiff: the losses as tensor expressions, their backward pass, then the
    /// optimizer. What every run before the fused path trained with, and what a configuration
    /// or checkpoint without the setting reads as.
    Autodiff,
}

impl UpdatePath {
    /// The path of a configuration that does not name one: written before the fused path
    /// existed, so trained by autodiff.
    pub fn legacy() -> Self {
        UpdatePath::Autodiff
    }
}
