//! The allocator policy of the `granmod` process: freed memory goes back to the system.
//!
//! glibc's `malloc` serves requests above a threshold with their own mappings, which `free`
//! unmaps; but each such block freed raises the threshold to its size (up to 32 MB), so
//! after a frame's first large temporaries (folded positions, sort keys: several MB each)
//! every later block of a few MB comes from the heap, where freeing it keeps its pages. At
//! 10^6 spheres the contact search's per-block lists (142 MB in all, freed as they are
//! gathered into one list) then stay resident beside that list: the peak of a run was 371
//! MB, and 301 MB with the threshold fixed at its default of 128 kB (`large_pipeline`,
//! 1 024 000 spheres, measured with `MALLOC_MMAP_THRESHOLD_=131072`). Fixing the threshold
//! is what [`return_freed_memory`] does.

/// Fix glibc's mmap threshold at 128 kB (its initial value), so that large blocks are
/// always mapped apart and unmapped when freed. A no-op on other platforms.
pub fn return_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: `mallopt` only sets a tuning parameter of the allocator; it is called before
    // any thread is started, and an unknown or refused value leaves the defaults in place.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 128 * 1024);
    }
}
