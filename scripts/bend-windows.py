#!/usr/bin/env python3
"""The bend angle of a recorded trial in windows: its mean and half peak-to-peak, with the
command and the envelope beside them (docs/validation/rom-cross-check.md §7).

    python3 scripts/bend-windows.py out/NAME/recordings/TRIAL.mcap [window_s]

Reads `/sensor/bend` (the true angle over the sensor span) and `/controller` of a trial's
MCAP file (scenario `outputs.mcap = true`); needs the `mcap` and `numpy` packages.
"""
import json
import sys

import numpy as np
from mcap.reader import make_reader


def main() -> int:
    if len(sys.argv) not in (2, 3):
        print(__doc__, file=sys.stderr)
        return 2
    window_s = float(sys.argv[2]) if len(sys.argv) == 3 else 5.0
    bend, control = [], []
    with open(sys.argv[1], "rb") as f:
        for _, channel, message in make_reader(f).iter_messages(
            topics=["/sensor/bend", "/controller"]
        ):
            d = json.loads(message.data)
            if channel.topic == "/sensor/bend":
                bend.append((d["t"], d["true_angle_rad"]))
            else:
                control.append((d["t"], d["command"], d["envelope_rad"]))
    if not bend or not control:
        print("no /sensor/bend or /controller messages in the file", file=sys.stderr)
        return 1
    b, c = np.array(bend), np.array(control)
    print("window [s]      bend mean [rad]  half p-p [rad]  command mean  envelope mean [rad]")
    lo = np.floor(b[0, 0])
    while lo < b[-1, 0]:
        mb = (b[:, 0] >= lo) & (b[:, 0] < lo + window_s)
        mc = (c[:, 0] >= lo) & (c[:, 0] < lo + window_s)
        if mb.sum() >= 10 and mc.any():
            x = b[mb, 1]
            print(
                f"{lo:6.1f}-{lo + window_s:6.1f}   {x.mean():+15.3f}  {(x.max() - x.min()) / 2:14.3f}"
                f"  {c[mc, 1].mean():+12.3f}  {c[mc, 2].mean():19.3f}"
            )
        lo += window_s
    return 0


if __name__ == "__main__":
    sys.exit(main())
