"""humpdyn: nonlinear dynamics of a 2-DOF quarter car over rows of speed-control humps.

The Python face of the humpdyn library. Each function runs one command of the `humpdyn`
CLI in process and returns what the CLI would write with ``--out -``, bit for bit:

    >>> import humpdyn
    >>> r = humpdyn.poincare(speed=58.6, transient=500, record=100)
    >>> r["x_s"]                       # numpy float64 array, the CLI's CSV column x_s

Options are keyword arguments named as the CLI's options without the leading ``--``,
with ``_`` for ``-`` (``samples_per_period=200`` is ``--samples-per-period 200``), in the
CLI's units: speed in km/h, height, width and gap in mm, duty in percent. Python reserves
``from``: write ``from_`` (and ``to``) for ``--from``/``--to``; a trailing ``_`` is
dropped from every keyword. Config keys go in ``set``, a dict ``{"SECTION.KEY": value}``
(the CLI's ``--set SECTION.KEY=VALUE``, e.g. ``set={"vehicle.ms": 300}``), and INI files
in ``config`` (a path or a list of paths, read in order). Precedence is the CLI's:
defaults < config files < set < keyword options. ``compare`` (comfort, bifurcation) takes
a str or a list of str. The flag ``spectrum`` (lyapunov) takes True; ``summary=True``
(bifurcation) returns the CLI's ``--summary`` table (one row per point) instead of the
samples.

Values: int -> str(value), float -> repr(value) (which reads back as the same double),
bool -> "true"/"false", str -> as given (``transient="auto"``, ``method="rk4"``); numpy
scalars likewise. Every value is checked by the library exactly as the CLI checks it
(ranges, units, spelling), so bad input raises :class:`InputError` with the CLI's message
(without its ``humpdyn: error:`` prefix). Options that only concern files or the terminal
(out, json, plot, resume, quiet, force, help) are refused. Defaults are the CLI's.

Results: a :class:`Result`, a dict. The table commands (simulate, poincare, phase, psp,
bifurcation, map, regions, comfort sweeps) map each CSV column name of the CLI, in order,
to a numpy float64 array (NaN where the CLI writes an empty field) or, for text columns
(``motion``, ``direction``), a numpy array of str ("" where the CLI writes nothing).
The key,value commands (info, comfort at one point, classify, lyapunov, floquet) map each key of
the CLI to a float or a str (NaN / "" where the CLI writes an empty value); the texts
"true" and "false" become True and False. Warnings the CLI prints on stderr (diverged
sweep points) are issued as :class:`HumpdynWarning` and kept in ``Result.warnings``
(without the CLI's ``humpdyn: warning:`` prefix).

Errors: :class:`Error` (with ``.code``, the CLI's exit status, and ``.warnings``, the
warning lines of the failed run) is the base of
:class:`InputError` (also a ValueError; code 2: bad command, option or value) and
:class:`RunError` (also a RuntimeError; code 1: the run failed). A value of a type that
cannot be an option value (None, a list, a dict, ...) raises :class:`ArgumentTypeError`,
an InputError that is also a TypeError.

The library releases the interpreter lock while it integrates: calls from several
threads run at once.
"""

import numbers as _numbers
import os as _os
import warnings as _warnings

import numpy as _np

from . import _humpdyn
from ._humpdyn import Error, InputError, RunError

__all__ = [
    "simulate", "poincare", "phase", "psp", "comfort", "classify", "lyapunov", "floquet",
    "continue_", "bifurcation", "map", "regions", "basins", "info", "run", "commands", "Result", "Error", "InputError",
    "RunError", "ArgumentTypeError", "HumpdynWarning", "__version__",
]

__version__ = _humpdyn.version()


class ArgumentTypeError(InputError, TypeError):
    """An option value of a type that cannot be one (None, list, dict, ...); code 2."""

    def __init__(self, message):
        super().__init__(message)
        self.code = _humpdyn.BADINPUT
        self.warning = None
        self.warnings = []


class HumpdynWarning(UserWarning):
    """A warning line of the library (the CLI's ``humpdyn: warning:`` lines)."""


class Result(dict):
    """The output of one command: a dict, column or key name -> values.

    Attributes:
        command   the command that produced it ("poincare", ...)
        columns   the table's column names in the CLI's CSV order (empty for key,value
                  commands)
        scalars   the key names in the CLI's order (empty for table commands)
        nrows     rows of the table (0 for key,value commands)
        warnings  the library's warning lines (list of str, without the CLI's prefix)
    """

    def __init__(self, command, columns, scalars, warnings, nrows):
        super().__init__()
        self.command = command
        self.columns = tuple(columns)
        self.scalars = tuple(scalars)
        self.warnings = list(warnings)
        self.nrows = nrows
        for name, values in columns.items():
            if isinstance(values, list):
                values = _np.array(values, dtype=str)
            self[name] = values
        for name, value in scalars.items():
            if value == "true":
                value = True
            elif value == "false":
                value = False
            self[name] = value

    def __repr__(self):
        if self.columns:
            return "<humpdyn.Result %s: %d rows of %s>" % (
                self.command, self.nrows, ",".join(self.columns))
        return "<humpdyn.Result %s: %s>" % (self.command, dict.__repr__(self))


