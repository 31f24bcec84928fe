"""Plot of one simulated drop: ground track, height and phases, brakes, nav and wind."""

from __future__ import annotations

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def plot_drop(result, scenario, path: str) -> None:
    r = result.record
    t = r['t_s']
    pos = r['truth_position_ned_m']
    nav = r['nav_position_ned_m']
    tgt = scenario.target_ne_m
    mission = result.config.mission
    fig, ax = plt.subplots(2, 2, figsize=(13, 9))
    a = ax[0, 0]
    a.plot(pos[:, 1], pos[:, 0], label='truth')
    a.plot(nav[:, 1], nav[:, 0], ':', label='navigation')
    circ = np.linspace(0, 2 * np.pi, 100)
    a.plot(mission.loiter_ne_m[1] + mission.loiter_radius_m * np.sin(circ),
           mission.loiter_ne_m[0] + mission.loiter_radius_m * np.cos(circ), 'k--', lw=0.6,
           label='loiter circle')
    a.plot(tgt[1], tgt[0], 'r+', ms=14, mew=2, label='target')
    a.plot(pos[-1, 1], pos[-1, 0], 'ks', label=f'landing, miss {result.summary["miss_m"]:.1f} m')
    a.set_xlabel('east [m]')
    a.set_ylabel('north [m]')
    a.axis('equal')
    a.legend(fontsize=8)
    a.set_title('ground track')
    a = ax[0, 1]
    a.plot(t, -pos[:, 2])
    for ph in result.summary['phases']:
        a.axvline(ph['start_s'], color='grey', lw=0.6)
        a.text(ph['start_s'], a.get_ylim()[1] * 0.95, ph['name'], rotation=90, fontsize=8,
               va='top')
    a.set_xlabel('t [s]')
    a.set_ylabel('height [m]')
    a.set_title('height and phases')
    a = ax[1, 0]
    a.plot(t, r['brakes'][:, 0], label='left deflection')
    a.plot(t, r['brakes'][:, 1], label='right deflection')
    a.set_xlabel('t [s]')
    a.set_ylabel('fraction of stroke')
    a.legend(fontsize=8)
    a.set_title('steering lines')
    a = ax[1, 1]
    err = np.linalg.norm(nav[:, :2] - pos[:, :2], axis=1)
    a.plot(t, err, label='horizontal nav error [m]')
    wt = r['wind_truth_ned_mps']
    we = r['wind_estimate_ned_mps']
    a.plot(t, np.linalg.norm(we[:, :2] - wt[:, :2], axis=1), label='wind estimate error [m/s]')
    a.set_xlabel('t [s]')
    a.legend(fontsize=8)
    a.set_title('navigation and wind estimate errors')
    for x in ax.flat:
        x.grid(alpha=0.3)
    fig.suptitle(f'{scenario.name}: {result.summary["flight_time_s"]:.0f} s flight')
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
