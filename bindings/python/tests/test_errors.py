"""Hostile calls raise, never crash or hang: bad values and unknown options give
humpdyn.InputError whose message is the CLI's stderr line for the same options (without
"humpdyn: error: "), values of impossible types give humpdyn.ArgumentTypeError, and file
or terminal options are refused."""
import os

import pytest

import humpdyn
from conftest import run_cli

SMALL = dict(transient=2, record=2)


def cli_error_line(command, kwargs, extra=()):
    rc, out, err = run_cli(command, kwargs, extra)
    assert rc == 2, (rc, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("humpdyn: error: "), err
    return lines[0][len("humpdyn: error: "):]


CASES = [
    ("poincare", dict(speed="fast")),
    ("poincare", dict(speed=float("nan"))),
    ("poincare", dict(speed=float("inf"))),
    ("poincare", dict(speed=-58.6)),
    ("poincare", dict(speed=0.0)),
    ("poincare", dict(height=1e300)),
    ("poincare", dict(transient=-1)),
    ("poincare", dict(record=0)),
    ("poincare", dict(record=10 ** 30)),
    ("poincare", dict(record=2.5)),
    ("poincare", dict(method="euler")),
    ("poincare", dict(rtol=1.0)),
    ("poincare", dict(speeed=58.6)),            # a typo: the CLI suggests --speed
    ("poincare", dict(zzzz=1)),                 # nothing close
    ("poincare", dict(samples_per_period=10)),  # not an option of poincare
    ("simulate", dict(samples_per_period=0)),
    ("bifurcation", dict(points=10 ** 7, record=10 ** 6)),  # output too large
    ("bifurcation", dict(param="colour")),
    ("map", dict(points=-3)),
    ("lyapunov", dict(spectrum="maybe")),
    ("classify", dict(transient="auto", max_period=0)),
    ("info", dict(set={"vehicle.mass": 300})),
    ("info", dict(set={"vehicle.ms": -1})),
    ("info", dict(set={"nosection": 1})),
]


def cli_form(kwargs):
    """The CLI's options for the same call (spectrum='maybe' -> --spectrum=maybe)."""
    kw, extra = dict(kwargs), []
    if "spectrum" in kw:
        extra.append("--spectrum=" + kw.pop("spectrum"))
    return kw, extra


@pytest.mark.parametrize("command,kwargs", CASES)
def test_bad_input_gives_the_cli_message(command, kwargs):
    kw, extra = cli_form(kwargs)
    want = cli_error_line(command, dict(SMALL, **kw), extra)
    with pytest.raises(humpdyn.InputError) as e:
        getattr(humpdyn, command)(**dict(SMALL, **kwargs))
    assert str(e.value) == want
    assert e.value.code == 2
    assert isinstance(e.value, ValueError) and isinstance(e.value, humpdyn.Error)


def test_typo_suggests_the_option():
    with pytest.raises(humpdyn.InputError, match="did you mean '--speed'"):
        humpdyn.poincare(speeed=58.6)


@pytest.mark.parametrize("value", [[1, 2], None, {"a": 1}, object(), b"58.6", (58.6,),
                                   1 + 2j])
def test_impossible_types(value):
    with pytest.raises(humpdyn.ArgumentTypeError) as e:
        humpdyn.poincare(speed=value, **SMALL)
    assert isinstance(e.value, TypeError) and isinstance(e.value, humpdyn.InputError)
    assert "speed" in str(e.value)


def test_bad_set_and_config_types():
    with pytest.raises(TypeError):
        humpdyn.info(set=[("vehicle.ms", 300)])
    with pytest.raises(TypeError):
        humpdyn.info(set={1: 2})
    with pytest.raises(TypeError):
        humpdyn.info(config=3)
    with pytest.raises(TypeError):
        humpdyn.info(set={"vehicle.ms": None})


def test_positional_arguments_refused():
    with pytest.raises(TypeError):
        humpdyn.poincare(58.6)
    with pytest.raises(TypeError):
        humpdyn.run()


def test_too_many_sets_gives_the_cli_message():
    many = [("--set", "vehicle.ms=%d" % (300 + i)) for i in range(300)]
    extra = [a for pair in many for a in pair]
    want = cli_error_line("info", {}, extra)
    # a dict holds each key once: 300 --set options go through the low-level run
    opts = [("set", "vehicle.ms=%d" % (300 + i)) for i in range(300)]
    with pytest.raises(humpdyn.InputError) as e:
        humpdyn._humpdyn.run("info", opts)
    assert str(e.value) == want


def test_config_file_missing(tmp_path):
    path = str(tmp_path / "missing.ini")
    want = cli_error_line("info", {}, ["--config", path])
    with pytest.raises(humpdyn.InputError) as e:
        humpdyn.info(config=path)
    assert str(e.value) == want


@pytest.mark.parametrize("opt", ["out", "json", "plot", "quiet", "resume", "force", "help"])
def test_file_and_terminal_options_refused(opt, tmp_path):
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        with pytest.raises(humpdyn.InputError):
            humpdyn.poincare(**{opt: "x.csv" if opt in ("out", "json") else "x.png"
                                if opt == "plot" else True}, **SMALL)
    finally:
        os.chdir(cwd)
    assert os.listdir(tmp_path) == []


def test_unknown_and_file_writing_commands():
    with pytest.raises(humpdyn.InputError) as e:
        humpdyn.run("nope")
    assert "nope" in str(e.value)
    with pytest.raises(humpdyn.InputError):
        humpdyn.run("paper")
    with pytest.raises(humpdyn.ArgumentTypeError):
        humpdyn.run(3)


def test_nul_and_surrogates():
    with pytest.raises(humpdyn.InputError):
        humpdyn.poincare(speed="58\x006", **SMALL)
    with pytest.raises(ValueError):  # UnicodeEncodeError: not UTF-8 encodable
        humpdyn.poincare(speed="\udcff", **SMALL)


def test_low_level_run_checks_its_arguments():
    run = humpdyn._humpdyn.run
    with pytest.raises(TypeError):
        run("info", 5)
    with pytest.raises(TypeError):
        run("info", [("speed",)])
    with pytest.raises(TypeError):
        run("info", [("speed", 58.6)])
    with pytest.raises(TypeError):
        run(b"info", [])


def test_error_leaves_module_usable():
    with pytest.raises(humpdyn.InputError):
        humpdyn.poincare(speed="fast")
    assert humpdyn.poincare(**SMALL).nrows == 2


def test_failed_run_gives_run_error_with_the_cli_message(tmp_path):
    """A 30 mm hump at 40 km/h diverges (the printed damper law leaves its dissipative
    range and the state blows up past its velocity bound): the CLI exits 1 with one error
    line. The binding returns nothing, so its message is the CLI's with --out FILE ("no
    output written"), not with --out - (where rows already went out)."""
    kw = dict(height=30.0, speed=40.0, transient=20, record=2)
    rc, out, err = run_cli("poincare", kw, out=tmp_path / "x.csv")
    assert rc == 1 and not (tmp_path / "x.csv").exists()
    want = err.strip().splitlines()[-1]
    assert want.startswith("humpdyn: error: ")
    with pytest.raises(humpdyn.RunError) as e:
        humpdyn.poincare(**kw)
    assert "humpdyn: error: " + str(e.value) == want
    assert e.value.code == 1
    assert isinstance(e.value, RuntimeError) and not isinstance(e.value, ValueError)
