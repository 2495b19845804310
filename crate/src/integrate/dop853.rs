//! Dormand–Prince 8(5,3) — Hairer's `DOP853` — with first-same-as-last, step-size control and
//! the 7th-order dense output.
//!
//! The 12-stage method of order 8 (Prince & Dormand, J. Comp. Appl. Math. 7, 1981), the error
//! estimate of Hairer's code that combines the embedded 5th- and 3rd-order results
//! (`err = |h| Σ e5² / √(n (Σ e5² + 0.01 Σ e3²))`, scaled per component like [`super::Dopri5`]),
//! the step-size controller (`fac = err^(1/8 − 0.2β) / err_old^β`, growth at most 6, shrinking
//! at most 3 per step, β = 0 by default), the initial-step heuristic of order 8 and the
//! continuous extension of order 7 (three more stages per step that carries an output instant)
//! are those of `DOP853` (Hairer, Nørsett & Wanner, *Solving Ordinary Differential Equations I*,
//! 2nd ed., §II.5 and §II.6, and the published code). The coefficients are the code's, to the
//! digits it prints.
//!
//! Cost: 12 right-hand sides per step attempt (the first stage is the previous step's last
//! derivative), plus 3 for a step whose interval holds an output instant. Like
//! [`super::Dopri5`] it uses only arithmetic, `sqrt` and `libm::pow`, so native and wasm32 give
//! the same bits.

// The coefficients carry the digits `DOP853` prints; `!(a > b)` also catches NaN; the stage
// loops index the tableau.
#![allow(
    clippy::excessive_precision,
    clippy::neg_cmp_op_on_partial_ord,
    clippy::needless_range_loop
)]

use super::{
    first_non_finite, Dopri5Settings, IntegrateError, Integrator, OdeSystem, OutputGrid,
    OutputSink, Progress, SettingsError, Stats,
};
use std::ops::ControlFlow;

/// Settings of [`Dop853`]: the same fields as [`Dopri5Settings`]; [`Dop853::default_settings`]
/// gives `DOP853`'s defaults (safety 0.9, β = 0, step factor in [1/6, 3]⁻¹).
pub type Dop853Settings = Dopri5Settings;

/// Number of stages of the method proper (the 13th is the FSAL derivative at the new point).
const STAGES: usize = 12;
/// Stages including the FSAL derivative (index 12) and the three dense-output stages.
const ALL_STAGES: usize = 16;

/// Nodes c_i (index 12: the new point; 13–15: the dense-output stages).
const C: [f64; ALL_STAGES] = [
    0.0,
    0.526001519587677318785587544488e-01,
    0.789002279381515978178381316732e-01,
    0.118350341907227396726757197510,
    0.281649658092772603273242802490,
    0.333333333333333333333333333333,
    0.25,
    0.307692307692307692307692307692,
    0.651282051282051282051282051282,
    0.6,
    0.857142857142857142857142857142,
    1.0,
    1.0,
    0.1,
    0.2,
    0.777777777777777777777777777778,
];

