//! Track model (paper §2.2, Figure 3, Figure 4, Figure 5).

mod zone;
pub use zone::Zone;