def _text(name, value):
    """The text the CLI would take for one value."""
    if isinstance(value, (bool, _np.bool_)):
        return "true" if value else "false"
    if isinstance(value, str):
        return value
    if isinstance(value, _numbers.Integral):
        return str(int(value))
    if isinstance(value, _numbers.Real):
        return repr(float(value))
    if value is None:
        raise ArgumentTypeError(
            "%s: None is not a value (leave the option out for its default)" % name)
    raise ArgumentTypeError(
        "%s: expected a number, a bool or a str, not %s" % (name, type(value).__name__))


def _path(name, value):
    if isinstance(value, (str, bytes, _os.PathLike)):
        p = _os.fsdecode(_os.fspath(value))
        return p
    raise ArgumentTypeError("%s: expected a path (str or os.PathLike), not %s"
                            % (name, type(value).__name__))


def _many(value):
    """A single value or a list/tuple of them."""
    if isinstance(value, (list, tuple)):
        return list(value)
    return [value]


def _options(set_, config, kwargs):
    opts = []
    if config is not None:
        for c in _many(config):
            opts.append(("config", _path("config", c)))
    if set_ is not None:
        if not hasattr(set_, "items"):
            raise ArgumentTypeError("set: expected a dict {'SECTION.KEY': value}, not %s"
                                    % type(set_).__name__)
        for key, value in set_.items():
            if not isinstance(key, str):
                raise ArgumentTypeError("set: keys are 'SECTION.KEY' strings, not %s"
                                        % type(key).__name__)
            opts.append(("set", "%s=%s" % (key, _text("set " + key, value))))
    for key, value in kwargs.items():
        name = key[:-1] if key.endswith("_") and len(key) > 1 else key
        if name == "compare" and isinstance(value, (list, tuple)):
            for spec in value:
                opts.append((name, _text(name, spec)))
            continue
        opts.append((name, _text(key, value)))
    return opts


def run(command, *, set=None, config=None, **options):
    """Run the humpdyn command `command` (see :func:`commands`) with `options`.

    The functions simulate, poincare, ... call this one; `set`, `config` and the keyword
    options are described in the package's documentation (help(humpdyn)).
    Returns a :class:`Result`.
    """
    if not isinstance(command, str):
        raise ArgumentTypeError("command: expected a str, not %s" % type(command).__name__)
    opts = _options(set, config, options)
    try:
        columns, scalars, warning, nrows = _humpdyn.run(command, opts)
    except Error as e:
        e.warnings = _warn(getattr(e, "warning", None))
        raise
    return Result(command, columns, scalars, _warn(warning), nrows)


def _warn(warning):
    """Issue the library's warning lines as HumpdynWarning; return them as a list."""
    lines = [w[len("warning: "):] if w.startswith("warning: ") else w
             for w in (warning.splitlines() if warning else [])]
    for line in lines:
        _warnings.warn(line, HumpdynWarning, stacklevel=4)
    return lines


def commands():
    """The commands :func:`run` accepts (a tuple of str)."""
    return _humpdyn.commands()


_COMMON = """
    Common options (all commands): speed (km/h), height, width, gap (mm), duty (percent),
    keep ('width'|'period'), xr_rate ('impulse'|'ignore'), engine ('auto'|'batch'|
    'scalar'), method ('rk4'|'dopri5'|'dop853'), rtol, atol, steps_per_period,
    transient, record (excitation periods), phase (Poincare phase in [0, 1)), threads;
    set={'SECTION.KEY': value}, config=path or [paths]. See help(humpdyn)."""


def _command(name, summary, extra, returns):
    def f(*, set=None, config=None, **options):
        return run(name, set=set, config=config, **options)

    f.__name__ = f.__qualname__ = name
    f.__doc__ = "%s\n%s%s\n\n    Returns a Result: %s\n" % (
        summary, _COMMON, ("\n    " + extra) if extra else "", returns)
    return f


simulate = _command(
    "simulate", "Time history over transient + record periods (humpdyn simulate).",
    "Also: samples_per_period (default 50).",
    "columns t, x_s, v_s, x_u, v_u, x_r, a_s (SI).")
poincare = _command(
    "poincare", "Poincare samples, one per recorded excitation period (humpdyn poincare).",
    "", "columns k, t, x_s, v_s, x_u, v_u (SI).")
