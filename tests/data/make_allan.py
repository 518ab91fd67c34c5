"""Golden values for gyrokit's Allan-type deviations, from allantools.

Run from the repository root with numpy and allantools installed:
    python tests/data/make_allan.py
It writes tests/data/allan/<series>.json: a rate series (exact float repr), its sample rate, and
what allantools' adev, oadev, mdev, hdev, ohdev, tdev return on it (data_type='freq') for the
'octave' and 'decade' grids, its phase (allantools.frequency2phase) and ci.autocorr_noise_id at
several averaging factors for both data types; and confidence_intervals.json, ci.confidence_interval
on a grid of deviations, degrees of freedom and confidence levels. See tests/data/SOURCES.md.
"""
import itertools
import json
import math
import warnings
from pathlib import Path

import allantools
from allantools import ci
import numpy as np

OUT = Path(__file__).parent / "allan"
KINDS = ["adev", "oadev", "mdev", "hdev", "ohdev", "tdev"]


# Difference order, overlapping, modified: the arguments of ci.edf_greenhall for each kind.
EDF_ARGS = {"adev": (2, False, False), "oadev": (2, True, False), "mdev": (2, True, True),
            "tdev": (2, True, True), "hdev": (3, False, False), "ohdev": (3, True, False)}


def round_half_away(x):
    """Rust's f64::round: halves away from zero (Python's round goes to even)."""
    return int(math.copysign(math.floor(abs(x) + 0.5), x))


def plausible(alpha_int, alpha, d, rho, values, z=2.0):
    """gyrokit's NoiseId::plausible: the alpha classes within z sampling standard deviations of
    the lag-1 estimate from `values` values (after d differences). r1 = rho / (1 - rho); its
    spread is Bartlett's for an AR(1), sqrt((1 - r1^2) / values), carried to alpha = -2(rho + d)
    by d rho / d r1 = 1 / (1 + r1)^2. The rounded class is always kept."""
    r1 = rho / (1.0 - rho)
    spread = 2.0 * z * math.sqrt(max(0.0, 1.0 - r1 * r1) / max(1, values)) / (1.0 + r1) ** 2
    return (min(round_half_away(alpha - spread), alpha_int),
            max(round_half_away(alpha + spread), alpha_int))


def curve_intervals(y, rate, kind, taus, dev):
    """gyrokit's intervals with allantools' pieces: at each averaging factor m where at least
    30 averages remain, autocorr_noise_id on the rate data and every alpha class within two of
    its standard deviations (plausible), clamped to [2 - 2d, 2]; beyond (where allantools
    identifies nothing), every alpha of -2 ... 2. The interval takes the class with the smallest
    ci.edf_greenhall (the widest interval), the first of 2, 1, 0, ... on a tie; alphaIdentified
    is whether one class alone was kept; Greenhall's EDF with N = len(y) + 1 phase points; the
    chi-squared interval at one sigma. NaN where edf_greenhall raises or returns a non-positive
    value for every class kept."""
    d, overlapping, modified = EDF_ARGS[kind]
    out = {"alpha": [], "alphaIdentified": [], "alphaRange": [], "edf": [], "low": [], "high": []}

    def edf_of(alpha, m):
        try:
            edf = float(ci.edf_greenhall(alpha, d, m, len(y) + 1, overlapping, modified))
        except Exception:
            return float("nan")
        return edf if edf > 0 else float("nan")

    for tau, value in zip(taus, dev):
        m = int(round(tau * rate))
        values = len(y) // m
        if values >= 30:
            alpha_int, alpha_est, diffs, rho = ci.autocorr_noise_id(y, m, data_type="freq")
            low, high = plausible(int(alpha_int), alpha_est, diffs, rho, values - diffs)
            low, high = (min(max(v, 2 - 2 * d), 2) for v in (low, high))
            measured = True
        else:
            low, high, measured = -2, 2, False
        alpha, edf = high, float("nan")
        for candidate in range(high, low - 1, -1):
            e = edf_of(candidate, m)
            if e == e and not (edf <= e):
                alpha, edf = candidate, e
        low_end, high_end = (ci.confidence_interval(value, edf, ci.ONE_SIGMA_CI) if edf == edf
                             else (float("nan"), float("nan")))
        out["alpha"].append(alpha)
        out["alphaIdentified"].append(measured and low == high)
        out["alphaRange"].append([low, high])
        for key, v in [("edf", edf), ("low", low_end), ("high", high_end)]:
            out[key].append(None if v != v else float(v))
    return out


