//! Property tests of the study document: for generated studies (the paper's study with random
//! bodies, elements, sections, irregularities, design variables and numbers, valid or not)
//! validation never panics and reports the same errors from text as from the structure, and
//! serialise → parse round-trips exactly; random and damaged text always gives errors, never a
//! panic.
#![cfg(not(target_arch = "wasm32"))]

use proptest::prelude::*;
use railopt::study::*;

fn number() -> impl Strategy<Value = f64> {
    prop_oneof![
        prop::num::f64::POSITIVE
            | prop::num::f64::NEGATIVE
            | prop::num::f64::ZERO
            | prop::num::f64::SUBNORMAL,
        -10.0..10.0f64,
        0.0..2.0e6f64,
    ]
}

fn name() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("carbody".to_string()),
        Just("front_bogie".to_string()),
        Just("w1".to_string()),
        Just(String::new()),
        "[a-z_]{1,8}",
        "\\PC{0,6}",
    ]
}

fn point() -> impl Strategy<Value = [f64; 3]> {
    [number(), number(), number()]
}

fn body() -> impl Strategy<Value = Body> {
    (
        name(),
        prop_oneof![
            Just(BodyRole::Carbody),
            Just(BodyRole::BogieFrame),
            Just(BodyRole::Wheelset)
        ],
        prop::option::of(name()),
        number(),
        point(),
        point(),
    )
        .prop_map(|(name, role, bogie, mass, inertia, centre_of_mass)| Body {
            name,
            role,
            bogie,
            mass,
            inertia,
            centre_of_mass,
        })
}

fn group() -> impl Strategy<Value = SuspensionGroup> {
    prop::sample::select(SuspensionGroup::ALL.to_vec())
}

fn spring_damper() -> impl Strategy<Value = SpringDamper> {
    (
        name(),
        group(),
        name(),
        name(),
        number(),
        number(),
        number(),
        point(),
        point(),
    )
        .prop_map(
            |(name, group, body_i, body_j, k, c, free_length, point_i, point_j)| SpringDamper {
                name,
                group,
                body_i,
                body_j,
                k,
                c,
                free_length,
                point_i,
                point_j,
            },
        )
}

fn section() -> impl Strategy<Value = TrackSection> {
    prop_oneof![
        number().prop_map(|length| TrackSection::Tangent { length }),
        (number(), -0.01..0.01f64, -0.2..0.2f64).prop_map(|(length, end_curvature, end_cant)| {
            TrackSection::Transition {
                length,
                end_curvature,
                end_cant,
            }
        }),
        (number(), number(), -0.2..0.2f64, any::<bool>()).prop_map(
            |(radius, length, cant, left)| {
                TrackSection::Curve {
                    radius,
                    length,
                    cant,
                    direction: if left {
                        CurveDirection::Left
                    } else {
                        CurveDirection::Right
                    },
                }
            }
        ),
    ]
}

fn irregularities() -> impl Strategy<Value = Irregularities> {
    let spectrum = prop::sample::select(vec![
        Spectrum::ErriB176Low,
        Spectrum::ErriB176High,
        Spectrum::Fra1,
        Spectrum::Fra2,
        Spectrum::Fra3,
        Spectrum::Fra4,
        Spectrum::Fra5,
        Spectrum::Fra6,
    ]);
    prop_oneof![
        Just(Irregularities::None),
        (name(), number())
            .prop_map(|(file, blend_length)| Irregularities::Measured { file, blend_length }),
        (
            prop::collection::vec(number(), 0..5),
            prop::collection::vec(number(), 0..5),
            number()
        )
            .prop_map(|(s, v, blend_length)| {
                Irregularities::Samples {
                    s,
                    left_lateral_mm: v.clone(),
                    left_vertical_mm: v.clone(),
                    right_lateral_mm: v.clone(),
                    right_vertical_mm: v,
                    blend_length,
                }
            }),
        (spectrum, any::<u64>(), number(), number(), number()).prop_map(
            |(spectrum, seed, wavelength_min, wavelength_max, blend_length)| {
                Irregularities::Synthetic {
                    spectrum,
                    seed,
                    wavelength_min,
                    wavelength_max,
                    blend_length,
                }
            }
        ),
    ]
}

