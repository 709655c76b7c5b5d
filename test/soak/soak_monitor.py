#!/usr/bin/env python3
"""Soak monitor (test/soak/soak.launch, scripts/soak.sh).

Every --period wall seconds it samples the nodelet manager's resident memory (VmRSS) and CPU
(user + system from /proc/PID/stat, as % of one core per simulated second, so that the figure
does not depend on how fast the shared machine let the simulation run), how far localization/pose
lags behind /clock, the position error of the newest pose against the simulator's ground truth at
the pose's stamp, the localization state changes and the vision nodelet's received / processed /
dropped frame counts from /diagnostics. It writes OUT/samples.csv, OUT/soak.svg (one panel per
series against simulated time) and OUT/summary.txt, then shuts the launch down when the simulated
time reaches --sim-seconds or the clock has not moved for --stall wall seconds.

The summary gives, per series, the mean of the first and the last quarter and the slope of a
least-squares line over the second half (per simulated hour): a leak or a growing queue shows as a
slope far from zero.
"""
import argparse
import bisect
import csv
import os
import subprocess
import sys
import time

import rospy
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
from rosgraph_msgs.msg import Clock

from ceiling_lamp_nav.msg import LocalizationStatus

CLK_TCK = os.sysconf("SC_CLK_TCK")
SERIES = [
    ("rss_mb", "manager resident memory (MB)"),
    ("cpu_pct", "manager CPU (% of a core at 1x)"),
    ("pose_lag_s", "pose lag behind /clock (s)"),
    ("error_mm", "position error (mm)"),
    ("vision_dropped", "vision frames dropped (total)"),
]


def manager_pid(name, timeout=60.0):
    end = time.time() + timeout
    while time.time() < end:
        out = subprocess.run(["pgrep", "-f", "__name:=" + name + "( |$)"], capture_output=True, text=True).stdout.split()
        if out:
            return int(out[0])
        time.sleep(0.5)
    raise RuntimeError("no process of nodelet manager '%s' found (pgrep -f __name:=%s)" % (name, name))


def proc_sample(pid):
    with open("/proc/%d/status" % pid) as f:
        rss_kb = next(int(line.split()[1]) for line in f if line.startswith("VmRSS:"))
    with open("/proc/%d/stat" % pid) as f:
        fields = f.read().rsplit(")", 1)[1].split()
    cpu_s = (int(fields[11]) + int(fields[12])) / float(CLK_TCK)
    return rss_kb / 1024.0, cpu_s


