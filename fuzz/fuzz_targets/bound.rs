//! The allocation bound every target runs under, whatever the sanitizer: an allocation (or
//! reallocation) over [`MAX_ALLOCATION_BYTES`] aborts, which libFuzzer reports as a crash
//! and keeps the input. libFuzzer's own `-malloc_limit_mb` relies on a sanitizer's malloc
//! hooks, so a `--sanitizer none` build (twice as fast on the text readers) would have no
//! bound without this.
use std::alloc::{GlobalAlloc, Layout, System};
use std::io::Write;

/// 512 MiB: the readers reserve at most what the input's bytes can hold, and a file over
/// 256 MiB is refused before it is read, so no input should come near this.
pub const MAX_ALLOCATION_BYTES: usize = 512 << 20;

pub struct Bounded;

fn check(size: usize) {
    if size > MAX_ALLOCATION_BYTES {
        // No formatting here: it could allocate inside the allocator.
        let _ = std::io::stderr().write_all(b"fuzz: allocation over 512 MiB\n");
        std::process::abort();
    }
}

// SAFETY: every call is passed on to the system allocator unchanged, after the size check.
unsafe impl GlobalAlloc for Bounded {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        check(layout.size());
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        check(layout.size());
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        check(new_size);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: Bounded = Bounded;
