#!/usr/bin/python3
"""Monte Carlo over randomized worlds (random_world + localize_scenario, offline, no ROS master).

For each seed: `random_world --seed S --out WORK/S`, then `localize_scenario WORK/S/scenario.yaml
--json WORK/S/score.json`; the figures are read from WORK/S/world.txt and the JSON. Then either a
markdown report (--markdown FILE: distributions per class, the bounds, a per-world table) or a
check against the bounds that apply to each world (--check; exit 1 on a violation unless
--pending, which reports "PENDING: ..." and exits 0). Python 3 standard library only.
"""
import argparse
import concurrent.futures
import json
import math
import os
import subprocess
import sys

# Bounds (randomized worlds). Position and yaw bounds apply to worlds with slip <= 1 mm/sqrt(m) and
# a lamp-free stretch <= 2.5 m; the rest apply to every world without kidnaps or broken frames.
BOUNDS = {
    352: {"rmse_mm": 10.0, "max_mm": 50.0, "yaw_max_deg": 1.0},
    176: {"rmse_mm": 20.0, "max_mm": 100.0, "yaw_max_deg": 2.0},
}
MAX_SLIP_MM = 1.0
MAX_STRETCH_M = 2.5
MAX_CHANGES_PER_MIN = 4.0
MAX_WRONG_LABELS = 0
NEES_CONSISTENT_FRACTION = 0.8


def read_world(path):
    facts = {}
    with open(path) as f:
        for line in f:
            if ": " in line:
                k, v = line.rstrip("\n").split(": ", 1)
                facts[k] = v
    return facts


def num(x):
    return float("nan") if x is None else float(x)


def run_world(args, seed):
    out = os.path.join(args.work, str(seed))
    os.makedirs(out, exist_ok=True)
    if args.reuse and os.path.exists(os.path.join(out, "score.json")):
        return read_result(seed, out)
    gen = [os.path.join(args.tools, "random_world"), "--seed", str(seed), "--out", out]
    if args.cls:
        gen += ["--class", args.cls]
    r = subprocess.run(gen, capture_output=True, text=True)
    if r.returncode != 0:
        return {"seed": seed, "error": "random_world: " + r.stderr.strip()}
    score = os.path.join(out, "score.json")
    loc = [os.path.join(args.tools, "localize_scenario"), os.path.join(out, "scenario.yaml"),
           "--package-dir", args.root, "--json", score]
    r = subprocess.run(loc, capture_output=True, text=True)
    with open(os.path.join(out, "run.log"), "w") as f:
        f.write(r.stdout + r.stderr)
    if r.returncode != 0:
        return {"seed": seed, "error": "localize_scenario: " + r.stderr.strip()[-300:]}
    return read_result(seed, out)


def read_result(seed, out):
    """The figures of the world in `out` (world.txt, score.json, run.log)."""
    world = read_world(os.path.join(out, "world.txt"))
    with open(os.path.join(out, "score.json")) as f:
        s = json.load(f)
    t, nees, lamps, states = s["trajectory"], s["trajectory"]["nees"], s["lamps"], s["states"]
    with open(os.path.join(out, "run.log")) as f:
        run_line = [l for l in f.read().splitlines() if l.startswith("[run]")]
    return {
        "seed": seed,
        "class": int(world["class_id"]),
        "resolution": world["resolution"].split(" ")[0],
        "layout": world["layout"],
        "slip_mm": float(world["slip_mm_per_sqrt_m"]),
        "stretch_m": float(world["lamp_free_stretch_m"]),
        "rmse_mm": 1e3 * num(t["position"]["rmse"]),
        "max_mm": 1e3 * num(t["position"]["max_abs"]),
        "yaw_max_deg": num(t["yaw"]["max_abs"]),
        "nees": num(nees["average"]),
        "nees_lower": num(nees["lower_effective"]),
        "nees_upper": num(nees["upper_effective"]),
        "nees_consistent": bool(nees["consistent_effective"]),
        "changes": int(states["changes"]),
        "changes_per_min": num(states["changes_per_minute"]),
        "wrong": int(lamps["wrong"]),
        "right": int(lamps["right"]),
        "detected": int(lamps["detections"]),
        "missed": int(lamps["missed"]),
        "run_line": run_line[-1] if run_line else "",
    }


def applies(w):
    return w["slip_mm"] <= MAX_SLIP_MM and w["stretch_m"] <= MAX_STRETCH_M


