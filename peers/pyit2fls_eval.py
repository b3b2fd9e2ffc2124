"""Evaluate interval type-2 Mamdani systems with pyit2fls (run in the peers venv).

stdin: JSON {"systems": [{"tnorm", "snorm", "algorithm", "resolution", "inputs": {name: {terms:
{term: [a, b, c, la, lb, lc, h]}}}, "output": {"low", "high", "terms": {...}}, "rules": [[[(input,
term)...], term]], "points": [{input: x}]}]}; stdout: JSON, per system, per point [yl, yr] or
null where nothing fired. Triangles only: tri_mf([a, b, c, 1]) upper, tri_mf([la, lb, lc, h])
lower."""

import json
import sys

import numpy as np
from pyit2fls import (IT2FS, IT2Mamdani, max_s_norm, min_t_norm, probabilistic_sum_s_norm,
                      product_t_norm, tri_mf)

T = {"min": min_t_norm, "prod": product_t_norm}
S = {"max": max_s_norm, "probor": probabilistic_sum_s_norm}


def fs(domain, p):
    return IT2FS(domain, tri_mf, [p[0], p[1], p[2], 1.0], tri_mf, [p[3], p[4], p[5], p[6]])


def main():
    spec = json.load(sys.stdin)
    results = []
    for s in spec["systems"]:
        out = s["output"]
        domain = np.linspace(out["low"], out["high"], s["resolution"])
        fls = IT2Mamdani(T[s["tnorm"]], S[s["snorm"]], method="Centroid",
                         algorithm=s["algorithm"])
        sets = {}
        for name, var in s["inputs"].items():
            fls.add_input_variable(name)
            # an input's sets are evaluated at the crisp input only; the domain is unused
            sets[name] = {t: fs(domain, p) for t, p in var["terms"].items()}
        fls.add_output_variable("y")
        outs = {t: fs(domain, p) for t, p in out["terms"].items()}
        for ante, concl in s["rules"]:
            fls.add_rule([(v, sets[v][t]) for v, t in ante], [("y", outs[concl])])
        values = []
        for point in s["points"]:
            _, tr = fls.evaluate(point)
            yl, yr = tr["y"]
            values.append([float(yl), float(yr)])
        results.append(values)
    json.dump(results, sys.stdout)


if __name__ == "__main__":
    main()
