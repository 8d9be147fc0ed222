# %% [markdown]
# # The clamped fin from Python: Fig 5 and a flutter envelope on a Dask cluster
#
# A notebook in the percent format (open it in Jupyter with jupytext, or run it as a script:
# `python python/examples/fig5_envelope.py [OUT_DIR]`). It loads the shipped clamped fin,
# draws the paper's Fig 5 — the nonlinear flutter velocity against the duty cycle, without and
# with O-ring friction, by the paper's criterion — with matplotlib, and runs a small flight
# envelope (altitude × DC, Floquet criterion) as tasks on a local Dask cluster of two workers.
# The same `sweep` call runs on Slurm, PBS or Kubernetes with that cluster's `Client`
# (docs/architecture.md, "The Python package").

# %%
import sys
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import pneuflutter  # noqa: E402
from pneuflutter.sweep import sweep  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
MODEL = ROOT / "examples" / "clamped_fin.toml"
OUT = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("fig5_envelope")
OUT.mkdir(parents=True, exist_ok=True)

# %% [markdown]
# ## Fig 5: flutter velocity vs duty cycle, both friction cases
# Twenty duty cycles × two friction cases, in parallel inside the library (the GIL released).

# %%
fin = pneuflutter.Model.load(MODEL)
t0 = time.perf_counter()
fig5 = fin.boundary(criterion="paper", friction="both")
print(f"Fig 5: {len(fig5.rows)} boundaries in {time.perf_counter() - t0:.1f} s")
assert not fig5.unresolved, fig5.unresolved

fig, ax = plt.subplots(figsize=(6, 4))
for friction, label in [(False, "no friction"), (True, "O-ring friction (Eq 16)")]:
    dc, u = zip(*fig5.curve(friction=friction))
    ax.plot(dc, u, "o-", label=label)
ax.set_xlabel("duty cycle (%)")
ax.set_ylabel("flutter velocity (m/s)")
ax.set_title(f"{fin.name}: nonlinear flutter boundary (paper criterion)")
ax.grid(True, alpha=0.3)
ax.legend()
fig.tight_layout()
fig.savefig(OUT / "fig5.png", dpi=120)

# The paper's statements about Fig 5, checked on what was drawn.
no_friction = dict(fig5.curve(friction=False))
friction = dict(fig5.curve(friction=True))
lowest = min(no_friction, key=no_friction.get)
print(f"lowest boundary without friction: {no_friction[lowest]:.1f} m/s at DC {lowest:.0f} %")
print("friction / no friction:", ", ".join(
    f"{d:.0f} %: {friction[d] / no_friction[d]:.2f}" for d in sorted(friction)))

# %% [markdown]
# ## A flutter envelope on a local Dask cluster
# Each altitude is one task: the worker edits the model's `flight.altitude_m`, validates it and
# computes the Floquet boundary at DC 20 and 40 %. The local cluster's two workers are threads
# here (the library releases the GIL, so they run in parallel, and a script needs no
# `if __name__ == "__main__"` guard); a Slurm, PBS or Kubernetes cluster's workers are
# processes on other machines, and the same `sweep` call sends them the model's text.

# %%
import distributed  # noqa: E402

vary = {"flight.altitude_m": [8000.0, 9000.0, 10000.0]}
with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                              dashboard_address=None) as cluster, \
        distributed.Client(cluster) as client:
    t0 = time.perf_counter()
    envelope = sweep(MODEL, vary, job="boundary", client=client, dc=[20, 40],
                     criterion="floquet", velocity_start=500.0)
    print(f"envelope: {len(envelope)} boundaries on 2 workers in "
          f"{time.perf_counter() - t0:.1f} s")

fig, ax = plt.subplots(figsize=(6, 4))
for dc in (20, 40):
    pts = [(r["flutter_velocity_m_s"], r["flight.altitude_m"]) for r in envelope
           if r["dc_percent"] == dc and r["flutter_velocity_m_s"] is not None]
    u, h = zip(*pts)
    ax.plot(u, h, "o-", label=f"DC {dc} %")
ax.set_xlabel("flutter velocity (m/s)")
ax.set_ylabel("altitude (m)")
ax.set_title(f"{fin.name}: flutter keep-out boundary (Floquet)")
ax.grid(True, alpha=0.3)
ax.legend()
fig.tight_layout()
fig.savefig(OUT / "envelope.png", dpi=120)
print(f"wrote {OUT / 'fig5.png'} and {OUT / 'envelope.png'}")
