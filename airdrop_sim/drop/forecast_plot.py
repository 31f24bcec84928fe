"""Plot of the forecast floor against the horizon (matplotlib, Agg backend; an existing
file is never overwritten)."""

from __future__ import annotations

from pathlib import Path

from airdrop_sim.drop.batch_plot import refuse_existing

__all__ = ['write_forecast_floor_plot']

LABELS = {'persistence': 'the 5-s low-pass (the wind each drop met)',
          'nothing': 'knowing only the statistics',
          'payload_wind': 'knowing the wind at the payload',
          'field_state': 'knowing the whole field'}


def write_forecast_floor_plot(table: dict, flown_median_m: float, title: str, path,
                              within_m: float = 25.0) -> Path:
    """Median miss [m] of each row of ``table`` (`forecast_floor_table`) against T [s],
    with the flown median and ``within_m`` drawn across, to ``path`` (PNG)."""
    out = refuse_existing(path)
    import matplotlib
    matplotlib.use('Agg', force=True)
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    for row, label in LABELS.items():
        cells = table.get(row, {})
        hs = sorted(cells)
        ax.plot(hs, [cells[h]['median_m'] for h in hs], marker='o', label=label)
    ax.axhline(within_m, color='0.4', ls=':', label=f'{within_m:g} m')
    ax.axhline(flown_median_m, color='C3', ls='--', label=f'flown median {flown_median_m:.0f} m')
    ax.set_xlabel('left uncorrected over the last T [s]')
    ax.set_ylabel('median miss [m]')
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out