phase = _command(
    "phase", "The recorded window, densely, for a phase portrait (humpdyn phase).",
    "Also: samples_per_period (default 200).", "columns t, x_s, v_s, x_u, v_u (SI).")
psp = _command(
    "psp", "Peak-to-peak of x_s in each recorded period (humpdyn psp).", "",
    "columns k, psp (m).")
comfort = _command(
    "comfort", "Vibration strength at one point, or a sweep (humpdyn comfort).",
    "Also, for a sweep: param, from_, to, points, mode ('fresh'|'follow'), direction\n"
    "    ('up'|'down'|'both'), compare (a spec or a list of specs).",
    "one point: keys a_rms, vs_db, a_w, vdv, crest, peak_w, a_mean, fs_hz, samples,\n"
    "    duration_s, exposure_s, exposure_humps, vdv_exposure, comfort_category, valid (bool),\n"
    "    valid_reason, outside_fraction, outside_from_s, transient_outside; a sweep:\n"
    "    columns value, a_rms, vs_db, a_w, vdv, crest, vdv_exposure, exposure_s,\n"
    "    comfort_category, valid (str), valid_reason, outside_fraction [, direction]\n"
    "    [, config]. exposure= (s) or humps= sets the VDV's exposure.")
classify = _command(
    "classify", "Motion type at one point with its evidence (humpdyn classify).",
    "Also: max_period; transient='auto'; record defaults to 500 here.",
    "keys motion, period, lyapunov, k01, converged, ... (the CLI's key,value rows).")
lyapunov = _command(
    "lyapunov", "Largest Lyapunov exponent at one point (humpdyn lyapunov).",
    "Also: spectrum=True (all four exponents); record defaults to 500 here.",
    "keys lyapunov_per_s, lyapunov_per_period, lyapunov_benettin_per_s, ...")
floquet = _command(
    "floquet", "Periodic orbit at one point and its Floquet multipliers (humpdyn floquet).",
    "Also: period (N of the period-N orbit, 1 to 64).",
    "keys period, stable (bool), lambda1, residual, iterations, T_s, x_s, v_s, x_u, v_u,\n"
    "    mu1_re, mu1_im, mu1_abs, mu1_arg, ... mu4_arg, saltation_crossings, valid (bool), ...")
continue_ = _command(
    "continue", "A branch of periodic orbits in one parameter (humpdyn continue).",
    "Also: param, from_, to, points (the first step), period, switch_pd=True; locus='pd'\n"
    "    or 'fold' with param2, from2, to2 (the locus of the first such event in two\n"
    "    parameters). Named continue_ (continue is a Python keyword).",
    "columns value, period, stable (str), mu1_abs, mu1_arg, lambda1, x_s, v_s, x_u, v_u,\n"
    "    event (str), valid (str), valid_reason, outside_fraction; a locus has value2\n"
    "    after value.")
bifurcation = _command(
    "bifurcation", "Sweep of one parameter: Poincare samples against it (humpdyn "
    "bifurcation).",
    "Also: param (default 'speed'), from_, to, points, mode, direction, max_period,\n"
    "    compare, summary=True. Values in the parameter's unit (km/h, mm, percent, SI).",
    "columns value, k, x_s, v_s, x_u, v_u [, direction] [, config]; with\n"
    "    summary=True: value, motion (str), period, lyapunov, psp_mean, vs_rms, valid (str),\n"
    "    valid_reason, outside_fraction [, ...].")
map = _command(
    "map", "Two-parameter sweep: motion type over a grid (humpdyn map).",
    "Also: param, from_, to, points, param2, from2, to2, points2, max_period.",
    "columns value1, value2, motion (str), period, lyapunov, valid (str), valid_reason,\n"
    "    outside_fraction.")
basins = _command(
    "basins", "Attractors and their basins over a grid of initial states (humpdyn basins).",
    "Also: plane ('x_s,v_s'), x_from, x_to, y_from, y_to, points, points2, match_tol,\n"
    "    max_period. The batched engine only.",
    "columns x0, y0, attractor, motion (str), period, valid (str), valid_reason,\n"
    "    outside_fraction.")
regions = _command(
    "regions", "A sweep merged into intervals of one motion type (humpdyn regions).",
    "Also: param, from_, to, points, resolution, max_period; record defaults to 500.",
    "columns from, to, motion (str), period, valid (str).")
info = _command(
    "info", "Parameters and derived quantities (humpdyn info).", "",
    "keys 'SECTION.KEY' for every setting (str as the CLI prints them, or bool), then\n"
    "    f_hz, T_s, phi, L_m, S_m, S0_m, H_m, V_ms, speed_kmh, delta_s_m, delta_u_m\n"
    "    (float) and derived (str).")
