#!/usr/bin/env bash
# Set up (first run), check the code (ruff, ruff format, mypy) and run the whole test
# suite; any failure fails the run. Extra arguments go to pytest. SSP_LINT=0 skips the
# checks, for a quick local rerun of some tests.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/bootstrap.sh" dev
cd "$root"
if [ "${SSP_LINT:-1}" != 0 ]; then
  echo "== ruff check" >&2
  .venv/bin/python -m ruff check .
  echo "== ruff format --check" >&2
  .venv/bin/python -m ruff format --check .
  echo "== mypy ssp_core app" >&2
  .venv/bin/python -m mypy ssp_core app
fi
# The browser test drives Debian's Chromium; install it when we may (root with apt).
if [ ! -x /usr/bin/chromium ] && [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null) \
    || echo "warning: could not install chromium; the browser test will be skipped" >&2
fi
echo "== pytest" >&2
exec .venv/bin/python -m pytest -n 2 "$@"
