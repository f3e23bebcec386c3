#!/usr/bin/python3
"""Write a synthetic sweep archive (the real layout, data from known laws, NOT simulation
results) to try figures.py and draw_config.py without a sweep.

Usage: demo_archive.py OUT.h5 [--alphas 0.01,4] [--seeds 2] [--N 64]
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from sphero_analysis import synthetic  # noqa: E402


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("output")
    p.add_argument("--alphas", default="0.01,4", help="comma list (default 0.01,4)")
    p.add_argument("--seeds", type=int, default=2, help="seeds per state point (default 2)")
    p.add_argument("--N", type=int, default=64, help="particles of the final configurations")
    a = p.parse_args(argv)
    alphas = tuple(float(v) for v in a.alphas.split(","))
    tasks, phi_J = synthetic.demo_archive(a.output, alphas=alphas,
                                          seeds=tuple(range(1, a.seeds + 1)), N=a.N)
    print(f"{a.output}: {len(tasks['alpha'])} synthetic tasks; the law's phi_J: "
          + ", ".join(f"alpha {k:g}: {v:.4f}" for k, v in phi_J.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
