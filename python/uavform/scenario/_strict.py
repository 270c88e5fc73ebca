"""Strict attributes for the scenario's dataclasses: a typo is an error, not a no-op.

``sc.guidance.gama = 5.0`` would otherwise add an attribute nothing reads. A section class
derives from :class:`Strict`; setting a name that is neither one of its dataclass fields
nor a property with a setter raises ``AttributeError`` naming the valid fields, as the file
parser does for unknown keys. The check is in ``__setattr__`` only, so the dataclass
``__init__``, ``__post_init__``, ``copy.deepcopy``, pickling (which restore ``__dict__``
directly) and ``dataclasses.replace`` (which calls ``__init__``) are unaffected.
"""

from __future__ import annotations

import dataclasses
from functools import cache
from typing import Any

__all__ = ["Strict"]


@cache
def _settable(cls: Any) -> frozenset[str]:
    names = {f.name for f in dataclasses.fields(cls)}
    for klass in cls.__mro__:
        for name, value in vars(klass).items():
            if isinstance(value, property) and value.fset is not None:
                names.add(name)
    return frozenset(names)


class Strict:
    """Base of the scenario's dataclasses: only their fields can be set."""

    __slots__ = ()

    def __setattr__(self, name: str, value: Any) -> None:
        cls: Any = type(self)
        if name not in _settable(cls):
            fields = ", ".join(f.name for f in dataclasses.fields(cls))
            raise AttributeError(f"{cls.__name__} has no field {name!r}; fields: {fields}")
        object.__setattr__(self, name, value)
