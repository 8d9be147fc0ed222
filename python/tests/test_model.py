"""The Python package against the command line (the independent party here is the binary's
own ``--json``): every result equals it to the last digit, every error carries its message."""

import json

import pytest

import pneuflutter
from conftest import cli_error, cli_json


CASES = [
    ("clamped_fin.toml", "root-locus"),
    ("clamped_fin.toml", "pk"),
    ("typical_section.toml", "pk"),
    ("typical_section.toml", "k"),
    ("typical_section.toml", "root-locus"),
    ("modal_section.toml", "pk"),
    ("free_free_section.toml", "root-locus"),
    ("panel_ssss.toml", "root-locus"),
    ("full_missile.toml", "root-locus"),
]


@pytest.mark.parametrize("name,method", CASES)
def test_flutter_equals_the_cli_json(examples, name, method):
    path = examples / name
    r = pneuflutter.Model.load(path).flutter(method=method)
    assert r.to_dict() == cli_json("flutter", path, "--method", method)
    json.dumps(r.to_dict())


def test_typed_fields_are_the_first_crossing(examples):
    r = pneuflutter.Model.load(examples / "clamped_fin.toml").flutter()
    d = r.to_dict()
    assert r.method == "root-locus"
    assert r.velocity_m_s == d["flutter"][0]["velocity_m_s"]
    assert r.frequency_hz == d["flutter"][0]["frequency_hz"]
    assert r.mode == d["flutter"][0]["mode"]
    assert "m/s" in repr(r)


def test_overrides_equal_the_cli_flags(examples):
    path = examples / "clamped_fin.toml"
    r = pneuflutter.Model.load(path).flutter(
        pitch_stiffness=2000.0, velocity_min=400.0, velocity_max=900.0, velocity_points=31)
    assert r.to_dict() == cli_json(
        "flutter", path, "--pitch-stiffness", 2000, "--velocity-min", 400,
        "--velocity-max", 900, "--velocity-points", 31)


def test_from_toml_equals_load(examples):
    path = examples / "clamped_fin.toml"
    a = pneuflutter.Model.load(path).flutter().to_dict()
    b = pneuflutter.Model.from_toml(path.read_text(), path).flutter().to_dict()
    assert a == b


def test_with_values_equals_the_edited_file(examples, tmp_path):
    path = examples / "clamped_fin.toml"
    text = path.read_text()
    assert "altitude_m = 8000.0" in text
    edited = tmp_path / "clamped_fin.toml"
    edited.write_text(text.replace("altitude_m = 8000.0", "altitude_m = 5000.0"))
    m = pneuflutter.Model.load(path).with_values({"flight.altitude_m": 5000})
    assert m.flutter().to_dict()["altitude_m"] == 5000
    assert m.flutter().to_dict()["flutter"] == cli_json("flutter", edited)["flutter"]


