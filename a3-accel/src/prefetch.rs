//! Software prefetch: asking for a node's or a leaf's cache lines as soon as a ray is
//! known to meet it, before it is read.
//!
//! Embree prefetches every child a ray meets, the node it enters next as well as the
//! ones it pushes, all four lines of each. The one entered next is read at once, but
//! its address is known before the ordering of the met children and its branches
//! are resolved, so its lines are on their way earlier; the pushed ones have the
//! whole subtree's time. Random rays trace 1.35–1.39× as many a second on the bunny
//! and on its 1.1M-triangle subdivision, the big mesh's camera rays 1.15×; the
//! bunny's camera rays, whose nodes stay in the cache, gain 3 % (`docs/speed.md`,
//! fourteenth round).
//!
//! A prefetch reads nothing the program sees and cannot fault, whatever the address,
//! so pulp offers SSE's `prefetcht0` (which every x86-64 processor has) as a safe
//! call; the address is only computed, never dereferenced. Elsewhere this does
//! nothing.

/// Cache lines fetched from the start of a node or a leaf's block: a node is 256
/// bytes on a 128-byte boundary (four lines), a block 176 bytes on a 16-byte one (at
/// most four lines).
const LINES: usize = 4;

/// Asks for the `LINES` cache lines from `p` on.
#[inline(always)]
pub fn prefetch(p: *const u8) {
    #[cfg(target_arch = "x86_64")]
    if let Some(sse) = pulp::core_arch::x86::Sse::try_new() {
        for line in 0..LINES {
            sse._mm_prefetch::<{ core::arch::x86_64::_MM_HINT_T0 }>(p.wrapping_add(64 * line).cast());
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = p;
}