/// Rows of the Runge–Kutta matrix as (stage, coefficient); row 12 is the 8th-order weights b.
const A: [&[(usize, f64)]; ALL_STAGES] = [
    &[],
    &[(0, 5.26001519587677318785587544488e-2)],
    &[
        (0, 1.97250569845378994544595329183e-2),
        (1, 5.91751709536136983633785987549e-2),
    ],
    &[
        (0, 2.95875854768068491816892993775e-2),
        (2, 8.87627564304205475450678981324e-2),
    ],
    &[
        (0, 2.41365134159266685502369798665e-1),
        (2, -8.84549479328286085344864962717e-1),
        (3, 9.24834003261792003115737966543e-1),
    ],
    &[
        (0, 3.7037037037037037037037037037e-2),
        (3, 1.70828608729473871279604482173e-1),
        (4, 1.25467687566822425016691814123e-1),
    ],
    &[
        (0, 3.7109375e-2),
        (3, 1.70252211019544039314978060272e-1),
        (4, 6.02165389804559606850219397283e-2),
        (5, -1.7578125e-2),
    ],
    &[
        (0, 3.70920001185047927108779319836e-2),
        (3, 1.70383925712239993810214054705e-1),
        (4, 1.07262030446373284651809199168e-1),
        (5, -1.53194377486244017527936158236e-2),
        (6, 8.27378916381402288758473766002e-3),
    ],
    &[
        (0, 6.24110958716075717114429577812e-1),
        (3, -3.36089262944694129406857109825),
        (4, -8.68219346841726006818189891453e-1),
        (5, 2.75920996994467083049415600797e1),
        (6, 2.01540675504778934086186788979e1),
        (7, -4.34898841810699588477366255144e1),
    ],
    &[
        (0, 4.77662536438264365890433908527e-1),
        (3, -2.48811461997166764192642586468),
        (4, -5.90290826836842996371446475743e-1),
        (5, 2.12300514481811942347288949897e1),
        (6, 1.52792336328824235832596922938e1),
        (7, -3.32882109689848629194453265587e1),
        (8, -2.03312017085086261358222928593e-2),
    ],
    &[
        (0, -9.3714243008598732571704021658e-1),
        (3, 5.18637242884406370830023853209),
        (4, 1.09143734899672957818500254654),
        (5, -8.14978701074692612513997267357),
        (6, -1.85200656599969598641566180701e1),
        (7, 2.27394870993505042818970056734e1),
        (8, 2.49360555267965238987089396762),
        (9, -3.0467644718982195003823669022),
    ],
    &[
        (0, 2.27331014751653820792359768449),
        (3, -1.05344954667372501984066689879e1),
        (4, -2.00087205822486249909675718444),
        (5, -1.79589318631187989172765950534e1),
        (6, 2.79488845294199600508499808837e1),
        (7, -2.85899827713502369474065508674),
        (8, -8.87285693353062954433549289258),
        (9, 1.23605671757943030647266201528e1),
        (10, 6.43392746015763530355970484046e-1),
    ],
    &[
        (0, 5.42937341165687622380535766363e-2),
        (5, 4.45031289275240888144113950566),
        (6, 1.89151789931450038304281599044),
        (7, -5.8012039600105847814672114227),
        (8, 3.1116436695781989440891606237e-1),
        (9, -1.52160949662516078556178806805e-1),
        (10, 2.01365400804030348374776537501e-1),
        (11, 4.47106157277725905176885569043e-2),
    ],
    &[
        (0, 5.61675022830479523392909219681e-2),
        (6, 2.53500210216624811088794765333e-1),
        (7, -2.46239037470802489917441475441e-1),
        (8, -1.24191423263816360469010140626e-1),
        (9, 1.5329179827876569731206322685e-1),
        (10, 8.20105229563468988491666602057e-3),
        (11, 7.56789766054569976138603589584e-3),
        (12, -8.298e-3),
    ],
    &[
        (0, 3.18346481635021405060768473261e-2),
        (5, 2.83009096723667755288322961402e-2),
        (6, 5.35419883074385676223797384372e-2),
        (7, -5.49237485713909884646569340306e-2),
        (10, -1.08347328697249322858509316994e-4),
        (11, 3.82571090835658412954920192323e-4),
        (12, -3.40465008687404560802977114492e-4),
        (13, 1.41312443674632500278074618366e-1),
    ],
    &[
        (0, -4.28896301583791923408573538692e-1),
        (5, -4.69762141536116384314449447206),
        (6, 7.68342119606259904184240953878),
        (7, 4.06898981839711007970213554331),
        (8, 3.56727187455281109270669543021e-1),
        (12, -1.39902416515901462129418009734e-3),
        (13, 2.9475147891527723389556272149),
        (14, -9.15095847217987001081870187138),
    ],
];

