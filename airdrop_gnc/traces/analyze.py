"""The drop, read back from a recorded bag: summary, control effort, navigation and wind errors.

Topics read (times are the header stamps, sim seconds):

* ``/sim/truth/odom`` (truth payload), ``/nav/odom`` (estimate): `messages.odometry_to_ned`.
* ``/sim/truth/wind``, ``/nav/wind`` (Vector3Stamped, ENU): `messages.wind_from_msg`.
* ``/guidance/command`` (`graph_messages.GUIDANCE_NAMES`), ``/master/line_setpoint``
  (`graph_messages.LINE_NAMES`), ``/winch/state`` (`messages.winch_state_from_msg`).
* ``/diagnostics``: guidance phase changes (status 'guidance' with values 'phase', 't_s')
  and the touchdown record (status 'dynamics' with 'touchdown_s', 'target_east_m',
  'target_north_m', 'wind_from_deg', 'wind_speed_mps').
* optional: ``/nav/air_data`` (wind convergence flag), ``/master/mission`` (loiter circle).

`drop_summary` is the pure part (arrays in, the ``airdrop-sim --json`` keys out), with the
definitions of `airdrop_sim.drop.summary` (final ground track = mean truth velocity over
the last `FINAL_TRACK_S` of 0.1 s samples).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Mapping, Sequence

import numpy as np

from airdrop_gnc.traces.errors import BagCorruptError, BagMissingTopicsError
from airdrop_gnc.traces.reader import Bag, open_bag, topic_stats
from airdrop_sim.drop.summary import FINAL_TRACK_S, heading_difference_deg
from msg_adapters import graph_messages as gm
from msg_adapters import messages as mm
from msg_adapters import stamps

__all__ = ['analyze_bag', 'load_analysis_data', 'analyze_trace', 'read_trace', 'drop_summary',
           'Trace', 'AnalysisData', 'REQUIRED_TOPICS', 'OPTIONAL_TOPICS', 'TRACK_PERIOD_S',
           'WIND_CONVERGENCE_FALLBACK_S']

TRUTH_ODOM, NAV_ODOM = '/sim/truth/odom', '/nav/odom'
TRUTH_WIND, NAV_WIND = '/sim/truth/wind', '/nav/wind'
GUIDANCE, SETPOINT, WINCH, DIAG = ('/guidance/command', '/master/line_setpoint', '/winch/state',
                                   '/diagnostics')
AIR_DATA, MISSION = '/nav/air_data', '/master/mission'
REQUIRED_TOPICS = (TRUTH_ODOM, NAV_ODOM, TRUTH_WIND, NAV_WIND, GUIDANCE, SETPOINT, WINCH, DIAG)
OPTIONAL_TOPICS = (AIR_DATA, MISSION)
TRACK_PERIOD_S = 0.1                 # the ground track is sampled like airdrop-sim records
WIND_CONVERGENCE_FALLBACK_S = 30.0   # without /nav/air_data: skip this long after the first estimate


# =========================================================================== data

def _empty(n_cols: int = 0) -> np.ndarray:
    return np.zeros((0, n_cols)) if n_cols else np.zeros(0)


@dataclass
class Trace:
    """Time series of a bag, GNC conventions (NED, seconds); empty arrays where absent."""

    path: str = ''
    truth_t: np.ndarray = field(default_factory=_empty)
    truth_pos: np.ndarray = field(default_factory=lambda: _empty(3))      # NED [m]
    truth_vel: np.ndarray = field(default_factory=lambda: _empty(3))      # NED [m/s]
    truth_heading: np.ndarray = field(default_factory=_empty)             # [rad] from north
    nav_t: np.ndarray = field(default_factory=_empty)
    nav_pos: np.ndarray = field(default_factory=lambda: _empty(3))
    nav_vel: np.ndarray = field(default_factory=lambda: _empty(3))
    nav_heading: np.ndarray = field(default_factory=_empty)
    wind_truth_t: np.ndarray = field(default_factory=_empty)
    wind_truth: np.ndarray = field(default_factory=lambda: _empty(3))     # NED [m/s]
    wind_nav_t: np.ndarray = field(default_factory=_empty)
    wind_nav: np.ndarray = field(default_factory=lambda: _empty(3))
    guidance_t: np.ndarray = field(default_factory=_empty)
    guidance: dict = field(default_factory=dict)                          # name -> values
    setpoint_t: np.ndarray = field(default_factory=_empty)
    setpoints: np.ndarray = field(default_factory=lambda: _empty(2))      # (left, right) [m]
    winch_t: np.ndarray = field(default_factory=_empty)
    winch_pos: np.ndarray = field(default_factory=lambda: _empty(2))      # (left, right) [m]
    air_data_t: np.ndarray = field(default_factory=_empty)
    converged: np.ndarray = field(default_factory=_empty)
    phases: list = field(default_factory=list)          # [(start_s, name)]
    touchdown: dict | None = None                       # the 'dynamics' touchdown values
    mission: dict | None = None                         # MISSION_NAMES -> value
    topics: dict = field(default_factory=dict)          # topic_stats


@dataclass
class AnalysisData:
    """What `write_plots` draws: the series and the analysis dict."""

    trace: Trace
    summary: dict


# =========================================================================== pure part

def _track_samples(t: np.ndarray, until_s: float) -> np.ndarray:
    """Indices of the samples a 0.1 s recorder keeps (first sample at or after each k*0.1 s)."""
    keep, next_s = [], 0.0
    for i, ti in enumerate(t):
        if ti > until_s + 1e-9:
            break
        if ti >= next_s - 1e-9:
            keep.append(i)
            next_s = (math.floor(ti / TRACK_PERIOD_S + 1e-6) + 1) * TRACK_PERIOD_S
    return np.asarray(keep, dtype=int)


def drop_summary(truth_t_s, truth_position_ned_m, truth_velocity_ned_mps, *,
                 phases: Sequence = (), touchdown: Mapping | float | None = None,
                 target_ne_m=None, wind_speed_mps: float | None = None,
                 wind_from_deg: float | None = None) -> dict:
    """The drop summary keys from truth arrays.

    Args:
        truth_t_s, truth_position_ned_m, truth_velocity_ned_mps: truth samples (n,), (n, 3).
        phases: (start_s, name) of each phase (or {"name", "start_s"} dicts).
        touchdown: the touchdown record (dict with 'touchdown_s', optionally
            'target_east_m', 'target_north_m', 'wind_speed_mps', 'wind_from_deg'), or the
            touchdown time [s]; None: not landed, the last sample is used.
        target_ne_m: (north, east) [m]; default from the touchdown record (None: no miss).
        wind_speed_mps, wind_from_deg: default from the touchdown record; speed 0 or
            unknown: ``final_heading_to_wind_deg`` is None.

    Returns ``miss_m``, ``landing_enu_m`` [east, north], ``final_heading_to_wind_deg``
    (between the mean ground track of the last 3 s and the direction the wind blows from),
    ``touchdown_vertical_mps`` (down +), ``touchdown_horizontal_mps``, ``flight_time_s``,
    ``phases`` [{"name", "start_s"}] and ``landed``.
    """
    t = np.asarray(truth_t_s, dtype=float).reshape(-1)
    pos = np.asarray(truth_position_ned_m, dtype=float).reshape(-1, 3)
    vel = np.asarray(truth_velocity_ned_mps, dtype=float).reshape(-1, 3)
    if t.size == 0 or pos.shape[0] != t.size or vel.shape[0] != t.size:
        raise ValueError(f'truth arrays must be non-empty and of one length, got {t.size}, '
                         f'{pos.shape[0]}, {vel.shape[0]}')
    order = np.argsort(t, kind='stable')
    t, pos, vel = t[order], pos[order], vel[order]
    record = dict(touchdown) if isinstance(touchdown, Mapping) else {}
    td = record.get('touchdown_s') if isinstance(touchdown, Mapping) else touchdown
    td = None if td is None or not math.isfinite(float(td)) else float(td)
    if td is not None:
        at = float(np.clip(td, t[0], t[-1]))
        p = np.array([np.interp(at, t, pos[:, i]) for i in range(3)])
        v = np.array([np.interp(at, t, vel[:, i]) for i in range(3)])
        end = at
    else:
        p, v, end = pos[-1], vel[-1], float(t[-1])
    if target_ne_m is None and 'target_north_m' in record and 'target_east_m' in record:
        target_ne_m = (record['target_north_m'], record['target_east_m'])
    if wind_speed_mps is None:
        wind_speed_mps = record.get('wind_speed_mps')
    if wind_from_deg is None:
        wind_from_deg = record.get('wind_from_deg')

    idx = _track_samples(t, end)
    tt, tv = t[idx], vel[idx]
    tail = tt > tt[-1] - FINAL_TRACK_S
    track = math.atan2(tv[tail, 1].mean(), tv[tail, 0].mean())
    into_wind = None
    if wind_speed_mps is not None and wind_from_deg is not None and float(wind_speed_mps) > 0.0:
        into_wind = heading_difference_deg(track, math.radians(float(wind_from_deg)))
    miss = None
    if target_ne_m is not None:
        target = np.asarray(target_ne_m, dtype=float)
        miss = float(np.hypot(*(p[:2] - target)))
    out_phases = []
    for ph in phases:
        if isinstance(ph, Mapping):
            out_phases.append({'name': str(ph['name']), 'start_s': float(ph['start_s'])})
        else:
            start, name = ph
            out_phases.append({'name': str(name), 'start_s': float(start)})
    out = {
        'miss_m': miss,
        'landing_enu_m': [float(p[1]), float(p[0])],
        'final_heading_to_wind_deg': into_wind,
        'final_track_deg': math.degrees(track) % 360.0,
        'touchdown_vertical_mps': float(v[2]),
        'touchdown_horizontal_mps': float(np.hypot(v[0], v[1])),
        'flight_time_s': td,
        'phases': out_phases,
        'landed': td is not None,
    }
    # the dynamics' own touchdown figures (its truth at the touchdown instant, exact)
    # over the ones rebuilt from the recorded, ENU-converted truth samples
    exact = {k: record.get(k) for k in ('landing_east_m', 'landing_north_m', 'miss_m',
                                        'touchdown_vertical_mps', 'touchdown_horizontal_mps')}
    if all(v is not None for v in exact.values()) and target_ne_m is not None:
        out['landing_enu_m'] = [exact['landing_east_m'], exact['landing_north_m']]
        out['touchdown_vertical_mps'] = exact['touchdown_vertical_mps']
        out['touchdown_horizontal_mps'] = exact['touchdown_horizontal_mps']
        target = np.asarray(target_ne_m, dtype=float)
        out['miss_m'] = float(np.hypot(exact['landing_north_m'] - target[0],
                                       exact['landing_east_m'] - target[1]))
    return out


def _nearest(t_ref: np.ndarray, t_query: np.ndarray) -> np.ndarray:
    """Index into sorted ``t_ref`` of the stamp nearest to each of ``t_query``."""
    i = np.clip(np.searchsorted(t_ref, t_query), 1, max(1, t_ref.size - 1))
    left = t_ref[i - 1]
    right = t_ref[np.minimum(i, t_ref.size - 1)]
    return np.where(np.abs(t_query - left) <= np.abs(right - t_query), i - 1,
                    np.minimum(i, t_ref.size - 1))


def _rms(x) -> float | None:
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    return float(np.sqrt(np.mean(x ** 2))) if x.size else None


def _max(x) -> float | None:
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    return float(np.max(x)) if x.size else None


def _wrap(a):
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def navigation_errors(tr: Trace) -> dict | None:
    """Estimate minus truth at the nearest truth stamp of each estimate."""
    if tr.nav_t.size == 0 or tr.truth_t.size == 0:
        return None
    j = _nearest(tr.truth_t, tr.nav_t)
    dp = tr.nav_pos - tr.truth_pos[j]
    dv = tr.nav_vel - tr.truth_vel[j]
    dh = np.degrees(_wrap(tr.nav_heading - tr.truth_heading[j]))
    horiz = np.hypot(dp[:, 0], dp[:, 1])
    vert = np.abs(dp[:, 2])
    return {'samples': int(tr.nav_t.size),
            'horizontal_rms_m': _rms(horiz), 'horizontal_max_m': _max(horiz),
            'vertical_rms_m': _rms(vert), 'vertical_max_m': _max(vert),
            'velocity_rms_mps': _rms(np.linalg.norm(dv, axis=1)),
            'heading_rms_deg': _rms(dh),
            'max_stamp_offset_s': float(np.max(np.abs(tr.truth_t[j] - tr.nav_t)))}


def wind_errors(tr: Trace) -> dict | None:
    """Horizontal wind estimate minus truth (nearest stamp), after convergence."""
    if tr.wind_nav_t.size == 0 or tr.wind_truth_t.size == 0:
        return None
    if tr.air_data_t.size:
        conv = tr.air_data_t[tr.converged > 0.5]
        source = AIR_DATA
        from_s = float(conv[0]) if conv.size else None
    else:
        source = f'first estimate + {WIND_CONVERGENCE_FALLBACK_S:g} s'
        from_s = float(tr.wind_nav_t[0] + WIND_CONVERGENCE_FALLBACK_S)
    out = {'converged_from_s': from_s, 'convergence_source': source, 'samples': 0,
           'rms_mps': None, 'max_mps': None, 'speed_rms_mps': None, 'direction_rms_deg': None}
    if from_s is None:
        return out
    keep = tr.wind_nav_t >= from_s - 1e-9
    if not np.any(keep):
        return out
    j = _nearest(tr.wind_truth_t, tr.wind_nav_t[keep])
    est, tru = tr.wind_nav[keep, :2], tr.wind_truth[j, :2]
    err = np.linalg.norm(est - tru, axis=1)
    speed = np.linalg.norm(est, axis=1) - np.linalg.norm(tru, axis=1)
    strong = np.linalg.norm(tru, axis=1) > 0.5      # direction is meaningless in a calm
    ddir = np.degrees(_wrap(np.arctan2(est[:, 1], est[:, 0]) - np.arctan2(tru[:, 1], tru[:, 0])))
    out.update(samples=int(keep.sum()), rms_mps=_rms(err), max_mps=_max(err),
               speed_rms_mps=_rms(speed),
               direction_rms_deg=_rms(ddir[strong]) if np.any(strong) else None)
    return out


def control_effort(tr: Trace) -> dict | None:
    """Line setpoint RMS and travel, measured line travel, tracking, guidance demands."""
    out: dict = {}
    if tr.setpoint_t.size:
        s = tr.setpoints
        for k, side in enumerate(('left', 'right')):
            x = s[:, k][np.isfinite(s[:, k])]
            out[f'{side}_setpoint_rms_m'] = _rms(x)
            out[f'{side}_setpoint_travel_m'] = float(np.sum(np.abs(np.diff(x)))) if x.size else 0.0
        out['setpoint_travel_m'] = out['left_setpoint_travel_m'] + out['right_setpoint_travel_m']
    if tr.winch_t.size:
        w = tr.winch_pos
        out['line_travel_m'] = float(np.sum(np.abs(np.diff(w, axis=0)))) if len(w) > 1 else 0.0
        if tr.setpoint_t.size:
            # the setpoint in force at each winch sample (the last one before it)
            i = np.searchsorted(tr.setpoint_t, tr.winch_t, side='right') - 1
            ok = i >= 0
            err = w[ok] - tr.setpoints[i[ok]]
            out['line_tracking_rms_m'] = _rms(err.reshape(-1))
    if tr.guidance_t.size:
        out['brake_rms'] = _rms(tr.guidance.get('symmetric_brake', []))
        out['turn_rate_demand_rms_radps'] = _rms(tr.guidance.get('turn_rate_demand_enu', []))
    return out or None


def analyze_trace(tr: Trace, scenario=None) -> dict:
    """The analysis dict of a `Trace` (see `analyze_bag`)."""
    target = wind_speed = wind_from = None
    if scenario is not None:
        target = tuple(scenario.target_ne_m)
        wind_speed, wind_from = scenario.wind.speed_mps, scenario.wind.from_deg
    elif tr.mission is not None and not (tr.touchdown and 'target_north_m' in tr.touchdown):
        target = (tr.mission['target_north'], tr.mission['target_east'])
    out = drop_summary(tr.truth_t, tr.truth_pos, tr.truth_vel, phases=tr.phases,
                       touchdown=tr.touchdown, target_ne_m=target, wind_speed_mps=wind_speed,
                       wind_from_deg=wind_from)
    if target is None and tr.touchdown and 'target_north_m' in tr.touchdown:
        target = (tr.touchdown['target_north_m'], tr.touchdown['target_east_m'])
    out['target_enu_m'] = None if target is None else [float(target[1]), float(target[0])]
    out['control_effort'] = control_effort(tr)
    out['navigation_error'] = navigation_errors(tr)
    out['wind_error'] = wind_errors(tr)
    out['topics'] = tr.topics
    out['bag'] = tr.path
    return out


# =========================================================================== reading

def _float(text):
    try:
        v = float(text)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def _status_of(name: str, node: str) -> bool:
    return name == node or name.endswith('/' + node) or name.endswith(': ' + node)


def _heading(q) -> float:
    return math.atan2(2.0 * (q[0] * q[3] + q[1] * q[2]), 1.0 - 2.0 * (q[2] ** 2 + q[3] ** 2))


def read_trace(bag: Bag | str | Path, required: Iterable[str] = REQUIRED_TOPICS) -> Trace:
    """The series of a bag; `BagMissingTopicsError` if a ``required`` topic is absent or empty."""
    if not isinstance(bag, Bag):
        with open_bag(bag) as b:
            return read_trace(b, required)
    listed = bag.topics
    absent = [t for t in required if t not in listed]
    empty = [t for t in required if t in listed and listed[t][1] == 0]
    if absent or empty:
        detail = '; '.join(x for x in (f'absent: {", ".join(absent)}' if absent else '',
                                       f'no messages: {", ".join(empty)}' if empty else '') if x)
        raise BagMissingTopicsError(bag.path, absent + empty, detail)
    wanted = [t for t in REQUIRED_TOPICS + OPTIONAL_TOPICS if t in listed]
    acc: dict[str, list] = {t: [] for t in wanted}
    phases_diag, touchdown, mission = [], None, None
    for topic, t_ns, msg in bag.messages(wanted):
        try:
            if topic in (TRUTH_ODOM, NAV_ODOM):
                s = mm.odometry_to_ned(msg)
                acc[topic].append((s.t_s, *s.position_ned_m, *s.velocity_ned_mps,
                                   _heading(s.quat_frd_ned)))
            elif topic in (TRUTH_WIND, NAV_WIND):
                w = mm.wind_from_msg(msg)
                acc[topic].append((w.t_s, *w.wind_ned_mps))
            elif topic == GUIDANCE:
                t_s, v = gm.named_values_from_msg(msg, gm.GUIDANCE_NAMES, finite=False)
                acc[topic].append((t_s, *(v[n] for n in gm.GUIDANCE_NAMES)))
            elif topic == SETPOINT:
                t_s, (left, right) = gm.line_setpoint_from_msg(msg)
                acc[topic].append((t_s, left, right))
            elif topic == WINCH:
                s = mm.winch_state_from_msg(msg)
                acc[topic].append((s.t_s, *s.position_m))
            elif topic == AIR_DATA:
                t_s, v = gm.named_values_from_msg(msg, ('converged',), finite=False)
                acc[topic].append((t_s, v['converged']))
            elif topic == MISSION:
                _, mission = gm.named_values_from_msg(msg, gm.MISSION_NAMES, finite=False)
            elif topic == DIAG:
                for st in msg.status:
                    values = {kv.key: kv.value for kv in st.values}
                    if _status_of(st.name, 'guidance') and 'phase' in values:
                        start = _float(values.get('t_s'))
                        if start is None:
                            start = stamps.stamp_to_seconds(msg.header.stamp.sec,
                                                         msg.header.stamp.nanosec)
                        phases_diag.append((start, values['phase']))
                    elif (touchdown is None and _status_of(st.name, 'dynamics')
                          and _float(values.get('touchdown_s')) is not None):
                        touchdown = {k: _float(v) for k, v in values.items()}
        except ValueError as err:
            raise BagCorruptError(bag.path, f'unreadable message on {topic} at '
                                  f'{t_ns / 1e9:.3f} s: {err}') from None
    tr = Trace(path=str(bag.path))

    def arr(topic, cols):
        rows = sorted(acc.get(topic, []), key=lambda r: r[0])
        return np.asarray(rows, dtype=float).reshape(-1, cols)

    a = arr(TRUTH_ODOM, 8)
    tr.truth_t, tr.truth_pos, tr.truth_vel, tr.truth_heading = a[:, 0], a[:, 1:4], a[:, 4:7], a[:, 7]
    a = arr(NAV_ODOM, 8)
    tr.nav_t, tr.nav_pos, tr.nav_vel, tr.nav_heading = a[:, 0], a[:, 1:4], a[:, 4:7], a[:, 7]
    a = arr(TRUTH_WIND, 4)
    tr.wind_truth_t, tr.wind_truth = a[:, 0], a[:, 1:4]
    a = arr(NAV_WIND, 4)
    tr.wind_nav_t, tr.wind_nav = a[:, 0], a[:, 1:4]
    a = arr(GUIDANCE, 1 + len(gm.GUIDANCE_NAMES))
    tr.guidance_t = a[:, 0]
    tr.guidance = {n: a[:, 1 + i] for i, n in enumerate(gm.GUIDANCE_NAMES)}
    a = arr(SETPOINT, 3)
    tr.setpoint_t, tr.setpoints = a[:, 0], a[:, 1:3]
    a = arr(WINCH, 3)
    tr.winch_t, tr.winch_pos = a[:, 0], a[:, 1:3]
    a = arr(AIR_DATA, 2)
    tr.air_data_t, tr.converged = a[:, 0], a[:, 1]
    tr.touchdown, tr.mission = touchdown, mission
    tr.phases = _phase_changes(sorted(phases_diag, key=lambda p: p[0]))
    if not tr.phases and tr.guidance_t.size:      # fall back on the command's phase index
        from airdrop_gnc.guidance.command import PHASES
        idx = tr.guidance['phase_index']
        tr.phases = _phase_changes([(t, PHASES[int(i)]) for t, i in zip(tr.guidance_t, idx)
                                    if math.isfinite(i) and 0 <= int(i) < len(PHASES)])
    tr.topics = topic_stats(bag)
    return tr


def _phase_changes(seq) -> list:
    out = []
    for start, name in seq:
        if not out or out[-1][1] != name:
            out.append((float(start), str(name)))
    return out


def _scenario(scenario):
    if scenario is None or hasattr(scenario, 'target_ne_m'):
        return scenario
    from airdrop_sim.scenario import load_scenario
    return load_scenario(scenario)


def load_analysis_data(path, scenario=None, required: Iterable[str] = REQUIRED_TOPICS
                       ) -> AnalysisData:
    """Series and analysis of the bag at ``path`` (for `write_plots`)."""
    with open_bag(path) as bag:
        tr = read_trace(bag, required)
    return AnalysisData(tr, analyze_trace(tr, _scenario(scenario)))


def analyze_bag(path, scenario=None, required: Iterable[str] = REQUIRED_TOPICS) -> dict:
    """The drop recorded in a bag, as a JSON-ready dict.

    Keys: the `drop_summary` keys, ``target_enu_m``, ``control_effort``,
    ``navigation_error``, ``wind_error``, ``topics`` (`topic_stats`), ``bag``.
    ``scenario`` (a `Scenario`, a scenario name or YAML path) overrides the target and
    wind of the bag's touchdown record.  A missing needed topic raises
    `BagMissingTopicsError`; a bad bag `BagCorruptError` / `BagNotFoundError`.
    """
    return load_analysis_data(path, scenario, required).summary
