"""Smoke test of tools/jitter: short runs, every row present, our loops' counts add up.

No figure is judged (no latency is asserted); without cyclictest or root the floor's
rows are 'not available' or 'failed' and the test still holds.
usage: test_jitter.py --jitter tools/jitter --rtloop BIN --bin BIN_DIR --workdir DIR
"""
import argparse
import json
import os
import subprocess
import sys


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--jitter", required=True)
    ap.add_argument("--rtloop", required=True)
    ap.add_argument("--workdir", required=True)
    ap.add_argument("--bin", required=True, help="the build's programs (tools/hil runs fuelpump-fw, fuelpump-plant from there)")
    a = ap.parse_args()
    os.makedirs(a.workdir, exist_ok=True)
    cmd = [sys.executable, a.jitter, "--duration", "0.2s", "--no-plot", "--rtloop", a.rtloop, "--bin", a.bin, "--out", a.workdir,
           "--hybrid-spin-us", "10", "--cpu", "1" if os.cpu_count() and os.cpu_count() > 1 else "0"]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    if p.returncode != 0:
        print(p.stdout, p.stderr)
        return 1
    with open(os.path.join(a.workdir, "jitter.json")) as f:
        doc = json.load(f)
    names = [(r["name"], r["condition"]) for r in doc["runs"]]
    expected = [(n, c) for c in ("idle", "loaded")
                for n in ("cyclictest", "rtloop", "rtloop hybrid 10us", "hil realtime", "hil realtime hybrid 10us")]
    ok = names == expected
    for r in doc["runs"]:
        if r["name"].startswith("rtloop"):
            ok = ok and r["available"] and r["cycles"] + r["skipped_periods"] == r["periods"] == 4000
            ok = ok and (r["privileged"] or "priv NO" in p.stdout)
        if r["name"].startswith("hil realtime") and not r["available"]:
            ok = ok and r["reason"].startswith("not available")
    if not ok:
        print(json.dumps(doc, indent=2))
        print(p.stdout, p.stderr)
        return 1
    print(p.stdout)
    return 0


if __name__ == "__main__":
    sys.exit(main())
