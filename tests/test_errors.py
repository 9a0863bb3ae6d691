"""The exception trees of ``pcfs`` and ``biped``: their errors survive pickling whole.

A campaign or a benchmark runs episodes in worker processes, and an error raised there
comes back pickled. Python pickles an exception as its class and ``args`` (here the
formatted message alone), and unpickling calls the constructor with those: an error whose
constructor takes several arguments failed to unpickle, and a process pool's result
thread died on it (the pool hung, or broke with no word of the error).
"""

from __future__ import annotations

import pickle
from concurrent.futures import ProcessPoolExecutor
from importlib import metadata
from pathlib import Path

import pytest

from biped import g1
from biped.errors import FrameNotFoundError, ModelNotFoundError
from pcfs.errors import InvalidParameterError, OutputPathError, UnknownControllerError

ERRORS = [
    (InvalidParameterError("stiffness [N/m]", -1.0, "> 0"), ("name", "value", "requirement")),
    (
        OutputPathError("--plot", "/no/such/dir/a.png", "its folder does not exist"),
        ("option", "path", "reason"),
    ),
    (UnknownControllerError("pd", ["pi", "pid"]), ("name", "known")),
    (ModelNotFoundError("G1 URDF", ["/a", "/b"]), ("what", "searched")),
    (FrameNotFoundError("left_toe", ["left_foot", "right_foot"]), ("name", "frames")),
]


@pytest.mark.parametrize(("error", "attributes"), ERRORS, ids=[type(e).__name__ for e, _ in ERRORS])
def test_error_round_trips_through_pickle(error: Exception, attributes: tuple[str, ...]) -> None:
    copy = pickle.loads(pickle.dumps(error))
    assert type(copy) is type(error)
    assert str(copy) == str(error)
    for name in attributes:
        assert getattr(copy, name) == getattr(error, name), name


def _raise_invalid(value: float) -> None:
    raise InvalidParameterError("terrain seed", value, "an integer >= 0")


def test_error_raised_in_a_worker_process_comes_back_whole() -> None:
    with ProcessPoolExecutor(1) as pool:
        error = pool.submit(_raise_invalid, -1).exception(timeout=60)
    assert isinstance(error, InvalidParameterError)
    assert (error.name, error.value, error.requirement) == ("terrain seed", -1, "an integer >= 0")
    assert str(error) == "invalid terrain seed: -1 (must be an integer >= 0)"


def test_g1_description_is_the_file_the_distribution_installed() -> None:
    """Cross-check through the wheel's RECORD: the URDF listed there is the one found."""
    dist = metadata.distribution("example-robot-data")
    listed = [
        dist.locate_file(f)
        for f in dist.files or ()
        if f.as_posix().endswith(f"/g1_description/{g1.G1_URDF}")
    ]
    assert [g1.g1_description_dir() / g1.G1_URDF] == listed


def test_missing_example_robot_data_names_what_was_searched(monkeypatch) -> None:
    monkeypatch.setattr(g1, "G1_DISTRIBUTION", "no-such-distribution")
    with pytest.raises(ModelNotFoundError, match="'no-such-distribution'") as info:
        g1.g1_description_dir()
    assert info.value.what == "example-robot-data's G1 description"


def test_distribution_without_the_g1_lists_the_folder_searched(monkeypatch) -> None:
    monkeypatch.setattr(g1, "G1_RELATIVE", Path("no/such/g1_description"))
    expected = str(metadata.distribution("example-robot-data").locate_file(g1.G1_RELATIVE))
    with pytest.raises(ModelNotFoundError) as info:
        g1.g1_description_dir()
    assert info.value.searched == (expected,)
