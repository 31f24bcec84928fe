"""Rosbag2 traces of the node graph: crash-safe segmented recording, checked reading,
drop analysis and plots.  Pure Python on ``rosbags`` (no rclpy): the recorder node feeds
`SegmentedBagWriter` the serialised messages of raw subscriptions; ``airdrop-analyze``
(`cli`) reads a bag back.

Submodules are imported lazily so that ``import airdrop_gnc.traces.writer`` does not pull
in numpy-heavy analysis or matplotlib.
"""

from __future__ import annotations

from airdrop_gnc.traces.errors import (BagCorruptError, BagError, BagExistsError,
                                       BagMissingTopicsError, BagNotFoundError)

__all__ = ['BagError', 'BagExistsError', 'BagCorruptError', 'BagMissingTopicsError',
           'BagNotFoundError', 'SegmentedBagWriter', 'open_bag', 'topic_stats', 'analyze_bag',
           'drop_summary', 'write_plots']

_LAZY = {'SegmentedBagWriter': 'writer', 'open_bag': 'reader', 'topic_stats': 'reader',
         'analyze_bag': 'analyze', 'drop_summary': 'analyze', 'write_plots': 'plots'}


def __getattr__(name):
    if name in _LAZY:
        import importlib
        return getattr(importlib.import_module(f'airdrop_gnc.traces.{_LAZY[name]}'), name)
    raise AttributeError(f'module {__name__!r} has no attribute {name!r}')
