#!/usr/bin/python3
"""Draws the stone column figures (the seed's Figs. 3-7) from the main job's output.

    /usr/bin/python3 scripts/plot_stone_column.py [out/stone_column]

Reads <out>/D<mm>/ as examples/stone_column.cpp writes it (CSV histories and profiles,
VTK snapshots) and writes PNGs into <out>/:
  fig3_stress_settlement.png   vertical stress against settlement, every diameter
  fig4_lateral_displacement.png  column edge displacement against depth at S = 5, 10, 15 mm
  fig5_column_stress.png       vertical stress in the column: against depth, and at the
                               pressure cells PC1, PC2, PC4 against settlement
  fig6_contacts_D<mm>.png      the contact force network at S = 0, 5, 10, 15 mm
  fig6_contact_stats.png       contact count and largest contact force against settlement
  fig7_shear_D<mm>.png         clay shear stress sigma_rz and (sigma1 - sigma3)/2 at S = 5, 15 mm
  quasi_static.png             unbalanced ratios and kinetic share along the loading
Debian's python3-matplotlib and python3-vtk9 (hence /usr/bin/python3).
"""
import csv
import glob
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import LineCollection, PolyCollection  # noqa: E402
import vtk  # noqa: E402
from vtk.util.numpy_support import vtk_to_numpy  # noqa: E402


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) for r in rows] for k in (rows[0].keys() if rows else [])}


def runs(out):
    found = []
    for d in sorted(glob.glob(os.path.join(out, "D*"))):
        h = os.path.join(d, "stress_settlement.csv")
        if os.path.isfile(h):
            found.append((os.path.basename(d)[1:], d, read_csv(h)))
    return found


def read_vtk(path):
    r = vtk.vtkXMLPolyDataReader() if path.endswith(".vtp") else vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(path)
    r.Update()
    return r.GetOutput()


def fig3(out, rs):
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for D, _, h in rs:
        ax.plot(h["settlement_mm"], h["stress_kPa"], label=f"D = {D} mm")
    ax.set_xlabel("settlement S (mm)")
    ax.set_ylabel("vertical stress on the column (kPa)")
    ax.set_title("Fig. 3: stress against settlement")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig3_stress_settlement.png"), dpi=120)
    plt.close(fig)


def fig4(out, rs):
    fig, axs = plt.subplots(1, len(rs), figsize=(3.2 * len(rs), 4.5), sharey=True, squeeze=False)
    for ax, (D, d, _) in zip(axs[0], rs):
        for s in ("S05", "S10", "S15"):
            p = os.path.join(d, f"edge_{s}.csv")
            if os.path.isfile(p):
                e = read_csv(p)
                ax.plot(e["ur_mm"], e["depth_mm"], label=f"S = {int(s[1:])} mm")
        ax.set_title(f"D = {D} mm")
        ax.set_xlabel("lateral displacement (mm)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    axs[0][0].set_ylabel("depth (mm)")
    axs[0][0].invert_yaxis()
    fig.suptitle("Fig. 4: column edge displacement against depth")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig4_lateral_displacement.png"), dpi=120)
    plt.close(fig)


def fig5(out, rs):
    fig, axs = plt.subplots(1, 2, figsize=(10, 4.5))
    for D, d, h in rs:
        for s, ls in (("S05", ":"), ("S10", "--"), ("S15", "-")):
            p = os.path.join(d, f"column_stress_{s}.csv")
            if os.path.isfile(p):
                c = read_csv(p)
                axs[0].plot(c["stress_kPa"], c["depth_mm"], ls, label=f"D = {D} mm, S = {int(s[1:])} mm")
        for col, ls in (("pc1_kPa", "-"), ("pc2_kPa", "--"), ("pc4_kPa", ":")):
            axs[1].plot(h["settlement_mm"], h[col], ls, label=f"D = {D} mm, {col[:3].upper()}")
    axs[0].invert_yaxis()
    axs[0].set_xlabel("vertical stress in the column (kPa)")
    axs[0].set_ylabel("depth (mm)")
    axs[0].set_title("against depth (20 mm bands)")
    axs[1].set_xlabel("settlement S (mm)")
    axs[1].set_ylabel("vertical stress (kPa)")
    axs[1].set_title("pressure cells PC1, PC2, PC4 at 50, 100, 200 mm")
    for ax in axs:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6)
    fig.suptitle("Fig. 5: vertical stress in the column")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig5_column_stress.png"), dpi=120)
    plt.close(fig)


