"""The paper system's results stay bit-identical: the fingerprints recorded before the simulator loop
was split into phases (tests/python/data/part1_hashes.json, written by
part1_fingerprint.py) must be reproduced exactly by today's code."""

from __future__ import annotations

import json

import part1_fingerprint as fp
import pytest


@pytest.fixture(scope="module")
def current() -> dict[str, object]:
    return fp.compute()


def _recorded() -> dict[str, object]:
    return json.loads(fp.DATA.read_text())


@pytest.mark.parametrize("key", sorted(_recorded()))
def test_part1_result_is_bit_identical(current: dict[str, object], key: str) -> None:
    assert current[key] == _recorded()[key]
