#!/usr/bin/python3
"""Chart of bench/fdm_ramp.cpp's results (docs/fdm-runtime.md, "Mass scaling and the load path").

Owns the chart below; reads a results file, writes one PNG, touches nothing else.

  fdm_ramp.png  |residual settlement / that of the longest physical-mass ramp - 1|
                against the ramp length N (steps), log-log, one panel per mesh
                (scene ramp_nf<zones across>), physical masses against mass scaling;
                the dashed lines the same for the settlement under load.

Usage: /usr/bin/python3 scripts/plot_fdm_ramp.py [bench/results/fdm_ramp.jsonl] [--out docs/img]
"""
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from plot_bench import load  # noqa: E402

COLORS = {"physical": "C0", "mass_scaled": "C3"}


def read(path):
    """The fdm_ramp lines of a results file (plot_bench.py's reader and its checks)."""
    return load([path]).get("fdm_ramp", [])


def plot(lines, out):
    scenes = sorted({j["scene"] for j in lines}, key=lambda s: (len(s), s))
    if not scenes:
        sys.exit("plot_fdm_ramp: no fdm_ramp lines in the results")
    fig, axes = plt.subplots(1, len(scenes), figsize=(5.6 * len(scenes), 4.6), squeeze=False, sharey=True)
    floor = 1e-5  # an error of exactly 0 (a coincidence) is drawn on this floor
    for ax, scene in zip(axes[0], scenes):
        pts = [j for j in lines if j["scene"] == scene]
        for fam in ("physical", "mass_scaled"):
            # the reference run itself (error 0 by definition) is left out
            fp = sorted((j for j in pts if j["family"] == fam and not (fam == "physical" and j["error"] == 0)),
                        key=lambda j: j["ramp_steps"])
            if not fp:
                continue
            n = [j["ramp_steps"] for j in fp]
            ax.plot(n, [max(abs(j["error"]), floor) for j in fp], marker="o", color=COLORS[fam], lw=1.4,
                    label=f"{fam}: residual settlement")
            ax.plot(n, [max(abs(j["loaded_error"]), floor) for j in fp], marker=".", ls="--", color=COLORS[fam],
                    lw=1.0, alpha=0.7, label=f"{fam}: settlement under load")
        ax.axhline(0.01, color="k", lw=0.8, ls=":")
        ax.text(1, 0.011, "1 %", fontsize=8)
        nf = pts[0].get("zones_footing")
        zones = pts[0].get("n")
        ax.set_title(f"{scene}: {nf} zones across the half width ({zones} zones)", fontsize=9)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("ramp length N (steps of the load rise and of the fall)")
        ax.grid(True, which="major", alpha=0.45)
        ax.grid(True, which="minor", alpha=0.15)
    axes[0][0].set_ylabel("relative difference from the longest physical-mass ramp")
    axes[0][0].legend(fontsize=7, loc="lower left")
    ref = lines[0].get("reference_ramp")
    fig.suptitle(f"fdm_ramp: flexible strip to {lines[0].get('load_fraction')} of (2 + pi) c_u and back; "
                 f"end state against the ramp length (reference: N = {ref}, physical masses)", fontsize=10)
    fig.tight_layout()
    path = Path(out) / "fdm_ramp.png"
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def main(argv):
    args = list(argv)
    out = "docs/img"
    if "--out" in args:
        k = args.index("--out")
        if k + 1 >= len(args):
            sys.exit("plot_fdm_ramp: --out needs a directory")
        out = args[k + 1]
        del args[k:k + 2]
    if len(args) > 1:
        sys.exit("usage: plot_fdm_ramp.py [results.jsonl] [--out DIR]")
    results = args[0] if args else "bench/results/fdm_ramp.jsonl"
    Path(out).mkdir(parents=True, exist_ok=True)
    print(plot(read(results), out))


if __name__ == "__main__":
    main(sys.argv[1:])
