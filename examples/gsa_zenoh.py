"""A small Python client of `gsa bridge` (pip install eclipse-zenoh). SI units.

    gsa bridge --config examples/bridge/bridge.toml --listen tcp/127.0.0.1:7447 &
    python examples/gsa_zenoh.py --connect tcp/127.0.0.1:7447 --id roof

Payloads use the layout of zenoh's own serialisation (little-endian numbers, a list or string
is a LEB128 count then the items), byte layouts in the README: step request (u64 seq, f64 t,
f64 dt, f64 a_x, f64 a_y) in 40 bytes for a level floor, or the same then (f64 theta,
f64 theta_dot, f64 theta_ddot) in 64 bytes for a floor that tilts; reply (u64 seq, f64 t_end, list<f64> outputs); errors are reply
errors carrying a string. Replies are parsed by hand with every count checked against the
bytes present and a cap, so a hostile bridge cannot make this client allocate what it claims.
"""
import argparse
import json
import struct

import zenoh

MAX_OUTPUTS = 4096
MAX_TEXT_BYTES = 1 << 20
MAX_STATE_BYTES = 64 << 20


class BridgeError(RuntimeError):
    """A refused request, a malformed reply, or no reply within the timeout."""


class _Reader:
    """Reads one payload front to back; every length is checked before it is used."""

    def __init__(self, b, what):
        self.b, self.at, self.what = bytes(b), 0, what

    def _take(self, n, field):
        if n > len(self.b) - self.at:
            raise BridgeError(f'malformed {self.what}: {field} needs {n} bytes at {self.at}, '
                              f'{len(self.b) - self.at} left')
        s = self.b[self.at:self.at + n]
        self.at += n
        return s

    def u64(self, field):
        return struct.unpack('<Q', self._take(8, field))[0]

    def f64(self, field):
        return struct.unpack('<d', self._take(8, field))[0]

    def count(self, field, item, cap):
        n = 0
        for k in range(10):
            byte = self._take(1, field)[0]
            n |= (byte & 0x7f) << (7 * k)
            if byte & 0x80 == 0:
                if n > cap or n > (len(self.b) - self.at) // item:
                    raise BridgeError(f'malformed {self.what}: {field} claims {n} items')
                return n
        raise BridgeError(f'malformed {self.what}: {field}: LEB128 count too long')

    def f64s(self, field, cap):
        n = self.count(field, 8, cap)
        return list(struct.unpack(f'<{n}d', self._take(8 * n, field)))

    def blob(self, field, cap):
        return self._take(self.count(field, 1, cap), field)

    def text(self, field, cap=MAX_TEXT_BYTES):
        return self.blob(field, cap).decode('utf-8')

    def end(self):
        if self.at != len(self.b):
            raise BridgeError(f'malformed {self.what}: {len(self.b) - self.at} trailing bytes')


def _leb128(n):
    out = bytearray()
    while True:
        byte, n = n & 0x7f, n >> 7
        out.append(byte | (0x80 if n else 0))
        if not n:
            return bytes(out)


class GsaClient:
    """One absorber instance, <prefix>/<id>, served by `gsa bridge`."""

    def __init__(self, session, instance='absorber', prefix='gsa', timeout=10.0):
        self.session, self.key, self.timeout = session, f'{prefix}/{instance}', timeout
        self.outputs = [o['name'] for o in self.info()['outputs']]

    def _query(self, what, payload=None):
        key = f'{self.key}/{what}'
        for reply in self.session.get(key, payload=payload, timeout=self.timeout):
            if reply.ok is not None:
                return reply.ok.payload.to_bytes()
            r = _Reader(reply.err.payload.to_bytes(), 'error reply')
            raise BridgeError(f'{key}: refused: {r.text("message")}')
        raise BridgeError(f'{key}: no reply within {self.timeout} s: is the bridge running, '
                          'reachable and allowing this client?')

    def _one(self, what, payload, read, label):
        r = _Reader(self._query(what, payload), label)
        value = read(r)
        r.end()
        return value

    def info(self):
        return json.loads(self._one('info', None, lambda r: r.text('info'), 'info reply'))

    def step(self, seq, t, dt, a_x, a_y=0.0, theta=0.0, theta_dot=0.0, theta_ddot=0.0):
        """One lockstep step: returns (seq, t_end, {output name: value}). Accelerations in
        m/s^2; the floor's tilt theta (rad), its rate (rad/s) and angular acceleration (rad/s^2,
        held over the step) at the step start; a level floor sends the 40-byte request."""
        req = struct.pack('<Qdddd', seq, t, dt, a_x, a_y)
        if theta != 0.0 or theta_dot != 0.0 or theta_ddot != 0.0:
            req += struct.pack('<ddd', theta, theta_dot, theta_ddot)
        s, t_end, out = self._one('step', req, lambda r: (r.u64('seq'), r.f64('t_end'),
                                                          r.f64s('outputs', MAX_OUTPUTS)),
                                  'step reply')
        return s, t_end, dict(zip(self.outputs, out))

    def reset(self):
        return self._one('reset', None, lambda r: r.u64('next_seq'), 'reset reply')

    def save(self):
        """(next seq, state bytes)."""
        return self._one('state', None, lambda r: (r.u64('next_seq'),
                                                   r.blob('state', MAX_STATE_BYTES)), 'state reply')

    def restore(self, next_seq, state):
        payload = struct.pack('<Q', next_seq) + _leb128(len(state)) + bytes(state)
        return self._one('state', payload, lambda r: r.u64('next_seq'), 'restore reply')


def session(connect=None, config=None):
    """A zenoh session: from a JSON5 file, or peer mode connecting to `connect` endpoints only
    (no multicast or gossip scouting, listening on loopback)."""
    conf = zenoh.Config.from_file(config) if config else zenoh.Config()
    if not config:
        conf.insert_json5('scouting/multicast/enabled', 'false')
        conf.insert_json5('scouting/gossip/enabled', 'false')
        conf.insert_json5('listen/endpoints', json.dumps(['tcp/127.0.0.1:0']))
    if connect:
        conf.insert_json5('connect/endpoints', json.dumps(connect))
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