/// Weights b̂ of the embedded 3rd-order error estimate: e3 = Σ b k − (BHH1 k1 + BHH2 k9 + BHH3 k12).
const BHH: [(usize, f64); 3] = [
    (0, 0.244094488188976377952755905512),
    (8, 0.733846688281611857341361741547),
    (11, 0.220588235294117647058823529412e-1),
];

/// The 5th-order error estimate's weights (e5 = Σ E5 k).
const E5: [(usize, f64); 8] = [
    (0, 0.1312004499419488073250102996e-1),
    (5, -0.1225156446376204440720569753e1),
    (6, -0.4957589496572501915214079952),
    (7, 0.1664377182454986536961530415e1),
    (8, -0.3503288487499736816886487290),
    (9, 0.3341791187130174790297318841),
    (10, 0.8192320648511571246570742613e-1),
    (11, -0.2235530786388629525884427845e-1),
];

/// The dense output's coefficients d_{4..7, j} over stages 0, 5..15.
const D: [[(usize, f64); 12]; 4] = [
    [
        (0, -0.84289382761090128651353491142e1),
        (5, 0.56671495351937776962531783590),
        (6, -0.30689499459498916912797304727e1),
        (7, 0.23846676565120698287728149680e1),
        (8, 0.21170345824450282767155149946e1),
        (9, -0.87139158377797299206789907490),
        (10, 0.22404374302607882758541771650e1),
        (11, 0.63157877876946881815570249290),
        (12, -0.88990336451333310820698117400e-1),
        (13, 0.18148505520854727256656404962e2),
        (14, -0.91946323924783554000451984436e1),
        (15, -0.44360363875948939664310572000e1),
    ],
    [
        (0, 0.10427508642579134603413151009e2),
        (5, 0.24228349177525818288430175319e3),
        (6, 0.16520045171727028198505394887e3),
        (7, -0.37454675472269020279518312152e3),
        (8, -0.22113666853125306036270938578e2),
        (9, 0.77334326684722638389603898808e1),
        (10, -0.30674084731089398182061213626e2),
        (11, -0.93321305264302278729567221706e1),
        (12, 0.15697238121770843886131091075e2),
        (13, -0.31139403219565177677282850411e2),
        (14, -0.93529243588444783865713862664e1),
        (15, 0.35816841486394083752465898540e2),
    ],
    [
        (0, 0.19985053242002433820987653617e2),
        (5, -0.38703730874935176555105901742e3),
        (6, -0.18917813819516756882830838328e3),
        (7, 0.52780815920542364900561016686e3),
        (8, -0.11573902539959630126141871134e2),
        (9, 0.68812326946963000169666922661e1),
        (10, -0.10006050966910838403183860980e1),
        (11, 0.77771377980534432092869265740),
        (12, -0.27782057523535084065932004339e1),
        (13, -0.60196695231264120758267380846e2),
        (14, 0.84320405506677161018159903784e2),
        (15, 0.11992291136182789328035130030e2),
    ],
    [
        (0, -0.25693933462703749003312586129e2),
        (5, -0.15418974869023643374053993627e3),
        (6, -0.23152937917604549567536039109e3),
        (7, 0.35763911791061412378285349910e3),
        (8, 0.93405324183624310003907691704e2),
        (9, -0.37458323136451633156875139351e2),
        (10, 0.10409964950896230045147246184e3),
        (11, 0.29840293426660503123344363579e2),
        (12, -0.43533456590011143754432175058e2),
        (13, 0.96324553959188282948394950600e2),
        (14, -0.39177261675615439165231486172e2),
        (15, -0.14972683625798562581422125276e3),
    ],
];

