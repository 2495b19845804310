//! Design variables of a study (paper §4.4, Table 6, Table 7, §5.1 eq. 13): their bounds
//! (explicit, or χ·v0 … (2 − χ)·v0 around the vehicle's value, CONTRACTS.md) and the study with
//! a design point x applied — every spring-damper of a group gets the new k or c, and the NCA
//! variable sets the run's NCA (so the speed, eq. 6). Document manipulation only.

use super::schema::*;
use super::{FieldError, StudyError};

impl DesignVariable {
    /// A short name: `k_ps_long`, `c_ss_vert`, `nca`.
    pub fn label(&self) -> String {
        match (self.kind, self.group, self.property) {
            (DesignVariableKind::Nca, _, _) => "nca".to_string(),
            (DesignVariableKind::Suspension, Some(group), Some(SuspensionProperty::K)) => {
                format!("k_{}", group.as_str())
            }
            (DesignVariableKind::Suspension, Some(group), Some(SuspensionProperty::C)) => {
                format!("c_{}", group.as_str())
            }
            (DesignVariableKind::Suspension, _, _) => "suspension".to_string(),
        }
    }

    /// The value of this variable in `study` (the group's common k or c, or run.nca); None when
    /// the group's elements differ.
    pub fn original_value(&self, study: &Study) -> Option<f64> {
        match self.kind {
            DesignVariableKind::Nca => Some(study.run.nca),
            DesignVariableKind::Suspension => {
                let (group, property) = (self.group?, self.property?);
                let mut values = study
                    .vehicle
                    .spring_dampers
                    .iter()
                    .filter(|e| e.group == group)
                    .map(|e| match property {
                        SuspensionProperty::K => e.k,
                        SuspensionProperty::C => e.c,
                    });
                let first = values.next()?;
                values.all(|v| v == first).then_some(first)
            }
        }
    }

    /// (lower, upper) in SI units; None when neither form resolves (validation reports why).
    pub fn bounds(&self, study: &Study) -> Option<(f64, f64)> {
        match (self.lower, self.upper, self.chi) {
            (Some(lower), Some(upper), None) => Some((lower, upper)),
            (None, None, Some(chi)) => self
                .original_value(study)
                .map(|v0| (chi * v0, (2.0 - chi) * v0)),
            _ => None,
        }
    }
}

impl Study {
    /// Bounds of every design variable, in order.
    pub fn design_bounds(&self) -> Result<Vec<(f64, f64)>, StudyError> {
        self.design_variables
            .iter()
            .enumerate()
            .map(|(index, dv)| {
                dv.bounds(self).ok_or_else(|| StudyError::Invalid {
                    errors: vec![FieldError {
                        path: format!("design_variables[{index}]"),
                        message: "bounds do not resolve".into(),
                    }],
                })
            })
            .collect()
    }

    /// The study with design point `x` (SI units, one value per design variable, in order)
    /// applied. Values outside the bounds are refused with the variable's path.
    pub fn with_design_point(&self, x: &[f64]) -> Result<Study, StudyError> {
        let bounds = self.design_bounds()?;
        if x.len() != bounds.len() {
            return Err(StudyError::Invalid {
                errors: vec![FieldError {
                    path: "design_variables".into(),
                    message: format!(
                        "the design point has {} values for {} design variables",
                        x.len(),
                        bounds.len()
                    ),
                }],
            });
        }
        let mut errors = Vec::new();
        for (index, (value, (lower, upper))) in x.iter().zip(&bounds).enumerate() {
            if !(value.is_finite() && *value >= *lower && *value <= *upper) {
                errors.push(FieldError {
                    path: format!("design_variables[{index}]"),
                    message: format!(
                        "{} = {value} is outside [{lower}, {upper}]",
                        self.design_variables[index].label()
                    ),
                });
            }
        }
        if !errors.is_empty() {
            return Err(StudyError::Invalid { errors });
        }
        let mut study = self.clone();
        for (dv, value) in self.design_variables.iter().zip(x) {
            match (dv.kind, dv.group, dv.property) {
                (DesignVariableKind::Nca, _, _) => study.run.nca = *value,
                (DesignVariableKind::Suspension, Some(group), Some(property)) => {
                    for element in study
                        .vehicle
                        .spring_dampers
                        .iter_mut()
                        .filter(|e| e.group == group)
                    {
                        match property {
                            SuspensionProperty::K => element.k = *value,
                            SuspensionProperty::C => element.c = *value,
                        }
                    }
                }
                (DesignVariableKind::Suspension, _, _) => {}
            }
        }
        Ok(study)
    }
}

impl Vehicle {
    /// The body of that name.
    pub fn body(&self, name: &str) -> Option<&Body> {
        self.bodies.iter().find(|b| b.name == name)
    }

    /// Index of the body of that name in `bodies`.
    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }

    /// The wheelsets W1, W2, … in order from the front.
    pub fn wheelsets(&self) -> Vec<&Body> {
        self.bodies
            .iter()
            .filter(|b| b.role == BodyRole::Wheelset)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::super::default_study;
    use super::*;

    /// Table 8's optimal design x* = [1.893e6, 0.325e6, 1.163e6, 0.625] applied to the default.
    #[test]
    fn table_8_optimum_is_applied_to_every_element_of_the_groups() {
        let study = default_study();
        let optimum = study
            .with_design_point(&[1.893e6, 0.325e6, 1.163e6, 0.625])
            .unwrap();
        assert_eq!(optimum.run.nca, 0.625);
        for element in &optimum.vehicle.spring_dampers {
            let expected = match element.group {
                SuspensionGroup::PsLong => 1.893e6,
                SuspensionGroup::PsLat => 0.325e6,
                SuspensionGroup::SsLat => 1.163e6,
                _ => {
                    study
                        .vehicle
                        .spring_dampers
                        .iter()
                        .find(|e| e.name == element.name)
                        .unwrap()
                        .k
                }
            };
            assert_eq!(element.k, expected, "{}", element.name);
        }
        // Table 8: NCA 0.625 m/s² → 38.54 m/s.
        let speed = optimum.speed_for_nca(optimum.run.nca).unwrap();
        assert!((speed - 38.54).abs() < 0.005, "speed {speed} vs 38.54 m/s");
        let error = study
            .with_design_point(&[2.0e6, 1e6, 1e6, 0.5])
            .unwrap_err();
        assert!(
            error
                .to_string()
                .contains("design_variables[0]: k_ps_long = 2000000 is outside [100000, 1900000]"),
            "{error}"
        );
    }

    /// Table 6 with χ = 0.1 around v0 = 1e6 N/m gives Table 7's 0.1e6 … 1.9e6 (CONTRACTS.md).
    #[test]
    fn chi_bounds_reproduce_table_7() {
        let study = default_study();
        let dv = DesignVariable {
            kind: DesignVariableKind::Suspension,
            group: Some(SuspensionGroup::PsLat),
            property: Some(SuspensionProperty::K),
            lower: None,
            upper: None,
            chi: Some(0.1),
        };
        let (lower, upper) = dv.bounds(&study).unwrap();
        assert!(
            (lower - 0.1e6).abs() < 1e-6 && (upper - 1.9e6).abs() < 1e-6,
            "{lower} {upper}"
        );
        assert_eq!(
            study
                .vehicle
                .wheelsets()
                .iter()
                .map(|b| b.name.as_str())
                .collect::<Vec<_>>(),
            ["w1", "w2", "w3", "w4"]
        );
    }
}
