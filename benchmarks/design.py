"""Climbing-height evaluations per second: the vectorised (d, L) surface against a plain-Python loop.

Both evaluate eq. (3) at theta_max = 135 deg, gamma_c = 90 deg on the same n x n grid; the loop uses
`math` on Python floats, as a straightforward implementation would. Prints both rates and their ratio.

    .venv/bin/python benchmarks/design.py [--n 400] [--repeat 5] [--json]
"""

import argparse
import json
import math
import time

import numpy as np

from flipwalker.design import climbing
from flipwalker.versions import stamped


def loop_surface(d_values, leg_values, alpha, theta, interface):
    """Eq. (3) over the grid, one point at a time."""
    out = []
    for leg in leg_values:
        row = []
        for d in d_values:
            row.append(leg * math.sin(2 * alpha - theta) + interface * math.cos(alpha)
                       + d * math.sin(2 * alpha))
        out.append(row)
    return out


def best_time(fn, repeat):
    """Shortest wall time of `repeat` calls, s (the least disturbed run on a shared machine)."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=400, help="grid points per axis (n x n evaluations)")
    parser.add_argument("--repeat", type=int, default=5, help="runs per method; the best is reported")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    n, points = args.n, args.n * args.n
    alpha, theta, rr = climbing.ALPHA_CRITICAL, climbing.THETA_PAPER, climbing.INTERFACE_PAPER
    d = np.linspace(*climbing.D_RANGE, n)
    leg = np.linspace(*climbing.L_RANGE, n)

    fast = climbing.surface(n=n)[2]
    slow = np.array(loop_surface(d.tolist(), leg.tolist(), alpha, theta, rr))
    assert np.allclose(fast, slow, rtol=0, atol=1e-12), "the two methods disagree"

    t_vec = best_time(lambda: climbing.surface(n=n), args.repeat)
    t_loop = best_time(lambda: loop_surface(d.tolist(), leg.tolist(), alpha, theta, rr), args.repeat)
    if args.json:
        print(json.dumps(stamped({"grid": n, "evaluations": points, "vectorised_s": t_vec, "loop_s": t_loop,
                                  "ratio": t_loop / t_vec})))
        return
    print(f"grid {n} x {n} = {points} climbing-height evaluations, best of {args.repeat}")
    print(f"vectorised surface : {t_vec * 1e3:9.3f} ms  {points / t_vec:14,.0f} evaluations/s")
    print(f"plain-Python loop  : {t_loop * 1e3:9.3f} ms  {points / t_loop:14,.0f} evaluations/s")
    print(f"ratio (vectorised / loop): {t_loop / t_vec:.1f} x")


if __name__ == "__main__":
    main()
