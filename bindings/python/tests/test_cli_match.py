"""Every function of the package against the humpdyn CLI run with the same settings
(`--out -`): the same column names in the same order, the same number of rows, and every
number equal to the CLI's printed text read with float() (17 significant digits: exact),
every text field equal. The settings are small (a few periods, a few points)."""
import csv

import numpy as np
import pytest

import humpdyn
from conftest import cli_table, same_number

SHORT = dict(speed=58.6, transient=5, record=4)


def cli_numbers(texts):
    assert "nan" not in [t.lower() for t in texts], "the CLI never prints nan"
    return np.array([np.nan if t == "" else float(t) for t in texts], dtype=np.float64)


def check_table(command, kwargs, result, extra=()):
    header, rows = cli_table(command, kwargs, extra)
    assert isinstance(result, humpdyn.Result)
    assert list(result.columns) == header
    assert list(result.keys()) == header
    assert result.nrows == len(rows) and len(rows) > 0
    for j, name in enumerate(header):
        col = result[name]
        texts = [r[j] for r in rows]
        assert isinstance(col, np.ndarray) and col.shape == (len(rows),)
        if col.dtype.kind == "U":
            assert col.tolist() == texts, name
        else:
            assert col.dtype == np.float64, name
            want = cli_numbers(texts)
            assert np.array_equal(col, want, equal_nan=True), name
            assert np.array_equal(np.signbit(col), np.signbit(want)), name
    return header, rows


def check_scalars(command, kwargs, result, extra=()):
    header, rows = cli_table(command, kwargs, extra)
    assert header == ["key", "value"]
    assert list(result.scalars) == [r[0] for r in rows]
    assert list(result.keys()) == [r[0] for r in rows]
    assert result.columns == () and result.nrows == 0
    for key, text in rows:
        v = result[key]
        if isinstance(v, bool):
            assert text == ("true" if v else "false"), key
        elif isinstance(v, float):
            assert same_number(text, v), (key, text, v)
        else:
            assert isinstance(v, str), key
            assert v == text, key
            # a field the CLI prints as a number must come back as one
            try:
                float(text)
            except ValueError:
                pass
            else:
                pytest.fail("%s: number %r came back as text" % (key, text))
    return rows


def test_simulate():
    kw = dict(speed=58.6, transient=2, record=2, samples_per_period=10)
    r = humpdyn.simulate(**kw)
    header, rows = check_table("simulate", kw, r)
    assert header == ["t", "x_s", "v_s", "x_u", "v_u", "x_r", "a_s"]
    assert len(rows) == (2 + 2) * 10 + 1


def test_poincare():
    r = humpdyn.poincare(**SHORT)
    header, rows = check_table("poincare", SHORT, r)
    assert header == ["k", "t", "x_s", "v_s", "x_u", "v_u"] and len(rows) == 4


def test_poincare_phase_and_method():
    kw = dict(speed=66.98, transient=3, record=3, phase=0.25, method="dopri5", rtol=1e-9)
    check_table("poincare", kw, humpdyn.poincare(**kw))


def test_phase():
    kw = dict(speed=50.6, transient=3, record=1, samples_per_period=40)
    header, rows = check_table("phase", kw, humpdyn.phase(**kw))
    assert len(rows) == 41


def test_psp():
    kw = dict(speed=66.98, transient=3, record=3, height=6.5, width=600)
    header, rows = check_table("psp", kw, humpdyn.psp(**kw))
    assert header == ["k", "psp"]


def test_comfort_one_point():
    kw = dict(speed=58.6, transient=5, record=5)
    r = humpdyn.comfort(**kw)
    rows = check_scalars("comfort", kw, r)
    assert "a_w" in [k for k, _ in rows]
    # the physical range last, as the CLI's rows end; valid a bool as in the JSON
    assert [k for k, _ in rows][-5:] == ["valid", "valid_reason", "outside_fraction",
                                         "outside_from_s", "transient_outside"]
    assert isinstance(r["valid"], bool)


