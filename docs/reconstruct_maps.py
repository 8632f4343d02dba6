"""Enumerate the two-bar 10x10 layouts that reproduce the [Re] paper's Table 1 A* lengths.

Run: ``python docs/reconstruct_maps.py``. A layout is two vertical bars of obstacles
(the [Re] paper's "vertically arranged static obstacles"), start (0, 0), goal (9, 9).
For map 1 the bars hang from the top and stand on the bottom (a serpentine, so A*(4) must
detour); for maps 2-4 the bars float ("added obstacles"). Only A*(4) and A*(8) lengths are
fitted; turns, node counts and policy-iteration sweeps are not. The script prints how many
layouts fit under each corner rule and checks that the shipped maps are among them.
"""

from __future__ import annotations

import itertools

import numpy as np

from audit.domains.gridworld.astar import astar
from audit.domains.gridworld.maps import GridMap, load_map

TARGETS = {1: (24.0, 18.73), 2: (18.0, 15.07)}


def layouts(number: int):
    """Yield every two-bar layout of map ``number``'s family as a boolean grid."""
    if number == 1:
        for ca, la, cb, sb in itertools.product(
            range(1, 9), range(3, 10), range(1, 9), range(1, 9)
        ):
            if cb > ca + 1:
                grid = np.zeros((10, 10), dtype=bool)
                grid[:la, ca], grid[sb:, cb] = True, True
                yield grid
    else:
        for ca, ra, la, cb, rb, lb in itertools.product(
            range(2, 5), range(1, 4), range(3, 6), range(5, 8), range(3, 6), range(3, 6)
        ):
            grid = np.zeros((10, 10), dtype=bool)
            grid[ra : ra + la, ca], grid[rb : rb + lb, cb] = True, True
            yield grid


def fits(obstacles: np.ndarray, corner: str, target: tuple[float, float]) -> bool:
    """Return whether A*(4) and A*(8) lengths round to Table 1's figures."""
    obstacles = obstacles.copy()
    obstacles[0, 0] = obstacles[9, 9] = False
    grid = GridMap(obstacles, (0, 0), (9, 9))
    got = (astar(grid, 4, corner=corner).distance, astar(grid, 8, corner=corner).distance)
    return (round(got[0], 2), round(got[1], 2)) == target


def main() -> None:
    """Print the number of fitting layouts per corner rule and check the shipped maps."""
    for number, target in TARGETS.items():
        for corner in ("free", "loose", "strict"):
            count = sum(fits(g, corner, target) for g in layouts(number))
            print(f"map {number} family, corner={corner}: {count} layouts fit {target}")
    for number in (1, 2, 3, 4):
        target = TARGETS[1 if number == 1 else 2]
        print(f"shipped map {number} fits: {fits(load_map(number).obstacles, 'free', target)}")


if __name__ == "__main__":
    main()
