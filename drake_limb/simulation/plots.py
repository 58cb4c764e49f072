"""PNG plots of a run: joint tracking, activations, muscle forces (matplotlib, Agg backend)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def _grid(n: int, width: float = 11.0):
    cols = min(n, 4)
    rows = int(np.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(width, 2.3 * rows + 0.6), squeeze=False, sharex=True)
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    return fig, axes.flat


def plot_run(log, folder, reference_forces=None) -> list[Path]:
    """Tracking, activation and muscle-force PNGs; ``reference_forces`` (a Storage with one column per muscle,
    e.g. OpenSim static optimization) is drawn dashed on the force plot."""
    folder = Path(folder)
    files = []
    t = log.time
    fig, axes = plt.subplots(len(log.tracked), 1, figsize=(7, 2.4 * len(log.tracked) + 0.6), sharex=True,
                             squeeze=False)
    rmse = log.tracking_rmse_deg()
    for ax, c in zip(axes.flat, log.tracked):
        i = log.coordinates.index(c)
        ax.plot(t, np.degrees(log.q_reference[:, i]), "k--", lw=1.5, label="trial (filtered IK)")
        ax.plot(t, np.degrees(log.q[:, i]), "C0", lw=1.2, label="simulation")
        ax.set_ylabel(f"{c} [deg]")
        ax.set_title(f"{c}: RMSE {rmse[c]:.3f} deg", fontsize=9)
    axes.flat[0].legend(fontsize=8)
    axes.flat[-1].set_xlabel("time [s]")
    fig.suptitle(f"{log.scenario}: joint tracking")
    fig.tight_layout()
    files.append(folder / "tracking.png")
    fig.savefig(files[-1], dpi=110)
    plt.close(fig)
    for name, data, unit in (("activations", log.activation, "activation [-]"),
                             ("muscle_forces", log.tendon_force, "force [N]")):
        fig, axes = _grid(len(log.muscles))
        for ax, m, y in zip(axes, log.muscles, data.T):
            ax.plot(t, y, lw=1.2)
            if name == "activations":
                ax.plot(t, log.excitation[:, log.muscles.index(m)], lw=0.6, alpha=0.6, label="excitation")
                ax.set_ylim(0, 1.02)
            elif reference_forces is not None and reference_forces.has(m):
                inside = (reference_forces.time >= t[0]) & (reference_forces.time <= t[-1])
                ax.plot(reference_forces.time[inside], reference_forces.column(m)[inside], "k--", lw=0.9,
                        label="reference")
            ax.set_title(m, fontsize=9)
        fig.supylabel(unit)
        fig.supxlabel("time [s]")
        fig.suptitle(f"{log.scenario}: {name.replace('_', ' ')}")
        fig.tight_layout()
        files.append(folder / f"{name}.png")
        fig.savefig(files[-1], dpi=100)
        plt.close(fig)
    return files


def plot_ground_reaction(time, predicted: dict, measured, folder, *, body_weight: float, vertical_axis: int = 1,
                         comparison: dict | None = None) -> Path:
    """grf_comparison.png: force components [BW], CoP (horizontal axes) [m] and free moment [N m], predicted by shoe
    contact (total, and per plate when several) against the measured GRF (dashed)."""
    labels = ["force x [BW]", "force y [BW]", "force z [BW]", "CoP x [m]", "CoP y [m]", "CoP z [m]", "", "",
              ""]
    horizontal = [3 + i for i in range(3) if i != vertical_axis]
    panels = [0, 1, 2] + horizontal + [6 + vertical_axis]
    labels[6 + vertical_axis] = "free moment [N m]"
    fig, axes = plt.subplots(2, 3, figsize=(12, 5.6), sharex=True)
    m = np.asarray(measured, dtype=float)
    plates = [k for k in predicted if k != "total"]
    for ax, j in zip(axes.flat, panels):
        scale = body_weight if j < 3 else 1.0
        ax.plot(time, m[:, j] / scale, "k--", lw=1.3, label="measured")
        ax.plot(time, predicted["total"][:, j] / scale, "C0", lw=1.2, label="predicted (shoe contact)")
        if len(plates) > 1 and j < 3:
            for c, k in enumerate(plates):
                if np.any(np.abs(predicted[k][:, j]) > 1.0):
                    ax.plot(time, predicted[k][:, j] / scale, f"C{c + 1}", lw=0.7, alpha=0.8, label=k)
        ax.set_ylabel(labels[j], fontsize=9)
        if comparison and j < 3 and "force_rmse_BW_stance" in comparison:
            ax.set_title(f"stance RMSE {comparison['force_rmse_BW_stance']['xyz'[j]]:.3f} BW", fontsize=9)
        elif comparison and j in horizontal and "cop_path_error_m" in comparison:
            ax.set_title(f"RMSE {1e3 * comparison['cop_path_error_m']['rmse_' + 'xyz'[j - 3]]:.0f} mm", fontsize=9)
    axes.flat[0].legend(fontsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    fig.suptitle("ground reaction: predicted by shoe-floor contact vs measured")
    fig.tight_layout()
    path = Path(folder) / "grf_comparison.png"
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
