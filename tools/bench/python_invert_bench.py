#!/usr/bin/env python3
"""skinspace.Table.invert from Python against Inverter::invert in C++ on the same colours.

    PYTHONPATH=build/python /usr/bin/python3 tools/bench/python_invert_bench.py \
        [--n 1000000] [--method cache] [--repeats 3] [--rounds 3] [--tool build/tools/bench/invert_speed_tool]

Colours: N typical tones (uniform in the warped axes over MODEL.md's typical box, seed 1)
through the forward map, times o ~ U[0.3, 1]. Both sides make their inverter first (not timed),
then time `repeats` calls per round, the two sides interleaved for `rounds` rounds. Prints both
medians and the ratio Python / C++ (issue 15 target: <= 1.2).
"""
import argparse
import os
import statistics
import subprocess
import tempfile
import time

import numpy as np

import skinspace


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=1_000_000)
    ap.add_argument("--method", default="cache")
    ap.add_argument("--repeats", type=int, default=3, help="calls per side per round")
    ap.add_argument("--rounds", type=int, default=3)
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument("--tool", default=os.path.join(here, "..", "..", "build", "tools", "bench", "invert_speed_tool"))
    a = ap.parse_args()

    t = skinspace.Table()
    rng = np.random.default_rng(1)
    lo = np.array([0.005, 0.70, 0.001, 0.6, 50.0])
    hi = np.array([0.43, 0.78, 0.2, 0.9, 250.0])
    power = np.array([3, 1, 4, 1, 1])
    params = rng.uniform(lo ** (1 / power), hi ** (1 / power), size=(a.n, 5)) ** power
    rgb = (t.forward(params)["rgb_linear"] * rng.uniform(0.3, 1.0, size=(a.n, 1))).astype(np.float32)

    t.invert(rgb[:1000], method=a.method)  # make the inverter (table inverse, cache): not timed
    cpp_times, py_times = [], []
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "colours.f32")
        rgb.tofile(path)
        # Interleaved rounds (a C++ process, then the same number of Python calls), so that a
        # change of machine load hits both sides alike.
        for _ in range(a.rounds):
            out = subprocess.run([a.tool, path, "--method", a.method, "--repeats", str(a.repeats)],
                                 capture_output=True, text=True, check=True).stdout.strip()
            cpp_times += [float(v) for v in out.split("calls:")[1].split()]
            for _ in range(a.repeats):
                t0 = time.perf_counter()
                r = t.invert(rgb, method=a.method)
                py_times.append(time.perf_counter() - t0)
    cpp_median, py_median = statistics.median(cpp_times), statistics.median(py_times)
    for name, m, times in (("cpp", cpp_median, cpp_times), ("python", py_median, py_times)):
        print(f"{name} {a.method}: {a.n} colours, median {m:.4f} s ({a.n / m:.3g} colours/s) over {len(times)} calls: "
              + " ".join(f"{v:.3f}" for v in times))
    print(f"ratio python / cpp: {py_median / cpp_median:.3f} (in gamut {r['in_gamut'].mean():.4f})")


if __name__ == "__main__":
    main()
