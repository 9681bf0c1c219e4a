"""``python -m primer.exercises lessonN [--file PATH]``: the same as ``primer check``."""
import sys

from .check import main

sys.exit(main())
