#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# Counts the UDP packets on lo until SIGTERM/SIGINT, then prints the payload sizes seen at least
# MIN times ("udp_payload=B count=N", most frequent first) and the totals sent to Cyclone's
# user-data unicast ports of DOMAIN ("user_packets=N user_udp_payload_bytes=B": 7400 + 250 * DOMAIN
# + 11 + 2 * participant index; discovery uses the even ports, so SPDP probes, SEDP and the
# security handshake are left out). Root only (AF_PACKET). Used by security_cost.sh in its
# private network namespace: the DATA packet of one FAP frame, plain vs secure.
# Usage: lo_packet_sizes.py MIN DOMAIN
import collections
import signal
import socket
import struct
import sys

min_count = int(sys.argv[1])
user_base = 7400 + 250 * int(sys.argv[2]) + 10
sizes = collections.Counter()
user_packets = 0
user_bytes = 0
stop = False


def on_signal(*_):
    global stop
    stop = True


signal.signal(signal.SIGTERM, on_signal)
signal.signal(signal.SIGINT, on_signal)
s = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.htons(0x0003))
s.bind(("lo", 0))
s.settimeout(0.2)
print("sniffing", flush=True)
while not stop:
    try:
        frame, addr = s.recvfrom(65535)
    except socket.timeout:
        continue
    except InterruptedError:
        continue
    if addr[2] == socket.PACKET_OUTGOING:  # lo shows each packet twice: keep the received copy
        continue
    if len(frame) < 14 + 20 or struct.unpack("!H", frame[12:14])[0] != 0x0800:
        continue
    ip = frame[14:]
    if ip[9] != 17:  # UDP
        continue
    ihl = (ip[0] & 0x0F) * 4
    dport, udp_len = struct.unpack("!HH", ip[ihl + 2:ihl + 6])
    sizes[udp_len - 8] += 1
    if dport >= user_base and (dport - user_base) % 2 == 1:
        user_packets += 1
        user_bytes += udp_len - 8
print(f"user_packets={user_packets} user_udp_payload_bytes={user_bytes}")
for size, count in sizes.most_common():
    if count >= min_count:
        print(f"udp_payload={size} count={count}")
