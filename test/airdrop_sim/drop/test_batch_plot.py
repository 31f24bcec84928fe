"""The batch plot: landings about the target, refusal to overwrite, bad drops named."""

import numpy as np
import pytest

from airdrop_sim.cli import batch as batch_cli
from airdrop_sim.drop.batch_plot import landing_offsets_enu_m, write_batch_plot
from airdrop_sim.drop.stats import accuracy

PNG = b'\x89PNG\r\n\x1a\n'


def _batch(landings):
    drops = [{'seed': k, 'landing_enu_m': list(p), 'miss_m': float(np.hypot(*p))}
             for k, p in enumerate(landings)]
    misses = [d['miss_m'] for d in drops]
    return {'preset': 'snowflake', 'scenario': 'turbulent',
            'accuracy': accuracy(misses),
            'floor_median_m': [{'horizon_s': 5.0, 'median_m': 12.0},
                               {'horizon_s': 10.0, 'median_m': 20.0}],
            'drops': drops}


def test_offsets_are_east_north_of_the_target():
    batch = _batch([(110.0, 195.0), (90.0, 230.0)])
    off = landing_offsets_enu_m(batch['drops'], (100.0, 200.0))
    np.testing.assert_allclose(off, [[10.0, -5.0], [-10.0, 30.0]])


@pytest.mark.parametrize('landing', [[1.0], [float('nan'), 2.0], 'far'])
def test_a_bad_landing_is_named_by_its_seed(landing):
    batch = _batch([(1.0, 2.0), (3.0, 4.0)])
    batch['drops'][1]['landing_enu_m'] = landing
    with pytest.raises(ValueError, match='seed 1: landing_enu_m'):
        landing_offsets_enu_m(batch['drops'], (0.0, 0.0))
    with pytest.raises(ValueError, match='no drops'):
        landing_offsets_enu_m([], (0.0, 0.0))


def test_the_plot_is_written_once_and_never_overwritten(tmp_path):
    batch = _batch([(5.0, -3.0), (-20.0, 12.0), (60.0, 40.0)])
    path = write_batch_plot(batch, (0.0, 0.0), tmp_path / 'batch.png',
                            wind_from_deg=270.0, wind_speed_mps=7.0)
    data = path.read_bytes()
    assert data[:8] == PNG and len(data) > 20000
    with pytest.raises(FileExistsError, match='refusing to overwrite'):
        write_batch_plot(batch, (0.0, 0.0), path)
    assert path.read_bytes() == data
    # with an interval of the median (six drops or more)
    many = _batch([(5.0 * k, -3.0 * k) for k in range(1, 9)])
    assert many['accuracy']['median_ci95_m'] is not None
    assert write_batch_plot(many, (0.0, 0.0), tmp_path / 'b8.png').read_bytes()[:8] == PNG
    # no floor and no wind still plot
    batch['floor_median_m'] = []
    assert write_batch_plot(batch, (0.0, 0.0), tmp_path / 'b2.png').read_bytes()[:8] == PNG


def test_the_batch_command_writes_its_plot(tmp_path, capsys):
    png = tmp_path / 'hop.png'
    assert batch_cli.main(['--preset', 'snowflake', '--scenario', 'short_hop', '--seeds', '0',
                           '--workers', '1', '--plot', str(png)]) == 0
    assert png.read_bytes()[:8] == PNG
    assert f'plot: {png}' in capsys.readouterr().err


def test_the_batch_command_refuses_an_existing_plot_before_flying(tmp_path, capsys):
    png = tmp_path / 'taken.png'
    png.write_bytes(b'mine')
    assert batch_cli.main(['--scenario', 'short_hop', '--seeds', '0', '--plot', str(png)]) == 2
    err = capsys.readouterr().err
    assert 'refusing to overwrite' in err and 'seed' not in err     # nothing was flown
    assert png.read_bytes() == b'mine'
