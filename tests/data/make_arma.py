"""Golden values for gyrokit's ARMA estimators, from statsmodels.

Run from the repository root with numpy and statsmodels installed:
    python tests/data/make_arma.py
It writes tests/data/arma/<series>.json: the series (exact float repr), the true model, and
statsmodels' Hannan-Rissanen and exact-MLE results on it, with the MLE's standard errors both as
statsmodels reports them (`bse`: outer product of gradients, its default) and from the numerical
Hessian (`cov_params_approx`). See tests/data/SOURCES.md.
"""
import json
import time
import warnings
from pathlib import Path

import numpy as np
import statsmodels
from statsmodels.tsa.arima.estimators.hannan_rissanen import hannan_rissanen
from statsmodels.tsa.arima.model import ARIMA
from statsmodels.tsa.arima_process import ArmaProcess
from statsmodels.tsa.stattools import arma_order_select_ic

OUT = Path(__file__).parent / "arma"

# name, phi, theta, sigma, n, (p, q) fitted
SERIES = [
    ("paper_arma31", [-0.5671, -0.2613, -0.0697], [-0.9963], 2.4, 3000, (3, 1)),
    ("ar2", [0.6, -0.3], [], 1.0, 1000, (2, 0)),
    ("ma2", [], [0.5, -0.3], 1.0, 1000, (0, 2)),
    ("arma22", [0.5, -0.2], [0.4, 0.3], 1.5, 2000, (2, 2)),
    ("near_unit_ar1", [0.98], [], 1.0, 1500, (1, 0)),
    ("paper_arma31_long", [-0.5671, -0.2613, -0.0697], [-0.9963], 2.4, 100_000, (3, 1)),
]


def main():
    OUT.mkdir(exist_ok=True)
    warnings.simplefilter("ignore")
    rng = np.random.default_rng(20261214)
    for name, phi, theta, sigma, n, (p, q) in SERIES:
        process = ArmaProcess(np.r_[1, -np.asarray(phi)], np.r_[1, np.asarray(theta)])
        x = process.generate_sample(n, scale=sigma, distrvs=rng.standard_normal, burnin=500)
        hr_params, hr_other = hannan_rissanen(
            x, ar_order=p, ma_order=q, initial_ar_order=6, unbiased=False, demean=False)
        t0 = time.perf_counter()
        fit = ARIMA(x, order=(p, 0, q), trend="n").fit()
        seconds = time.perf_counter() - t0
        k = p + q
        golden = {
            "description": f"ARMA({len(phi)},{len(theta)}) phi={phi} theta={theta} sigma={sigma}, n={n}, fitted ({p},{q})",
            "truth": {"ar": phi, "ma": theta, "sigma2": sigma**2},
            "p": p, "q": q,
            "x": x.tolist(),
            "hannanRissanen": {
                "initialArOrder": 6,
                "ar": list(hr_params.ar_params), "ma": list(hr_params.ma_params),
                "sigma2": float(hr_params.sigma2),
                "residualsHead": hr_other.resid[:20].tolist(),
                "residualsLen": len(hr_other.resid),
            },
            "mle": {
                "ar": fit.params[:p].tolist(), "ma": fit.params[p:k].tolist(),
                "sigma2": float(fit.params[k]), "logLikelihood": float(fit.llf),
                "aic": float(fit.aic), "bic": float(fit.bic),
                "stdErrors": fit.bse.tolist(),
                "stdErrorsHessian": np.sqrt(np.diag(fit.cov_params_approx)).tolist(),
                "converged": bool(fit.mle_retvals.get("converged", True)),
                "seconds": seconds,
            },
            "versions": {"numpy": np.__version__, "statsmodels": statsmodels.__version__},
        }
        if name in ("paper_arma31", "arma22"):
            t0 = time.perf_counter()
            sel = arma_order_select_ic(x, max_ar=4, max_ma=2, ic=["aic", "bic"], trend="n")
            golden["orderSelection"] = {
                "maxP": 4, "maxQ": 2,
                "aic": [[None if np.isnan(v) else float(v) for v in row] for row in sel.aic.values],
                "bic": [[None if np.isnan(v) else float(v) for v in row] for row in sel.bic.values],
                "aicMinOrder": [int(v) for v in sel.aic_min_order],
                "bicMinOrder": [int(v) for v in sel.bic_min_order],
                "seconds": time.perf_counter() - t0,
            }
        (OUT / f"{name}.json").write_text(json.dumps(golden, indent=1) + "\n")
        print(f"wrote {name}.json: HR ar={np.round(hr_params.ar_params, 4)} ma={np.round(hr_params.ma_params, 4)}; "
              f"MLE llf={fit.llf:.4f} in {seconds:.1f}s")


if __name__ == "__main__":
    main()
