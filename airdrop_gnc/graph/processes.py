"""Start the graph's nodes as processes, the way ``ros2 run`` does, and stop them cleanly."""

from __future__ import annotations

import os
import random
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

__all__ = ['executable', 'graph_environment', 'NodeProcess', 'stop_all']

PACKAGE = 'airdrop_gnc'


def executable(name: str) -> list[str]:
    """The command that runs node ``name``: the installed executable ``ros2 run`` would
    find (``<prefix>/lib/airdrop_gnc/<name>`` via the ament index), else the console
    script next to this Python, else ``python -m airdrop_gnc.nodes.<name>_node``."""
    try:
        from ament_index_python.packages import get_package_prefix
        exe = Path(get_package_prefix(PACKAGE)) / 'lib' / PACKAGE / name
        if exe.is_file() and os.access(exe, os.X_OK):
            return [str(exe)]
    except Exception:      # not in an ament index: a plain pip / editable install
        pass
    script = shutil.which(name, path=str(Path(sys.executable).parent))
    if script:
        return [script]
    return [sys.executable, '-m', f'airdrop_gnc.nodes.{name}_node']


def graph_environment(domain_id: int | None = None) -> dict:
    """This process's environment with DDS kept on the machine unless the caller chose:
    ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` and a domain id (given, or the caller's,
    or a random one in 1..100)."""
    env = dict(os.environ)
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    if domain_id is not None:
        env['ROS_DOMAIN_ID'] = str(domain_id)
    else:
        env.setdefault('ROS_DOMAIN_ID', str(random.randint(1, 100)))
    env.setdefault('PYTHONUNBUFFERED', '1')
    return env


class NodeProcess:
    """One node as a child process; its output goes to ``log_path``.

    ``program`` is the executable when it differs from the node's name (a second
    recorder, say): the node is then renamed with ``-r __node:=name``.
    """

    def __init__(self, name: str, params_file: Path, env: dict, log_path: Path,
                 program: str | None = None):
        self.name = name
        self.log_path = Path(log_path)
        self._log = open(self.log_path, 'w')
        rename = ['-r', f'__node:={name}'] if program and program != name else []
        cmd = (executable(program or name) + ['--ros-args'] + rename
               + ['--params-file', str(params_file)])
        self.command = cmd
        self.proc = subprocess.Popen(cmd, env=env, stdout=self._log, stderr=subprocess.STDOUT,
                                     start_new_session=True)

    def alive(self) -> bool:
        return self.proc.poll() is None

    def stop(self, timeout_s: float = 10.0) -> int:
        """SIGINT, then SIGKILL after ``timeout_s``; the exit code (negative: killed)."""
        if self.alive():
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(timeout_s)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self._log.close()
        return self.proc.returncode

    def tail(self, lines: int = 15) -> str:
        self._log.flush()
        try:
            return ''.join(self.log_path.read_text().splitlines(True)[-lines:])
        except OSError:
            return ''


def stop_all(processes, timeout_s: float = 10.0) -> dict:
    """Stop every process (SIGINT to all first, so they wind down together)."""
    for p in processes:
        if p.alive():
            p.proc.send_signal(signal.SIGINT)
    end = time.monotonic() + timeout_s
    codes = {}
    for p in processes:
        try:
            p.proc.wait(max(0.1, end - time.monotonic()))
        except subprocess.TimeoutExpired:
            p.proc.kill()          # a second SIGINT would only interrupt its clean exit
            p.proc.wait()
        p._log.close()
        codes[p.name] = p.proc.returncode
    return codes
