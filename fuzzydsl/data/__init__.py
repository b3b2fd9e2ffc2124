"""The rule bases and scenarios that ship with fuzzydsl, found with ``importlib.resources``.

The paper's three rule bases (``fuzzy_pi``, ``angular_pi``, ``avoidance``) and its twelve
scenarios are package data: the packages ``fuzzydsl.data.rules`` and ``fuzzydsl.data.scenarios``.
In the repository they are the folders ``rules/`` and ``examples/scenarios/`` themselves
(``setup.py`` maps them in; there is one copy of each file), in a wheel they sit inside the
installed package. They are never looked up relative to the working directory: a ``fuzzy_pi.fz``
in the current folder does not replace the paper's; a user's own file is given by a path.

    >>> from fuzzydsl import data
    >>> data.rule_base("fuzzy_pi")          # doctest: +ELLIPSIS
    PosixPath('.../fuzzy_pi.fz')
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from ..errors import FuzzyFileError

RULES_PACKAGE = "fuzzydsl.data.rules"
SCENARIOS_PACKAGE = "fuzzydsl.data.scenarios"


#: where setup.py maps each data package from, in a checkout
_CHECKOUT = {RULES_PACKAGE: ("rules",), SCENARIOS_PACKAGE: ("examples", "scenarios")}


def _folder(package: str) -> Path:
    # fuzzydsl is installed as files (pip never zips a wheel), so the resource folder is a path
    try:
        return Path(str(resources.files(package)))
    except ModuleNotFoundError:
        # an editable install made before these became package data maps only 'fuzzydsl';
        # its checkout still has the folders (a wheel always has the packages)
        folder = Path(__file__).resolve().parents[2].joinpath(*_CHECKOUT[package])
        if folder.is_dir():
            return folder
        raise FuzzyFileError(f"the package data {package} is not installed; reinstall fuzzydsl "
                             "(pip install -e '.[dev]' in a checkout)", path=package) from None


def rules_dir() -> Path:
    """The folder of the built-in rule bases (``rules/`` in a checkout)."""
    return _folder(RULES_PACKAGE)


def scenarios_dir() -> Path:
    """The folder of the built-in scenarios (``examples/scenarios/`` in a checkout)."""
    return _folder(SCENARIOS_PACKAGE)


def rule_base_names() -> list[str]:
    """The built-in rule bases, by file name (``fuzzy_pi.fz``, ...)."""
    return sorted(p.name for p in rules_dir().glob("*.fz"))


def scenario_names() -> list[str]:
    """The built-in scenarios, by file name."""
    return sorted(p.name for p in scenarios_dir().glob("*.toml"))


def _find(folder: Path, names: list[str], name: str, suffix: str, what: str) -> Path:
    file = name if name.endswith(suffix) else name + suffix
    if file in names:
        return folder / file
    raise FuzzyFileError(f"no built-in {what} of that name; built-in: {', '.join(names)} "
                         f"(give a path such as ./{file} for a file of your own)", path=name)


def is_builtin_name(name: str | Path) -> bool:
    """A bare name (no folder part) of a built-in rule base, with or without ``.fz``."""
    text = str(name)
    if "/" in text or "\\" in text or text in ("", ".", ".."):
        return False
    file = text if text.endswith(".fz") else text + ".fz"
    return file in rule_base_names()


def rule_base(name: str) -> Path:
    """The path of the built-in rule base ``name`` (``fuzzy_pi`` or ``fuzzy_pi.fz``)."""
    return _find(rules_dir(), rule_base_names(), name, ".fz", "rule base")


def scenario(name: str) -> Path:
    """The path of the built-in scenario ``name`` (with or without ``.toml``)."""
    return _find(scenarios_dir(), scenario_names(), name, ".toml", "scenario")
