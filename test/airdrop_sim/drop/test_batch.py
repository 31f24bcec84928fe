"""A seeded batch flown in worker processes gives what one process gives, seed by seed."""

import pytest

from airdrop_sim.cli import batch as batch_cli
from airdrop_sim.drop.batch import fly_seeds
from airdrop_sim.model.presets import load_params
from airdrop_sim.scenario import load_scenario


def _without_wall(drop):
    return {k: v for k, v in drop.items() if k != 'wall_s'}


def test_two_workers_fly_the_same_drops_in_the_order_of_the_seeds():
    params, scenario = load_params('snowflake'), load_scenario('short_hop')
    landed = []
    parallel = fly_seeds(params, scenario, [2, 0, 2], workers=2, on_drop=landed.append)
    serial = fly_seeds(params, scenario, [2, 0], workers=1)
    assert [d['seed'] for d in parallel] == [2, 0, 2]
    assert _without_wall(parallel[0]) == _without_wall(serial[0])
    assert _without_wall(parallel[1]) == _without_wall(serial[1])
    assert _without_wall(parallel[2]) == _without_wall(serial[0])
    assert sorted(d['seed'] for d in landed) == [0, 2, 2]
    assert parallel[0]['miss_m'] != parallel[1]['miss_m']     # the seeds do differ


@pytest.mark.parametrize('kwargs,match', [({'workers': 0}, 'workers must be >= 1'),
                                          ({'workers': -2}, 'workers must be >= 1')])
def test_bad_batches_are_refused(kwargs, match):
    params, scenario = load_params('snowflake'), load_scenario('short_hop')
    with pytest.raises(ValueError, match=match):
        fly_seeds(params, scenario, [0], **kwargs)
    with pytest.raises(ValueError, match='seeds must not be empty'):
        fly_seeds(params, scenario, [], workers=1)


def test_the_batch_command_names_a_bad_worker_count(capsys):
    assert batch_cli.main(['--scenario', 'short_hop', '--seeds', '0', '--workers', '0']) == 2
    assert 'workers must be >= 1' in capsys.readouterr().err


def test_the_batch_command_gives_the_interval_of_its_median(fake_flying, capsys):
    """Ten drops (misses 1..10 m, faked: the statistics, not the flying, are under
    test) give the order-statistic interval [m_2, m_9] = 2-9 m (97.9 % >= 95 %)."""
    import json

    fake_flying(lambda seed: seed + 1)
    assert batch_cli.main(['--scenario', 'short_hop', '--seeds', '0-9']) == 0
    text = capsys.readouterr().out
    assert '95 % interval of the median 2.0-9.0 m' in text
    assert 'final approach begun a median 14.5 s before touchdown (10.0-19.0 s, 10 of 10' in text
    assert batch_cli.main(['--scenario', 'short_hop', '--seeds', '0-9', '--json']) == 0
    out = json.loads(capsys.readouterr().out)
    assert out['accuracy']['median_ci95_m'] == [2.0, 9.0]
    # the fake's seeds begin their final 10 + seed s before touchdown
    assert out['final_approach_s'] == {'drops': 10, 'median_s': 14.5, 'min_s': 10.0,
                                       'max_s': 19.0}


def _children(pid: int) -> list[int]:
    """Process ids whose parent is ``pid`` (from /proc)."""
    from pathlib import Path
    out = []
    for stat in Path('/proc').glob('[0-9]*/stat'):
        try:
            fields = stat.read_text().rsplit(')', 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            out.append(int(stat.parent.name))
    return out


def _alive(pid: int) -> bool:
    from pathlib import Path
    try:
        state = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()[0]
    except OSError:
        return False
    return state != 'Z'          # a zombie has exited; only its parent has not reaped it


def test_workers_stop_when_the_batch_process_is_killed(tmp_path):
    """SIGKILL to a batch mid-flight: its two workers stop within seconds instead of
    flying the rest of their drops orphaned."""
    import signal
    import subprocess
    import sys
    import time
    script = tmp_path / 'batch.py'
    script.write_text(
        'from airdrop_sim.drop.batch import fly_seeds\n'
        'from airdrop_sim.model.presets import load_params\n'
        'from airdrop_sim.scenario import load_scenario\n'
        "if __name__ == '__main__':      # spawned workers import this file again\n"
        "    fly_seeds(load_params('snowflake'), load_scenario('short_hop'), list(range(40)),\n"
        "              workers=2, on_drop=lambda d: print('landed', flush=True))\n")
    proc = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == 'landed'     # the workers are flying
        workers = [pid for pid in _children(proc.pid) if _alive(pid)]
        assert len(workers) >= 2, workers                     # (and the resource tracker)
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=10)
        deadline = time.monotonic() + 15.0
        while any(_alive(pid) for pid in workers) and time.monotonic() < deadline:
            time.sleep(0.2)
        assert not [pid for pid in workers if _alive(pid)]
    finally:
        if proc.poll() is None:
            proc.kill()
