"""Golden values for gyrokit's Allan-type deviations, from allantools.

Run from the repository root with numpy and allantools installed:
    python tests/data/make_allan.py
It writes tests/data/allan/<series>.json: a rate series (exact float repr), its sample rate, and
what allantools' adev, oadev, mdev, hdev, ohdev, tdev return on it (data_type='freq') for the
'octave' and 'decade' grids. See tests/data/SOURCES.md.
"""
import json
from pathlib import Path

import allantools
import numpy as np

OUT = Path(__file__).parent / "allan"
KINDS = ["adev", "oadev", "mdev", "hdev", "ohdev", "tdev"]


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
                }
        (OUT / f"{name}.json").write_text(json.dumps(golden) + "\n")
        print(f"wrote {name}.json")


if __name__ == "__main__":
    main()
