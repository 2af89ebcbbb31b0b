"""Shared helpers of the humpdyn Python tests: run the CLI ($HUMPDYN, the humpdyn binary)
with the same settings as a binding call, and read its CSV output.

The tests compare the binding with the CLI, an independent way into the same library: the
CLI's text is parsed with float() (it prints 17 significant digits, which read back as
the very double) and compared with == to the binding's numbers.
"""
import csv
import io
import math
import os
import subprocess

import pytest


def humpdyn_binary():
    path = os.environ.get("HUMPDYN")
    if not path or not os.access(path, os.X_OK):
        pytest.fail("set HUMPDYN to the humpdyn binary (ctest does)")
    return path


def cli_args(kwargs):
    """The CLI options for binding keyword arguments, spelt out independently of the
    package: from_ -> --from, samples_per_period -> --samples-per-period, floats with
    repr(), ints with str(), set={k: v} -> --set k=v."""
    args = []
    for key, value in kwargs.items():
        if key == "set":
            for k, v in value.items():
                args += ["--set", "%s=%s" % (k, v)]
            continue
        name = key.rstrip("_").replace("_", "-")
        if value is True:
            args.append("--" + name)
        elif isinstance(value, float):
            args += ["--" + name, repr(value)]
        else:
            args += ["--" + name, str(value)]
    return args


def run_cli(command, kwargs, extra=(), out="-"):
    """(exit status, stdout, stderr) of `humpdyn COMMAND <options> --out OUT --quiet`."""
    p = subprocess.run([humpdyn_binary(), command] + cli_args(kwargs) + list(extra)
                       + ["--out", str(out), "--quiet"],
                       capture_output=True, text=True, timeout=120)
    return p.returncode, p.stdout, p.stderr


def cli_table(command, kwargs, extra=()):
    """The CLI's CSV output as (header, rows), rows as lists of str."""
    rc, out, err = run_cli(command, kwargs, extra)
    assert rc == 0, err
    rows = list(csv.reader(io.StringIO(out)))
    return rows[0], rows[1:]


def same_number(cli_text, value):
    """The CLI's field equals the binding's double: empty <-> NaN, else float(text) ==."""
    if cli_text == "":
        return isinstance(value, float) and math.isnan(value)
    return float(cli_text) == value


@pytest.fixture
def cli():
    return run_cli
