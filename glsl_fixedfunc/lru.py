"""A bounded cache: the least recently used entries go first.

Every cache that holds GPU objects or per-scene work is one of these, so a
long-running process that renders ever new sizes, meshes or scenes holds at
most ``size`` entries (and, where a ``weigh`` function is given, at most
``max_weight`` of whatever it weighs, bytes say, beyond the newest entry).
``on_evict(key, value)`` releases what an entry holds when it leaves.

With ``weak_keys`` an entry also goes, without ``on_evict``, as soon as its
key is garbage-collected: the cache never keeps a key alive.
"""

from __future__ import annotations

import weakref
from collections import OrderedDict
from collections.abc import Callable, Iterator
from typing import Generic, TypeVar

K = TypeVar("K")
V = TypeVar("V")


class LRU(Generic[K, V]):
    """At most ``size`` entries; :meth:`get` counts as a use."""

    def __init__(
        self,
        size: int,
        on_evict: Callable[[K, V], None] | None = None,
        *,
        weigh: Callable[[V], int] | None = None,
        max_weight: int | None = None,
        weak_keys: bool = False,
    ) -> None:
        if size < 1:
            raise ValueError("an LRU holds at least one entry")
        self.size = size
        self.data: OrderedDict[K, V] = OrderedDict()
        self._weak = weak_keys
        self._on_evict = on_evict
        self._weigh = weigh
        self.max_weight = max_weight
        self.weight = 0
        self.evictions = 0

    def _key(self, key: K, watch: bool = False) -> K:
        if not self._weak:
            return key
        return weakref.ref(key, self._died) if watch else weakref.ref(key)  # type: ignore[return-value]

    def _died(self, ref: object) -> None:
        self.pop(ref)  # type: ignore[arg-type]

    def get(self, key: K) -> V | None:
        k = self._key(key)
        value = self.data.get(k)
        if value is not None:
            self.data.move_to_end(k)
        return value

    def put(self, key: K, value: V) -> None:
        """Insert (or replace) ``key``; evict the oldest entries beyond the bounds."""
        old = self.data.pop(self._key(key), None)
        if old is not None:
            self._gone(key, old)
        self.data[self._key(key, watch=True)] = value
        if self._weigh is not None:
            self.weight += self._weigh(value)
        while len(self.data) > self.size or (
            self.max_weight is not None and self.weight > self.max_weight and len(self.data) > 1
        ):
            k, v = self.data.popitem(last=False)
            self._gone(k, v)

    def pop(self, key: K) -> V | None:
        """Remove ``key`` without calling ``on_evict``; its value (None if absent)."""
        value = self.data.pop(
            key if self._weak and isinstance(key, weakref.ref) else self._key(key), None
        )
        if value is not None and self._weigh is not None:
            self.weight -= self._weigh(value)
        return value

    def clear(self) -> None:
        """Evict every entry (``on_evict`` is called for each)."""
        while self.data:
            k, v = self.data.popitem(last=False)
            self._gone(k, v)

    def _gone(self, key: K, value: V) -> None:
        if self._weigh is not None:
            self.weight -= self._weigh(value)
        self.evictions += 1
        if self._on_evict is not None:
            self._on_evict(key, value)

    def __len__(self) -> int:
        return len(self.data)

    def __contains__(self, key: object) -> bool:
        return self._key(key) in self.data  # type: ignore[arg-type]

    def __iter__(self) -> Iterator[K]:
        if self._weak:
            return iter([k for k in (r() for r in list(self.data)) if k is not None])  # type: ignore[operator]
        return iter(self.data)

    def values(self) -> list[V]:
        return list(self.data.values())
