"""Golden values for gyrokit's identification statistics, from statsmodels and scipy.

Run from the repository root with numpy, scipy and statsmodels installed:
    python tests/data/make_identification.py
It writes tests/data/identification/<series>.json: the series itself (exact float repr) and what
the reference functions return on it. See tests/data/SOURCES.md.
"""
import json
import warnings
from pathlib import Path

import numpy as np
import scipy
import scipy.stats
import statsmodels
from statsmodels.stats.diagnostic import acorr_ljungbox
from statsmodels.stats.stattools import jarque_bera
from statsmodels.tsa.arima_process import ArmaProcess
from statsmodels.tsa.stattools import acf, adfuller, kpss, pacf

OUT = Path(__file__).parent / "identification"
NLAGS = 20
LB_LAGS = 10


def arma(ar, ma, n, rng, scale=1.0):
    """ARMA in the statsmodels sign convention x = Σ φ x(k-i) + e + Σ θ e(k-j), 500 burn-in."""
    process = ArmaProcess(np.r_[1, -np.asarray(ar)], np.r_[1, np.asarray(ma)])
    return process.generate_sample(n, scale=scale, distrvs=rng.standard_normal, burnin=500)


def series():
    rng = np.random.default_rng(20261213)
    yield "white", rng.standard_normal(500), "N(0, 1), n = 500"
    yield "ar2", arma([0.6, -0.3], [], 1000, rng), "AR(2), phi = (0.6, -0.3), n = 1000"
    yield (
        "arma31_paper",
        arma([-0.5671, -0.2613, -0.0697], [-0.9963], 2000, rng, scale=2.4),
        "the paper's ARMA(3,1): phi = (-0.5671, -0.2613, -0.0697), theta = -0.9963, sigma = 2.4, n = 2000",
    )
    yield "random_walk", np.cumsum(rng.standard_normal(800)), "random walk, cumsum of N(0, 1), n = 800"
    yield (
        "ar1_persistent",
        arma([0.97], [], 600, rng),
        "persistent AR(1), phi = 0.97, n = 600 (KPSS inside its table)",
    )
    yield (
        "biased_gyro",
        1000.0 + 0.01 * rng.standard_normal(3000),
        "gyro-like: bias 1000 plus N(0, 0.01^2) noise, n = 3000 (a large offset)",
    )


def adf(x, autolag):
    stat, p, usedlag, nobs, crit, icbest = adfuller(x, regression="c", autolag=autolag)
    return {"statistic": stat, "pValue": p, "usedLag": usedlag, "nobs": nobs,
            "criticalValues": crit, "icBest": icbest}


def kpss_result(x, nlags):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        stat, p, lags, crit = kpss(x, regression="c", nlags=nlags)
    return {"statistic": stat, "pValue": p, "lags": lags, "criticalValues": crit}


def main():
    OUT.mkdir(exist_ok=True)
    warnings.simplefilter("ignore", FutureWarning)
    for name, x, description in series():
        x = np.asarray(x, dtype=float)
        a, a_ci = acf(x, nlags=NLAGS, fft=True, adjusted=False, alpha=0.05)
        p, p_ci = pacf(x, nlags=NLAGS, method="ywm", alpha=0.05)
        lb = acorr_ljungbox(x, lags=LB_LAGS)
        lb2 = acorr_ljungbox(x, lags=LB_LAGS, model_df=2)
        jb, jb_p, skew, kurt = jarque_bera(x)
        golden = {
            "description": description,
            "x": x.tolist(),
            "describe": {
                "n": len(x), "mean": float(np.mean(x)), "variance": float(np.var(x, ddof=1)),
                "std": float(np.std(x, ddof=1)), "min": float(np.min(x)), "max": float(np.max(x)),
                "skewness": float(scipy.stats.skew(x)), "kurtosis": float(scipy.stats.kurtosis(x)),
            },
            "difference1": np.diff(x).tolist()[:50],
            "acf": {"nlags": NLAGS, "values": a.tolist(), "band": (a_ci[:, 1] - a).tolist()},
            "pacf": {"nlags": NLAGS, "values": p.tolist(), "band": (p_ci[:, 1] - p).tolist()},
            "adf": {"AIC": adf(x, "AIC"), "BIC": adf(x, "BIC"), "t-stat": adf(x, "t-stat")},
            "kpss": {"auto": kpss_result(x, "auto"), "legacy": kpss_result(x, "legacy")},
            "ljungBox": {
                "lags": LB_LAGS,
                "statistics": lb["lb_stat"].tolist(), "pValues": lb["lb_pvalue"].tolist(),
                "modelDf2": {"statistics": lb2["lb_stat"].tolist(),
                             "pValues": [None if np.isnan(v) else v for v in lb2["lb_pvalue"]]},
            },
            "jarqueBera": {"statistic": jb, "pValue": jb_p, "skewness": skew, "kurtosis": kurt},
            "versions": {"numpy": np.__version__, "scipy": scipy.__version__,
                         "statsmodels": statsmodels.__version__},
        }
        (OUT / f"{name}.json").write_text(json.dumps(golden, indent=1) + "\n")
        print(f"wrote {name}.json ({description})")


if __name__ == "__main__":
    main()
