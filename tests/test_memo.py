"""The bounded caches (wheelrail.memo): the oldest entry goes first, an object's entries go
with it."""

import gc

import pytest

from wheelrail.memo import BoundedCache, PerObjectCache


def test_holds_at_most_size_entries_and_drops_the_oldest():
    c = BoundedCache(2)
    c.put("a", 1)
    c.put("b", 2)
    assert c.put("c", 3) == 3
    assert len(c) == 2 and "a" not in c and c["b"] == 2 and c.get("c") == 3
    c.put("b", 20)                       # an update is no insertion: nothing dropped
    assert len(c) == 2 and c["b"] == 20 and "c" in c
    assert c.get("zz", "none") == "none"
    c.clear()
    assert len(c) == 0


def test_size_must_be_positive():
    with pytest.raises(ValueError, match="size = 0"):
        BoundedCache(0)


def test_per_object_entries_vanish_with_the_object():
    class Table:
        pass

    per = PerObjectCache(3)
    t = Table()
    per.of(t).put("k", 1)
    assert per.of(t)["k"] == 1 and per.of(t) is per.of(t)
    del t
    gc.collect()
    assert len(per._per) == 0
