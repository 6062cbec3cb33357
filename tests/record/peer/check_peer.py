#!/usr/bin/env python3
"""Compares what write_sample_mcap wrote (expected.json) with what the @mcap indexed reader read
(peer.json): header, schemas, channels, per-channel counts (read and in the statistics), log_time
monotonic per channel, first payloads, chunk count, attachment and metadata. Exit 1 on a difference."""
import json
import sys

expected, peer = (json.load(open(p)) for p in sys.argv[1:3])
problems = []


def check(what, ours, theirs):
    if ours != theirs:
        problems.append(f"{what}: wrote {ours!r}, the peer read {theirs!r}")


# The peer also reports a JSON Schema's text (check_run_peer.py uses it): compare what was written.
peer["schemas"] = [{k: v for k, v in s.items() if k in ("id", "name", "encoding")} for s in peer["schemas"]]
for key in ("profile", "library", "schemas", "channels", "messageCounts", "firstPayloads", "attachments", "metadata"):
    check(key, expected[key], peer[key])
stats = peer.get("statistics") or {}
check("statistics.messageCount", expected["messages"], stats.get("messageCount"))
check("statistics.channelMessageCounts", expected["messageCounts"], stats.get("channelMessageCounts"))
check("messages streamed (no index)", expected["messages"], peer["streamedMessages"])
check("statistics.chunkCount", peer["chunkCount"], stats.get("chunkCount"))
check("log_time monotonic per channel", {k: True for k in expected["messageCounts"]}, peer["monotonic"])
if peer["chunkCount"] < expected["min_chunks"]:
    problems.append(f"only {peer['chunkCount']} chunks, the sample needs at least {expected['min_chunks']}")
for p in problems:
    print("FAIL:", p)
if problems:
    sys.exit(1)
print(f"record_mcap_peer: the @mcap indexed reader read {expected['messages']} messages on "
      f"{len(expected['channels'])} channels in {peer['chunkCount']} chunks, all as written")
