"""Reads gsa's VTK snapshots back with meshio (an independent reader) and checks them.

Usage: snapshots_check.py RUN_DIR EVERY_S GRAINS D_MIN D_MAX
RUN_DIR holds snapshots.pvd and snapshots/; EVERY_S is the snapshot interval (s), GRAINS the
simulated grain count, D_MIN and D_MAX the grain diameter range (m). Prints one line per check.
"""
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import meshio
import numpy as np

run, every, grains, dmin, dmax = Path(sys.argv[1]), float(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5])
root = ET.parse(run / "snapshots.pvd").getroot()
assert root.get("type") == "Collection", root.get("type")
sets = root.find("Collection").findall("DataSet")
parts = {}
for s in sets:
    parts.setdefault(s.get("part"), []).append((float(s.get("timestep")), s.get("file")))
assert set(parts) == {"0", "1"}, parts.keys()
times = [t for t, _ in parts["0"]]
assert times == [t for t, _ in parts["1"]], "grains and walls at the same times"
assert len(times) >= 3, times
assert np.allclose(times, every * np.arange(len(times)), atol=1e-6), times
print(f"collection: {len(times)} snapshots at {times[0]} .. {times[-1]} s, every {every} s")

fields = {
    "radius_m": 1, "velocity_m_s": 3, "spin_rad_s": 3, "speed_m_s": 1, "contacts": 1,
    "dissipation_normal_w": 1, "dissipation_tangential_w": 1, "dissipation_rolling_w": 1,
    "dissipation_w": 1,
}
def read(path):
    """The mesh at `path`, one-component fields flattened (meshio keeps them as columns)."""
    m = meshio.read(path)
    for name, a in m.point_data.items():
        a = np.asarray(a)
        m.point_data[name] = a.reshape(len(a)) if a.ndim == 2 and a.shape[1] == 1 else a
    return m


first = None
moved = False
for (t, gf), (_, wf) in zip(parts["0"], parts["1"]):
    m = read(run / gf)
    assert m.points.shape == (grains, 3), (gf, m.points.shape)
    assert [c.type for c in m.cells] == ["vertex"] and len(m.cells[0].data) == grains, gf
    for name, k in fields.items():
        a = np.asarray(m.point_data[name])
        assert a.shape[0] == grains and (a.ndim == 1 if k == 1 else a.shape[1] == k), (gf, name, a.shape)
        assert np.all(np.isfinite(a)), (gf, name)
    r = m.point_data["radius_m"]
    assert r.min() >= 0.5 * dmin - 1e-12 and r.max() <= 0.5 * dmax + 1e-12, (r.min(), r.max())
    v = m.point_data["velocity_m_s"]
    assert np.allclose(np.linalg.norm(v, axis=1), m.point_data["speed_m_s"]), gf
    assert m.point_data["contacts"].min() >= 0
    parts_sum = sum(m.point_data[f"dissipation_{k}_w"] for k in ("normal", "tangential", "rolling"))
    assert np.allclose(parts_sum, m.point_data["dissipation_w"], rtol=1e-9, atol=1e-30), gf
    assert m.point_data["dissipation_w"].sum() >= 0.0, (gf, "the charge as a whole dissipates")
    w = meshio.read(run / wf)
    assert len(w.points) > 100 and [c.type for c in w.cells] == ["line"] and len(w.cells[0].data) == len(w.points) - 3, wf
    if first is None:
        first = m.points.copy()
    elif np.abs(m.points - first).max() > 1e-6:
        moved = True
last = read(run / parts["0"][-1][1])
print(f"grains: {grains} points with {len(fields)} fields in every snapshot; radii within [{dmin / 2}, {dmax / 2}] m")
print(f"contacts in the last snapshot: mean {last.point_data['contacts'].mean():.2f} per grain; "
      f"dissipation {last.point_data['dissipation_w'].sum():.3e} W")
assert moved, "the charge moved between the first and a later snapshot"
print("the charge moved between snapshots")

# The cross-section map averages the snapshots' rates over bins: its total is the mean of the
# snapshots' totals, and no rate lies outside the container.
rows = np.loadtxt(run / "dissipation_map.csv", delimiter=",", skiprows=1)
header = open(run / "dissipation_map.csv").readline().strip().split(",")
assert header[:2] == ["x_m", "y_m"] and header[-1] == "dissipation_w", header
assert len(rows) == 24 * 24, len(rows)
totals = [read(run / gf).point_data["dissipation_w"].sum() for _, gf in parts["0"]]
assert np.isclose(rows[:, -1].sum(), np.mean(totals), rtol=1e-6, atol=1e-30), (rows[:, -1].sum(), np.mean(totals))
ri = np.abs(rows[:, 0]).max() + np.abs(rows[0, 0] - rows[1, 0]) / 2
outside = np.hypot(rows[:, 0], rows[:, 1]) > ri * np.sqrt(2)
assert not np.any(rows[outside, -1]), "rates outside the container"
print(f"map: {len(rows)} bins, mean total {rows[:, -1].sum():.3e} W, the snapshots' mean")

# Both maps again from the snapshots alone: each grain's rates binned by its centre relative to
# the container's axis (the mean of the walls file's first ring), in the track frame and turned
# by the container's angle (field data) into the container frame.
def bin_maps(n=24):
    maps = {"track": np.zeros((n * n, 3)), "container": np.zeros((n * n, 3))}
    for (t, gf), (_, wf) in zip(parts["0"], parts["1"]):
        m = read(run / gf)
        assert np.isclose(float(np.ravel(m.field_data["TIME"])[0]), t, atol=1e-9), (gf, m.field_data["TIME"], t)
        big_r = float(np.ravel(m.field_data["inner_radius_m"])[0])
        turn = float(np.ravel(m.field_data["container_angle_rad"])[0])
        centre = meshio.read(run / wf).points[:72].mean(axis=0)
        d = m.points - centre
        rates = np.stack([m.point_data[f"dissipation_{k}_w"] for k in ("normal", "tangential", "rolling")], axis=1)
        c, s = np.cos(turn), np.sin(turn)
        for name, (x, y) in {"track": (d[:, 0], d[:, 1]), "container": (c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1])}.items():
            w = 2 * big_r / n
            i, j = np.floor((x + big_r) / w), np.floor((y + big_r) / w)
            ok = (i >= 0) & (i < n) & (j >= 0) & (j < n)
            np.add.at(maps[name], (j[ok] * n + i[ok]).astype(int), rates[ok])
    return {k: v / len(parts["0"]) for k, v in maps.items()}, turn


maps, turn = bin_maps()
for name, file in {"track": "dissipation_map.csv", "container": "dissipation_map_container.csv"}.items():
    rows = np.loadtxt(run / file, delimiter=",", skiprows=1)
    assert np.allclose(rows[:, 2:5], maps[name], rtol=1e-6, atol=1e-15), (name, np.abs(rows[:, 2:5] - maps[name]).max())
print(f"both maps rebuilt from the snapshots (the container turned {turn:.3f} rad)")
