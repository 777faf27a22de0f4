#!/usr/bin/env bash
# The Python client (python/bytewrist_client.py) against a fake daemon: requests, replies, typed errors,
# subscriptions. The same client drives the real daemon in tests/system/ (the kit's client fixture).
set -euo pipefail
SRC=${SRC:-$(cd "$(dirname "$0")/../.." && pwd)}
export SRC PYTHONDONTWRITEBYTECODE=1
exec python3 "$SRC/tests/python/test_client_fake_server.py"
