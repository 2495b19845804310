//! The Dynamic Performance index and the objective of the optimisation (paper §4.3 and §5.1,
//! eq. 7–11 and 15–18).
//!
//! - Weights (eq. 11): from a reference design's CV table, w_ij = (CV_ij/CVlim_ij) /
//!   Σ_k (CV_kj/CVlim_kj), the sum over the quantity's group (running safety i = 1..6 or ride
//!   i = 7..16, taken from each quantity's [`Group`]) in the same zone j; each group sums to 1.
//!   (The paper prints the sum's term as CV_kj/CV_kj, a typo for CV_kj/CVlim_kj: only the
//!   latter reproduces Table 5's weights.)
//! - Weighted sums (eq. 10): WS^t_rs = Σ_{i∈safety} w_i1 CV_i1, WS^c_rs with j = 2, and the same
//!   for ride; the CVs enter in their own units, as the paper writes them.
//! - WS_rs = β WS^t_rs + (1−β) WS^c_rs, WS_rc likewise (eq. 8, 9); DP = α WS_rs + (1−α) WS_rc
//!   (eq. 7).
//! - Penalty P = (Σ_ij max(0, CV_ij/CVlim_ij − 1))² (eq. 16) and its weight
//!   C = V_max / V(NCA) (eq. 17), V_max the speed at NCA = 1 m/s² on the reference curve. The
//!   speed as a function of NCA (paper eq. 6) is an input, so this module does not depend on
//!   the track model.
//! - f = μ DP − (1−μ) NCA + P·C (eq. 15); a derailed run has f = DP = P = +∞ (eq. 18).
//! - Running stability (EN 14363 §5.5.3, only when the study asks, `stability`): the linear
//!   critical speed V_cr checked against (1 + margin) V before the run
//!   ([`LinearStabilityCheck`]) and the CV table's running-stability rows
//!   ([`CvTable::stability`]) are limits like the CVs': each adds its exceedance to the sum of
//!   eq. (16), P = (Σ_ij max(0, CV_ij/CVlim_ij − 1) + Σ_k max(0, rms_k/lim_k − 1)
//!   + max(0, (1 + margin) V / V_cr − 1))². They do not enter DP (the weights of eq. 11 are
//!   defined for the paper's quantities only). Without them P is eq. (16) as printed.
//! - EN 14363's normal method (`homologation.method: normal`): a failed Nadal check of a
//!   leading wheel ([`CvTable::derailment`]) adds max 2 m mean Y/Q / (Y/Q)Nadal − 1 to the same
//!   sum; simplified-method tables have none.
//!
//! - Ride comfort (EN 12299, [`crate::homologation::comfort`]): every completed run's N_MV per
//!   measurement point and Sperling's Wz per axis are kept in the evaluation
//!   ([`Evaluation::comfort`], [`ComfortFigures`]) beside f, without changing it. Only when the
//!   study sets `objective.comfort_weight` w > 0 does comfort enter f, as one more term
//!   (not in the paper): f = μ DP − (1−μ) NCA + P·C + w · N_MV / N_MV,ref
//!   ([`add_comfort_term`]), N_MV the worst point of the run and N_MV,ref the worst point of
//!   the reference run, which also gives eq. (11)'s weights ([`Weights::reference_n_mv`]), so
//!   the term is 1·w at the reference design like DP's weighted sums are of order 1 there. w
//!   absent or 0 leaves f bit for bit the paper's. A derailed run keeps f = +∞.
//! - Several test tracks (the study's `scenarios`): [`scenarios::combine`] (DP weighted over
//!   the scenarios, P summed, C the largest; its docs say why).
//!
//! Infinite values are written to JSON as the strings "inf" / "-inf" / "nan" (JSON has no
//! such numbers) and read back from them.

use crate::homologation::{CvTable, Group, ZONES};
use crate::track::Zone;

/// α, β, μ of eq. (7)–(9), (15), and the NCA at which the maximum speed of eq. (17) is taken.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ObjectiveSettings {
    /// Weight of running safety against ride in DP (eq. 7); paper 0.7.
    pub alpha: f64,
    /// Weight of tangent against curve in WS_rs and WS_rc (eq. 8, 9); paper 0.3.
    pub beta: f64,
    /// Weight of DP against NCA in f (eq. 15); paper 0.5.
    pub mu: f64,
    /// NCA of V_max in eq. (17), m/s²; paper 1.0.
    pub nca_of_max_speed_mps2: f64,
}

