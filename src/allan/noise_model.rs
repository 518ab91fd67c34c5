//! The five gyro noise coefficients read off an Allan variance curve (IEEE Std 952, annex C):
//! `σ²(τ) = 3Q²/τ² + N²/τ + (2 ln2/π) B² + K²τ/3 + R²τ²/2`, coefficients in the input unit u
//! (Q in u·s, N in u·√s, B in u, K in u/√s, R in u/s).
//!
//! - [`FitMethod::Weighted`], the whole model at once: `c = (Q², N², B², K², R²) ≥ 0` by
//!   iteratively reweighted least squares on the variances, each step a non-negative least
//!   squares solved exactly by trying every support (2⁵ at most). The first weights are the
//!   gamma law's `ν/(2s²)` (each estimate is `σ²χ²_ν/ν`, ν its equivalent degrees of freedom);
//!   then `1/Var σ̂²` under the current model, computed exactly for the overlapping estimator
//!   (`estimate_covariance`) plus a 1 % model error (`MODEL_ERROR`).
//!   The points are correlated (neighbouring τ share most of their data), so the covariance of
//!   ĉ is the sandwich `A⁻¹ Fᵀ W Σ W F A⁻¹` with Σ the full covariance of the estimates under
//!   the fitted model; treating them as independent understated the spread of K by up to two.
//!   Intervals are `c ± z·se` at the curve's confidence, as square roots. Where the data do not
//!   show a term — its coefficient is zero, or under three standard errors (`PRESENCE_Z`) —
//!   it is dropped, the rest refitted, and it is reported as `None` (named in `notes` when it
//!   had two standard errors or more). Its share of the curve then moves into the terms kept,
//!   whose intervals would take the smaller model as known: where leaving a term out moved a
//!   kept term by more than that term's standard error, the kept term's interval is widened to
//!   take in its interval in the fit that had the dropped term, and a note says so at any z.
//!   Each dropped term is in `dropped` with its z, its upper bound and the fit that kept it.
//!   The verdict (`gof`) is `T = rᵀ Σ_r⁺ r` on the residuals r = measured − fitted Allan
//!   variance, with Σ_r their covariance under the fitted model projected through the fit
//!   (`crate::noise::goodness_of_fit_projected`), df = points − terms fitted.
//! - [`FitMethod::Slopes`], the classic reading: the tangent lines of slope −1, −½, +½, +1 on the
//!   log–log Allan deviation, where the local slope is closest (within ±0.2), read at τ = √3, 1,
//!   3 and √2 for Q, N, K and R; B is the interior minimum over 0.664 (√(2 ln2/π)). Each takes
//!   the χ² interval of the point it was read at; a term whose slope does not occur is `None`.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, Normal};

use crate::allan::terms::{Term, Terms};
use crate::allan::{AllanCurve, Kind};
use crate::error::{Error, Result};
use crate::noise::{goodness_of_fit_projected, Gof};

/// `√(2 ln 2/π)`: the flat Allan deviation of bias instability B.
pub const FLICKER_FLOOR: f64 = 0.664_282_089_490_131_5;

/// The relative accuracy of the IEEE 952 model itself on sampled data. It is a continuous-time
/// model: sampled flicker noise, anti-alias filters and the like depart from it by about a
/// per cent near τ₀, where the estimates are most precise (relative error 0.2 % at τ₀ on 1e6
/// samples). Each point's variance gets `(MODEL_ERROR·μ)²` added, so that those few points do
/// not bend the other terms (without it, B came out 0.6 % low on simulated records and its
/// intervals covered the truth in 44 of 50).
const MODEL_ERROR: f64 = 0.01;

/// The function named in errors.
const WHAT: &str = "allan::fit_noise_model";

/// How to read the coefficients: `'weighted'` or `'slopes'`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FitMethod {
    /// The whole model, weighted by each point's uncertainty.
    #[default]
    Weighted,
    /// The tangent lines of the classic reading.
    Slopes,
}

/// A coefficient with its interval at the curve's confidence (`null` ends read back as NaN).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Coefficient {
    /// The estimate.
    pub value: f64,
    /// Lower end of the interval.
    #[serde(
        default = "crate::allan::no_value",
        deserialize_with = "crate::allan::nullable_float"
    )]
    pub low: f64,
    /// Upper end.
    #[serde(
        default = "crate::allan::no_value",
        deserialize_with = "crate::allan::nullable_float"
    )]
    pub high: f64,
}

/// The five coefficients (`None`: the data do not show that term), in the input unit u:
/// Q in u·s, N in u·√s, B in u, K in u/√s, R in u/s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct NoiseModel {
    /// The coefficients.
    #[serde(flatten)]
    pub terms: Terms<Option<Coefficient>>,
    /// How they were read.
    #[serde(default)]
    pub method: FitMethod,
    /// The confidence of the intervals.
    #[serde(
        default = "crate::allan::no_value",
        deserialize_with = "crate::allan::nullable_float"
    )]
    pub confidence: f64,
    /// The fitted model's Allan deviation at each τ of the curve (weighted fit only).
    #[serde(default, deserialize_with = "crate::allan::nullable_floats")]
    pub fitted: Vec<f64>,
    /// The χ² verdict on the residuals between the measured and the fitted Allan variances,
    /// under their full covariance (weighted fit; `None` for the slope reading, which fits no
    /// curve). Rejected at 1 %: the coefficients are not to be trusted.
    #[serde(default, skip_deserializing)]
    pub gof: Option<Gof>,
    /// Warnings on the fit: terms nearly collinear over the τ range the data support, terms
    /// left out whose evidence was borderline or whose removal moved the others.
    #[serde(default)]
    pub notes: Vec<String>,
    /// The terms the weighted fit left out under [`PRESENCE_Z`] standard errors, each with the
    /// fit that kept it (empty for the slope reading).
    #[serde(default)]
    pub dropped: Vec<DroppedTerm>,
}

/// A term the weighted fit left out because the data showed it by fewer than [`PRESENCE_Z`]
/// standard errors, and the fit that still had it. Leaving a term out moves its share of the
/// curve into the others; where that moved a kept term by more than its standard error, the
/// kept term's interval is widened to take in its interval in `with` (the smaller model is not
/// known to be true), and a note says so.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct DroppedTerm {
    /// The term left out.
    pub term: Term,
    /// Its squared coefficient over its standard error (under its absence) when it was left
    /// out.
    pub z: f64,
    /// The upper end of its interval in `with`, at the curve's confidence, in the input unit.
    #[serde(
        default = "crate::allan::no_value",
        deserialize_with = "crate::allan::nullable_float"
    )]
    pub upper: f64,
    /// The fit with the term kept: every coefficient with its interval.
    pub with: Terms<Option<Coefficient>>,
    /// That fit's χ² verdict.
    #[serde(default, skip_deserializing)]
    pub gof: Option<Gof>,
    /// The kept terms whose interval was widened to take in their interval in `with`.
    #[serde(default)]
    pub widened: Vec<Term>,
}

