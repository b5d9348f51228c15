"""The plant stage: build the HOM, analyse it, discretise it."""

from studio.plant.analysis import HomAnalysis, Minimality, Mode, analyse_hom
from studio.plant.antiroll_bar import ActuatorChain, antiroll_bar_actuator
from studio.plant.build import Plant, build_plant
from studio.plant.discretise import DiscreteTransferFunction, zoh
from studio.plant.gramians import gramians, hankel_singular_values
from studio.plant.realisation import (
    StateSpace,
    block_realisation,
    companion_realisation,
    modal_realisation,
    stable_split,
)
from studio.plant.transfer import TransferFunction

__all__ = [
    "ActuatorChain",
    "DiscreteTransferFunction",
    "HomAnalysis",
    "Minimality",
    "Mode",
    "Plant",
    "StateSpace",
    "TransferFunction",
    "analyse_hom",
    "antiroll_bar_actuator",
    "block_realisation",
    "build_plant",
    "companion_realisation",
    "gramians",
    "hankel_singular_values",
    "modal_realisation",
    "stable_split",
    "zoh",
]
