#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# Live figures of fap_bridge: tracker_node replays a .fap onto loopback DDS (coded, paced at
# 25 frames/s, looped to SECONDS), fap_bridge follows it and sends VMC to oscdump -L, whose lines
# are stamped on arrival (CLOCK_REALTIME, the clock of the frames' source time and of the bundle
# time tag the bridge sets from it). Per name set: frames sent / received, DDS -> OSC latency
# (source time -> the line read from oscdump: DDS, the bridge, UDP, oscdump's print and a pipe),
# bytes a frame (OSC, from the bridge's closing line), and the bridge's CPU (user + system over
# the run's wall time).
# Usage: vmc_bridge.py BUILD_DIR FAP [SECONDS] [DOMAIN]
import os
import re
import signal
import socket
import subprocess
import sys
import threading
import time

build, fap = sys.argv[1], sys.argv[2]
seconds = float(sys.argv[3]) if len(sys.argv) > 3 else 30
domain = sys.argv[4] if len(sys.argv) > 4 else "7"
repo = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
dds = ["--dds-config", os.path.join(repo, "tests/data/cyclonedds_loopback.xml"), "--domain", domain]
frames_wanted = int(seconds * 25)


def free_port():
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    p = s.getsockname()[1]
    s.close()
    return p


def pct(v, q):
    v = sorted(v)
    return v[min(len(v) - 1, max(0, int(round(q * len(v) + 0.5)) - 1))] if v else float("nan")


print(f"# {time.strftime('%Y-%m-%d %H:%M')} {os.uname().nodename} {os.cpu_count()} cpus, "
      f"load {os.getloadavg()[0]:.2f}; {fap}, {frames_wanted} frames at 25 frames/s")
for names in ("vrm0", "vrm1", "arkit"):
    port = free_port()
    dump = subprocess.Popen(["oscdump", "-L", str(port)], stdout=subprocess.PIPE, text=True)
    stamps = {}  # time tag -> first arrival (s, CLOCK_REALTIME)

    def read():
        for line in dump.stdout:
            now = time.time()
            tag = line.split(" ", 1)[0]
            stamps.setdefault(tag, now)

    reader = threading.Thread(target=read)
    reader.start()
    time.sleep(0.3)
    t0 = time.time()
    log = open(f"/tmp/vmc_bridge_bench_{names}.log", "w+")
    bridge = subprocess.Popen([f"{build}/bin/fap_bridge", "--names", names, "--vmc-port", str(port),
                               "--face-id", "bench", "--on-gone", "exit", "--reliable"] + dds,
                              stderr=log, text=True)
    tracker = subprocess.run([f"{build}/bin/tracker_node", "--input", fap, "--publish", "--loop",
                              "--max-frames", str(frames_wanted), "--face-id", "bench",
                              "--wait-readers", "1", "--log-level", "warn"] + dds)
    _, status, ru = os.wait4(bridge.pid, 0)
    bridge.returncode = os.waitstatus_to_exitcode(status)
    wall = time.time() - t0
    log.seek(0)
    err = log.read()
    time.sleep(0.3)
    dump.send_signal(signal.SIGTERM)
    dump.wait()
    reader.join()
    cpu = ru.ru_utime + ru.ru_stime
    lat = []
    for tag, arrived in stamps.items():
        sec, frac = (int(x, 16) for x in tag.split("."))
        sent = sec - 2208988800 + frac / 2**32
        lat.append((arrived - sent) * 1000)
    lat = lat[:-1]  # the closing neutral bundle carries the bridge's own time, not a source time
    m = re.search(r"done: (\d+) frames sent as (\d+) bundles, ([\d.]+) bytes/frame", err)
    sent_frames, bundles, per = (m.group(1), m.group(2), m.group(3)) if m else ("?", "?", "?")
    print(f"{names}: frames sent {sent_frames} (of {frames_wanted} published, + 1 neutral), "
          f"received {len(stamps)}; {bundles} bundles, {per} B/frame; DDS->OSC latency p50 "
          f"{pct(lat, 0.5):.3f} ms p99 {pct(lat, 0.99):.3f} ms max {max(lat):.3f} ms; "
          f"bridge CPU {cpu:.2f} s over {wall:.1f} s = {100 * cpu / wall:.1f} % of a core")
    if tracker.returncode != 0 or bridge.returncode != 0:
        print(f"# tracker exit {tracker.returncode}, bridge exit {bridge.returncode}: {err}")

