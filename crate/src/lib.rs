//! railopt — railway vehicle suspension and operating-speed optimisation under the
//! EN 14363 / UIC 518 acceptance limits ("virtual homologation").
//!
//! The crate implements the paper in `shared/paper/railway-virtual-homologation.txt`:
//! the study document, the track model (§2.2), wheel–rail contact (§2.3), the multibody
//! vehicle model (§2, eq. 1), the standards' post-processing (§3.1, Table 3), the
//! objective (eq. 7–18) and the GLODS optimiser (§5.2). Physics modules know nothing of
//! studies, JSON or JavaScript; `study` turns a document into plain model structs and only
//! `wasm` (wasm32) and the `railopt` binary know how the outside world calls in.
//!
//! Units are SI throughout (m, N, s, rad, kg); profiles given in mm are converted at input.

pub mod clock;
pub mod contact;
pub mod dynamics;
pub mod glods;
pub mod homologation;
pub mod integrate;
pub mod json_f64;
pub mod objective;
pub mod perf;
pub mod profile;
pub mod recording;
pub mod simulate;
pub mod stability;
pub mod studies;
pub mod study;
pub mod study_optimization;
pub mod track;
pub mod vehicle;

#[cfg(target_arch = "wasm32")]
pub mod wasm;
