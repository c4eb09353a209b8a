from __future__ import annotations

from typing import Any

from stable_baselines3.common.type_aliases import GymEnv

from sb3_mpq.mpq.mpq import MPQ
from sb3_mpq.mpq.policies import MPQPolicy


class SoftQ(MPQ):
    """
    Soft Q-learning with sampled actions (Haarnoja et al., ICML 2017), the MPQ paper's model-free baseline: MPQ
    with horizon 1 and a target network. With H = 1 the planner never steps the model: it samples N actions
    around a warm-started mean, weights them by exp(-Q(s, a) / lambda), and the free energy of those samples is the
    soft value used in the targets.

    Takes every argument of :class:`~sb3_mpq.MPQ`; only these defaults differ.

    :param policy: ``"MlpPolicy"``
    :param env: the real system: an env, a VecEnv or a registered id
    :param horizon: 1 (soft Q-learning); larger values give MPQ with a target network
    :param use_target_network: True: targets use a Polyak-averaged Q-network (coefficient ``tau``)
    :param tau: Polyak coefficient of the target network
    :param kwargs: the other arguments of :class:`~sb3_mpq.MPQ`
    """

    def __init__(
        self,
        policy: str | type[MPQPolicy],
        env: GymEnv | str,
        horizon: int = 1,
        use_target_network: bool = True,
        tau: float = 0.005,
        **kwargs: Any,
    ):
        super().__init__(policy, env, horizon=horizon, use_target_network=use_target_network, tau=tau, **kwargs)
