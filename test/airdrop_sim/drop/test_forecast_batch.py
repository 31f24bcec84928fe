"""The forecast floor over drops: per-record draws, the pooled table, and the CLI."""
import json

import numpy as np
import pytest

from airdrop_sim.cli import forecast_floor as cli
from airdrop_sim.drop.forecast_batch import forecast_floor_table
from airdrop_sim.drop.forecast_floor import KNOWLEDGES, drop_forecast_floor
from airdrop_sim.environment.dryden import DrydenTurbulence

TURB = DrydenTurbulence(level='moderate', airspeed_mps=7.8, duration_s=100.0)


def _record(duration_s=30.0, sink_mps=4.0, ground_ne_mps=(0.0, -3.0)):
    t = np.arange(0.0, duration_s + 1e-9, 0.1)
    pos = np.zeros((len(t), 3))
    pos[:, 0] = ground_ne_mps[0] * t
    pos[:, 1] = ground_ne_mps[1] * t
    pos[:, 2] = -sink_mps * (duration_s - t)          # NED: touchdown at z = 0
    vel = np.tile([ground_ne_mps[0], ground_ne_mps[1], sink_mps], (len(t), 1))
    return {'t_s': t, 'truth_position_ned_m': pos, 'truth_velocity_ned_mps': vel}


def test_a_drop_gets_draws_for_each_knowledge_and_horizon_it_lasts():
    out = drop_forecast_floor(_record(), TURB, 270.0, (5.0, 15.0, 60.0), 50,
                              np.random.default_rng(0))
    assert set(out) == set(KNOWLEDGES)
    for rows in out.values():
        assert sorted(rows) == [5.0, 15.0]             # 60 s is longer than the drop
        assert all(r.shape == (50,) and np.all(r >= 0.0) for r in rows.values())
    # the longer the horizon, the more is left
    assert np.median(out['nothing'][15.0]) > np.median(out['nothing'][5.0])


def test_a_short_record_is_refused():
    rec = _record()
    rec['t_s'] = rec['t_s'][:1]
    with pytest.raises(ValueError, match='at least two samples'):
        drop_forecast_floor(rec, TURB, 270.0, (5.0,), 50, np.random.default_rng(0))


def test_the_table_pools_the_drops():
    drops = [{'rows': {'persistence': {5.0: np.array([10.0])},
                       'nothing': {5.0: np.array([1.0, 2.0, 30.0])},
                       'payload_wind': {}, 'field_state': {}}},
             {'rows': {'persistence': {5.0: np.array([40.0])},
                       'nothing': {5.0: np.array([3.0])},
                       'payload_wind': {}, 'field_state': {}}}]
    table = forecast_floor_table(drops)
    assert table['persistence'][5.0]['median_m'] == pytest.approx(25.0)
    assert table['nothing'][5.0]['median_m'] == pytest.approx(2.5)
    assert table['nothing'][5.0]['within'] == pytest.approx(0.75)
    assert table['payload_wind'] == {}


@pytest.fixture(scope='module')
def low_release(tmp_path_factory):
    """The turbulent scenario released at 250 m: a drop of about a minute."""
    from importlib import resources
    text = (resources.files('airdrop_sim') / 'scenarios' / 'turbulent.yaml').read_text()
    text = text.replace('height_m: 1200.0', 'height_m: 250.0').replace(
        '[0.0, -1200.0]', '[0.0, -250.0]')
    path = tmp_path_factory.mktemp('scen') / 'turbulent_low.yaml'
    path.write_text(text)
    return path


def test_cli_json_and_plot(low_release, tmp_path, capsys):
    png = tmp_path / 'ff.png'
    assert cli.main(['--preset', 'snowflake', '--scenario', str(low_release),
                     '--seeds', '3', '--draws', '300', '--workers', '1', '--json',
                     '--plot', str(png)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out['preset'] == 'snowflake' and out['seeds'] == [3]
    rows = {r: {c['horizon_s']: c for c in cells} for r, cells in out['rows'].items()}
    assert set(rows) == {'persistence', *KNOWLEDGES}
    assert rows['field_state'][15.0]['median_m'] < rows['nothing'][15.0]['median_m']
    assert png.stat().st_size > 10_000


def test_cli_refuses_too_few_draws_and_an_existing_plot(low_release, tmp_path, capsys):
    assert cli.main(['--scenario', str(low_release), '--seeds', '3', '--draws', '5',
                     '--workers', '1']) == 2
    assert 'draws' in capsys.readouterr().err
    png = tmp_path / 'there.png'
    png.write_bytes(b'x')
    assert cli.main(['--scenario', str(low_release), '--seeds', '3', '--plot',
                     str(png)]) == 2
    assert 'refusing to overwrite' in capsys.readouterr().err
    assert png.read_bytes() == b'x'
