//! The wall clock of the run budgets: seconds since an arbitrary origin, from
//! `std::time::Instant` natively and from JavaScript's `Date.now()` on wasm32, where `Instant`
//! panics. Only budgets read it, so no result depends on it unless a budget fires: a run that
//! stays within its budget takes the same steps and records the same bits everywhere.

/// Seconds since an arbitrary, fixed origin (monotonic natively).
#[cfg(not(target_arch = "wasm32"))]
pub fn now_seconds() -> f64 {
    use std::sync::OnceLock;
    use std::time::Instant;
    static ORIGIN: OnceLock<Instant> = OnceLock::new();
    ORIGIN.get_or_init(Instant::now).elapsed().as_secs_f64()
}

/// Seconds since the Unix epoch (JavaScript's clock, millisecond resolution).
#[cfg(target_arch = "wasm32")]
pub fn now_seconds() -> f64 {
    js_sys::Date::now() * 1e-3
}

/// A wall-clock budget started at its creation.
#[derive(Debug, Clone, Copy)]
pub struct WallBudget {
    start: f64,
    limit_s: f64,
}

impl WallBudget {
    /// Starts a budget of `limit_s` seconds (+∞: none; NaN counts as none).
    pub fn start(limit_s: f64) -> WallBudget {
        WallBudget {
            start: now_seconds(),
            limit_s,
        }
    }

    pub fn limit_s(&self) -> f64 {
        self.limit_s
    }

    /// The seconds spent when they exceed the budget.
    pub fn exceeded(&self) -> Option<f64> {
        let spent = now_seconds() - self.start;
        (spent > self.limit_s || (self.limit_s <= 0.0)).then_some(spent)
    }
}
