"""pneuflutter.sweep: the same rows locally and on a Dask LocalCluster of 2 workers, each equal
to the command line's flutter of the edited model file."""

import time

import pytest

import pneuflutter
from pneuflutter.sweep import points, sweep
from conftest import cli_json


VARY = {"flight.altitude_m": [0.0, 4000.0, 8000.0, 12000.0],
        "structure.fin.pitch_stiffness_nm_per_rad": [1500.0, 3000.0]}


def test_points_are_the_product_in_order():
    assert points({"a": [1, 2], "b": [3]}) == [{"a": 1, "b": 3}, {"a": 2, "b": 3}]
    with pytest.raises(ValueError):
        points({"a": []})


def test_local_sweep_equals_the_cli(examples, tmp_path):
    path = examples / "clamped_fin.toml"
    rows = sweep(path, {"flight.altitude_m": [4000.0, 8000.0]}, velocity_min=400.0)
    text = path.read_text()
    for row in rows:
        edited = tmp_path / f"h{row['flight.altitude_m']:.0f}.toml"
        edited.write_text(text.replace("altitude_m = 8000.0",
                                       f"altitude_m = {row['flight.altitude_m']}"))
        cli = cli_json("flutter", edited, "--velocity-min", 400)
        assert row["flutter"]["flutter"] == cli["flutter"]
        first = cli["flutter"][0]["velocity_m_s"] if cli["flutter"] else None
        assert row["velocity_m_s"] == first
    assert any(row["velocity_m_s"] for row in rows)


def test_local_cluster_equals_serial(examples):
    distributed = pytest.importorskip("distributed")
    path = examples / "clamped_fin.toml"
    t0 = time.perf_counter()
    serial = sweep(path, VARY, velocity_min=400.0)
    t_serial = time.perf_counter() - t0
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        t0 = time.perf_counter()
        parallel = sweep(path, VARY, client=client, velocity_min=400.0)
        t_parallel = time.perf_counter() - t0
    assert parallel == serial
    assert len(serial) == 8
    print(f"sweep of {len(serial)} points: serial {t_serial:.2f} s, 2 workers {t_parallel:.2f} s")


def test_a_bad_model_is_refused_before_any_task(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("name = 1\n")
    with pytest.raises(pneuflutter.ModelError):
        sweep(bad, {"flight.altitude_m": [0.0]})


def test_boundary_sweep_is_an_envelope_equal_to_the_cli(examples, tmp_path):
    distributed = pytest.importorskip("distributed")
    path = examples / "clamped_fin.toml"
    vary = {"flight.altitude_m": [8000.0, 9000.0]}
    options = dict(dc=[20, 40], criterion="floquet", velocity_start=500.0)
    serial = sweep(path, vary, job="boundary", **options)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        parallel = sweep(path, vary, job="boundary", client=client, **options)
    assert parallel == serial
    assert [(r["flight.altitude_m"], r["dc_percent"]) for r in serial] == [
        (8000.0, 20), (8000.0, 40), (9000.0, 20), (9000.0, 40)]
    text = path.read_text()
    for h in vary["flight.altitude_m"]:
        edited = tmp_path / f"h{h:.0f}.toml"
        edited.write_text(text.replace("altitude_m = 8000.0", f"altitude_m = {h}"))
        cli = cli_json("boundary", edited, "--dc", "20,40", "--criterion", "floquet",
                       "--velocity-start", 500)["boundary"]
        ours = [{k: v for k, v in r.items() if k != "flight.altitude_m"}
                for r in serial if r["flight.altitude_m"] == h]
        assert ours == cli
    # Thinner air, higher boundary (the envelope of docs/boundaries.md rises with altitude).
    u = {(r["flight.altitude_m"], r["dc_percent"]): r["flutter_velocity_m_s"] for r in serial}
    assert u[(9000.0, 20)] > u[(8000.0, 20)] and u[(9000.0, 40)] > u[(8000.0, 40)]
    with pytest.raises(ValueError, match="allowed are"):
        sweep(path, vary, job="nope")
