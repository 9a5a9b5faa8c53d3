#!/usr/bin/env python3
"""Print the channels of a camsim truth.exr: name, dtype, shape and a few values.

Needs the OpenEXR 3.x Python bindings (pip install OpenEXR numpy). u32 channels (instance_id)
come back as numpy uint32, f32 channels as float32; arrays are (height, width), row 0 at the top.
Usage: read_truth_exr.py truth.exr
"""
import sys

import numpy as np
import OpenEXR

with OpenEXR.File(sys.argv[1], separate_channels=True) as f:  # do not merge R,G,B into "RGB"
    for name, ch in sorted(f.channels().items()):
        a = np.asarray(ch.pixels)
        finite = a[np.isfinite(a)] if a.dtype.kind == "f" else a
        rng = f"min {finite.min()} max {finite.max()}" if finite.size else "no finite values"
        print(f"{name:24s} {str(a.dtype):8s} {a.shape} first {a.ravel()[:4].tolist()} {rng}")