def violations(w):
    """The bounds this world misses, as text."""
    v = []
    if applies(w):
        b = BOUNDS[w["class"]]
        for key, unit in (("rmse_mm", "mm"), ("max_mm", "mm"), ("yaw_max_deg", "deg")):
            if not w[key] <= b[key]:
                v.append("%s %.3g %s > %.3g %s" % (key, w[key], unit, b[key], unit))
    if w["wrong"] > MAX_WRONG_LABELS:
        v.append("wrong labels %d > %d" % (w["wrong"], MAX_WRONG_LABELS))
    if not w["changes_per_min"] <= MAX_CHANGES_PER_MIN:
        v.append("state changes %.2f/min > %.0f/min (%d changes)" % (w["changes_per_min"], MAX_CHANGES_PER_MIN,
                                                                       w["changes"]))
    return v


def percentile(values, p):
    v = sorted(x for x in values if not math.isnan(x))
    if not v:
        return float("nan")
    k = (len(v) - 1) * p / 100.0
    lo = int(math.floor(k))
    hi = min(lo + 1, len(v) - 1)
    return v[lo] + (v[hi] - v[lo]) * (k - lo)


FIGURES = [("rmse_mm", "RMSE (mm)"), ("max_mm", "max error (mm)"), ("yaw_max_deg", "yaw max (deg)"),
           ("nees", "average NEES"), ("changes_per_min", "state changes / min"), ("wrong", "wrong labels")]


def distribution_rows(worlds):
    rows = []
    for key, name in FIGURES:
        vals = [float(w[key]) for w in worlds]
        rows.append("| %s | %.3g | %.3g | %.3g |" % (name, percentile(vals, 50), percentile(vals, 95),
                                                     max(vals) if vals else float("nan")))
    return rows


