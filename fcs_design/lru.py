"""One bounded least-recently-used cache, for the few caches keyed on what ``functools.lru_cache`` cannot hash.

``functools.lru_cache`` serves wherever the arguments are hashable. Where the key must
be built from arrays (an open loop's matrix bytes) or a value must be checked before it
is trusted, the caller builds the key and uses this: eviction drops the least recently
used entry, never the whole cache.

>>> cache = LRU(2)
>>> cache.put("a", 1); cache.put("b", 2); cache.get("a")
1
>>> cache.put("c", 3)          # "b" was used least recently
>>> cache.get("b") is None, cache.get("c")
(True, 3)
"""

from __future__ import annotations

from collections import OrderedDict

__all__ = ["LRU"]


class LRU:
    """A mapping of at most ``maxsize`` entries, the least recently used evicted first."""

    def __init__(self, maxsize):
        self.maxsize = int(maxsize)
        self._data = OrderedDict()

    def get(self, key, default=None):
        if key not in self._data:
            return default
        self._data.move_to_end(key)
        return self._data[key]

    def put(self, key, value):
        self._data[key] = value
        self._data.move_to_end(key)
        while len(self._data) > self.maxsize:
            self._data.popitem(last=False)

    def values(self):
        return list(self._data.values())

    def clear(self):
        self._data.clear()

    def __len__(self):
        return len(self._data)