impl ObjectiveSettings {
    /// The paper's α = 0.7, β = 0.3, μ = 0.5, V_max at NCA = 1 m/s² (§4.3, §5.1).
    pub fn paper() -> ObjectiveSettings {
        ObjectiveSettings {
            alpha: 0.7,
            beta: 0.3,
            mu: 0.5,
            nca_of_max_speed_mps2: 1.0,
        }
    }

    /// Checks every field; the error names it.
    pub fn validate(&self) -> Result<(), ObjectiveError> {
        for (field, value) in [("alpha", self.alpha), ("beta", self.beta), ("mu", self.mu)] {
            if !(0.0..=1.0).contains(&value) {
                return Err(ObjectiveError::BadSetting {
                    field,
                    value,
                    message: "must be within [0, 1]",
                });
            }
        }
        if !self.nca_of_max_speed_mps2.is_finite() {
            return Err(ObjectiveError::BadSetting {
                field: "nca_of_max_speed_mps2",
                value: self.nca_of_max_speed_mps2,
                message: "must be finite",
            });
        }
        Ok(())
    }
}

/// What makes a score impossible.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ObjectiveError {
    #[error("{field} = {value}: {message}")]
    BadSetting {
        field: &'static str,
        value: f64,
        message: &'static str,
    },
    #[error("reference CV table: the {group:?} group on {zone} track has CV/limit sum {sum}, so its weights are undefined (eq. 11 needs a sum > 0)")]
    DegenerateReference {
        group: Group,
        zone: &'static str,
        sum: f64,
    },
    #[error("reference CV table: CV_{i},{j} = {value} is not a finite number >= 0")]
    BadReferenceValue { i: usize, j: usize, value: f64 },
    #[error("the CV table has {table} quantities but the weights have {weights}")]
    SizeMismatch { table: usize, weights: usize },
    #[error("speed {speed} m/s at NCA {nca} m/s²: must be finite and > 0")]
    BadSpeed { nca: f64, speed: f64 },
    #[error("NCA {nca} m/s²: must be finite")]
    BadNca { nca: f64 },
    /// `objective.comfort_weight` > 0 but a comfort figure the term needs is missing.
    #[error("objective.comfort_weight > 0 needs {what}, but the run's ride comfort could not be assessed (comfort.measurement_points, a run of at least one 5 s window)")]
    MissingComfort { what: &'static str },
    /// A completed run whose score is not a number: `what` names the value that made it so.
    #[error("{what} = {value} is not a finite number, so f is undefined")]
    NotFinite { what: String, value: f64 },
}

/// w_ij of eq. (11): `values[i−1] = [w_i1, w_i2]`, and each quantity's group.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Weights {
    pub values: Vec<[f64; 2]>,
    pub groups: Vec<Group>,
    /// N_MV,ref: the reference run's worst-point N_MV (EN 12299), the normaliser of the
    /// comfort term in f; present only when the study weights comfort
    /// (`objective.comfort_weight` > 0), so the weights of every other study are as before.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference_n_mv: Option<f64>,
}

impl Weights {
    /// w_ij (i = 1..n, j = 1, 2).
    pub fn get(&self, i: usize, j: usize) -> Option<f64> {
        self.values
            .get(i.checked_sub(1)?)?
            .get(j.checked_sub(1)?)
            .copied()
    }
}

