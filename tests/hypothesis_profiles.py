"""The Hypothesis profiles, chosen by HYPOTHESIS_PROFILE (.ci/run sets `ci`; unset, `ci`
when CI is set, else `dev`). conftest.py loads one before any test module builds its
own settings objects, which start from the profile loaded then.

- ci:  every run draws the same examples (a red run can be rerun and seen again), with
  no example database (a fresh clone has none to replay; nothing is written into it),
  no deadline and no too_slow health check (both time the machine, which CI shares), and
  a failure's reproduction blob printed.
- dev: Hypothesis's defaults: each run explores new examples and remembers failures in
  .hypothesis/.
"""

from __future__ import annotations

import os
from collections.abc import Mapping

from hypothesis import HealthCheck, settings

settings.register_profile(
    "ci",
    derandomize=True,
    database=None,
    deadline=None,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile("dev")


def load(environ: Mapping[str, str] = os.environ) -> str:
    """Load the profile ``environ`` asks for; its name."""
    name = environ.get("HYPOTHESIS_PROFILE") or ("ci" if environ.get("CI") else "dev")
    settings.load_profile(name)
    return name
