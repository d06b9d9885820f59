//! Memory, panics and time: the bounded allocator, the panic hook and the watchdog.

use super::*;

// ---------------------------------------------------------------------------------------------
// Memory, panics and time

/// The system allocator, refusing what would take the live heap above [`MEMORY_LIMIT`]: the
/// refused allocation aborts the child ("memory allocation of N bytes failed"), a fallible
/// one (`try_reserve`) gets its error.
pub(crate) struct Bounded;

pub(crate) static LIVE: AtomicUsize = AtomicUsize::new(0);
pub(crate) static PEAK: AtomicUsize = AtomicUsize::new(0);

#[global_allocator]
pub(crate) static ALLOCATOR: Bounded = Bounded;

pub(crate) fn reserve(bytes: usize) -> bool {
    let live = LIVE
        .fetch_add(bytes, Ordering::Relaxed)
        .saturating_add(bytes);
    if live > MEMORY_LIMIT {
        LIVE.fetch_sub(bytes, Ordering::Relaxed);
        return false;
    }
    PEAK.fetch_max(live, Ordering::Relaxed);
    true
}

// SAFETY: every call is forwarded to the system allocator with the caller's own arguments;
// only the byte count is kept on the side.
unsafe impl GlobalAlloc for Bounded {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if !reserve(layout.size()) {
            return std::ptr::null_mut();
        }
        // SAFETY: the caller's layout, as GlobalAlloc::alloc requires.
        let p = unsafe { System.alloc(layout) };
        if p.is_null() {
            LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        if !reserve(layout.size()) {
            return std::ptr::null_mut();
        }
        // SAFETY: as for alloc.
        let p = unsafe { System.alloc_zeroed(layout) };
        if p.is_null() {
            LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: ptr came from this allocator with this layout.
        unsafe { System.dealloc(ptr, layout) };
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let old = layout.size();
        if new_size > old && !reserve(new_size - old) {
            return std::ptr::null_mut();
        }
        // SAFETY: ptr came from this allocator with this layout; new_size is the caller's.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if p.is_null() {
            if new_size > old {
                LIVE.fetch_sub(new_size - old, Ordering::Relaxed);
            }
        } else if new_size < old {
            LIVE.fetch_sub(old - new_size, Ordering::Relaxed);
        }
        p
    }
}

/// The first panic since the last case, with where it was raised.
pub(crate) static PANIC: Mutex<Option<String>> = Mutex::new(None);

pub(crate) fn record_panics() {
    std::panic::set_hook(Box::new(|info| {
        let message = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_default();
        let place = info
            .location()
            .map_or(String::new(), |l| format!(" at {l}"));
        let mut slot = PANIC.lock().unwrap_or_else(|e| e.into_inner());
        slot.get_or_insert(format!("panic{place}: {message}"));
    }));
}

/// When the running case began (ms since the watchdog started), 0 when none is running.
pub(crate) static STARTED_MS: AtomicU64 = AtomicU64::new(0);

/// Ends the process, saving the input, when one case runs over `limit`.
pub(crate) fn watchdog(limit: Duration, input: PathBuf, saved: PathBuf, clock: Instant) {
    std::thread::spawn(move || {
        loop {
            std::thread::sleep(Duration::from_millis(50));
            let started = STARTED_MS.load(Ordering::Relaxed);
            let now = clock.elapsed().as_millis() as u64;
            if started != 0 && now.saturating_sub(started) > limit.as_millis() as u64 {
                let _ = std::fs::copy(&input, &saved);
                eprintln!(
                    "HANG: a case ran over {} s; its input is saved at {}",
                    limit.as_secs(),
                    saved.display()
                );
                std::process::exit(3);
            }
        }
    });
}