/// Weights of eq. (11) from a reference design's CV table.
pub fn weights_from_reference(reference: &CvTable) -> Result<Weights, ObjectiveError> {
    let mut values = vec![[0.0; 2]; reference.rows.len()];
    let groups: Vec<Group> = reference
        .rows
        .iter()
        .map(|row| row.quantity.group)
        .collect();
    for (j, zone) in ZONES.iter().enumerate() {
        for row in &reference.rows {
            let cell = if *zone == Zone::Curve {
                &row.curve
            } else {
                &row.tangent
            };
            if !(cell.ratio.is_finite() && cell.ratio >= 0.0) {
                return Err(ObjectiveError::BadReferenceValue {
                    i: row.i,
                    j: j + 1,
                    value: cell.value,
                });
            }
        }
        for group in [Group::Safety, Group::Ride] {
            let members = || {
                reference
                    .rows
                    .iter()
                    .enumerate()
                    .filter(move |(_, row)| row.quantity.group == group)
            };
            let ratio = |index: usize| {
                reference
                    .rows
                    .get(index)
                    .map(|row| {
                        if *zone == Zone::Curve {
                            row.curve.ratio
                        } else {
                            row.tangent.ratio
                        }
                    })
                    .unwrap_or(0.0)
            };
            let sum: f64 = members().map(|(index, _)| ratio(index)).sum();
            if members().next().is_none() {
                continue;
            }
            if !(sum > 0.0 && sum.is_finite()) {
                return Err(ObjectiveError::DegenerateReference {
                    group,
                    zone: zone.as_str(),
                    sum,
                });
            }
            for (index, _) in members() {
                if let Some(slot) = values.get_mut(index).and_then(|w| w.get_mut(j)) {
                    *slot = ratio(index) / sum;
                }
            }
        }
    }
    Ok(Weights {
        values,
        groups,
        reference_n_mv: None,
    })
}

/// The four weighted sums of eq. (10).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WeightedSums {
    /// WS^t_rs.
    pub safety_tangent: f64,
    /// WS^c_rs.
    pub safety_curve: f64,
    /// WS^t_rc.
    pub ride_tangent: f64,
    /// WS^c_rc.
    pub ride_curve: f64,
}

/// DP and its parts (eq. 7–10).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PerformanceIndex {
    pub sums: WeightedSums,
    /// WS_rs (eq. 8).
    pub safety: f64,
    /// WS_rc (eq. 9).
    pub ride: f64,
    /// DP (eq. 7).
    pub dp: f64,
}

/// Eq. (10).
pub fn weighted_sums(table: &CvTable, weights: &Weights) -> Result<WeightedSums, ObjectiveError> {
    if table.rows.len() != weights.values.len() {
        return Err(ObjectiveError::SizeMismatch {
            table: table.rows.len(),
            weights: weights.values.len(),
        });
    }
    let mut sums = WeightedSums {
        safety_tangent: 0.0,
        safety_curve: 0.0,
        ride_tangent: 0.0,
        ride_curve: 0.0,
    };
    for (row, [w_tangent, w_curve]) in table.rows.iter().zip(&weights.values) {
        let (tangent, curve) = (w_tangent * row.tangent.value, w_curve * row.curve.value);
        match row.quantity.group {
            Group::Safety => {
                sums.safety_tangent += tangent;
                sums.safety_curve += curve;
            }
            Group::Ride => {
                sums.ride_tangent += tangent;
                sums.ride_curve += curve;
            }
        }
    }
    Ok(sums)
}

/// DP of eq. (7)–(10).
pub fn dynamic_performance(
    table: &CvTable,
    weights: &Weights,
    settings: &ObjectiveSettings,
) -> Result<PerformanceIndex, ObjectiveError> {
    settings.validate()?;
    let sums = weighted_sums(table, weights)?;
    let safety = settings.beta * sums.safety_tangent + (1.0 - settings.beta) * sums.safety_curve;
    let ride = settings.beta * sums.ride_tangent + (1.0 - settings.beta) * sums.ride_curve;
    let dp = settings.alpha * safety + (1.0 - settings.alpha) * ride;
    Ok(PerformanceIndex {
        sums,
        safety,
        ride,
        dp,
    })
}

/// P of eq. (16): the squared sum of the relative exceedances of the limits — the CVs', and
/// those of the running-stability rows when the table has them (module docs).
pub fn penalty(table: &CvTable) -> f64 {
    let excess = limit_exceedance(table);
    excess * excess
}

/// Σ max(0, ratio − 1) over the CV table's cells and its running-stability rows.
pub fn limit_exceedance(table: &CvTable) -> f64 {
    let criteria = table
        .stability
        .iter()
        .flat_map(|s| s.channels.iter().map(|c| c.ratio));
    // the normal method's failed Nadal checks (max 2 m mean Y/Q over Nadal's limit)
    let derailment = table.derailment.iter().flat_map(|d| {
        d.checks
            .iter()
            .filter(|c| !c.pass)
            .map(move |c| c.max_quotient / d.nadal_limit)
    });
    table
        .rows
        .iter()
        .flat_map(|row| [row.tangent.ratio, row.curve.ratio])
        .chain(criteria)
        .chain(derailment)
        .map(|ratio| (ratio - 1.0).max(0.0))
        .sum()
}

