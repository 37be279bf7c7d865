//! The allocator policy of the `granmod` process: freed memory is kept and reused, never
//! handed back to the system and faulted in again.
//!
//! A frame's stages allocate and free blocks of tens to hundreds of MB (the folded positions,
//! the grid, the contact list, the incidence), each written once. glibc's `malloc` serves such
//! blocks with mappings of their own, unmapped when freed, so every new block arrives as fresh
//! pages that the kernel must fault in and zero one 4 kB page at a time: at 10^6 spheres about
//! 200 000 page faults a run, a fifth of all the CPU time of `granmod analyze` (a `perf`
//! profile, 2026-12-21). Taking every block from the one heap instead, and never trimming it,
//! lets each stage reuse the pages the last one freed.
//!
//! The peak grows little with it, because the blocks of one stage are freed before the next
//! stage's are made, and one arena (not one per thread) holds them all. Measured on
//! `large_pipeline` at 1 024 000 spheres, 2026-12-22, with this policy set through glibc's
//! environment (`MALLOC_MMAP_MAX_=0 MALLOC_ARENA_MAX=1 MALLOC_TRIM_THRESHOLD_=100000000000`
//! on a build of commit cef6a23's search and estimates that skipped its own `mallopt` call),
//! two runs each in turns: the whole run 0.92 s against 1.09-1.16 s with the policy before it (every block above 128 kB
//! mapped apart), peaks 299-300 against 292 B/particle; with an arena per thread the peak was
//! 380 B/particle. The earlier policy had fixed the mmap threshold at 128 kB because glibc's
//! moving threshold (each freed mapping raises it) left the contact search's per-block lists
//! resident beside the list, at a peak of 371 MB; those lists are 4 bytes a contact now, and
//! here the heap is used for everything from the start.

/// Serve every allocation from one heap (no mapping per block, one arena for all threads)
/// and never trim it, so freed pages are reused. A no-op on other platforms.
pub fn reuse_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: `mallopt` only sets tuning parameters of the allocator; it is called before
    // any thread is started, and a refused value leaves the default in place.
    unsafe {
        libc::mallopt(libc::M_MMAP_MAX, 0);
        libc::mallopt(libc::M_ARENA_MAX, 1);
        libc::mallopt(libc::M_TRIM_THRESHOLD, libc::c_int::MAX);
    }
}
