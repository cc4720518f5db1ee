"""What the texture benchmarks share: the image error and a render that refuses
non-finite samples."""
import math
import sys

import numpy as np


def rmse(a, b, mask=None):
    """Root-mean-square difference of two images, over the pixels of `mask` if given."""
    d = (np.asarray(a, np.float64) - np.asarray(b, np.float64)) ** 2
    if mask is not None:
        d = d[mask]
    return float(math.sqrt(d.mean()))


def render_checked(scene, spp, threads):
    img = scene.render(spp=spp, threads=threads)
    if img.report["nonfinite_samples"] != 0:
        sys.exit(f"non-finite samples in a render: {img.report['nonfinite_samples']}")
    return img