/// The unstable mode at the linear critical speed, in brief (the full shape is
/// [`crate::stability::Mode`]).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct UnstableMode {
    /// What moves most ("carbody lateral/roll", "wheelset kinematic", ...).
    pub name: String,
    pub frequency_hz: f64,
    /// Re λ at the top of the bisection bracket, 1/s (> 0: growing).
    pub growth_rate: f64,
    pub damping_ratio: f64,
}

/// The linear running-stability requirement of one design, checked before its run
/// (EN 14363 §5.5.3: stable up to the run's speed plus a margin; `crate::stability` for the
/// analysis).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LinearStabilityCheck {
    /// V(NCA) of the run, m/s.
    pub run_speed_mps: f64,
    /// The study's `stability.speed_margin`.
    pub speed_margin: f64,
    /// (1 + margin) V: the design must be stable up to here, m/s.
    pub required_speed_mps: f64,
    /// The lowest speed analysed, m/s.
    pub lowest_speed_mps: f64,
    /// The linear critical speed when it lies below the required speed (the bisection
    /// bracket's middle, or the lowest speed analysed when the design is unstable already
    /// there); None when the design is stable up to the required speed.
    pub critical_speed_mps: Option<f64>,
    /// Unstable already at the lowest speed analysed (so V_cr is at most that speed).
    pub unstable_at_lowest_speed: bool,
    /// No mode grows up to the required speed.
    pub stable: bool,
    pub mode: Option<UnstableMode>,
    /// max(0, required / critical − 1), the term added to eq. (16)'s sum.
    pub exceedance: f64,
    /// Eigenvalue analyses made (grid and bisection).
    pub analyses: usize,
    /// Wall-clock time of the check, s, when the caller measured it.
    pub wall_time_s: Option<f64>,
}

/// C of eq. (17): V_max / V(NCA).
pub fn penalty_weight(max_speed: f64, speed: f64) -> f64 {
    max_speed / speed
}

/// Computing cost of one run (filled by the simulation; wall time by the caller, who owns
/// the clock).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RunCost {
    /// Accepted integrator steps.
    pub steps: u64,
    /// Right-hand-side evaluations.
    pub rhs_evaluations: u64,
    /// Simulated time, s.
    pub simulated_time_s: f64,
    /// Wall-clock time, s, when the caller measured it.
    pub wall_time_s: Option<f64>,
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum RunOutcome {
    /// Ran to the end; its CV table.
    Completed(CvTable),
    /// Derailed (eq. 18): a wheel lost contact, the simulation could not continue, ...
    Derailed { reason: String },
}

/// Everything known about one design point (CONTRACTS / ARCHITECTURE "Evaluation").
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Evaluation {
    /// Design variables.
    pub x: Vec<f64>,
    /// Objective f (eq. 15), +∞ when derailed.
    #[serde(with = "crate::json_f64::non_finite")]
    pub f: f64,
    /// Dynamic Performance index (eq. 7), +∞ when derailed.
    #[serde(with = "crate::json_f64::non_finite")]
    pub dp: f64,
    /// Non-compensated acceleration of the run, m/s².
    pub nca: f64,
    /// Operating speed V(NCA), m/s.
    pub speed: f64,
    /// Penalty P (eq. 16), +∞ when derailed.
    #[serde(with = "crate::json_f64::non_finite")]
    pub penalty: f64,
    /// C = V_max / V(NCA) (eq. 17).
    pub penalty_weight: f64,
    /// Weighted sums, WS_rs, WS_rc and DP; absent when derailed.
    pub performance: Option<PerformanceIndex>,
    /// The run's CV table; absent when derailed.
    pub cv_table: Option<CvTable>,
    pub derailed: bool,
    pub derailment_reason: Option<String>,
    pub cost: RunCost,
    /// The linear stability check made before the run, when the study asks for it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub linear_stability: Option<LinearStabilityCheck>,
    /// Ride comfort of the run (EN 12299 N_MV per point, Sperling's Wz per axis), when the run
    /// completed and could be assessed; absent in evaluations made before it was kept.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub comfort: Option<ComfortFigures>,
    /// The comfort term w · N_MV / N_MV,ref included in f, when the study weights comfort.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub comfort_term: Option<f64>,
    /// A multi-scenario study's evaluation on each scenario ([`scenarios::combine`]); absent
    /// for a single-scenario study.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scenarios: Option<Vec<scenarios::ScenarioEvaluation>>,
}