impl NoiseModel {
    /// The keys of a `fitNoiseModel` result besides the five coefficients'.
    pub const OTHER_KEYS: [&'static str; 6] =
        ["method", "confidence", "fitted", "gof", "notes", "dropped"];

    /// Refuses, by its keys, an object that is not a `fitNoiseModel` result (a model comes back
    /// from JS, and serde reads a flattened struct without looking at the keys it does not
    /// know: a misspelt or snake_case coefficient, a `fitGmwm` or `analyzeNoise` result read
    /// as a model with no coefficient at all). The error names the first unknown key and the
    /// keys expected, with a hint for the results of the other fits.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming the key.
    pub fn check_keys<'a>(
        keys: impl IntoIterator<Item = &'a str>,
        what: &'static str,
        arg: &str,
    ) -> Result<()> {
        // The key is quoted, not in backticks: the JS message camel-cases backticked names, and
        // a snake_case key must be named as it was written.
        let keys: Vec<&str> = keys.into_iter().collect();
        let known =
            |k: &str| Term::ALL.iter().any(|t| t.key() == k) || Self::OTHER_KEYS.contains(&k);
        let Some(unknown) = keys.iter().find(|k| !known(k)) else {
            return Ok(());
        };
        let hint = if keys.contains(&"terms") {
            " This is a fitGmwm result: its terms are per GMWM term (WN, RW, GM, …), not the \
             five IEEE 952 coefficients; pass it to filterConfig or kalibrYaml, which read it."
                .to_string()
        } else if keys.contains(&"model") && keys.contains(&"curve") {
            " This looks like an analyzeNoise result: pass its `model` (its `converted` is \
             converted already)."
                .to_string()
        } else {
            String::new()
        };
        let expected: Vec<&str> = Term::ALL
            .iter()
            .map(|t| t.key())
            .chain(Self::OTHER_KEYS)
            .collect();
        Err(Error::InvalidInput {
            what,
            message: format!(
                "{arg}: unknown key \"{unknown}\" (expected a fitNoiseModel result, with keys {}).{hint}",
                expected.join(", ")
            ),
        })
    }

    /// Refuses a model that no fit returns, before it is converted or written to a file (a
    /// model comes back from JS, where any number can be put in it): a coefficient whose value
    /// is not finite and ≥ 0, an interval end that is negative or infinite (NaN, JS `null`, is
    /// "no interval"), or a confidence outside (0, 1). `what` is the function that refuses it,
    /// `arg` where the model is (`model`, `gyro axis x`).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming the term, the end and the value found.
    pub fn check(&self, what: &'static str, arg: &str) -> Result<()> {
        let refuse = |message: String| Err(Error::InvalidInput { what, message });
        for (term, c) in self.terms.iter() {
            let Some(c) = c else { continue };
            let field = term.field();
            if !(c.value.is_finite() && c.value >= 0.0) {
                return refuse(format!(
                    "{arg}: `{field}`.value = {}, not a finite value ≥ 0 (expected a \
                     fitNoiseModel result)",
                    c.value
                ));
            }
            for (end, v) in [("low", c.low), ("high", c.high)] {
                if !(v.is_nan() || v.is_finite() && v >= 0.0) {
                    return refuse(format!(
                        "{arg}: `{field}`.{end} = {v}, not a finite value ≥ 0 or null (expected \
                         a fitNoiseModel result)"
                    ));
                }
            }
        }
        let c = self.confidence;
        if !(c.is_nan() || c > 0.0 && c < 1.0) {
            return refuse(format!(
                "{arg}: confidence = {}, not between 0 and 1 (or null)",
                self.confidence
            ));
        }
        Ok(())
    }
}

/// What [`fit_noise_model`] is asked: the method and the terms allowed (all by default).
#[derive(Debug, Clone, PartialEq, Eq, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FitOptions {
    /// How to read the coefficients.
    pub method: FitMethod,
    /// The terms the model may have; `None`: all five.
    pub terms: Option<Vec<Term>>,
}

impl FitOptions {
    /// The allowed terms as flags.
    pub fn allowed(&self) -> Terms<bool> {
        match &self.terms {
            None => Terms::from_fn(|_| true),
            Some(list) => Terms::from_fn(|t| list.contains(&t)),
        }
    }
}

/// The basis of the model at τ: `σ²(τ) = Σ cⱼ fⱼ(τ)`, c = (Q², N², B², K², R²).
pub fn basis(tau: f64) -> [f64; 5] {
    [
        3.0 / (tau * tau),
        1.0 / tau,
        FLICKER_FLOOR * FLICKER_FLOOR,
        tau / 3.0,
        tau * tau / 2.0,
    ]
}

/// The model's Allan deviation at τ for coefficients Q, N, B, K, R (absent ones zero). An
/// absent term adds nothing, even where its basis function overflows (τ² beyond f64 at a
/// rate of 1e-300 Hz: 0·∞ made the fitted curve NaN, the report's case #821).
pub fn model_deviation(coefficients: [f64; 5], tau: f64) -> f64 {
    basis(tau)
        .iter()
        .zip(coefficients)
        .map(|(f, c)| if c == 0.0 { 0.0 } else { f * c * c })
        .sum::<f64>()
        .sqrt()
}

/// The deviations [`fit_noise_model`] accepts (zero aside): their variances and the squares of
/// those stay finite and normal.
pub const DEV_RANGE: (f64, f64) = (1e-70, 1e70);

