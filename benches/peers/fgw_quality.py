#!/usr/bin/env python3
"""Fresh instances for `greedy` against POT's fused Gromov-Wasserstein, beyond the committed
fixtures (run from the repository root):

    python3 benches/peers/fgw_quality.py [--sizes 300] [--instances 16] [--seed 777] \
        [--out target/fgw-quality.json]
    cargo run --release -p caustic-benches --example fgw_quality target/fgw-quality.json

Per size, `--instances` point-set pairs: three quarters caustic-like (a ring caustic onto
another sample of it, rotated, scaled by 0.7-1 and shifted), the rest uniform in [-1, 1]^2.
For each pair and each of beta in {4e-4, 4e-3} x norm in {frobenius, squared}, POT's FGW
permutation exactly as the fixtures make it (reweighted for the norm, rounded by a LAP:
`fgw_perm` of caustic-assign/fixtures/make_fixtures.py, imported from there), its energy
and POT's seconds. The Rust example runs `greedy` on the same pairs and compares.
"""
import argparse
import importlib.util
import json
import os
import sys
import time

# A sibling of this file is called ot.py: keep `import ot` from importing it instead of POT.
_here = os.path.dirname(os.path.abspath(__file__))
sys.path = [p for p in sys.path if os.path.abspath(p or os.curdir) != _here]

import numpy as np  # noqa: E402

_spec = importlib.util.spec_from_file_location(
    "make_fixtures", os.path.join(_here, "..", "..", "caustic-assign", "fixtures", "make_fixtures.py"))
fixtures = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(fixtures)


def instance(m, kind, rng):
    if kind == "caustic":
        a = fixtures.ring_caustic(m, rng)
        th = rng.uniform(0, 2 * np.pi)
        rot = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]]) * rng.uniform(0.7, 1.0)
        b = fixtures.ring_caustic(m, rng) @ rot + rng.uniform(-0.2, 0.2, 2)
    else:
        a = rng.uniform(-1, 1, (m, 2))
        b = rng.uniform(-1, 1, (m, 2))
    return a, b


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="300")
    ap.add_argument("--instances", type=int, default=16)
    ap.add_argument("--seed", type=int, default=777)
    ap.add_argument("--out", default="target/fgw-quality.json")
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    cases = []
    for m in [int(s) for s in args.sizes.split(",")]:
        for k in range(args.instances):
            kind = "caustic" if k < (3 * args.instances + 3) // 4 else "uniform"
            a, b = instance(m, kind, rng)
            case = {"m": m, "kind": kind, "source": a.tolist(), "target": b.tolist(), "energies": []}
            for beta in [4e-4, 4e-3]:
                for norm in ["frobenius", "squared"]:
                    t = time.perf_counter()
                    perm = fixtures.fgw_perm(a, b, beta, norm)
                    secs = time.perf_counter() - t
                    case["energies"].append({
                        "beta": beta, "norm": norm, "fgw_perm": [int(x) for x in perm],
                        "fgw_energy": fixtures.energy(a, b, perm, beta, norm), "fgw_seconds": secs,
                    })
            cases.append(case)
            print(f"m = {m}, instance {k} ({kind})", file=sys.stderr)
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    with open(args.out, "w") as fh:
        json.dump({"generator": "benches/peers/fgw_quality.py", "seed": args.seed, "cases": cases}, fh)
    print(f"wrote {args.out}: {len(cases)} pairs")


if __name__ == "__main__":
    main()
