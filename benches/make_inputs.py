"""Benchmark inputs, generated once and seeded: a gyro-like CSV (time at 1 kHz, three axes).

    python benches/make_inputs.py target/bench/gyro-100mb.csv [rows]
"""
import sys
from pathlib import Path

import numpy as np


def main():
    path = Path(sys.argv[1])
    rows = int(sys.argv[2]) if len(sys.argv) > 2 else 2_300_000
    if path.exists():
        return
    path.parent.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(20261213)
    t = np.arange(rows) / 1000.0
    # Rate noise around a bias, in deg/h, printed to about 9 significant digits as loggers do.
    gyro = rng.standard_normal((rows, 3)) * [0.5, 0.7, 0.9] + [1000.0, -2.5, 0.01]
    tmp = path.with_suffix(".tmp")
    with open(tmp, "w") as f:
        f.write("time,gx,gy,gz\n")
        np.savetxt(f, np.column_stack([t, gyro]), fmt=["%.3f", "%.9g", "%.9g", "%.9g"], delimiter=",")
    tmp.rename(path)


if __name__ == "__main__":
    main()
