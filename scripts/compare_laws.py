#!/usr/bin/env python3
"""Every law on flex1 and flex2 for the same move, nominal, with a
disturbance and with a 30% payload error in the law's model: one table
and one figure per arm (drake_flex.app.compare), through the sweep machinery
(all cores; an interrupted run resumes from OUT/runs).

    python scripts/compare_laws.py [--arms flex1,flex2] [--laws pd,ct]
        [--duration S] [--workers N] [--out results/comparison]

docs/comparison.md is this command's comparison.md.
"""

import argparse
from pathlib import Path
import sys
import time

from drake_flex.base import interrupts
from drake_flex.base.errors import excerpt


@interrupts.entry_point("compare_laws.py")
def main(argv=None) -> int:
    from drake_flex.app import compare

    ap = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0].replace("\n", " "))
    ap.add_argument("--arms", default=",".join(compare.ARMS),
                    help="comma-separated arms (default flex1,flex2)")
    ap.add_argument("--laws", help="comma-separated laws (default: every "
                    "law that runs on the arm)")
    ap.add_argument("--duration", type=float, default=10.0, metavar="S",
                    help="simulated time of each run [s] (default 10)")
    ap.add_argument("--workers", type=int, metavar="N",
                    help="worker processes (default: every core)")
    ap.add_argument("--out", default="results/comparison", metavar="DIR",
                    help="output folder (default results/comparison)")
    args = ap.parse_args(argv)
    from drake_flex import kinds
    from drake_flex.app.outputs import write_text
    from drake_flex.app.run_folder import unwritable

    arms = [a for a in args.arms.split(",") if a]
    laws = [x for x in args.laws.split(",") if x] if args.laws else None
    problems = [f"--arms: {a!r} is not a flexible arm" for a in arms
                if a not in compare.ARMS]
    problems += [f"--laws: {x!r} is not a law ({', '.join(kinds.laws())})"
                 for x in laws or [] if x not in kinds.laws()]
    if not arms:
        problems.append("--arms is empty")
    if not (args.duration > 0 and args.duration < 1e4):
        problems.append(f"--duration must be in (0, 1e4) s, got "
                        f"{args.duration:g}")
    if args.workers is not None and args.workers < 1:
        problems.append(f"--workers must be >= 1, got {args.workers}")
    out = Path(args.out)
    why = unwritable(out, f"--out {excerpt(out)}")
    if why is not None:
        problems.append(why)
    if problems:
        print(f"compare_laws.py: error: {problems[0]}", file=sys.stderr)
        return 2
    from drake_flex.app.progress import Progress
    from drake_flex.app.sweep import run_sweep

    jobs = compare.comparison_jobs(arms, laws, args.duration)
    start = time.monotonic()
    try:
        records = run_sweep(jobs, "processes", args.workers, out,
                            progress=Progress(len(jobs), "compare"))
    except KeyboardInterrupt as err:
        kept = len(list((out / "runs").glob("*.json")))
        print(f"compare_laws.py: interrupted; {kept} of {len(jobs)} runs "
              f"kept in {out}/runs; the same command completes the rest",
              file=sys.stderr)
        return interrupts.exit_code(err)
    except ValueError as err:  # another sweep's folder, a lock
        print(f"compare_laws.py: error: {str(err).splitlines()[0]}",
              file=sys.stderr)
        return 2
    import io

    import matplotlib.pyplot as plt

    for arm in arms:
        fig = compare.figure(records, jobs, arm)
        png = io.BytesIO()
        fig.savefig(png, format="png", dpi=100)
        plt.close(fig)
        write_text(out / f"comparison_{arm}.png", png.getvalue())
    write_text(out / "comparison.md",
               compare.markdown(records, jobs, time.monotonic() - start,
                                args.duration) + "\n")
    print(f"wrote {out}/comparison.md and "
          + ", ".join(f"comparison_{a}.png" for a in arms))
    return 0


if __name__ == "__main__":
    sys.exit(main())
