//! Order selection: AIC and BIC over the grid p ≤ max_p, q ≤ max_q.
//!
//! Every cell is fitted by the chosen method (exact MLE by default) and scored by its exact
//! log-likelihood, `AIC = -2 logL + 2k`, `BIC = -2 logL + k ln N`, k = p + q + 1 (+1 with a mean).
//! Cells are visited by increasing p + q, and each MLE is searched from the better (higher
//! likelihood) of its fitted neighbours (p-1, q) and (p, q-1), padded with a zero coefficient
//! (the same model one order up, so no worse than the smaller model), and from Hannan–Rissanen;
//! the higher likelihood of the two is kept. A cell
//! that fails (an error, no convergence, an improper estimate) is `None`, with its reason kept.
//! The cells' standard errors are not computed: only the criteria are kept.

use serde::{Deserialize, Serialize};

use crate::arma::{fit, mle, ArmaFit, ArmaSpec, Method};
use crate::error::{Error, Result};

/// The largest grid [`select_order`] fits: (max_p + 1)(max_q + 1) cells (the page's form
/// allows 8 × 4, 45 cells; each cell is one MLE, a few hundred likelihood evaluations).
pub const MAX_GRID_CELLS: u64 = 64;

/// The grid and the fits of [`select_order`], as a caller gives them.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
#[serde(default, rename_all = "camelCase", deny_unknown_fields)]
pub struct SelectOptions {
    /// Largest AR order (default 4).
    pub max_p: usize,
    /// Largest MA order (default 2).
    pub max_q: usize,
    /// The estimator of every cell (default exact maximum likelihood).
    pub method: Method,
    /// Estimate a mean in every cell.
    pub include_mean: bool,
}

impl Default for SelectOptions {
    fn default() -> Self {
        SelectOptions {
            max_p: 4,
            max_q: 2,
            method: Method::Mle,
            include_mean: false,
        }
    }
}

impl SelectOptions {
    /// The spec every cell starts from (its p and q are set per cell).
    pub fn template(&self) -> ArmaSpec {
        ArmaSpec {
            method: self.method,
            include_mean: self.include_mean,
            ..ArmaSpec::new(0, 0)
        }
    }
}

/// A cell of the grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Order {
    /// AR order.
    pub p: usize,
    /// MA order.
    pub q: usize,
}

/// A cell that could not be fitted, and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Failure {
    /// AR order.
    pub p: usize,
    /// MA order.
    pub q: usize,
    /// What went wrong.
    pub message: String,
}

/// The two criteria over the grid, `aic[p][q]`, and the best cell of each.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OrderSelection {
    /// AIC per cell; `None` where the fit failed.
    pub aic: Vec<Vec<Option<f64>>>,
    /// BIC per cell.
    pub bic: Vec<Vec<Option<f64>>>,
    /// The cells with the smallest AIC and the smallest BIC.
    pub best: Best,
    /// The cells that failed.
    pub failures: Vec<Failure>,
}

/// The chosen orders.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Best {
    /// By AIC.
    pub aic: Order,
    /// By BIC.
    pub bic: Order,
}

/// Fits every ARMA(p, q), p ≤ `max_p`, q ≤ `max_q`, with `template`'s method and options.
///
/// # Errors
/// [`Error::InvalidOption`] for `max_p` or `max_q` above [`crate::arma::MAX_ORDER`] or a
/// grid of more than [`MAX_GRID_CELLS`] cells; [`Error::InvalidInput`] when no cell could be
/// fitted; the input errors of [`fit`].
pub fn select_order(
    x: &[f64],
    max_p: usize,
    max_q: usize,
    template: &ArmaSpec,
) -> Result<OrderSelection> {
    select_order_with_progress(x, max_p, max_q, template, &mut |_, _| {})
}