def main():
    OUT.mkdir(exist_ok=True)
    rng = np.random.default_rng(20261216)
    n = 20000
    series = {
        # White rate noise (angle random walk) at 100 Hz, with a gyro-like bias.
        "white_rate": (100.0, 1000.0 + 0.05 * rng.standard_normal(n)),
        # Rate random walk plus white noise at 10 Hz.
        "random_walk_rate": (10.0, np.cumsum(0.001 * rng.standard_normal(n)) + 0.02 * rng.standard_normal(n)),
        # A first-order Gauss-Markov process (bias-instability-like) at 1 Hz.
        "gauss_markov": (1.0, np.array([0.0] * n)),
    }
    gm = series["gauss_markov"][1]
    e = rng.standard_normal(n)
    for k in range(1, n):
        gm[k] = 0.995 * gm[k - 1] + 0.1 * e[k]
    for name, (rate, y) in series.items():
        golden = {"rate": rate, "y": y.tolist(), "allantools": allantools.__version__}
        for kind in KINDS:
            for grid in ["octave", "decade"]:
                taus, dev, err, ns = getattr(allantools, kind)(y, rate=rate, data_type="freq", taus=grid)
                golden[f"{kind}_{grid}"] = {
                    "tau": list(map(float, taus)), "dev": list(map(float, dev)),
                    "error": list(map(float, err)), "count": list(map(int, ns)),
                    **curve_intervals(y, rate, kind, taus, dev),
                }
        phase = allantools.frequency2phase(y, rate)
        golden["phase"] = phase.tolist()
        golden["noiseId"] = []
        for af in [1, 2, 4, 8, 16, 32, 64, 128]:
            for data_type, data in [("freq", y), ("phase", phase)]:
                if len(data) // af < 30:
                    continue
                alpha_int, alpha, d, rho = ci.autocorr_noise_id(data, af, data_type=data_type)
                golden["noiseId"].append({"af": af, "dataType": data_type, "alphaInt": int(alpha_int),
                                          "alpha": float(alpha), "d": int(d), "rho": float(rho)})
        (OUT / f"{name}.json").write_text(json.dumps(golden) + "\n")
        print(f"wrote {name}.json")


def intervals():
    rows = []
    for dev in [1e-3, 0.5, 2.0]:
        for edf in [1.5, 4.0, 37.2, 150.0, 300.0, 777.7, 1000.0, 1e5]:
            for confidence in [ci.ONE_SIGMA_CI, 0.9, 0.95]:
                low, high = ci.confidence_interval(dev, edf, confidence)
                rows.append({"dev": dev, "edf": edf, "confidence": float(confidence),
                             "low": float(low), "high": float(high)})
    (OUT / "confidence_intervals.json").write_text(json.dumps(rows, indent=1) + "\n")
    print("wrote confidence_intervals.json")


def edf_grid():
    """ci.edf_greenhall over noise types, difference orders, averaging factors, lengths and the
    overlapping/modified variants; None where allantools raises."""
    warnings.simplefilter("ignore")
    rows = []
    grid = itertools.product([2, 1, 0, -1, -2, -3, -4], [1, 2, 3], [1, 2, 8, 64, 512],
                             [100, 1001, 20001], [False, True], [False, True])
    for alpha, d, m, n, ov, mod in grid:
        if alpha + 2 * d <= 1:
            continue
        try:
            edf = ci.edf_greenhall(alpha, d, m, n, overlapping=ov, modified=mod)
        except Exception:
            edf = None
        if edf is not None and not (edf == edf):
            edf = None
        rows.append({"alpha": alpha, "d": d, "m": m, "n": n, "overlapping": ov, "modified": mod,
                     "edf": None if edf is None else float(edf)})
    (OUT / "edf_greenhall.json").write_text(json.dumps(rows) + "\n")
    print(f"wrote edf_greenhall.json ({len(rows)} cases)")


if __name__ == "__main__":
    edf_grid()
    intervals()
    main()
