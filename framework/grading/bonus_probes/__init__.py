"""Probes of the handout's bonus assignments, one module each, registered in probes.PROBES."""
from . import shadow_split  # noqa: F401
from . import closed_form_all  # noqa: F401
from . import skyview  # noqa: F401
