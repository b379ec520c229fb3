"""Bounded in-process caches: the one home of the "keep the last few" rule.

Tables that are expensive to build and cheap to keep (a half-space's influence table, the
point tables of the track loads, a worker's Green's functions) are kept in a
:class:`BoundedCache` keyed by what they were built from.  It holds at most ``size`` entries
and forgets the oldest first, so a study over many speeds or grids never grows without
bound.  Caches keyed by a live object use :class:`PerObjectCache`, which forgets the entries
of an object once it is gone.
"""

from __future__ import annotations

import weakref

__all__ = ["BoundedCache", "PerObjectCache"]


class BoundedCache:
    """A mapping that keeps at most ``size`` entries, the oldest inserted dropped first.

    Parameters
    ----------
    size : int
        The most entries it holds (>= 1).
    """

    def __init__(self, size: int):
        if int(size) < 1:
            raise ValueError(f"size = {size!r} must be at least 1")
        self.size = int(size)
        self._items: dict = {}

    def get(self, key, default=None):
        """The value of ``key``, or ``default`` if it is not held.

        Parameters
        ----------
        key : hashable
        default : object, optional
        """
        return self._items.get(key, default)

    def put(self, key, value):
        """Hold ``value`` under ``key`` (the oldest entry dropped if full); returns ``value``.

        Parameters
        ----------
        key : hashable
        value : object
        """
        if key not in self._items and len(self._items) >= self.size:
            self._items.pop(next(iter(self._items)))
        self._items[key] = value
        return value

    def clear(self) -> None:
        """Forget every entry."""
        self._items.clear()

    def __contains__(self, key) -> bool:
        return key in self._items

    def __getitem__(self, key):
        return self._items[key]

    def __len__(self) -> int:
        return len(self._items)


class PerObjectCache:
    """A :class:`BoundedCache` per live object (weakly referenced): entries derived from an
    object (e.g. the kernel records of one table of Green's functions) vanish with it.

    Parameters
    ----------
    size : int
        The most entries held per object.
    """

    def __init__(self, size: int):
        self.size = int(size)
        self._per: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()

    def of(self, obj) -> BoundedCache:
        """The cache of ``obj`` (made empty on first use).

        Parameters
        ----------
        obj : object
            Any object that can be weakly referenced.
        """
        cache = self._per.get(obj)
        if cache is None:
            cache = self._per[obj] = BoundedCache(self.size)
        return cache
