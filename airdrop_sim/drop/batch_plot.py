"""PNG of a seeded batch: where the drops landed about the target, and the accuracy floor
the turbulence leaves (matplotlib, Agg backend; an existing file is never overwritten).

Frames: landing offsets are east and north of the target [m] (ENU, as ``landing_enu_m``
in the drop summaries); the wind arrow points where the wind blows to.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

__all__ = ['RINGS_M', 'landing_offsets_enu_m', 'refuse_existing', 'write_batch_plot']

RINGS_M = (25.0, 50.0, 100.0)      # reference circles about the target [m]
LABELLED_WORST = 3                 # the worst drops get their seed written by them


def landing_offsets_enu_m(drops, target_enu_m) -> np.ndarray:
    """(n, 2) east and north offsets [m] of the drops' landings from ``target_enu_m``.

    Raises ValueError for no drops or a landing that is not two finite numbers (naming
    the seed)."""
    if not drops:
        raise ValueError('the batch has no drops to plot')
    out = np.empty((len(drops), 2))
    for k, d in enumerate(drops):
        try:
            p = np.asarray(d.get('landing_enu_m', ()), dtype=float)
        except (TypeError, ValueError):
            p = np.empty(0)
        if p.shape != (2,) or not np.all(np.isfinite(p)):
            raise ValueError(f'seed {d.get("seed")}: landing_enu_m must be two finite '
                             f'numbers, got {d.get("landing_enu_m")!r}')
        out[k] = p - np.asarray(target_enu_m, dtype=float)
    return out


def refuse_existing(path) -> Path:
    """``path`` as a Path; FileExistsError if something is there already."""
    p = Path(path)
    if p.exists() or p.is_symlink():
        raise FileExistsError(f'{p}: refusing to overwrite')
    return p


def write_batch_plot(batch: dict, target_enu_m, path, wind_from_deg: float | None = None,
                     wind_speed_mps: float = 0.0) -> Path:
    """Write the landing scatter and the floor of ``batch`` (the ``airdrop-batch --json``
    dictionary: ``preset``, ``scenario``, ``accuracy``, ``floor_median_m``, ``drops``)
    to ``path`` (PNG, refused if it exists).  ``wind_from_deg``: the direction the
    scenario's wind blows from (clockwise from north), drawn as an arrow if given."""
    offsets = landing_offsets_enu_m(batch['drops'], target_enu_m)
    out = refuse_existing(path)
    import matplotlib
    matplotlib.use('Agg', force=True)
    import matplotlib.pyplot as plt

    acc = batch['accuracy']
    miss = np.hypot(offsets[:, 0], offsets[:, 1])
    fig, (ax, ax_floor) = plt.subplots(1, 2, figsize=(11.0, 5.0),
                                       gridspec_kw={'width_ratios': [1.15, 1.0]})
    sc = ax.scatter(offsets[:, 0], offsets[:, 1], c=miss, cmap='viridis', s=22, zorder=3)
    fig.colorbar(sc, ax=ax, label='miss [m]')
    for k in np.argsort(miss)[::-1][:LABELLED_WORST]:
        ax.annotate(f' seed {batch["drops"][k].get("seed")}', offsets[k], fontsize=7)
    angles = np.linspace(0.0, 2.0 * math.pi, 181)
    for r in RINGS_M:
        ax.plot(r * np.cos(angles), r * np.sin(angles), color='0.75', lw=0.8, zorder=1)
        ax.text(r * math.cos(math.pi / 4), r * math.sin(math.pi / 4), f'{r:g} m',
                color='0.5', fontsize=7)
    med = acc['median_m']
    ci = acc.get('median_ci95_m')
    ax.plot(med * np.cos(angles), med * np.sin(angles), 'r--', lw=1.0, zorder=2,
            label=f'median {med:.1f} m' + ('' if ci is None else
                                           f' (95 %: {ci[0]:.0f}-{ci[1]:.0f} m)'))
    ax.plot(0.0, 0.0, 'k+', ms=12, zorder=4)
    reach = max(float(miss.max()), RINGS_M[0]) * 1.1
    if wind_from_deg is not None and wind_speed_mps > 0.0:
        to = math.radians(wind_from_deg + 180.0)
        start = np.array([-0.75 * reach, 0.72 * reach])
        tip = start + 0.22 * reach * np.array([math.sin(to), math.cos(to)])   # east, north
        ax.annotate('', xy=tip, xytext=start,
                    arrowprops={'arrowstyle': '->', 'color': 'tab:blue'})
        ax.text(-0.92 * reach, 0.88 * reach, f'wind {wind_speed_mps:g} m/s from '
                f'{wind_from_deg:g} deg', color='tab:blue', fontsize=8, ha='left')
    ax.set_xlim(-reach, reach)
    ax.set_ylim(-reach, reach)
    ax.set_aspect('equal')
    ax.set_xlabel('east of the target [m]')
    ax.set_ylabel('north of the target [m]')
    ax.legend(loc='lower right', fontsize=8)
    ax.set_title(f'{batch["preset"]} in {batch["scenario"]}: {acc["drops"]} drops, '
                 f'median {med:.1f} m, p95 {acc["p95_m"]:.1f} m', fontsize=10)

    floor = batch.get('floor_median_m') or []
    if floor:
        h = [row['horizon_s'] for row in floor]
        m = [row['median_m'] for row in floor]
        ax_floor.plot(h, m, 'o-', color='tab:orange',
                      label='floor: median miss if guidance\nstopped T s before touchdown')
        ax_floor.axhline(med, color='r', ls='--', lw=1.0, label=f'this batch: {med:.1f} m')
        if ci is not None:
            ax_floor.axhspan(ci[0], ci[1], color='r', alpha=0.08,
                             label="95 % interval of the batch's median")
        ax_floor.set_xlabel('T [s]')
        ax_floor.set_ylabel('median miss [m]')
        ax_floor.set_ylim(bottom=0.0)
        ax_floor.grid(True, alpha=0.3)
        ax_floor.legend(fontsize=8)
    else:
        ax_floor.text(0.5, 0.5, 'no floor in the batch', ha='center', va='center',
                      transform=ax_floor.transAxes)
    ax_floor.set_title('what the turbulence leaves', fontsize=10)
    fig.tight_layout()
    with open(out, 'xb') as f:        # exclusive create: never overwrite
        fig.savefig(f, format='png', dpi=110)
    plt.close(fig)
    return out
