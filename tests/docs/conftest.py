"""The documentation's generators (docs/_ext) import each other by name, as Sphinx loads them
(docs/conf.py puts their folder on the path): so do the tests that load them."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "docs" / "_ext"))
