"""``python -m uav_info_env.benchmark``: the benchmark's command line (`uav_info_env.benchmark.cli`)."""

from .cli import main

raise SystemExit(main())
