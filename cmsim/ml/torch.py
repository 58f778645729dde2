"""The torch adapter of :func:`cmsim.ml.windows`: an ``IterableDataset`` of single windows.

Needs torch (``pip install torch``); importing this module without it raises
:class:`~cmsim.errors.InputError` naming the missing package. With a
``DataLoader`` of several workers, each worker reads its own shards (the
``part`` of :func:`~cmsim.ml.windows`), so every window comes once.
"""

from __future__ import annotations

from collections.abc import Sequence

from ..errors import InputError
from . import windows

try:
    import torch
    from torch.utils.data import IterableDataset, get_worker_info
except ImportError:  # pragma: no cover - depends on the environment
    raise InputError("torch", "is not installed; allowed: 'pip install torch' to use cmsim.ml.torch") from None

__all__ = ["WindowDataset"]


class WindowDataset(IterableDataset):
    """Windows of a dataset as ``(x, y)`` items: ``x`` a tensor (channels, length) float32, ``y`` the label
    (a tensor for a numeric label, else the string), in the order of :func:`cmsim.ml.windows` with the same
    arguments (``batch_size`` sets only how many windows are read at a time).

    Examples
    --------
    >>> from torch.utils.data import DataLoader  # doctest: +SKIP
    >>> data = WindowDataset("datasets/quickstart", ["accel_1b1_m_s2"], 1024, 512, split="train")  # doctest: +SKIP
    >>> for x, y in DataLoader(data, batch_size=64):  # doctest: +SKIP
    ...     pass  # x: (64, 1, 1024) float32; y: 64 fault types
    """

    def __init__(
        self,
        dataset,
        channels: Sequence[str],
        length: int,
        hop: int,
        split=None,
        **options,
    ):
        from ..engine.reader import load_dataset

        if "part" in options or "with_index" in options:
            raise InputError("options", "'part' and 'with_index' are set by the adapter; allowed: the other options")
        self.dataset = load_dataset(dataset)
        self.args = (list(channels), length, hop, split)
        self.options = options
        windows(self.dataset, *self.args, **options)  # bad input is refused here, before any shard is read

    def __iter__(self):
        info = get_worker_info()
        part = (0, 1) if info is None else (info.id, info.num_workers)
        for x, y in windows(self.dataset, *self.args, **self.options, part=part):
            xs = torch.from_numpy(x)
            numeric = y.dtype.kind in "biuf"
            ys = torch.from_numpy(y) if numeric else y.tolist()
            for i in range(len(xs)):
                yield xs[i], ys[i]
