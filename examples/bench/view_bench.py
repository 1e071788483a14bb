"""Times gsa's viewer on a synthetic run: GRAINS grains over FRAMES snapshots, written in the
layout gsa's snapshots use (a charge sloshing in a 40 mm container), then `gsa view` on it and
the page in headless chromium (its #bench mode draws every frame once and reports the times).
Synthetic data, so only the viewer is timed; SI units.

Usage: python3 examples/bench/view_bench.py [GRAINS [FRAMES [GSA]]]   (defaults 20000, 300,
target/release/gsa; needs numpy and Debian's chromium)
"""
import json, os, re, subprocess, sys, tempfile, time
from pathlib import Path
import numpy as np

n = int(sys.argv[1]) if len(sys.argv) > 1 else 20000
frames = int(sys.argv[2]) if len(sys.argv) > 2 else 300
gsa = sys.argv[3] if len(sys.argv) > 3 else os.path.join(os.environ.get("CARGO_TARGET_DIR", "target"), "release", "gsa")
run = Path(tempfile.mkdtemp(prefix="gsa-view-bench-"))
(run / "snapshots").mkdir()
rng = np.random.default_rng(1)
big_r, length = 0.040, 0.020
r = rng.uniform(0.35e-3, 0.5e-3, n)
rho = big_r * np.sqrt(rng.uniform(0, 1, n)) * 0.95
phi = rng.uniform(np.pi * 1.1, np.pi * 1.9, n)
z = rng.uniform(0, length, n)


def arr(name, comps, values, ty="Float64"):
    text = " ".join(f"{v:.6g}" for v in np.ravel(values))
    return f'<DataArray type="{ty}" Name="{name}" NumberOfComponents="{comps}" format="ascii">{text}</DataArray>'


def grid(points, fields, cells, ctype):
    conn = " ".join(str(i) for c in cells for i in c)
    offs = " ".join(str(2 * (k + 1) if ctype == 3 else k + 1) for k in range(len(cells)))
    body = "".join(fields)
    return ('<?xml version="1.0"?><VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian"><UnstructuredGrid>'
            f'<Piece NumberOfPoints="{len(points)}" NumberOfCells="{len(cells)}"><PointData>{body}</PointData>'
            f'<Points>{arr("Points", 3, points)}</Points><Cells>'
            f'<DataArray type="Int64" Name="connectivity" NumberOfComponents="1" format="ascii">{conn}</DataArray>'
            f'<DataArray type="Int64" Name="offsets" NumberOfComponents="1" format="ascii">{offs}</DataArray>'
            f'<DataArray type="UInt8" Name="types" NumberOfComponents="1" format="ascii">{" ".join([str(ctype)] * len(cells))}</DataArray>'
            '</Cells></Piece></UnstructuredGrid></VTKFile>')


t0 = time.time()
sets = []
for k in range(frames):
    t = 0.02 * k
    cx = 0.05 * np.sin(2 * np.pi * 0.6 * t)
    tilt = 0.4 * np.sin(2 * np.pi * 0.6 * t - 1.0)
    pos = np.stack([cx + rho * np.cos(phi + tilt), rho * np.sin(phi + tilt), z], axis=1)
    speed = np.abs(0.1 * np.cos(2 * np.pi * 0.6 * t)) * rho / big_r
    diss = 1e-6 * rng.lognormal(0, 2, n) * (1 + speed)
    fields = [arr("radius_m", 1, r), arr("velocity_m_s", 3, np.zeros((n, 3))), arr("spin_rad_s", 3, np.zeros((n, 3))),
              arr("speed_m_s", 1, speed), arr("contacts", 1, rng.integers(0, 8, n), "Int32"),
              arr("dissipation_normal_w", 1, diss * 0.3), arr("dissipation_tangential_w", 1, diss * 0.5),
              arr("dissipation_rolling_w", 1, diss * 0.2), arr("dissipation_w", 1, diss)]
    gf, wf = f"snapshots/grains_{k:05}.vtu", f"snapshots/walls_{k:05}.vtu"
    (run / gf).write_text(grid(pos, fields, [(i,) for i in range(n)], 1))
    ring = [(cx + big_r * np.cos(a), big_r * np.sin(a), zz) for zz in (0, length) for a in np.linspace(0, 2 * np.pi, 73)]
    path = [(x, 0.7 - np.sqrt(0.7**2 - x * x) - 0.0, 0) for x in np.linspace(-0.25, 0.25, 101)]
    pts = np.array(ring + path)
    segs = [(a, a + 1) for s0, s1 in ((0, 73), (73, 146), (146, 247)) for a in range(s0, s1 - 1)]
    (run / wf).write_text(grid(pts, [], segs, 3))
    sets.append((t, gf, wf))
coll = "".join(f'<DataSet timestep="{t}" group="" part="0" file="{g}"/><DataSet timestep="{t}" group="" part="1" file="{w}"/>' for t, g, w in sets)
(run / "snapshots.pvd").write_text(f'<?xml version="1.0"?><VTKFile type="Collection" version="0.1" byte_order="LittleEndian"><Collection>{coll}</Collection></VTKFile>')
vtu_mb = sum(f.stat().st_size for f in (run / "snapshots").iterdir()) / 1e6
print(f"synthetic run: {n} grains x {frames} frames, {vtu_mb:.0f} MB of VTU in {time.time() - t0:.0f} s: {run}")

t0 = time.time()
out = subprocess.run([gsa, "view", str(run), "--json"], check=True, capture_output=True, text=True).stdout
s = json.loads(out)
print(f"gsa view: {time.time() - t0:.1f} s, page {s['bytes'] / 1e6:.1f} MB")

t0 = time.time()
dom = subprocess.run(["chromium", "--headless", "--no-sandbox", "--disable-gpu", "--virtual-time-budget=600000",
                      "--dump-dom", f"file://{run / 'view.html'}#bench"], capture_output=True, text=True).stdout
wall = time.time() - t0
st = json.loads(re.search(r'<pre id="status">([^<]*)', dom).group(1).replace("&quot;", '"'))
b = st["bench"]
print(f"chromium: {wall:.1f} s to load, draw every frame and exit; status at {st['load_ms']} ms after navigation")
print(f"per frame, first pass (decode + draw): mean {b['first_pass_mean_ms']:.1f} ms, max {b['first_pass_max_ms']:.1f} ms; "
      f"again from the cache: {b['cached_mean_ms']:.1f} ms; grains drawn {st['grains_drawn']}; errors {st['errors']}")
