#!/usr/bin/python3
"""Charts of dfcouple benchmark results (the JSON-line format of docs/bench.md).

    /usr/bin/python3 scripts/plot_bench.py <results.jsonl>... [--out docs/img]

For every benchmark found in the files (the "bench" field of each line):

  <bench>_error_vs_time.png  when some line has a numeric "error": relative
                             error against loop_s, log-log, one series per
                             (code, case family), each point labelled with the
                             swept value (the case minus its family prefix);
  <bench>_rate.png           when some line has a numeric "rate": rate against
                             n per (code, family) when n varies, or one bar per
                             case when every line has the same n; "ratio" lines
                             (our rate over a peer's) get a second panel.
  dem_impact.png             for bench dem_impact only: error against steps
                             per impact (the cost), log-log, normal and oblique
                             impacts in two panels, labelled with the safety
                             factor.

A case's family is its "family" field, or else its "case" minus the last
"_"-separated token. Lines of code "ratio" never enter the error chart or the
rate panel (their rate is dimensionless). Uses matplotlib's Agg backend; needs
Debian's python3-matplotlib, hence /usr/bin/python3.
"""

import argparse
import json
import math
import os
import sys
from collections import OrderedDict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MARKERS = ["o", "s", "^", "D", "v", "P", "X", "<", ">", "*"]
LINESTYLES = ["-", "--", ":", "-."]


def number(x):
    """x when it is a finite JSON number (not a bool), else None."""
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        return None
    return float(x) if math.isfinite(x) else None


def load(paths):
    """{bench: [record, ...]} in file order; stops on a malformed line."""
    benches = OrderedDict()
    for path in paths:
        with open(path, encoding="utf-8") as f:
            for lineno, line in enumerate(f, 1):
                line = line.strip()
                if not line:
                    continue
                try:
                    rec = json.loads(line)
                except json.JSONDecodeError as e:
                    sys.exit(f"plot_bench.py: {path}:{lineno}: not JSON: {e}")
                if isinstance(rec, dict) and "bench" not in rec and rec and all(k.startswith("ratio_vs_") for k in rec):
                    continue  # a summary line such as dem_dense's last {"ratio_vs_lammps_40k": R}
                if not isinstance(rec, dict) or not isinstance(rec.get("bench"), str):
                    sys.exit(f'plot_bench.py: {path}:{lineno}: not an object with a "bench" string')
                benches.setdefault(rec["bench"], []).append(rec)
    return benches


def family(rec):
    fam = rec.get("family")
    if isinstance(fam, str) and fam:
        return fam
    case = str(rec.get("case", ""))
    return case.rsplit("_", 1)[0] if "_" in case else case


def point_label(rec):
    """The swept value of a case: its name minus the family prefix."""
    case, fam = str(rec.get("case", "")), family(rec)
    if case.startswith(fam + "_"):
        return case[len(fam) + 1:]
    return "" if case == fam else case


def series(records, xkey, ykey):
    """OrderedDict {(code, family): [(x, y, rec), ...] sorted by x}, finite x, y > 0."""
    out = OrderedDict()
    for rec in records:
        x, y = number(rec.get(xkey)), number(rec.get(ykey))
        if x is None or y is None or x <= 0 or y <= 0:
            continue
        out.setdefault((str(rec.get("code", "?")), family(rec)), []).append((x, y, rec))
    for pts in out.values():
        pts.sort(key=lambda p: p[0])
    return out


def styles(keys):
    """A colour per family, a marker and a line style per code, in order of appearance."""
    codes = list(OrderedDict.fromkeys(k[0] for k in keys))
    fams = list(OrderedDict.fromkeys(k[1] for k in keys))
    cmap = plt.get_cmap("tab10")
    colour = {f: cmap(i % 10) for i, f in enumerate(fams)}
    marker = {c: MARKERS[i % len(MARKERS)] for i, c in enumerate(codes)}
    line = {c: LINESTYLES[i % len(LINESTYLES)] for i, c in enumerate(codes)}
    return colour, marker, line


def series_label(key, keys):
    code, fam = key
    return fam if len({k[0] for k in keys}) == 1 else f"{code}: {fam}"


