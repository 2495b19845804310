//! Track sections for the statistics (EN 14363 simplified method as applied in the paper,
//! §4.1–4.2, Figure 3, Figure 13): each contiguous run of tangent or of curve samples is one
//! section of its zone; the statistics of Table 3 are taken per section and combined per zone.
//!
//! By default the first run of the recording, when it is tangent, is the settling tangent
//! (paper §4.1: "the vehicle dynamic response, while in this segment, is not used for any
//! purpose") and is excluded, and transitions belong to no section. With
//! `transitions_in_curve_sections` a transition is counted with the curve it leads into or
//! out of: a run transition–curve–transition becomes one curve section (a transition between
//! two tangents with no curve stays excluded).

use crate::track::Zone;
use std::ops::Range;

/// A contiguous run of samples of one zone.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Section {
    pub zone: Zone,
    /// Sample indices [start, end).
    pub start: usize,
    pub end: usize,
}

impl Section {
    pub fn range(&self) -> Range<usize> {
        self.start..self.end
    }

    pub fn len(&self) -> usize {
        self.end - self.start
    }

    pub fn is_empty(&self) -> bool {
        self.end == self.start
    }
}

/// Runs of equal zone labels, in order.
fn runs(zones: &[Zone]) -> Vec<Section> {
    let mut sections = Vec::new();
    let mut start = 0;
    for k in 1..=zones.len() {
        if k == zones.len() || zones[k] != zones[start] {
            sections.push(Section {
                zone: zones[start],
                start,
                end: k,
            });
            start = k;
        }
    }
    sections
}

/// Splits a zone column into tangent and curve sections.
pub fn split_sections(
    zones: &[Zone],
    exclude_first_tangent: bool,
    transitions_in_curve_sections: bool,
) -> Vec<Section> {
    let mut all = runs(zones);
    if transitions_in_curve_sections {
        // Relabel transitions adjacent to a curve, then merge equal neighbours again.
        let mut relabelled: Vec<Zone> = zones.to_vec();
        for (index, run) in all.iter().enumerate() {
            if run.zone != Zone::Transition {
                continue;
            }
            let before = index
                .checked_sub(1)
                .and_then(|i| all.get(i))
                .map(|r| r.zone);
            let after = all.get(index + 1).map(|r| r.zone);
            if before == Some(Zone::Curve) || after == Some(Zone::Curve) {
                for zone in &mut relabelled[run.range()] {
                    *zone = Zone::Curve;
                }
            }
        }
        all = runs(&relabelled);
    }
    let mut sections: Vec<Section> = all
        .into_iter()
        .filter(|run| run.zone != Zone::Transition)
        .collect();
    if exclude_first_tangent
        && sections
            .first()
            .is_some_and(|s| s.zone == Zone::Tangent && s.start == 0)
    {
        sections.remove(0);
    }
    sections
}

#[cfg(test)]
mod tests {
    use super::*;
    use Zone::{Curve as C, Tangent as T, Transition as X};

    // Paper Figure 3 / Figure 13: tangent, transition, curve, transition, tangent, repeated;
    // the settling tangent out, every other tangent and curve run one section.
    #[test]
    fn repeated_t1_sections() {
        let zones = [T, T, X, C, C, X, T, T, X, C, X, T];
        let sections = split_sections(&zones, true, false);
        let expected = vec![
            Section {
                zone: C,
                start: 3,
                end: 5,
            },
            Section {
                zone: T,
                start: 6,
                end: 8,
            },
            Section {
                zone: C,
                start: 9,
                end: 10,
            },
            Section {
                zone: T,
                start: 11,
                end: 12,
            },
        ];
        assert_eq!(sections, expected);
        let with_settling = split_sections(&zones, false, false);
        assert_eq!(
            with_settling.first(),
            Some(&Section {
                zone: T,
                start: 0,
                end: 2
            })
        );
        assert_eq!(with_settling.len(), 5);
    }

    #[test]
    fn transitions_joined_to_curves() {
        let zones = [T, T, X, C, C, X, T, X, X, T];
        let sections = split_sections(&zones, true, true);
        // 2..6 is one curve section; the transition 7..9 between two tangents stays out.
        assert_eq!(
            sections,
            vec![
                Section {
                    zone: C,
                    start: 2,
                    end: 6
                },
                Section {
                    zone: T,
                    start: 6,
                    end: 7
                },
                Section {
                    zone: T,
                    start: 9,
                    end: 10
                }
            ]
        );
    }

    #[test]
    fn a_recording_starting_in_a_curve_keeps_its_first_run() {
        let zones = [C, C, X, T];
        assert_eq!(
            split_sections(&zones, true, false),
            vec![
                Section {
                    zone: C,
                    start: 0,
                    end: 2
                },
                Section {
                    zone: T,
                    start: 3,
                    end: 4
                }
            ]
        );
        assert!(split_sections(&[], true, false).is_empty());
    }
}
