#!/usr/bin/env bash
# Soak: 60 s of the daemon against the emulated drives, streaming the circle; overruns, RSS and
# file descriptors must not grow against the run's own early samples (bench/soak). At 50 Hz with
# normal scheduling, as the other vcan tests run: user-mode Linux on a loaded 2-core host does not
# keep the emulated drives answering at 200 Hz and above (docs/PERFORMANCE.md). The 1 kHz run is
# `bench/soak 3600` where vcan is native.
set -euo pipefail
BUILD=${BUILD:?BUILD must name the build directory}
SRC=${SRC:-$(cd "$(dirname "$0")/../.." && pwd)}
exec "$SRC/bench/soak" 60 --rate 50 --rt-priority 0 --build "$BUILD"
