"""Write fit.csv (training) and fit_validation.csv (held out) for examples/tune/fit.toml.

The rows sample the known function z = x^2 + 0.5 y at uniformly random points of [-1, 1]^2
(seeded: the files are the same on every machine). Run from anywhere:
    python examples/tune/make_fit_data.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np


def known(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return x * x + 0.5 * y


def write(path: Path, n: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    x, y = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
    rows = ["x,y,z"] + [f"{a!r},{b!r},{c!r}" for a, b, c in zip(x.tolist(), y.tolist(), known(x, y).tolist())]
    path.write_text("\n".join(rows) + "\n", encoding="utf-8")


if __name__ == "__main__":
    here = Path(__file__).parent
    write(here / "fit.csv", 200, 1)
    write(here / "fit_validation.csv", 400, 2)