def test_comfort_sweep_follow_both():
    kw = dict(param="speed", from_=50.0, to=60.0, points=3, transient=5, record=5,
              mode="follow", direction="both")
    r = humpdyn.comfort(**kw)
    header, rows = check_table("comfort", kw, r)
    assert r["direction"].dtype.kind == "U" and set(r["direction"]) == {"up", "down"}
    assert header[-4:] == ["valid", "valid_reason", "outside_fraction", "direction"]


def test_classify():
    kw = dict(speed=58.6, transient=20, record=200)
    r = humpdyn.classify(**kw)
    check_scalars("classify", kw, r)
    assert isinstance(r["motion"], str) and isinstance(r["converged"], bool)
    assert isinstance(r["valid"], bool)


def test_lyapunov_and_spectrum():
    kw = dict(speed=58.6, transient=20, record=50)
    check_scalars("lyapunov", kw, humpdyn.lyapunov(**kw))
    r = humpdyn.lyapunov(spectrum=True, **kw)
    check_scalars("lyapunov", dict(kw, spectrum=True), r)
    assert "lambda_4" in r


def test_floquet():
    kw = dict(speed=58.6, transient=50, period=2)
    r = humpdyn.floquet(**kw)
    check_scalars("floquet", kw, r)
    assert isinstance(r["stable"], bool) and r["period"] == 2.0
    assert r["mu1_abs"] >= r["mu4_abs"]


def test_continue():
    kw = dict(param="speed", from_=15.0, to=18.0, height=80,
              set={"vehicle.symmetric_damper": "true", "vehicle.tire_liftoff": "true"})
    r = humpdyn.continue_(**kw)
    header, rows = check_table("continue", kw, r)
    assert list(r["event"]).count("pd") == 1 and r["stable"].dtype.kind == "U"


def test_continue_locus():
    kw = dict(param="speed", from_=15.0, to=18.0, height=80, locus="pd", param2="height",
              from2=76, to2=84,
              set={"vehicle.symmetric_damper": "true", "vehicle.tire_liftoff": "true"})
    r = humpdyn.continue_(**kw)
    header, rows = check_table("continue", kw, r)
    assert header[:3] == ["value", "value2", "period"]
    assert list(r["event"]).count("pd") == 1 and r["value2"].min() >= 76


def test_bifurcation_batched_and_scalar():
    kw = dict(param="speed", from_=50.0, to=60.0, points=4, transient=5, record=3)
    r = humpdyn.bifurcation(**kw)
    header, rows = check_table("bifurcation", kw, r)
    assert header == ["value", "k", "x_s", "v_s", "x_u", "v_u"] and len(rows) == 12
    kw = dict(kw, engine="scalar", threads=1)
    check_table("bifurcation", kw, humpdyn.bifurcation(**kw))


def test_bifurcation_summary(tmp_path):
    kw = dict(param="height", from_=4.0, to=6.0, points=3, transient=5, record=3)
    r = humpdyn.bifurcation(summary=True, **kw)
    summary = tmp_path / "summary.csv"
    # the CLI writes the summary to its own file (its --out, the samples, is not used here)
    cli_table("bifurcation", kw, ["--summary", str(summary)])
    with open(summary) as f:
        rows = list(csv.reader(f))
    assert len(rows) == 4
    assert list(r.columns) == rows[0]
    assert rows[0] == ["value", "motion", "period", "lyapunov", "psp_mean", "vs_rms", "valid",
                       "valid_reason", "outside_fraction"]
    for j, name in enumerate(rows[0]):
        texts = [row[j] for row in rows[1:]]
        if r[name].dtype.kind == "U":
            assert r[name].tolist() == texts
        else:
            assert np.array_equal(r[name], cli_numbers(texts), equal_nan=True), name


def test_bifurcation_compare():
    kw = dict(from_=55.0, to=60.0, points=2, transient=5, record=2)
    r = humpdyn.bifurcation(compare=["width=650", "height=6"], **kw)
    check_table("bifurcation", kw, r, ["--compare", "width=650", "--compare", "height=6"])
    assert sorted(set(r["config"].tolist())) == [0.0, 1.0, 2.0]


