//! Flushing subnormal floats to zero on the calling thread, as PyTorch's
//! `torch.set_flush_denormal(True)` does.
//!
//! Training produces subnormal numbers (below 1.2e-38 in f32): Adam's moment estimates of
//! weights whose gradient stays zero (behind a ReLU that never fires) decay geometrically into
//! that range, and every operation on them then takes a slow microcode path (docs/rl.md has
//! the measured cost of an update with and without them). The
//! numbers that flushing changes are below 1.2e-38, far below anything that moves a network's
//! output; a run is still reproducible from its seed, but flushed and unflushed runs differ
//! in their last bits.

/// Sets (`true`) or clears (`false`) flush-to-zero and denormals-are-zero for the calling
/// thread's SSE/AVX arithmetic. Returns whether the CPU supports it (x86-64); elsewhere it
/// does nothing and returns `false`. It affects only the calling thread, so call it on the
/// thread that trains.
pub fn set_flush_denormal(on: bool) -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        #[allow(deprecated)]
        use std::arch::x86_64::{_mm_getcsr, _mm_setcsr};
        // MXCSR bit 15: flush to zero; bit 6: denormals are zero.
        const FTZ_DAZ: u32 = 0x8040;
        // SAFETY: MXCSR is a per-thread control register present on every x86-64 CPU (SSE2 is
        // part of the base ISA). Changing its FTZ/DAZ bits changes only how subnormal values are
        // rounded by later SSE/AVX instructions of this thread; no memory is touched. Code
        // compiled assuming IEEE subnormals stays memory-safe, it just sees zeros instead of
        // values below 1.2e-38.
        #[allow(unsafe_code, deprecated)]
        unsafe {
            let csr = _mm_getcsr();
            _mm_setcsr(if on { csr | FTZ_DAZ } else { csr & !FTZ_DAZ });
        }
        true
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = on;
        false
    }
}

/// Whether flush-to-zero is on for the calling thread.
pub fn flush_denormal() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        #[allow(deprecated)]
        use std::arch::x86_64::_mm_getcsr;
        // SAFETY: reading MXCSR has no side effects.
        #[allow(unsafe_code, deprecated)]
        let csr = unsafe { _mm_getcsr() };
        csr & 0x8040 == 0x8040
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flushing_turns_subnormal_results_into_zero_and_back() {
        let tiny = std::hint::black_box(1e-30f32);
        let scale = std::hint::black_box(1e-10f32);
        assert!(!flush_denormal());
        assert!((tiny * scale) > 0.0, "1e-40 is subnormal, not zero, by default");
        if set_flush_denormal(true) {
            assert!(flush_denormal());
            assert_eq!(std::hint::black_box(tiny) * std::hint::black_box(scale), 0.0);
            set_flush_denormal(false);
            assert!(!flush_denormal());
            assert!(std::hint::black_box(tiny) * std::hint::black_box(scale) > 0.0);
        }
    }
}
