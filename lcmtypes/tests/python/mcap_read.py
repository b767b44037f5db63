"""Reads an MCAP recording with PyPI's mcap reader and decodes every LCM message
with lcm-gen's Python bindings (on PYTHONPATH), picked by the schema name.
Prints one JSON line per message.

  mcap_read.py FILE.mcap
"""
import importlib
import json
import sys

from mcap.reader import make_reader


def to_plain(v):
    if hasattr(v, "__slots__"):
        return {k: to_plain(getattr(v, k)) for k in v.__slots__}
    if isinstance(v, (list, tuple)):
        return [to_plain(x) for x in v]
    if isinstance(v, bytes):
        return list(v)
    return v


def main():
    with open(sys.argv[1], "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        for schema, channel, message in reader.iter_messages():
            out = {
                "topic": channel.topic,
                "message_encoding": channel.message_encoding,
                "metadata": dict(channel.metadata),
                "log_time": message.log_time,
                "schema": None,
            }
            if schema is not None:
                package, name = schema.name.rsplit(".", 1)
                cls = getattr(importlib.import_module(package + "." + name), name)
                if "0x" + cls._get_packed_fingerprint().hex() != channel.metadata["fingerprint"]:
                    raise SystemExit(f"{channel.topic}: fingerprint metadata does not match {schema.name}")
                out["schema"] = {"name": schema.name, "encoding": schema.encoding, "data": schema.data.decode()}
                out["message"] = to_plain(cls.decode(message.data))
            print(json.dumps(out))
        print(json.dumps({"summary_messages": summary.statistics.message_count}))


if __name__ == "__main__":
    main()
