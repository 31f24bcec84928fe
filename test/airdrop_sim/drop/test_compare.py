"""Two batches compared seed by seed: the median change, its interval, bad files named."""

import json

import numpy as np
import pytest

import airdrop_sim.drop.batch as batch_mod
from airdrop_sim.cli import batch as batch_cli
from airdrop_sim.drop.compare import compare_batches, describe, load_batch, sign_test_p


def _batch(misses, scenario='turbulent', first_seed=0):
    return {'scenario': scenario,
            'drops': [{'seed': first_seed + k, 'miss_m': float(m)} for k, m in enumerate(misses)]}


def test_a_change_every_seed_shares_is_found_beyond_chance():
    rng = np.random.default_rng(1)
    base = rng.lognormal(3.3, 0.6, size=40)                  # ~27 m median, wide
    better = base - 4.0 + rng.normal(0.0, 1.0, size=40)      # 4 m better, seed by seed
    cmp = compare_batches(_batch(better), _batch(base))
    assert cmp['seeds'] == 40
    assert cmp['median_change_m'] == pytest.approx(-4.0, abs=0.8)
    lo, hi = cmp['median_change_ci95_m']
    assert lo < -4.0 < hi < 0.0
    assert cmp['better'] >= 38 and cmp['correlation'] > 0.95
    assert 'better beyond chance' in describe(cmp)
    assert 'worse beyond chance' in describe(compare_batches(_batch(base), _batch(better)))


def test_two_unrelated_draws_are_not_told_apart():
    rng = np.random.default_rng(2)
    a, b = rng.lognormal(3.3, 0.6, size=(2, 40))
    cmp = compare_batches(_batch(a), _batch(b))
    lo, hi = cmp['median_change_ci95_m']
    assert lo < 0.0 < hi
    assert 'not told apart from chance' in describe(cmp)


def test_only_shared_seeds_are_paired_and_few_give_no_interval():
    cmp = compare_batches(_batch([10.0, 20.0, 30.0], first_seed=5),
                          _batch([1.0] * 7))                 # seeds 0-6: shares 5 and 6
    assert cmp['seeds'] == 2 and cmp['median_change_m'] == 14.0
    assert cmp['median_change_ci95_m'] is None
    assert 'too few seeds' in describe(cmp)


def test_the_sign_test_counts_the_seeds_that_moved():
    assert sign_test_p(0, 0) == 1.0
    assert sign_test_p(17, 20) == pytest.approx(2 * (1 + 20 + 190 + 1140) / 2 ** 20)
    assert sign_test_p(3, 20) == sign_test_p(17, 20)
    assert sign_test_p(5, 10) == 1.0
    # a change that leaves half the seeds alone and helps the rest: the median of the
    # changes hardly moves, the sign test sees it
    base = [10.0 + k for k in range(40)]
    this = [m - (3.0 if k % 2 else 0.0) for k, m in enumerate(base)]
    cmp = compare_batches(_batch(this), _batch(base))
    assert (cmp['better'], cmp['worse'], cmp['same']) == (20, 0, 20)
    assert cmp['sign_test_p'] < 1e-5
    line = describe(cmp)
    assert 'of the 20 seeds that moved more than 1 m, 20 went better and 0 worse' in line
    assert 'sign test p < 0.001, beyond chance' in line


def test_batches_of_other_scenarios_or_seeds_are_refused():
    with pytest.raises(ValueError, match="different scenarios: 'calm' against a baseline in "
                                         "'turbulent'"):
        compare_batches(_batch([1.0], scenario='calm'), _batch([1.0]))
    with pytest.raises(ValueError, match='share no seed'):
        compare_batches(_batch([1.0], first_seed=3), _batch([1.0]))


@pytest.mark.parametrize('text, match', [
    ('{not json', 'not an airdrop-batch --json file'),
    ('[1, 2]', 'needs "scenario"'),
    ('{"scenario": "turbulent", "drops": [{"seed": -1, "miss_m": 3}]}',
     'drop 0: seed must be a non-negative integer'),
    ('{"scenario": "turbulent", "drops": [{"seed": 1, "miss_m": 3}, {"seed": 1, "miss_m": 4}]}',
     'drop 1: seed 1 appears twice'),
    ('{"scenario": "turbulent", "drops": [{"seed": 0, "miss_m": NaN}]}',
     r'drop 0 \(seed 0\): miss_m must be a finite distance'),
    ('{"scenario": "turbulent", "drops": [{"seed": 0, "miss_m": "far"}]}', 'miss_m'),
])
def test_a_bad_baseline_file_is_named(tmp_path, text, match):
    path = tmp_path / 'base.json'
    path.write_text(text)
    with pytest.raises(ValueError, match=match) as err:
        load_batch(path)
    assert str(path) in str(err.value)
    with pytest.raises(ValueError, match='cannot read the batch'):
        load_batch(tmp_path / 'missing.json')


def test_the_batch_command_compares_with_a_baseline(tmp_path, fake_flying, capsys):
    """The flying is faked (the comparison is under test): every seed 2 m better."""
    base = tmp_path / 'base.json'
    fake_flying(lambda seed: 10.0 + seed)
    assert batch_cli.main(['--scenario', 'short_hop', '--seeds', '0-9', '--json']) == 0
    base.write_text(capsys.readouterr().out)
    fake_flying(lambda seed: 8.0 + seed)
    assert batch_cli.main(['--scenario', 'short_hop', '--seeds', '0-9',
                           '--against', str(base)]) == 0
    assert ('against the baseline on 10 seeds: median change -2.0 m (95 % interval -2.0 '
            'to -2.0 m): better beyond chance; of the 10 seeds that moved more than 1 m, 10 '
            'went better and 0 worse: sign test p = 0.002, beyond chance') \
        in capsys.readouterr().out
    assert batch_cli.main(['--scenario', 'short_hop', '--seeds', '0-9', '--json',
                           '--against', str(base)]) == 0
    against = json.loads(capsys.readouterr().out)['against']
    assert against['median_change_m'] == -2.0 and against['baseline'] == str(base)


def test_a_baseline_that_cannot_be_compared_is_refused_before_flying(tmp_path, monkeypatch,
                                                                      capsys):
    def never(*args, **kwargs):
        raise AssertionError('flew drops although the baseline was refused')
    monkeypatch.setattr(batch_mod, 'fly_seeds', never)
    base = tmp_path / 'base.json'
    base.write_text(json.dumps(_batch([5.0, 6.0], scenario='turbulent')))
    assert batch_cli.main(['--scenario', 'short_hop', '--seeds', '0-1',
                           '--against', str(base)]) == 2
    assert 'different scenarios' in capsys.readouterr().err
    base.write_text(json.dumps(_batch([5.0, 6.0], scenario='short_hop', first_seed=7)))
    assert batch_cli.main(['--scenario', 'short_hop', '--seeds', '0-1',
                           '--against', str(base)]) == 2
    assert 'share no seed' in capsys.readouterr().err
    assert batch_cli.main(['--scenario', 'short_hop', '--against',
                           str(tmp_path / 'none.json')]) == 2
    assert 'cannot read the batch' in capsys.readouterr().err