/// `DOP853` integrator state (see the module docs).
#[derive(Debug, Clone)]
pub struct Dop853 {
    dimension: usize,
    settings: Dop853Settings,
    time: f64,
    end_time: f64,
    step: f64,
    y: Vec<f64>,
    y_new: Vec<f64>,
    y_stage: Vec<f64>,
    /// Stage derivatives; `k[0]` is f at (time, y), `k[12]` at the new point.
    k: Vec<Vec<f64>>,
    /// Continuous-extension coefficients r1..r8 of the last accepted step.
    dense: Vec<Vec<f64>>,
    dense_start: f64,
    dense_step: f64,
    dense_valid: bool,
    y_out: Vec<f64>,
    grid: Option<OutputGrid>,
    next_output: u64,
    stats: Stats,
    previous_error: f64,
    last_error: f64,
    last_rejected: bool,
    last_non_finite: Option<(usize, f64)>,
    initialised: bool,
    finished: bool,
    #[cfg(not(target_arch = "wasm32"))]
    error_profile: Option<super::ErrorProfile>,
}

enum StepOutcome {
    Accepted,
    Rejected,
}

impl Dop853 {
    /// `DOP853`'s default controller settings with these tolerances.
    pub fn default_settings(tolerances: super::Tolerances) -> Dop853Settings {
        Dop853Settings {
            tolerances,
            initial_step: None,
            max_step: f64::INFINITY,
            min_step: 0.0,
            safety: 0.9,
            beta: 0.0,
            min_factor: 1.0 / 3.0,
            max_factor: 6.0,
        }
    }

    /// Prepares an integration of `system` from (`start_time`, `initial_state`) to `end_time`,
    /// delivering samples on `grid` (if any) from `start_time` on. No right-hand side is
    /// evaluated until the first [`Integrator::advance`].
    pub fn new<S: OdeSystem + ?Sized>(
        system: &S,
        start_time: f64,
        initial_state: &[f64],
        end_time: f64,
        settings: Dop853Settings,
        grid: Option<OutputGrid>,
    ) -> Result<Self, SettingsError> {
        // the same checks as Dopri5 (one place for them)
        super::Dopri5::new(
            system,
            start_time,
            initial_state,
            end_time,
            settings.clone(),
            grid,
        )?;
        let dimension = system.dimension();
        let zeros = || vec![0.0; dimension];
        let next_output = grid.map_or(0, |g| g.first_index_at_or_after(start_time));
        Ok(Self {
            dimension,
            step: settings.initial_step.unwrap_or(0.0),
            settings,
            time: start_time,
            end_time,
            y: initial_state.to_vec(),
            y_new: zeros(),
            y_stage: zeros(),
            k: (0..ALL_STAGES).map(|_| zeros()).collect(),
            dense: (0..8).map(|_| zeros()).collect(),
            dense_start: start_time,
            dense_step: 0.0,
            dense_valid: false,
            y_out: zeros(),
            grid,
            next_output,
            stats: Stats::default(),
            previous_error: 1e-4,
            last_error: 0.0,
            last_rejected: false,
            last_non_finite: None,
            initialised: false,
            finished: false,
            #[cfg(not(target_arch = "wasm32"))]
            error_profile: None,
        })
    }

    /// The step size the controller proposes next.
    pub fn step_size(&self) -> f64 {
        self.step
    }

    pub fn end_time(&self) -> f64 {
        self.end_time
    }

