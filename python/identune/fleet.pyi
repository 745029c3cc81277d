"""identune.fleet: many recordings fitted (and tuned) as ``identune batch`` does, on Dask."""
import os
from typing import Any, Dict, Literal, Optional, Sequence, Tuple, Union, overload

import pandas

from . import Recording

_Recordings = Union[str, os.PathLike[str], Sequence[Union[str, os.PathLike[str], Recording]]]
# By id: the parsed models.json and gains.json batch writes (None where not made).
_Results = Dict[str, Dict[str, Optional[Dict[str, Any]]]]

__all__ = ["fit_many", "local_cluster"]

def local_cluster(n_workers: Optional[int] = ..., **kwargs: Any) -> Any: ...

@overload
def fit_many(recordings: _Recordings, client: Any = ..., tune: bool = ...,
             return_results: Literal[False] = ..., retries: int = ...,
             **options: Any) -> pandas.DataFrame: ...
@overload
def fit_many(recordings: _Recordings, client: Any = ..., tune: bool = ...,
             return_results: Literal[True] = ..., retries: int = ...,
             **options: Any) -> Tuple[pandas.DataFrame, _Results]: ...
