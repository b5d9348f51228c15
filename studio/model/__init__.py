"""The result model: frozen typed records that every stage returns and every reader uses.

A record's fields are the results.json keys of its block, in order; :mod:`studio.model.codec`
is the one serialiser (``to_json``) and the one reader (``from_json``, which validates and
names the first missing or mistyped key). The API hands these records out (with
python-control conversions as properties), the report reads them, the sweep takes its
nominal designs from them. This layer imports numpy only.
"""

from studio.model.codec import from_json, to_json
from studio.model.control import Control, Design, Robust, Targets
from studio.model.hom import Hom, Minimality, Mode, Polynomials
from studio.model.loop import Curves, Margins
from studio.model.reduction import Baseline, GaModel, HybridModel, Ipopt, Norms, ReducedModel, Reduction
from studio.model.simulation import Metrics, SimulationRun

__all__ = [
    "Baseline",
    "Control",
    "Curves",
    "Design",
    "GaModel",
    "Hom",
    "HybridModel",
    "Ipopt",
    "Margins",
    "Metrics",
    "Minimality",
    "Mode",
    "Norms",
    "Polynomials",
    "ReducedModel",
    "Reduction",
    "Robust",
    "SimulationRun",
    "Targets",
    "from_json",
    "to_json",
]
