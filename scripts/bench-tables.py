#!/usr/bin/python3
"""The Markdown tables of README.md "Benchmarks" and docs/benchmarks.md from one
`pathsafe-bench --json` file, so that no figure of them is typed in.

    /usr/bin/python3 scripts/bench-tables.py bench.json [--readme | --docs]
"""
import argparse
import json
import sys

SOLVERS = ["closed-form", "native", "glpk-simplex", "glpk-interior", "nlopt", "ipopt"]
README_SOLVERS = ["closed-form", "native", "glpk-simplex", "nlopt", "ipopt"]
ROBOT = {"irb140": "IRB 140", "iiwa14": "iiwa 7-DOF"}
CASES = [  # (robot, formulation, task, criterion, label)
    ("irb140", "eq14", "joint", "rows", "eq. 14, IRB 140"),
    ("irb140", "eq12", "pose", "rows", "eq. 12, IRB 140 pose"),
    ("irb140", "eq11", "pose", "rows", "eq. 11, IRB 140 pose"),
    ("irb140", "eq11", "position", "rows", "eq. 11, IRB 140 position"),
    ("irb140", "exact", "joint", "rows", "exact, IRB 140"),
    ("iiwa14", "eq14", "joint", "rows", "eq. 14, iiwa 7-DOF"),
    ("iiwa14", "eq11", "pose", "rows", "eq. 11, iiwa 7-DOF pose"),
    ("iiwa14", "exact", "joint", "rows", "exact, iiwa 7-DOF"),
]


def us(x):
    """Three significant figures, thin-space thousands."""
    if x is None:
        return "–"
    if x >= 1000:
        return f"{x:,.0f}".replace(",", " ")
    if x >= 100:
        return f"{x:.0f}"
    if x >= 10:
        return f"{x:.1f}"
    return f"{x:.2f}"


def by_case(bench):
    table = {}
    for r in bench["results"]:
        if r["capsules"] != 15 or r["capsule_rule"] != "nearest":
            continue
        table.setdefault((r["robot"], r["formulation"], r["task"], r["criterion"]), {})[r["solver"]] = r
    return table


def case_floor(row):
    """The kernel floor timed just before the row's closed-form (else native) case: its target's."""
    for s in ("closed-form", "native"):
        if row.get(s) is not None and row[s].get("kernel_floor_us"):
            return row[s]["kernel_floor_us"]
    return None


def cell(r, with_p99=True, full_samples=None):
    """Median (p99); with full_samples, [n=…] for a case cut short and {x% opt}."""
    if r is None:
        return "–"
    text = us(r["median_us"]) + (f" ({us(r['p99_us'])})" if with_p99 else "")
    notes = full_samples is not None
    if notes and r["samples"] < full_samples:
        text += f" [n={r['samples']}]"
    if notes and r["optimal_share"] < 0.995:
        text += f" {{{100 * r['optimal_share']:.0f}% opt}}"
    return text


def readme_cycles(bench):
    table = by_case(bench)
    out = ["| case | " + " | ".join(README_SOLVERS) + " | kernel floor (beside it) |",
           "|---|" + "---:|" * (len(README_SOLVERS) + 1)]
    for robot, f, task, crit, label in CASES:
        row = table.get((robot, f, task, crit), {})
        if not row or (f == "eq14" and robot == "iiwa14"):
            continue
        if f == "exact":
            label += " (native: certified)"
        cells = [cell(row.get(s), s in ("closed-form", "native", "glpk-simplex")) for s in README_SOLVERS]
        out.append(f"| {label} | " + " | ".join(cells) + f" | {us(case_floor(row))} |")
    return "\n".join(out)


def docs_cycles(bench):
    table, full = by_case(bench), bench["settings"]["main"]["max_timed_cycles"]
    out = ["| case (15 capsules) | " + " | ".join(SOLVERS) + " |", "|---|" + "---:|" * len(SOLVERS)]
    for key in CASES:
        row = table.get(key[:4], {})
        if row:
            out.append(f"| {key[4]} | " + " | ".join(cell(row.get(s), True, full) for s in SOLVERS) + " |")
    return "\n".join(out)


def docs_sweeps(bench):
    series = {}
    for s in bench["sweeps"]:
        name = "kernel floor" if s["solver"].startswith("kernel") else f"{s['formulation']} {s['solver']}"
        series.setdefault(name, {})[s["kind"]] = s

    def fit(s):
        if s is None or s["fitted_exponent"] is None:
            return ["(6 DOF only)", "", ""]
        over = s["first_size_over_budget_median"]
        at = s.get("fitted_size_at_budget")
        where = str(over) if over is not None else ("– (fit: %d)" % at if at and at < 1e5 else "–")
        last = s["points"][-1]
        end = us(last["median_us"]) + " µs"
        full = {"capsules": 256, "dof": 48}[s["kind"]]
        if last["size"] != full:
            end = f"stopped at {last['size']}"
        return [f"{s['fitted_exponent']:.2f}", where, end]

    out = ["| series | capsules: b | median > 4 ms from | at 256 capsules | dof: b | median > 4 ms from | at 48 joints |",
           "|---|---:|---:|---:|---:|---:|---:|"]
    for name, kinds in series.items():
        out.append(f"| {name} | " + " | ".join(fit(kinds.get("capsules")) + fit(kinds.get("dof"))) + " |")
    return "\n".join(out)


def targets(bench):
    out = ["| target | required | measured | |", "|---|---|---|---|"]
    for t in bench["targets"]:
        req = f"{t['comparison']} {t['required']:g}"
        out.append(f"| {t['name']} | {req} | {t['measured']:.3g} ({t['detail']}) | {'PASS' if t['pass'] else 'MISS'} |")
    return "\n".join(out)


def machine(bench):
    m = bench["machine"]
    return (f"{m['cpu_model']}, {m['logical_cpus']} logical CPUs, {m['compiler']}, {m['build_type']}; "
            f"load average {m['load_average_start']} at the start, {m['load_average_end']} at the end; "
            f"{bench['elapsed_s']:.0f} s")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("json")
    parser.add_argument("--readme", action="store_true", help="only README.md's cycle table")
    parser.add_argument("--docs", action="store_true", help="only docs/benchmarks.md's tables")
    args = parser.parse_args()
    try:
        with open(args.json) as f:
            bench = json.load(f)
        parts = [("machine", machine(bench))]
        if not args.docs:
            parts.append(("README: median (p99) µs per cycle", readme_cycles(bench)))
        if not args.readme:
            parts += [("docs: cycles", docs_cycles(bench)), ("docs: sweeps", docs_sweeps(bench))]
        parts.append(("targets", targets(bench)))
    except (OSError, ValueError, KeyError, TypeError) as e:
        print(f"bench-tables: {args.json}: {e}", file=sys.stderr)
        return 2
    for title, text in parts:
        print(f"<!-- {title} -->\n{text}\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
