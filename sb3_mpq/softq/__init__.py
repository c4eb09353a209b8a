from sb3_mpq.softq.softq import SoftQ

__all__ = ["SoftQ"]
