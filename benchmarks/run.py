"""Run the benchmarks: a table of medians and side-by-side ratios, optionally as JSON.

    python -m benchmarks.run [--quick] [--json FILE] [--only NAME ...]
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time
from pathlib import Path

from benchmarks.harness import FORMAT_VERSION, run_cases, table

__all__ = ["main"]


def main(argv: list[str] | None = None) -> int:
    """Run the benchmarks, print the table and optionally write JSON."""
    parser = argparse.ArgumentParser(prog="python -m benchmarks.run", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="fewer repeats, smaller work")
    parser.add_argument("--json", type=Path, help="write the figures to this JSON file")
    parser.add_argument("--only", nargs="+", metavar="NAME", help="run only these cases")
    args = parser.parse_args(argv)
    started = time.perf_counter()
    results = run_cases(args.only, args.quick)
    print(table(results))
    wall = time.perf_counter() - started
    print(f"\n{len(results)} cases in {wall:.1f} s ({'quick' if args.quick else 'full'} mode)")
    if args.json:
        import numba
        import numpy

        payload = {
            "format": FORMAT_VERSION,
            "quick": args.quick,
            "wall_time_s": wall,
            "environment": {
                "python": sys.version.split()[0], "platform": platform.platform(),
                "machine": platform.machine(), "numpy": numpy.__version__,
                "numba": numba.__version__,
            },
            "cases": [m.__dict__ for m in results],
        }
        tmp = args.json.with_suffix(args.json.suffix + ".tmp")
        tmp.write_text(json.dumps(payload, indent=2, default=float), encoding="utf-8")
        tmp.replace(args.json)  # never leave a half-written file behind
    return 0


if __name__ == "__main__":
    sys.exit(main())
