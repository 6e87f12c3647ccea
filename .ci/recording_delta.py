"""Largest |difference| per recorded channel field between two recordings of one scenario
(decoded with mcap-ros2-support), messages paired by topic and order. For changes that are
meant to move only low bits: python .ci/recording_delta.py OLD.mcap NEW.mcap"""
import sys, math
from collections import defaultdict
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

def flat(prefix, m, out):
    if isinstance(m, (int, float)) and not isinstance(m, bool):
        out[prefix] = float(m); return
    if isinstance(m, (str, bool)) or m is None: return
    if isinstance(m, list):
        for k, x in enumerate(m): flat(f"{prefix}[{k}]", x, out)
        return
    for f in getattr(m, "__slots__", []):
        flat(f"{prefix}.{f}" if prefix else f, getattr(m, f), out)

def read(path):
    res = defaultdict(list)
    with open(path, "rb") as fh:
        r = make_reader(fh, decoder_factories=[DecoderFactory()])
        for _, ch, msg, dec in r.iter_decoded_messages():
            d = {}; flat("", dec, d); res[ch.topic].append(d)
    return res

a, b = read(sys.argv[1]), read(sys.argv[2])
worst = {}
for topic in sorted(a):
    if len(a[topic]) != len(b.get(topic, [])):
        print(f"{topic}: {len(a[topic])} vs {len(b.get(topic, []))} messages"); continue
    for ma, mb in zip(a[topic], b[topic]):
        for k, va in ma.items():
            if "stamp" in k: continue
            vb = mb.get(k)
            if vb is None or (math.isnan(va) and math.isnan(vb)): continue
            key = (topic, k.split("[")[0] if topic == "/tf" else k)
            worst[key] = max(worst.get(key, 0.0), abs(va - vb))
for (topic, field), d in sorted(worst.items()):
    print(f"{topic:28s} {field:40s} {d:.3e}")
