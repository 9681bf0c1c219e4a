"""Regenerate the golden-force files: ``python verification/dem/golden/generate.py``."""
from verification.dem.golden_forces import write_golden

if __name__ == "__main__":
    for p in write_golden():
        print("wrote", p)
