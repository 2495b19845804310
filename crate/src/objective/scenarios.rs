//! One objective value from several test tracks (the study's `scenarios`,
//! [`crate::study::scenarios`]): how the evaluations of one design on each scenario s — each
//! with its own CV table and its own eq. (11) weights from the reference run on that scenario —
//! combine into the f GLODS minimises (paper eq. 15–18 extended to several test zones).
//!
//! The rule, and why (EN 14363 assesses every test zone on its own and accepts the vehicle only
//! if every zone passes; it does not average a failing zone away):
//! - DP = Σ_s w_s DP_s / Σ_s w_s (weights w_s > 0 of the study): DP is a performance measure
//!   to trade, not a pass/fail limit, so the scenarios share it by their weights (the study
//!   says which track matters most). With one scenario DP = DP_1 exactly. WS_rs, WS_rc and the
//!   weighted sums of eq. (8)–(10) are combined the same way ([`PerformanceIndex`]).
//! - P = Σ_s P_s, unweighted: a limit violated on any track is a failure whatever that track's
//!   weight, so its penalty enters in full; a design passes (P = 0) only if it passes on every
//!   scenario.
//! - C = max_s C_s (C_s = V_max,s / V_s(NCA), eq. 17, on each scenario's speed reference), and
//!   V(NCA) is that scenario's speed: the most conservative penalty weight. Table 4's tracks
//!   share the speed reference (the curve section's cant), so C_s is the same for all of them.
//! - f = μ DP − (1−μ) NCA + P·C (eq. 15) with these values; derailment on any scenario gives
//!   f = DP = P = +∞ (eq. 18), the reason naming the scenario.
//! - The linear stability check (when the study asks) is made per scenario (its required
//!   speed is that scenario's V(NCA)); its exceedance is in each P_s, and the combined record
//!   keeps the check of the scenario with the largest exceedance.
//! - Ride comfort: the combined record keeps the figures of the scenario with the worst N_MV;
//!   with `objective.comfort_weight` each scenario's term w · N_MV,s / N_MV,ref,s (its own
//!   reference run) is combined like DP, Σ_s w_s term_s / Σ_s w_s, and added to f.
//! - Cost: steps, right-hand sides, simulated and wall time summed over the scenarios (the
//!   work of the evaluation, whatever the threads).
//!
//! The combined [`Evaluation`] carries the per-scenario ones (`scenarios`: name, weight, and
//! each scenario's full evaluation — f_s, DP_s, P_s, C_s, CV table); it has no CV table of its
//! own (`cv_table: None`).

use super::{Evaluation, ObjectiveSettings, PerformanceIndex, RunCost, WeightedSums};

/// One scenario's evaluation of a design inside a multi-scenario evaluation.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ScenarioEvaluation {
    /// The scenario's name in the study (`T1`, …).
    pub name: String,
    /// w_s.
    pub weight: f64,
    /// The evaluation on this scenario alone (f_s, DP_s, P_s, C_s, its CV table).
    pub evaluation: Evaluation,
}

/// Σ_s w_s v_s / Σ_s w_s, summed in list order.
fn weighted_mean(parts: &[ScenarioEvaluation], value: impl Fn(&Evaluation) -> f64) -> f64 {
    let total: f64 = parts.iter().map(|p| p.weight).sum();
    parts
        .iter()
        .map(|p| p.weight * value(&p.evaluation))
        .sum::<f64>()
        / total
}

