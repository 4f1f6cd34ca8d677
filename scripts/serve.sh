#!/usr/bin/env bash
# Set up (first run) and start the service on localhost:8000; settings from SSP_* variables.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/bootstrap.sh" runtime
cd "$root"
exec .venv/bin/python -m app "$@"
