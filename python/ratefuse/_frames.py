"""Recordings from pandas DataFrames (wide logs already in memory)."""

from __future__ import annotations

import os
from collections.abc import Iterator, Mapping
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from ratefuse._native import Recording, recording_from_columns

__all__ = ["recording_from_dataframe"]


class _DataFrame(Protocol):
    """What is used of a pandas DataFrame: its column labels and its columns by label."""

    @property
    def columns(self) -> Any: ...

    def __getitem__(self, key: Any) -> Any: ...


def _as_array(series: Any) -> NDArray[Any]:
    """A column as int64 (an integer column with every row present) or float64 (NaN where a
    row has no sample: pandas' missing values, of float or nullable integer columns); dates
    and times as datetime64 (with a zone: in UTC), NaT where a row has no sample."""
    kind = getattr(series.dtype, "kind", "O")
    if kind in "iu" and not bool(series.isna().any()):
        return np.asarray(series.to_numpy(dtype=np.int64))
    if kind in "iuf":
        return np.asarray(series.to_numpy(dtype=np.float64, na_value=np.nan))
    # dates and times with a zone: to UTC, as datetime64 (NaT where a row has no sample)
    if getattr(series.dtype, "tz", None) is not None:
        return np.asarray(series.dt.tz_convert("UTC").dt.tz_localize(None).to_numpy())
    # objects, strings, booleans: the native check names the column and its dtype
    return np.asarray(series.to_numpy())


class _Columns(Mapping[str, NDArray[Any]]):
    """A DataFrame's columns by name, converted when they are read."""

    def __init__(self, df: _DataFrame) -> None:
        self._df = df
        self._names = {str(c): c for c in df.columns}

    def __getitem__(self, name: str) -> NDArray[Any]:
        return _as_array(self._df[self._names[name]])

    def __iter__(self) -> Iterator[str]:
        return iter(self._names)

    def __len__(self) -> int:
        return len(self._names)


def recording_from_dataframe(
    df: _DataFrame,
    columns: Mapping[str, str] | str | os.PathLike[str],
    units: Mapping[str, str] | None = None,
    steps: Mapping[str, float | str] | None = None,
    **keys: Any,
) -> Recording:
    """A :class:`Recording` from a pandas DataFrame holding a wide log (a row per tick, a
    column per sensor), through a column map.

    ``columns``, ``units``, ``steps`` and the keyword arguments (``counts_per_revolution``,
    ``radius_m``, ``profile``, ``gravity_m_s2``, ``encoder_wrap``, ``metadata``) are the column
    map's keys, as for :func:`read_recording`; ``columns`` may also be the path of a map TOML
    file. Missing values (NaN, ``pd.NA``) are rows without a sample of that sensor. Integer
    columns are read exactly; an integer column with missing values goes through float64
    (exact up to 2**53). Errors name the column and the row's position: ``DataFrame:
    gyro_code[17]: ...``.

    pandas itself is not imported: any object with ``columns`` and ``df[name]`` giving
    pandas-like columns works.
    """
    keys.setdefault("name", "DataFrame")
    return recording_from_columns(_Columns(df), columns, units, steps, **keys)
