"""Golden values for gyrokit's ARMA MLE with a mean and near the stationarity boundary.

Run from the repository root with numpy and statsmodels installed:
    python tests/data/make_arma_mean.py
It writes tests/data/arma/mean_<series>.json (statsmodels `ARIMA(x, order=(p, 0, q),
trend='c').fit()`: the mean estimated by exact maximum likelihood) and
tests/data/arma/boundary_ar1.json (an AR(1) a hair from the unit root, `trend='n'`, and its
exact optimum from the closed-form likelihood), each with the series (exact float repr), the
coefficients, the log-likelihood and the standard errors from the numerical Hessian
(`cov_params_approx`). See tests/data/SOURCES.md.
"""
import json
import warnings
from pathlib import Path

import numpy as np
import scipy
from scipy.optimize import minimize_scalar
import statsmodels
from statsmodels.tsa.arima.model import ARIMA
from statsmodels.tsa.arima_process import ArmaProcess

OUT = Path(__file__).parent / "arma"

# name, phi, theta, sigma, mean, n, fitted orders
MEAN_SERIES = [
    # An MA root near the unit circle, as a differenced gyro record has (with a drift): the
    # GLS mean and the sample mean differ by far more than their standard error.
    ("mean_near_unit_ma1", [], [-0.985], 1.0, 0.02, 5000, [(0, 1), (1, 1)]),
    ("mean_arma11", [0.6], [0.3], 1.5, 5.0, 2000, [(1, 1)]),
]


def fit_record(x, p, q, trend):
    fit = ARIMA(x, order=(p, 0, q), trend=trend).fit()
    c = 1 if trend == "c" else 0
    k = c + p + q
    se = np.sqrt(np.diag(fit.cov_params_approx))
    record = {
        "p": p, "q": q,
        "ar": fit.params[c:c + p].tolist(), "ma": fit.params[c + p:k].tolist(),
        "sigma2": float(fit.params[k]), "logLikelihood": float(fit.llf),
        "aic": float(fit.aic), "bic": float(fit.bic),
        # Hessian-based, in gyrokit's order: (φ, θ, σ²), the mean's apart.
        "stdErrorsHessian": se[c:].tolist(),
        "converged": bool(fit.mle_retvals.get("converged", True)),
    }
    if c:
        record["mean"] = float(fit.params[0])
        record["meanStdErrorHessian"] = float(se[0])
    return record


def main():
    warnings.simplefilter("ignore")
    rng = np.random.default_rng(20261217)
    versions = {"numpy": np.__version__, "statsmodels": statsmodels.__version__}
    for name, phi, theta, sigma, mean, n, orders in MEAN_SERIES:
        process = ArmaProcess(np.r_[1, -np.asarray(phi)], np.r_[1, np.asarray(theta)])
        x = mean + process.generate_sample(n, scale=sigma, distrvs=rng.standard_normal, burnin=500)
        golden = {
            "description": f"ARMA({len(phi)},{len(theta)}) phi={phi} theta={theta} sigma={sigma} "
                           f"plus {mean}, n={n}; fitted with trend='c'",
            "truth": {"ar": phi, "ma": theta, "sigma2": sigma**2, "mean": mean},
            "x": x.tolist(),
            "sampleMean": float(x.mean()),
            "fits": [fit_record(x, p, q, "c") for p, q in orders],
            "versions": versions,
        }
        (OUT / f"{name}.json").write_text(json.dumps(golden, indent=1) + "\n")
        print(name, [(f["p"], f["q"], f["mean"], f["logLikelihood"]) for f in golden["fits"]],
              "sample mean", x.mean())
    # AR(1) on a random walk, φ̂ = 0.99998 (an integrated gyro record fitted by an AR(1)): the
    # estimate lies within 1e-4 of the unit root, where a Hessian step of 1e-4 in φ leaves the
    # stationary region. statsmodels stops short of the optimum here (logL 0.0066 below it), so
    # the reference is the closed-form AR(1) likelihood, maximised over φ (σ² profiled out) to
    # 1e-14, with its analytic Hessian; statsmodels' fit is stored beside it.
    x = np.cumsum(rng.standard_normal(30000)) * 0.01
    golden = {
        "description": "a random walk of 30000 N(0, 0.01^2) steps, fitted by AR(1), trend='n'",
        "x": x.tolist(),
        "fits": [fit_record(x, 1, 0, "n")],
        "exact": exact_ar1(x),
        "versions": versions | {"scipy": scipy.__version__},
    }
    (OUT / "boundary_ar1.json").write_text(json.dumps(golden, indent=1) + "\n")
    print("boundary_ar1", golden["fits"], golden["exact"])


def exact_ar1(x):
    """The exact Gaussian AR(1) MLE of x (zero mean) and its standard errors from the analytic
    Hessian of logL = -N/2 ln(2πσ²) + ½ ln(1-φ²) - S(φ)/(2σ²),
    S(φ) = (1-φ²) x₁² + Σ (x_t - φ x_{t-1})²."""
    n, x1, a, b = len(x), x[0], x[1:], x[:-1]

    def s(phi):
        return (1 - phi * phi) * x1 * x1 + np.sum((a - phi * b) ** 2)

    def negative_profile(phi):
        return n / 2 * np.log(s(phi) / n) - 0.5 * np.log(1 - phi * phi)

    phi = minimize_scalar(negative_profile, bounds=(0.999, 1 - 1e-9), method="bounded",
                          options={"xatol": 1e-14}).x
    s2 = s(phi) / n
    s_p = -2 * phi * x1 * x1 - 2 * np.sum(b * (a - phi * b))
    s_pp = -2 * x1 * x1 + 2 * np.sum(b * b)
    hessian = np.array([
        [-(1 + phi**2) / (1 - phi**2) ** 2 - s_pp / (2 * s2), s_p / (2 * s2**2)],
        [s_p / (2 * s2**2), n / (2 * s2**2) - s(phi) / s2**3],
    ])
    se = np.sqrt(np.diag(np.linalg.inv(-hessian)))
    log_likelihood = -n / 2 * np.log(2 * np.pi * s2) + 0.5 * np.log(1 - phi * phi) - s(phi) / (2 * s2)
    return {"ar": [float(phi)], "sigma2": float(s2), "logLikelihood": float(log_likelihood),
            "stdErrors": se.tolist()}


if __name__ == "__main__":
    main()
