//! Cooperative cancellation of long-running work (the Python binding's
//! Ctrl-C). Work that may be cancelled runs inside a [`Scope`];
//! [`cancel_running`] then flags every open scope's work as cancelled, and
//! every search polls the flag about every millisecond ([`CANCEL_EVERY`]
//! closed cells, through its [`super::Limiter`]) and ends with
//! [`crate::OffroadError::Cancelled`]. The flag stays up until the last open
//! scope closes, so a search that starts later inside a cancelled call (the
//! next flood of a Router, say) stops too; work after that runs normally.
//! Without an open scope `cancel_running` does nothing.
//!
//! ```
//! use offroad_core::search::cancel::{cancel_running, cancelled, Scope};
//! cancel_running(); // no scope open: nothing to cancel
//! assert!(!cancelled());
//! {
//!     let _call = Scope::enter();
//!     cancel_running();
//!     assert!(cancelled());
//! }
//! assert!(!cancelled());
//! ```

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Closed cells between two polls of the flag (about a millisecond of search).
pub const CANCEL_EVERY: u64 = 1 << 14;

static OPEN: AtomicUsize = AtomicUsize::new(0);
static CANCELLED: AtomicBool = AtomicBool::new(false);

/// Cancels the work of every open [`Scope`] (each search stops at its next poll).
pub fn cancel_running() {
    if OPEN.load(Ordering::SeqCst) > 0 {
        CANCELLED.store(true, Ordering::SeqCst);
    }
}

/// True while the work of the open scopes is cancelled.
#[inline]
#[must_use]
pub fn cancelled() -> bool {
    CANCELLED.load(Ordering::Relaxed)
}

/// A poll between the stages of long work that is not a search (a terrain
/// build): `Err(Cancelled)` while the open scopes' work is cancelled.
///
/// # Errors
/// [`crate::OffroadError::Cancelled`] when cancelled.
#[inline]
pub fn check() -> crate::Result<()> {
    if cancelled() {
        Err(crate::OffroadError::Cancelled)
    } else {
        Ok(())
    }
}

/// A piece of work that [`cancel_running`] may cancel, open until dropped.
#[derive(Debug)]
pub struct Scope(());

impl Scope {
    /// Opens a scope.
    #[must_use]
    pub fn enter() -> Self {
        OPEN.fetch_add(1, Ordering::SeqCst);
        Self(())
    }
}

impl Drop for Scope {
    fn drop(&mut self) {
        if OPEN.fetch_sub(1, Ordering::SeqCst) == 1 {
            CANCELLED.store(false, Ordering::SeqCst);
        }
    }
}
