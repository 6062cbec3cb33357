#!/usr/bin/env python3
"""Counts the UDP packets on an interface that carry a value in clear (security tests).

    sniff_udp.py IFACE READY_FILE VALUE [VALUE ...]

Captures every packet on IFACE (AF_PACKET: needs CAP_NET_RAW) from the moment READY_FILE is
written until SIGTERM, then prints one JSON line: the UDP packets seen and, per VALUE, how many
carried two consecutive little-endian doubles equal to it (a ThrusterCommand's u[8] as XCDR puts
it on the wire, unencrypted). Exit 77 when the capture socket is refused.
"""
import json
import signal
import socket
import struct
import sys


def main():
    iface, ready, values = sys.argv[1], sys.argv[2], [float(v) for v in sys.argv[3:]]
    needles = {v: struct.pack("<d", v) * 2 for v in values}
    try:
        s = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.ntohs(0x0003))
        s.bind((iface, 0))
    except OSError as e:
        print(json.dumps({"error": f"capture on {iface} refused: {e}"}))
        return 77
    s.settimeout(0.1)
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    open(ready, "w").close()
    udp = 0
    hits = {v: 0 for v in values}
    while not stop:
        try:
            pkt = s.recv(65535)
        except (socket.timeout, InterruptedError):
            continue
        # Ethernet header (lo has one too), then IPv4 with protocol 17.
        if len(pkt) < 34 or pkt[12:14] != b"\x08\x00" or pkt[23] != 17:
            continue
        udp += 1
        for v, n in needles.items():
            if n in pkt:
                hits[v] += 1
    print(json.dumps({"udp_packets": udp, "in_clear": {str(v): h for v, h in hits.items()}}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
