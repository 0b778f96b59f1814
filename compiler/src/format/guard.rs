//! The mcap crate (0.26) panics on some corrupt files (a record inside a chunk that claims
//! more bytes than the chunk holds indexes past its buffer). A reader must not: [`catching`]
//! turns such a panic into an error, and keeps the panic's message off the terminal (the
//! process-wide panic hook is wrapped once, silenced only on the thread and for the time of the
//! guarded call).

use std::cell::Cell;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Once;

thread_local! {
    static QUIET: Cell<bool> = const { Cell::new(false) };
}
static HOOK: Once = Once::new();

/// Runs `f`; a panic inside it comes back as its message.
pub(crate) fn catching<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !QUIET.with(Cell::get) {
                previous(info);
            }
        }));
    });
    let was = QUIET.with(|q| q.replace(true));
    let r = catch_unwind(AssertUnwindSafe(f));
    QUIET.with(|q| q.set(was));
    r.map_err(|p| {
        let what = p
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| p.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown".into());
        format!("the MCAP reader failed on it: {what}")
    })
}
