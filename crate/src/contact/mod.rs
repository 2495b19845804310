//! Wheel–rail contact (paper §2.3): placeholder during development.
pub mod hertz;
pub mod kalker;
pub mod polach;
