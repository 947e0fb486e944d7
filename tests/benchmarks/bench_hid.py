"""Decode throughput on every shared tablet recording (run by hand).

    python tests/benchmarks/bench_hid.py [--repeat N]

Prints, per recording, the decoder used, reports decoded / skipped (with reasons) and
reports per second through ``decoder.decode`` (bytes -> PenSample), then the total, and
the descriptor-parse time. Reads ../shared/tablets in place.
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

from sketchmo.app.tablet.errors import NoPenReport
from sketchmo.app.tablet.parser import parse_descriptor
from sketchmo.app.tablet.quirks import load_quirks, make_decoder
from sketchmo.app.tablet.recording import read_recording

SHARED = Path(__file__).resolve().parents[2].parent / "shared" / "tablets"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=20, help="passes over each recording (default 20)")
    args = ap.parse_args()
    quirks = load_quirks()
    total_reports = 0
    total_time = 0.0
    print(f"{'recording':<42} {'decoder':<15} {'decoded':>8} {'skipped':>8}  {'reports/s':>10}  skip reasons")
    for path in sorted((SHARED / "recordings").glob("*.hid")):
        dev = read_recording(path).devices[0]
        reports = [(e.t, e.data) for e in dev.events]
        try:
            dec = make_decoder(dev.descriptor, quirks.for_device(dev.vendor_id, dev.product_id))
        except NoPenReport:
            print(f"{path.name:<42} {'(no pen)':<15} {0:>8} {len(reports):>8}  {'-':>10}  not a pen interface")
            continue
        decode = dec.decode
        start = time.perf_counter()
        for _ in range(args.repeat):
            for t, data in reports:
                decode(data, t)
        elapsed = time.perf_counter() - start
        n = len(reports) * args.repeat
        total_reports += n
        total_time += elapsed
        decoded = dec.stats.decoded // args.repeat
        skipped = {k: v // args.repeat for k, v in dec.stats.skipped.items()}
        print(f"{path.name:<42} {dec.name:<15} {decoded:>8} {sum(skipped.values()):>8}  "
              f"{n / elapsed:>10,.0f}  {', '.join(f'{k}: {v}' for k, v in sorted(skipped.items()))}")
    print(f"{'all recordings':<42} {'':<15} {'':>8} {'':>8}  {total_reports / total_time:>10,.0f}")

    raws = [d.descriptor for f in sorted((SHARED / "descriptors").glob("*.rdesc.txt"))
            for d in read_recording(f).devices]
    start = time.perf_counter()
    for _ in range(args.repeat):
        for raw in raws:
            parse_descriptor(raw)
    per = (time.perf_counter() - start) / (args.repeat * len(raws))
    print(f"descriptor parse: {len(raws)} descriptors ({sum(map(len, raws))} bytes), {per * 1e6:.0f} us each on average")


if __name__ == "__main__":
    main()
