#!/usr/bin/env python3
"""Paper-style figures of closed-loop simulator traces.

Reads one or more trace CSVs written by the simulator and draws, into PNG files:
  PREFIX_flow.png      flow response (like the paper's Fig. 2/5/6/7/8): demanded and
                       shaped command, each controller's flowmeter output; below, a
                       zoom around the step and one on the steady-state window
  PREFIX_currents.png  d and q currents, and a zoom on the q-current ripple
  PREFIX_voltage.png   |u_dq| against the available voltage, and the shaft speed

Each trace is labelled by its `controller` column (a file may hold several
controllers) or, without that column, by its file name.

Needs python3 with matplotlib (Debian: python3-matplotlib). Example:
  tools/plot_case.py --scenario tools/scenarios/case1.toml --title "Case 1" \\
      --out out/case1 out/case1_pasmc.csv out/case1_smc.csv out/case1_pi.csv
"""

import argparse
import csv
import math
import os
import sys

REQUIRED = (
    "t_s",
    "flow_cmd_lpm",
    "flow_shaped_lpm",
    "flowmeter_lpm",
    "flow_lpm",
    "omega_rpm",
    "id_A",
    "iq_A",
    "ud_V",
    "uq_V",
    "u_limit_V",
)
OPTIONAL_NUMERIC = ("u_dq_cmd_V", "voltage_limited")
PROG = os.path.basename(sys.argv[0]) if sys.argv and sys.argv[0] else "plot_case.py"


class InputError(Exception):
    """A problem with the user's input: reported without a traceback."""


def fail(message):
    print(f"{PROG}: error: {message}", file=sys.stderr)
    sys.exit(2)


def import_matplotlib():
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import numpy as np
    except ImportError as e:
        fail(
            f"{e}: this python ({sys.executable}) has no matplotlib/numpy; "
            "install python3-matplotlib and run the script with the system python3"
        )
    return plt, np


# ---------------------------------------------------------------- input


class Trace:
    def __init__(self, label, source, columns):
        self.label = label
        self.source = source
        self.c = columns  # column name -> numpy array

    def __getitem__(self, name):
        return self.c[name]

    def has(self, name):
        return name in self.c


def read_traces(path, np):
    """All traces of one CSV: one per distinct value of its `controller` column."""
    try:
        f = open(path, newline="", encoding="utf-8-sig")
    except OSError as e:
        raise InputError(f"{path}: cannot open: {e.strerror}")
    with f:
        reader = csv.reader(f)
        header = None
        for row in reader:
            if row and any(cell.strip() for cell in row):
                header = [cell.strip() for cell in row]
                break
        if header is None:
            raise InputError(f"{path}: empty file, expected a header row")
        missing = [c for c in REQUIRED if c not in header]
        if missing:
            plural = "s" if len(missing) > 1 else ""
            raise InputError(
                f"{path}: missing column{plural} {', '.join(repr(c) for c in missing)} "
                f"(columns found: {', '.join(header)})"
            )
        index = {name: i for i, name in enumerate(header)}
        numeric = [c for c in REQUIRED + OPTIONAL_NUMERIC if c in index]
        groups = {}
        for row in reader:
            line = reader.line_num
            if not row or not any(cell.strip() for cell in row):
                continue
            if len(row) != len(header):
                raise InputError(f"{path}:{line}: {len(row)} fields, the header has {len(header)}")
            label = row[index["controller"]].strip() if "controller" in index else ""
            group = groups.setdefault(label, {c: [] for c in numeric})
            for c in numeric:
                text = row[index[c]].strip()
                try:
                    group[c].append(float(text))
                except ValueError:
                    raise InputError(f"{path}:{line}: column {c!r}: {text!r} is not a number")
    if not groups:
        raise InputError(f"{path}: no data rows")
    stem = os.path.splitext(os.path.basename(path))[0]
    traces = []
    for label, cols in groups.items():
        arrays = {c: np.asarray(v, dtype=float) for c, v in cols.items()}
        if arrays["t_s"].size < 2:
            raise InputError(f"{path}: trace {label or stem!r} has fewer than 2 samples")
        traces.append(Trace(label or stem, path, arrays))
    return traces


def unique_labels(traces):
    seen = {}
    for tr in traces:
        seen[tr.label] = seen.get(tr.label, 0) + 1
    for tr in traces:
        if seen[tr.label] > 1:
            tr.label = f"{tr.label} ({os.path.splitext(os.path.basename(tr.source))[0]})"


