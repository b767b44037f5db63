"""Python side of the LCM interoperability tests, using PyPI's lcm and the
bindings lcm-gen -p generates (put their directory on PYTHONPATH).

  bus_peer.py listen URL CHANNEL MODULE.TYPE COUNT
      prints "ready", then one JSON line per decoded message (COUNT of them).
  bus_peer.py publish URL CHANNEL MODULE.TYPE JSON PERIOD_S REPEATS
      builds the message from JSON and publishes it REPEATS times.
"""
import importlib
import json
import select
import sys
import time

import lcm


def load_type(dotted):
    module, name = dotted.rsplit(".", 1)
    return getattr(importlib.import_module(module + "." + name), name)


def to_plain(v):
    if hasattr(v, "__slots__"):
        return {k: to_plain(getattr(v, k)) for k in v.__slots__}
    if isinstance(v, (list, tuple)):
        return [to_plain(x) for x in v]
    if isinstance(v, bytes):
        return list(v)
    return v


def fill(msg, values):
    for k, v in values.items():
        if k not in msg.__slots__:
            raise SystemExit(f"bus_peer: {type(msg).__name__} has no field {k!r}")
        cur = getattr(msg, k)
        if isinstance(v, dict):
            fill(cur, v)
        else:
            setattr(msg, k, v)
    return msg


def main():
    mode, url, channel, dotted = sys.argv[1:5]
    cls = load_type(dotted)
    bus = lcm.LCM(url)
    if mode == "listen":
        count = int(sys.argv[5])
        got = []

        def on_message(ch, data):
            m = cls.decode(data)  # raises on a wrong fingerprint
            got.append({"channel": ch, "fingerprint": data[:8].hex(), "message": to_plain(m)})

        bus.subscribe(channel, on_message)
        print("ready", flush=True)
        deadline = time.time() + 20
        while len(got) < count and time.time() < deadline:
            r, _, _ = select.select([bus.fileno()], [], [], 0.1)
            if r:
                bus.handle()
        for g in got:
            print(json.dumps(g), flush=True)
        sys.exit(0 if len(got) >= count else 3)
    elif mode == "publish":
        values = json.loads(sys.argv[5])
        period, repeats = float(sys.argv[6]), int(sys.argv[7])
        data = fill(cls(), values).encode()
        print("fingerprint " + data[:8].hex(), flush=True)
        for _ in range(repeats):
            bus.publish(channel, data)
            time.sleep(period)
    else:
        raise SystemExit(f"bus_peer: unknown mode {mode!r}")


if __name__ == "__main__":
    main()
