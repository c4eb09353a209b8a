from sb3_mpq.mpq.mpq import MPQ
from sb3_mpq.mpq.policies import MlpPolicy, MPQPolicy

__all__ = ["MPQ", "MlpPolicy", "MPQPolicy"]
