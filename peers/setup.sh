#!/usr/bin/env bash
# Creates the isolated peer environment at .peers/venv: pyfuzzylite and scikit-fuzzy pinned to the
# versions DESIGN.md measured. pyfuzzylite 8 needs numpy < 2, which must never reach fuzzydsl's own
# runtime, so the peers live in their own venv and talk to us through files (FLL text, JSON points).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="$here/.peers/venv"
python="${PYTHON:-python3}"
if [[ ! -x "$venv/bin/python" ]]; then
    "$python" -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet --upgrade pip
# networkx, packaging: scikit-fuzzy imports them but does not declare them.
# scipy: skfuzzy imports it at import time; numpy<2 is what pyfuzzylite 8.0.6 supports.
"$venv/bin/python" -m pip install --quiet \
    "pyfuzzylite==8.0.6" "scikit-fuzzy==0.5.0" "networkx" "packaging" "numpy<2" "scipy" \
    "pyit2fls==0.9.0" "matplotlib"  # interval type-2 peer (tests/type2/test_pyit2fls.py)
"$venv/bin/python" - <<'PY'
import fuzzylite, skfuzzy, numpy
print(f"peers venv ready: pyfuzzylite {fuzzylite.__version__}, scikit-fuzzy {skfuzzy.__version__}, numpy {numpy.__version__}")
PY
