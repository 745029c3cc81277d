"""identune: system identification and refined-PID design with exact deadtime."""
from ._core import InvalidInputError, NumericalError, __version__
