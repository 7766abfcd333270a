//! Keeping freed memory in the process, for glibc's allocator, as a training process wants it.
//!
//! Every burn operation allocates its output, and a population's tensors are large enough
//! (a `[32, 64, 64]` f32 tensor is 512 KB) that glibc serves them with `mmap` and returns them
//! with `munmap`: each operation then faults its output's pages in afresh. Raising the mmap and
//! trim thresholds keeps those blocks in the heap for reuse; docs/benchmarks.md has the page
//! faults and update times it saves (`examples/profile_population.rs`). Results are unchanged
//! (only where memory comes from changes).

/// Sets glibc's `M_MMAP_THRESHOLD` (256 MiB), `M_TRIM_THRESHOLD` (1 GiB) and `M_TOP_PAD`
/// (64 MiB) for the whole process, as `MALLOC_MMAP_THRESHOLD_` and friends would. Call it once
/// at the start of a program that trains. Returns whether the allocator took the settings
/// (`false` on other C libraries and platforms, where it does nothing).
pub fn keep_freed_memory() -> bool {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        // glibc's `mallopt` parameters (malloc.h).
        const M_TRIM_THRESHOLD: i32 = -1;
        const M_TOP_PAD: i32 = -2;
        const M_MMAP_THRESHOLD: i32 = -3;
        #[allow(unsafe_code)]
        unsafe extern "C" {
            fn mallopt(param: i32, value: i32) -> i32;
        }
        let set = |param, value| {
            // SAFETY: `mallopt` is glibc's documented, thread-safe tuning call; it only changes
            // the thresholds the allocator uses for later calls and touches no memory of ours.
            #[allow(unsafe_code)]
            unsafe {
                mallopt(param, value) == 1
            }
        };
        set(M_MMAP_THRESHOLD, 256 << 20) & set(M_TRIM_THRESHOLD, 1 << 30) & set(M_TOP_PAD, 64 << 20)
    }
    #[cfg(not(all(target_os = "linux", target_env = "gnu")))]
    {
        false
    }
}
