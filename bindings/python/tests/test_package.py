"""The package's face: version from the library, the command list, the result form."""
import subprocess

import numpy as np

import humpdyn
from conftest import humpdyn_binary


def test_version_is_the_library_s():
    out = subprocess.run([humpdyn_binary(), "--version"], capture_output=True, text=True)
    assert out.stdout.strip() == "humpdyn " + humpdyn.__version__


def test_functions_and_commands():
    for name in ["simulate", "poincare", "phase", "psp", "comfort", "classify", "lyapunov",
                 "floquet", "bifurcation", "map", "info"]:
        f = getattr(humpdyn, name)
        assert callable(f) and f.__name__ == name and f.__doc__
        assert name in humpdyn.commands()


def test_exceptions_hierarchy():
    assert issubclass(humpdyn.InputError, humpdyn.Error)
    assert issubclass(humpdyn.InputError, ValueError)
    assert issubclass(humpdyn.RunError, humpdyn.Error)
    assert issubclass(humpdyn.RunError, RuntimeError)
    assert issubclass(humpdyn.ArgumentTypeError, humpdyn.InputError)
    assert issubclass(humpdyn.ArgumentTypeError, TypeError)


def test_result_form():
    # transient 4: the record starts past the initial bounce, in which the tire would pull
    # (z > 0) and the CLI warns that the motion left the model's physical range
    r = humpdyn.poincare(transient=4, record=3)
    assert r.command == "poincare" and r.nrows == 3 and r.warnings == []
    assert all(isinstance(v, np.ndarray) and v.dtype == np.float64 for v in r.values())
    assert r["k"].tolist() == [0.0, 1.0, 2.0]
    assert "poincare" in repr(r)
