//! Software prefetch: a hint that brings the cache line holding a value toward the core before
//! a stage reads it. Hints change no value, so results do not depend on them.
//!
//! Used where a stage reads particle data in an order the hardware prefetchers cannot follow:
//! the scatters visit particles tile by tile ([`crate::scatter::ScatterPlan`]), and a 3D
//! tile's particles are dozens of short runs of consecutive particles; the passes in particle
//! order ask for the shape rows of the particles ahead; and the consistent mass assembly asks
//! for the stencil rows of the nodes its next particles reach first.

/// Asks for the cache line that holds `slice[i]`; `i` may lie beyond the slice (the hint is
/// then dropped or wasted, never a fault).
#[inline(always)]
pub fn prefetch<T>(slice: &[T], i: usize) {
    prefetch_address(slice.as_ptr().wrapping_add(i));
}

/// Asks for the cache line that holds `address`, which need not point at anything.
#[inline(always)]
pub fn prefetch_address<T>(address: *const T) {
    let address = address.cast::<i8>();
    #[cfg(target_arch = "x86_64")]
    // SAFETY: PREFETCHT0 (SSE, part of every x86-64 processor) reads no memory that the
    // program can observe and never faults, whatever the address.
    unsafe {
        std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(address)
    };
    #[cfg(not(target_arch = "x86_64"))]
    let _ = address;
}
