"""pneuflutter from Python: the library's analyses on a model file, results as the command
line's ``--json`` objects.

    >>> import pneuflutter
    >>> m = pneuflutter.Model.load("examples/clamped_fin.toml")
    >>> r = m.flutter()                    # the method chosen for the model's kind
    >>> r.velocity_m_s, r.frequency_hz     # the first flutter point (None if none)
    >>> r.to_dict()                        # exactly `pneuflutter flutter MODEL --json`

Model errors raise :class:`ModelError` (a ``ValueError``) with the command line's message.
Sweeps over model keys run locally or on a Dask cluster: :func:`pneuflutter.sweep.sweep`.
"""

import json as _json

from . import _core
from ._core import ModelError, __version__

__all__ = ["Model", "FlutterResult", "ModesResult", "SimulationResult", "BoundaryResult",
           "EquivalentResult", "ModelError", "__version__"]


class FlutterResult:
    """Linear flutter of a model: the ``flutter --json`` object with typed shortcuts."""

    def __init__(self, text):
        self._dict = _json.loads(text)

    def to_dict(self):
        """The command line's ``--json`` object (a fresh copy; ``json.dumps`` works on it)."""
        return _json.loads(_json.dumps(self._dict))

    @property
    def method(self):
        return self._dict["method"]

    @property
    def model(self):
        return self._dict["model"]

    @property
    def points(self):
        """Every destabilizing crossing, lowest velocity first (dicts, SI, units in the keys)."""
        return [dict(p) for p in self._dict["flutter"]]

    @property
    def velocity_m_s(self):
        """The lowest flutter (or divergence) velocity, m/s; None if the sweep has none."""
        p = self._dict["flutter"]
        return p[0]["velocity_m_s"] if p else None

    @property
    def frequency_hz(self):
        """The frequency at the lowest crossing, Hz; None if the sweep has none."""
        p = self._dict["flutter"]
        return p[0]["frequency_hz"] if p else None

    @property
    def mode(self):
        """The branch that goes unstable first (its mode name); None if none."""
        p = self._dict["flutter"]
        return p[0].get("mode") if p else None

    def __repr__(self):
        if self.velocity_m_s is None:
            return f"FlutterResult({self.model!r}, {self.method}: no flutter in the sweep)"
        return (
            f"FlutterResult({self.model!r}, {self.method}: {self.velocity_m_s!r} m/s, "
            f"{self.frequency_hz!r} Hz, {self.mode})"
        )

    __str__ = __repr__


class ModesResult:
    """The normal modes of a model: the ``modes --json`` object with typed shortcuts."""

    def __init__(self, text):
        self._dict = _json.loads(text)

    def to_dict(self):
        """The command line's ``--json`` object (a fresh copy)."""
        return _json.loads(_json.dumps(self._dict))

    @property
    def frequencies_hz(self):
        return [m["frequency_hz"] for m in self._dict["modes"]]

    @property
    def descriptions(self):
        return [m["description"] for m in self._dict["modes"]]

    @property
    def rigid(self):
        return [m["kind"] == "rigid" for m in self._dict["modes"]]

    def __len__(self):
        return len(self._dict["modes"])

    def __repr__(self):
        f = ", ".join(f"{x:.2f}" for x in self.frequencies_hz)
        return f"ModesResult({self._dict['model']!r}: {len(self)} modes, [{f}] Hz)"

    __str__ = __repr__


class SimulationResult:
    """A coupled time simulation: the ``simulate --json`` summary and the history as NumPy
    arrays (``history["time_s"]``, ``["fin_pitch_deg"]``, ``["pressure_1_pa"]``, ...,
    ``["modal"]`` modes × samples; a missile adds ``body_heave_m`` and ``body_pitch_deg``)."""

    def __init__(self, text, history):
        self._dict = _json.loads(text)
        self.history = history

    def to_dict(self):
        """The command line's ``--json`` summary (a fresh copy)."""
        return _json.loads(_json.dumps(self._dict))

    @property
    def response(self):
        """The response class: converging, beating, diverging, or a documented stop."""
        return self._dict["response"]

    @property
    def pitch_peak_to_peak_deg(self):
        return self._dict["pitch_peak_to_peak_deg"]

    def __repr__(self):
        return (f"SimulationResult({self._dict['velocity_m_s']} m/s, {self.response}, "
                f"{len(self.history['time_s'])} samples)")

    __str__ = __repr__


class BoundaryResult:
    """The nonlinear flutter boundary over duty cycles: the ``boundary --json`` object with
    typed shortcuts (``wall_time_s`` is this run's)."""

    def __init__(self, text):
        self._dict = _json.loads(text)

    def to_dict(self):
        """The command line's ``--json`` object (a fresh copy)."""
        return _json.loads(_json.dumps(self._dict))

    @property
    def criterion(self):
        return self._dict["criterion"]

    @property
    def rows(self):
        """One dict per (friction case, duty cycle), as ``boundary.csv``."""
        return [dict(r) for r in self._dict["boundary"]]

    def curve(self, friction=False):
        """``(dc_percent, flutter_velocity_m_s)`` of one friction case, the rows with a
        boundary only (Fig 5's points)."""
        return [(r["dc_percent"], r["flutter_velocity_m_s"]) for r in self._dict["boundary"]
                if r["friction"] == friction and r["flutter_velocity_m_s"] is not None]

    @property
    def unresolved(self):
        """Rows without an answer: a failed search, or unstable from the first velocity."""
        return [dict(r) for r in self._dict["boundary"]
                if r["error"] is not None or r["at_sweep_start"]]

    def __repr__(self):
        return (f"BoundaryResult({self._dict['model']!r}, {self.criterion}: "
                f"{len(self._dict['boundary'])} rows)")

    __str__ = __repr__