/// Fits the noise model to `curve` (an `adev` or `oadev` curve with intervals), using only
/// the terms marked in `terms` (Q, N, B, K, R; all by default).
///
/// ```
/// use gyrokit::allan::noise_model::{fit_noise_model, FitMethod};
/// use gyrokit::allan::simulate::{simulate_gyro, GyroNoise};
/// use gyrokit::allan::terms::Terms;
/// use gyrokit::allan::{allan_deviation, AllanOptions};
/// let noise = GyroNoise { angle_random_walk: 0.05, rate_random_walk: 1e-3, ..GyroNoise::default() };
/// let y = simulate_gyro(100.0, 200_000, 1, &noise)?;
/// let curve = allan_deviation(&y, &AllanOptions::new(100.0))?;
/// let model = fit_noise_model(&curve, FitMethod::Weighted, Terms::splat(true))?;
/// let n = model.terms.angle_random_walk.expect("N is shown by the data");
/// assert!((n.value / 0.05 - 1.0).abs() < 0.03 && n.low < n.value && n.value < n.high);
/// assert!(model.terms.rate_ramp.is_none());
/// # Ok::<(), gyrokit::Error>(())
/// ```
///
/// # Errors
/// [`Error::InvalidInput`] for another kind of deviation, a curve without degrees of freedom
/// (computed with `confidence: None`), a deviation outside [`DEV_RANGE`] ("values too large
/// or too small"), or fewer usable points than terms.
pub fn fit_noise_model(
    curve: &AllanCurve,
    method: FitMethod,
    terms: Terms<bool>,
) -> Result<NoiseModel> {
    curve.check(WHAT)?;
    // The fit works on variances (dev²) and their squares: beyond these bounds they overflow
    // or vanish, and nalgebra's SVD panics on the non-finite matrix (bug 4 of the report).
    if let Some(i) = curve
        .dev
        .iter()
        .position(|&d| d != 0.0 && !(DEV_RANGE.0..=DEV_RANGE.1).contains(&d))
    {
        return Err(Error::InvalidInput {
            what: WHAT,
            message: format!(
                "dev[{i}] = {:e}: values too large or too small for the noise-model fit \
                 (deviations from {:e} to {:e}; rescale the record's unit)",
                curve.dev[i], DEV_RANGE.0, DEV_RANGE.1
            ),
        });
    }
    let terms = terms.into_array();
    let allowed = match method {
        FitMethod::Weighted => matches!(curve.kind, Kind::Oadev),
        FitMethod::Slopes => matches!(curve.kind, Kind::Adev | Kind::Oadev),
    };
    if !allowed {
        return Err(Error::InvalidInput {
            what: WHAT,
            message: format!(
                "the IEEE 952 model is that of the Allan variance: the weighted fit needs an 'oadev' \
                 curve (its uncertainty is computed for the overlapping estimator), the slopes an \
                 'adev' or 'oadev' one; found {:?}",
                curve.kind
            ),
        });
    }
    if curve.edf.len() != curve.tau.len() || !(curve.confidence > 0.0 && curve.confidence < 1.0) {
        return Err(Error::InvalidInput {
            what: WHAT,
            message: "the curve has no degrees of freedom: compute it with a confidence".into(),
        });
    }
    match method {
        FitMethod::Weighted => weighted(curve, terms),
        FitMethod::Slopes => slopes(curve, terms),
    }
}

/// One point of the curve used by the fit.
struct Point {
    tau: f64,
    variance: f64,
    edf: f64,
    /// Averaging factor and number of terms of the estimate.
    m: usize,
    count: usize,
}

fn weighted(curve: &AllanCurve, terms: [bool; 5]) -> Result<NoiseModel> {
    let points: Vec<Point> = (0..curve.tau.len())
        .filter(|&i| curve.edf[i].is_finite() && curve.edf[i] > 0.0 && curve.dev[i] > 0.0)
        .map(|i| Point {
            tau: curve.tau[i],
            variance: curve.dev[i] * curve.dev[i],
            edf: curve.edf[i],
            m: (curve.tau[i] * curve.rate).round() as usize,
            count: curve.count[i],
        })
        .collect();
    let wanted = terms.iter().filter(|&&t| t).count();
    if points.len() < wanted.max(1) + 1 {
        return Err(Error::InvalidInput {
            what: WHAT,
            message: format!(
                "{} points with degrees of freedom are too few for {wanted} terms",
                points.len()
            ),
        });
    }
    let tau0 = 1.0 / curve.rate;
    let steps = select_terms(&points, terms, tau0);
    let fit = &steps[steps.len() - 1].fit;
    let z = Normal::standard().inverse_cdf(0.5 + curve.confidence / 2.0);
    // Each present term's interval, on the squared coefficient.
    let mut bounds = [(f64::NAN, f64::NAN); 5];
    for j in (0..5).filter(|&j| fit.c[j] > 0.0) {
        bounds[j] = squared_interval(fit.c[j], fit.variances[j], z);
    }
    let mut notes = Vec::new();
    let mut dropped = Vec::new();
    for pair in steps.windows(2) {
        let (before, after) = (&pair[0], &pair[1].fit);
        let Some((j, term_z)) = before.left_out else {
            continue;
        };
        let with = coefficients(&before.fit.c, &before.fit.variances, z);
        // The terms of the final fit that leaving this one out moved by more than their
        // standard error in the fit without it (what that fit's interval takes for known).
        let mut moved = Vec::new();
        for i in (0..5).filter(|&i| fit.c[i] > 0.0 && after.c[i] > 0.0 && before.fit.c[i] > 0.0) {
            let se = after.variances[i].sqrt();
            let shift = after.c[i] - before.fit.c[i];
            if shift.abs() > se {
                let (low, high) = squared_interval(before.fit.c[i], before.fit.variances[i], z);
                bounds[i] = (bounds[i].0.min(low), bounds[i].1.max(high));
                moved.push((i, shift / se, (before.fit.c[i] / after.c[i]).sqrt() - 1.0));
            }
        }
        let upper = with[Term::ALL[j]].map_or(f64::NAN, |c| c.high);
        if term_z >= NOTE_Z || !moved.is_empty() {
            notes.push(dropped_note(j, term_z, upper, &moved, curve.confidence));
        }
        dropped.push(DroppedTerm {
            term: Term::ALL[j],
            z: term_z,
            upper,
            with,
            gof: before.fit.gof,
            widened: moved.iter().map(|&(i, ..)| Term::ALL[i]).collect(),
        });
    }
    let coefficient = |j: usize| -> Option<Coefficient> {
        (fit.c[j] > 0.0).then(|| Coefficient {
            value: fit.c[j].sqrt(),
            low: bounds[j].0.max(0.0).sqrt(),
            high: bounds[j].1.sqrt(),
        })
    };
    let roots = fit.c.map(|v| v.max(0.0).sqrt());
    Ok(NoiseModel {
        terms: Terms::from_fn(|t| coefficient(t.index())),
        method: FitMethod::Weighted,
        confidence: curve.confidence,
        fitted: curve
            .tau
            .iter()
            .map(|&t| model_deviation(roots, t))
            .collect(),
        gof: fit.gof,
        notes,
        dropped,
    })
}

/// `c ± z·se` on a squared coefficient.
fn squared_interval(c: f64, variance: f64, z: f64) -> (f64, f64) {
    let se = variance.sqrt();
    (c - z * se, c + z * se)
}

/// A value to three significant digits, in fixed notation from 1e-3 to 1e4.
fn three_digits(x: f64) -> String {
    if x.is_finite() && x != 0.0 && (1e-3..1e4).contains(&x.abs()) {
        let decimals = (2.0 - x.abs().log10().floor()).max(0.0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.2e}")
    }
}