    fn initialise<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
    ) -> Result<(), IntegrateError<S::Error>> {
        let t = self.time;
        system
            .derivative(t, &self.y, &mut self.k[0])
            .map_err(|source| IntegrateError::RightHandSide { time: t, source })?;
        self.stats.rhs_evaluations += 1;
        if let Some((component, value)) = first_non_finite(&self.k[0]) {
            return Err(IntegrateError::NonFiniteState {
                time: t,
                step: 0.0,
                component,
                value,
            });
        }
        if self.step <= 0.0 {
            self.step = self.initial_step(system)?;
        }
        self.initialised = true;
        Ok(())
    }

    /// Hairer's `HINIT` for order 8.
    fn initial_step<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
    ) -> Result<f64, IntegrateError<S::Error>> {
        let tol = &self.settings.tolerances;
        let mut dnf = 0.0;
        let mut dny = 0.0;
        for i in 0..self.dimension {
            let sk = tol.absolute[i] + tol.relative[i] * self.y[i].abs();
            let scaled = self.k[0][i] / sk;
            dnf += scaled * scaled;
            let scaled = self.y[i] / sk;
            dny += scaled * scaled;
        }
        let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
            1e-6
        } else {
            (dny / dnf).sqrt() * 0.01
        };
        h = h.min(self.settings.max_step).min(self.end_time - self.time);
        for i in 0..self.dimension {
            self.y_stage[i] = self.y[i] + h * self.k[0][i];
        }
        let t1 = self.time + h;
        let (first, rest) = self.k.split_at_mut(1);
        system
            .derivative(t1, &self.y_stage, &mut rest[0])
            .map_err(|source| IntegrateError::RightHandSide { time: t1, source })?;
        self.stats.rhs_evaluations += 1;
        let mut der2 = 0.0;
        for i in 0..self.dimension {
            let sk = tol.absolute[i] + tol.relative[i] * self.y[i].abs();
            let scaled = (rest[0][i] - first[0][i]) / sk;
            der2 += scaled * scaled;
        }
        let der2 = der2.sqrt() / h;
        let der12 = der2.abs().max(dnf.sqrt());
        let h1 = if der12 <= 1e-15 || !der12.is_finite() {
            (h * 1e-3).max(1e-6)
        } else {
            libm::pow(0.01 / der12, 1.0 / 8.0)
        };
        Ok((100.0 * h).min(h1).min(self.settings.max_step))
    }

    fn effective_min_step(&self) -> f64 {
        self.settings
            .min_step
            .max(16.0 * f64::EPSILON * self.time.abs().max(self.end_time.abs()))
    }

    /// y_stage = y + h Σ_j a_sj k_j for stage `s`, then k_s = f(t_s, y_stage).
    fn stage<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        s: usize,
        t_s: f64,
        h: f64,
    ) -> Result<(), IntegrateError<S::Error>> {
        let row = A[s];
        for i in 0..self.dimension {
            let mut sum = 0.0;
            for &(j, a) in row {
                sum += a * self.k[j][i];
            }
            self.y_stage[i] = self.y[i] + h * sum;
        }
        system
            .derivative(t_s, &self.y_stage, &mut self.k[s])
            .map_err(|source| IntegrateError::RightHandSide { time: t_s, source })
    }

    fn try_step<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
    ) -> Result<StepOutcome, IntegrateError<S::Error>> {
        let t = self.time;
        let min_step = self.effective_min_step();
        let mut h = self.step.min(self.settings.max_step);
        let mut last = false;
        if t + 1.01 * h >= self.end_time {
            h = self.end_time - t;
            last = true;
        }
        if h < min_step && !last {
            return Err(match self.last_non_finite {
                Some((component, value)) => IntegrateError::NonFiniteState {
                    time: t,
                    step: h,
                    component,
                    value,
                },
                None => IntegrateError::StepSizeCollapse {
                    time: t,
                    step: h,
                    min_step,
                    error_norm: self.last_error,
                },
            });
        }
        let n = self.dimension;
        let t_new = if last { self.end_time } else { t + h };
        for s in 1..STAGES {
            let t_s = if s == STAGES - 1 { t_new } else { t + C[s] * h };
            self.stage(system, s, t_s, h)?;
        }
        // the 8th-order solution (row 12 of A holds b)
        for i in 0..n {
            let mut sum = 0.0;
            for &(j, b) in A[STAGES] {
                sum += b * self.k[j][i];
            }
            self.y_new[i] = self.y[i] + h * sum;
        }
        {
            let (_, rest) = self.k.split_at_mut(STAGES);
            system
                .derivative(t_new, &self.y_new, &mut rest[0])
                .map_err(|source| IntegrateError::RightHandSide {
                    time: t_new,
                    source,
                })?;
        }
        self.stats.rhs_evaluations += STAGES as u64;

        // Hairer's combined 5th/3rd-order error estimate
        let tol = &self.settings.tolerances;
        let mut err5 = 0.0;
        let mut err3 = 0.0;
        for i in 0..n {
            let scale =
                tol.absolute[i] + tol.relative[i] * self.y[i].abs().max(self.y_new[i].abs());
            let mut increment = 0.0;
            for &(j, b) in A[STAGES] {
                increment += b * self.k[j][i];
            }
            let mut e3 = increment;
            for &(j, b) in &BHH {
                e3 -= b * self.k[j][i];
            }
            let mut e5 = 0.0;
            for &(j, e) in &E5 {
                e5 += e * self.k[j][i];
            }
            let s3 = e3 / scale;
            let s5 = e5 / scale;
            err3 += s3 * s3;
            err5 += s5 * s5;
            #[cfg(not(target_arch = "wasm32"))]
            if let Some(profile) = self.error_profile.as_mut() {
                profile.set(i, h * h * s5 * s5);
            }
        }
        let mut denominator = err5 + 0.01 * err3;
        if !(denominator > 0.0) {
            denominator = 1.0;
        }
        let error_norm = h.abs() * err5 * (1.0 / (n as f64 * denominator)).sqrt();
        let error_norm = if first_non_finite(&self.y_new).is_some() {
            f64::NAN
        } else {
            error_norm
        };
        #[cfg(not(target_arch = "wasm32"))]
        if let Some(profile) = self.error_profile.as_mut() {
            profile.finish(error_norm <= 1.0);
        }

        if !error_norm.is_finite() {
            self.last_non_finite = first_non_finite(&self.y_new)
                .or_else(|| first_non_finite(&self.k[STAGES]))
                .or(Some((0, error_norm)));
            self.last_error = error_norm;
            self.step = h * self.settings.min_factor;
            self.last_rejected = true;
            self.stats.rejected_steps += 1;
            return Ok(StepOutcome::Rejected);
        }
        self.last_error = error_norm;

        let s = &self.settings;
        let exponent = 1.0 / 8.0 - 0.2 * s.beta;
        let fac11 = libm::pow(error_norm, exponent);
        if error_norm <= 1.0 {
            let fac = (fac11 / libm::pow(self.previous_error, s.beta) / s.safety)
                .clamp(1.0 / s.max_factor, 1.0 / s.min_factor);
            let mut h_new = (h / fac).min(s.max_step);
            if self.last_rejected {
                h_new = h_new.min(h);
            }
            self.previous_error = error_norm.max(1e-4);
            self.stats.steps += 1;

            let needs_dense = match self.grid {
                Some(grid) => grid.time(self.next_output) <= t_new + grid.slack(t_new),
                None => false,
            };
            if needs_dense {
                self.dense_coefficients(system, t, h)?;
                self.dense_start = t;
                self.dense_step = h;
                self.dense_valid = true;
            } else {
                self.dense_valid = false;
            }

            std::mem::swap(&mut self.y, &mut self.y_new);
            self.k.swap(0, STAGES);
            self.time = t_new;
            self.step = h_new;
            self.last_rejected = false;
            self.last_non_finite = None;
            if last {
                self.finished = true;
            }
            Ok(StepOutcome::Accepted)
        } else {
            self.step = h / (1.0 / s.min_factor).min(fac11 / s.safety);
            self.last_rejected = true;
            self.stats.rejected_steps += 1;
            Ok(StepOutcome::Rejected)
        }
    }

    /// The three extra stages and the coefficients r1..r8 of the 7th-order continuous
    /// extension of the step (t, t + h) just accepted (y, y_new and k[0..=12] are its).
    fn dense_coefficients<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t: f64,
        h: f64,
    ) -> Result<(), IntegrateError<S::Error>> {
        for s in STAGES + 1..ALL_STAGES {
            self.stage(system, s, t + C[s] * h, h)?;
        }
        self.stats.rhs_evaluations += (ALL_STAGES - STAGES - 1) as u64;
        for i in 0..self.dimension {
            let dy = self.y_new[i] - self.y[i];
            let bspl = h * self.k[0][i] - dy;
            self.dense[0][i] = self.y[i];
            self.dense[1][i] = dy;
            self.dense[2][i] = bspl;
            self.dense[3][i] = dy - h * self.k[STAGES][i] - bspl;
            for (r, row) in D.iter().enumerate() {
                let mut sum = 0.0;
                for &(j, d) in row {
                    sum += d * self.k[j][i];
                }
                self.dense[4 + r][i] = h * sum;
            }
        }
        Ok(())
    }

    /// Delivers every grid sample up to the current time that has not been delivered yet.
    fn deliver_pending<S: OdeSystem + ?Sized, O: OutputSink<S> + ?Sized>(
        &mut self,
        system: &mut S,
        sink: &mut O,
    ) -> ControlFlow<()> {
        let Some(grid) = self.grid else {
            return ControlFlow::Continue(());
        };
        loop {
            let t_out = grid.time(self.next_output);
            if t_out > self.end_time + grid.slack(self.end_time) {
                return ControlFlow::Continue(());
            }
            let slack = grid.slack(self.time);
            if (t_out - self.time).abs() <= slack {
                self.y_out.copy_from_slice(&self.y);
            } else if t_out < self.time && self.dense_valid && t_out >= self.dense_start - slack {
                let s = (t_out - self.dense_start) / self.dense_step;
                let s1 = 1.0 - s;
                let r = &self.dense;
                for i in 0..self.dimension {
                    let conpar = r[4][i] + s * (r[5][i] + s1 * (r[6][i] + s * r[7][i]));
                    self.y_out[i] =
                        r[0][i] + s * (r[1][i] + s1 * (r[2][i] + s * (r[3][i] + s1 * conpar)));
                }
            } else {
                return ControlFlow::Continue(());
            }
            self.next_output += 1;
            self.stats.output_samples += 1;
            sink.sample(system, t_out, &self.y_out)?;
        }
    }
}

