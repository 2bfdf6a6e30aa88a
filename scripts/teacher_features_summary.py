#!/usr/bin/env python3
"""Summarises the runs of scripts/teacher_features.sh: OUT/<teacher>-<features>/seed-S/dagger.json
-> OUT/summary.json and OUT/summary.md (mean over seeds ± the half-width of its 95 % t interval)."""
import json
import math
import pathlib
import statistics
import sys

# Two-sided 95 % quantiles of Student's t by degrees of freedom (1..30).
T95 = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
       2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
       2.052, 2.048, 2.045, 2.042]


def interval(xs):
    xs = [x for x in xs if x is not None]
    if not xs:
        return None
    m = statistics.fmean(xs)
    if len(xs) < 2:
        return {"mean": m, "half_width": None, "n": len(xs)}
    t = T95[min(len(xs) - 1, len(T95)) - 1]
    return {"mean": m, "half_width": t * statistics.stdev(xs) / math.sqrt(len(xs)), "n": len(xs)}


def fmt(i, digits=2):
    if i is None:
        return "–"
    hw = "" if i["half_width"] is None else f" ± {i['half_width']:.{digits}f}"
    return f"{i['mean']:.{digits}f}{hw}"


def main(out):
    out = pathlib.Path(out)
    cells = []
    for cell in sorted(p for p in out.iterdir() if p.is_dir() and "-" in p.name):
        runs = [json.loads(f.read_text()) for f in sorted(cell.glob("seed-*/dagger.json"))]
        if not runs:
            continue
        teacher, features = runs[0]["teacher"], runs[0]["features"]
        rounds = len(runs[0]["rounds"])
        last = [r["rounds"][-1]["validation"] for r in runs]
        cells.append({
            "teacher": teacher, "features": features, "seeds": [r["seed"] for r in runs],
            "tr_by_round": [interval([r["rounds"][k]["validation"]["tr"] for r in runs]) for k in range(rounds)],
            "collisions": sum(v["collisions"] for v in last), "loops": sum(v["loops"] for v in last),
            "step_limits": sum(v["step_limits"] for v in last), "episodes": sum(v["episodes"] for v in last),
            "distilled_tr": interval([r["distilled"]["tr"] for r in runs]),
            "distilled_us_per_step": interval([r["distilled"]["us_per_step"] for r in runs]),
            "big_us_per_step": interval([r["distilled"]["big_us_per_step"] for r in runs]),
        })
    (out / "summary.json").write_text(json.dumps(cells, indent=1) + "\n")
    lines = ["| teacher | features | seeds | TR BC (round 0) | TR final round | collisions / loops / step limits "
             "(all seeds) | model µs/step | distilled TR | distilled µs/step |",
             "|---|---|---:|---:|---:|---|---:|---:|---:|"]
    for c in cells:
        lines.append(f"| {c['teacher']} | {c['features']} | {len(c['seeds'])} | {fmt(c['tr_by_round'][0])} | "
                     f"**{fmt(c['tr_by_round'][-1])}** | {c['collisions']} / {c['loops']} / {c['step_limits']} "
                     f"of {c['episodes']} | {fmt(c['big_us_per_step'])} | {fmt(c['distilled_tr'])} | "
                     f"{fmt(c['distilled_us_per_step'])} |")
    (out / "summary.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
