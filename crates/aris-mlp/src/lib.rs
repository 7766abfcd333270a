//! Stacks of small multilayer perceptrons on the host, for training them without a tensor
//! library: the forward pass (one matrix product per layer and network, its bias and ReLU
//! fused in) keeps each layer's output on a [`Tape`], and the backward pass turns the loss's
//! gradient at the outputs into the parameters' gradients and, where asked, the inputs'.
//!
//! Every product goes through [`matmul`], whose sums run in one fixed order (each element
//! summed over the depth by fused multiply-adds, first to last), on its AVX2 kernel and on its
//! portable one alike: a training run on these passes computes the same bits on every CPU.
//!
//! No dependencies, no allocation once the buffers have their sizes. aris-rl's fused update
//! ([`aris_rl::UpdatePath::Fused`]) trains its networks on this crate.
#![deny(missing_docs)]

mod matmul;
mod mlp;

pub use matmul::{Epilogue, Product, Strided, matmul, matmul_portable};
pub use mlp::{HostMlp, Input, Scratch, Tape};