/// The combined evaluation of one design over its scenarios (module docs). `parts` must be
/// non-empty, in the study's order, all at the same x and NCA; `None` otherwise.
pub fn combine(parts: Vec<ScenarioEvaluation>, settings: &ObjectiveSettings) -> Option<Evaluation> {
    let first = parts.first()?;
    if parts.iter().any(|p| p.evaluation.x != first.evaluation.x || p.evaluation.nca.to_bits() != first.evaluation.nca.to_bits()) {
        return None;
    }
    let (x, nca) = (first.evaluation.x.clone(), first.evaluation.nca);
    // C and V(NCA) of the scenario with the largest C (the first on ties).
    let mut governing = 0;
    for (k, p) in parts.iter().enumerate() {
        if p.evaluation.penalty_weight > parts[governing].evaluation.penalty_weight {
            governing = k;
        }
    }
    let (c, speed) = (parts[governing].evaluation.penalty_weight, parts[governing].evaluation.speed);
    let cost = RunCost {
        steps: parts.iter().map(|p| p.evaluation.cost.steps).sum(),
        rhs_evaluations: parts.iter().map(|p| p.evaluation.cost.rhs_evaluations).sum(),
        simulated_time_s: parts.iter().map(|p| p.evaluation.cost.simulated_time_s).sum(),
        wall_time_s: parts
            .iter()
            .map(|p| p.evaluation.cost.wall_time_s)
            .sum::<Option<f64>>(),
    };
    let mut worst_check: Option<&super::LinearStabilityCheck> = None;
    for check in parts.iter().filter_map(|p| p.evaluation.linear_stability.as_ref()) {
        if worst_check.map_or(true, |w| check.exceedance > w.exceedance) {
            worst_check = Some(check);
        }
    }
    let linear_stability = worst_check.cloned();
    let comfort = parts
        .iter()
        .filter_map(|p| p.evaluation.comfort.as_ref())
        .fold(None::<&super::ComfortFigures>, |worst, c| match worst {
            Some(w) if !(c.max_n_mv > w.max_n_mv) => Some(w),
            _ => Some(c),
        })
        .cloned();
    if let Some(derailed) = parts.iter().find(|p| p.evaluation.derailed) {
        let reason = format!(
            "scenario {}: {}",
            derailed.name,
            derailed.evaluation.derailment_reason.as_deref().unwrap_or("derailed")
        );
        let mut evaluation = Evaluation::derailed(x, nca, speed, c, reason, cost, linear_stability);
        evaluation.comfort = comfort;
        evaluation.scenarios = Some(parts);
        return Some(evaluation);
    }
    let dp = weighted_mean(&parts, |e| e.dp);
    let performance = if parts.iter().all(|p| p.evaluation.performance.is_some()) {
        let of = |get: fn(&PerformanceIndex) -> f64| {
            weighted_mean(&parts, |e| e.performance.as_ref().map_or(f64::NAN, get))
        };
        Some(PerformanceIndex {
            sums: WeightedSums {
                safety_tangent: of(|p| p.sums.safety_tangent),
                safety_curve: of(|p| p.sums.safety_curve),
                ride_tangent: of(|p| p.sums.ride_tangent),
                ride_curve: of(|p| p.sums.ride_curve),
            },
            safety: of(|p| p.safety),
            ride: of(|p| p.ride),
            dp,
        })
    } else {
        None
    };
    let penalty: f64 = parts.iter().map(|p| p.evaluation.penalty).sum();
    let comfort_term = parts
        .iter()
        .all(|p| p.evaluation.comfort_term.is_some())
        .then(|| weighted_mean(&parts, |e| e.comfort_term.unwrap_or(f64::NAN)));
    let f = settings.mu * dp - (1.0 - settings.mu) * nca + penalty * c;
    let f = comfort_term.map_or(f, |term| f + term);
    Some(Evaluation {
        x,
        f,
        dp,
        nca,
        speed,
        penalty,
        penalty_weight: c,
        performance,
        cv_table: None,
        derailed: false,
        derailment_reason: None,
        cost,
        linear_stability,
        comfort,
        comfort_term,
        scenarios: Some(parts),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A scenario's evaluation with the given DP, P and C at x = [0.5], NCA 0.5 m/s².
    fn part(name: &str, weight: f64, dp: f64, p: f64, c: f64, speed: f64) -> ScenarioEvaluation {
        let settings = ObjectiveSettings::paper();
        let sums = WeightedSums { safety_tangent: dp, safety_curve: dp, ride_tangent: dp, ride_curve: dp };
        ScenarioEvaluation {
            name: name.into(),
            weight,
            evaluation: Evaluation {
                x: vec![0.5],
                f: settings.mu * dp - (1.0 - settings.mu) * 0.5 + p * c,
                dp,
                nca: 0.5,
                speed,
                penalty: p,
                penalty_weight: c,
                performance: Some(PerformanceIndex { sums, safety: dp, ride: dp, dp }),
                cv_table: None,
                derailed: false,
                derailment_reason: None,
                cost: RunCost { steps: 10, rhs_evaluations: 60, simulated_time_s: 2.0, wall_time_s: Some(1.0) },
                linear_stability: None,
                comfort: None,
                comfort_term: None,
                scenarios: None,
            },
        }
    }

    // The rule of the module docs by hand: DP = (1·2 + 3·1)/4 = 1.25, P = 0.5 + 0.25 = 0.75,
    // C = max(1.2, 1.1) = 1.2 with the speed of that scenario, f = μ DP − (1−μ) NCA + P·C (eq. 15).
    #[test]
    fn dp_is_weighted_p_summed_and_c_the_largest() {
        let settings = ObjectiveSettings::paper();
        let combined = combine(
            vec![part("T1", 1.0, 2.0, 0.5, 1.2, 36.88), part("T3", 3.0, 1.0, 0.25, 1.1, 16.49)],
            &settings,
        )
        .expect("combined");
        assert_eq!(combined.dp, 1.25);
        assert_eq!(combined.penalty, 0.75);
        assert_eq!((combined.penalty_weight, combined.speed), (1.2, 36.88));
        let f = settings.mu * 1.25 - (1.0 - settings.mu) * 0.5 + 0.75 * 1.2;
        assert_eq!(combined.f, f);
        assert_eq!(combined.performance.map(|p| p.sums.ride_curve), Some(1.25));
        assert_eq!((combined.cost.steps, combined.cost.wall_time_s), (20, Some(2.0)));
        assert!(combined.cv_table.is_none() && combined.scenarios.as_ref().map(Vec::len) == Some(2));
    }

    // eq. (18) on any scenario: f = DP = P = +∞, the reason naming the scenario.
    #[test]
    fn a_derailment_on_any_scenario_makes_f_infinite() {
        let mut derailed = part("T3", 1.0, 1.0, 0.0, 1.1, 16.49);
        derailed.evaluation.derailed = true;
        derailed.evaluation.derailment_reason = Some("flange climb at s = 120 m".into());
        let combined = combine(vec![part("T1", 1.0, 2.0, 0.0, 1.2, 36.88), derailed], &ObjectiveSettings::paper())
            .expect("combined");
        assert!(combined.derailed && combined.f == f64::INFINITY && combined.dp == f64::INFINITY && combined.penalty == f64::INFINITY);
        assert_eq!(combined.derailment_reason.as_deref(), Some("scenario T3: flange climb at s = 120 m"));
    }

    #[test]
    fn parts_at_different_designs_or_none_are_refused() {
        let mut other = part("T3", 1.0, 1.0, 0.0, 1.1, 16.49);
        other.evaluation.x = vec![0.6];
        assert!(combine(vec![part("T1", 1.0, 2.0, 0.0, 1.2, 36.88), other], &ObjectiveSettings::paper()).is_none());
        assert!(combine(vec![], &ObjectiveSettings::paper()).is_none());
    }

    // The combined record keeps the worst scenario's comfort; the comfort terms (each
    // w · N_MV,s / N_MV,ref,s) combine like DP, weighted by w_s, and enter f (module docs).
    #[test]
    fn the_worst_comfort_is_kept_and_the_comfort_terms_are_weighted_like_dp() {
        let settings = ObjectiveSettings::paper();
        let figures = |n_mv: f64| super::super::ComfortFigures { max_n_mv: n_mv, points: Vec::new() };
        let (mut t1, mut t3) = (part("T1", 1.0, 2.0, 0.5, 1.2, 36.88), part("T3", 3.0, 1.0, 0.25, 1.1, 16.49));
        t1.evaluation.comfort = Some(figures(1.5));
        t3.evaluation.comfort = Some(figures(2.5));
        let plain = combine(vec![t1.clone(), t3.clone()], &settings).expect("combined");
        assert_eq!(plain.comfort.as_ref().map(|c| c.max_n_mv), Some(2.5));
        assert_eq!(plain.comfort_term, None, "no scenario weighs comfort");
        let f_without = settings.mu * 1.25 - (1.0 - settings.mu) * 0.5 + 0.75 * 1.2;
        assert_eq!(plain.f, f_without);
        t1.evaluation.comfort_term = Some(0.2);
        t3.evaluation.comfort_term = Some(0.6);
        let weighted = combine(vec![t1, t3], &settings).expect("combined");
        let term = (1.0 * 0.2 + 3.0 * 0.6) / 4.0;
        assert_eq!(weighted.comfort_term, Some(term));
        assert_eq!(weighted.f, f_without + term);
    }
}
