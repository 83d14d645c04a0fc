"""Which query points have a reference point within a radius: a cell list in numpy, periodic by ghost copies."""

from __future__ import annotations

import itertools

import numpy as np

_PAIRS_PER_CHUNK = 2_000_000


def periodic_images(points: np.ndarray, radius: float, lower: np.ndarray, size: np.ndarray,
                    periodic: np.ndarray) -> np.ndarray:
    """points plus their copies shifted by one box length along periodic axes, where within radius of a face."""
    result = points
    for axis in np.flatnonzero(periodic):
        near_lower = result[result[:, axis] < lower[axis] + radius]
        near_upper = result[result[:, axis] > lower[axis] + size[axis] - radius]
        shift = np.zeros(3)
        shift[axis] = size[axis]
        result = np.concatenate([result, near_lower + shift, near_upper - shift])
    return result


def within_distance(query: np.ndarray, reference: np.ndarray, radius: float, dimension: int) -> np.ndarray:
    """Boolean mask over query: True where some reference point lies within radius (inclusive)."""
    found = np.zeros(len(query), dtype=bool)
    if len(query) == 0 or len(reference) == 0:
        return found
    origin = np.minimum(query.min(axis=0), reference.min(axis=0)) - radius
    reference_cells = np.floor((reference - origin) / radius).astype(np.int64)[:, :dimension]
    query_cells = np.floor((query - origin) / radius).astype(np.int64)[:, :dimension]
    extent = np.maximum(reference_cells.max(axis=0), query_cells.max(axis=0)) + 3

    def key(cells: np.ndarray) -> np.ndarray:
        result = np.zeros(len(cells), dtype=np.int64)
        for axis in range(dimension):
            result = result * extent[axis] + cells[:, axis]
        return result

    order = np.argsort(key(reference_cells), kind="stable")
    sorted_keys = key(reference_cells)[order]
    for offset in itertools.product((-1, 0, 1), repeat=dimension):
        pending = np.flatnonzero(~found)
        if pending.size == 0:
            break
        neighbour_keys = key(query_cells[pending] + np.asarray(offset))
        start = np.searchsorted(sorted_keys, neighbour_keys, side="left")
        stop = np.searchsorted(sorted_keys, neighbour_keys, side="right")
        _mark_close(query, reference, order, pending, start, stop - start, radius, found)
    return found


def _mark_close(query: np.ndarray, reference: np.ndarray, order: np.ndarray, pending: np.ndarray,
                start: np.ndarray, counts: np.ndarray, radius: float, found: np.ndarray) -> None:
    """Tests every (pending query, candidate) pair, in chunks of bounded size, and marks the close ones."""
    cumulative = np.cumsum(counts)
    begin = 0
    while begin < len(pending):
        base = cumulative[begin - 1] if begin > 0 else 0
        end = int(np.searchsorted(cumulative, base + _PAIRS_PER_CHUNK, side="right"))
        end = max(end, begin + 1)
        chunk_counts = counts[begin:end]
        total = int(chunk_counts.sum())
        if total:
            owner = np.repeat(np.arange(begin, end), chunk_counts)
            first = np.repeat(start[begin:end] - (np.cumsum(chunk_counts) - chunk_counts), chunk_counts)
            candidate = order[first + np.arange(total)]
            distance2 = np.sum((query[pending[owner]] - reference[candidate]) ** 2, axis=1)
            found[pending[owner[distance2 <= radius * radius]]] = True
        begin = end


def nearest_index(query: np.ndarray, reference: np.ndarray, dimension: int, radius: float) -> np.ndarray:
    """For each query point, the index of the nearest reference point (ties: the lowest index), searched among the
    reference points within radius of some query point (all of them if none is): brute force over that band, in
    blocks of query points of bounded memory (for the walls of a gas against the filled particles)."""
    band = np.flatnonzero(within_distance(reference, query, radius, dimension))
    if band.size == 0:
        band = np.arange(len(reference))
    near = reference[band, :dimension]
    chunk = max(1, _PAIRS_PER_CHUNK // len(band))
    result = np.empty(len(query), dtype=np.int64)
    for begin in range(0, len(query), chunk):
        block = query[begin:begin + chunk, :dimension]
        distance2 = np.zeros((len(block), len(near)))
        for axis in range(dimension):
            distance2 += (block[:, axis, None] - near[None, :, axis]) ** 2
        result[begin:begin + chunk] = band[np.argmin(distance2, axis=1)]
    return result
