"""The Python client against a hostile bridge: a zenoh queryable at ENDPOINT that answers the
client's requests with crafted payloads. Every one must raise BridgeError, none may allocate what
it claims. Prints one line per case. usage: hostile_bridge.py ENDPOINT"""
import os
import struct
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), '..', '..', 'examples'))
import gsa_zenoh as gz  # noqa: E402
import zenoh  # noqa: E402

ENDPOINT = sys.argv[1]
seq1 = struct.pack('<Q', 1)
huge = bytes([0xff] * 8 + [0x7f])  # a LEB128 count near 2^63
replies = {
    'info': gz._leb128(15) + b'{"outputs": []}',
    'state': seq1 + huge,  # 17 bytes
    'step': seq1 + struct.pack('<d', 0.0) + huge,
    'reset': seq1 + b'\0',  # a trailing byte
}


def answer(q):
    what = str(q.key_expr).rsplit('/', 1)[-1]
    q.reply(str(q.key_expr), replies[what])


conf = zenoh.Config()
conf.insert_json5('scouting/multicast/enabled', 'false')
conf.insert_json5('scouting/gossip/enabled', 'false')
conf.insert_json5('listen/endpoints', f'["{ENDPOINT}"]')
with zenoh.open(conf) as evil:
    qs = [evil.declare_queryable(f'evil/roof/{w}', answer) for w in replies]
    time.sleep(0.3)
    with gz.session([ENDPOINT]) as s:
        time.sleep(0.3)
        c = gz.GsaClient(s, 'roof', prefix='evil', timeout=5.0)
        for name, call in [('state', c.save), ('step', lambda: c.step(1, 0.0, 1e-3, 0.0)),
                           ('reset', c.reset)]:
            try:
                call()
                print(f'{name}: ACCEPTED')
            except gz.BridgeError as e:
                print(f'{name}: refused: {e}')