impl Evaluation {
    /// A derailed run's evaluation (eq. 18): f = DP = P = +∞, no CV table or performance index;
    /// `penalty_weight` C and the speed as for a completed run.
    pub fn derailed(
        x: Vec<f64>,
        nca: f64,
        speed: f64,
        penalty_weight: f64,
        reason: String,
        cost: RunCost,
        linear_stability: Option<LinearStabilityCheck>,
    ) -> Evaluation {
        Evaluation {
            x,
            f: f64::INFINITY,
            dp: f64::INFINITY,
            nca,
            speed,
            penalty: f64::INFINITY,
            penalty_weight,
            performance: None,
            cv_table: None,
            derailed: true,
            derailment_reason: Some(reason),
            cost,
            linear_stability,
            comfort: None,
            comfort_term: None,
            scenarios: None,
        }
    }
}

/// One axis of one measurement point: EN 12299's a_P95 and Sperling's Wz.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AxisComfortFigures {
    pub axis: crate::homologation::comfort::Axis,
    /// a_P95 of the frequency-weighted 5 s rms values, m/s².
    pub a_p95_mps2: f64,
    /// Sperling's ride index of the axis.
    pub wz: f64,
}

/// One measurement point: N_MV and its axes.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PointComfortFigures {
    pub point: String,
    /// N_MV = 6·√(Σ a_P95²) over the axes listed.
    pub n_mv: f64,
    pub axes: Vec<AxisComfortFigures>,
}

/// The comfort figures of a run kept in its evaluation (the full assessment is
/// [`crate::homologation::comfort::ComfortAssessment`]).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ComfortFigures {
    /// The largest N_MV of the points (the one the comfort term of f uses).
    pub max_n_mv: f64,
    pub points: Vec<PointComfortFigures>,
}

impl ComfortFigures {
    /// The figures of an assessment; None when one of them is not a finite number (JSON could
    /// not carry it, and no comfort term could be formed from it).
    pub fn of_assessment(
        assessment: &crate::homologation::comfort::ComfortAssessment,
    ) -> Option<ComfortFigures> {
        let figures = ComfortFigures {
            max_n_mv: assessment.max_n_mv,
            points: assessment
                .points
                .iter()
                .map(|p| PointComfortFigures {
                    point: p.point.clone(),
                    n_mv: p.n_mv,
                    axes: p
                        .axes
                        .iter()
                        .map(|a| AxisComfortFigures {
                            axis: a.axis,
                            a_p95_mps2: a.a_p95_mps2,
                            wz: a.wz,
                        })
                        .collect(),
                })
                .collect(),
        };
        let finite = figures.max_n_mv.is_finite()
            && figures.points.iter().all(|p| {
                p.n_mv.is_finite()
                    && p.axes
                        .iter()
                        .all(|a| a.a_p95_mps2.is_finite() && a.wz.is_finite())
            });
        finite.then_some(figures)
    }
}