/// [`select_order`], calling `progress(done, cells)` after each cell of the grid is fitted
/// (the grid is most of an analysis's time on a long record, so a page shows it move).
///
/// # Errors
/// As [`select_order`].
pub fn select_order_with_progress(
    x: &[f64],
    max_p: usize,
    max_q: usize,
    template: &ArmaSpec,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<OrderSelection> {
    select_order_and_fits(x, max_p, max_q, template, progress).map(|(selection, _)| selection)
}

/// The fit of every cell of a grid, `fits[p][q]` (`None` where it failed): without standard
/// errors or residuals (see [`crate::arma::complete_fit`]).
pub type GridFits = Vec<Vec<Option<ArmaFit>>>;

/// [`select_order_with_progress`] and the cells' fits, so that the chosen order's fit can be
/// completed at the grid's optimum rather than searched for again (a new search may end in
/// another local optimum, and the fit shown would not be the grid's cell).
///
/// # Errors
/// As [`select_order`].
pub fn select_order_and_fits(
    x: &[f64],
    max_p: usize,
    max_q: usize,
    template: &ArmaSpec,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<(OrderSelection, GridFits)> {
    check_grid(max_p, max_q)?;
    let cells = (max_p + 1) * (max_q + 1);
    let mut done = 0;
    let mut fits: Vec<Vec<Option<ArmaFit>>> = vec![vec![None; max_q + 1]; max_p + 1];
    let mut failures = Vec::new();
    let spec_for = |p: usize, q: usize| ArmaSpec {
        p,
        q,
        ..template.clone()
    };
    // The input is checked once, for the largest model, so that the errors name the real cause.
    spec_for(max_p, max_q).check(x)?;
    for total in 0..=max_p + max_q {
        for p in 0..=max_p.min(total) {
            let q = total - p;
            if q > max_q {
                continue;
            }
            let spec = spec_for(p, q);
            let result = if template.method == Method::Mle {
                let neighbour = [(p.wrapping_sub(1), q), (p, q.wrapping_sub(1))]
                    .iter()
                    .filter_map(|&(i, j)| {
                        fits.get(i)
                            .and_then(|row| row.get(j))
                            .and_then(Option::as_ref)
                    })
                    .max_by(|a, b| a.log_likelihood.total_cmp(&b.log_likelihood))
                    .map(ArmaFit::model);
                fit_with_start(x, &spec, neighbour.as_ref())
            } else {
                fit(x, &spec)
            };
            match result {
                Ok(mut f) if f.converged && f.log_likelihood.is_finite() => {
                    // Only the estimate is kept (a grid of 45 cells of 10⁶ residuals is 360 MB).
                    f.residuals = Vec::new();
                    fits[p][q] = Some(f)
                }
                Ok(f) => failures.push(Failure {
                    p,
                    q,
                    message: f.message.unwrap_or_else(|| "no finite likelihood".into()),
                }),
                Err(e) => failures.push(Failure {
                    p,
                    q,
                    message: e.detail(),
                }),
            }
            done += 1;
            progress(done, cells);
        }
    }
    let grid = |score: fn(&ArmaFit) -> f64| -> Vec<Vec<Option<f64>>> {
        fits.iter()
            .map(|row| row.iter().map(|f| f.as_ref().map(score)).collect())
            .collect()
    };
    let aic = grid(|f| f.aic);
    let bic = grid(|f| f.bic);
    let best_of = |table: &Vec<Vec<Option<f64>>>| -> Option<Order> {
        let mut best: Option<(f64, Order)> = None;
        for (p, row) in table.iter().enumerate() {
            for (q, value) in row.iter().enumerate() {
                if let Some(v) = value {
                    if best.is_none_or(|(b, _)| *v < b) {
                        best = Some((*v, Order { p, q }));
                    }
                }
            }
        }
        best.map(|(_, o)| o)
    };
    let (Some(best_aic), Some(best_bic)) = (best_of(&aic), best_of(&bic)) else {
        return Err(Error::InvalidInput {
            what: "arma::select_order",
            message: format!(
                "no order could be fitted: {}",
                failures.first().map_or("", |f| f.message.as_str())
            ),
        });
    };
    let selection = OrderSelection {
        aic,
        bic,
        best: Best {
            aic: best_aic,
            bic: best_bic,
        },
        failures,
    };
    Ok((selection, fits))
}

/// Refuses orders above [`crate::arma::MAX_ORDER`] and grids above [`MAX_GRID_CELLS`].
fn check_grid(max_p: usize, max_q: usize) -> Result<()> {
    let limit = crate::arma::MAX_ORDER;
    for (name, value) in [("max_p", max_p), ("max_q", max_q)] {
        if value > limit {
            return Err(Error::InvalidOption {
                name: name.into(),
                message: format!("{name} = {value} is above the limit {limit}"),
            });
        }
    }
    let cells = (max_p as u64 + 1) * (max_q as u64 + 1);
    if cells > MAX_GRID_CELLS {
        return Err(Error::InvalidOption {
            name: "max_p".into(),
            message: format!(
                "the grid max_p = {max_p}, max_q = {max_q} has {cells} cells, above the limit \
                 {MAX_GRID_CELLS}"
            ),
        });
    }
    Ok(())
}

/// The MLE started from `start`, without standard errors (the grid keeps only the criteria).
fn fit_with_start(
    x: &[f64],
    spec: &ArmaSpec,
    start: Option<&crate::arma::ArmaModel>,
) -> Result<ArmaFit> {
    spec.check(x)?;
    crate::arma::fit_prepared(x, spec, |data| mle::fit_from(data, spec, start, false))
}
