"""Benchmark: round-trip time of the Python client (examples/gsa_zenoh.py) against a running
`gsa bridge` instance (an empty container, so only the transport is timed). `gsa bridge-bench
--python PYTHON` starts a bridge and runs this. Prints figures; asserts nothing."""
import argparse
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))
import gsa_zenoh as gz  # noqa: E402

p = argparse.ArgumentParser()
p.add_argument('--connect', required=True)
p.add_argument('--id', default='absorber')
p.add_argument('--steps', type=int, default=5000)
a = p.parse_args()
with gz.session([a.connect]) as s:
    c = gz.GsaClient(s, a.id)
    info = c.info()
    seq, t = info['next_seq'], info['time_s']
    rtt = []
    w0 = time.perf_counter()
    for _ in range(a.steps):
        t0 = time.perf_counter()
        _, t, _ = c.step(seq, t, 1e-3, 0.1)
        rtt.append(time.perf_counter() - t0)
        seq += 1
    wall = time.perf_counter() - w0
rtt.sort()
print(f'{"Python client, zenoh":>28}: median {rtt[len(rtt) // 2] * 1e6:8.1f} us, '
      f'p99 {rtt[int(0.99 * (len(rtt) - 1))] * 1e6:8.1f} us, {len(rtt) / wall:9.0f} steps/s over {len(rtt)} steps')