def fig6(out, rs):
    fig, axs = plt.subplots(1, 2, figsize=(10, 4))
    for D, _, h in rs:
        axs[0].plot(h["settlement_mm"], h["contacts"], label=f"D = {D} mm")
        axs[1].plot(h["settlement_mm"], h["max_contact_force_N"], label=f"D = {D} mm")
    axs[0].set_ylabel("particle-particle contacts")
    axs[1].set_ylabel("largest contact force (N)")
    for ax in axs:
        ax.set_xlabel("settlement S (mm)")
        ax.grid(alpha=0.3)
        ax.legend()
    fig.suptitle("Fig. 6: contact count and largest contact force")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig6_contact_stats.png"), dpi=120)
    plt.close(fig)
    for D, d, _ in rs:
        snaps = [s for s in ("S00", "S05", "S10", "S15") if os.path.isfile(os.path.join(d, f"contacts_{s}.vtp"))]
        if not snaps:
            continue
        fig, axs = plt.subplots(1, len(snaps), figsize=(2.2 * len(snaps), 8), sharey=True, squeeze=False)
        fmax = 0
        data = []
        for s in snaps:
            pd = read_vtk(os.path.join(d, f"contacts_{s}.vtp"))
            pts = vtk_to_numpy(pd.GetPoints().GetData())
            conn = vtk_to_numpy(pd.GetLines().GetConnectivityArray()).reshape(-1, 2)
            f = vtk_to_numpy(pd.GetCellData().GetArray("force"))
            data.append((s, pts, conn, f))
            fmax = max(fmax, f.max() if len(f) else 0)
        for ax, (s, pts, conn, f) in zip(axs[0], data):
            segs = [[pts[a][:2] * 1e3, pts[b][:2] * 1e3] for a, b in conn]
            ax.add_collection(LineCollection(segs, linewidths=0.1 + 3 * f / fmax, colors="k"))
            ax.set_xlim(0, float(D) / 2)
            ax.set_ylim(-400, 5)
            ax.set_aspect("equal")
            ax.set_title(f"S = {int(s[1:])} mm", fontsize=9)
            ax.set_xlabel("r (mm)")
        axs[0][0].set_ylabel("y (mm)")
        fig.suptitle(f"Fig. 6: contact forces, D = {D} mm (width ~ force, max {fmax:.0f} N)", fontsize=10)
        fig.tight_layout()
        fig.savefig(os.path.join(out, f"fig6_contacts_D{D}.png"), dpi=150)
        plt.close(fig)


def fig7(out, rs):
    for D, d, _ in rs:
        snaps = [s for s in ("S05", "S15") if os.path.isfile(os.path.join(d, f"zones_{s}.vtu"))]
        if not snaps:
            continue
        fig, axs = plt.subplots(2, len(snaps), figsize=(4.5 * len(snaps), 9), squeeze=False)
        for j, s in enumerate(snaps):
            g = read_vtk(os.path.join(d, f"zones_{s}.vtu"))
            pts = vtk_to_numpy(g.GetPoints().GetData())[:, :2] * 1e3
            conn = vtk_to_numpy(g.GetCells().GetConnectivityArray()).reshape(-1, 4)
            polys = [pts[c] for c in conn]
            for i, (name, label) in enumerate(
                (("sigma_xy", "sigma_rz (FLAC sxy)"), ("max_shear_stress", "(sigma1 - sigma3)/2"))
            ):
                v = vtk_to_numpy(g.GetCellData().GetArray(name)) / 1e3
                ax = axs[i][j]
                pc = PolyCollection(polys, array=v, cmap="viridis", edgecolors="none")
                ax.add_collection(pc)
                ax.set_xlim(pts[:, 0].min(), pts[:, 0].max())
                ax.set_ylim(pts[:, 1].min(), pts[:, 1].max() + 2)
                ax.set_aspect("equal")
                fig.colorbar(pc, ax=ax, label="kPa")
                ax.set_title(f"{label}, S = {int(s[1:])} mm\nmax |.| = {abs(v).max():.1f} kPa", fontsize=9)
                ax.set_xlabel("r (mm)")
                ax.set_ylabel("y (mm)")
        fig.suptitle(f"Fig. 7: shear stress in the clay, D = {D} mm")
        fig.tight_layout()
        fig.savefig(os.path.join(out, f"fig7_shear_D{D}.png"), dpi=120)
        plt.close(fig)


def quasi_static(out, rs):
    fig, axs = plt.subplots(1, 2, figsize=(10, 4))
    for D, _, h in rs:
        axs[0].semilogy(h["settlement_mm"], h["dem_ratio"], label=f"DEM, D = {D} mm")
        axs[0].semilogy(h["settlement_mm"], h["clay_ratio"], "--", label=f"clay, D = {D} mm")
        axs[1].semilogy(h["settlement_mm"], [max(k, 1e-12) for k in h["kinetic_share"]], label=f"D = {D} mm")
    axs[0].set_ylabel("unbalanced-force ratio")
    axs[1].set_ylabel("kinetic / strain energy of the particles")
    for ax in axs:
        ax.set_xlabel("settlement S (mm)")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
    fig.suptitle("Is the loading quasi-static?")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "quasi_static.png"), dpi=120)
    plt.close(fig)


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "out/stone_column"
    rs = runs(out)
    if not rs:
        sys.exit(f"plot_stone_column: no D*/stress_settlement.csv under {out}")
    for f in (fig3, fig4, fig5, fig6, fig7, quasi_static):
        f(out, rs)
    print(f"plot_stone_column: figures for D = {', '.join(D for D, _, _ in rs)} mm in {out}")


if __name__ == "__main__":
    main()
