"""Plots of the model analyses (matplotlib, Agg backend: files only, no screen)."""

from __future__ import annotations

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from airdrop_sim.model import state as st  # noqa: E402
from airdrop_sim.model.rotations import euler_from_quat  # noqa: E402

_LONGITUDINAL = ('short_period', 'phugoid', 'payload_pitch')


def plot_root_loci(preset: str, points, path: str) -> None:
    """Root loci of every named mode against altitude and line length (seed 000 Fig. 3-6).

    Points sharing a line/span ratio are joined in altitude order; arrows point towards
    increasing altitude (or increasing line/span when there is one altitude).
    """
    fig, axes = plt.subplots(1, 2, figsize=(13, 5.5))
    names = sorted({m['name'] for p in points for m in p['modes'] if m['name'] != 'heading'})
    colours = dict(zip(names, plt.cm.tab10(np.linspace(0, 1, max(len(names), 1)))))
    ratios = sorted({round(p['line_to_span'], 6) for p in points})
    altitudes = sorted({p['altitude_m'] for p in points})
    vary = 'altitude_m' if len(altitudes) > 1 else 'line_to_span'
    groups = ([[p for p in points if round(p['line_to_span'], 6) == r] for r in ratios]
              if vary == 'altitude_m' else [points])
    for group in groups:
        group = sorted(group, key=lambda p: p[vary])
        for name in names:
            pts = [next((m['eigenvalue'] for m in p['modes'] if m['name'] == name), None)
                   for p in group]
            pts = np.array([q for q in pts if q is not None])
            if len(pts) == 0:
                continue
            ax = axes[0] if name in _LONGITUDINAL else axes[1]
            for sign in (1, -1):
                ax.plot(pts[:, 0], sign * pts[:, 1], '-o', ms=3, color=colours[name],
                        label=name if sign == 1 else None)
            if len(pts) > 1:
                ax.annotate('', xy=pts[-1], xytext=pts[-2],
                            arrowprops=dict(arrowstyle='->', color=colours[name]))
    for ax, title in zip(axes, ('longitudinal', 'lateral-directional')):
        handles, labels = ax.get_legend_handles_labels()
        uniq = dict(zip(labels, handles))
        ax.legend(uniq.values(), uniq.keys(), fontsize=8)
        ax.axvline(0, color='k', lw=0.5)
        ax.axhline(0, color='k', lw=0.5)
        ax.set_xlabel('real part [1/s]')
        ax.set_ylabel('imaginary part [rad/s]')
        ax.set_title(f'{preset}: {title} modes')
        ax.grid(alpha=0.3)
    what = ('altitude ' + ', '.join(f'{a:.0f}' for a in altitudes) + ' m'
            if vary == 'altitude_m' else
            'line/span ' + ', '.join(f'{r:.2f}' for r in ratios))
    fig.suptitle(f'root loci, arrows towards increasing {what}')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_glide(preset: str, traj, path: str) -> None:
    """Ground track, altitude, speeds and attitudes of a simulated glide."""
    x = traj.x
    t = traj.t_s
    pos = x[:, st.JOINT_POSITION_NED]
    vel = x[:, st.JOINT_VELOCITY_NED]
    eul_c = np.degrees(np.array([euler_from_quat(q) for q in x[:, st.CANOPY_QUAT]]))
    eul_b = np.degrees(np.array([euler_from_quat(q) for q in x[:, st.PAYLOAD_QUAT]]))
    fig, ax = plt.subplots(2, 2, figsize=(12, 8))
    ax[0, 0].plot(pos[:, 1], pos[:, 0])
    ax[0, 0].plot(pos[0, 1], pos[0, 0], 'go', label='start')
    ax[0, 0].plot(pos[-1, 1], pos[-1, 0], 'rs', label='end')
    ax[0, 0].set_xlabel('east [m]')
    ax[0, 0].set_ylabel('north [m]')
    ax[0, 0].axis('equal')
    ax[0, 0].legend()
    ax[0, 0].set_title('ground track of the confluence point')
    ax[0, 1].plot(t, -pos[:, 2])
    ax[0, 1].set_xlabel('t [s]')
    ax[0, 1].set_ylabel('height [m]')
    ax[0, 1].set_title('height above ground')
    ax[1, 0].plot(t, np.hypot(vel[:, 0], vel[:, 1]), label='horizontal')
    ax[1, 0].plot(t, vel[:, 2], label='descent')
    ax[1, 0].plot(t, traj.controls[:, 0], '--', label='brake left (fraction)')
    ax[1, 0].plot(t, traj.controls[:, 1], '--', label='brake right (fraction)')
    ax[1, 0].set_xlabel('t [s]')
    ax[1, 0].set_ylabel('[m/s]')
    ax[1, 0].legend()
    ax[1, 0].set_title('speeds and brake inputs')
    for k, lab in enumerate(('roll', 'pitch')):
        ax[1, 1].plot(t, eul_c[:, k], label=f'canopy {lab}')
        ax[1, 1].plot(t, eul_b[:, k], ':', label=f'payload {lab}')
    ax[1, 1].set_xlabel('t [s]')
    ax[1, 1].set_ylabel('[deg]')
    ax[1, 1].legend(fontsize=8)
    ax[1, 1].set_title('attitudes')
    for a in ax.flat:
        a.grid(alpha=0.3)
    fig.suptitle(f'{preset}: open-loop glide')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
