"""Golden values for gyrokit's maximum-likelihood measurement-noise variance (kalman::estimate_r),
from statsmodels' SARIMAX(order=(p, 0, q), measurement_error=True, trend="n").

Run from the repository root with numpy and statsmodels installed (a venv under target/):
    target/venv/bin/python tests/data/kalman/make_r_mle.py
It writes tests/data/kalman/r_mle_<case>.json: a measured series z = x + v (x an ARMA sample,
v white noise of variance R), the model the series was drawn from, and statsmodels' estimate:
- "joint" cases: every parameter (phi, theta, sigma2, R) by SARIMAX.fit;
- "held" cases: phi and theta fixed at the drawing model (SARIMAX.fit_constrained), sigma2 and R
  estimated.
Each fit is run by L-BFGS with tolerances far below its defaults. See SOURCES.md beside this.
"""
import json
import warnings
from pathlib import Path

import numpy as np
import statsmodels
from statsmodels.tsa.arima_process import ArmaProcess
from statsmodels.tsa.statespace.sarimax import SARIMAX

OUT = Path(__file__).parent
# name, phi, theta, sigma2, R, n, joint
CASES = [
    ("ar1_joint", [0.8], [], 1.0, 0.5, 3000, True),
    ("ar2_joint", [0.5, -0.3], [], 2.0, 1.0, 3000, True),
    ("arma21_joint", [0.6, -0.2], [0.4], 1.0, 0.8, 4000, True),
    ("arma11_held", [0.7], [0.4], 1.0, 0.5, 3000, False),
    ("ma2_held", [], [0.5, 0.3], 1.0, 0.5, 3000, False),
]


# L-BFGS with tolerances far below its defaults, so that the stored optimum is converged well past
# the tolerances the test uses (logL to 1e-6 relative, R to 1e-3).
TIGHT = dict(method="lbfgs", maxiter=5000, pgtol=1e-10, factr=10.0)


def fit(model, joint, phi, theta):
    names = model.param_names
    if joint:
        return model.fit(disp=False, **TIGHT)
    fixed = {}
    for i, v in enumerate(phi):
        fixed[f"ar.L{i + 1}"] = v
    for i, v in enumerate(theta):
        fixed[f"ma.L{i + 1}"] = v
    assert all(k in names for k in fixed), names
    with model.fix_params(fixed):
        return model.fit(disp=False, **TIGHT)


def main():
    warnings.simplefilter("ignore")
    rng = np.random.default_rng(20270117)
    for name, phi, theta, sigma2, r, n, joint in CASES:
        process = ArmaProcess(np.r_[1, -np.asarray(phi)], np.r_[1, np.asarray(theta)])
        x = process.generate_sample(n, scale=np.sqrt(sigma2), distrvs=rng.standard_normal,
                                    burnin=500)
        z = x + np.sqrt(r) * rng.standard_normal(n)
        model = SARIMAX(z, order=(len(phi), 0, len(theta)), measurement_error=True, trend="n")
        res = fit(model, joint, phi, theta)
        p = dict(zip(model.param_names, np.asarray(res.params)))
        est = {
            "ar": [float(p[f"ar.L{i + 1}"]) for i in range(len(phi))],
            "ma": [float(p[f"ma.L{i + 1}"]) for i in range(len(theta))],
            "sigma2": float(p["sigma2"]),
            "r": float(p["var.measurement_error"]),
        }
        golden = {
            "joint": joint,
            "drawn": {"ar": phi, "ma": theta, "sigma2": sigma2, "r": r},
            "z": z.tolist(),
            "estimate": est,
            "logLikelihood": float(res.llf),
            "versions": {"numpy": np.__version__, "statsmodels": statsmodels.__version__},
        }
        (OUT / f"r_mle_{name}.json").write_text(json.dumps(golden) + "\n")
        print(f"wrote r_mle_{name}.json: llf {res.llf:.8f}, {est}")


if __name__ == "__main__":
    main()
