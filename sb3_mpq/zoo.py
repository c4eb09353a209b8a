"""rl-zoo3 with MPQ, MPPI and SoftQ registered beside the stock algorithms, without a fork of rl-zoo3.

    python -m sb3_mpq.zoo train --algo mpq --env MPQ/PendulumSwingup-v0 -f logs --eval-freq 800 --save-freq 1000
    python -m sb3_mpq.zoo enjoy --algo mpq --env MPQ/PendulumSwingup-v0 -f logs --no-render
    python -m sb3_mpq.zoo plot -f logs --env MPQ/PendulumSwingup-v0 --algos mpq mppi

The first word is rl-zoo3's script (train or enjoy), whose flags are rl-zoo3's own and work as documented there
(``--optimize`` with Optuna included: :mod:`sb3_mpq.zoo_optimize`),
or ``plot`` (:mod:`sb3_mpq.zoo_plot`: success and cost curves from the log folder, matplotlib only). Two defaults
differ from plain rl-zoo3, only when the flag is not given: ``-conf`` is this project's
``zoo_hyperparams/<algo>.yml`` (when that file exists; a wheel installs them as ``sb3_mpq.hyperparams``), and
``--gym-packages`` is ``mpq_envs`` (when installed), so that the ``MPQ/...`` ids are registered. Both are filled in
after rl-zoo3's own parser has read the command line, so every spelling it accepts (``--conf-file=my.yml``,
``--conf my.yml``, ``--algo=mpq``, ...) means what it means to rl-zoo3.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib.resources
import importlib.util
import sys
from collections.abc import Iterator
from pathlib import Path

from sb3_mpq import MPPI, MPQ, SoftQ

ZOO_ALGOS = {"mpq": MPQ, "mppi": MPPI, "softq": SoftQ}
DEFAULT_GYM_PACKAGE = "mpq_envs"
ZOO_SCRIPTS = {"train": "rl_zoo3.train", "enjoy": "rl_zoo3.enjoy"}
# zoo_hyperparams/ of the source tree, mapped to this name by pyproject.toml: a folder in editable and wheel installs.
HYPERPARAMS_FOLDER = Path(str(importlib.resources.files("sb3_mpq.hyperparams")))


def register_algorithms() -> None:
    """Add mpq, mppi and softq to rl-zoo3's algorithm table (the dict its CLIs read their choices from) and their
    Optuna samplers to its ``--optimize`` tables (:mod:`sb3_mpq.zoo_optimize`)."""
    from rl_zoo3.hyperparams_opt import HYPERPARAMS_CONVERTER, HYPERPARAMS_SAMPLER
    from rl_zoo3.utils import ALGOS

    from sb3_mpq.zoo_optimize import SAMPLERS, identity

    ALGOS.update(ZOO_ALGOS)
    HYPERPARAMS_SAMPLER.update(SAMPLERS)
    HYPERPARAMS_CONVERTER.update({algo: identity for algo in SAMPLERS})


def main(argv: list[str] | None = None) -> None:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] == "plot":
        from sb3_mpq.zoo_plot import main as plot_main

        plot_main(argv[1:])
        return
    if not argv or argv[0] not in ZOO_SCRIPTS:
        raise SystemExit(f"usage: python -m sb3_mpq.zoo {{{','.join(ZOO_SCRIPTS)},plot}} [flags]\n{__doc__}")
    script, flags = argv[0], argv[1:]
    register_algorithms()
    # Imported one by one, not through rl_zoo3.cli: its plot scripts need pandas and seaborn, which train does not.
    run = getattr(importlib.import_module(ZOO_SCRIPTS[script]), script)
    # rl-zoo3's scripts parse sys.argv; restored so that a caller in this process (a test, a notebook) keeps its own.
    argv_before, sys.argv = sys.argv, [f"rl_zoo3 {script}", *flags]
    try:
        with our_defaults_after_parsing(script):
            run()
    finally:
        sys.argv = argv_before


@contextlib.contextmanager
def our_defaults_after_parsing(script: str) -> Iterator[None]:
    """The first command line rl-zoo3's script parses gets this project's defaults where it left a flag unset: its
    own parser has read every spelling, so none is overridden or missed."""
    original = argparse.ArgumentParser.parse_args

    def parse_args(parser, args=None, namespace=None):
        argparse.ArgumentParser.parse_args = original  # rl-zoo3's own command line only, not a later parser's
        parsed = original(parser, args, namespace)
        if getattr(parsed, "gym_packages", None) == [] and importlib.util.find_spec(DEFAULT_GYM_PACKAGE):
            parsed.gym_packages = [DEFAULT_GYM_PACKAGE]
        conf = HYPERPARAMS_FOLDER / f"{getattr(parsed, 'algo', None)}.yml"
        if script == "train" and getattr(parsed, "conf_file", "") is None and conf.is_file():
            parsed.conf_file = str(conf)
        return parsed

    argparse.ArgumentParser.parse_args = parse_args
    try:
        yield
    finally:
        argparse.ArgumentParser.parse_args = original


if __name__ == "__main__":
    main()
