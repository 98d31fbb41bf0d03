#!/usr/bin/python3
"""Charts of bench/stability.cpp's results (docs/stability.md, "Where the methods fail").

Owns the two charts below; reads a results file, writes PNGs, touches nothing else.

  stability_dt.png  measured stable step against the predicted one, log-log, with the
                    parity line (below it a prediction is unsafe); one marker per scene
                    (family), the coupled scenes once with and once without the interface
                    term (open markers: without).
  locking.png       |u_r(a) / closed form - 1| of the Lame ring against 0.5 - nu, mixed
                    against plain (constant-strain) discretization.

Usage: /usr/bin/python3 scripts/plot_stability.py [bench/results/stability.jsonl] [--out docs/img]
"""
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

MARKERS = {"dem_discs": "o", "dem_clumps": "s", "fdm_layer": "^", "fdm_incompressible": "v",
           "coupled_block": "D", "coupled_light_nodes": "P"}


def read(path):
    lines = []
    with open(path) as f:
        for k, text in enumerate(f, 1):
            text = text.strip()
            if not text:
                continue
            try:
                lines.append(json.loads(text))
            except json.JSONDecodeError as e:
                sys.exit(f"plot_stability: {path}:{k}: not a JSON line ({e})")
    return [j for j in lines if j.get("bench") == "stability"]


def plot_dt(lines, out):
    pts = [j for j in lines if j.get("dt_predicted") is not None and j.get("dt_measured") is not None]
    if not pts:
        sys.exit("plot_stability: no stable-step lines (dt_predicted, dt_measured) in the results")
    fig, ax = plt.subplots(figsize=(6.4, 5.2))
    seen = set()
    for j in pts:
        fam = j["family"]
        open_marker = j.get("interface_term") is False
        label = fam + (" (no interface term)" if open_marker else "")
        kw = dict(marker=MARKERS.get(fam, "x"), s=46, zorder=3)
        if open_marker:
            kw.update(facecolors="none", edgecolors="C3")
        else:
            kw.update(color=f"C{list(MARKERS).index(fam) % 10}" if fam in MARKERS else "k")
        ax.scatter(j["dt_predicted"], j["dt_measured"], label=None if label in seen else label, **kw)
        seen.add(label)
        if fam == "fdm_incompressible" or fam == "fdm_layer":
            ax.annotate(f"ν={j['nu']}", (j["dt_predicted"], j["dt_measured"]), textcoords="offset points",
                        xytext=(5, -10), fontsize=7)
    lo = min(min(j["dt_predicted"], j["dt_measured"]) for j in pts) / 1.5
    hi = max(max(j["dt_predicted"], j["dt_measured"]) for j in pts) * 1.5
    ax.plot([lo, hi], [lo, hi], "k-", lw=1, label="measured = predicted")
    ax.plot([lo, hi], [2 * lo, 2 * hi], "k:", lw=1, label="measured = 2 x predicted")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(lo, hi)
    ax.set_ylim(lo, hi)
    ax.set_xlabel("predicted stable step (s)")
    ax.set_ylabel("measured largest stable step (s)")
    ax.set_title("Stable step: measured by bisection against predicted")
    ax.legend(fontsize=7, loc="upper left")
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "stability_dt.png", dpi=120)
    plt.close(fig)


def plot_locking(lines, out):
    pts = [j for j in lines if j.get("family", "").startswith("locking_") and j.get("error") is not None]
    if not pts:
        sys.exit("plot_stability: no locking lines in the results")
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    for disc, style in (("mixed", "o-"), ("plain", "s--")):
        p = sorted((j for j in pts if j["discretization"] == disc), key=lambda j: -j["nu"])
        ax.plot([0.5 - j["nu"] for j in p], [j["error"] for j in p], style,
                label=f"{disc} ({'fdm::Mixed' if disc == 'mixed' else 'fdm::ConstantStrain'})")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.invert_xaxis()
    ax.set_xlabel("0.5 - ν (toward incompressibility →)")
    ax.set_ylabel("|u_r(a) / closed form - 1|")
    zr, zt = pts[0].get("zones_r"), pts[0].get("zones_theta")
    ax.set_title(f"Volumetric locking: Lamé ring, {zr} x {zt} zones, plane strain")
    ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "locking.png", dpi=120)
    plt.close(fig)


def main(argv):
    args = list(argv)
    out = Path("docs/img")
    if "--out" in args:
        k = args.index("--out")
        if k + 1 >= len(args):
            sys.exit("plot_stability: --out needs a directory")
        out = Path(args[k + 1])
        del args[k:k + 2]
    path = args[0] if args else "bench/results/stability.jsonl"
    lines = read(path)
    out.mkdir(parents=True, exist_ok=True)
    plot_dt(lines, out)
    plot_locking(lines, out)
    print(f"plot_stability: wrote {out / 'stability_dt.png'} and {out / 'locking.png'}", file=sys.stderr)


if __name__ == "__main__":
    main(sys.argv[1:])
