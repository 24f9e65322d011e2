"""Parameter sets: JSON data files shipped here, and their strict loaders."""

from qzs_drake.params.loading import ParameterError, shipped_parameter_sets  # noqa: F401
