"""Golden values for gyrokit's exact Kalman filter and smoother, from statsmodels' SARIMAX.

Run from the repository root with numpy and statsmodels installed:
    python tests/data/make_kalman.py
It writes tests/data/kalman/<case>.json: a measured series z = x + v (x an ARMA sample, v white
noise of variance R), the model, and what SARIMAX(z, order=(p,0,q), measurement_error=True)
filters and smooths with those parameters. See tests/data/SOURCES.md.
"""
import json
import warnings
from pathlib import Path

import numpy as np
import statsmodels
from statsmodels.tsa.arima_process import ArmaProcess
from statsmodels.tsa.statespace.sarimax import SARIMAX

OUT = Path(__file__).parent / "kalman"
CASES = [
    ("paper_arma31_r2", [-0.5671, -0.2613, -0.0697], [-0.9963], 5.812, 2.0, 2000),
    ("arma22_r05", [0.5, -0.2], [0.4, 0.3], 1.5, 0.5, 2000),
]


def main():
    OUT.mkdir(exist_ok=True)
    warnings.simplefilter("ignore")
    rng = np.random.default_rng(20261215)
    for name, phi, theta, sigma2, r, n in CASES:
        process = ArmaProcess(np.r_[1, -np.asarray(phi)], np.r_[1, np.asarray(theta)])
        x = process.generate_sample(n, scale=np.sqrt(sigma2), distrvs=rng.standard_normal, burnin=500)
        z = x + np.sqrt(r) * rng.standard_normal(n)
        model = SARIMAX(z, order=(len(phi), 0, len(theta)), measurement_error=True, trend="n")
        params = np.r_[phi, theta, r, sigma2]
        filtered = model.filter(params)
        smoothed = model.smooth(params)
        golden = {
            "model": {"ar": phi, "ma": theta, "sigma2": sigma2}, "r": r,
            "x": x.tolist(), "z": z.tolist(),
            "filteredState": filtered.filtered_state[0].tolist(),
            "filteredVariance": filtered.filtered_state_cov[0, 0].tolist(),
            "innovations": filtered.forecasts_error[0].tolist(),
            "innovationVariance": filtered.forecasts_error_cov[0, 0].tolist(),
            "smoothedState": smoothed.smoothed_state[0].tolist(),
            "smoothedVariance": smoothed.smoothed_state_cov[0, 0].tolist(),
            "logLikelihood": float(filtered.llf),
            "versions": {"numpy": np.__version__, "statsmodels": statsmodels.__version__},
        }
        (OUT / f"{name}.json").write_text(json.dumps(golden) + "\n")
        print(f"wrote {name}.json: llf {filtered.llf:.6f}")


if __name__ == "__main__":
    main()