def test_a_bad_model_raises_the_cli_message(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\n[structure.fin]\nspan_m = -1\n')
    with pytest.raises(pneuflutter.ModelError) as e:
        pneuflutter.Model.load(bad)
    assert isinstance(e.value, ValueError)
    assert str(e.value) == cli_error("modes", bad)


def test_a_refused_method_names_the_keyword(examples):
    m = pneuflutter.Model.load(examples / "clamped_fin.toml")
    with pytest.raises(pneuflutter.ModelError, match="method k is available"):
        m.flutter(method="k")
    with pytest.raises(pneuflutter.ModelError, match="velocity_min 100: allowed is a supersonic"):
        m.flutter(velocity_min=100.0)
    with pytest.raises(pneuflutter.ModelError, match="allowed are"):
        m.flutter(method="nope")
    with pytest.raises(pneuflutter.ModelError, match="values flight.nothing"):
        m.with_values({"flight.nothing.x": 1.0})


@pytest.mark.parametrize("name", ["clamped_fin.toml", "typical_section.toml", "modal_section.toml",
                                  "full_missile.toml", "panel_ssss.toml", "strip_fin.toml"])
def test_modes_equal_the_cli_json(examples, name):
    m = pneuflutter.Model.load(examples / name).modes()
    assert m.to_dict() == cli_json("modes", examples / name)
    assert len(m) == len(m.frequencies_hz) > 0


def test_modes_refuse_a_spring_on_a_section(examples):
    with pytest.raises(pneuflutter.ModelError, match="pitch_stiffness applies to a fin"):
        pneuflutter.Model.load(examples / "typical_section.toml").modes(pitch_stiffness=10.0)


def test_simulate_equals_the_cli_json_and_its_history(examples, tmp_path):
    import csv
    import numpy as np
    path = examples / "clamped_fin.toml"
    r = pneuflutter.Model.load(path).simulate(500.0, dc=40.0, duration=0.5)
    out = tmp_path / "sim"
    assert r.to_dict() == cli_json("simulate", path, "--velocity", 500, "--dc", 40,
                                   "--duration", 0.5, "--out", out)
    h = r.history
    assert isinstance(h["time_s"], np.ndarray) and h["modal"].shape == (5, len(h["time_s"]))
    with open(out / "time_history.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(h["time_s"])
    # The CSV carries 11 significant digits (%.10e): the arrays agree to that.
    for col in ["time_s", "fin_pitch_deg", "pressure_1_pa", "pressure_2_pa", "hinge_moment_nm"]:
        csv_col = np.array([float(row[col]) for row in rows])
        assert np.allclose(h[col], csv_col, rtol=1e-10, atol=1e-12 * np.abs(csv_col).max()), col
    assert r.response == "converging"


def test_simulate_refusals_name_the_keyword(examples):
    m = pneuflutter.Model.load(examples / "clamped_fin.toml")
    with pytest.raises(pneuflutter.ModelError, match="dc 150: allowed is a duty cycle"):
        m.simulate(500.0, dc=150.0)
    with pytest.raises(pneuflutter.ModelError, match="dt 0: allowed is a finite time step"):
        m.simulate(500.0, dt=0.0)
    with pytest.raises(pneuflutter.ModelError, match="no \\[actuator\\] table"):
        pneuflutter.Model.load(examples / "panel_ssss.toml").simulate(500.0)


def test_a_pitch_disturbance_equals_the_cli_and_starts_the_fin_pitched(examples):
    path = examples / "clamped_fin.toml"
    m = pneuflutter.Model.load(path)
    r = m.simulate(500.0, dc=40.0, duration=0.5, friction=True, disturbance_deg=-1.5)
    assert r.to_dict() == cli_json("simulate", path, "--velocity", 500, "--dc", 40,
                                   "--duration", 0.5, "--friction", "--disturbance-deg", -1.5)
    assert r.history["fin_pitch_deg"][0] == -1.5
    with pytest.raises(pneuflutter.ModelError, match="disturbance_deg 1 with the Floquet"):
        m.boundary(dc=40, criterion="floquet", disturbance_deg=1.0)


def test_simulate_schedules_equal_the_cli(examples):
    path = examples / "clamped_fin.toml"
    m = pneuflutter.Model.load(path)
    r = m.simulate(500.0, duration=0.4, schedule_1=[(0, 0), (0.2, 40)], schedule_2=[(0.3, 10)])
    cli = cli_json("simulate", path, "--velocity", 500, "--duration", 0.4,
                   "--schedule-1", "0:0,0.2:40", "--schedule-2", "0.3:10")
    assert r.to_dict() == cli
    with pytest.raises(pneuflutter.ModelError, match="schedule_1 `0.2:40`: the times must"):
        m.simulate(500.0, schedule_1=[(0.3, 0), (0.2, 40)])
    with pytest.raises(pneuflutter.ModelError, match="dc: not with schedule_1"):
        m.simulate(500.0, dc=20, schedule_1=[(0, 10)])
