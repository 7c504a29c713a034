"""The common frame of the controllers' Python-level objects for scripts (motulator's style: a controller is a
sampled-data object whose inputs, outputs and states are small dataclasses).

A controller's hot path works on two float64 arrays, its state and its outputs, with named slots; the object
holds them and gives snapshots as the controller's dataclasses, whose fields must be the slot names.
"""
from __future__ import annotations

import dataclasses

import numpy as np


class SampledController:
    """Holds ``state`` and ``out`` (float64 arrays) of a sampled-data controller; a subclass names its
    dataclasses ``State`` and ``Outputs`` and calls ``super().__init__()`` before using the arrays."""

    State: type
    Outputs: type

    def __init__(self):
        self.state = np.zeros(len(dataclasses.fields(self.State)))
        self.out = np.zeros(len(dataclasses.fields(self.Outputs)))

    def outputs(self):
        """The last sample's outputs, as the controller's ``Outputs``."""
        return self.Outputs(*self.out.tolist())

    def states(self):
        """A snapshot of the states, as the controller's ``State``."""
        return self.State(*self.state.tolist())


def check_layout(record, names):
    """Refuse (AssertionError) a dataclass ``record`` whose fields are not the array layout ``names``."""
    fields = tuple(f.name for f in dataclasses.fields(record))
    if fields != tuple(names):
        raise AssertionError(f"{record.__name__} fields {fields} are not the layout {tuple(names)}")
