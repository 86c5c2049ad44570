"""DRAMA, the dynamical recurrent associative memory of the Robota doll (Billard 1999).

The public face is :class:`Drama` (the network) and :class:`DramaParams` (its parameters);
``Connection`` is one learned or fixed connection as :meth:`Drama.connections` lists it.
``DramaParams.preset("paper")`` computes equations 1-4 as printed, ``DramaParams()`` (the
``robust`` preset) is the reconstruction; :data:`DEVIATIONS` names the switches between them.
The modules with a leading underscore are internal: learning (eq. 1-2), the cue schedule
(eq. 3-4), parameters and serialisation.
"""

from robota_teach.core.drama._io import check_document as check_knowledge
from robota_teach.core.drama._network import Drama
from robota_teach.core.drama._params import (
    DEFAULT_PRESET,
    DEVIATIONS,
    PRESETS,
    Connection,
    DramaParams,
    check_units,
    modality,
)

__all__ = ["DEFAULT_PRESET", "DEVIATIONS", "PRESETS", "Connection", "Drama", "DramaParams",
           "check_knowledge", "check_units", "modality"]