/// A relative change as a signed percentage to two significant digits (`+0.27 %`, `-17 %`).
fn percent(change: f64) -> String {
    let p = 100.0 * change;
    let decimals = (1.0 - p.abs().log10().floor()).clamp(0.0, 3.0) as usize;
    format!("{p:+.decimals$} %")
}

/// The coefficients of a fit with their intervals at `z` standard errors.
fn coefficients(c: &[f64; 5], variances: &[f64; 5], z: f64) -> Terms<Option<Coefficient>> {
    Terms::from_fn(|t| {
        let j = t.index();
        (c[j] > 0.0).then(|| {
            let (low, high) = squared_interval(c[j], variances[j], z);
            Coefficient {
                value: c[j].sqrt(),
                low: low.max(0.0).sqrt(),
                high: high.sqrt(),
            }
        })
    })
}

/// The note on a term left out at `z` standard errors: its upper bound, and the kept terms it
/// moved (`(term, shift in its standard errors, relative change of the coefficient)`, the
/// change being what keeping the term would do).
fn dropped_note(
    j: usize,
    z: f64,
    upper: f64,
    moved: &[(usize, f64, f64)],
    confidence: f64,
) -> String {
    let mut note = format!(
        "{} left out: {z:.1} standard errors, under the {PRESENCE_Z} needed (at most {} {} at \
         {:.0} %, u the samples' unit)",
        TERM_NAMES[j],
        three_digits(upper),
        TERM_UNITS[j],
        100.0 * confidence
    );
    if !moved.is_empty() {
        let changes: Vec<String> = moved
            .iter()
            .map(|&(i, shift, change)| {
                format!(
                    "{} by {} ({:.1} of its standard errors)",
                    TERM_NAMES[i],
                    percent(change),
                    shift.abs()
                )
            })
            .collect();
        let symbols: Vec<&str> = moved.iter().map(|&(i, ..)| Term::ALL[i].symbol()).collect();
        let whose = if symbols.len() == 1 {
            format!("the interval of {} is", symbols[0])
        } else {
            format!("the intervals of {} are", symbols.join(" and "))
        };
        note += &format!(
            ". Kept, it would change {}: {whose} widened to take in that fit's",
            changes.join(", ")
        );
    }
    note
}

/// One fit on a support: the coefficients, the fit's weights, the variances of ĉ (∞ off the
/// support) and the verdict.
struct SupportFit {
    c: [f64; 5],
    variances: [f64; 5],
    /// The variances under the null of each term's test: the ramp's cross term, which
    /// vanishes with R = 0, left out (see [`select_terms`]).
    null_variances: [f64; 5],
    gof: Option<Gof>,
}

/// Fits c ≥ 0 on the allowed terms, with the covariance of ĉ and the verdict.
fn fit_support(points: &[Point], allowed: [bool; 5], tau0: f64) -> SupportFit {
    let (c, weights) = fit_coefficients(points, allowed, tau0);
    let noise = points_covariance(points, &c, tau0);
    let n = points.len();
    let cross = DMatrix::from_fn(n, n, |i, j| {
        ramp_covariance(&points[i], &points[j], &c, tau0)
    });
    let null = sandwich_covariance(points, &c, &weights, &noise);
    let sigma = noise + cross;
    SupportFit {
        c,
        null_variances: null,
        variances: sandwich_covariance(points, &c, &weights, &sigma),
        gof: verdict(points, &c, &weights, &sigma),
    }
}

/// The presence rule: the least significant present term under [`PRESENCE_Z`] standard errors
/// goes, and the rest is refitted; a term whose removal turns a fit its verdict accepts into
/// one it rejects is needed and stays (at [`REJECT_LEVEL`]), the next weakest going instead. The standard error is the one under the term's null
/// (`null_variances`): the ramp's cross term is ∝ R² and absent when there is no ramp; with it,
/// the ramp of N + K + R passed in 1 of 50 seeds, its honest interval being about ±50 %. Each
/// fit is returned, with the term it then left out, so that [`weighted`] can name the terms and
/// widen the intervals they moved. (Backward elimination by the rise of the verdict's
/// statistic, Δχ² < 6.63, was measured beside it and added more spurious terms: 3 and 4 of 50
/// on Q+N+B and N+K+R against 1 and 0.)
fn select_terms(points: &[Point], terms: [bool; 5], tau0: f64) -> Vec<Step> {
    let mut allowed = terms;
    let mut steps = Vec::new();
    // Terms under PRESENCE_Z that the fit cannot do without (kept from then on).
    let mut needed = [false; 5];
    loop {
        let fit = fit_support(points, allowed, tau0);
        for (a, c) in allowed.iter_mut().zip(fit.c) {
            *a &= c > 0.0;
        }
        let mut weak: Vec<(usize, f64)> = (0..5)
            .filter(|&j| allowed[j] && !needed[j])
            .map(|j| (j, fit.c[j] / fit.null_variances[j].sqrt()))
            .filter(|(_, z)| z.is_nan() || *z < PRESENCE_Z)
            .collect();
        weak.sort_by(|a, b| a.1.total_cmp(&b.1));
        // The weakest term the fit can do without: one whose removal turns a fit its verdict
        // accepts into one it rejects is needed, whatever its z (the Wald z of nearly collinear
        // terms, B and K over a short record, is small while the fit without one misses the
        // curve). A rise of the statistic alone is no test here: see above.
        let mut weakest = None;
        for (term, z) in weak {
            if allowed.iter().filter(|&&a| a).count() > 1 {
                let mut without = allowed;
                without[term] = false;
                let after = fit_support(points, without, tau0);
                if let (Some(with), Some(after)) = (fit.gof, after.gof) {
                    if !with.rejected(REJECT_LEVEL) && after.rejected(REJECT_LEVEL) {
                        needed[term] = true;
                        continue;
                    }
                }
            }
            weakest = Some((term, z));
            break;
        }
        if let Some((term, _)) = weakest {
            allowed[term] = false;
        }
        // The last term is kept, however weak: the fit needs one.
        if weakest.is_none() || !allowed.iter().any(|&a| a) {
            steps.push(Step {
                fit,
                left_out: None,
            });
            return steps;
        }
        steps.push(Step {
            fit,
            left_out: weakest.filter(|(_, z)| z.is_finite()),
        });
    }
}

/// One fit of [`select_terms`], and the term it then left out with its z (`None` on the last,
/// the fit shown, and where the z was not a number).
struct Step {
    fit: SupportFit,
    left_out: Option<(usize, f64)>,
}

/// The terms' names in notes.
const TERM_NAMES: [&str; 5] = [
    "quantization Q",
    "angle random walk N",
    "bias instability B",
    "rate random walk K",
    "rate ramp R",
];

/// A term is shown by the data when its coefficient is at least this many standard errors:
/// at two, sampled flicker noise (not flat at τ₀) made a quantization term appear in 3 of 25
/// simulated records without one.
const PRESENCE_Z: f64 = 3.0;

