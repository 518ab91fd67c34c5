"""Times one reference computation on a series stored as text (one value a line) and prints
{"seconds": …, …} as JSON. Used by the node benchmarks, which time gyrokit on the same series.

    python benches/reference.py arima-mle FILE P Q
    python benches/reference.py order-select FILE MAX_P MAX_Q
    python benches/reference.py oadev FILE.f64 RATE      (raw little-endian float64)
    python benches/reference.py sarimax-filter FILE.f64 '{"ar": [...], "ma": [...], "sigma2": s, "r": r}'
"""
import json
import sys
import time
import warnings

import numpy as np


def main():
    task, path, *args = sys.argv[1:]
    x = np.fromfile(path, dtype="<f8") if path.endswith(".f64") else np.loadtxt(path)
    warnings.simplefilter("ignore")
    if task == "oadev":
        import allantools
        rate = float(args[0])
        t = time.perf_counter()
        taus, dev, _, _ = allantools.oadev(x, rate=rate, data_type="freq", taus="octave")
        seconds = time.perf_counter() - t
        print(json.dumps({"seconds": seconds, "tau": taus.tolist(), "dev": dev.tolist(),
                          "version": allantools.__version__}))
        return
    if task == "sarimax-filter":
        from statsmodels.tsa.statespace.sarimax import SARIMAX
        import statsmodels
        m = json.loads(args[0])
        t = time.perf_counter()
        model = SARIMAX(x, order=(len(m["ar"]), 0, len(m["ma"])), measurement_error=True, trend="n")
        res = model.filter(np.r_[m["ar"], m["ma"], m["r"], m["sigma2"]])
        seconds = time.perf_counter() - t
        print(json.dumps({"seconds": seconds, "logLikelihood": float(res.llf),
                          "version": statsmodels.__version__}))
        return
    if task == "arima-mle":
        from statsmodels.tsa.arima.model import ARIMA
        p, q = map(int, args)
        t = time.perf_counter()
        fit = ARIMA(x, order=(p, 0, q), trend="n").fit()
        seconds = time.perf_counter() - t
        out = {"seconds": seconds, "logLikelihood": float(fit.llf), "params": fit.params.tolist()}
    elif task == "order-select":
        from statsmodels.tsa.stattools import arma_order_select_ic
        max_p, max_q = map(int, args)
        t = time.perf_counter()
        sel = arma_order_select_ic(x, max_ar=max_p, max_ma=max_q, ic=["aic", "bic"], trend="n")
        seconds = time.perf_counter() - t
        out = {"seconds": seconds, "bic": [int(v) for v in sel.bic_min_order]}
    else:
        raise SystemExit(f"unknown task {task}")
    import statsmodels
    out["version"] = statsmodels.__version__
    print(json.dumps(out))


if __name__ == "__main__":
    main()
