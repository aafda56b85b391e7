"""``python agents/train_ppo.py --help``: the same as ``fovgym train`` (:mod:`fovgym.cli.commands`).

A thin entry point: the code lives in the package (:mod:`fovgym.rl`), so it works from
any install of fovgym.
"""

import sys

from fovgym.cli.commands import script_main

if __name__ == "__main__":
    sys.exit(script_main("train", "train_ppo"))
