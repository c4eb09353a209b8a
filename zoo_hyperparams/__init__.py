"""rl-zoo3 hyperparameters of the MPQ tasks, one ``<algo>.yml`` each, shipped in the wheel as ``sb3_mpq.hyperparams``
(package data) so that ``python -m sb3_mpq.zoo train`` finds them without a source checkout."""
