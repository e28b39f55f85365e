"""Compiled twins of CasADi Functions (enginemount.native.build)."""

import shutil

import casadi as ca
import numpy as np
import pytest

from enginemount.native import build
from enginemount.native.build import BuildSettings, compiled


def _fun():
    t = ca.SX.sym("t")
    p = ca.SX.sym("p", 3)
    out = ca.vertcat(p[0] * ca.sin(2 * t) ** 2 + p[1] * ca.cos(t), ca.sqrt(1 + p[2] * t * t))
    return ca.Function("twin_test", [t, p], [out])


@pytest.mark.skipif(shutil.which("gcc") is None, reason="no C compiler")
def test_compiled_twin_rounds_like_the_vm(tmp_path, monkeypatch):
    monkeypatch.setenv("ENGINEMOUNT_CACHE", str(tmp_path))
    monkeypatch.delenv("ENGINEMOUNT_COMPILE", raising=False)
    monkeypatch.delenv("CC", raising=False)
    monkeypatch.setattr(build, "SETTINGS", BuildSettings.from_environment())
    f = _fun()
    g = compiled(f)
    assert g is not None and g.name() == f.name()
    assert len(list(tmp_path.glob("twin_test_*.so"))) == 1
    t = np.linspace(0, 7, 101)
    p = np.array([1.3, -0.7, 2.1])
    a = np.array(f.map(t.size, [False, True], [False])(t, p))
    b = np.array(g.map(t.size, [False, True], [False])(t, p))
    assert np.array_equal(a, b)                 # bit for bit
    assert compiled(f) is g                     # loaded once per process


def test_compiling_can_be_switched_off_or_be_missing(monkeypatch, tmp_path):
    monkeypatch.setenv("ENGINEMOUNT_CACHE", str(tmp_path))
    monkeypatch.setenv("ENGINEMOUNT_COMPILE", "0")
    monkeypatch.setattr(build, "SETTINGS", BuildSettings.from_environment())
    assert compiled(_fun()) is None
    monkeypatch.setenv("ENGINEMOUNT_COMPILE", "1")
    monkeypatch.setenv("CC", "no-such-compiler-here")
    monkeypatch.setattr(build, "SETTINGS", BuildSettings.from_environment())
    assert compiled(_fun()) is None


def test_the_environment_is_read_once_into_frozen_settings(tmp_path):
    env = {"ENGINEMOUNT_CACHE": str(tmp_path), "ENGINEMOUNT_COMPILE": "0",
           "CC": "no-such-compiler-here"}
    s = BuildSettings.from_environment(env)
    assert (s.enabled, s.cache, s.cc, s.compiler, s.compiles) == \
        (False, tmp_path, "no-such-compiler-here", None, False)
    default = BuildSettings.from_environment({})
    assert default.enabled and default.cc == "gcc"
    assert default.cache.parts[-2:] == (".cache", "enginemount")
    with pytest.raises(AttributeError):
        s.enabled = True                        # frozen
