"""Checks that this EvoGym installation reproduces the shipped reference runs byte for byte:
the platform (`robots/platform.json`) with the Ubot (`robots/ubot.json`) at (3, 1), under the
square and the constant schedule (`tests/reference/ubot_{square,constant}_{actions,pos}.csv`),
actions regenerated from their formulas and positions measured anew.

Run: /work/evogym-venv/bin/python tests/reference/measure/check_ubot_square.py
Writes nothing; exits non-zero on the first difference.
"""

import sys

from evogym_common import (actions_rows, constant_action, csv_text, make_sim, positions_rows,
                           reference_path, repo_path, run_schedule, square_action)


def same(name, measured):
    with open(reference_path(name), newline="") as f:
        shipped = f.read()
    if measured != shipped:
        for i, (a, b) in enumerate(zip(measured.splitlines(), shipped.splitlines())):
            if a != b:
                sys.exit(f"{name} differs first on line {i + 1}")
        sys.exit(f"{name} differs in length")
    print(f"{name} reproduced byte for byte")


for name, schedule in [("square", square_action), ("constant", constant_action(1.0))]:
    sim, _ = make_sim(repo_path("robots/platform.json"), repo_path("robots/ubot.json"), (3, 1))
    actions, positions = run_schedule(sim, schedule)
    same(f"ubot_{name}_actions.csv", csv_text(*actions_rows(actions)))
    same(f"ubot_{name}_pos.csv", csv_text(*positions_rows(positions)))
