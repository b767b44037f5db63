"""Python side of the LCM interoperability tests, using PyPI's lcm and the
bindings lcm-gen -p generates (put their directory on PYTHONPATH).

  bus_peer.py listen URL CHANNEL MODULE.TYPE|auto COUNT
      prints "ready", then one JSON line per decoded message (COUNT of them):
      channel, type, fingerprint, the fields, and whether re-encoding gives the
      received bytes. CHANNEL is a regex; "auto" picks the type by fingerprint
      among every lcm-gen type on PYTHONPATH, and COUNT counts distinct types
      (the first message of each).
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


def all_types():
    """fingerprint bytes -> class, for every lcm-gen Python type on PYTHONPATH."""
    import os
    import pkgutil
    found = {}
    for entry in os.environ.get("PYTHONPATH", "").split(os.pathsep):
        if not entry or not os.path.isdir(entry):
            continue
        for pkg in pkgutil.iter_modules([entry]):
            if not pkg.ispkg or pkg.name in ("lcm", "mcap") or not os.path.exists(
                    os.path.join(entry, pkg.name, "__init__.py")):
                continue
            for mod in pkgutil.iter_modules([os.path.join(entry, pkg.name)]):
                try:
                    cls = getattr(importlib.import_module(pkg.name + "." + mod.name), mod.name)
                    found[cls._get_packed_fingerprint()] = cls
                except (ImportError, AttributeError):
                    pass
    return found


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
    bus = lcm.LCM(url)
    if mode == "listen":
        count = int(sys.argv[5])
        types = all_types() if dotted == "auto" else None
        fixed = None if types is not None else load_type(dotted)
        got = []

        def on_message(ch, data):
            cls = fixed if fixed is not None else types.get(data[:8])
            if cls is None:
                raise SystemExit(f"bus_peer: {ch}: no type has fingerprint {data[:8].hex()}")
            m = cls.decode(data)  # raises on a wrong fingerprint
            if types is not None and any(g["fingerprint"] == data[:8].hex() for g in got):
                return
            got.append({"channel": ch, "type": cls.__module__.rsplit(".", 1)[0] + "." + cls.__name__,
                        "fingerprint": data[:8].hex(), "message": to_plain(m),
                        "reencoded_equal": m.encode() == data})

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
        cls = load_type(dotted)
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
