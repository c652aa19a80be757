//! The heap the process holds, counted by an allocator the binary installs, so that a long
//! evaluation can stop at a memory bound with an error instead of growing until the system
//! kills it.
//!
//! A library used without [`CountingAlloc`] as its global allocator knows nothing of its heap:
//! [`heap_bytes`] is then `None`, and every bound on it holds.
//!
//! ```
//! // In a binary: `#[global_allocator] static A: mimesis_core::memory::CountingAlloc =
//! // mimesis_core::memory::CountingAlloc;`. Here (a doctest) it is not installed:
//! assert_eq!(mimesis_core::memory::heap_bytes(), None);
//! assert!(!mimesis_core::memory::over(1));
//! ```

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Bytes allocated and not yet freed through [`CountingAlloc`].
static LIVE: AtomicUsize = AtomicUsize::new(0);
/// Whether any allocation went through [`CountingAlloc`] (it is the global allocator).
static COUNTING: AtomicBool = AtomicBool::new(false);

/// Counts a new block (when there is one) and returns it.
#[inline]
fn counted(p: *mut u8, layout: Layout) -> *mut u8 {
    if !p.is_null() {
        LIVE.fetch_add(layout.size(), Ordering::Relaxed);
        if !COUNTING.load(Ordering::Relaxed) {
            COUNTING.store(true, Ordering::Relaxed);
        }
    }
    p
}

/// The system allocator, counting the bytes it holds for the process (one relaxed atomic
/// add per allocation and per free).
pub struct CountingAlloc;

// SAFETY: every call is forwarded to `System` with the same arguments; the counter is
// bookkeeping only.
unsafe impl GlobalAlloc for CountingAlloc {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded as is.
        counted(unsafe { System.alloc(layout) }, layout)
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded as is.
        counted(unsafe { System.alloc_zeroed(layout) }, layout)
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded as is.
        unsafe { System.dealloc(ptr, layout) };
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: forwarded as is.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            if new_size >= layout.size() {
                LIVE.fetch_add(new_size - layout.size(), Ordering::Relaxed);
            } else {
                LIVE.fetch_sub(layout.size() - new_size, Ordering::Relaxed);
            }
        }
        p
    }
}

/// The heap the process holds now, in bytes; `None` when [`CountingAlloc`] is not the
/// global allocator.
pub fn heap_bytes() -> Option<usize> {
    COUNTING.load(Ordering::Relaxed).then(|| LIVE.load(Ordering::Relaxed))
}

/// Whether the process holds more than `limit` bytes of heap (never, when it is not counted).
pub fn over(limit: usize) -> bool {
    heap_bytes().is_some_and(|b| b > limit)
}

/// The default bound on the heap of one evaluation, in bytes (384 MiB). An evaluation can
/// overshoot its bound by what is in flight when it is passed (crepe's batch of bindings and
/// the growth of its tables: about 3× on a cross product, docs/internals.md); from this bound
/// a command stays below 2 GB.
pub const DEFAULT_MAX_MEMORY: usize = 384 << 20;

/// The bound on the heap of a batch evaluation (`mimesis run`), in bytes, when none is
/// given: half the machine's memory ([`physical_memory`]), or
/// [`BATCH_MAX_MEMORY_FALLBACK`] where that cannot be read. Half, because an evaluation can
/// overshoot its bound by one table's growth (a doubling) before the bound is seen.
pub fn batch_max_memory() -> usize {
    physical_memory().map_or(BATCH_MAX_MEMORY_FALLBACK, |b| b / 2)
}

/// [`batch_max_memory`] where the machine's memory cannot be read: 4 GiB.
pub const BATCH_MAX_MEMORY_FALLBACK: usize = 4 << 30;

/// The machine's memory in bytes (`MemTotal` of `/proc/meminfo`), if it can be read (Linux).
pub fn physical_memory() -> Option<usize> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    parse_mem_total(&text)
}

/// `MemTotal` of a `/proc/meminfo` text, in bytes (the file gives kB).
fn parse_mem_total(text: &str) -> Option<usize> {
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kb: usize = line["MemTotal:".len()..].trim().strip_suffix("kB")?.trim().parse().ok()?;
    kb.checked_mul(1024)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mem_total_is_read_in_bytes_and_nonsense_is_none() {
        let text = "MemTotal:       24684160 kB\nMemFree:         7362644 kB\n";
        assert_eq!(parse_mem_total(text), Some(24_684_160 * 1024));
        assert_eq!(parse_mem_total("MemFree: 1 kB\n"), None);
        assert_eq!(parse_mem_total("MemTotal: lots kB\n"), None);
        assert_eq!(parse_mem_total("MemTotal: 12\n"), None);
        // Half the machine's memory, or the fallback: either way well past the tight bound.
        assert!(batch_max_memory() > DEFAULT_MAX_MEMORY);
    }
}