def plot_error(bench, records, out_dir, labels):
    recs = [r for r in records if r.get("code") != "ratio"]
    with_error = [r for r in recs if number(r.get("error")) is not None]
    if not with_error:
        return None
    dropped = [r for r in with_error if number(r["error"]) <= 0 or not (number(r.get("loop_s")) or 0) > 0]
    for r in dropped:
        print(f"plot_bench.py: {bench}: {r.get('case')}: error {r.get('error')}, loop_s {r.get('loop_s')} "
              "cannot go on a log scale; left out", file=sys.stderr)
    ser = series(with_error, "loop_s", "error")
    if not ser:
        return None
    colour, marker, line = styles(ser.keys())
    fig, ax = plt.subplots(figsize=(7.5, 5.2))
    for key, pts in ser.items():
        xs, ys = [p[0] for p in pts], [p[1] for p in pts]
        ax.plot(xs, ys, marker=marker[key[0]], ls=line[key[0]], color=colour[key[1]], lw=1.2, ms=5,
                label=series_label(key, list(ser.keys())))
        if labels:
            for x, y, rec in pts:
                text = point_label(rec)
                if text:
                    ax.annotate(text, (x, y), textcoords="offset points", xytext=(4, 3), fontsize=6.5,
                                color=colour[key[1]], alpha=0.9)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("loop time, loop_s (s)")
    ax.set_ylabel("relative error")
    ax.set_title(f"{bench}: error against loop time")
    ax.grid(True, which="major", alpha=0.45)
    ax.grid(True, which="minor", alpha=0.15)
    ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    path = os.path.join(out_dir, f"{bench}_error_vs_time.png")
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def bar_panel(ax, recs, xlabel):
    """One horizontal bar per record, grouped by family in order of appearance; the
    colour tells the code apart (or the family, when there is one code), and each
    bar carries its value. A linear axis: a bar's length is its value."""
    order = list(OrderedDict.fromkeys(family(r) for r in recs))
    recs = sorted(recs, key=lambda r: order.index(family(r)))  # stable: keeps the file order within a family
    codes = list(OrderedDict.fromkeys(str(r.get("code", "?")) for r in recs))
    by_code = len(codes) > 1
    keys = codes if by_code else order
    cmap = plt.get_cmap("tab10")
    colour = {k: cmap(i % 10) for i, k in enumerate(keys)}
    ys = list(range(len(recs)))
    vals = [number(r["rate"]) for r in recs]
    ax.barh(ys, vals, height=0.75,
            color=[colour[str(r.get("code", "?")) if by_code else family(r)] for r in recs])
    ax.set_yticks(ys)
    ax.set_yticklabels([f"{r.get('code')}: {r.get('case')}" if by_code else str(r.get("case", "")) for r in recs],
                       fontsize=7)
    ax.invert_yaxis()
    ax.set_xlim(0, 1.15 * max(vals))
    for y, v in zip(ys, vals):
        ax.text(v, y, f" {v:.3g}", va="center", ha="left", fontsize=6.5)
    ax.set_xlabel(xlabel)
    ax.grid(True, axis="x", alpha=0.3)
    for i in range(1, len(recs)):  # a thin line between families
        if family(recs[i]) != family(recs[i - 1]):
            ax.axhline(i - 0.5, color="0.6", lw=0.6)
    if by_code:
        handles = [plt.Rectangle((0, 0), 1, 1, color=colour[c]) for c in codes]
        ax.legend(handles, codes, fontsize=8, loc="lower right")


def line_panel(ax, recs, ylabel, logy=True):
    ser = series(recs, "n", "rate")
    colour, marker, line = styles(ser.keys())
    for key, pts in ser.items():
        ax.plot([p[0] for p in pts], [p[1] for p in pts], marker=marker[key[0]], ls=line[key[0]],
                color=colour[key[1]], lw=1.2, ms=5, label=series_label(key, list(ser.keys())))
    ax.set_xscale("log")
    if logy:
        ax.set_yscale("log")
    elif ser:
        ax.set_ylim(0, 1.1 * max(p[1] for pts in ser.values() for p in pts))
    ax.set_xlabel("problem size n")
    ax.set_ylabel(ylabel)
    ax.grid(True, which="major", alpha=0.45)
    ax.grid(True, which="minor", alpha=0.15)
    if ser:
        ax.legend(fontsize=8, loc="best")


