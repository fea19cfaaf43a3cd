#!/usr/bin/env python3
"""ctest driver for tools/plot_case.py.

Runs the plot on the given synthetic traces (written by the C++ CSV writer) and
on CSVs made here: checks the PNGs are produced, and that bad input fails with
a message naming the problem.
"""

import argparse
import math
import os
import subprocess
import sys

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
COLUMNS = ["t_s", "controller", "flow_cmd_lpm", "flow_shaped_lpm", "flowmeter_lpm", "flow_lpm",
           "omega_rpm", "id_A", "iq_A", "ud_V", "uq_V", "u_limit_V"]
failures = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)


def run(plot, *args):
    p = subprocess.run([sys.executable, plot, *args], capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


def check_pngs(prefix, what):
    for kind in ("flow", "currents", "voltage"):
        path = f"{prefix}_{kind}.png"
        ok = os.path.isfile(path) and os.path.getsize(path) > 2000
        if ok:
            with open(path, "rb") as f:
                ok = f.read(8) == PNG_MAGIC
        check(ok, f"{what}: {os.path.basename(path)} is a PNG")


def write_csv(path, columns, rows):
    with open(path, "w", encoding="utf-8") as f:
        f.write(",".join(columns) + "\n")
        for r in rows:
            f.write(",".join(str(x) for x in r) + "\n")


def synthetic_rows(controllers, columns):
    """First-order flow step 20 -> 56 L/min at 0.05 s, per controller."""
    rows = []
    for j, name in enumerate(controllers):
        tau = 0.002 * (j + 1)
        for k in range(0, 2001):
            t = k * 2e-4
            cmd = 20.0 if t < 0.05 else 56.0
            shaped = 20.0 if t < 0.05 else 56.0 - 36.0 * math.exp(-(t - 0.05) / 0.01)
            meter = 20.0 if t < 0.05 else 56.0 - 36.0 * math.exp(-(t - 0.05) / (0.01 + tau))
            rpm = meter * 107.0
            values = {"t_s": t, "controller": name, "flow_cmd_lpm": cmd, "flow_shaped_lpm": shaped,
                      "flowmeter_lpm": meter, "flow_lpm": meter * (1 + 0.02 * math.sin(900 * t)),
                      "omega_rpm": rpm, "id_A": 0.1 * math.sin(900 * t), "iq_A": 0.4 * meter,
                      "ud_V": -0.01 * rpm, "uq_V": 0.025 * rpm, "u_limit_V": 155.88}
            rows.append([values[c] for c in columns])
    return rows


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--plot", required=True)
    ap.add_argument("--scenario", required=True)
    ap.add_argument("--workdir", required=True)
    ap.add_argument("traces", nargs="+")
    a = ap.parse_args()
    os.makedirs(a.workdir, exist_ok=True)

    # 1. Traces from the C++ writer, with the scenario's window and a title.
    prefix = os.path.join(a.workdir, "out", "case1")
    rc, out, err = run(a.plot, "--scenario", a.scenario, "--title", "synthetic Case 1",
                       "--out", prefix, *a.traces)
    check(rc == 0, f"C++-written traces plot (rc={rc}) {err.strip()}")
    check_pngs(prefix, "C++-written traces")

    # 2. One CSV holding two controllers, no scenario (step and window detected).
    both = os.path.join(a.workdir, "two_controllers.csv")
    write_csv(both, COLUMNS, synthetic_rows(["pasmc", "pi"], COLUMNS))
    rc, out, err = run(a.plot, both, "--pump-flow")
    check(rc == 0, f"two controllers in one file (rc={rc}) {err.strip()}")
    check_pngs(os.path.splitext(both)[0], "two controllers in one file")

    # 3. No controller column: labelled by the file name.
    no_label_cols = [c for c in COLUMNS if c != "controller"]
    nolabel = os.path.join(a.workdir, "unlabelled_run.csv")
    write_csv(nolabel, no_label_cols, synthetic_rows(["x"], no_label_cols))
    rc, out, err = run(a.plot, nolabel, "--out", os.path.join(a.workdir, "unlabelled"),
                       "--window", "0.2", "0.4", "--step-at", "0.05")
    check(rc == 0, f"no controller column (rc={rc}) {err.strip()}")
    check_pngs(os.path.join(a.workdir, "unlabelled"), "no controller column")

    # 4. A missing column is named in the error.
    cols = [c for c in COLUMNS if c != "iq_A"]
    bad = os.path.join(a.workdir, "missing_iq.csv")
    write_csv(bad, cols, synthetic_rows(["pi"], cols))
    rc, out, err = run(a.plot, bad, "--out", os.path.join(a.workdir, "missing"))
    check(rc == 2, f"missing column exits with 2 (rc={rc})")
    check("missing column 'iq_A'" in err and "missing_iq.csv" in err,
          f"missing column named: {err.strip()}")
    check(not os.path.exists(os.path.join(a.workdir, "missing_flow.png")), "no PNG on error")

    # 5. A non-number is reported with its line.
    garbage = os.path.join(a.workdir, "garbage.csv")
    rows = synthetic_rows(["pi"], COLUMNS)[:5]
    rows[2][COLUMNS.index("ud_V")] = "oops"
    write_csv(garbage, COLUMNS, rows)
    rc, out, err = run(a.plot, garbage)
    check(rc == 2 and "garbage.csv:4" in err and "'ud_V'" in err, f"bad number located: {err.strip()}")

    # 6. A missing file.
    rc, out, err = run(a.plot, os.path.join(a.workdir, "does_not_exist.csv"))
    check(rc == 2 and "does_not_exist.csv" in err, f"missing file reported: {err.strip()}")

    if failures:
        print(f"{len(failures)} check(s) failed", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
