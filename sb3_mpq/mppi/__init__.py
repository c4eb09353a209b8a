from sb3_mpq.mppi.mppi import MPPI

__all__ = ["MPPI"]
