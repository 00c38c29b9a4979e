"""The cross-play robustness protocol of Osa & Harada (ICRA 2024) as one resumable command:
`python -m mjx_assist.protocol` (docs/robustness.md).

Trains each method's caregivers (5 seeds in one vmapped run) and a separate partner population, evaluates
every caregiver seed with its own receiver (training column) and with every partner (test column), and
writes the paper's table, t-tests, IQM intervals, the population cross-play heatmap, the worst-case-z
audit and the diversity of the receiver across styles.

plan.py (which runs; reuse) · episodes.py (evaluation and its cache) · crossplay.py (the matrix) ·
audit.py (z grid) · diversity.py (behaviour across styles) · stats.py · report.py (table) · figures.py ·
pipeline.py (the stages) · __main__.py (the command line)
"""

from mjx_assist.protocol.pipeline import run_protocol
from mjx_assist.protocol.spec import ProtocolSpec

__all__ = ["ProtocolSpec", "run_protocol"]
