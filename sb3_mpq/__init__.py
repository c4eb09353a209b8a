"""Model Predictive Q-Learning (MPQ) for Stable-Baselines3."""

from sb3_mpq.mppi import MPPI
from sb3_mpq.mpq import MPQ
from sb3_mpq.planner import MPPIPlanner
from sb3_mpq.softq import SoftQ

__version__ = "0.2.0"

__all__ = ["MPPI", "MPPIPlanner", "MPQ", "SoftQ", "__version__"]
