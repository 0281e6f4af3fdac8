"""Entry point of `tools/evaluate` (run through the project venv python).

Usage: <repo>/.venv/bin/python <repo>/tools/evaluation/evaluate.py --help
"""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from evaluation.cli import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
