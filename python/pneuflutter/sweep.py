"""Sweeps of a model over its numeric keys, run locally or on a Dask cluster.

Every point of the sweep (one value per varied key, the Cartesian product of the lists, in
order) is one task: the worker sets the keys on the model file's text, validates it and runs
the job. With a ``dask.distributed`` client the tasks are mapped to its workers and gathered;
without one they run here, one after the other. The rows are the same either way (each task
is the same deterministic computation), in the order of the points.

The same code runs on a Slurm or PBS cluster (``dask_jobqueue.SLURMCluster`` /
``PBSCluster``) or on Kubernetes (``dask_kubernetes``): create the cluster, pass
``Client(cluster)`` as ``client``; the model file must be readable where the workers run only
through its text, which the tasks carry (a ``.qtab`` or ``.op4`` it names must be reachable at
the same path).
"""

import itertools
from pathlib import Path

from . import Model

__all__ = ["sweep", "points"]


def points(vary):
    """The sweep's points: dicts of key → value, the Cartesian product of ``vary``'s lists in
    the order given."""
    keys = list(vary)
    for k in keys:
        if not list(vary[k]):
            raise ValueError(f"vary[{k!r}]: allowed is a non-empty list of numbers")
    return [dict(zip(keys, combo)) for combo in itertools.product(*(list(vary[k]) for k in keys))]


def _flutter_task(text, path, values, options):
    m = Model.from_toml(text, path).with_values(values)
    r = m.flutter(**options)
    row = dict(values)
    p = r.points[0] if r.points else None
    row.update({
        "method": r.method,
        "velocity_m_s": p["velocity_m_s"] if p else None,
        "frequency_hz": p["frequency_hz"] if p else None,
        "mode": p.get("mode") if p else None,
        "flutter": r.to_dict(),
    })
    return row


def _boundary_task(text, path, values, options):
    m = Model.from_toml(text, path).with_values(values)
    r = m.boundary(**options)
    rows = []
    for b in r.rows:
        row = dict(values)
        row.update(b)
        rows.append(row)
    return rows


_JOBS = {"flutter": _flutter_task, "boundary": _boundary_task}


def _run(args):
    job, *rest = args
    return _JOBS[job](*rest)


def sweep(model, vary, job="flutter", client=None, **options):
    """Run ``job`` at every point of ``vary`` and return the rows (dicts) in the points' order.

    ``model``: a model file path. ``vary``: ``{"flight.altitude_m": [0, 4000, 8000], ...}``.
    ``job``:

    - ``"flutter"`` (options as :meth:`pneuflutter.Model.flutter`): one row per point with the
      point's values, ``velocity_m_s``, ``frequency_hz`` and ``mode`` of the first crossing
      (None if none) and the full ``flutter`` object;
    - ``"boundary"`` (options as :meth:`pneuflutter.Model.boundary`: ``dc``, ``criterion``,
      ``friction``, ...): one row per point and duty cycle (and friction case), the point's
      values followed by the ``boundary.csv`` row — an envelope when ``vary`` holds
      ``flight.altitude_m``.

    ``client``: a ``dask.distributed.Client``, or None to run locally.
    """
    if job not in _JOBS:
        raise ValueError(f"job {job!r}: allowed are \"flutter\" and \"boundary\"")
    path = Path(model)
    text = path.read_text()
    Model.from_toml(text, str(path))  # refuse a bad model here, before any task is sent
    pts = points(vary)
    args = [(job, text, str(path), p, options) for p in pts]
    if client is None:
        out = [_run(a) for a in args]
    else:
        out = client.gather(client.map(_run, args, pure=False))
    if job == "boundary":
        return [row for rows in out for row in rows]
    return out
