"""Python 3.10 support: TOML is read by ``tomllib`` from 3.11 and by ``tomli`` below (primer._toml)."""
import importlib
import sys

import pytest


def test_python_310_path_uses_tomli_and_parses_alike(monkeypatch):
    tomli = pytest.importorskip("tomli")     # installed below 3.11 by pyproject's conditional dependency
    import primer._toml as compat
    monkeypatch.setattr(sys, "version_info", (3, 10, 12, "final", 0))
    try:
        old = importlib.reload(compat)
        assert old.tomllib is tomli
        text = 'phi = [0.0, 0.1]\nshear_rate = 100.0\n[run]\nworkers = 2\n'
        assert old.tomllib.loads(text) == {"phi": [0.0, 0.1], "shear_rate": 100.0, "run": {"workers": 2}}
    finally:
        monkeypatch.undo()
        importlib.reload(compat)
    if sys.version_info >= (3, 11):
        import tomllib  # novermin (only on 3.11+, guarded above)
        assert compat.tomllib is tomllib


def test_case_reader_goes_through_the_shared_reader(monkeypatch, tmp_path):
    """SuspensionCase.from_toml reads with primer._toml.tomllib (so tomli on 3.10)."""
    import primer._toml as compat
    from primer import sweep
    from primer.coupling.rheometer import SuspensionCase
    assert sweep.tomllib is compat.tomllib
    real = compat.tomllib
    calls = []

    class Spy:
        TOMLDecodeError = real.TOMLDecodeError

        @staticmethod
        def load(f):
            calls.append(f)
            return real.load(f)

    monkeypatch.setattr(compat, "tomllib", Spy)
    path = tmp_path / "case.toml"
    path.write_text("phi = 0.2\nshear_rate = 50.0\n")
    case = SuspensionCase.from_toml(path)
    assert calls and (case.phi, case.shear_rate) == (0.2, 50.0)
