"""A small Python client of `gsa bridge` (pip install eclipse-zenoh). SI units.

    gsa bridge --config examples/bridge/bridge.toml --listen tcp/127.0.0.1:7447 &
    python examples/gsa_zenoh.py --connect tcp/127.0.0.1:7447 --id roof

Payloads use zenoh's own serialisation (zenoh.ext.z_serialize), byte layouts in the README:
step request (u64 seq, f64 t, f64 dt, f64 a_x, f64 a_y); reply (u64 seq, f64 t_end,
list<f64> outputs); errors are reply errors carrying a string.
"""
import argparse
import json

import zenoh
from zenoh.ext import UInt64, z_deserialize, z_serialize


class BridgeError(RuntimeError):
    """A refused request, or no reply within the timeout."""


class GsaClient:
    """One absorber instance, <prefix>/<id>, served by `gsa bridge`."""

    def __init__(self, session, instance='absorber', prefix='gsa', timeout=10.0):
        self.session, self.key, self.timeout = session, f'{prefix}/{instance}', timeout
        self.outputs = [o['name'] for o in self.info()['outputs']]

    def _query(self, what, payload=None):
        key = f'{self.key}/{what}'
        for reply in self.session.get(key, payload=payload, timeout=self.timeout):
            if reply.ok is not None:
                return reply.ok.payload
            raise BridgeError(f'{key}: refused: {z_deserialize(str, reply.err.payload)}')
        raise BridgeError(f'{key}: no reply within {self.timeout} s: is the bridge running, '
                          'reachable and allowing this client?')

    def info(self):
        return json.loads(z_deserialize(str, self._query('info')))

    def step(self, seq, t, dt, a_x, a_y=0.0):
        """One lockstep step: returns (seq, t_end, {output name: value})."""
        p = self._query('step', z_serialize((UInt64(seq), float(t), float(dt), float(a_x), float(a_y))))
        s, t_end, out = z_deserialize(tuple[UInt64, float, list[float]], p)
        return int(s), t_end, dict(zip(self.outputs, out))

    def reset(self):
        return int(z_deserialize(UInt64, self._query('reset')))

    def save(self):
        """(next seq, state bytes)."""
        seq, state = z_deserialize(tuple[UInt64, bytes], self._query('state'))
        return int(seq), state

    def restore(self, next_seq, state):
        return int(z_deserialize(UInt64, self._query('state', z_serialize((UInt64(next_seq), state)))))


def session(connect=None, config=None):
    """A zenoh session: from a JSON5 file, or peer mode connecting to `connect` endpoints."""
    conf = zenoh.Config.from_file(config) if config else zenoh.Config()
    if connect:
        conf.insert_json5('connect/endpoints', json.dumps(connect))
        conf.insert_json5('scouting/multicast/enabled', 'false')
    return zenoh.open(conf)


def main():
    p = argparse.ArgumentParser(description='Drive a gsa bridge instance with a_x = A sin(2 pi f t).')
    p.add_argument('--connect', action='append', help='endpoint, e.g. tcp/127.0.0.1:7447')
    p.add_argument('--config', help='zenoh JSON5 configuration (TLS, user/password)')
    p.add_argument('--id', default='absorber')
    p.add_argument('--prefix', default='gsa')
    p.add_argument('--steps', type=int, default=1000)
    p.add_argument('--dt', type=float, default=1e-3)
    a = p.parse_args()
    import math
    with session(a.connect, a.config) as s:
        c = GsaClient(s, a.id, a.prefix)
        info = c.info()
        seq, t = info['next_seq'], info['time_s']
        for _ in range(a.steps):
            _, t, out = c.step(seq, t, a.dt, 0.5 * math.sin(2 * math.pi * 1.0 * t))
            seq += 1
        print(f'{a.steps} steps to t = {t:.3f} s: F_x = {out["F_x"]:.6e} N, F_y = {out["F_y"]:.6e} N, '
              f'dissipated {out["dissipated_energy"]:.3e} J')


if __name__ == '__main__':
    main()