class Monitor:
    def __init__(self, args):
        self.args = args
        self.clock = None
        self.clock_wall = time.time()
        self.pose = None
        self.truth_t, self.truth_xy = [], []
        self.state, self.state_changes = None, 0
        self.vision = {}
        rospy.Subscriber("/clock", Clock, self.clock_cb, queue_size=10)
        rospy.Subscriber("localization/pose", PoseWithCovarianceStamped, self.pose_cb, queue_size=10)
        rospy.Subscriber("ground_truth/pose", PoseStamped, self.truth_cb, queue_size=100)
        rospy.Subscriber("localization/status", LocalizationStatus, self.status_cb, queue_size=10)
        rospy.Subscriber("/diagnostics", DiagnosticArray, self.diag_cb, queue_size=10)

    def clock_cb(self, m):
        if self.clock is None or m.clock.to_sec() != self.clock:
            self.clock_wall = time.time()
        self.clock = m.clock.to_sec()

    def pose_cb(self, m):
        self.pose = (m.header.stamp.to_sec(), m.pose.pose.position.x, m.pose.pose.position.y)

    def truth_cb(self, m):
        self.truth_t.append(m.header.stamp.to_sec())
        self.truth_xy.append((m.pose.position.x, m.pose.position.y))
        if len(self.truth_t) > 20000:  # keep the last few minutes of sim time
            del self.truth_t[:10000]
            del self.truth_xy[:10000]

    def status_cb(self, m):
        if self.state is not None and m.state != self.state:
            self.state_changes += 1
        self.state = m.state

    def diag_cb(self, m):
        for s in m.status:
            if "vision" in s.name:
                for kv in s.values:
                    if kv.key in ("Images received", "Frames processed", "Frames dropped"):
                        self.vision[kv.key] = int(kv.value)

    def error_mm(self):
        if self.pose is None or not self.truth_t:
            return float("nan")
        t, x, y = self.pose
        i = bisect.bisect_left(self.truth_t, t)
        best = min((j for j in (i - 1, i) if 0 <= j < len(self.truth_t)), key=lambda j: abs(self.truth_t[j] - t))
        if abs(self.truth_t[best] - t) > 0.05:
            return float("nan")
        tx, ty = self.truth_xy[best]
        return 1000.0 * ((x - tx) ** 2 + (y - ty) ** 2) ** 0.5

    def run(self):
        pid = manager_pid(self.args.manager)
        rows = []
        rss, cpu = proc_sample(pid)
        sim = self.clock
        while not rospy.is_shutdown():
            time.sleep(self.args.period)
            now = time.time()
            rss, cpu_now = proc_sample(pid)
            if now - self.clock_wall > self.args.stall:
                break
            if self.clock is None or sim is None or self.clock <= sim:
                cpu, sim = cpu_now, self.clock
                continue
            cpu_pct, cpu, sim = 100.0 * (cpu_now - cpu) / (self.clock - sim), cpu_now, self.clock
            lag = self.clock - self.pose[0] if self.pose else float("nan")
            rows.append({"wall_s": round(now, 1), "sim_s": round(self.clock, 1), "rss_mb": round(rss, 1),
                         "cpu_pct": round(cpu_pct, 1), "pose_lag_s": round(lag, 3), "error_mm": round(self.error_mm(), 1),
                         "state_changes": self.state_changes, "vision_received": self.vision.get("Images received", 0),
                         "vision_processed": self.vision.get("Frames processed", 0),
                         "vision_dropped": self.vision.get("Frames dropped", 0)})
            self.write(rows, final=False)
            if self.clock - rows[0]["sim_s"] >= self.args.sim_seconds:
                break
        if rows:
            self.write(rows, final=True)
        rospy.signal_shutdown("soak done")

    def write(self, rows, final):
        os.makedirs(self.args.out, exist_ok=True)
        with open(os.path.join(self.args.out, "samples.csv"), "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
            w.writeheader()
            w.writerows(rows)
        if final:
            write_svg(rows, os.path.join(self.args.out, "soak.svg"))
            text = summary(rows)
            with open(os.path.join(self.args.out, "summary.txt"), "w") as f:
                f.write(text)
            print(text, end="")
            sys.stdout.flush()


def trend(rows, key):
    pts = [(r["sim_s"] / 3600.0, r[key]) for r in rows[len(rows) // 2:] if r[key] == r[key]]
    if len(pts) < 3:
        return float("nan")
    n = len(pts)
    mx = sum(p[0] for p in pts) / n
    my = sum(p[1] for p in pts) / n
    sxx = sum((p[0] - mx) ** 2 for p in pts)
    return sum((p[0] - mx) * (p[1] - my) for p in pts) / sxx if sxx > 0 else float("nan")


def quarter_means(rows, key):
    q = max(1, len(rows) // 4)
    vals = lambda rs: [r[key] for r in rs if r[key] == r[key]]
    mean = lambda v: sum(v) / len(v) if v else float("nan")
    return mean(vals(rows[:q])), mean(vals(rows[-q:]))


def summary(rows):
    sim = rows[-1]["sim_s"] - rows[0]["sim_s"]
    wall = rows[-1]["wall_s"] - rows[0]["wall_s"]
    lines = ["soak: %.0f s simulated in %.0f s wall (%.2fx real time), %d samples" % (sim, wall, sim / max(wall, 1e-9), len(rows))]
    for key, label in SERIES:
        first, last = quarter_means(rows, key)
        lines.append("  %-32s first quarter %9.2f  last quarter %9.2f  slope over the second half %+9.2f /h"
                     % (label, first, last, trend(rows, key)))
    errs = sorted(r["error_mm"] for r in rows if r["error_mm"] == r["error_mm"])
    if errs:
        lines.append("  position error at the samples: p50 %.1f mm, p95 %.1f mm, max %.1f mm"
                     % (errs[len(errs) // 2], errs[min(len(errs) - 1, int(0.95 * len(errs)))], errs[-1]))
    last = rows[-1]
    lines.append("  localization state changes %d; vision frames received %d, processed %d, dropped %d"
                 % (last["state_changes"], last["vision_received"], last["vision_processed"], last["vision_dropped"]))
    return "\n".join(lines) + "\n"


def write_svg(rows, path):
    w, h, pad = 900, 170, 50
    out = ['<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" font-family="DejaVu Sans, sans-serif" font-size="12">'
           % (w, h * len(SERIES))]
    t0, t1 = rows[0]["sim_s"], max(rows[-1]["sim_s"], rows[0]["sim_s"] + 1)
    for k, (key, label) in enumerate(SERIES):
        pts = [(r["sim_s"], r[key]) for r in rows if r[key] == r[key]]
        y0 = k * h
        out.append('<text x="%d" y="%d">%s</text>' % (pad, y0 + 16, label))
        if not pts:
            continue
        lo, hi = min(0.0, min(p[1] for p in pts)), max(p[1] for p in pts)
        hi = hi if hi > lo else lo + 1.0
        sx = lambda t: pad + (w - 2 * pad) * (t - t0) / (t1 - t0)
        sy = lambda v: y0 + h - 25 - (h - 50) * (v - lo) / (hi - lo)
        out.append('<rect x="%d" y="%d" width="%d" height="%d" fill="none" stroke="#888"/>' % (pad, y0 + 25, w - 2 * pad, h - 50))
        out.append('<polyline fill="none" stroke="#1f77b4" stroke-width="1.5" points="%s"/>'
                   % " ".join("%.1f,%.1f" % (sx(t), sy(v)) for t, v in pts))
        out.append('<text x="5" y="%.0f">%.4g</text><text x="5" y="%.0f">%.4g</text>' % (sy(hi) + 4, hi, sy(lo) + 4, lo))
        out.append('<text x="%d" y="%d">sim time %.0f s</text><text x="%d" y="%d" text-anchor="end">%.0f s</text>'
                   % (pad, y0 + h - 8, t0, w - pad, y0 + h - 8, t1))
    out.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--manager", default="soak_manager")
    p.add_argument("--out", required=True)
    p.add_argument("--period", type=float, default=10.0, help="wall seconds between samples")
    p.add_argument("--sim-seconds", type=float, default=3600.0)
    p.add_argument("--stall", type=float, default=60.0, help="wall seconds without /clock moving that end the run")
    args = p.parse_args(rospy.myargv()[1:])
    rospy.init_node("soak_monitor")
    Monitor(args).run()


if __name__ == "__main__":
    main()
