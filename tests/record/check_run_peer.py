#!/usr/bin/env python3
"""A run's recording (run.mcap) as the independent @mcap reader saw it (read_mcap.mjs's JSON),
against the run's own CSV export (auv-tap export --csv) and what the run published.

    check_run_peer.py PEER_JSON EXPORT_DIR [--published N]

Checks: the six channels of a run, JSON with a JSON Schema named auv_msgs::<Type>; log times
monotonic per channel; per channel as many messages as the export has rows (and, with --published,
N on each periodic topic: what the plant and controller published); the first and the last message
of each channel field for field equal to the first and last row of its CSV file. Exit 0 or 1."""
import argparse
import csv
import json
import os
import sys

FILES = {"auv_VehicleState": "vehicle_state.csv", "auv_ThrusterCommand": "thruster_command.csv",
         "auv_ThrusterStatus": "thruster_status.csv", "auv_ControllerStatus": "controller_status.csv",
         "auv_FaultCommand": "fault_command.csv", "auv_HealthStatus": "health_status.csv"}
PERIODIC = ["auv_VehicleState", "auv_ThrusterCommand", "auv_ThrusterStatus", "auv_ControllerStatus"]


def cells(schema, message):
    """The CSV cells of one JSON message, field by field in schema order (the IDL's)."""
    out = []
    for name, prop in schema["properties"].items():
        v = message[name]
        types = prop["type"] if isinstance(prop["type"], list) else [prop["type"]]
        if "array" in types:
            n = prop["maxItems"]
            out += [None] * n if v is None else v
        else:
            out.append(v)
    return out


def same(cell, value):
    if value is None:
        return cell == ""
    if isinstance(value, bool):
        return cell == ("1" if value else "0")
    if isinstance(value, int):
        return cell != "" and int(cell) == value
    if isinstance(value, float):
        return cell != "" and float(cell) == value
    return cell == value.replace(",", ";").replace("\n", ";")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("peer_json")
    ap.add_argument("export_dir")
    ap.add_argument("--published", type=int)
    a = ap.parse_args()
    peer = json.load(open(a.peer_json))
    failures = []
    schemas = {s["id"]: s for s in peer["schemas"]}
    topics = {c["topic"]: c for c in peer["channels"]}
    if sorted(topics) != sorted(FILES):
        failures.append(f"channels {sorted(topics)}, expected {sorted(FILES)}")
    for topic, ch in topics.items():
        cid = str(ch["id"])
        schema = schemas.get(ch["schemaId"])
        if ch["messageEncoding"] != "json" or not schema or schema["encoding"] != "jsonschema":
            failures.append(f"{topic}: not JSON with a JSON Schema")
            continue
        if schema["name"] != "auv_msgs::" + topic[len("auv_"):]:
            failures.append(f"{topic}: schema {schema['name']}")
        if not peer["monotonic"].get(cid, True):
            failures.append(f"{topic}: log time goes back")
        rows = list(csv.reader(open(os.path.join(a.export_dir, FILES[topic]))))[1:]
        n = peer["messageCounts"].get(cid, 0)
        if n != len(rows):
            failures.append(f"{topic}: {n} messages, the export has {len(rows)} rows")
        if a.published is not None and topic in PERIODIC and n != a.published:
            failures.append(f"{topic}: {n} messages recorded, {a.published} published")
        if n == 0:
            print(f"  {topic}: no message")
            continue
        js = json.loads(schema["data"])
        for which, payload, row in (("first", peer["firstPayloads"][cid], rows[0]), ("last", peer["lastPayloads"][cid], rows[-1])):
            got = cells(js, json.loads(payload))
            if len(got) != len(row):
                failures.append(f"{topic} {which}: {len(got)} values, {len(row)} CSV cells")
                continue
            bad = [i for i, (c, v) in enumerate(zip(row, got)) if not same(c, v)]
            if bad:
                failures.append(f"{topic} {which}: cell {bad[0]} is {row[bad[0]]!r} in the CSV, {got[bad[0]]!r} in the message")
        print(f"  {topic}: {n} messages, first and last equal the CSV export's rows")
    print(f"  statistics: {peer['statistics']['messageCount']} messages in {peer['chunkCount']} chunks")
    for f in failures:
        print("FAIL:", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
