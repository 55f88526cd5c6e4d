#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# Counts the UDP packets on lo until SIGTERM/SIGINT, then prints the payload sizes seen at least
# MIN times ("udp_payload=B count=N", most frequent first) and the totals sent to Cyclone's
# user-data unicast ports of DOMAIN ("user_packets=N user_udp_payload_bytes=B": 7400 + 250 * DOMAIN
# + 11 + 2 * participant index; discovery uses the even ports, so SPDP probes, SEDP and the
# security handshake are left out), and the serialized payloads of the user writers' RTPS DATA
# submessages seen at least MIN times ("user_data_payload=B count=N": the sample's CDR bytes plus
# the 4-byte encapsulation header, what one FAP frame costs inside RTPS), with their totals and
# those of the UDP packets that carry them ("user_data=N user_data_payload_bytes=B
# user_data_packets=P user_data_packet_udp_payload_bytes=U"). Root only (AF_PACKET).
# Used in private network namespaces by security_cost.sh (the DATA packet of one FAP frame, plain
# vs secure) and wire_cost.sh (raw vs coded).
# Usage: lo_packet_sizes.py MIN DOMAIN
import collections
import signal
import socket
import struct
import sys

min_count = int(sys.argv[1])
user_base = 7400 + 250 * int(sys.argv[2]) + 10
sizes = collections.Counter()
data_payloads = collections.Counter()
data_packets = 0  # UDP packets that carry user DATA, and their UDP payload bytes
data_packet_bytes = 0
user_packets = 0
user_bytes = 0
stop = False


def user_data_payloads(rtps):
    """Serialized payload sizes of the DATA submessages of user (not built-in) writers."""
    found = []
    if len(rtps) < 20 or rtps[:4] != b"RTPS":
        return found
    at = 20  # header: magic, version, vendor, GUID prefix
    while at + 4 <= len(rtps):
        kind, flags = rtps[at], rtps[at + 1]
        length = struct.unpack("<H" if flags & 1 else ">H", rtps[at + 2:at + 4])[0]
        last = length == 0 and kind not in (0x01, 0x09)  # 0: up to the end (not PAD / INFO_TS)
        if last:
            length = len(rtps) - at - 4
        body = rtps[at + 4:at + 4 + length]
        # DATA without inline QoS: extraFlags, octetsToInlineQos, readerId, writerId, writerSN,
        # then the payload. A writer entity kind with the 0xC0 bits set is a built-in one.
        if kind == 0x15 and not flags & 0x02 and len(body) >= 20 and body[11] & 0xC0 == 0:
            found.append(len(body) - 20)
        if last or length == 0:
            break
        at += 4 + length
    return found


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
    found = user_data_payloads(ip[ihl + 8:ihl + udp_len])
    for size in found:
        data_payloads[size] += 1
    if found:
        data_packets += 1
        data_packet_bytes += udp_len - 8
    if dport >= user_base and (dport - user_base) % 2 == 1:
        user_packets += 1
        user_bytes += udp_len - 8
print(f"user_packets={user_packets} user_udp_payload_bytes={user_bytes}")
print(f"user_data={sum(data_payloads.values())} user_data_payload_bytes="
      f"{sum(k * v for k, v in data_payloads.items())} user_data_packets={data_packets} "
      f"user_data_packet_udp_payload_bytes={data_packet_bytes}")
for size, count in sizes.most_common():
    if count >= min_count:
        print(f"udp_payload={size} count={count}")
for size, count in data_payloads.most_common():
    if count >= min_count:
        print(f"user_data_payload={size} count={count}")