def test_basins():
    kw = dict(speed=50, points=4, points2=3, x_from=-0.02, x_to=0.02, y_from=-0.2,
              y_to=0.2, transient=400, record=40)
    r = humpdyn.basins(**kw)
    header, rows = check_table("basins", kw, r)
    assert header[:5] == ["x0", "y0", "attractor", "motion", "period"] and len(rows) == 12
    assert set(r["motion"]) == {"periodic"} and set(r["period"]) == {1.0}


def test_map():
    kw = dict(points=3, points2=2, transient=20, record=50)
    r = humpdyn.map(**kw)
    header, rows = check_table("map", kw, r)
    assert header == ["value1", "value2", "motion", "period", "lyapunov", "valid",
                      "valid_reason", "outside_fraction"]
    assert r["motion"].dtype.kind == "U"
    # valid is text as in the CSV; the reason empty and the fraction 0 exactly when valid
    assert r["valid"].dtype.kind == "U" and r["valid_reason"].dtype.kind == "U"
    for v, why, f in zip(r["valid"], r["valid_reason"], r["outside_fraction"]):
        assert v in ("true", "false")
        assert (v == "true") == (why == "") == (f == 0.0), (v, why, f)
        assert 0.0 <= f <= 1.0


def test_info_with_set():
    kw = dict(speed=58.6, height=6.5, set={"vehicle.ms": 300, "vehicle.tire_liftoff": True})
    r = humpdyn.info(**kw)
    # the CLI gets --set vehicle.tire_liftoff=true (the binding's spelling of True)
    cli_kw = dict(kw, set={"vehicle.ms": 300, "vehicle.tire_liftoff": "true"})
    check_scalars("info", cli_kw, r)
    assert r["vehicle.ms"] == 300.0 and r["vehicle.tire_liftoff"] is True
    assert r["speed_kmh"] == 58.6


def test_config_file(tmp_path):
    ini = tmp_path / "car.ini"
    ini.write_text("[vehicle]\nms = 280\n[road]\nheight_mm = 7\n")
    kw = dict(transient=3, record=3)
    r = humpdyn.poincare(config=str(ini), **kw)
    check_table("poincare", kw, r, ["--config", str(ini)])
    # an explicit option beats the file, as on the command line
    r2 = humpdyn.info(config=ini, height=5.5)
    assert r2["road.height_mm"] == 5.5 and r2["vehicle.ms"] == 280.0


def test_numpy_scalars_are_values():
    kw = dict(speed=58.6, transient=5, record=4)
    r = humpdyn.poincare(speed=np.float64(58.6), transient=np.int64(5), record=np.int32(4))
    check_table("poincare", kw, r)


def test_regions():
    kw = dict(param="speed", from_=50.0, to=60.0, points=2, resolution=5.0, transient=20,
              record=50)
    r = humpdyn.regions(**kw)
    header, rows = check_table("regions", kw, r)
    assert header == ["from", "to", "motion", "period", "valid"]
    assert r["valid"].dtype.kind == "U" and set(r["valid"].tolist()) <= {"true", "false"}


def test_diverged_points_warn_like_the_cli(recwarn):
    """A height sweep at 40 km/h whose 30 mm point diverges (the printed damper law
    c1 w + c2 w^2 leaves its dissipative range and w blows up in finite time, past the
    velocity bound) while the 14 mm one stays bounded: the CLI writes no rows for it
    (bifurcation) or empty fields (comfort) and one warning line on stderr; the binding
    gives the same table and issues the same line as a HumpdynWarning."""
    from conftest import run_cli
    kw = dict(param="height", from_=14.0, to=30.0, points=2, speed=40.0, transient=20,
              record=2)
    for command in ("bifurcation", "comfort"):
        r = getattr(humpdyn, command)(**kw)
        check_table(command, kw, r)
        rc, out, err = run_cli(command, kw)
        want = [line[len("humpdyn: warning: "):] for line in err.splitlines()
                if line.startswith("humpdyn: warning: ")]
        assert rc == 0 and len(want) == 1
        assert r.warnings == want
        got = [str(w.message) for w in recwarn if w.category is humpdyn.HumpdynWarning]
        assert got[-1] == want[0]
    assert np.isnan(r["a_rms"][1]) and not np.isnan(r["a_rms"][0])