def markdown(worlds, failed, args):
    L = ["# Robustness over randomized worlds", "",
         "Generated by `scripts/monte_carlo.sh %d %d` (scripts/monte_carlo.py): %d random worlds "
         "(src/sim/random_world.cpp, ranges in [simulator.md](simulator.md#randomized-worlds-random_world)), "
         "each run offline by `localize_scenario` with the shipped configs, estimator of %s." %
         (args.count, args.first, args.count, args.label), ""]
    L += ["## Bounds", "",
          "For worlds with slip <= %.0f mm/sqrt(m) and lamp-free stretch <= %.1f m (\"bounded\" below): "
          "352x288-class RMSE <= 10 mm, max <= 50 mm, yaw max <= 1 deg; 176x144 at 1.2 m/s <= 20 mm, <= 100 mm, "
          "<= 2 deg (p95 over the Monte Carlo). Every world: 0 wrong labels, at most %.0f state changes per minute; "
          "average NEES inside its effective bounds on at least %.0f %% of the runs." %
          (MAX_SLIP_MM, MAX_STRETCH_M, MAX_CHANGES_PER_MIN, 100 * NEES_CONSISTENT_FRACTION), ""]
    for cls, name in ((352, "352x288-class"), (176, "176x144 at 1.2 m/s")):
        sel = [w for w in worlds if w["class"] == cls]
        bounded = [w for w in sel if applies(w)]
        b = BOUNDS[cls]
        L += ["## %s: %d worlds (%d bounded)" % (name, len(sel), len(bounded)), ""]
        for title, group in (("all worlds", sel), ("bounded worlds", bounded)):
            if not group:
                continue
            cons = sum(1 for w in group if w["nees_consistent"])
            L += ["%s (%d): NEES consistent on %d (%.0f %%); %d meet every bound that applies." %
                  (title.capitalize(), len(group), cons, 100.0 * cons / len(group),
                   sum(1 for w in group if not violations(w))), "",
                  "| figure | p50 | p95 | max |", "|---|---|---|---|"] + distribution_rows(group) + [""]
        L += ["Bounds for the bounded worlds: RMSE %.0f mm, max %.0f mm, yaw max %.0f deg." %
              (b["rmse_mm"], b["max_mm"], b["yaw_max_deg"]), ""]
    L += ["## Per world", "",
          "| seed | class | resolution | layout | slip (mm/sqrt m) | lamp-free (m) | bounded | RMSE (mm) | max (mm) "
          "| yaw max (deg) | NEES [bounds] | changes/min | detected | missed | wrong | right | misses |",
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for w in worlds:
        L.append("| %d | %d | %s | %s | %.2f | %.2f | %s | %.1f | %.1f | %.2f | %.2f [%.2f, %.2f]%s | %.1f | %d | %d "
                 "| %d | %d | %s |" %
                 (w["seed"], w["class"], w["resolution"], w["layout"], w["slip_mm"], w["stretch_m"],
                  "yes" if applies(w) else "no", w["rmse_mm"], w["max_mm"], w["yaw_max_deg"], w["nees"],
                  w["nees_lower"], w["nees_upper"], "" if w["nees_consistent"] else " x", w["changes_per_min"],
                  w["detected"], w["missed"], w["wrong"], w["right"], "; ".join(violations(w)) or "-"))
    for f in failed:
        L.append("| %d | failed: %s |" % (f["seed"], f["error"].replace("|", "/").replace("\n", " ")[:200]))
    blind = [w["seed"] for w in worlds if w["detected"] < 10]
    L += ["", "NEES \"x\": outside its bounds for the run's effective sample count. \"detected\": lamp detections "
          "over the run, \"missed\": lit map lamps in view not detected (per image). %d worlds have fewer than 10 "
          "detections (seeds %s): there the pose is dead reckoning, whatever the estimator." %
          (len(blind), ", ".join(str(b) for b in blind) or "none")]
    L += ["", "Reproduce a world: `random_world --seed S --out /tmp/w && localize_scenario /tmp/w/scenario.yaml "
          "--package-dir . --report` (tools in build/devel/lib/ceiling_lamp_nav)."]
    return "\n".join(L) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--tools", required=True, help="folder of random_world and localize_scenario")
    ap.add_argument("--root", required=True, help="package root (configs)")
    ap.add_argument("--work", required=True, help="folder for the worlds and their scores")
    ap.add_argument("--first", type=int, default=1)
    ap.add_argument("--count", type=int, default=50)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--class", dest="cls", choices=["352", "176"], help="force one class")
    ap.add_argument("--markdown", help="write the report here")
    ap.add_argument("--label", default="this build", help="what estimator the figures are of")
    ap.add_argument("--reuse", action="store_true", help="take the figures of worlds already run in --work")
    ap.add_argument("--check", action="store_true", help="check every world against its bounds")
    ap.add_argument("--pending", action="store_true", help="with --check: report misses, exit 0")
    ap.add_argument("--nees-pending", action="store_true",
                    help="with --check: the NEES bound (consistent on %.0f %% of the worlds) is reported as PENDING "
                         "instead of failing" % (100 * NEES_CONSISTENT_FRACTION))
    args = ap.parse_args()
    seeds = list(range(args.first, args.first + args.count))
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as ex:
        results = list(ex.map(lambda s: run_world(args, s), seeds))
    worlds = [r for r in results if "error" not in r]
    failed = [r for r in results if "error" in r]
    for w in worlds:
        print("[world] seed %d class %d %s, slip %.2f mm/sqrt(m), lamp-free %.2f m%s: %s" %
              (w["seed"], w["class"], w["resolution"], w["slip_mm"], w["stretch_m"],
               " (position bounds apply)" if applies(w) else "", w["run_line"]))
    for f in failed:
        print("[world] seed %d FAILED: %s" % (f["seed"], f["error"]))
    if args.markdown:
        with open(args.markdown, "w") as f:
            f.write(markdown(worlds, failed, args))
        print("wrote " + args.markdown)
    if not args.check:
        return 1 if failed else 0
    misses = [(w["seed"], v) for w in worlds for v in violations(w)]
    cons = sum(1 for w in worlds if w["nees_consistent"])
    print("[check] NEES consistent on %d of %d worlds (bound: %.0f %% of the Monte Carlo's runs)" %
          (cons, len(worlds), 100 * NEES_CONSISTENT_FRACTION))
    for seed, v in misses:
        print("%s: seed %d: bound not met: %s" % ("PENDING" if args.pending else "FAIL", seed, v))
    nees_miss = worlds and cons < NEES_CONSISTENT_FRACTION * len(worlds)
    if nees_miss:
        print("%s: NEES consistent on %d of %d worlds < %.0f %%" %
              ("PENDING" if args.pending or args.nees_pending else "FAIL", cons, len(worlds),
               100 * NEES_CONSISTENT_FRACTION))
    if failed:
        return 1  # a world that cannot be generated or run is a bug, pending or not
    if (misses and not args.pending) or (nees_miss and not (args.pending or args.nees_pending)):
        return 1
    print("[check] %d worlds, %d bound misses%s" % (len(worlds), len(misses), " (report-only: pending)" if
                                                    args.pending and misses else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