def plot_rate(bench, records, out_dir):
    ok = [r for r in records if (number(r.get("rate")) or 0) > 0 and number(r.get("n")) is not None]
    rates = [r for r in ok if r.get("code") != "ratio"]
    ratios = [r for r in ok if r.get("code") == "ratio"]
    if not rates and not ratios:
        return None
    one_n = len({number(r["n"]) for r in ok}) == 1
    panels = [p for p in (rates, ratios) if p]
    if one_n:
        heights = [max(2.0, 0.22 * len(p) + 1.0) for p in panels]
        fig, axes = plt.subplots(len(panels), 1, figsize=(7.5, sum(heights)),
                                 gridspec_kw={"height_ratios": heights}, squeeze=False)
    else:
        fig, axes = plt.subplots(1, len(panels), figsize=(6.5 * len(panels), 5.0), squeeze=False)
    axes = list(axes.flat)
    k = 0
    n_text = ""
    if rates:
        if one_n:
            n_text = f" (n = {rates[0]['n']:g})" if isinstance(rates[0]["n"], float) else f" (n = {rates[0]['n']})"
            bar_panel(axes[k], rates, "rate = n * steps / loop_s (1/s)")
        else:
            line_panel(axes[k], rates, "rate = n * steps / loop_s (1/s)")
        axes[k].set_title(f"{bench}: rate{n_text}")
        k += 1
    if ratios:
        if one_n:
            bar_panel(axes[k], ratios, "dfcouple rate / peer rate (same run)")
            axes[k].axvline(1.0, color="k", lw=0.8)
        else:
            line_panel(axes[k], ratios, "dfcouple rate / peer rate (same run)", logy=False)
            axes[k].axhline(1.0, color="k", lw=0.8)
        axes[k].set_title(f"{bench}: rate ratio")
    fig.tight_layout()
    path = os.path.join(out_dir, f"{bench}_rate.png")
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def plot_dem_impact(records, out_dir):
    """dem_impact.png: error against cost (steps per impact), log-log, one series per
    impact family; left panel the normal impacts (restitution error), right panel the
    oblique impact (rebound v_t and omega error); each point labelled with its safety factor."""
    recs = [r for r in records if number(r.get("error")) is not None and number(r.get("steps"))]
    if not recs:
        return None
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.8), sharey=True)
    panels = [("normal", axes[0], "normal impact: |e / e_exact - 1|"),
              ("oblique", axes[1], "oblique, gross sliding: max(v_t', omega') error")]
    cmap = plt.get_cmap("tab10")
    for prefix, ax, title in panels:
        fams = list(OrderedDict.fromkeys(family(r) for r in recs if family(r).startswith(prefix)))
        for i, fam in enumerate(fams):
            pts = sorted((number(r["steps"]), number(r["error"]), r.get("safety")) for r in recs
                         if family(r) == fam and number(r["error"]) > 0)
            if not pts:
                continue
            ax.plot([p[0] for p in pts], [p[1] for p in pts], marker=MARKERS[i % len(MARKERS)], color=cmap(i % 10),
                    lw=1.2, ms=4.5, label=fam)
            for x, y, f in pts:
                ax.annotate(f"{f:g}", (x, y), textcoords="offset points", xytext=(3, 2), fontsize=6,
                            color=cmap(i % 10), alpha=0.85)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("cost: steps per impact")
        ax.set_title(title, fontsize=10)
        ax.grid(True, which="major", alpha=0.45)
        ax.grid(True, which="minor", alpha=0.15)
        ax.legend(fontsize=7, loc="best")
    axes[0].set_ylabel("relative error (mean over 8 contact-onset phases)")
    fig.suptitle("dem_impact: error against cost; labels = safety factor f (dt = f critical_dt)", fontsize=10)
    fig.tight_layout()
    path = os.path.join(out_dir, "dem_impact.png")
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def plot_fdm_prandtl(records, out_dir):
    """fdm_prandtl.png: |q_ult / ((2 + pi) c_u) - 1| against wall_s, log-log, one series
    per family (physical masses, mass scaled, ...); each point labelled with the zones
    across the half footing."""
    recs = [r for r in records if (number(r.get("error")) or 0) > 0 and (number(r.get("wall_s")) or 0) > 0]
    if not recs:
        return None
    fig, ax = plt.subplots(figsize=(7.5, 5.2))
    cmap = plt.get_cmap("tab10")
    for i, fam in enumerate(OrderedDict.fromkeys(family(r) for r in recs)):
        pts = sorted((number(r["wall_s"]), number(r["error"]), r.get("zones_footing")) for r in recs
                     if family(r) == fam)
        ax.plot([p[0] for p in pts], [p[1] for p in pts], marker=MARKERS[i % len(MARKERS)], color=cmap(i % 10),
                lw=1.2, ms=5, label=fam)
        for x, y, nf in pts:
            ax.annotate(f"{nf}", (x, y), textcoords="offset points", xytext=(4, 3), fontsize=7, color=cmap(i % 10))
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("wall time, wall_s (s)")
    ax.set_ylabel("|q_ult / ((2 + pi) c_u) - 1|")
    ax.set_title("fdm_prandtl: smooth strip footing, error against wall time\n"
                 "(labels: zones across the half footing)", fontsize=10)
    ax.grid(True, which="major", alpha=0.45)
    ax.grid(True, which="minor", alpha=0.15)
    ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    path = os.path.join(out_dir, "fdm_prandtl.png")
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("results", nargs="+", help="bench/results/<bench>.jsonl files")
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "img"),
                    help="output directory (default: docs/img of this repository)")
    ap.add_argument("--no-labels", action="store_true", help="no swept-value labels on the error chart")
    args = ap.parse_args(argv)

    benches = load(args.results)
    if not benches:
        sys.exit("plot_bench.py: no result lines in " + ", ".join(args.results))
    os.makedirs(args.out, exist_ok=True)
    for bench, records in benches.items():
        paths = [plot_error(bench, records, args.out, not args.no_labels), plot_rate(bench, records, args.out)]
        if bench == "dem_impact":
            paths.append(plot_dem_impact(records, args.out))
        if bench == "fdm_prandtl":
            paths.append(plot_fdm_prandtl(records, args.out))
        for path in paths:
            if path:
                rel = os.path.relpath(path)
                print(f"plot_bench.py: wrote {path if rel.startswith('..') else rel}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
