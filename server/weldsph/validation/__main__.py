"""python -m weldsph.validation [--case NAME ...] [--quick] [--backend cpu|cuda|all] [--out DIR]

Runs the validation cases at several spacings and time-step settings and the stability matrix
(case name "stability", or --no-stability), and writes report.md, results.json and one PNG per
case under --out (default validation/out)."""

from __future__ import annotations

import argparse
import sys

from . import cases, stability
from .report import write_report
from .study import resolve_backends, run_study


def main(argv=None) -> int:
    names = list(cases.CASES)
    p = argparse.ArgumentParser(prog="python -m weldsph.validation", description=__doc__.split("\n\n")[1])
    p.add_argument("--case", action="append", default=None,
                   help=f"case to run (repeatable): {', '.join(names)}, stability, or a stability case "
                        f"({', '.join(stability.CASES)}); default: all")
    p.add_argument("--quick", action="store_true", help="coarse spacings and short runs (~1-2 min on CPU)")
    p.add_argument("--backend", default="all", choices=("cpu", "cuda", "all"))
    p.add_argument("--out", default="validation/out")
    p.add_argument("--no-stability", action="store_true", help="skip the stability matrix")
    p.add_argument("--no-progress", action="store_true")
    a = p.parse_args(argv)
    chosen = a.case or names + ["stability"]
    unknown = [c for c in chosen if c not in names and c != "stability" and c not in stability.CASES]
    if unknown:
        p.error(f"unknown case {unknown[0]!r} (known: {', '.join(names + ['stability'] + list(stability.CASES))})")
    run_cases = [c for c in names if c in chosen]
    stab = [] if a.no_stability else (list(stability.CASES) if "stability" in chosen
                                      else [c for c in stability.CASES if c in chosen])
    backends = resolve_backends(a.backend)
    results = run_study(run_cases, backends, a.quick, stab, progress=not a.no_progress)
    files = write_report(results, a.out)
    print(f"wrote {files['report']}, {files['json']} and {len(files['plots'])} plots "
          f"({results['wall_s']:.1f} s)")
    bad = [r for c in results["cases"] for r in c["rows"] if r.get("outcome") == "failed"]
    bad += [r for r in results["stability"] if r.get("outcome") == "crashed"]
    for r in bad:
        print(f"FAILED: {r.get('name', '')} {r.get('setting', '')} {r.get('reason', '')}", file=sys.stderr)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