/// A term under [`PRESENCE_Z`] is kept when the fit with it passes its verdict at this level
/// and the fit without it does not (the level at which the page calls a fit rejected).
const REJECT_LEVEL: f64 = 0.01;

/// A term dropped at this many standard errors or more is named in the notes (at any z when
/// leaving it out moved a kept term by more than that term's standard error).
const NOTE_Z: f64 = 2.0;

/// The units of the terms, u the samples' unit.
const TERM_UNITS: [&str; 5] = ["u·s", "u·√s", "u", "u/√s", "u/s"];

/// The χ² verdict on the residuals `sᵢ − μᵢ(ĉ)` under their covariance Σ, projected through
/// the fit (the weights are diagonal, not Σ⁻¹): [`goodness_of_fit_projected`] with the
/// Jacobian `F` on the support of ĉ, df = points − terms fitted. Everything is taken relative
/// to μ (the statistic is invariant) so that the units do not reach the eigenvalue cut-off.
fn verdict(points: &[Point], c: &[f64; 5], weights: &[f64], sigma: &DMatrix<f64>) -> Option<Gof> {
    let support: Vec<usize> = (0..5).filter(|&j| c[j] > 0.0).collect();
    let mu: Vec<f64> = points.iter().map(|p| model_variance(c, p.tau)).collect();
    if support.is_empty() || mu.iter().any(|m| !(m.is_finite() && *m > 0.0)) {
        return None;
    }
    let n = points.len();
    let residuals: Vec<f64> = (0..n).map(|i| points[i].variance / mu[i] - 1.0).collect();
    let covariance = DMatrix::from_fn(n, n, |i, k| sigma[(i, k)] / (mu[i] * mu[k]));
    let jacobian = DMatrix::from_fn(n, support.len(), |i, a| {
        basis(points[i].tau)[support[a]] / mu[i]
    });
    let relative: Vec<f64> = (0..n).map(|i| weights[i] * mu[i] * mu[i]).collect();
    goodness_of_fit_projected(&residuals, &covariance, &jacobian, &relative).ok()
}

/// The covariance of the points' variance estimates under the model c from its noise
/// ([`estimate_covariance`]), plus the model error on the diagonal. Σ, which gives the
/// intervals and the verdict, adds the ramp's cross term ([`ramp_covariance`], in
/// [`fit_support`]); the fit's weights and the presence test leave it out (it lies along the
/// ramp's own column and only widens R's interval).
fn points_covariance(points: &[Point], c: &[f64; 5], tau0: f64) -> DMatrix<f64> {
    let n = points.len();
    DMatrix::from_fn(n, n, |i, j| {
        let model_error = if i == j {
            (MODEL_ERROR * model_variance(c, points[i].tau)).powi(2)
        } else {
            0.0
        };
        estimate_covariance(&points[i], &points[j], c, tau0) + model_error
    })
}

/// The ramp's cross term in `Cov(σ̂²(m₁), σ̂²(m₂))`. A ramp R adds the constant `R τ²` to every
/// second difference `v_i`, so `σ̂² = Σ v²/(2τ²n)` gains `R v̄` (v̄ the noise's mean second
/// difference) and its covariance `R² Cov(v̄₁, v̄₂)`. The sum of the v telescopes to the ends of
/// the record: `Σ v = τ₀ (T^end·y − T^start·y)`, T a triangle of width 2m and area m² on y. For
/// a rate random walk (`γ² = K²τ₀` per sample) the two ends differ by a walk over n samples:
/// `Cov(Σv₁, Σv₂) ≈ τ₀² γ² m₁² m₂² min(n₁, n₂)`; for white rate (`σ² = N²/τ₀`) the ends are
/// independent: `2 τ₀² σ² Σ_t T₁(t) T₂(t)` (the triangles aligned at each end). Quantization
/// and flicker are left out (the first telescopes to nothing; the second is flat where R
/// shows). The same term in GMWM (`crate::noise::covariance`) took the drift's coverage from
/// 27 to 49 of 50 seeds.
fn ramp_covariance(p1: &Point, p2: &Point, c: &[f64; 5], tau0: f64) -> f64 {
    if c[4] <= 0.0 {
        return 0.0;
    }
    let (m1, m2) = (p1.m as f64, p2.m as f64);
    let (n1, n2) = (p1.count as f64, p2.count as f64);
    let white = c[1] / tau0;
    let walk = c[3] * tau0;
    let sum = tau0
        * tau0
        * (2.0 * white * triangle_product(m1, m2) + walk * m1 * m1 * m2 * m2 * n1.min(n2));
    c[4] * sum / (n1 * n2)
}

/// `∫ T₁ T₂` for the triangles `T_m(t) = min(t, 2m − t)` on [0, 2m], both from t = 0: the
/// product is quadratic between the kinks m₁, m₂, 2m₁, 2m₂, so Simpson's rule on each piece
/// is exact.
fn triangle_product(m1: f64, m2: f64) -> f64 {
    let tri = |m: f64, t: f64| t.min(2.0 * m - t).max(0.0);
    let f = |t: f64| tri(m1, t) * tri(m2, t);
    let mut kinks = [0.0, m1, m2, 2.0 * m1, 2.0 * m2];
    kinks.sort_by(f64::total_cmp);
    let end = 2.0 * m1.min(m2);
    kinks
        .windows(2)
        .filter(|w| w[0] < end)
        .map(|w| {
            let (a, b) = (w[0], w[1].min(end));
            (b - a) / 6.0 * (f(a) + 4.0 * f(0.5 * (a + b)) + f(b))
        })
        .sum()
}

/// The fit of c ≥ 0 on the allowed terms by iteratively reweighted least squares, and its final
/// weights. The first weights are the gamma law's `ν/(2s²)` at the data s; then `1/Var(σ̂²)` of
/// each point under the current model ([`estimate_covariance`]), which depends on the data only
/// through the fit (weights from each point's own noise identification and estimate would add
/// their own scatter and bias), until the model stops changing.
fn fit_coefficients(points: &[Point], allowed: [bool; 5], tau0: f64) -> ([f64; 5], Vec<f64>) {
    let mut weights: Vec<f64> = points
        .iter()
        .map(|p| p.edf / (2.0 * p.variance * p.variance))
        .collect();
    let mut c = [0.0; 5];
    let mut mu: Vec<f64> = points.iter().map(|p| p.variance).collect();
    for _ in 0..50 {
        c = weighted_nnls(points, &weights, allowed);
        let next_mu: Vec<f64> = points.iter().map(|p| model_variance(&c, p.tau)).collect();
        let change = mu
            .iter()
            .zip(&next_mu)
            .map(|(a, b)| ((a - b) / a).abs())
            .fold(0.0, f64::max);
        // A model of zero somewhere (every term dropped) keeps the last weights.
        if next_mu.iter().any(|m| m.is_nan() || *m <= 0.0) || change < 1e-10 {
            break;
        }
        mu = next_mu;
        weights = points
            .iter()
            .zip(&mu)
            .map(|(p, m)| 1.0 / (estimate_covariance(p, p, &c, tau0) + (MODEL_ERROR * m).powi(2)))
            .collect();
    }
    (c, weights)
}

