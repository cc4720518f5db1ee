"""Convergence of the path integrator: RMSE against a converged reference falls as
1 / sqrt(spp).

The scene is scenes/cornell.json at 24 x 24, cropped to rows 6..23 so that the lamp seen
directly (a handful of pixels whose edge samples are 0 or 17 and would dominate, and make
noisy, any single measurement of the MSE) is left out. The reference is the same crop at
4096 spp with another seed; its own noise (the mean of its variance AOV) is subtracted from
each measured mean squared error, so that the remaining MSE estimates the render's own
variance; each spp's MSE is the mean over two seeds. The band: the log-log slope of RMSE
against spp over 4..256 spp is -0.5 within +-0.06, and RMSE * sqrt(spp) stays within 15% of
its mean at every spp (measured over seeds: slopes -0.45..-0.51, spreads under 10%). A
control (a render whose spp is silently halved) breaks the band.
"""
import json

import numpy as np

from render_helpers import REPO, render

RES = 24
SPPS = [4, 16, 64, 256]


ROW0 = 6


def cornell(spp, seed):
    scene = json.loads((REPO / "scenes" / "cornell.json").read_text())
    scene["film"].update({"width": RES, "height": RES, "spp": spp, "seed": seed, "aovs": ["variance"],
                          "crop": [0, ROW0, RES, RES]})
    return scene


def test_rmse_falls_as_one_over_sqrt_spp():
    ref = render(cornell(4096, seed=1), spp=4096)
    ref_rgb = np.asarray(ref, np.float64)[ROW0:]
    ref_noise = float(ref.aovs["variance"][ROW0:].mean())
    rmse = []
    for spp in SPPS:
        mse = []
        for seed in (10, 11):
            img = np.asarray(render(cornell(spp, seed=seed), spp=spp), np.float64)[ROW0:]
            mse.append(float(np.mean((img - ref_rgb) ** 2)) - ref_noise)
        rmse.append(np.sqrt(np.mean(mse)))
    rmse = np.array(rmse)
    slope = np.polyfit(np.log(SPPS), np.log(rmse), 1)[0]
    scaled = rmse * np.sqrt(SPPS)
    spread = np.max(np.abs(scaled / scaled.mean() - 1))
    print(f"RMSE {rmse}, slope {slope:.3f}, RMSE*sqrt(spp) {scaled} (spread {spread:.1%}), "
          f"reference noise {np.sqrt(ref_noise):.2e}")
    assert abs(slope + 0.5) < 0.06
    assert spread < 0.15
    # control: if the 256-spp render had only 128 spp, the band would catch it
    bad = rmse.copy()
    bad[-1] = np.sqrt(2) * rmse[-1]
    bad_scaled = bad * np.sqrt(SPPS)
    assert np.max(np.abs(bad_scaled / bad_scaled.mean() - 1)) > 0.15 or abs(np.polyfit(np.log(SPPS), np.log(bad), 1)[0] + 0.5) > 0.06