class EquivalentResult:
    """The equivalent linear system of Eq 17: the ``equivalent --json`` object."""

    def __init__(self, text):
        self._dict = _json.loads(text)

    def to_dict(self):
        """The command line's ``--json`` object (a fresh copy)."""
        return _json.loads(_json.dumps(self._dict))

    def springs(self, spring="max"):
        """``(dc_percent, stiffness_nm_per_rad, flutter_velocity_m_s)`` of one spring (max,
        mean or min P/V)."""
        return [(p["dc_percent"], p["stiffness_nm_per_rad"], p["flutter_velocity_m_s"])
                for p in self._dict["boundary"] if p["spring"] == spring]

    @property
    def nonlinear(self):
        """The nonlinear boundary rows (``with_nonlinear=True``), else None."""
        n = self._dict["nonlinear"]
        return None if n is None else [dict(r) for r in n]

    def __repr__(self):
        return (f"EquivalentResult({self._dict['model']!r}: "
                f"{len(self._dict['boundary'])} springs)")

    __str__ = __repr__


class Model:
    """A validated pneuflutter model (a TOML model file)."""

    def __init__(self, core):
        self._core = core

    @classmethod
    def load(cls, path):
        """Load and validate a model file."""
        return cls(_core.Model.load(str(path)))

    @classmethod
    def from_toml(cls, text, path="model.toml"):
        """Parse and validate TOML text; ``path`` names it and anchors relative file paths."""
        return cls(_core.Model.from_toml(text, str(path)))

    def with_values(self, values):
        """A copy with numeric keys set, e.g. ``{"flight.altitude_m": 5000.0}``, validated."""
        return Model(self._core.with_values([(k, float(v)) for k, v in dict(values).items()]))

    @property
    def name(self):
        return self._core.name

    @property
    def file(self):
        return self._core.file

    def modes(self, pitch_stiffness=None):
        """The normal modes (as ``pneuflutter modes``)."""
        return ModesResult(self._core.modes_json(pitch_stiffness))

    def simulate(self, velocity, dc=None, duration=None, dt=None, friction=False,
                 schedule_1=None, schedule_2=None, disturbance_deg=None):
        """The coupled nonlinear time response (as ``pneuflutter simulate``): a DC step at
        t = 0 (DC in percent, default the model's; negative drives cylinder 2), or duty-cycle
        schedules of cylinder 1 (nose-up) and 2 (nose-down) as ``[(time_s, dc_percent), ...]``
        points, piecewise linear, sampled at each PWM cycle start (a cylinder without one
        vents); ``disturbance_deg`` pitches the fin at its hinge at t = 0 (default at rest).
        The GIL is released while it runs."""
        pts = lambda s: None if s is None else [(float(t), float(d)) for t, d in s]  # noqa: E731
        text, history = self._core.simulate_json(velocity, dc, duration, dt, friction,
                                                 pts(schedule_1), pts(schedule_2),
                                                 disturbance_deg)
        return SimulationResult(text, history)

    def flutter(self, method="root-locus", pitch_stiffness=None, velocity_min=None,
                velocity_max=None, velocity_points=None):
        """Linear flutter (root locus, p-k or k, as ``pneuflutter flutter``); the GIL is
        released while it runs."""
        return FlutterResult(self._core.flutter_json(
            method, pitch_stiffness, velocity_min, velocity_max, velocity_points))

    def boundary(self, dc=None, criterion="paper", friction=False, velocity_start=None,
                 velocity_max=None, steps=None, tolerance=None, duration=None, dt=None,
                 disturbance_deg=None):
        """The nonlinear flutter boundary over duty cycles (as ``pneuflutter boundary``; DC in
        percent, default 5-100; ``criterion`` "paper", "damping" or "floquet"; ``friction``
        False, True or "both"; ``disturbance_deg`` the fin's initial pitch of every run, the
        paper and damping criteria); duty cycles in parallel, the GIL released while it runs."""
        cases = {False: "off", True: "on", "both": "both"}
        if not isinstance(friction, (bool, str)) or friction not in cases:
            raise ModelError(f"friction {friction!r}: allowed are False, True and \"both\"")
        if dc is not None:
            dc = [float(d) for d in ([dc] if isinstance(dc, (int, float)) else dc)]
        if steps is not None:
            steps = tuple(float(s) for s in steps)
        return BoundaryResult(self._core.boundary_json(
            dc, criterion, cases[friction], velocity_start, velocity_max, steps, tolerance,
            duration, dt, disturbance_deg))

    def equivalent(self, dc=None, velocity=None, with_nonlinear=False, velocity_start=None):
        """The equivalent linear system of Eq 17 (as ``pneuflutter equivalent``; DC in
        percent, default 0-100); the GIL is released while it runs."""
        if dc is not None:
            dc = [float(d) for d in ([dc] if isinstance(dc, (int, float)) else dc)]
        return EquivalentResult(self._core.equivalent_json(
            dc, velocity, with_nonlinear, velocity_start))

    def export(self, out, velocity, format="csv", dt=None, pitch_stiffness=None,
               table_velocities=None):
        """Write the model's matrices at one flight point to the directory ``out`` (as
        ``pneuflutter export``: ``format`` "csv" — CSV and .npy per matrix, index.json,
        modal_model.toml and Q.qtab —, "op4" or "bdf"); returns ``{"format", "out", "files",
        "message"}``, the files relative to ``out``."""
        if table_velocities is not None:
            table_velocities = [float(u) for u in table_velocities]
        return _json.loads(self._core.export_json(
            str(out), float(velocity), format, dt, pitch_stiffness, table_velocities))

    def __repr__(self):
        return f"Model({self.name!r}, {str(self.file)!r})"
