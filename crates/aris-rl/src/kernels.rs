//! The path the matrix kernels take on this machine: the one property of the CPU that changes
//! the bits a training run on burn's matrix products computes (the autodiff update path, and
//! PPO). The fused update (`UpdatePath::Fused`, the default for SAC and DDPG) multiplies with
//! aris-mlp's kernel instead, whose sums are the same on every CPU.
//!
//! Every matrix product of the networks goes through `gemm` (burn-flex's matmul), which picks
//! its microkernels once per process by CPU detection: the AVX-512 kernels where the CPU has
//! `avx512f` (and the crate was built with burn-flex's `x86-v4` feature, this crate's
//! `avx512` feature), else the AVX2 + FMA kernels where it has `fma`, else portable scalar
//! code. The kernels sum in different orders (16 f32 lanes against 8), so a run trained on one
//! path and the same run trained on another differ in the last bits of the first product, and
//! training amplifies that into another (equally valid) trajectory. Within one path a seed
//! gives the same bits on every machine: the depth of every product here is at most 512
//! (widths and batches ≤ 512), which gemm never splits, so the cache sizes it reads do not
//! change the order of a sum. The elementwise operations (flex built without its `simd`
//! feature) and the physics (f64, aris-env) are compiled for the baseline x86-64 and take one
//! path on every machine.
//!
//! [`kernel_path`] names the path; runs record it (`summary.json`, the figures' seed tables),
//! and so do the benchmarks and the golden fixtures of the tests.

use crate::Backend;

/// gemm's AVX-512 kernels (x86-64-v4 machines, built with the `avx512` feature).
pub const X86_64_V4: &str = "x86-64-v4";
/// gemm's AVX2 + FMA kernels (x86-64-v3 machines, or any AVX-512 machine when the crate is
/// built without the `avx512` feature: the portable build).
pub const X86_64_V3: &str = "x86-64-v3";
/// gemm's scalar kernels (an x86-64 CPU without FMA).
pub const X86_64_SCALAR: &str = "x86-64-scalar";

/// The path the default backend's matrix kernels take on this machine (see the module docs):
/// [`X86_64_V4`], [`X86_64_V3`], [`X86_64_SCALAR`], or the target architecture's name
/// elsewhere.
pub fn kernel_path() -> &'static str {
    Backend::default_cpu().kernel_path()
}

impl Backend {
    /// The path this backend's matrix kernels take on this machine, as [`kernel_path`] names
    /// it; ndarray's (matrixmultiply's) paths carry the prefix `ndarray/`.
    pub fn kernel_path(self) -> &'static str {
        match self {
            #[cfg(feature = "flex")]
            Backend::Flex => gemm_path(),
            #[cfg(feature = "ndarray")]
            Backend::NdArray => match gemm_path() {
                X86_64_V4 => "ndarray/x86-64-v4",
                X86_64_V3 => "ndarray/x86-64-v3",
                X86_64_SCALAR => "ndarray/x86-64-scalar",
                other => other,
            },
        }
    }
}

/// gemm's own dispatch (gemm-common's `gemm_def!`: `avx512f` behind the `x86-v4` feature, then
/// `fma`), mirrored.
#[allow(unreachable_code)]
fn gemm_path() -> &'static str {
    #[cfg(target_arch = "x86_64")]
    {
        #[cfg(feature = "avx512")]
        if std::arch::is_x86_feature_detected!("avx512f") {
            return X86_64_V4;
        }
        if std::arch::is_x86_feature_detected!("fma") {
            return X86_64_V3;
        }
        return X86_64_SCALAR;
    }
    std::env::consts::ARCH
}

/// The CPU's model name (`/proc/cpuinfo`'s first `model name`), or `unknown CPU`: what
/// benchmarks and fixture headers name beside the kernel path.
pub fn cpu_model() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            let line = t.lines().find(|l| l.starts_with("model name"))?;
            Some(line.split_once(':')?.1.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into())
}

/// One `n`×`n` by `n`×`n` f32 matrix product on `backend`'s device per call, through the
/// kernels the networks' products take: the yardstick of the FLOP floor (2n³ FLOP a call), so
/// that a benchmark's update time can be read as a multiple of its arithmetic on this machine.
pub fn matmul_probe(backend: Backend, n: usize) -> impl FnMut() -> f32 {
    use burn::tensor::{Tensor, TensorData};
    let device = backend.device();
    let data = |shift: f32| {
        TensorData::new(
            (0..n * n)
                .map(|i| (i as f32 * 0.37 + shift).sin())
                .collect::<Vec<f32>>(),
            [n, n],
        )
    };
    let a = Tensor::<2>::from_data(data(0.0), &device);
    let b = Tensor::<2>::from_data(data(1.0), &device);
    move || {
        let c = a.clone().matmul(b.clone());
        c.slice([0..1, 0..1]).into_scalar::<f32>()
    }
}

/// Multiply-adds of the matrix products of one SAC update per minibatch row, for networks of
/// two hidden layers of `hidden` on `obs` observations and `act` actions: the target actor
/// and both target critics forward, the twin critics forward and backward, and the actor
/// through the frozen critics forward and backward (the input gradients a layer's backward
/// needs, the weight gradients of the trained networks). 16h² + 209h at 11 observations and
/// 3 actions (docs/benchmarks.md, "The FLOP floor").
pub fn sac_update_macs_per_row(obs: usize, act: usize, hidden: usize) -> usize {
    let (o, a, h) = (obs, act, hidden);
    let actor_fwd = o * h + h * h + h * 2 * a;
    let critic_fwd = (o + a) * h + h * h + h;
    // Weight gradients of all three layers, input gradients of the two upper ones.
    let critic_bwd = (o + a) * h + h * h + h + h * h + h;
    // Input gradients only, down to the action.
    let critic_to_action = h + h * h + (o + a) * h;
    let actor_bwd = h * 2 * a + h * 2 * a + h * h + h * h + o * h;
    actor_fwd + 2 * critic_fwd // targets
        + 2 * (critic_fwd + critic_bwd) // the critics' loss
        + actor_fwd + 2 * (critic_fwd + critic_to_action) + actor_bwd // the actor's loss
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_update_flops_match_the_hand_count() {
        for h in [32, 64, 256] {
            assert_eq!(sac_update_macs_per_row(11, 3, h), 16 * h * h + 209 * h);
        }
    }

    #[test]
    fn the_path_follows_the_cpu() {
        let path = kernel_path();
        #[cfg(target_arch = "x86_64")]
        {
            let want = if cfg!(feature = "avx512") && std::arch::is_x86_feature_detected!("avx512f") {
                X86_64_V4
            } else if std::arch::is_x86_feature_detected!("fma") {
                X86_64_V3
            } else {
                X86_64_SCALAR
            };
            assert_eq!(path, want);
        }
        assert!(
            !path.is_empty() && path.is_ascii() && !path.contains([',', ' ', '+']),
            "{path}"
        );
    }
}