def read_scenario_metrics(path):
    """step_at_s and the window from a scenario file's [metrics] table."""
    try:
        import tomllib
    except ImportError:
        raise InputError("--scenario needs python 3.11 or later (tomllib)")
    try:
        with open(path, "rb") as f:
            doc = tomllib.load(f)
    except OSError as e:
        raise InputError(f"{path}: cannot open: {e.strerror}")
    except tomllib.TOMLDecodeError as e:
        raise InputError(f"{path}: {e}")
    m = doc.get("metrics", {})
    window = None
    if "window_from_s" in m and "window_to_s" in m:
        window = (float(m["window_from_s"]), float(m["window_to_s"]))
    step = float(m["step_at_s"]) if "step_at_s" in m else None
    return step, window, doc.get("name")


# ---------------------------------------------------------------- helpers


def detect_step(tr, np):
    """Time of the largest jump of the raw command, or None if it is constant."""
    cmd = tr["flow_cmd_lpm"]
    jumps = np.abs(np.diff(cmd))
    if jumps.size == 0 or not np.isfinite(jumps).any():
        return None
    k = int(np.nanargmax(jumps))
    if jumps[k] <= 1e-9 * max(1.0, float(np.nanmax(np.abs(cmd)))):
        return None
    return float(tr["t_s"][k + 1])


def command_before(tr, t_step, np):
    """The raw command at the last sample before the step (half a sample of margin)."""
    t = tr["t_s"]
    dt = (float(t[-1]) - float(t[0])) / (t.size - 1)
    k = int(np.searchsorted(t, t_step - 0.5 * dt, side="right")) - 1
    return float(tr["flow_cmd_lpm"][max(k, 0)])


def value_at(tr, name, t, np):
    return float(np.interp(t, tr["t_s"], tr[name]))


def set_ylim_from(ax, series, x0, x1, np, min_span=0.0):
    """y limits of the data inside [x0, x1] (matplotlib scales y on the whole data)."""
    lo, hi = math.inf, -math.inf
    for t, y in series:
        sel = (t >= x0) & (t <= x1) & np.isfinite(y)
        if sel.any():
            lo = min(lo, float(y[sel].min()))
            hi = max(hi, float(y[sel].max()))
    if not math.isfinite(lo):
        return
    span = max(hi - lo, min_span, 1e-9 * max(abs(lo), abs(hi), 1.0))
    mid = 0.5 * (lo + hi)
    ax.set_ylim(mid - 0.55 * span, mid + 0.55 * span)


def finish(fig, path, dpi, title):
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    print(path)


# ---------------------------------------------------------------- figures


def plot_flow(plt, np, traces, ref, step_at, zoom, window, args, path):
    fig = plt.figure(figsize=(10, 7.5))
    gs = fig.add_gridspec(2, 2, height_ratios=[1.25, 1.0])
    ax_all = fig.add_subplot(gs[0, :])
    ax_step = fig.add_subplot(gs[1, 0])
    ax_ss = fig.add_subplot(gs[1, 1])
    t_ref = ref["t_s"]

    def draw(ax, legend):
        ax.plot(t_ref, ref["flow_cmd_lpm"], color="0.55", ls="--", lw=1.0,
                label="demanded flow" if legend else None)
        ax.plot(t_ref, ref["flow_shaped_lpm"], color="k", lw=1.3,
                label="shaped command 1/(0.01s+1)" if legend else None)
        for i, tr in enumerate(traces):
            color = f"C{i}"
            if args.pump_flow:
                ax.plot(tr["t_s"], tr["flow_lpm"], color=color, lw=0.6, alpha=0.35,
                        label=f"{tr.label} pump flow" if legend else None)
            ax.plot(tr["t_s"], tr["flowmeter_lpm"], color=color, lw=1.2,
                    label=tr.label if legend else None)
        ax.set_xlabel("t / s")
        ax.set_ylabel("flow / (L/min)")
        ax.ticklabel_format(axis="y", useOffset=False)
        ax.grid(True, alpha=0.3)

    draw(ax_all, True)
    ax_all.set_xlim(float(t_ref[0]), float(t_ref[-1]))
    ax_all.legend(loc="best", fontsize=8)
    ax_all.set_title("flow response")

    # Zoom on the step, with the 90 % line the rise time refers to.
    draw(ax_step, False)
    ax_step.set_xlim(*zoom)
    zoom_series = [(tr["t_s"], tr["flowmeter_lpm"]) for tr in traces]
    zoom_series.append((t_ref, ref["flow_shaped_lpm"]))
    if step_at is not None:
        before = command_before(ref, step_at, np)
        after = value_at(ref, "flow_cmd_lpm", min(zoom[1], float(t_ref[-1])), np)
        if after != before:
            ax_step.axhline(before + 0.9 * (after - before), color="0.4", ls=":", lw=0.9)
            ax_step.axvline(step_at, color="0.4", ls=":", lw=0.9)
        zoom_series.append((t_ref, ref["flow_cmd_lpm"]))
    set_ylim_from(ax_step, zoom_series, zoom[0], zoom[1], np)
    ax_step.set_title("around the step (dotted: 90 % of the step)", fontsize=9)
    ax_all.axvspan(zoom[0], zoom[1], color="C7", alpha=0.08)

    # Zoom on the steady-state window (where the tracking errors are taken).
    draw(ax_ss, False)
    ax_ss.set_xlim(*window)
    set_ylim_from(ax_ss, [(tr["t_s"], tr["flowmeter_lpm"]) for tr in traces]
                  + [(t_ref, ref["flow_shaped_lpm"])], window[0], window[1], np,
                  min_span=0.05)
    ax_ss.set_title(f"steady state {window[0]:.4g}-{window[1]:.4g} s", fontsize=9)
    ax_all.axvspan(window[0], window[1], color="C2", alpha=0.06)
    finish(fig, path, args.dpi, args.title)
    plt.close(fig)


