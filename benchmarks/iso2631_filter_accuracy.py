"""Accuracy of hislo's digital weighting filters against the analog ISO 2631-1 definition.

For each weighting and sample rate: the largest |error| [dB] of the bilinear (pre-warped)
second-order sections over the weighting's nominal range (capped at 0.45 fs), the
up-sampling factor hislo then uses for the default 0.15 dB tolerance, and the error after it.

    .venv/bin/python benchmarks/iso2631_filter_accuracy.py
"""

import numpy as np

from hislo.iso2631.weighting import (
    FILTER_TOLERANCE_DB,
    NOMINAL_RANGE_HZ,
    WEIGHTING_NAMES,
    filter_error_db,
    filter_upsampling_factor,
)

RATES_HZ = (100.0, 200.0, 256.0, 500.0, 1000.0, 2000.0, 5000.0)


def main() -> None:
    print(f"max |filter - analog| [dB] over the nominal range (tolerance {FILTER_TOLERANCE_DB} dB)")
    print("weighting | " + " | ".join(f"{fs:g} Hz" for fs in RATES_HZ))
    for name in WEIGHTING_NAMES:
        cells = []
        lo, hi = NOMINAL_RANGE_HZ[name]
        for fs in RATES_HZ:
            f = np.geomspace(lo, min(hi, 0.45 * fs), 200)
            raw = np.max(np.abs(filter_error_db(name, fs, f)))
            k = filter_upsampling_factor(name, fs)
            after = np.max(np.abs(filter_error_db(name, fs * k, f)))
            cells.append(f"{raw:.3f}" + (f" (x{k}: {after:.3f})" if k > 1 else ""))
        print(f"{name} | " + " | ".join(cells))


if __name__ == "__main__":
    main()
