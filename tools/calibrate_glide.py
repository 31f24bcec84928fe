"""Find c_lift_0, c_drag_0 and c_pitch_0 of a preset so its sea-level trim hits targets.

How the calibrated numbers in airdrop_sim/presets/*.yaml were obtained (run once, by
hand; the presets carry the result and say so):

    python tools/calibrate_glide.py gpdas --u 15.49 --w 2.61 --theta-deg -4.2
    python tools/calibrate_glide.py cimsa_p1 --horizontal 14.5 --descent 5.6 --theta-deg -13
"""

import argparse
import dataclasses

from scipy.optimize import least_squares

from airdrop_sim.analysis.trim import trim_glide
from airdrop_sim.model.presets import load_params
from airdrop_sim.model.simulate import Plant


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('preset')
    ap.add_argument('--u', type=float, help='canopy-frame u [m/s]')
    ap.add_argument('--w', type=float, help='canopy-frame w [m/s]')
    ap.add_argument('--horizontal', type=float, help='horizontal speed [m/s]')
    ap.add_argument('--descent', type=float, help='descent speed [m/s]')
    ap.add_argument('--theta-deg', type=float, required=True, help='canopy pitch [deg]')
    args = ap.parse_args()
    base = load_params(args.preset)

    def with_coeffs(z):
        aero = dataclasses.replace(base.canopy.aero, c_lift_0=z[0], c_drag_0=z[1],
                                   c_pitch_0=z[2])
        return dataclasses.replace(base, canopy=dataclasses.replace(base.canopy, aero=aero))

    def residual(z):
        tr = trim_glide(Plant.build(with_coeffs(z)), 0.0)
        if args.u is not None:
            a, b = tr.u_mps - args.u, tr.w_mps - args.w
        else:
            a, b = tr.horizontal_speed_mps - args.horizontal, tr.descent_speed_mps - args.descent
        return [a, b, tr.theta_deg - args.theta_deg]

    a0 = base.canopy.aero
    sol = least_squares(residual, [a0.c_lift_0, a0.c_drag_0, a0.c_pitch_0], xtol=1e-12)
    tr = trim_glide(Plant.build(with_coeffs(sol.x)), 0.0)
    print(f'c_lift_0: {sol.x[0]:.4f}\nc_drag_0: {sol.x[1]:.4f}\nc_pitch_0: {sol.x[2]:.4f}')
    print({k: round(v, 4) for k, v in tr.summary().items()})


if __name__ == '__main__':
    main()