/// `Σ cⱼ fⱼ(τ)`: the model's Allan variance for squared coefficients c.
fn model_variance(c: &[f64; 5], tau: f64) -> f64 {
    basis(tau)
        .iter()
        .zip(c)
        .map(|(f, &c)| if c == 0.0 { 0.0 } else { f * c })
        .sum()
}

/// `min Σ wᵢ (sᵢ - Σ cⱼ fⱼ(τᵢ))²` over c ≥ 0 on the allowed terms: exactly,
/// as the best of the unconstrained solutions on every support that come out non-negative
/// (the non-negative optimum is one of them).
fn weighted_nnls(points: &[Point], weights: &[f64], allowed: [bool; 5]) -> [f64; 5] {
    let rows: Vec<([f64; 5], f64)> = points
        .iter()
        .zip(weights)
        .map(|(p, w)| {
            let w = w.sqrt();
            (basis(p.tau).map(|f| f * w), p.variance * w)
        })
        .collect();
    let mut best = ([0.0; 5], rows.iter().map(|(_, s)| s * s).sum::<f64>());
    for support in 1u32..32 {
        let columns: Vec<usize> = (0..5)
            .filter(|&j| support & (1 << j) != 0 && allowed[j])
            .collect();
        if columns.len() != support.count_ones() as usize || columns.len() > rows.len() {
            continue;
        }
        // Columns scaled to unit norm: the basis spans many decades.
        let scale: Vec<f64> = columns
            .iter()
            .map(|&j| rows.iter().map(|(f, _)| f[j] * f[j]).sum::<f64>().sqrt())
            .collect();
        let a = DMatrix::from_fn(rows.len(), columns.len(), |i, k| {
            rows[i].0[columns[k]] / scale[k]
        });
        let b = DVector::from_iterator(rows.len(), rows.iter().map(|(_, s)| *s));
        if a.iter().chain(b.iter()).any(|v| !v.is_finite()) {
            continue; // nalgebra's SVD panics on NaN/∞
        }
        let Ok(solution) = a.clone().svd(true, true).solve(&b, 1e-14) else {
            continue;
        };
        if solution.iter().any(|v| v.is_nan() || *v < 0.0) {
            continue;
        }
        let residual = (&a * &solution - &b).norm_squared();
        if residual < best.1 {
            let mut c = [0.0; 5];
            for (k, &j) in columns.iter().enumerate() {
                c[j] = solution[k] / scale[k];
            }
            best = (c, residual);
        }
    }
    best.0
}

/// The variances of ĉ, allowing for the correlation between the points: the estimate solves
/// `Fᵀ W (s - F c) = 0` with the fit's weights W, so `Cov ĉ = A⁻¹ Fᵀ W Σ W F A⁻¹`, `A = Fᵀ W F`
/// (on the support of c; ∞ elsewhere), with Σ the covariance of the variance estimates under
/// the fitted model ([`estimate_covariance`]). Treating the points as independent instead
/// understates the spread by a factor of up to about two for K.
fn sandwich_covariance(
    points: &[Point],
    c: &[f64; 5],
    weights: &[f64],
    sigma: &DMatrix<f64>,
) -> [f64; 5] {
    let support: Vec<usize> = (0..5).filter(|&j| c[j] > 0.0).collect();
    let mut variances = [f64::INFINITY; 5];
    if support.is_empty() {
        return variances;
    }
    let (n, k) = (points.len(), support.len());
    let mut wf = DMatrix::<f64>::zeros(n, k); // W F
    let mut f = DMatrix::<f64>::zeros(n, k);
    for (i, (p, &w)) in points.iter().zip(weights).enumerate() {
        let basis = basis(p.tau);
        for (a, &j) in support.iter().enumerate() {
            f[(i, a)] = basis[j];
            wf[(i, a)] = w * basis[j];
        }
    }
    let a = f.transpose() * &wf;
    let Some(a_inverse) = a.try_inverse() else {
        return variances;
    };
    let meat = wf.transpose() * sigma * &wf;
    let covariance = &a_inverse * meat * &a_inverse;
    for (a, &j) in support.iter().enumerate() {
        variances[j] = covariance[(a, a)].max(0.0);
    }
    variances
}

/// The generalised covariance of the phase at a lag of `lag` samples under the model
/// c = (Q², N², B², K², R²): white phase `Q² δ`, random-walk phase `-N²|h|/2`, flicker rate
/// `B² h² ln|h| / (2π)`, integrated random walk `K²|h|³/12` (h = lag τ₀; the ramp is not random).
/// Second differences annihilate lines, so these give their covariances exactly; each term
/// reproduces its Allan variance (e.g. `2[K(2τ) - 4K(τ)]/(2τ²) = K²τ/3`).
fn phase_covariance(c: &[f64; 5], lag: i64, tau0: f64) -> f64 {
    if lag == 0 {
        return c[0];
    }
    let h = lag.unsigned_abs() as f64 * tau0;
    -c[1] * h / 2.0 + c[2] * h * h * h.ln() / (2.0 * std::f64::consts::PI) + c[3] * h * h * h / 12.0
}

/// Beyond this ratio of averaging factors two points are taken as uncorrelated (their
/// correlation is then below about 0.1 for every power-law noise).
const MAX_RATIO: usize = 64;

