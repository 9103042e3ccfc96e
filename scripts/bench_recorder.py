#!/usr/bin/env python3
"""Recorder memory benchmark: peak RSS over time while a RecorderNode records a synthetic
10 kHz loop stream (see pkm_ros/nodes/recorder_bench.py).

    python scripts/bench_recorder.py                       # 60 s at 10 kHz, MCAP
    python scripts/bench_recorder.py --duration 5 --compression zstd --json runs/rss.json
"""

from __future__ import annotations

import sys

from pkm_ros.tools.recorder_bench import main

if __name__ == "__main__":
    sys.exit(main())
