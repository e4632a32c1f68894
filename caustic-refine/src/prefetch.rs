//! Software prefetch hints, safe: a hint never changes a result, only when memory arrives.
//!
//! Alg. 2 matches pairs in order of distance, i.e. at random places of its arrays, so each
//! match waits for several cache misses in a row. The order of the next few matches is
//! mostly known in advance (the level-2 queue's sorted part), so their memory can be
//! requested while the current match is being resolved.

/// Issues prefetches where the CPU has them (x86-64: SSE, always), and nothing elsewhere.
#[derive(Clone, Copy)]
pub(crate) struct Prefetch {
    #[cfg(target_arch = "x86_64")]
    sse: Option<pulp::core_arch::x86::Sse>,
}

impl Prefetch {
    pub fn new() -> Self {
        Prefetch {
            #[cfg(target_arch = "x86_64")]
            sse: pulp::core_arch::x86::Sse::try_new(),
        }
    }

    /// Ask for the cache line of `s[k]` (nothing when `k` is out of bounds).
    #[inline(always)]
    pub fn at<T>(&self, s: &[T], k: usize) {
        #[cfg(target_arch = "x86_64")]
        if let (Some(sse), Some(x)) = (self.sse, s.get(k)) {
            sse._mm_prefetch::<{ core::arch::x86_64::_MM_HINT_T0 }>((x as *const T).cast());
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = (s, k);
    }
}