impl Integrator for Dop853 {
    fn advance<S, O>(
        &mut self,
        system: &mut S,
        max_steps: usize,
        sink: &mut O,
    ) -> Result<Progress, IntegrateError<S::Error>>
    where
        S: OdeSystem,
        O: OutputSink<S>,
    {
        if system.dimension() != self.dimension {
            return Err(SettingsError::StateLength {
                expected: self.dimension,
                actual: system.dimension(),
            }
            .into());
        }
        if !self.initialised && !self.finished {
            self.initialise(system)?;
        }
        if self.deliver_pending(system, sink).is_break() {
            return Ok(Progress::Stopped { time: self.time });
        }
        for _ in 0..max_steps {
            if self.finished {
                break;
            }
            if let StepOutcome::Accepted = self.try_step(system)? {
                if self.deliver_pending(system, sink).is_break() {
                    return Ok(Progress::Stopped { time: self.time });
                }
            }
        }
        Ok(if self.finished {
            Progress::Finished { time: self.time }
        } else {
            Progress::Running { time: self.time }
        })
    }

    fn time(&self) -> f64 {
        self.time
    }

    fn state(&self) -> &[f64] {
        &self.y
    }

    fn stats(&self) -> Stats {
        self.stats
    }

    fn is_finished(&self) -> bool {
        self.finished
    }

    #[cfg(not(target_arch = "wasm32"))]
    fn enable_error_profile(&mut self) {
        self.error_profile = Some(super::ErrorProfile::new(self.dimension));
    }

    #[cfg(not(target_arch = "wasm32"))]
    fn error_profile(&self) -> Option<&super::ErrorProfile> {
        self.error_profile.as_ref()
    }
}
