"""The suite's shared set-up: the helpers of tests/ (such as `strategies`) importable from every test folder."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