fn design_variable() -> impl Strategy<Value = DesignVariable> {
    (
        any::<bool>(),
        prop::option::of(group()),
        prop::option::of(prop_oneof![
            Just(SuspensionProperty::K),
            Just(SuspensionProperty::C)
        ]),
        prop::option::of(number()),
        prop::option::of(number()),
        prop::option::of(number()),
    )
        .prop_map(|(nca, group, property, lower, upper, chi)| DesignVariable {
            kind: if nca {
                DesignVariableKind::Nca
            } else {
                DesignVariableKind::Suspension
            },
            group,
            property,
            lower,
            upper,
            chi,
        })
}

prop_compose! {
    fn study()(
        bodies in prop::option::of(prop::collection::vec(body(), 0..4)),
        extra_elements in prop::collection::vec(spring_damper(), 0..3),
        sections in prop::option::of(prop::collection::vec(section(), 0..6)),
        repeats in 0..20u32,
        irregularities in irregularities(),
        variables in prop::option::of(prop::collection::vec(design_variable(), 0..5)),
        numbers in prop::collection::vec(number(), 12),
        seed in any::<u64>(),
        budget in any::<u32>(),
        section_index in 0..8usize,
        name in name(),
    ) -> Study {
        let mut study = default_study();
        study.name = name;
        if let Some(bodies) = bodies {
            study.vehicle.bodies.extend(bodies);
        }
        study.vehicle.spring_dampers.extend(extra_elements);
        if let Some(sections) = sections {
            study.track.sections = sections;
        }
        study.track.repeats = repeats;
        study.track.irregularities = irregularities;
        if let Some(variables) = variables {
            study.design_variables = variables;
        }
        study.track.gauge = numbers[0];
        study.run.nca = numbers[1];
        study.run.output_rate_hz = numbers[2];
        study.homologation.alpha = numbers[3];
        study.objective.mu = numbers[4];
        study.contact.friction_coefficient = numbers[5];
        study.contact.poisson_ratio = numbers[6];
        study.wheel_rail.flange_back_spacing = numbers[7];
        study.homologation.quantities[0].k = numbers[8];
        study.homologation.quantities[2].filter = Filter::BandPass { low_hz: numbers[9], high_hz: numbers[10], poles: 4 };
        study.track.rail_cant_one_in = numbers[11];
        study.optimiser.seed = seed;
        study.optimiser.budget = budget;
        study.run.speed_reference = SpeedReference::CurveSection { section: section_index };
        study
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn validation_never_panics_and_round_trip_is_exact(study in study()) {
        let errors = validate(&study);
        let text = to_json(&study);
        let parsed: Study = serde_json::from_str(&text).map_err(|e| TestCaseError::fail(format!("{e}")))?;
        prop_assert_eq!(&parsed, &study);
        prop_assert_eq!(to_json(&parsed), text.clone());
        // The text path reports exactly the structure's errors.
        prop_assert_eq!(check_study(&text), errors.clone());
        for error in &errors {
            prop_assert!(!error.message.is_empty());
        }
        if errors.is_empty() {
            // A valid study always builds its track.
            let track = report::build_track(&study, &|_| Err("no files".into()));
            let measured = matches!(study.track.irregularities, Irregularities::Measured { .. } | Irregularities::Samples { .. });
            prop_assert!(track.is_ok() || measured, "valid study failed to build: {:?}", track.err());
        }
    }

    #[test]
    fn damaged_text_gives_errors_never_panics(cut in 0usize..40_000, byte in any::<u8>(), position in 0usize..40_000) {
        let text = to_json(&default_study());
        let cut = cut.min(text.len());
        let truncated = String::from_utf8_lossy(&text.as_bytes()[..cut]).into_owned();
        let errors = check_study(&truncated);
        prop_assert!(cut == text.len() || !errors.is_empty());
        let mut bytes = text.into_bytes();
        let position = position % bytes.len();
        bytes[position] = byte;
        let _ = check_study(&String::from_utf8_lossy(&bytes));
    }

    #[test]
    fn random_text_gives_errors(text in "\\PC{0,200}") {
        prop_assert!(!check_study(&text).is_empty());
    }
}
