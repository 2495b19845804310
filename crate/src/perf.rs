//! Cheap counters and timers of the right-hand side for `railopt bench --profile`.
//!
//! Natively, [`time`] returns a guard that adds the elapsed wall time of its scope to a
//! [`Section`] when profiling is [`enable`]d (one relaxed atomic load and a branch when it is
//! not), and [`count`] adds to a counter. On wasm32 both are no-ops of zero size
//! (`std::time::Instant` panics there), so the wasm build and its bits are untouched. Nothing
//! here feeds back into the computation: a profiled run takes the same steps as any other.
//!
//! The sections nest (the contact evaluation contains the search, the patch walk and the contact
//! points, which contain Hertz and Polach); [`snapshot`] gives the raw sums, and the bench
//! command subtracts the children and the timer's own cost ([`timer_overhead_ns`]).

/// A timed part of the right-hand side.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(usize)]
pub enum Section {
    /// One whole right-hand side (multibody + wheel–rail).
    Rhs = 0,
    /// The wheel–rail loads of all wheelsets (track following + contact + drive).
    WheelRail,
    /// Track following: projection onto the centreline, the track frame, relative motion and
    /// the irregularities at s.
    Track,
    /// One wheelset's contact evaluation (both wheels).
    Contact,
    /// The gap-minimum search of one wheel (local searches, or the global one when stale).
    Search,
    /// The global (sampled) search part of [`Section::Search`] when it runs.
    GlobalSearch,
    /// The contact-patch walk (patch average) and the centre's silhouette point.
    Patch,
    /// One contact point: geometry, creepages, Hertz, Polach, force assembly.
    ContactPoint,
    /// Hertz: tabulated ellipse shape, normal force with damping, semi-axes, Kalker's
    /// coefficients.
    Hertz,
    /// Polach's creep forces and spin moment.
    Polach,
}

/// Number of [`Section`]s.
pub const SECTIONS: usize = 10;

/// Names of the sections, indexed by `Section as usize`.
pub const SECTION_NAMES: [&str; SECTIONS] = [
    "rhs",
    "wheel_rail",
    "track",
    "contact",
    "search",
    "global_search",
    "patch",
    "contact_point",
    "hertz",
    "polach",
];

/// Sums of one profiled run: per section the nanoseconds and the number of timed scopes.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Snapshot {
    pub nanos: [u64; SECTIONS],
    pub counts: [u64; SECTIONS],
}

#[cfg(not(target_arch = "wasm32"))]
mod imp {
    use super::{Section, Snapshot, SECTIONS};
    use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
    use std::time::Instant;

    static ENABLED: AtomicBool = AtomicBool::new(false);
    #[allow(clippy::declare_interior_mutable_const)]
    const ZERO: AtomicU64 = AtomicU64::new(0);
    static NANOS: [AtomicU64; SECTIONS] = [ZERO; SECTIONS];
    static COUNTS: [AtomicU64; SECTIONS] = [ZERO; SECTIONS];

    /// Adds the scope's wall time to its section on drop.
    pub struct Timer(Option<(Section, Instant)>);

    impl Drop for Timer {
        #[inline]
        fn drop(&mut self) {
            if let Some((section, start)) = self.0.take() {
                let nanos = start.elapsed().as_nanos() as u64;
                NANOS[section as usize].fetch_add(nanos, Ordering::Relaxed);
                COUNTS[section as usize].fetch_add(1, Ordering::Relaxed);
            }
        }
    }

    #[inline]
    pub fn time(section: Section) -> Timer {
        if ENABLED.load(Ordering::Relaxed) {
            Timer(Some((section, Instant::now())))
        } else {
            Timer(None)
        }
    }

    /// Counts one occurrence of `section` without timing it.
    #[inline]
    pub fn count(section: Section) {
        if ENABLED.load(Ordering::Relaxed) {
            COUNTS[section as usize].fetch_add(1, Ordering::Relaxed);
        }
    }

    pub fn enable(on: bool) {
        ENABLED.store(on, Ordering::Relaxed);
    }

    pub fn is_enabled() -> bool {
        ENABLED.load(Ordering::Relaxed)
    }

    pub fn reset() {
        for k in 0..SECTIONS {
            NANOS[k].store(0, Ordering::Relaxed);
            COUNTS[k].store(0, Ordering::Relaxed);
        }
    }

    pub fn snapshot() -> Snapshot {
        let mut snapshot = Snapshot::default();
        for k in 0..SECTIONS {
            snapshot.nanos[k] = NANOS[k].load(Ordering::Relaxed);
            snapshot.counts[k] = COUNTS[k].load(Ordering::Relaxed);
        }
        snapshot
    }

    /// Cost of one timed scope (two `Instant::now` and the atomic adds), ns, measured.
    pub fn timer_overhead_ns() -> f64 {
        let was = is_enabled();
        let before = snapshot();
        enable(true);
        let n = 200_000u32;
        let start = Instant::now();
        for _ in 0..n {
            let _t = time(Section::Polach);
        }
        let total = start.elapsed().as_nanos() as f64;
        enable(was);
        // undo the calibration's own additions
        NANOS[Section::Polach as usize]
            .store(before.nanos[Section::Polach as usize], Ordering::Relaxed);
        COUNTS[Section::Polach as usize]
            .store(before.counts[Section::Polach as usize], Ordering::Relaxed);
        total / f64::from(n)
    }
}

#[cfg(target_arch = "wasm32")]
mod imp {
    use super::{Section, Snapshot};

    /// No timing on wasm32 (zero size, no drop).
    pub struct Timer;

    #[inline(always)]
    pub fn time(_section: Section) -> Timer {
        Timer
    }

    #[inline(always)]
    pub fn count(_section: Section) {}

    pub fn enable(_on: bool) {}

    pub fn is_enabled() -> bool {
        false
    }

    pub fn reset() {}

    pub fn snapshot() -> Snapshot {
        Snapshot::default()
    }

    pub fn timer_overhead_ns() -> f64 {
        0.0
    }
}

pub use imp::{count, enable, is_enabled, reset, snapshot, time, timer_overhead_ns, Timer};
