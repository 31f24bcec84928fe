"""PNG plots of an analysed bag (matplotlib, Agg backend; nothing is overwritten)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

__all__ = ['write_plots', 'PLOT_NAMES']

PLOT_NAMES = ('ground_track.png', 'altitude.png', 'lines.png', 'navigation_error.png',
              'wind.png')


def _no_data(ax, what: str) -> None:
    ax.text(0.5, 0.5, f'no {what} in the bag', ha='center', va='center',
            transform=ax.transAxes)


def _phase_bands(ax, phases, t_end) -> None:
    colors = ('#e8f0fe', '#fef7e0', '#e6f4ea', '#fce8e6', '#f1f3f4')
    for k, (start, name) in enumerate(phases):
        stop = phases[k + 1][0] if k + 1 < len(phases) else t_end
        if stop > start:
            ax.axvspan(start, stop, color=colors[k % len(colors)], zorder=0)
            ax.text(start, 1.0, f' {name}', transform=ax.get_xaxis_transform(), va='top',
                    fontsize=7, rotation=90)


def write_plots(analysis_data, out_dir) -> list[Path]:
    """Write the plots of an `analyze.AnalysisData` into ``out_dir`` (created if missing).

    Refuses (FileExistsError naming them) if any of `PLOT_NAMES` exists in ``out_dir``;
    returns the PNG paths.
    """
    import matplotlib
    matplotlib.use('Agg', force=True)
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise FileExistsError(f'{out}: exists and is not a directory')
    paths = [out / n for n in PLOT_NAMES]
    taken = [str(p) for p in paths if p.exists() or p.is_symlink()]
    if taken:
        raise FileExistsError(f'{out}: refusing to overwrite {", ".join(taken)}')
    out.mkdir(parents=True, exist_ok=True)
    tr, summary = analysis_data.trace, analysis_data.summary
    phases = tr.phases
    t_end = float(tr.truth_t[-1]) if tr.truth_t.size else 1.0
    written = []

    def save(fig, path):
        fig.tight_layout()
        with open(path, 'xb') as f:      # exclusive create: never overwrite
            fig.savefig(f, format='png', dpi=110)
        plt.close(fig)
        written.append(path)

    # ground track
    fig, ax = plt.subplots(figsize=(6.5, 6))
    if tr.truth_t.size:
        ax.plot(tr.truth_pos[:, 1], tr.truth_pos[:, 0], label='truth')
    if tr.nav_t.size:
        ax.plot(tr.nav_pos[:, 1], tr.nav_pos[:, 0], '--', lw=0.8, label='navigation')
    if summary.get('target_enu_m'):
        e, n = summary['target_enu_m']
        ax.plot(e, n, 'rx', ms=10, mew=2, label='target')
    m = tr.mission
    if m and all(math.isfinite(m.get(k, math.nan)) for k in
                 ('loiter_east', 'loiter_north', 'loiter_radius')):
        a = np.linspace(0, 2 * np.pi, 181)
        ax.plot(m['loiter_east'] + m['loiter_radius'] * np.cos(a),
                m['loiter_north'] + m['loiter_radius'] * np.sin(a), ':', color='grey',
                label='loiter circle')
    land = summary.get('landing_enu_m')
    if land:
        ax.plot(*land, 'ko', ms=5, label=f'landing (miss {summary["miss_m"]:.1f} m)'
                if summary.get('miss_m') is not None else 'landing')
    ax.set_xlabel('east [m]')
    ax.set_ylabel('north [m]')
    ax.set_aspect('equal', adjustable='datalim')
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title('ground track')
    save(fig, paths[0])

    # altitude
    fig, ax = plt.subplots(figsize=(8, 4))
    _phase_bands(ax, phases, t_end)
    if tr.truth_t.size:
        ax.plot(tr.truth_t, -tr.truth_pos[:, 2], label='truth')
    if tr.nav_t.size:
        ax.plot(tr.nav_t, -tr.nav_pos[:, 2], '--', lw=0.8, label='navigation')
    ax.set_xlabel('t [s]')
    ax.set_ylabel('height [m]')
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title('altitude and guidance phases')
    save(fig, paths[1])

    # brakes / lines
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    if tr.guidance_t.size:
        ax1.plot(tr.guidance_t, tr.guidance['symmetric_brake'], label='symmetric brake')
        ax1.set_ylabel('brake [0-1]')
        ax1.legend(fontsize=8)
    else:
        _no_data(ax1, 'guidance command')
    if tr.setpoint_t.size or tr.winch_t.size:
        for k, side in enumerate(('left', 'right')):
            if tr.setpoint_t.size:
                ax2.step(tr.setpoint_t, tr.setpoints[:, k], where='post',
                         label=f'{side} setpoint')
            if tr.winch_t.size:
                ax2.plot(tr.winch_t, tr.winch_pos[:, k], lw=0.8, label=f'{side} line')
        ax2.legend(fontsize=8)
    else:
        _no_data(ax2, 'line setpoints or winch state')
    ax2.set_ylabel('line pull [m]')
    ax2.set_xlabel('t [s]')
    for ax in (ax1, ax2):
        ax.grid(True, alpha=0.3)
    ax1.set_title('brakes and lines')
    save(fig, paths[2])

    # navigation error
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    if tr.nav_t.size and tr.truth_t.size:
        from airdrop_gnc.traces.analyze import _nearest, _wrap
        j = _nearest(tr.truth_t, tr.nav_t)
        dp = tr.nav_pos - tr.truth_pos[j]
        ax1.plot(tr.nav_t, np.hypot(dp[:, 0], dp[:, 1]), label='horizontal')
        ax1.plot(tr.nav_t, np.abs(dp[:, 2]), label='vertical')
        ax1.set_ylabel('position error [m]')
        ax1.legend(fontsize=8)
        ax2.plot(tr.nav_t, np.degrees(_wrap(tr.nav_heading - tr.truth_heading[j])))
        ax2.set_ylabel('heading error [deg]')
    else:
        _no_data(ax1, 'navigation estimate')
    ax2.set_xlabel('t [s]')
    for ax in (ax1, ax2):
        ax.grid(True, alpha=0.3)
    ax1.set_title('navigation error (estimate - truth)')
    save(fig, paths[3])

    # wind
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for ax, k, name in ((ax1, 1, 'east'), (ax2, 0, 'north')):
        if tr.wind_truth_t.size:
            ax.plot(tr.wind_truth_t, tr.wind_truth[:, k], label='truth')
        if tr.wind_nav_t.size:
            ax.plot(tr.wind_nav_t, tr.wind_nav[:, k], '.', ms=2, label='estimate')
        conv = (summary.get('wind_error') or {}).get('converged_from_s')
        if conv is not None:
            ax.axvline(conv, color='grey', ls=':', label='converged')
        ax.set_ylabel(f'wind {name} [m/s]')
        ax.grid(True, alpha=0.3)
        if tr.wind_truth_t.size or tr.wind_nav_t.size:
            ax.legend(fontsize=8)
        else:
            _no_data(ax, 'wind')
    ax2.set_xlabel('t [s]')
    ax1.set_title('wind estimate vs truth')
    save(fig, paths[4])
    return written
