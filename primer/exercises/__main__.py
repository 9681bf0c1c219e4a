"""``python -m primer.exercises lessonN [--file PATH]``: the same as ``primer check``."""
import sys

from .grader import main

sys.exit(main())