def plot_currents(plt, np, traces, window, args, path):
    fig, axes = plt.subplots(3, 1, figsize=(10, 8))
    ax_d, ax_q, ax_zoom = axes
    for i, tr in enumerate(traces):
        color = f"C{i}"
        ax_d.plot(tr["t_s"], tr["id_A"], color=color, lw=0.9, label=tr.label)
        ax_q.plot(tr["t_s"], tr["iq_A"], color=color, lw=0.9, label=tr.label)
        ax_zoom.plot(tr["t_s"], tr["iq_A"], color=color, lw=0.9, label=tr.label)
    t0, t1 = float(traces[0]["t_s"][0]), float(traces[0]["t_s"][-1])
    for ax, name in ((ax_d, "i_d / A"), (ax_q, "i_q / A")):
        ax.set_xlim(t0, t1)
        ax.ticklabel_format(axis="y", useOffset=False)
        ax.set_ylabel(name)
        ax.grid(True, alpha=0.3)
    ax_d.legend(loc="best", fontsize=8)
    ax_d.set_title("d-axis current")
    ax_q.set_title("q-axis current")
    z0 = window[0]
    z1 = min(window[1], window[0] + args.ripple_ms * 1e-3)
    ax_zoom.set_xlim(z0, z1)
    set_ylim_from(ax_zoom, [(tr["t_s"], tr["iq_A"]) for tr in traces], z0, z1, np, min_span=0.1)
    ax_zoom.set_ylabel("i_q / A")
    ax_zoom.ticklabel_format(axis="y", useOffset=False)
    ax_zoom.set_title(f"q-axis current ripple, {z0:.4g}-{z1:.4g} s", fontsize=9)
    ax_zoom.grid(True, alpha=0.3)
    ax_zoom.set_xlabel("t / s")
    finish(fig, path, args.dpi, args.title)
    plt.close(fig)


def plot_voltage(plt, np, traces, args, path):
    fig, (ax_u, ax_w) = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
    limits = [tr["u_limit_V"] for tr in traces]
    same_limit = all(
        lim.shape == limits[0].shape and np.allclose(lim, limits[0], equal_nan=True) for lim in limits
    )
    for i, tr in enumerate(traces):
        color = f"C{i}"
        u = np.hypot(tr["ud_V"], tr["uq_V"])
        label = f"{tr.label} |u_dq| applied"
        if tr.has("voltage_limited"):
            share = float(np.mean(tr["voltage_limited"] > 0.5))
            label += f" (limited {100.0 * share:.1f} % of samples)"
        ax_u.plot(tr["t_s"], u, color=color, lw=0.9, label=label)
        if tr.has("u_dq_cmd_V"):
            ax_u.plot(tr["t_s"], tr["u_dq_cmd_V"], color=color, lw=0.6, ls=":", alpha=0.8,
                      label=f"{tr.label} |u_dq| commanded")
        if not same_limit:
            ax_u.plot(tr["t_s"], tr["u_limit_V"], color=color, lw=1.0, ls="--",
                      label=f"{tr.label} limit")
        ax_w.plot(tr["t_s"], tr["omega_rpm"], color=color, lw=0.9, label=tr.label)
    if same_limit:
        ax_u.plot(traces[0]["t_s"], limits[0], color="k", lw=1.2, ls="--", label="voltage limit")
    ax_u.set_ylabel("|u_dq| / V")
    ax_u.set_title("voltage magnitude against the limit")
    ax_u.grid(True, alpha=0.3)
    ax_u.legend(loc="best", fontsize=8)
    ax_w.set_ylabel("speed / rpm")
    ax_w.set_xlabel("t / s")
    ax_w.set_title("shaft speed")
    ax_w.grid(True, alpha=0.3)
    ax_w.legend(loc="best", fontsize=8)
    ax_w.set_xlim(float(traces[0]["t_s"][0]), float(traces[0]["t_s"][-1]))
    finish(fig, path, args.dpi, args.title)
    plt.close(fig)


