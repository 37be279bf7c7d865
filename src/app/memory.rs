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
//!
//! Large blocks are also asked to be backed by transparent huge pages (`HugePageHeap`, the
//! binary's global allocator): the kernel then faults a block in 2 MB at a time instead of
//! 4 kB, and tears it down as fast at exit. The 10^6-sphere run still faulted in its 280 MB a
//! page at a time before (the heap grows as the stages' blocks first appear), and its exit
//! alone took 22-41 ms to hand those pages back. Where the system's transparent huge pages
//! are `never`, the advice is ignored and nothing changes.

use std::alloc::{GlobalAlloc, Layout, System};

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

/// Blocks at least this large are advised onto huge pages: below it a block spans at most one
/// aligned 2 MB page of its own, and the system call would cost more than the faults it saves.
const HUGE_BLOCK: usize = 4 << 20;

/// The system allocator, with every block of `HUGE_BLOCK` or more advised onto transparent
/// huge pages before it is first touched (`madvise(MADV_HUGEPAGE)`). Only the binary installs
/// it (`#[global_allocator]` in `main.rs`): a library leaves the allocator to its host, such as
/// the Python interpreter.
pub struct HugePageHeap;

// SAFETY: every call is forwarded to `System` with the caller's layout; the advice only sets a
// flag on pages the returned block owns, and a refused advice changes nothing.
unsafe impl GlobalAlloc for HugePageHeap {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller's contract for `alloc` is `System`'s.
        let block = unsafe { System.alloc(layout) };
        advise_huge(block, layout.size());
        block
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // `calloc` leaves the fresh top of the heap untouched (it is zero already), so the
        // advice still comes before those pages' first fault.
        // SAFETY: as for `alloc`.
        let block = unsafe { System.alloc_zeroed(layout) };
        advise_huge(block, layout.size());
        block
    }

    unsafe fn dealloc(&self, block: *mut u8, layout: Layout) {
        // SAFETY: `block` came from `System` with this layout.
        unsafe { System.dealloc(block, layout) }
    }

    unsafe fn realloc(&self, block: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if new_size < HUGE_BLOCK || new_size <= layout.size() {
            // SAFETY: the caller's contract for `realloc` is `System`'s.
            return unsafe { System.realloc(block, layout, new_size) };
        }
        // A vector grown past the threshold would otherwise be copied into pages faulted 4 kB at a time by the
        // copy itself, before any advice could reach them.
        // SAFETY: `new_size` is non-zero and, rounded to the alignment, fits `isize` (the
        // caller's contract), so this layout is valid.
        let grown = unsafe { Layout::from_size_align_unchecked(new_size, layout.align()) };
        // SAFETY: as for `alloc`.
        let moved = unsafe { self.alloc(grown) };
        if !moved.is_null() {
            // SAFETY: both blocks are live, distinct, and at least this long.
            unsafe {
                std::ptr::copy_nonoverlapping(block, moved, layout.size().min(new_size));
                System.dealloc(block, layout);
            }
        }
        moved
    }
}

/// Advise the whole 4 kB pages inside a large block onto huge pages (the kernel uses them
/// for the aligned 2 MB ranges among those).
fn advise_huge(block: *mut u8, size: usize) {
    #[cfg(target_os = "linux")]
    if !block.is_null() && size >= HUGE_BLOCK {
        const PAGE: usize = 4096;
        let start = (block as usize).next_multiple_of(PAGE);
        let end = (block as usize + size) / PAGE * PAGE;
        // SAFETY: the range lies inside a block this allocator just handed out; the advice
        // changes how its pages are backed, never their contents.
        unsafe {
            libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_HUGEPAGE);
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = (block, size);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Whether the kernel says the mapping that holds `addr` may take huge pages (its
    /// `THPeligible` line in `/proc/self/smaps`); `None` where that file cannot tell.
    #[cfg(target_os = "linux")]
    fn huge_eligible(addr: usize) -> Option<bool> {
        let smaps = std::fs::read_to_string("/proc/self/smaps").ok()?;
        let mut inside = false;
        for line in smaps.lines() {
            // A mapping's first line starts with its address range, `from-to` in hex.
            let hex = |x: &str| usize::from_str_radix(x, 16).ok();
            let range = line
                .split_whitespace()
                .next()
                .and_then(|r| r.split_once('-'))
                .and_then(|(from, to)| Some(hex(from)?..hex(to)?));
            if let Some(range) = range {
                inside = range.contains(&addr);
                continue;
            }
            if inside && let Some(v) = line.strip_prefix("THPeligible:") {
                return Some(v.trim() == "1");
            }
        }
        None
    }

    #[test]
    fn large_blocks_keep_their_contents_and_alignment() {
        let heap = HugePageHeap;
        for align in [8, 64, 4096] {
            let small = Layout::from_size_align(HUGE_BLOCK / 2, align).unwrap();
            // SAFETY: non-zero sizes, valid layouts; every block is freed with its layout.
            unsafe {
                let a = heap.alloc(small);
                assert!(!a.is_null() && (a as usize).is_multiple_of(align));
                for i in 0..small.size() {
                    *a.add(i) = (i % 251) as u8;
                }
                // Past the threshold the block moves and is advised; its bytes go with it.
                let b = heap.realloc(a, small, 3 * HUGE_BLOCK);
                assert!(!b.is_null() && (b as usize).is_multiple_of(align));
                assert!((0..small.size()).all(|i| *b.add(i) == (i % 251) as u8));
                let grown = Layout::from_size_align(3 * HUGE_BLOCK, align).unwrap();
                // Shrinking stays with the system's realloc and keeps the prefix too.
                let c = heap.realloc(b, grown, 2 * HUGE_BLOCK);
                assert!((0..small.size()).all(|i| *c.add(i) == (i % 251) as u8));
                heap.dealloc(c, Layout::from_size_align(2 * HUGE_BLOCK, align).unwrap());
                let z = heap.alloc_zeroed(grown);
                assert!((0..grown.size()).all(|i| *z.add(i) == 0));
                heap.dealloc(z, grown);
            }
        }
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn large_blocks_are_advised_onto_huge_pages() {
        let mode = std::fs::read_to_string("/sys/kernel/mm/transparent_hugepage/enabled");
        if !mode.is_ok_and(|m| m.contains("[madvise]")) {
            return; // `always` takes every block anyway, `never` none: nothing to tell apart.
        }
        // In this test process the system maps a block this large apart, without the advice.
        let heap = HugePageHeap;
        let layout = Layout::from_size_align(4 * HUGE_BLOCK, 8).unwrap();
        // SAFETY: a valid non-zero layout, freed with it.
        unsafe {
            let block = heap.alloc(layout);
            assert!(!block.is_null());
            let middle = block as usize + layout.size() / 2;
            assert_eq!(huge_eligible(middle), Some(true));
            heap.dealloc(block, layout);
        }
    }
}
