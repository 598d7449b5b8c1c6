"""A measured-road stand-in for `[road] profile = "FILE.crg"`, written and read back by the
independent PyPI package pyopencrg (not this repository's code).

Run from the repository root:  /work/venv/bin/python reference/opencrg/make_profile_road.py

1. Writes with pyopencrg's writer a 60 m road (u step 0.1 m, 13 long sections from
   v = -1.5 to 1.5 m), gently curved (straight 20 m, then a clothoid to 1/200 1/m), sloped
   (0 -> 2 %), banked (0 -> 1.5 %), and a grid of deterministic roughness
   z = sum_k a_k sin(2 pi u / L_k + p_k) (1 + c_k v) with wavelengths 0.7 .. 12 m and
   amplitudes 1 .. 8 mm, as profile_road_krbi.crg (binary, big-endian f32) and
   profile_road_lrfi.crg (text, 10-character fields).
2. Reads both back with pyopencrg and writes profile_road_golden.json: per file the
   cross-section positions u - u_start and the wheel tracks road.uv_to_z(u_i, +-track/2)
   for the default truck's track of 1.85 m (grid + reference elevation + banking v,
   bilinear).
"""
import json
import os

import numpy as np
import pyopencrg as crg
from pyopencrg import generate

HERE = os.path.dirname(os.path.abspath(__file__))
TRACK = 1.85


def main():
    road = generate.synthetic_road(
        length=60.0, width=3.0, u_inc=0.1, v_inc=0.25,
        curvature=[(20.0, 0.0, 0.0), (40.0, 0.0, 1.0 / 200.0)],
        slope=[(60.0, 0.0, 0.02)],
        banking=[(60.0, 0.0, 0.015)],
    )
    u = road.u[:, None]
    v = road.v[None, :]
    z = np.zeros_like(u * v)
    for a, wl, p, c in [(0.008, 12.0, 0.3, 0.05), (0.004, 5.3, 1.1, -0.1),
                        (0.002, 2.1, 2.0, 0.2), (0.001, 0.7, 0.4, 0.3)]:
        z = z + a * np.sin(2 * np.pi * u / wl + p) * (1 + c * v)
    road.z = z
    out = {"track": TRACK}
    for fmt in ("KRBI", "LRFI"):
        name = f"profile_road_{fmt.lower()}.crg"
        path = os.path.join(HERE, name)
        road.save(path, fmt=fmt)
        r = crg.read(path)
        uu = r.u
        left = r.uv_to_z(uu, np.full(uu.size, TRACK / 2))
        right = r.uv_to_z(uu, np.full(uu.size, -TRACK / 2))
        out[name] = {
            "x": [float(x) for x in uu - uu[0]],
            "left": [float(x) for x in left],
            "right": [float(x) for x in right],
        }
    with open(os.path.join(HERE, "profile_road_golden.json"), "w") as f:
        json.dump(out, f, separators=(",", ":"))


if __name__ == "__main__":
    main()