# ---------------------------------------------------------------- main


def parse_args(argv):
    p = argparse.ArgumentParser(
        description="Paper-style PNG figures (flow, d/q currents, voltage) of simulator trace CSVs.",
        epilog="Required columns: " + ", ".join(REQUIRED)
        + "; optional: controller, " + ", ".join(OPTIONAL_NUMERIC) + ".",
    )
    p.add_argument("csv", nargs="+", help="trace CSV(s) written by the simulator")
    p.add_argument("--out", metavar="PREFIX",
                   help="output prefix: writes PREFIX_flow.png, PREFIX_currents.png, "
                        "PREFIX_voltage.png (default: the first CSV without its extension)")
    p.add_argument("--title", default=None, help="figure title")
    p.add_argument("--scenario", metavar="FILE.toml",
                   help="take the step time and steady-state window from this scenario's [metrics]")
    p.add_argument("--step-at", type=float, metavar="S",
                   help="step time (default: scenario, else the largest jump of flow_cmd_lpm)")
    p.add_argument("--window", type=float, nargs=2, metavar=("FROM", "TO"),
                   help="steady-state window in s (default: scenario, else the last third of the run)")
    p.add_argument("--zoom", type=float, nargs=2, metavar=("FROM", "TO"),
                   help="time range of the step zoom (default: step - 5 ms to step + 60 ms)")
    p.add_argument("--ripple-ms", type=float, default=10.0,
                   help="length of the q-current ripple zoom from the window start (default 10)")
    p.add_argument("--pump-flow", action="store_true",
                   help="also draw the actual pump flow (flow_lpm, with the mesh ripple)")
    p.add_argument("--dpi", type=int, default=150)
    return p.parse_args(argv)


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    plt, np = import_matplotlib()
    try:
        traces = []
        for path in args.csv:
            traces.extend(read_traces(path, np))
        unique_labels(traces)

        step_at, window = None, None
        if args.scenario:
            step_at, window, name = read_scenario_metrics(args.scenario)
            if args.title is None and name:
                args.title = name
        if args.step_at is not None:
            step_at = args.step_at
        if args.window is not None:
            window = tuple(args.window)

        ref = traces[0]
        t0, t1 = float(ref["t_s"][0]), float(ref["t_s"][-1])
        if step_at is None:
            step_at = detect_step(ref, np)
        if window is None:
            window = (t0 + 2.0 * (t1 - t0) / 3.0, t1)
        if not window[1] > window[0]:
            raise InputError(f"the window {window[0]:g}-{window[1]:g} s is empty")
        if args.zoom is not None:
            zoom = tuple(args.zoom)
        elif step_at is not None:
            zoom = (max(t0, step_at - 0.005), min(t1, step_at + 0.06))
        else:
            zoom = (t0, min(t1, t0 + 0.065))
        if not zoom[1] > zoom[0]:
            raise InputError(f"the zoom {zoom[0]:g}-{zoom[1]:g} s is empty")
    except InputError as e:
        fail(str(e))

    prefix = args.out if args.out else os.path.splitext(args.csv[0])[0]
    out_dir = os.path.dirname(prefix)
    if out_dir:
        os.makedirs(out_dir, exist_ok=True)
    plot_flow(plt, np, traces, ref, step_at, zoom, window, args, f"{prefix}_flow.png")
    plot_currents(plt, np, traces, window, args, f"{prefix}_currents.png")
    plot_voltage(plt, np, traces, args, f"{prefix}_voltage.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
