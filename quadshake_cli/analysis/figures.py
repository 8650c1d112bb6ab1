"""PNG figures (matplotlib, Agg backend, no display): beliefs, sample handshakes, correlations,
satisfaction, metric distributions. Every function writes its file(s) and returns the path(s).

Layouts use fixed margins: matplotlib's layout engines double the rendering time."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from quadshake_cli.analysis import schema as s

DPI = 120


def _pyplot():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI, pil_kwargs={"compress_level": 1})
    _pyplot().close(fig)
    return path


def _belief_array(trials: Sequence[Mapping[str, float]]) -> np.ndarray:
    """(n_trials, 3) belief means in physical units, columns in schema.PARAMETERS order."""
    return np.array([[float(t[p]) for p in s.PARAMETERS] for t in trials], dtype=float)


def _common_limits(arrays: Mapping[str, np.ndarray]) -> tuple[tuple[float, float], list]:
    """x limits (trials) and per-parameter y limits covering every subject, with 5 % margins."""
    stacked = np.vstack(list(arrays.values()))
    n_max = max(a.shape[0] for a in arrays.values())
    ylims = []
    for i in range(stacked.shape[1]):
        col = stacked[:, i][np.isfinite(stacked[:, i])]
        lo, hi = (float(col.min()), float(col.max())) if col.size else (0.0, 1.0)
        pad = 0.05 * (hi - lo) if hi > lo else max(0.05 * abs(hi), 0.5)
        ylims.append((lo - pad, hi + pad))
    return (-0.5, n_max - 0.5), ylims


def _write_rgba(canvas, path: Path) -> Path:
    """The canvas's current pixels as a PNG (what savefig writes, without redrawing)."""
    import matplotlib.image as mpimg

    path.parent.mkdir(parents=True, exist_ok=True)
    mpimg.imsave(path, np.asarray(canvas.buffer_rgba()), pil_kwargs={"compress_level": 1})
    return path


def belief_evolution(
    beliefs: Mapping[str, Sequence[Mapping[str, float]]], out_dir: Path, prefix: str = "beliefs"
) -> list[Path]:
    """Belief mean per parameter across trials (trial 0 = prior), as in the paper's Figs. 6–7.

    beliefs: subject → list over trials 0..n of {"amplitude_cm", "frequency_hz", "stiffness"}
    (physical units). Writes ``{prefix}_{subject}.png`` per subject and ``{prefix}_all.png``.
    Every per-subject figure has the axes of the overlay (limits covering all subjects), so
    subjects compare at a glance; that also lets the axes be drawn once and only each subject's
    lines and title be drawn on a copy of them (~6× faster than a full redraw per subject).
    """
    plt = _pyplot()
    out_dir = Path(out_dir)
    paths: list[Path] = []
    arrays = {sid: _belief_array(trials) for sid, trials in beliefs.items() if len(trials)}
    xlim, ylims = _common_limits(arrays) if arrays else (None, None)
    if arrays:
        fig, axes = plt.subplots(3, 1, figsize=(5, 6), sharex=True, dpi=80)
        fig.subplots_adjust(left=0.17, right=0.97, top=0.94, bottom=0.08, hspace=0.12)
        lines = [ax.plot([], [], marker="o", animated=True)[0] for ax in axes]
        for ax, param, ylim in zip(axes, s.PARAMETERS, ylims, strict=True):
            ax.set_ylabel(s.PARAMETER_LABELS[param])
            ax.set_xlim(*xlim)
            ax.set_ylim(*ylim)
        axes[-1].set_xlabel("Trial")
        title = axes[0].set_title(" ", animated=True)
        fig.canvas.draw()  # everything but the animated lines and title
        background = fig.canvas.copy_from_bbox(fig.bbox)
        for sid, arr in arrays.items():
            fig.canvas.restore_region(background)
            for i, line in enumerate(lines):
                line.set_data(np.arange(arr.shape[0]), arr[:, i])
                axes[i].draw_artist(line)
            title.set_text(f"Belief evolution — subject {sid}")
            axes[0].draw_artist(title)
            paths.append(_write_rgba(fig.canvas, out_dir / f"{prefix}_{sid}.png"))
        plt.close(fig)
    fig, axes = plt.subplots(3, 1, figsize=(6, 7), sharex=True)
    fig.subplots_adjust(left=0.15, right=0.97, top=0.95, bottom=0.07, hspace=0.12)
    for sid, arr in arrays.items():
        for i in range(3):
            axes[i].plot(np.arange(arr.shape[0]), arr[:, i], marker=".", label=sid)
    for i, param in enumerate(s.PARAMETERS):
        axes[i].set_ylabel(s.PARAMETER_LABELS[param])
        if ylims:
            axes[i].set_ylim(*ylims[i])
    if xlim:
        axes[-1].set_xlim(*xlim)
    axes[-1].set_xlabel("Trial")
    axes[0].set_title("Belief evolution — all subjects")
    if 0 < len(arrays) <= 12:
        axes[0].legend(fontsize="small", ncol=4)
    paths.append(_save(fig, out_dir / f"{prefix}_all.png"))
    return paths