/// `Cov(σ̂²(m₁), σ̂²(m₂))` of the overlapping Allan variance under the model c, for Gaussian
/// noise: with `vᵢ = x_{i+2m} - 2x_{i+m} + x_i` and `σ̂² = Σ vᵢ²/(2τ² n)`,
/// `Cov = 2 Σ_k N(k) C(k)² / (n₁ n₂ 4τ₁²τ₂²)`, `C(k) = Cov(v⁽¹⁾ᵢ, v⁽²⁾ᵢ₊ₖ)` from the phase
/// covariance and `N(k)` the number of index pairs at offset k. C vanishes once the two windows
/// stop overlapping, except for flicker noise, whose tail (∝ k⁻⁴) is summed over as far again.
/// For long windows k runs in steps of m₁/8 (a Riemann sum, good to about 1 %).
fn estimate_covariance(p1: &Point, p2: &Point, c: &[f64; 5], tau0: f64) -> f64 {
    let (p1, p2) = if p1.m <= p2.m { (p1, p2) } else { (p2, p1) };
    let (m1, m2) = (p1.m as i64, p2.m as i64);
    if p2.m > MAX_RATIO * p1.m || p1.m == 0 {
        return 0.0;
    }
    let (n1, n2) = (p1.count as i64, p2.count as i64);
    const W: [f64; 3] = [1.0, -2.0, 1.0];
    // C(k) of the continuous terms, and the white-phase part, nonzero only where two of the
    // nine sample points coincide: k = a m₁ - b m₂.
    let smooth = [0.0, c[1], c[2], c[3], 0.0];
    let cross = |k: i64, c: &[f64; 5]| -> f64 {
        let mut sum = 0.0;
        for (a, wa) in W.iter().enumerate() {
            for (b, wb) in W.iter().enumerate() {
                sum += wa * wb * phase_covariance(c, k + b as i64 * m2 - a as i64 * m1, tau0);
            }
        }
        sum
    };
    let pairs = |k: i64| (n1.min(n2 - k) - 0i64.max(-k)).max(0) as f64;
    let margin = if c[2] > 0.0 { 2 * (m1 + m2) } else { 0 };
    let step = (m1 / 8).max(1);
    let (first, last) = (-2 * m2 - margin, 2 * m1 + margin);
    let mut sum = 0.0;
    let mut k = first - first.rem_euclid(step);
    while k <= last {
        let ck = cross(k, &smooth);
        sum += pairs(k) * ck * ck * step as f64;
        k += step;
    }
    if c[0] > 0.0 {
        let mut special: Vec<i64> = (0..3)
            .flat_map(|a| (0..3).map(move |b| a * m1 - b * m2))
            .collect();
        special.sort_unstable();
        special.dedup();
        for k in special {
            let (total, continuous) = (cross(k, c), cross(k, &smooth));
            sum += pairs(k) * (total * total - continuous * continuous);
        }
    }
    let scale = 4.0 * p1.tau * p1.tau * p2.tau * p2.tau * n1 as f64 * n2 as f64;
    2.0 * sum / scale
}

