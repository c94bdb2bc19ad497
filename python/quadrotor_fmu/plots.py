"""Figures of the Monte Carlo study: PNG through matplotlib when it is installed, else SVG written
by hand (no dependency).

    distributions.{png,svg}  per metric (RMS e_x, e_y, e_z, TV(U1) per second), one box per method:
                             box = percentiles 25..75, line = median, whiskers = percentiles 5..95,
                             dots = the runs outside the whiskers; completed runs only.
    error_vs_mass.{png,svg}  RMS e_z and max |e_z| against the mass factor, one colour per method;
                             crosses = failed runs (FMU errors at their last recorded values); the
                             dashed line is the failure limit on max |e_z|.
A log axis is used when the values are positive and span more than a factor 50.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Sequence
from xml.sax.saxutils import escape

import numpy as np

COLORS = {1: "#1f77b4", 2: "#ff7f0e", 3: "#2ca02c"}
NAMES = {1: "two_smc", 2: "standard_bp", 3: "improved_bp"}
DIST_METRICS = (("rms_ex", "RMS e_x (m)"), ("rms_ey", "RMS e_y (m)"), ("rms_ez", "RMS e_z (m)"),
                ("tv_U1_per_s", "TV(U1) per second (N/s)"))


def _values(rows, method, key, completed_only=True) -> np.ndarray:
    v = np.array([r[key] for r in rows if r["method"] == method and (r["status"] == "ok" or not completed_only)],
                 dtype=float)
    return v[np.isfinite(v)]


def _box_stats(v: np.ndarray) -> dict[str, Any] | None:
    if v.size == 0:
        return None
    p5, q1, med, q3, p95 = np.percentile(v, [5, 25, 50, 75, 95])
    return {"med": med, "q1": q1, "q3": q3, "whislo": p5, "whishi": p95,
            "fliers": v[(v < p5) | (v > p95)]}


def _use_log(values: Sequence[float]) -> bool:
    v = np.asarray([x for x in values if math.isfinite(x)], dtype=float)
    return v.size > 0 and bool(np.all(v > 0)) and v.max() / v.min() > 50


def write_plots(rows: Sequence[dict[str, Any]], methods: Sequence[int], out_dir: Path,
                ez_limit: float = 0.5) -> dict[str, Path]:
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt  # noqa: F401
    except ImportError:
        return _svg_plots(rows, methods, Path(out_dir), ez_limit)
    return _mpl_plots(rows, methods, Path(out_dir), ez_limit)


# --- matplotlib ----------------------------------------------------------------------------------

def _mpl_plots(rows, methods, out_dir: Path, ez_limit: float) -> dict[str, Path]:
    import matplotlib.pyplot as plt

    files = {}
    fig, axes = plt.subplots(2, 2, figsize=(10, 7.5))
    for ax, (key, label) in zip(axes.flat, DIST_METRICS):
        stats, labels, allv = [], [], []
        for m in methods:
            s = _box_stats(_values(rows, m, key))
            if s is not None:
                stats.append(s)
                labels.append(NAMES[m])
                allv += [s["whislo"], s["whishi"], *s["fliers"]]
        if stats:
            bp = ax.bxp(stats, showfliers=True, patch_artist=True)
            for patch, m in zip(bp["boxes"], [m for m in methods if _values(rows, m, key).size]):
                patch.set_facecolor(COLORS[m])
                patch.set_alpha(0.5)
            ax.set_xticks(range(1, len(labels) + 1), labels)
            if _use_log(allv):
                ax.set_yscale("log")
        ax.set_title(label)
        ax.grid(True, axis="y", alpha=0.3)
    fig.suptitle("Monte Carlo: distributions per method (whiskers p5..p95)")
    fig.tight_layout()
    files["distributions.png"] = out_dir / "distributions.png"
    fig.savefig(files["distributions.png"], dpi=110)
    plt.close(fig)

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    for ax, (key, label) in zip(axes, (("rms_ez", "RMS e_z (m)"), ("max_abs_ez", "max |e_z| (m)"))):
        allv = []
        for m in methods:
            for failed, marker in ((0, "o"), (1, "x")):
                pts = [(r["mass_factor"], r[key]) for r in rows
                       if r["method"] == m and int(r["failed"]) == failed and math.isfinite(r[key])]
                if pts:
                    x, y = zip(*pts)
                    allv += y
                    ax.scatter(x, y, s=12, marker=marker, color=COLORS[m], alpha=0.7,
                               label=NAMES[m] + (" (failed)" if failed else ""))
        if key == "max_abs_ez":
            ax.axhline(ez_limit, color="k", ls="--", lw=1, label=f"limit {ez_limit:g} m")
            allv.append(ez_limit)
        if _use_log(allv):
            ax.set_yscale("log")
        ax.set_xlabel("mass factor m / m0")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("Monte Carlo: height error vs mass factor")
    fig.tight_layout()
    files["error_vs_mass.png"] = out_dir / "error_vs_mass.png"
    fig.savefig(files["error_vs_mass.png"], dpi=110)
    plt.close(fig)
    return files


# --- SVG by hand --------------------------------------------------------------------------------------

def _fmt(v: float) -> str:
    if v == 0:
        return "0"
    a = abs(v)
    if a >= 1e4 or a < 1e-3:
        m, e = f"{v:.0e}".split("e")
        return f"{m}e{int(e)}"
    return f"{v:.6g}"


def _nice_ticks(lo: float, hi: float, n: int = 5) -> list[float]:
    if not (math.isfinite(lo) and math.isfinite(hi)) or hi <= lo:
        return [lo]
    raw = (hi - lo) / n
    mag = 10 ** math.floor(math.log10(raw))
    step = next(s * mag for s in (1, 2, 2.5, 5, 10) if s * mag >= raw)
    start = math.ceil(lo / step - 1e-9) * step
    ticks, t = [], start
    while t <= hi + 1e-9 * step:
        ticks.append(round(t / step) * step)
        t += step
    return ticks


def _log_ticks(lo: float, hi: float) -> list[float]:
    a, b = math.floor(math.log10(lo)), math.ceil(math.log10(hi))
    ticks = [10.0 ** k for k in range(a, b + 1) if lo * (1 - 1e-9) <= 10.0 ** k <= hi * (1 + 1e-9)]
    if len(ticks) < 2:
        ticks = sorted({m * 10.0 ** k for k in range(a - 1, b + 1) for m in (1, 2, 5)
                        if lo * (1 - 1e-9) <= m * 10.0 ** k <= hi * (1 + 1e-9)})
    return ticks


class _Svg:
    def __init__(self, width: int, height: int):
        self.w, self.h = width, height
        self.parts: list[str] = []

    def add(self, s: str) -> None:
        self.parts.append(s)

    def line(self, x1, y1, x2, y2, stroke="#000", width=1.0, dash: str | None = None, opacity=1.0):
        d = f' stroke-dasharray="{dash}"' if dash else ""
        self.add(f'<line x1="{x1:.2f}" y1="{y1:.2f}" x2="{x2:.2f}" y2="{y2:.2f}" stroke="{stroke}" '
                 f'stroke-width="{width}" stroke-opacity="{opacity}"{d}/>')

    def rect(self, x, y, w, h, fill="none", stroke="#000", opacity=1.0):
        self.add(f'<rect x="{x:.2f}" y="{y:.2f}" width="{max(w, 0):.2f}" height="{max(h, 0):.2f}" fill="{fill}" '
                 f'fill-opacity="{opacity}" stroke="{stroke}"/>')

    def circle(self, cx, cy, r, fill, opacity=0.7):
        self.add(f'<circle cx="{cx:.2f}" cy="{cy:.2f}" r="{r}" fill="{fill}" fill-opacity="{opacity}"/>')

    def cross(self, cx, cy, r, stroke):
        self.line(cx - r, cy - r, cx + r, cy + r, stroke, 1.3)
        self.line(cx - r, cy + r, cx + r, cy - r, stroke, 1.3)

    def text(self, x, y, s, size=11, anchor="middle", rotate: float | None = None, weight="normal"):
        tr = f' transform="rotate({rotate} {x:.2f} {y:.2f})"' if rotate is not None else ""
        self.add(f'<text x="{x:.2f}" y="{y:.2f}" font-size="{size}" font-family="sans-serif" '
                 f'text-anchor="{anchor}" font-weight="{weight}"{tr}>{escape(s)}</text>')

    def render(self) -> str:
        return (f'<svg xmlns="http://www.w3.org/2000/svg" width="{self.w}" height="{self.h}" '
                f'viewBox="0 0 {self.w} {self.h}">\n<rect width="100%" height="100%" fill="#fff"/>\n'
                + "\n".join(self.parts) + "\n</svg>\n")


class _Axes:
    """A panel at (x, y, w, h) in pixels with a data range; draws frame, grid, ticks, labels."""

    def __init__(self, svg: _Svg, x, y, w, h, xlim, ylim, *, ylog=False, title="", xlabel="", ylabel="",
                 xcats: Sequence[str] | None = None):
        self.svg, self.x, self.y, self.w, self.h = svg, x, y, w, h
        self.ylog = ylog
        lo, hi = ylim
        if ylog:
            lo, hi = lo / 1.5, hi * 1.5
        else:
            pad = (hi - lo) * 0.05 or max(abs(hi), 1.0) * 0.05
            lo, hi = lo - pad, hi + pad
        self.ylim = (lo, hi)
        xpad = (xlim[1] - xlim[0]) * 0.04 or 0.05
        self.xlim = (xlim[0] - xpad, xlim[1] + xpad) if xcats is None else xlim
        yt = _log_ticks(lo, hi) if ylog else _nice_ticks(lo, hi)
        for t in yt:
            py = self.py(t)
            svg.line(x, py, x + w, py, "#ccc", 0.6)
            svg.text(x - 5, py + 4, _fmt(t), 10, "end")
        if xcats is None:
            for t in _nice_ticks(*self.xlim):
                px = self.px(t)
                svg.line(px, y + h, px, y + h + 4)
                svg.text(px, y + h + 16, _fmt(t), 10)
        else:
            for i, c in enumerate(xcats):
                svg.text(self.px(i), y + h + 16, c, 10)
        svg.rect(x, y, w, h)
        svg.text(x + w / 2, y - 8, title, 12, weight="bold")
        if xlabel:
            svg.text(x + w / 2, y + h + 34, xlabel, 11)
        if ylabel:
            svg.text(x - 52, y + h / 2, ylabel, 11, rotate=-90)

    def px(self, v: float) -> float:
        lo, hi = self.xlim
        return self.x + (v - lo) / (hi - lo) * self.w

    def py(self, v: float) -> float:
        lo, hi = self.ylim
        if self.ylog:
            v, lo, hi = math.log10(max(v, 1e-300)), math.log10(lo), math.log10(hi)
        return self.y + self.h - (v - lo) / (hi - lo) * self.h


def _legend(svg: _Svg, x, y, items: Sequence[tuple[str, str, str]]):
    """A one-line legend starting at (x, y)."""
    for label, color, kind in items:
        if kind == "cross":
            svg.cross(x + 4, y - 4, 3.5, color)
        elif kind == "dash":
            svg.line(x - 2, y - 4, x + 10, y - 4, color, 1, "4 3")
        else:
            svg.circle(x + 4, y - 4, 3.5, color)
        svg.text(x + 14, y, label, 10, "start")
        x += 26 + 6 * len(label)


def _svg_plots(rows, methods, out_dir: Path, ez_limit: float) -> dict[str, Path]:
    files = {}
    # distributions: 2 x 2 panels of box plots.
    svg = _Svg(900, 660)
    svg.text(450, 22, "Monte Carlo: distributions per method (box p25..p75, whiskers p5..p95)", 14, weight="bold")
    for i, (key, label) in enumerate(DIST_METRICS):
        px, py = 90 + (i % 2) * 430, 60 + (i // 2) * 305
        stats = [(m, _box_stats(_values(rows, m, key))) for m in methods]
        allv = [v for _, s in stats if s for v in (s["whislo"], s["whishi"], s["q1"], s["q3"], *s["fliers"])]
        if not allv:
            allv = [0.0, 1.0]
        log = _use_log(allv)
        ax = _Axes(svg, px, py, 340, 230, (-0.5, len(methods) - 0.5), (min(allv), max(allv)), ylog=log,
                   title=label, xcats=[NAMES[m] for m in methods])
        for j, (m, s) in enumerate(stats):
            if s is None:
                svg.text(ax.px(j), py + 115, "no data", 10)
                continue
            c, half = ax.px(j), 40
            svg.line(c, ax.py(s["whislo"]), c, ax.py(s["q1"]))
            svg.line(c, ax.py(s["q3"]), c, ax.py(s["whishi"]))
            svg.line(c - half / 2, ax.py(s["whislo"]), c + half / 2, ax.py(s["whislo"]))
            svg.line(c - half / 2, ax.py(s["whishi"]), c + half / 2, ax.py(s["whishi"]))
            svg.rect(c - half, ax.py(s["q3"]), 2 * half, ax.py(s["q1"]) - ax.py(s["q3"]), COLORS[m], "#000", 0.5)
            svg.line(c - half, ax.py(s["med"]), c + half, ax.py(s["med"]), "#000", 2)
            for v in s["fliers"]:
                svg.circle(c, ax.py(v), 1.8, COLORS[m], 0.6)
    files["distributions.svg"] = out_dir / "distributions.svg"
    files["distributions.svg"].write_text(svg.render())

    # error vs mass factor: two scatter panels.
    svg = _Svg(1000, 430)
    svg.text(500, 22, "Monte Carlo: height error vs mass factor (crosses: failed runs)", 14, weight="bold")
    xs = [r["mass_factor"] for r in rows if math.isfinite(r["mass_factor"])] or [1.0]
    for i, (key, label) in enumerate((("rms_ez", "RMS e_z (m)"), ("max_abs_ez", "max |e_z| (m)"))):
        px = 90 + i * 480
        pts = [r for r in rows if math.isfinite(r[key])]
        ys = [r[key] for r in pts] + ([ez_limit] if key == "max_abs_ez" else [])
        if not ys:
            ys = [0.0, 1.0]
        ax = _Axes(svg, px, 60, 370, 290, (min(xs), max(xs)), (min(ys), max(ys)), ylog=_use_log(ys),
                   title=label, xlabel="mass factor m / m0")
        for r in pts:
            x, y = ax.px(r["mass_factor"]), ax.py(r[key])
            if int(r["failed"]):
                svg.cross(x, y, 3, COLORS.get(r["method"], "#000"))
            else:
                svg.circle(x, y, 2.2, COLORS.get(r["method"], "#000"))
        if key == "max_abs_ez":
            svg.line(px, ax.py(ez_limit), px + 370, ax.py(ez_limit), "#000", 1, "5 4")
        items = [(NAMES[m], COLORS[m], "dot") for m in methods] + [("failed", "#555", "cross")]
        if key == "max_abs_ez":
            items.append((f"limit {ez_limit:g} m", "#000", "dash"))
        _legend(svg, px, 412, items)
    files["error_vs_mass.svg"] = out_dir / "error_vs_mass.svg"
    files["error_vs_mass.svg"].write_text(svg.render())
    return files
