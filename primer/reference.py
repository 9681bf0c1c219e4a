"""The paper's reported numbers that the lessons compare with (Fernandes, Ferrás & Afonso 2023, CC BY 4.0).

Values read from the text of the paper; each names where it is stated."""
from __future__ import annotations

PAPER_INCREASE_AT_100 = {0.10: 0.05, 0.30: 0.35}
"""Torque increase over the particle-free torque at γ̇_R = 100 1/s, by volume fraction (§4, Fig 7)."""

PAPER_FIG8_TIMES = (1.0, 2.0, 3.0, 4.0)
"""The times [s] of the particle views of Fig 8 (φ = 10 %)."""