/// Keeps the run's comfort figures in the evaluation and, with a comfort weight w > 0, adds
/// w · N_MV / N_MV,ref to f (module docs). w = 0 (or absent) leaves f untouched. A derailed
/// evaluation keeps f = +∞ and gets no term. Errors name `objective.comfort_weight` when the
/// term is asked for but N_MV or N_MV,ref is missing or not > 0.
pub fn add_comfort_term(
    mut evaluation: Evaluation,
    comfort: Option<ComfortFigures>,
    comfort_weight: f64,
    reference_n_mv: Option<f64>,
) -> Result<Evaluation, ObjectiveError> {
    if !(comfort_weight.is_finite() && comfort_weight >= 0.0) {
        return Err(ObjectiveError::BadSetting {
            field: "comfort_weight",
            value: comfort_weight,
            message: "must be a finite number >= 0",
        });
    }
    evaluation.comfort = comfort;
    if comfort_weight == 0.0 || evaluation.derailed {
        return Ok(evaluation);
    }
    let reference = reference_n_mv.ok_or(ObjectiveError::MissingComfort {
        what: "the reference run's N_MV (N_MV,ref)",
    })?;
    if !(reference.is_finite() && reference > 0.0) {
        return Err(ObjectiveError::BadSetting {
            field: "reference_n_mv",
            value: reference,
            message: "N_MV,ref of the reference run must be finite and > 0 for objective.comfort_weight",
        });
    }
    let n_mv = evaluation
        .comfort
        .as_ref()
        .map(|c| c.max_n_mv)
        .ok_or(ObjectiveError::MissingComfort {
            what: "this run's N_MV",
        })?;
    let term = comfort_weight * n_mv / reference;
    let f = evaluation.f + term;
    if !f.is_finite() {
        return Err(ObjectiveError::NotFinite {
            what: "f with the comfort term".into(),
            value: f,
        });
    }
    evaluation.f = f;
    evaluation.comfort_term = Some(term);
    Ok(evaluation)
}

/// Scores one run: eq. (15)–(18). `speed_of_nca` is V(NCA) on the reference curve (paper eq. 6).
pub fn score(
    x: Vec<f64>,
    outcome: RunOutcome,
    nca: f64,
    speed_of_nca: &dyn Fn(f64) -> f64,
    weights: &Weights,
    settings: &ObjectiveSettings,
    cost: RunCost,
) -> Result<Evaluation, ObjectiveError> {
    score_with_stability(x, outcome, nca, speed_of_nca, weights, settings, cost, None)
}

/// [`score`] with the linear stability check made before the run: its exceedance joins the
/// sum of eq. (16) (module docs) and the check is kept in the evaluation.
#[allow(clippy::too_many_arguments)]
pub fn score_with_stability(
    x: Vec<f64>,
    outcome: RunOutcome,
    nca: f64,
    speed_of_nca: &dyn Fn(f64) -> f64,
    weights: &Weights,
    settings: &ObjectiveSettings,
    cost: RunCost,
    linear_stability: Option<LinearStabilityCheck>,
) -> Result<Evaluation, ObjectiveError> {
    settings.validate()?;
    if !nca.is_finite() {
        return Err(ObjectiveError::BadNca { nca });
    }
    let speed = speed_of_nca(nca);
    let max_nca = settings.nca_of_max_speed_mps2;
    let max_speed = speed_of_nca(max_nca);
    for (at, v) in [(nca, speed), (max_nca, max_speed)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(ObjectiveError::BadSpeed { nca: at, speed: v });
        }
    }
    let c = penalty_weight(max_speed, speed);
    match outcome {
        RunOutcome::Derailed { reason } => {
            Ok(Evaluation::derailed(x, nca, speed, c, reason, cost, linear_stability))
        }
        RunOutcome::Completed(table) => {
            for row in &table.rows {
                for (j, cell) in [(1, &row.tangent), (2, &row.curve)] {
                    if !cell.value.is_finite() {
                        return Err(ObjectiveError::NotFinite {
                            what: format!("CV_{},{j} ({}, channel {})", row.i, row.quantity.name, row.quantity.channel),
                            value: cell.value,
                        });
                    }
                }
            }
            let performance = dynamic_performance(&table, weights, settings)?;
            let p = match &linear_stability {
                None => penalty(&table),
                Some(check) => {
                    let excess = limit_exceedance(&table) + check.exceedance;
                    excess * excess
                }
            };
            let f = settings.mu * performance.dp - (1.0 - settings.mu) * nca + p * c;
            for (what, value) in [("DP", performance.dp), ("P", p), ("C", c), ("f", f)] {
                if !value.is_finite() {
                    return Err(ObjectiveError::NotFinite { what: what.into(), value });
                }
            }
            Ok(Evaluation {
                x,
                f,
                dp: performance.dp,
                nca,
                speed,
                penalty: p,
                penalty_weight: c,
                performance: Some(performance),
                cv_table: Some(table),
                derailed: false,
                derailment_reason: None,
                cost,
                linear_stability,
                comfort: None,
                comfort_term: None,
                scenarios: None,
            })
        }
    }
}

pub mod scenarios;

#[cfg(test)]
mod tests;
