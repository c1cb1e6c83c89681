"""Test-suite settings shared by every test directory.

Under ``CI`` (set by ``.ci/run``) hypothesis is derandomized and keeps no example
database, so a run is the same on every machine and a fresh clone cannot be turned red by a
replayed example; local runs keep exploring new examples.
"""

import os

from hypothesis import HealthCheck, settings

settings.register_profile(
    "ci", derandomize=True, database=None, deadline=None, print_blob=True, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile("dev", deadline=None)
settings.load_profile("ci" if os.environ.get("CI") else "dev")
