"""The command-line tools: JSON schemas, tables, plots, and clear errors on bad input."""

import json

import pytest

from airdrop_sim.cli import bench, glide, modes

TRIM_KEYS = {'airspeed_mps', 'u_mps', 'w_mps', 'horizontal_speed_mps', 'descent_speed_mps',
             'glide_ratio', 'alpha_deg', 'theta_deg'}


def test_modes_json_has_one_point_per_altitude_and_line_ratio(capsys):
    assert modes.main(['--preset', 'gpdas', '--altitudes', '0,9000',
                       '--line-to-span', '0.85,1.5', '--json']) == 0
    out = json.loads(capsys.readouterr().out)
    assert out['preset'] == 'gpdas'
    pts = out['points']
    assert [(p['altitude_m'], round(p['line_to_span'], 2)) for p in pts] == \
        [(0.0, 0.85), (9000.0, 0.85), (0.0, 1.5), (9000.0, 1.5)]
    for p in pts:
        assert set(p['trim']) == TRIM_KEYS
        names = [m['name'] for m in p['modes']]
        assert {'short_period', 'phugoid', 'heading'} <= set(names)
        for m in p['modes']:
            assert {'name', 'period_s', 'damping', 'eigenvalue'} <= set(m)
            assert len(m['eigenvalue']) == 2
    # the 9000 m trim flies faster than the sea-level one, same glide ratio
    assert pts[1]['trim']['u_mps'] > 1.5 * pts[0]['trim']['u_mps']
    assert pts[1]['trim']['glide_ratio'] == pytest.approx(pts[0]['trim']['glide_ratio'],
                                                          rel=1e-3)


def test_modes_table_and_plot(tmp_path, capsys):
    png = tmp_path / 'loci.png'
    assert modes.main(['--preset', 'snowflake', '--altitudes', '0,3000',
                       '--plot', str(png)]) == 0
    text = capsys.readouterr().out
    assert 'preset snowflake' in text and 'short_period' in text
    assert png.stat().st_size > 10_000
    assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


@pytest.mark.parametrize('argv, needle', [
    (['--preset', 'nosuch'], "no preset named 'nosuch'"),
    (['--preset', 'gpdas', '--brake', '1.5'], 'brake_sym must be in [0, 1]'),
])
def test_modes_bad_input_is_reported(argv, needle, capsys):
    assert modes.main(argv) == 2
    assert needle in capsys.readouterr().err


def test_modes_rejects_malformed_altitudes():
    with pytest.raises(SystemExit) as exc:
        modes.main(['--altitudes', '0,abc'])
    assert exc.value.code == 2


def test_glide_turns_right_with_right_brake_and_plots(tmp_path, capsys):
    png = tmp_path / 'glide.png'
    assert glide.main(['--preset', 'snowflake', '--altitude-m', '300', '--duration-s', '40',
                       '--brake-right', '0.4', '--manoeuvre-at-s', '5', '--json',
                       '--plot', str(png)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out['final_turn_rate_deg_s'] > 5.0
    assert out['height_lost_m'] > 0.0
    assert png.stat().st_size > 10_000


def test_glide_refuses_out_of_range_brake(capsys):
    assert glide.main(['--brake-right', 'nan']) == 2
    assert '--brake-right must be in [0, 1]' in capsys.readouterr().err


def test_bench_json_keys(capsys):
    assert bench.main(['--json', '--duration-s', '20']) == 0
    out = json.loads(capsys.readouterr().out)
    assert {'sim_s_per_wall_s', 'rhs_eval_us'} <= set(out)
    assert out['sim_s_per_wall_s'] > 0 and out['rhs_eval_us'] > 0
