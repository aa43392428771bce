#!/usr/bin/env python3
"""Every law on flex1 and flex2 tuned alike: each to one common settling
time per arm (drake_flex.app.fair), then at that tuning nominal, with a
disturbance and with a 30% payload error in the law's model, and its
Pareto front of settling time against peak torque and peak deflection
(drake_flex.app.fair_report), through the sweep machinery (all cores; an
interrupted run resumes from OUT). ``--defaults``: every law at its
shipped defaults instead (drake_flex.app.compare: tunings compared, not
laws).

    python scripts/compare_laws.py [--arms flex1,flex2] [--laws pd,ct]
        [--target flex1=2.5] [--workers N] [--out results/comparison]
    python scripts/compare_laws.py --defaults [--duration S] ...

docs/comparison.md is this command's comparison.md.
"""

import argparse
import math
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
    ap.add_argument("--duration", type=float, metavar="S",
                    help="with --defaults: simulated time of each run [s] "
                    "(default 10)")
    ap.add_argument("--defaults", action="store_true",
                    help="every law at its shipped defaults, not tuned "
                    "alike")
    ap.add_argument("--target", action="append", default=[],
                    metavar="ARM=S", help="the common 2%% settling time on "
                    "an arm [s] (default flex1=2.5, flex2=5)")
    ap.add_argument("--workers", type=int, metavar="N",
                    help="worker processes (default: every core)")
    ap.add_argument("--out", default="results/comparison", metavar="DIR",
                    help="output folder (default results/comparison)")
    args = ap.parse_args(argv)
    from drake_flex import kinds
    from drake_flex.app import fair
    from drake_flex.app.outputs import write_text
    from drake_flex.app.run_folder import unwritable

    arms = [a for a in args.arms.split(",") if a]
    laws = [x for x in args.laws.split(",") if x] if args.laws else None
    problems = [f"--arms: {a!r} is not a flexible arm" for a in arms
                if a not in compare.ARMS]
    problems += [f"--laws: {x!r} is not a law ({', '.join(kinds.laws())}, "
                 f"{fair.EKF})" for x in laws or []
                 if x not in kinds.laws() and x != fair.EKF]
    if not arms:
        problems.append("--arms is empty")
    duration = 10.0 if args.duration is None else args.duration
    if not (duration > 0 and duration < 1e4):
        problems.append(f"--duration must be in (0, 1e4) s, got "
                        f"{duration:g}")
    if not args.defaults and args.duration is not None:
        problems.append("--duration is for --defaults; a tuned comparison "
                        "runs 2 t_s + 1 s (set --target)")
    targets = dict(fair.TARGETS)
    for text in args.target:
        arm, _, value = text.partition("=")
        try:
            seconds = float(value)
        except ValueError:
            seconds = math.nan
        if arm not in compare.ARMS or not 0.1 <= seconds <= 100:
            problems.append(f"--target must be ARM=S with ARM one of "
                            f"{', '.join(compare.ARMS)} and S in [0.1, 100] "
                            f"s, got {excerpt(text)}")
        else:
            targets[arm] = seconds
    for arm in arms if not args.defaults else []:
        knobs = ", ".join(fair.laws_for(arm))
        problems += [f"--laws: {x!r} has no tuning knob on {arm} ({knobs} "
                     "do)" for x in laws or [] if x in kinds.laws()
                     and x not in fair.laws_for(arm)]
    if args.workers is not None and args.workers < 1:
        problems.append(f"--workers must be >= 1, got {args.workers}")
    out = Path(args.out)
    why = unwritable(out, f"--out {excerpt(out)}")
    if why is not None:
        problems.append(why)
    if problems:
        print(f"compare_laws.py: error: {problems[0]}", file=sys.stderr)
        return 2
    from drake_flex.app import fair_report
    from drake_flex.app.progress import Progress
    from drake_flex.app.sweep import run_sweep

    start = time.monotonic()
    try:
        if args.defaults:
            jobs = compare.comparison_jobs(arms, laws, duration)
            records = run_sweep(jobs, "processes", args.workers, out,
                                progress=Progress(len(jobs), "compare"))
        else:
            tunings = {arm: fair.tune_all(
                arm, laws or fair.laws_for(arm), out / "tuning" / arm,
                args.workers, targets[arm]) for arm in arms}
            jobs = []
            for arm in arms:
                jobs += fair_report.jobs(arm, tunings[arm], targets[arm],
                                         len(jobs))
            records = run_sweep(jobs, "processes", args.workers, out,
                                progress=Progress(len(jobs), "compare"))
    except KeyboardInterrupt as err:
        print(f"compare_laws.py: interrupted; the runs done are kept in "
              f"{out}; the same command completes the rest",
              file=sys.stderr)
        return interrupts.exit_code(err)
    except ValueError as err:  # another sweep's folder, a lock
        print(f"compare_laws.py: error: {str(err).splitlines()[0]}",
              file=sys.stderr)
        return 2
    import io

    import matplotlib.pyplot as plt

    for arm in arms:
        fig = compare.figure(records, jobs, arm) if args.defaults else \
            fair_report.figure(records, jobs, arm, targets[arm])
        png = io.BytesIO()
        fig.savefig(png, format="png", dpi=100)
        plt.close(fig)
        write_text(out / f"comparison_{arm}.png", png.getvalue())
    wall = time.monotonic() - start
    command = " ".join(["python scripts/compare_laws.py"] + [
        f"--{name} {value}" for name, value in (
            ("arms", args.arms if args.arms != ",".join(compare.ARMS)
             else None), ("laws", args.laws)) if value]
        + [f"--target {t}" for t in args.target])
    text = compare.markdown(records, jobs, wall, duration) if args.defaults \
        else fair_report.markdown(tunings, targets, records, jobs, command)
    write_text(out / "comparison.md", text + "\n")
    print(f"wrote {out}/comparison.md and "
          + ", ".join(f"comparison_{a}.png" for a in arms))
    return 0


if __name__ == "__main__":
    sys.exit(main())
