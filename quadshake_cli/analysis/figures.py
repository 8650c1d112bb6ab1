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


def belief_path(trials: Sequence[Mapping[str, float]]) -> tuple[np.ndarray, np.ndarray]:
    """(answers, (n, 3) parameters) of the belief updates that still stand: an update whose
    answer was later undone (a later entry has fewer answers) is dropped, so the x-axis counts
    answers, not updates. Entries without "answers" count 1, 2, 3, … in order."""
    kept: list[tuple[int, list[float]]] = []
    for i, t in enumerate(trials):
        n = int(t.get("answers", i + 1))
        kept = [k for k in kept if k[0] < n]
        kept.append((n, [float(t[p]) for p in s.PARAMETERS]))
    x = np.array([k[0] for k in kept], dtype=float)
    values = np.array([k[1] for k in kept], dtype=float).reshape(-1, 3)
    return x, values


def _without_passive(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(values with amplitude and frequency blanked where the point is passive, passive mask):
    a passive candidate (a = f = 0) is not "zero amplitude" on a line between active ones."""
    passive = (values[:, 0] == 0.0) & (values[:, 1] == 0.0)
    shown = values.copy()
    shown[passive, 0:2] = np.nan
    return shown, passive


def _common_limits(
    paths: Mapping[str, tuple[np.ndarray, np.ndarray]],
) -> tuple[tuple[float, float], list]:
    """x limits (answers) and per-parameter y limits covering every subject, with 5 % margins
    (passive points left out of amplitude and frequency)."""
    stacked = np.vstack([_without_passive(v)[0] for _, v in paths.values()])
    xs = np.concatenate([x for x, _ in paths.values()])
    ylims = []
    for i in range(stacked.shape[1]):
        col = stacked[:, i][np.isfinite(stacked[:, i])]
        lo, hi = (float(col.min()), float(col.max())) if col.size else (0.0, 1.0)
        pad = 0.05 * (hi - lo) if hi > lo else max(0.05 * abs(hi), 0.5)
        ylims.append((lo - pad, hi + pad))
    return (float(xs.min()) - 0.5, float(xs.max()) + 0.5), ylims


def _integer_ticks(ax) -> None:
    from matplotlib.ticker import MaxNLocator

    ax.xaxis.set_major_locator(MaxNLocator(integer=True))


def subject_colours(n: int) -> list:
    """n distinguishable colours: tab10 / tab20 up to 20 subjects, then a continuous map."""
    plt = _pyplot()
    if n <= 10:
        return [plt.get_cmap("tab10")(i) for i in range(n)]
    if n <= 20:
        return [plt.get_cmap("tab20")(i) for i in range(n)]
    return [plt.get_cmap("viridis")(i / max(n - 1, 1)) for i in range(n)]


PASSIVE_NOTE = "× passive best (a = f = 0): no amplitude or frequency to draw"


def belief_overlay_figure(beliefs: Mapping[str, Sequence[Mapping[str, float]]]):
    """The overlay of every subject's belief path (3 panels), one colour and legend entry per
    subject; passive points are marked × on the lower edge instead of a line to 0."""
    plt = _pyplot()
    paths = {sid: belief_path(t) for sid, t in beliefs.items() if len(t)}
    n = len(paths)
    ncol = max(1, int(np.ceil(n / 20)))
    fig, axes = plt.subplots(3, 1, figsize=(6 + 1.1 * ncol, 7), sharex=True)
    right = 6 / (6 + 1.1 * ncol)
    fig.subplots_adjust(left=0.13, right=right - 0.02, top=0.93, bottom=0.1, hspace=0.12)
    limits = _common_limits(paths) if paths else None
    for colour, (sid, (x, values)) in zip(subject_colours(n), paths.items(), strict=True):
        shown, passive = _without_passive(values)
        for i in range(3):
            axes[i].plot(x, shown[:, i], marker=".", color=colour, label=sid if i == 0 else None)
        if passive.any():
            low = limits[1][0][0] if limits else 0.0
            axes[0].plot(x[passive], np.full(passive.sum(), low), "x", color=colour, ms=7)
    for i, param in enumerate(s.PARAMETERS):
        axes[i].set_ylabel(s.PARAMETER_LABELS[param])
        if limits:
            axes[i].set_ylim(*limits[1][i])
    if limits:
        axes[-1].set_xlim(*limits[0])
    _integer_ticks(axes[-1])
    axes[-1].set_xlabel("Training answers taken into account")
    axes[0].set_title(f"Belief evolution — all subjects (n = {n})")
    if n:
        fig.legend(
            *axes[0].get_legend_handles_labels(), loc="center left", title="subject",
            bbox_to_anchor=(right - 0.01, 0.5), fontsize="small", ncol=ncol, frameon=False,
        )  # fmt: skip
    if any(_without_passive(v)[1].any() for _, v in paths.values()):
        fig.text(0.01, 0.01, PASSIVE_NOTE, fontsize="small", color="0.35")
    return fig


def belief_evolution(
    beliefs: Mapping[str, Sequence[Mapping[str, float]]], out_dir: Path, prefix: str = "beliefs"
) -> list[Path]:
    """Belief per parameter after each training answer, as in the paper's Figs. 6–7.

    beliefs: subject → list of belief updates {"amplitude_cm", "frequency_hz", "stiffness",
    "answers"} (physical units; undone updates are dropped, see belief_path). Writes
    ``{prefix}_{subject}.png`` per subject and ``{prefix}_all.png``. Every per-subject figure has
    the axes of the overlay (limits covering all subjects), so subjects compare at a glance; that
    also lets the axes be drawn once and only each subject's lines and title be drawn on a copy
    of them (~6× faster than a full redraw per subject).
    """
    plt = _pyplot()
    out_dir = Path(out_dir)
    paths: list[Path] = []
    arrays = {sid: belief_path(trials) for sid, trials in beliefs.items() if len(trials)}
    xlim, ylims = _common_limits(arrays) if arrays else (None, None)
    if arrays:
        fig, axes = plt.subplots(3, 1, figsize=(5, 6), sharex=True, dpi=80)
        fig.subplots_adjust(left=0.17, right=0.97, top=0.94, bottom=0.12, hspace=0.12)
        lines = [ax.plot([], [], marker="o", animated=True)[0] for ax in axes]
        marks = axes[0].plot([], [], "x", color="C3", ms=8, animated=True)[0]
        for ax, param, ylim in zip(axes, s.PARAMETERS, ylims, strict=True):
            ax.set_ylabel(s.PARAMETER_LABELS[param])
            ax.set_xlim(*xlim)
            ax.set_ylim(*ylim)
        _integer_ticks(axes[-1])
        axes[-1].set_xlabel("Training answers taken into account")
        fig.text(0.01, 0.01, PASSIVE_NOTE, fontsize="x-small", color="0.35")
        title = axes[0].set_title(" ", animated=True)
        fig.canvas.draw()  # everything but the animated lines and title
        background = fig.canvas.copy_from_bbox(fig.bbox)
        for sid, (x, values) in arrays.items():
            shown, passive = _without_passive(values)
            fig.canvas.restore_region(background)
            for i, line in enumerate(lines):
                line.set_data(x, shown[:, i])
                axes[i].draw_artist(line)
            marks.set_data(x[passive], np.full(passive.sum(), ylims[0][0]))
            axes[0].draw_artist(marks)
            title.set_text(f"Belief evolution — subject {sid}")
            axes[0].draw_artist(title)
            paths.append(_write_rgba(fig.canvas, out_dir / f"{prefix}_{sid}.png"))
        plt.close(fig)
    paths.append(_save(belief_overlay_figure(beliefs), out_dir / f"{prefix}_all.png"))
    return paths


def _write_rgba(canvas, path: Path) -> Path:
    """The canvas's current pixels as a PNG (what savefig writes, without redrawing)."""
    import matplotlib.image as mpimg

    path.parent.mkdir(parents=True, exist_ok=True)
    mpimg.imsave(path, np.asarray(canvas.buffer_rgba()), pil_kwargs={"compress_level": 1})
    return path


def not_drawn(path: Path, title: str, why: str) -> Path:
    """A small PNG that says why a figure is not drawn (e.g. one subject cannot correlate)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(5, 2))
    ax.axis("off")
    ax.set_title(title)
    ax.text(0.5, 0.45, f"Not drawn: {why}", ha="center", va="center", wrap=True)
    return _save(fig, path)


def sample_handshake(frame, path: Path, title: str = "", fs: float = 1000.0) -> Path:
    """Foot height (intended, measured, hand where known) and joint torques of one Recording frame,
    time relative to the start of shaking (the paper's Fig. 5)."""
    return _save(sample_handshake_figure(frame, title), path)


def sample_handshake_figure(frame, title: str = ""):
    plt = _pyplot()
    t = frame["t_s"].to_numpy(dtype=float)
    shaking = (frame["state"] == "shaking").to_numpy()
    t0 = t[np.argmax(shaking)] if shaking.any() else t[0]
    t = t - t0
    fig, (ax_z, ax_t) = plt.subplots(1, 2, figsize=(10, 3.8))
    fig.subplots_adjust(left=0.08, right=0.98, top=0.86, bottom=0.15, wspace=0.28)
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
        fig.suptitle(title, fontsize="medium")
    return fig


def correlation_p_values(corr, n) -> np.ndarray:
    """Two-sided p of each Pearson r with n subjects (pairwise n: a matrix like corr, or an int):
    t = r·√((n−2)/(1−r²)), Student's t with n − 2 degrees of freedom."""
    from scipy.stats import t as student

    r = corr.to_numpy(dtype=float)
    n = np.broadcast_to(np.asarray(n, dtype=float), r.shape)
    with np.errstate(divide="ignore", invalid="ignore"):
        stat = r * np.sqrt((n - 2) / np.clip(1 - r**2, 1e-15, None))
        p = 2 * student.sf(np.abs(stat), n - 2)
    p[n < 3] = np.nan
    return p


def correlation_figure(corr, labels: Mapping[str, str] | None = None, n=None):
    """The matrix as an annotated heatmap: r and its p in each cell, white text on dark cells,
    n subjects in the title (the paper's Fig. 8)."""
    plt = _pyplot()
    names = [(labels or {}).get(c, c) for c in corr.columns]
    values = corr.to_numpy(dtype=float)
    p = correlation_p_values(corr, n) if n is not None else np.full(values.shape, np.nan)
    size = 1.0 + 0.8 * len(names)
    fig, ax = plt.subplots(figsize=(size + 2.5, size + 1.0))
    fig.subplots_adjust(left=0.22, right=0.98, top=0.93, bottom=0.22)
    image = ax.imshow(values, vmin=-1, vmax=1, cmap="RdBu_r")
    ax.set_xticks(range(len(names)), names, rotation=45, ha="right")
    ax.set_yticks(range(len(names)), names)
    for i in range(values.shape[0]):
        for j in range(values.shape[1]):
            if np.isfinite(values[i, j]):
                text = f"{values[i, j]:.2f}"
                if i != j and np.isfinite(p[i, j]):
                    text += "\np < 0.001" if p[i, j] < 0.001 else f"\np = {p[i, j]:.3f}"
                colour = "white" if abs(values[i, j]) > 0.6 else "black"
                ax.text(j, i, text, ha="center", va="center", fontsize=6.5, color=colour)
    n_text = "" if n is None else f" (n = {int(np.max(np.asarray(n)))} subjects)"
    ax.set_title(f"Pearson correlation across subjects{n_text}", fontsize="medium")
    fig.colorbar(image, ax=ax, label="Pearson r")
    return fig


def correlation_heatmap(corr, path: Path, labels: Mapping[str, str] | None = None, n=None) -> Path:
    """Pearson correlation matrix (a square DataFrame) as an annotated heatmap; n: subjects per
    pair (matrix or int) for the p-values and the title."""
    if corr.to_numpy().size == 0:  # fewer than 2 subjects with varying values
        return not_drawn(
            path, "Pearson correlation across subjects", "not enough subjects for correlations"
        )
    return _save(correlation_figure(corr, labels, n), path)


def satisfaction_figure(subjects):
    """Bars of happy / neutral / displeased counts per group (groups nobody rated left out),
    whole-subject ticks."""
    from matplotlib.ticker import MaxNLocator

    from quadshake_cli.analysis.satisfaction import satisfaction_counts

    plt = _pyplot()
    counts = {g: c for g, c in satisfaction_counts(subjects).items() if sum(c.values())}
    groups = list(counts)
    x = np.arange(len(s.RATINGS))
    width = 0.8 / max(len(groups), 1)
    fig, ax = plt.subplots(figsize=(6, 3.5))
    fig.subplots_adjust(left=0.1, right=0.97, top=0.9, bottom=0.1)
    for i, g in enumerate(groups):
        n = sum(counts[g].values())
        ax.bar(
            x + i * width, [counts[g][r] for r in s.RATINGS], width,
            label=f"{g.capitalize()} (n = {n})",
        )  # fmt: skip
    ax.set_xticks(x + 0.4 - width / 2, [r.capitalize() for r in s.RATINGS])
    ax.yaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_ylabel("Subjects")
    ax.set_title("Satisfaction with the optimized handshake")
    if groups:
        ax.legend(fontsize="small")
    return fig


def satisfaction_bars(subjects, path: Path) -> Path:
    """Bars of happy / neutral / displeased counts per group."""
    return _save(satisfaction_figure(subjects), path)


def metric_figure(handshakes, metrics: Mapping[str, str] | None = None):
    """Box plots of each metric per handshake category, split by group, n under each box."""
    plt = _pyplot()
    metrics = dict(s.METRICS if metrics is None else metrics)
    groups = s.present_groups(handshakes)
    fig, axes = plt.subplots(1, len(metrics), figsize=(3.6 * len(metrics), 4.2), squeeze=False)
    fig.subplots_adjust(left=0.04, right=0.99, top=0.88, bottom=0.27, wspace=0.3)
    colours = subject_colours(len(groups))
    for ax, (metric, label) in zip(axes[0], metrics.items(), strict=True):
        data, positions, ticks = [], [], []
        for c_i, c in enumerate(s.CATEGORIES):
            for g_i, g in enumerate(groups):
                rows = (handshakes["category"] == c) & (handshakes["group"] == g)
                v = handshakes.loc[rows, metric].to_numpy(dtype=float)
                data.append(v[np.isfinite(v)])
                positions.append(c_i * (len(groups) + 1) + g_i)
                ticks.append(f"{s.GROUP_LABELS[g]} n={len(data[-1])}")
        boxes = ax.boxplot(data, positions=positions, widths=0.7, patch_artist=True)
        for k, patch in enumerate(boxes["boxes"]):
            patch.set_facecolor(colours[k % len(groups)])
            patch.set_alpha(0.6)
        ax.set_xticks(positions, ticks, rotation=90, fontsize="x-small")
        for c_i, c in enumerate(s.CATEGORIES):
            centre = c_i * (len(groups) + 1) + (len(groups) - 1) / 2
            ax.text(
                centre, -0.33, s.CATEGORY_LABELS[c], transform=ax.get_xaxis_transform(),
                ha="center", va="top", fontsize="small",
            )  # fmt: skip
        ax.set_title(label, fontsize="medium")
    groups_text = ", ".join(f"{s.GROUP_LABELS[g]} = {g}" for g in groups)
    fig.suptitle(f"Metrics per handshake category and group ({groups_text})", fontsize="medium")
    return fig


def metric_distributions(handshakes, path: Path, metrics: Mapping[str, str] | None = None) -> Path:
    """Box plots of each metric per handshake category and group (NaN values left out)."""
    return _save(metric_figure(handshakes, metrics), path)


OPTIMUM_PAIRS = (("amplitude_cm", "frequency_hz"), ("amplitude_cm", "stiffness"),
                 ("frequency_hz", "stiffness"))  # fmt: skip


def optimum_figure(subjects):
    """Each subject's learned optimum in parameter space, coloured by group: three panels of
    parameter pairs for the active optima, a fourth with the passive ones (a = f = 0) on the
    stiffness axis alone."""
    plt = _pyplot()
    s.check_subjects(subjects)
    a = subjects[s.OPTIMUM["amplitude_cm"]].astype(float)
    f = subjects[s.OPTIMUM["frequency_hz"]].astype(float)
    passive = (a == 0.0) & (f == 0.0)
    groups = s.present_groups(subjects)
    colours = dict(zip(groups, subject_colours(len(groups)), strict=True))
    fig, axes = plt.subplots(1, 4, figsize=(15, 3.8), gridspec_kw={"width_ratios": [3, 3, 3, 1.2]})
    fig.subplots_adjust(left=0.05, right=0.99, top=0.85, bottom=0.16, wspace=0.35)
    for ax, (px, py) in zip(axes[:3], OPTIMUM_PAIRS, strict=True):
        for g in groups:
            rows = (subjects["group"] == g) & ~passive
            ax.scatter(
                subjects.loc[rows, s.OPTIMUM[px]].astype(float),
                subjects.loc[rows, s.OPTIMUM[py]].astype(float),
                color=colours[g], label=f"{g} (n = {int(rows.sum())})", edgecolor="k", lw=0.4,
            )  # fmt: skip
        ax.set_xlabel(s.PARAMETER_LABELS[px])
        ax.set_ylabel(s.PARAMETER_LABELS[py])
    axes[0].legend(fontsize="small", title="active optima")
    ax = axes[3]
    for g_i, g in enumerate(groups):
        rows = (subjects["group"] == g) & passive
        k = subjects.loc[rows, s.OPTIMUM["stiffness"]].astype(float)
        ax.scatter(np.full(len(k), g_i), k, color=colours[g], marker="s", edgecolor="k", lw=0.4)
    ax.set_xticks(range(len(groups)), [s.GROUP_LABELS[g] for g in groups])
    ax.set_xlim(-0.7, len(groups) - 0.3)
    ax.set_ylabel(s.PARAMETER_LABELS["stiffness"])
    ax.set_title(f"passive optima (n = {int(passive.sum())})", fontsize="small")
    if not passive.any():
        ax.set_yticks([])
        ax.text(0.5, 0.5, "none", transform=ax.transAxes, ha="center", color="0.4")
    fig.suptitle(f"Learned optimum of each subject (n = {len(subjects)})", fontsize="medium")
    return fig


def optimum_scatter(subjects, path: Path) -> Path:
    """optimum_figure as a PNG."""
    return _save(optimum_figure(subjects), path)


def validation_figure(pairs_frame):
    """Share of validation pairs won by the optimum per perturbed parameter and direction:
    the overall share as a bar (wins / decided pairs above it), each subject's share as a dot.

    pairs_frame: analysis.validation.validation_pairs() (subject, parameter, direction,
    decided, optimized_won)."""
    plt = _pyplot()
    cases = [(p, d) for p in s.PARAMETERS for d in ("−", "+")]
    fig, ax = plt.subplots(figsize=(8, 4))
    fig.subplots_adjust(left=0.09, right=0.98, top=0.88, bottom=0.16)
    decided = pairs_frame[pairs_frame["decided"]]
    subjects = sorted(decided["subject"].unique())
    rng = np.random.default_rng(0)  # jitter of the subject dots only
    for i, (param, direction) in enumerate(cases):
        part = decided[(decided["parameter"] == param) & (decided["direction"] == direction)]
        wins, n = int(part["optimized_won"].sum()), len(part)
        share = wins / n if n else np.nan
        ax.bar(i, share if n else 0, 0.6, color="C0", alpha=0.7)
        ax.text(i, (share if n else 0) + 0.02, f"{wins}/{n}", ha="center", fontsize="small")
        per_subject = part.groupby("subject")["optimized_won"].mean()
        ax.scatter(
            i + rng.uniform(-0.18, 0.18, len(per_subject)), per_subject.to_numpy(float),
            color="k", s=12, zorder=3, label="one subject" if i == 0 else None,
        )  # fmt: skip
    labels = [f"{s.PARAMETER_LABELS[p].split(' [')[0]} {d}" for p, d in cases]
    ax.set_xticks(range(len(cases)), labels)
    ax.axhline(0.5, color="0.4", ls="--", lw=1, label="chance (50 %)")
    ax.set_ylim(0, 1.3)
    ax.set_yticks([0, 0.25, 0.5, 0.75, 1.0])
    ax.set_ylabel("Share won by the optimum")
    ax.set_xlabel("Perturbed parameter and direction")
    total_wins, total = int(decided["optimized_won"].sum()), len(decided)
    ax.set_title(
        f"Validation: optimum preferred in {total_wins}/{total} decided pairs "
        f"({len(subjects)} subjects)",
        fontsize="medium",
    )
    ax.legend(fontsize="small", loc="upper center", ncol=2, frameon=False)
    return fig


def validation_wins(handshakes, path: Path) -> Path:
    """validation_figure of a handshakes table as a PNG (says so when there are no pairs)."""
    from quadshake_cli.analysis.validation import validation_pairs

    frame = validation_pairs(handshakes)
    if not frame["decided"].any():
        return not_drawn(path, "Validation", "no decided validation pair in these sessions")
    return _save(validation_figure(frame), path)
