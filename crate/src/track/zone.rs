//! The zone label of a point of the track (paper §4.1, Figure 3): homologation statistics
//! (EN 14363 simplified method, paper Table 3 and Table 5) are taken separately on tangent
//! track (j = 1) and on curves (j = 2); transitions belong to neither.

use serde::{Deserialize, Serialize};

/// Kind of track at a given distance. Serialised in lower case (`"tangent"`, `"transition"`,
/// `"curve"`), which is also the spelling used in channel CSV files.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Zone {
    Tangent,
    Transition,
    Curve,
}

impl Zone {
    /// Lower-case name, as written in channel files.
    pub fn as_str(self) -> &'static str {
        match self {
            Zone::Tangent => "tangent",
            Zone::Transition => "transition",
            Zone::Curve => "curve",
        }
    }

    /// Parses the lower-case name; `None` for anything else.
    pub fn parse(text: &str) -> Option<Zone> {
        match text.trim() {
            "tangent" => Some(Zone::Tangent),
            "transition" => Some(Zone::Transition),
            "curve" => Some(Zone::Curve),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Zone;

    #[test]
    fn zone_names_round_trip() {
        for zone in [Zone::Tangent, Zone::Transition, Zone::Curve] {
            assert_eq!(Zone::parse(zone.as_str()), Some(zone));
        }
        assert_eq!(Zone::parse("bridge"), None);
    }
}