def sample_handshake(frame, path: Path, title: str = "", fs: float = 1000.0) -> Path:
    """Foot height (intended, measured, hand where known) and joint torques of one Recording frame,
    time relative to the start of shaking (the paper's Fig. 5)."""
    plt = _pyplot()
    t = frame["t_s"].to_numpy(dtype=float)
    shaking = (frame["state"] == "shaking").to_numpy()
    t0 = t[np.argmax(shaking)] if shaking.any() else t[0]
    t = t - t0
    fig, (ax_z, ax_t) = plt.subplots(1, 2, figsize=(10, 3.5))
    fig.subplots_adjust(left=0.07, right=0.98, top=0.88, bottom=0.15, wspace=0.25)
    ax_z.plot(t, 100 * frame["z_d_m"].to_numpy(float), label="intended")
    ax_z.plot(t, 100 * frame["z_m"].to_numpy(float), label="actual")
    hand = frame["hand_z_m"].to_numpy(float)
    if np.isfinite(hand).any():
        ax_z.plot(t, 100 * hand, label="hand", linestyle="--")
    ax_z.set_xlabel("Time from start of shaking [s]")
    ax_z.set_ylabel("Foot height [cm]")
    ax_z.legend(fontsize="small")
    for col, name in zip(
        ("tau_hip_nm", "tau_thigh_nm", "tau_calf_nm"), ("hip", "thigh", "calf"), strict=True
    ):
        ax_t.plot(t, frame[col].to_numpy(float), label=name)
    ax_t.set_xlabel("Time from start of shaking [s]")
    ax_t.set_ylabel("Joint torque [N·m]")
    ax_t.legend(fontsize="small")
    for ax in (ax_z, ax_t):
        if shaking.any():
            ax.axvspan(0, t[shaking][-1], color="0.9", zorder=0)
    if title:
        fig.suptitle(title)
    return _save(fig, path)


def correlation_heatmap(corr, path: Path, labels: Mapping[str, str] | None = None) -> Path:
    """Pearson correlation matrix (a square DataFrame) as an annotated heatmap (the paper's Fig. 8)."""
    plt = _pyplot()
    names = [(labels or {}).get(c, c) for c in corr.columns]
    values = corr.to_numpy(dtype=float)
    if values.size == 0:  # fewer than 2 subjects with varying values: nothing to correlate
        fig, ax = plt.subplots(figsize=(4, 2))
        ax.axis("off")
        ax.text(0.5, 0.5, "Not enough subjects for correlations", ha="center", va="center")
        return _save(fig, path)
    size = 1.0 + 0.6 * len(names)
    fig, ax = plt.subplots(figsize=(size + 2.5, size + 1.0))
    fig.subplots_adjust(left=0.22, right=0.98, top=0.97, bottom=0.22)
    image = ax.imshow(values, vmin=-1, vmax=1, cmap="RdBu_r")
    ax.set_xticks(range(len(names)), names, rotation=45, ha="right")
    ax.set_yticks(range(len(names)), names)
    for i in range(values.shape[0]):
        for j in range(values.shape[1]):
            if np.isfinite(values[i, j]):
                ax.text(j, i, f"{values[i, j]:.2f}", ha="center", va="center", fontsize=7)
    fig.colorbar(image, ax=ax, label="Pearson r")
    return _save(fig, path)


def satisfaction_bars(subjects, path: Path) -> Path:
    """Bars of happy / neutral / displeased counts per group."""
    from quadshake_cli.analysis.satisfaction import satisfaction_counts

    plt = _pyplot()
    counts = satisfaction_counts(subjects)
    groups = list(counts)
    x = np.arange(len(s.RATINGS))
    width = 0.8 / len(groups)
    fig, ax = plt.subplots(figsize=(6, 3.5))
    fig.subplots_adjust(left=0.1, right=0.97, top=0.9, bottom=0.1)
    for i, g in enumerate(groups):
        ax.bar(x + i * width, [counts[g][r] for r in s.RATINGS], width, label=g.capitalize())
    ax.set_xticks(x + 0.4 - width / 2, [r.capitalize() for r in s.RATINGS])
    ax.set_ylabel("Subjects")
    ax.set_title("Satisfaction with the optimized handshake")
    ax.legend(fontsize="small")
    return _save(fig, path)


def metric_distributions(handshakes, path: Path, metrics: Mapping[str, str] | None = None) -> Path:
    """Box plots of each metric per handshake category (NaN values left out)."""
    plt = _pyplot()
    metrics = dict(s.METRICS if metrics is None else metrics)
    fig, axes = plt.subplots(1, len(metrics), figsize=(3.2 * len(metrics), 3.5), squeeze=False)
    fig.subplots_adjust(left=0.04, right=0.99, top=0.9, bottom=0.2, wspace=0.3)
    for ax, (metric, label) in zip(axes[0], metrics.items(), strict=True):
        data = []
        for c in s.CATEGORIES:
            v = handshakes.loc[handshakes["category"] == c, metric].to_numpy(dtype=float)
            data.append(v[np.isfinite(v)])
        ax.boxplot(data)
        ax.set_xticks(
            range(1, len(s.CATEGORIES) + 1),
            [s.CATEGORY_LABELS[c] for c in s.CATEGORIES],
            rotation=20,
        )
        ax.set_title(label, fontsize="medium")
    return _save(fig, path)
