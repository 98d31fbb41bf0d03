#!/usr/bin/python3
"""Charts of dfcouple benchmark results (the JSON-line format of docs/bench.md).

    /usr/bin/python3 scripts/plot_bench.py <results.jsonl>... [--out docs/img]

For every benchmark found in the files (the "bench" field of each line):

  <bench>_error_vs_time.png  when some line has a numeric "error": relative
                             error against loop_s, log-log, one panel per scene
                             (pareto_group), one series per (code, case family),
                             faded; the panel's Pareto front (the points no other
                             point beats in both error and loop_s) as a black step
                             line through its points, which carry their swept
                             value; the cheapest point within 1 % starred;
  <bench>_rate.png           when some line has a numeric "rate": rate against
                             n per (code, family) when n varies, or one bar per
                             case when every line has the same n; "ratio" lines
                             (our rate over a peer's) get a second panel.
  dem_impact.png             for bench dem_impact only: error against steps
                             per impact (the cost), log-log, normal and oblique
                             impacts in two panels, labelled with the safety
                             factor.

Besides the charts, the fronts go to pareto.json beside the first results file
(--pareto to choose; merged: benches not given keep their entries): per bench and
scene the front, the cheapest setting within 1 % error and the lowest error, each
with its case, error, loop_s and wall_s; pareto.md beside it holds the same as a
markdown table (--markdown prints it).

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
                if (isinstance(rec, dict) and "bench" not in rec and any(k.startswith("ratio_vs_") for k in rec)
                        and all(k.startswith("ratio_vs_") or k == "quick" for k in rec)):
                    continue  # a summary line such as dem_dense's last {"ratio_vs_lammps_40k": R}, "quick" in a quick set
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


# ------------------------------------------------------------------ Pareto fronts

TIME_KEY = "loop_s"  # the cost of a setting on every error chart and front: its stepping loop
WITHIN = 0.01        # "within 1 %": error <= 0.01


# Benches whose "error" is not a setting's accuracy against its cost: minimal_set's is the
# difference between the full and the minimal policy set (an identity check), stability's
# the locking of a discretization (plot_stability.py draws it). They get no error chart
# and no front.
NO_FRONT = {"minimal_set", "stability"}


def pareto_group(bench, rec):
    """The scene a line's error belongs to: a front only compares settings of one scene
    with one error measure. A line's "scene" field when it has one; else the coupler's
    two problems (low_mode, impulse: the family minus its _n<substeps>), dem_impact's
    impact families (the _plain variant, timing correction off, is a setting of the
    same impact), and for every other bench the bench itself."""
    sc = rec.get("scene")
    if isinstance(sc, str) and sc:
        return sc
    fam = family(rec)
    if bench == "coupler":
        return fam.split("_n", 1)[0]
    if bench == "dem_impact":
        return fam[: -len("_plain")] if fam.endswith("_plain") else fam
    return bench


def pareto_front(points):
    """The points (time, error, rec) that no other point beats in both: sorted by time,
    each with a lower error than every cheaper one (ties in time: the lower error)."""
    front, best = [], math.inf
    for p in sorted(points, key=lambda p: (p[0], p[1])):
        if p[1] < best:
            front.append(p)
            best = p[1]
    return front


def error_points(records):
    """(time, error, rec) of the lines with a numeric error >= 0 and a time > 0 (no ratio lines)."""
    out = []
    for r in records:
        if r.get("code") == "ratio":
            continue
        t, e = number(r.get(TIME_KEY)), number(r.get("error"))
        if t is not None and e is not None and t > 0 and e >= 0:
            out.append((t, e, r))
    return out


def point_summary(p):
    t, e, r = p
    return {"case": r.get("case"), "code": r.get("code"), "error": e, TIME_KEY: t, "wall_s": number(r.get("wall_s")),
            "n": r.get("n"), "steps": r.get("steps")}


def pareto_summary(bench, records):
    """{group: {...}} for one bench: its front, the cheapest setting within 1 % and the
    lowest error, from the lines with an error."""
    groups = OrderedDict()
    for p in error_points(records):
        groups.setdefault(pareto_group(bench, p[2]), []).append(p)
    out = OrderedDict()
    for g, pts in groups.items():
        front = pareto_front(pts)
        within = [p for p in pts if p[1] <= WITHIN]
        cheapest = min(within, key=lambda p: (p[0], p[1])) if within else None
        out[g] = {"time": TIME_KEY, "points": len(pts), "quick": any(p[2].get("quick") is True for p in pts),
                  "front": [point_summary(p) for p in front],
                  "cheapest_within_1pct": point_summary(cheapest) if cheapest else None,
                  "lowest_error": point_summary(front[-1])}
    return out


def plot_error(bench, records, out_dir, labels):
    """<bench>_error_vs_time.png: error against loop_s, log-log, one panel per scene
    (pareto_group); each panel's Pareto front as a step line through its points, the
    other points faded, the cheapest setting within 1 % starred."""
    pts_all = error_points(records) if bench not in NO_FRONT else []
    if not pts_all:
        return None
    for t, e, r in pts_all:
        if e <= 0:
            print(f"plot_bench.py: {bench}: {r.get('case')}: error {e} cannot go on a log scale; left out "
                  "(it still counts for the front)", file=sys.stderr)
    groups = OrderedDict()
    for p in pts_all:
        groups.setdefault(pareto_group(bench, p[2]), []).append(p)
    ng = len(groups)
    cols = min(ng, 3)
    rows = (ng + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(7.5 if cols == 1 else 5.2 * cols, 5.2 if rows == 1 else 4.3 * rows),
                             squeeze=False)
    axes = list(axes.flat)
    for ax in axes[ng:]:
        ax.set_visible(False)
    for ax, (g, pts) in zip(axes, groups.items()):
        recs = [p[2] for p in pts if p[1] > 0]
        ser = series(recs, TIME_KEY, "error")
        colour, marker, line = styles(ser.keys())
        front = pareto_front(pts)
        on_front = {id(p[2]) for p in front}
        sweep = len(recs) <= 40  # few points: lines through each family, every point labelled
        label_all = labels and sweep
        for key, sp in ser.items():
            # a line joins a family's points in order of cost when the panel is a sweep of a
            # few; beyond 40 points (several swept dimensions per family) it would zigzag
            ax.plot([p[0] for p in sp], [p[1] for p in sp], marker=marker[key[0]],
                    ls=line[key[0]] if sweep else "none", color=colour[key[1]], lw=0.8, ms=4, alpha=0.3,
                    label=series_label(key, list(ser.keys())))
            for x, y, rec in sp:
                if id(rec) in on_front:
                    ax.plot([x], [y], marker=marker[key[0]], color=colour[key[1]], ms=6, ls="none",
                            markeredgecolor="k", markeredgewidth=0.6)
                text = point_label(rec)
                if text and (label_all or (labels and id(rec) in on_front)):
                    ax.annotate(text, (x, y), textcoords="offset points", xytext=(4, 3), fontsize=6,
                                color=colour[key[1]], alpha=0.95 if id(rec) in on_front else 0.35)
        fpos = [p for p in front if p[1] > 0]
        if fpos:
            ax.step([p[0] for p in fpos], [p[1] for p in fpos], where="post", color="k", lw=1.3, alpha=0.8,
                    label="Pareto front")
        within = [p for p in pts if p[1] <= WITHIN]
        if within:
            c = min(within, key=lambda p: (p[0], p[1]))
            if c[1] > 0:
                ax.plot([c[0]], [c[1]], marker="*", ms=14, color="gold", markeredgecolor="k", ls="none",
                        label=f"cheapest within 1 %: {c[2].get('case')}")
        ax.axhline(WITHIN, color="0.4", lw=0.7, ls=":")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("loop time, loop_s (s)")
        ax.set_ylabel("relative error")
        ax.set_title(g if ng > 1 else f"{bench}: error against loop time", fontsize=9 if ng > 1 else 11)
        ax.grid(True, which="major", alpha=0.45)
        ax.grid(True, which="minor", alpha=0.15)
        ax.legend(fontsize=6 if ng > 1 or len(ser) > 6 else 8, loc="best")
    if ng > 1:
        fig.suptitle(f"{bench}: error against loop time; Pareto front per scene (black), others faded; "
                     "dotted: 1 %", fontsize=10)
    fig.tight_layout()
    path = os.path.join(out_dir, f"{bench}_error_vs_time.png")
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def fmt_num(x, spec=".3g"):
    return "-" if x is None else format(x, spec)


def pareto_markdown(summary):
    """The table of docs/performance.md: per bench and scene, the cheapest setting within
    1 % of its reference (loop_s, wall_s) and the lowest error measured."""
    lines = ["| bench | scene | points (front) | cheapest within 1 % | its error | loop_s (s) | wall_s (s) "
             "| lowest error (case) |",
             "|---|---|---:|---|---:|---:|---:|---|"]
    for bench, groups in summary.items():
        for g, d in groups.items():
            c, lo = d["cheapest_within_1pct"], d["lowest_error"]
            q = " (quick)" if d.get("quick") else ""
            cheap = f"`{c['case']}`" if c else "none"
            lines.append(f"| {bench}{q} | {g} | {d['points']} ({len(d['front'])}) | {cheap} | "
                         f"{fmt_num(c and c['error'])} | {fmt_num(c and c[TIME_KEY])} | {fmt_num(c and c['wall_s'])} | "
                         f"{fmt_num(lo['error'])} (`{lo['case']}`, {fmt_num(lo[TIME_KEY])} s) |")
    return "\n".join(lines) + "\n"


def write_pareto(benches, path):
    """Merges the fronts of `benches` into the JSON file `path` (the benches not given keep
    their entries), writes the markdown table beside it (.md), returns the merged summary."""
    merged = OrderedDict()
    if os.path.exists(path):
        try:
            with open(path, encoding="utf-8") as f:
                merged = json.load(f, object_pairs_hook=OrderedDict)
        except (OSError, json.JSONDecodeError) as e:
            print(f"plot_bench.py: {path}: unreadable ({e}); rewritten", file=sys.stderr)
            merged = OrderedDict()
    for bench, records in benches.items():
        s = pareto_summary(bench, records) if bench not in NO_FRONT else None
        if s:
            merged[bench] = s
        else:
            merged.pop(bench, None)
    merged = OrderedDict(sorted(merged.items()))
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        json.dump(merged, f, indent=1)
        f.write("\n")
    os.replace(tmp, path)
    md = os.path.splitext(path)[0] + ".md"
    with open(md, "w", encoding="utf-8") as f:
        f.write(pareto_markdown(merged))
    return merged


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
    ap.add_argument("--pareto", default=None,
                    help="the fronts' JSON summary, merged per bench (default: pareto.json beside the first "
                         "results file; its markdown table goes to pareto.md beside it)")
    ap.add_argument("--markdown", action="store_true", help="print the fronts' markdown table on stdout")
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
    pareto = args.pareto or os.path.join(os.path.dirname(os.path.abspath(args.results[0])), "pareto.json")
    merged = write_pareto(benches, pareto)
    rel = os.path.relpath(pareto)
    print(f"plot_bench.py: wrote {pareto if rel.startswith('..') else rel} (and pareto.md)")
    if args.markdown:
        print(pareto_markdown(merged), end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
