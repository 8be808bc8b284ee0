"""Shared paths and readers of the reference data measured with EvoGym 2.0.0
(tests/reference/ of the repository)."""

import csv
import json
import os

import numpy as np
import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
REFERENCE = os.path.join(REPO, "tests", "reference")


def reference(name):
    return os.path.join(REFERENCE, name)


def repo(*parts):
    return os.path.join(REPO, *parts)


def read_rows(name):
    """A reference CSV as its header and rows of strings."""
    with open(reference(name), newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def read_table(name):
    """A numeric reference CSV: {t: array of the other columns}."""
    header, rows = read_rows(name)
    return {int(row[0]): np.array([float(v) for v in row[1:]]) for row in rows}


def read_json(name):
    with open(reference(name)) as f:
        return json.load(f)


def bits(array):
    """The exact bit patterns of a float64 array (NaN-safe equality)."""
    return np.ascontiguousarray(np.asarray(array, dtype=np.float64)).view(np.uint64)


def assert_bits_equal(actual, expected, what):
    a, e = bits(actual), bits(expected)
    assert a.shape == e.shape, f"{what}: shape {a.shape} != {e.shape}"
    if not np.array_equal(a, e):
        first = int(np.flatnonzero(a.ravel() != e.ravel())[0])
        raise AssertionError(
            f"{what}: value {first} differs: {np.asarray(actual).ravel()[first]!r} "
            f"!= {np.asarray(expected).ravel()[first]!r}"
        )


@pytest.fixture
def ubot_structure():
    from spikewalk import WorldObject

    robot = WorldObject.from_json(reference("bestbot.json"))
    return robot.get_structure(), robot.get_connections()