/// The tangent-line reading.
fn slopes(curve: &AllanCurve, terms: [bool; 5]) -> Result<NoiseModel> {
    let n = curve.tau.len();
    if n < 3 {
        return Err(Error::InvalidInput {
            what: WHAT,
            message: format!("the slope reading needs at least 3 points, the curve has {n}"),
        });
    }
    let ln_tau: Vec<f64> = curve.tau.iter().map(|t| t.ln()).collect();
    let ln_dev: Vec<f64> = curve.dev.iter().map(|d| d.ln()).collect();
    // The local slope between points i and i+1.
    let slope: Vec<f64> = (0..n - 1)
        .map(|i| (ln_dev[i + 1] - ln_dev[i]) / (ln_tau[i + 1] - ln_tau[i]))
        .collect();
    // A point's interval, as factors of its deviation.
    let interval = |i: usize, value: f64| -> Coefficient {
        let (low, high) = (curve.low[i] / curve.dev[i], curve.high[i] / curve.dev[i]);
        Coefficient {
            value,
            low: if low.is_finite() {
                value * low
            } else {
                f64::NAN
            },
            high: if high.is_finite() {
                value * high
            } else {
                f64::NAN
            },
        }
    };
    const TOLERANCE: f64 = 0.2;
    // The line of slope `target` through the segment whose slope is closest, read at `at`.
    let tangent = |target: f64, at: f64| -> Option<Coefficient> {
        let (i, s) = slope
            .iter()
            .enumerate()
            .min_by(|a, b| (a.1 - target).abs().total_cmp(&(b.1 - target).abs()))?;
        if (s - target).abs() > TOLERANCE {
            return None;
        }
        // Through the segment's midpoint in log–log; the interval of its better-known end.
        let (mid_tau, mid_dev) = (
            (ln_tau[i] + ln_tau[i + 1]) / 2.0,
            (ln_dev[i] + ln_dev[i + 1]) / 2.0,
        );
        let value = (mid_dev + target * (at.ln() - mid_tau)).exp();
        Some(interval(i, value))
    };
    let floor = || -> Option<Coefficient> {
        let i = (1..n - 1).min_by(|&a, &b| curve.dev[a].total_cmp(&curve.dev[b]))?;
        let flat = slope[i - 1].abs().min(slope[i].abs()) <= TOLERANCE;
        let minimum = slope[i - 1] < 0.0 && slope[i] > 0.0;
        (flat && minimum).then(|| interval(i, curve.dev[i] / FLICKER_FLOOR))
    };
    let pick = |j: usize, c: Option<Coefficient>| if terms[j] { c } else { None };
    Ok(NoiseModel {
        terms: Terms::from_array([
            pick(0, tangent(-1.0, 3f64.sqrt())),
            pick(1, tangent(-0.5, 1.0)),
            pick(2, floor()),
            pick(3, tangent(0.5, 3.0)),
            pick(4, tangent(1.0, 2f64.sqrt())),
        ]),
        method: FitMethod::Slopes,
        confidence: curve.confidence,
        fitted: Vec::new(),
        gof: None,
        notes: Vec::new(),
        dropped: Vec::new(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::allan::edf::edf_greenhall;

    #[test]
    fn triangles_multiply_in_closed_form() {
        // ∫T² = 2m³/3; for m₂ ≥ 2m₁ the wide one is the line t under the narrow: m₁ · m₁².
        assert!((triangle_product(8.0, 8.0) - 2.0 * 512.0 / 3.0).abs() < 1e-9);
        assert!((triangle_product(8.0, 16.0) - 512.0).abs() < 1e-9);
        assert!((triangle_product(64.0, 8.0) - 512.0).abs() < 1e-9);
        // Between, against a fine midpoint sum.
        let (m1, m2) = (10.0, 13.0);
        let h = 1e-4;
        let brute: f64 = (0..200_000)
            .map(|i| {
                let t = (i as f64 + 0.5) * h;
                t.min(2.0 * m1 - t).max(0.0) * t.min(2.0 * m2 - t).max(0.0) * h
            })
            .sum();
        assert!((triangle_product(m1, m2) / brute - 1.0).abs() < 1e-8);
    }

    const ALL: Terms<bool> = Terms {
        quantization: true,
        angle_random_walk: true,
        bias_instability: true,
        rate_random_walk: true,
        rate_ramp: true,
    };

    const N: usize = 1 << 20;

    /// A curve that is exactly the model, at 100 Hz over 2^20 samples, with the degrees of
    /// freedom of white rate noise.
    fn exact_curve(coefficients: [f64; 5]) -> AllanCurve {
        let ms: Vec<usize> = (0..19).map(|k| 1 << k).collect();
        let tau: Vec<f64> = ms.iter().map(|&m| m as f64 / 100.0).collect();
        let dev: Vec<f64> = tau
            .iter()
            .map(|&t| model_deviation(coefficients, t))
            .collect();
        let n = tau.len();
        let edf = ms
            .iter()
            .map(|&m| edf_greenhall(0, 2, m as f64, (N + 1) as f64, true, false).unwrap())
            .collect();
        AllanCurve {
            kind: Kind::Oadev,
            rate: 100.0,
            low: dev.iter().map(|d| 0.9 * d).collect(),
            high: dev.iter().map(|d| 1.1 * d).collect(),
            error: dev.clone(),
            tau,
            dev,
            count: ms.iter().map(|m| N + 1 - 2 * m).collect(),
            alpha: vec![0; n],
            alpha_identified: vec![true; n],
            alpha_range: vec![[0, 0]; n],
            edf,
            confidence: crate::allan::uncertainty::ONE_SIGMA,
        }
    }

    #[test]
    fn estimate_variances_equal_greenhall() {
        // One noise at a time: Var σ̂² = 2σ⁴/edf, with Greenhall's edf for that noise at long
        // windows. (At short ones his continuous-time model and the sampled noise part: for
        // white rate noise at m = 8, 4000 simulated records of 2^14 samples give an edf of 2937,
        // this computation 3011, Greenhall 2748.)
        for (j, alpha) in [(0, 2), (1, 0), (2, -1), (3, -2)] {
            let mut c = [0.0; 5];
            c[j] = 1.0;
            for m in [256usize, 2048, 8192] {
                let point = Point {
                    tau: m as f64 / 100.0,
                    variance: 0.0,
                    edf: 0.0,
                    m,
                    count: N + 1 - 2 * m,
                };
                let mu: f64 = basis(point.tau).iter().zip(&c).map(|(f, c)| f * c).sum();
                let ours = estimate_covariance(&point, &point, &c, 0.01);
                let edf = edf_greenhall(alpha, 2, m as f64, (N + 1) as f64, true, false).unwrap();
                let want = 2.0 * mu * mu / edf;
                assert!(
                    (ours / want - 1.0).abs() < 0.03,
                    "term {j} m={m}: {ours:e} vs Greenhall {want:e}"
                );
            }
        }
        // Sampled white rate noise at m = 1: vᵢ = τ₀Δyᵢ is MA(1) with ρ₁ = -1/2, so
        // Var σ̂² = 3σ⁴/n exactly (up to the ends).
        let c = [0.0, 1.0, 0.0, 0.0, 0.0];
        let n = 100_001;
        let point = Point {
            tau: 0.01,
            variance: 0.0,
            edf: 0.0,
            m: 1,
            count: n,
        };
        let ours = estimate_covariance(&point, &point, &c, 0.01);
        let want = 3.0 * 100.0f64.powi(2) / n as f64;
        assert!((ours / want - 1.0).abs() < 1e-4, "{ours} vs {want}");
    }

    #[test]
    fn an_absent_term_adds_nothing_where_its_basis_overflows() {
        // At τ = 1e300 (a rate of 1e-300 Hz), τ²/2 is ∞ and 3/τ² is 0: N alone is still N/√τ.
        let d = model_deviation([0.0, 2.0, 0.0, 0.0, 0.0], 1e300);
        assert!((d / 2e-150 - 1.0).abs() < 1e-12, "{d}");
        let v = model_variance(&[0.0, 4.0, 0.0, 0.0, 0.0], 1e300);
        assert!((v / 4e-300 - 1.0).abs() < 1e-12, "{v}");
    }

    #[test]
    fn an_exact_curve_gives_back_its_coefficients() {
        let truth = [1e-3, 0.02, 0.05, 1e-2, 0.0];
        let model = fit_noise_model(&exact_curve(truth), FitMethod::Weighted, ALL).unwrap();
        for (j, (got, want)) in model.terms.into_array().iter().zip(truth).enumerate() {
            match got {
                Some(c) => {
                    assert!((c.value - want).abs() < 1e-9 * want, "{j}: {c:?} vs {want}");
                    assert!(c.low <= c.value && c.value <= c.high);
                }
                None => assert_eq!(want, 0.0, "term {j} lost"),
            }
        }
        assert!(model.terms.rate_ramp.is_none());
        for (f, d) in model.fitted.iter().zip(&exact_curve(truth).dev) {
            assert!((f - d).abs() < 1e-9 * d);
        }
    }

    #[test]
    fn terms_can_be_left_out_and_kinds_are_checked() {
        let curve = exact_curve([0.0, 0.02, 0.0, 0.0, 0.0]);
        let model = fit_noise_model(&curve, FitMethod::Weighted, ALL).unwrap();
        assert!(model.terms.angle_random_walk.is_some());
        assert!(model.terms.quantization.is_none() && model.terms.bias_instability.is_none());
        let only_b = Terms::from_array([false, false, true, false, false]);
        let model = fit_noise_model(&curve, FitMethod::Weighted, only_b).unwrap();
        assert!(model.terms.angle_random_walk.is_none());
        let mdev = AllanCurve {
            kind: Kind::Mdev,
            ..curve.clone()
        };
        assert!(fit_noise_model(&mdev, FitMethod::Weighted, ALL).is_err());
        let no_edf = AllanCurve {
            edf: Vec::new(),
            ..curve
        };
        assert!(fit_noise_model(&no_edf, FitMethod::Slopes, ALL).is_err());
    }

    #[test]
    fn slopes_read_the_tangent_lines() {
        // Pure angle random walk and pure rate random walk: the lines are the curve.
        let arw = fit_noise_model(
            &exact_curve([0.0, 0.02, 0.0, 0.0, 0.0]),
            FitMethod::Slopes,
            ALL,
        )
        .unwrap();
        let n = arw.terms.angle_random_walk.unwrap();
        assert!((n.value - 0.02).abs() < 1e-12, "{n:?}");
        assert!((n.low - 0.018).abs() < 1e-12 && (n.high - 0.022).abs() < 1e-12);
        assert!(arw.terms.rate_random_walk.is_none() && arw.terms.bias_instability.is_none());
        let rrw = fit_noise_model(
            &exact_curve([0.0, 0.0, 0.0, 1e-3, 0.0]),
            FitMethod::Slopes,
            ALL,
        )
        .unwrap();
        assert!((rrw.terms.rate_random_walk.unwrap().value - 1e-3).abs() < 1e-15);
        // A bathtub with a flat floor: B from the minimum.
        let bathtub = fit_noise_model(
            &exact_curve([0.0, 1e-3, 0.05, 1e-5, 0.0]),
            FitMethod::Slopes,
            ALL,
        )
        .unwrap();
        let b = bathtub.terms.bias_instability.unwrap().value;
        assert!((b / 0.05 - 1.0).abs() < 0.05, "{b}");
    }
}
